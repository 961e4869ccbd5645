"""Building a world collects garbage rarely (`scenarios.heap.bulk_build`), and gives the
program its collector settings back, whatever happens."""

from __future__ import annotations

import gc

import pytest

from scenarios.heap import BULK_THRESHOLDS
from scenarios.world import Situation, load_scenario
from scenarios.world.situation import GeometricReasoner


@pytest.fixture
def during(monkeypatch: pytest.MonkeyPatch) -> list[tuple[int, int, int]]:
    """The collector's thresholds in force while a situation's first update runs."""
    seen: list[tuple[int, int, int]] = []
    update = GeometricReasoner.update

    def spy(self: GeometricReasoner, *args: object, **kwargs: object) -> object:
        seen.append(gc.get_threshold())
        return update(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(GeometricReasoner, "update", spy)
    return seen


def test_a_world_is_built_with_rare_collections_and_the_thresholds_come_back(
    during: list[tuple[int, int, int]],
) -> None:
    before = gc.get_threshold()
    situation = Situation(load_scenario("flat"))
    assert during == [BULK_THRESHOLDS]
    assert gc.get_threshold() == before
    situation.play()  # the events run with the program's own thresholds
    assert during[1:] and set(during[1:]) == {before}


def test_a_failed_build_restores_the_thresholds(monkeypatch: pytest.MonkeyPatch) -> None:
    before = gc.get_threshold()

    def broken(self: GeometricReasoner, *args: object, **kwargs: object) -> None:
        raise RuntimeError("the reasoner failed")

    monkeypatch.setattr(GeometricReasoner, "update", broken)
    scenario = load_scenario("flat")
    with pytest.raises(RuntimeError, match="the reasoner failed"):
        Situation(scenario)
    assert gc.get_threshold() == before


@pytest.mark.parametrize("own", [(0, 10, 10), (500_000, 100, 200)])
def test_a_program_s_own_setting_is_kept(own: tuple[int, int, int],
                                         during: list[tuple[int, int, int]]) -> None:
    before = gc.get_threshold()
    gc.set_threshold(*own)
    try:
        Situation(load_scenario("flat"))
        assert during == [own] and gc.get_threshold() == own
    finally:
        gc.set_threshold(*before)
