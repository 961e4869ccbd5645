"""Partitions: splitting, siblings and merging, and the task model they are built on."""

from __future__ import annotations

import pytest
from dialogue_world import flat_world, kitchen_world

from his.errors import DialogueError
from his.partitions import Partition, Split, root
from his.taskmodel import Slot, TaskModel

FUNCTIONAL = frozenset({"task", "type", "hasColor", "isOn", "object"})


def test_root_decides_nothing_and_splits_in_two() -> None:
    p = root(FUNCTIONAL)
    assert p.is_root and str(p) == "any goal"
    assert p.relation("type", "Book") == "open"
    yes, no = p.split("type", "Book")
    assert yes.relation("type", "Book") == "yes"
    assert no.relation("type", "Book") == "no"
    assert yes.sibling() == no and no.sibling() == yes
    assert yes.parent() == p == no.parent()


def test_a_functional_slot_with_a_value_rules_out_the_others() -> None:
    book, _ = root(FUNCTIONAL).split("type", "Book")
    assert book.relation("type", "Mug") == "no"
    assert book.split("type", "Mug") is None
    assert book.split("type", "Book") is None  # already decided


def test_a_non_functional_slot_takes_several_values() -> None:
    in_box, _ = root(FUNCTIONAL).split("isIn", "TOY_BOX")
    assert in_box.relation("isIn", "BEDROOM") == "open"
    both, _ = in_box.split("isIn", "BEDROOM")
    assert both.positive("isIn") == {"TOY_BOX", "BEDROOM"}


def test_constraints_and_identity_come_from_the_lineage() -> None:
    a = Partition((Split("type", "Book", True), Split("hasColor", "red", False)), FUNCTIONAL)
    b = Partition((Split("type", "Book", True), Split("hasColor", "red", False)), FUNCTIONAL)
    assert a == b and hash(a) == hash(b)
    assert a.value("type") == "Book" and a.excluded("hasColor") == {"red"}
    assert list(a.constrained()) == ["hasColor", "type"]
    assert a.key == "hasColor!=red & type=Book"
    assert a.dropping(frozenset({"hasColor"})) == Partition((Split("type", "Book", True),))


def test_task_model_of_the_flat_comes_from_the_ontology() -> None:
    kb = flat_world()
    model = TaskModel.from_kb(kb, kb.domain)
    assert list(model.slots) == ["task", "type", "hasColor", "isIn", "isNextTo", "isOn", "to",
                                 "object"]
    assert model.slots["task"].values == ("BringTask", "MoveTask")
    assert model.action("BringTask") == "bring" and model.needs_destination("MoveTask")
    assert set(model.slots["type"].values) == {"Ball", "Book", "Bottle", "Mug"}
    assert "brown" in model.slots["hasColor"].values
    assert "BEDSIDE_TABLE" in model.slots["isOn"].values
    assert "KITCHEN" not in model.slots["isOn"].values  # a room is not a support
    assert {"KITCHEN", "TOY_BOX"} <= set(model.slots["isIn"].values)
    assert model.accepts("isOn", "Table")  # "on a table": any of them
    assert not model.slots["isIn"].functional and model.slots["isOn"].functional
    assert "SHELF" in model.slots["to"].values and "KITCHEN" not in model.slots["to"].values
    assert len(model.slots["object"].values) == 12
    assert model.is_subclass("BedsideTable", "Table")


def test_a_new_attribute_becomes_a_slot_with_no_code_change() -> None:
    kb = kitchen_world()
    model = TaskModel.from_kb(kb, kb.domain)
    assert model.slots["hasMaterial"].kind == "attribute"
    assert set(model.slots["hasMaterial"].values) == {"ceramic", "glass", "plastic", "steel"}
    assert set(model.slots["type"].values) == {"Bowl", "Cup", "Plate"}


def test_slot_names_must_not_collide() -> None:
    with pytest.raises(DialogueError, match="used twice"):
        TaskModel([Slot("type", "type", ()), Slot("type", "attribute", ())], {"T": "bring"}, (),
                  {})
