"""One writer (perception) and several readers (dialogue) on one knowledge base."""

from __future__ import annotations

import threading

from kb import Description, KnowledgeBase

PLACES = [
    [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
    [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
]

STEPS = 59
"""Writer steps: each one writes the robot's graph and both humans' while three readers ask."""


def test_writer_and_readers(world: KnowledgeBase) -> None:
    errors: list[BaseException] = []
    done = threading.Event()
    observations: list[int] = []

    def writer() -> None:
        try:
            for step in range(1, STEPS + 1):
                here, there = PLACES[step % 2], PLACES[(step + 1) % 2]
                world.update_robot({"BROWN_BOOK": here, "RED_BOOK": there}, step=step)
                world.perceive("BOB", {"BROWN_BOOK": here, "RED_BOOK": there}, step=step)
                if step % 10 == 0:
                    world.withdraw("ALICE", "BROWN_BOOK", step=step)
                else:
                    world.perceive("ALICE", {"BROWN_BOOK": here}, step=step)
        except BaseException as error:  # reported by the main thread
            errors.append(error)
        finally:
            done.set()

    def reader() -> None:
        try:
            on_bedside = Description(type="Book", relations=(("isOn", "BEDSIDE_TABLE"),))
            while not done.is_set():
                # each answer is of one consistent state: exactly one book on the table
                assert len(world.match(on_bedside)) == 1
                # BOB perceives every robot update in the same writer step, so between the
                # two writes he may differ, but never about a thing he does not know
                assert {d.subject for d in world.divergences("BOB")} <= {"BROWN_BOOK", "RED_BOOK"}
                facts = world.facts()
                assert len([f for f in facts["ROBOT"] if f.relation == "isOn"]) == 2
                world.provenance("ALICE", "BROWN_BOOK")
                observations.append(1)
        except BaseException as error:
            errors.append(error)

    threads = [threading.Thread(target=writer)] + [
        threading.Thread(target=reader) for _ in range(3)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert not errors, errors[0]
    assert observations
    assert world.divergences("BOB") == []
    assert world.divergences() == world.divergences(fresh=True)
    assert len(world.provenance("ALICE", "BROWN_BOOK")) == STEPS
