"""The findings' verdicts and reasons on hand-made results whose numbers are known."""

from __future__ import annotations

import pytest

from scenarios.experiment.evaluation import CONTROL, EvaluationConfig, EvaluationResult
from scenarios.experiment.findings import acceptance, control_data, finding_classic, finding_learnt
from scenarios.simulation.metrics import Outcome

CLASSIC, FB = 7, 3  # 70% classic tasks, as in the experiment


def _runs(classic: float, fb: float) -> dict[int, list[Outcome]]:
    """One seed of ten test dialogues with these rewards (a success each, three turns)."""
    kinds = ["classic"] * CLASSIC + ["fb"] * FB
    return {0: [Outcome(i, kind, True, 3, classic if kind == "classic" else fb, "executed")
                for i, kind in enumerate(kinds)]}


def _result(**rewards: tuple[float, float]) -> EvaluationResult:
    main = {name.replace("_", "-"): _runs(*r) for name, r in rewards.items()}
    trained = {name: {} for name in main if "LEARNT" in name}  # only which were trained
    return EvaluationResult("flat", EvaluationConfig(seeds=1), main, {}, {}, trained)


@pytest.fixture
def non_aware_falls_short() -> EvaluationResult:
    return _result(HDC=(15.0, 10.0), BA_HDC=(15.0, 15.0), LEARNT=(16.0, 4.0),
                   BA_LEARNT=(16.0, 16.0), ORACLE=(17.0, 17.0), LEARNT_FB=(15.0, 11.0))


def test_a_learnt_policy_that_loses_overall_is_reported_with_the_headroom(
        non_aware_falls_short: EvaluationResult) -> None:
    finding = finding_learnt(non_aware_falls_short)
    assert finding.status == "partly reproduced"  # BA-LEARNT beats both, LEARNT neither
    reason = finding.reason
    assert reason.startswith("LEARNT: vs HDC by kind CLASSIC +1.00")
    # ALL of BA-HDC is 15; at the oracle's CLASSIC 17, FB must exceed (15 − 0.7·17)/0.3
    assert "above 5.33 to beat HDC, above 10.33 to beat BA-HDC" in reason
    assert "the best non-aware FB Avg.R measured is 11.00 (LEARNT-FB)" in reason
    assert "had no FB task" in reason  # LEARNT's schedule is all classic
    assert "BA-LEARNT:" not in reason  # it beat both


def test_the_control_is_compared_on_the_same_dialogues(
        non_aware_falls_short: EvaluationResult) -> None:
    data = control_data(non_aware_falls_short)
    assert data["config"] == CONTROL
    assert data["table"]["all"]["avg_reward"][0] == pytest.approx(0.7 * 15 + 0.3 * 11)
    assert data["paired_avg_reward"]["LEARNT-FB - LEARNT"]["fb"] == [7.0, 7.0, 7.0]
    assert CONTROL not in non_aware_falls_short.names  # not a column of the study's tables


def test_a_belief_aware_shortfall_is_measured_against_the_oracle() -> None:
    result = _result(HDC=(15.0, 10.0), BA_HDC=(16.0, 16.0), LEARNT=(16.0, 12.0),
                     BA_LEARNT=(16.5, 15.5), ORACLE=(17.0, 17.0))
    reason = finding_learnt(result).reason
    assert "BA-LEARNT: vs BA-HDC" in reason and "BA-LEARNT: vs HDC" not in reason
    assert "Headroom: BA-HDC is 1.00 below the oracle overall (16.00 vs 17.00)" in reason
    assert "control" not in reason  # no control was run


def test_a_classic_loss_of_a_learnt_policy_names_its_shorter_classic_training() -> None:
    result = _result(HDC=(15.0, 10.0), BA_HDC=(15.0, 15.0), LEARNT=(16.0, 5.0),
                     BA_LEARNT=(15.0, 15.0), ORACLE=(17.0, 17.0))
    finding = finding_classic(result)
    assert finding.status == "partly reproduced"  # BA-HDC = HDC on classic tasks, BA-LEARNT not
    expected = ("BA-LEARNT vs LEARNT: significantly lower reward; CLASSIC Avg.R BA-LEARNT − "
                "LEARNT per training seed 0: -1.00; classic training dialogues BA-LEARNT 40, "
                "LEARNT 60")
    assert finding.reason == expected
    check = next(c for c in acceptance(result) if c.key == "ba-learnt-classic-no-loss")
    assert check.status == "not reproduced" and check.reason == expected


def _repairs(fb_repaired: list[bool]) -> dict[int, list[Outcome]]:
    """One seed: seven classic dialogues (belief never false), then FB ones repaired or not."""
    kinds = ["classic"] * CLASSIC + ["fb"] * len(fb_repaired)
    flags = [True] * CLASSIC + fb_repaired
    return {0: [Outcome(i, k, True, 3, 17.0, "executed", repaired=r)
                for i, (k, r) in enumerate(zip(kinds, flags, strict=True))]}


def test_repair_rates_are_reported_per_configuration_and_with_the_bonus_run():
    from scenarios.experiment.findings import repair_data
    from scenarios.experiment.report import markdown

    main = {"HDC": _repairs([False, False, True, False]),
            "BA-HDC": _repairs([True, True, True, False]),
            "LEARNT": _repairs([False] * 4), "BA-LEARNT": _repairs([False] * 4)}
    result = EvaluationResult("flat", EvaluationConfig(seeds=1, repair_bonus=5.0), main, {}, {},
                              {"LEARNT": {}, "BA-LEARNT": {}},
                              bonus={"BA-LEARNT": _repairs([True, True, False, True])})
    data = repair_data(result)
    assert data["fb"]["HDC"][0] == 0.25 and data["fb"]["BA-HDC"][0] == 0.75
    assert data["paired"]["BA-HDC - HDC"][0] == 0.5
    assert data["bonus"]["paired_fb"]["BA-LEARNT"]["belief_repair"][0] == 0.75
    assert data["bonus"]["configs"]["BA-LEARNT"]["classic"]["belief_repair"][0] == 1.0
    report = markdown(result, plot=None)
    assert "## Belief repair" in report and "### Rewarding repair: a bonus of 5" in report
    assert "FB repair rate BA-HDC 0.75" in report and "vs HDC 0.25" in report
    assert "| BA-LEARNT + repair bonus |" in report
