"""Matching descriptions in an agent's view."""

from __future__ import annotations

import pytest

from kb import Description, KnowledgeBase, UnknownNameError


@pytest.fixture
def swapped(world: KnowledgeBase) -> KnowledgeBase:
    """ALICE saw the books before the robot swapped them."""
    world.perceive(
        "ALICE",
        {
            "BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
            "RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
        },
        step=1,
    )
    world.update_robot(
        {
            "BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
            "RED_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
        },
        step=2,
    )
    return world


ON_BEDSIDE = Description(type="Book", relations=(("isOn", "BEDSIDE_TABLE"),))


def test_the_same_description_means_different_things_per_view(swapped: KnowledgeBase) -> None:
    assert swapped.match(ON_BEDSIDE) == ["RED_BOOK"]
    assert swapped.match(ON_BEDSIDE, agent="ROBOT") == ["RED_BOOK"]
    assert swapped.match(ON_BEDSIDE, agent="ALICE") == ["BROWN_BOOK"]
    assert swapped.match(ON_BEDSIDE, agent="BOB") == []  # BOB believes nothing about them


def test_type_includes_subclasses_and_words(swapped: KnowledgeBase) -> None:
    books = {"BROWN_BOOK", "RED_BOOK"}
    assert books <= set(swapped.match(Description(type="Book")))
    assert swapped.match(Description(type="book", attributes={"colour": "brown"})) == ["BROWN_BOOK"]
    assert books <= set(swapped.match(Description(type="MovableObject")))
    assert "BEDSIDE_TABLE" in swapped.match(Description(type="Table"))  # BedsideTable is a Table
    assert swapped.match(Description(type="Mug", attributes={"hasColor": "blue"})) == ["BLUE_MUG"]


def test_without_a_type_any_thing_but_no_agent(swapped: KnowledgeBase) -> None:
    assert swapped.match(Description(relations=(("isIn", "KITCHEN"),))) == ["BROWN_BOOK"]
    everything = swapped.match(Description())
    assert "ALICE" not in everything and "ROBOT" not in everything
    assert {"BROWN_BOOK", "KITCHEN", "TOY_BOX", "BEDSIDE_TABLE"} <= set(everything)


def test_a_class_landmark_means_any_instance(swapped: KnowledgeBase) -> None:
    on_a_table = Description(type="Book", relations=(("isOn", "Table"),))
    assert swapped.match(on_a_table) == ["BROWN_BOOK", "RED_BOOK"]
    on_bedside = Description(type="Book", relations=(("isOn", "BedsideTable"),))
    assert swapped.match(on_bedside, agent="ALICE") == ["BROWN_BOOK"]
    in_a_room = Description(relations=(("isIn", "Kitchen"),))
    assert swapped.match(in_a_room, agent="ALICE") == ["RED_BOOK"]


def test_exclusions(swapped: KnowledgeBase) -> None:
    not_brown = Description(type="Book", exclude_attributes={"hasColor": {"brown"}})
    assert "BROWN_BOOK" not in swapped.match(not_brown)
    assert "RED_BOOK" in swapped.match(not_brown)
    neither = Description(type="Book", exclude_attributes={"hasColor": frozenset({"brown", "red"})})
    assert not {"BROWN_BOOK", "RED_BOOK"} & set(swapped.match(neither))
    not_on_bedside = Description(type="Book", exclude_relations=(("isOn", "BEDSIDE_TABLE"),))
    assert "BROWN_BOOK" in swapped.match(not_on_bedside)
    assert "BROWN_BOOK" not in swapped.match(not_on_bedside, agent="ALICE")
    not_on_any_table = Description(type="Book", exclude_relations=(("isOn", "Table"),))
    assert not {"BROWN_BOOK", "RED_BOOK"} & set(swapped.match(not_on_any_table))


def test_symmetric_relations_match_both_ways(world: KnowledgeBase) -> None:
    world.update_robot({"BLUE_MUG": [("isNextTo", "BROWN_BOOK")]}, step=1)
    next_to_book = Description(type="Mug", relations=(("isNextTo", "BROWN_BOOK"),))
    next_to_mug = Description(type="Book", relations=(("isNextTo", "BLUE_MUG"),))
    assert world.match(next_to_book) == ["BLUE_MUG"]
    assert world.match(next_to_mug) == ["BROWN_BOOK"]


