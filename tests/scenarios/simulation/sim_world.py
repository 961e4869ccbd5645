"""Shared worlds for the simulation tests: the bundled flat after its event script.

After the script ALICE (in the living room) still believes BROWN_BOOK is on BEDSIDE_TABLE (the
robot swapped it with RED_BOOK while she was away); BOB watched the swap and then went to the
bedroom. Building and playing the flat takes a fraction of a second, so each test module builds
its own (module-scoped fixtures) and restores it between tests with a `WorldSnapshot`.
"""

from __future__ import annotations

import numpy as np

from his.generator import Generator
from his.lexicon import Lexicon
from his.parser import Parser
from his.taskmodel import TaskModel
from scenarios.world.situation import Situation, load_scenario


def played_flat() -> Situation:
    """The flat after its event script."""
    situation = Situation(load_scenario("flat"))
    situation.play()
    return situation


class Language:
    """The manager's task model, parser and generator for one situation's KB."""

    def __init__(self, situation: Situation) -> None:
        kb = situation.kb
        self.model = TaskModel.from_kb(kb, kb.domain)
        lexicon = Lexicon.from_kb(kb, kb.domain)
        self.parser = Parser(lexicon)
        self.generator = Generator(kb.domain, kb, lexicon=lexicon)


def rng(seed: int = 0) -> np.random.Generator:
    """A seeded generator."""
    return np.random.default_rng(seed)
