"""The seam between the dialogue manager and the knowledge base is a structural protocol."""

from __future__ import annotations

from dialogue_world import flat_world

from his.kb_protocol import DialogueKB, LanguageKB
from his.lexicon import Lexicon
from his.parser import Parser
from ontology import load_domain


def test_the_knowledge_base_is_a_dialogue_kb() -> None:
    kb = flat_world()
    assert isinstance(kb, DialogueKB) and isinstance(kb, LanguageKB)


def test_the_language_side_needs_only_the_language_kb() -> None:
    domain = load_domain("flat")

    class Vocabulary:  # no facts, no matching: what a parser on another robot might get
        robot = "ROBOT"
        humans = ("ALICE",)

        def individuals(self, kind: object = None) -> list[str]:
            return ["RED_BOOK"]

        def class_of(self, name: str) -> str:
            return "Book"

        def attributes_of(self, name: str) -> dict[str, str]:
            return {"hasColor": "red"}

        def words_of(self, name: str) -> None:
            return None

        def facts_about(self, agent: str | None, subject: str) -> list[tuple[str, str]]:
            return []

    vocabulary = Vocabulary()
    assert isinstance(vocabulary, LanguageKB) and not isinstance(vocabulary, DialogueKB)
    parser = Parser(Lexicon.from_kb(vocabulary, domain))
    assert str(parser.parse("bring me the red book").best) == (
        "inform(task=BringTask,type=Book,hasColor=red)"
    )
