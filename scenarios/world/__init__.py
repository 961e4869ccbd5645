"""The world of a scenario brought to life: `Situation` (the KB, the geometric reasoner and the
event clock), the execution of the robot's commands in it, and exact snapshots of it.

>>> from scenarios.world import Situation, load_scenario
>>> Situation(load_scenario("flat")).humans
('ALICE', 'BOB')
"""

from scenarios.format.loader import load_scenario
from scenarios.world.situation import Situation, SituationConfig, scene_spec

__all__ = ["Situation", "SituationConfig", "load_scenario", "scene_spec"]
