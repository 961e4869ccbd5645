"""Scenario files and their loader, the simulated world and its events, and the ``bahis`` command.

>>> from scenarios import load_scenario
>>> load_scenario("flat").robot.id
'ROBOT'
"""

from scenarios.errors import Problem, ScenarioError
from scenarios.format.context import LoaderConfig
from scenarios.format.loader import bundled_scenarios, load_scenario, validate_scenario
from scenarios.format.model import (
    AgentDef,
    DoorDef,
    Event,
    FurnitureDef,
    LookEvent,
    MoveEvent,
    ObjectDef,
    OpenEvent,
    PlaceEvent,
    RoomDef,
    Scenario,
    ShapeDef,
    SwapEvent,
    TaskDef,
    TellEvent,
)

__all__ = [
    "AgentDef",
    "DoorDef",
    "Event",
    "FurnitureDef",
    "LoaderConfig",
    "LookEvent",
    "MoveEvent",
    "ObjectDef",
    "OpenEvent",
    "PlaceEvent",
    "Problem",
    "RoomDef",
    "Scenario",
    "ScenarioError",
    "ShapeDef",
    "SwapEvent",
    "TaskDef",
    "TellEvent",
    "bundled_scenarios",
    "load_scenario",
    "validate_scenario",
]