def test_matching_sees_later_changes(swapped: KnowledgeBase) -> None:
    assert swapped.match(ON_BEDSIDE, agent="ALICE") == ["BROWN_BOOK"]
    swapped.withdraw("ALICE", "BROWN_BOOK", step=3)
    assert swapped.match(ON_BEDSIDE, agent="ALICE") == []


def test_descriptions_are_values() -> None:
    a = Description(type="Book", attributes={"hasColor": "red"}, exclude_attributes={"x": {"y"}})
    b = Description(type="Book", attributes={"hasColor": "red"}, exclude_attributes={"x": ["y"]})
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    with pytest.raises(TypeError):
        a.attributes["hasColor"] = "blue"  # type: ignore[index]


@pytest.mark.parametrize(
    ("description", "suggestion"),
    [
        (Description(type="Bookk"), "Book"),
        (Description(attributes={"hasColr": "red"}), "hasColor"),
        (Description(attributes={"hasColor": "redd"}), "red"),
        (Description(relations=(("isOnn", "BEDSIDE_TABLE"),)), "isOn"),
        (Description(relations=(("isOn", "BEDSIDE_TABEL"),)), "BEDSIDE_TABLE"),
        (Description(exclude_relations=(("isOn", "KITCHEN_TABL"),)), "KITCHEN_TABLE"),
        (Description(exclude_attributes={"hasColor": {"browne"}}), "brown"),
    ],
)
def test_unknown_names_in_descriptions(world: KnowledgeBase, description, suggestion) -> None:
    with pytest.raises(UnknownNameError, match=f"did you mean {suggestion}"):
        world.match(description)


def test_unknown_view(world: KnowledgeBase) -> None:
    with pytest.raises(UnknownNameError, match="did you mean ALICE"):
        world.match(ON_BEDSIDE, agent="ALIC")
    with pytest.raises(UnknownNameError, match="unknown agent 'BROWN_BOOK'"):
        world.match(ON_BEDSIDE, agent="BROWN_BOOK")


VIEW_DESCRIPTIONS = [
    ON_BEDSIDE,
    Description(type="Book"),
    Description(type="Book", relations=(("isOn", "Table"),)),
    Description(type="Book", exclude_relations=(("isOn", "BEDSIDE_TABLE"),)),
    Description(
        type="Book", relations=(("isIn", "Kitchen"),), exclude_attributes={"hasColor": {"red"}}
    ),
    Description(relations=(("isIn", "BEDROOM"),)),
    Description(type="Mug", attributes={"hasColor": "blue"}, relations=(("isIn", "TOY_BOX"),)),
    Description(type="Mug", relations=(("isNextTo", "RED_BOOK"),)),
]


@pytest.mark.parametrize("description", VIEW_DESCRIPTIONS)
def test_match_views_says_per_thing_where_it_matches(
    swapped: KnowledgeBase, description: Description
) -> None:
    swapped.perceive("ALICE", {"BLUE_MUG": [("isNextTo", "RED_BOOK")]}, step=3)
    sides = swapped.match_views(description, "ALICE")
    robot, hers = set(swapped.match(description)), set(swapped.match(description, "ALICE"))
    assert list(sides) == sorted(robot | hers)
    for thing, side in sides.items():
        expected = "both" if thing in robot and thing in hers else (
            "robot" if thing in robot else "agent")
        assert side == expected, thing


def test_match_views_tells_her_false_belief_from_the_robots_facts(swapped: KnowledgeBase) -> None:
    # she believes the brown book is on the bedside table, the robot sees the red one there
    assert swapped.match_views(ON_BEDSIDE, "ALICE") == {"BROWN_BOOK": "agent", "RED_BOOK": "robot"}
    # BOB believes nothing: whatever fits there fits only in the robot's view
    assert swapped.match_views(ON_BEDSIDE, "BOB") == {"RED_BOOK": "robot"}
    books = Description(type="Book")  # no location: both views agree
    assert swapped.match_views(books, "ALICE") == {"BROWN_BOOK": "both", "RED_BOOK": "both"}
    with pytest.raises(UnknownNameError, match="did you mean ALICE"):
        swapped.match_views(ON_BEDSIDE, "ALIC")
