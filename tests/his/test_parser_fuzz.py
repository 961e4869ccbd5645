"""Fuzzing the parser (and the generator on what it parses): no input makes them fail."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from language_world import flat_kb

from his.acts import DialogueAct, NBest
from his.generator import GenerationContext, Generator
from his.lexicon import Lexicon
from his.parser import Parser

_KB = flat_kb()
_LEXICON = Lexicon.from_kb(_KB, _KB.domain)
_PARSER = Parser(_LEXICON)
_GENERATOR = Generator(_KB.domain, _KB, _LEXICON)
_WORDS = sorted({w for phrase in _LEXICON.phrases for w in phrase}) + [
    "xyzzy", "@RED_BOOK", "@SHELF", "@KITCHEN", "@NOPE", "@", "'s", "don't", "\u2019",
]
_IDS = sorted(_LEXICON.things) + ["", "nope", "red_book", "@", "X" * 50]

_FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _check(nbest: NBest) -> None:
    assert isinstance(nbest, NBest)
    assert 1 <= len(nbest) <= _PARSER.config.max_hypotheses
    assert math.isclose(sum(h.confidence for h in nbest), 1.0, rel_tol=1e-9)
    assert all(0.0 < h.confidence <= 1.0 for h in nbest)
    assert len(set(nbest.acts())) == len(nbest)
    for hyp in nbest:  # every act prints, parses back and renders
        assert DialogueAct.parse(str(hyp.act)) == hyp.act
        assert _GENERATOR.text(hyp.act, GenerationContext(user="ALICE"))


@_FUZZ
@given(st.text(max_size=300))
def test_any_text_gives_a_normalised_nbest(text):
    _check(_PARSER.parse(text))


@_FUZZ
@given(st.lists(st.sampled_from(_WORDS), max_size=25), st.sampled_from([" ", ", ", " , ", "."]))
def test_any_word_salad_gives_a_normalised_nbest(words, separator):
    _check(_PARSER.parse(separator.join(words)))


@_FUZZ
@given(st.lists(st.sampled_from(_WORDS), max_size=12), st.sampled_from(_IDS))
def test_any_pointing_gives_a_normalised_nbest(words, pointed):
    _check(_PARSER.parse(" ".join(words), pointing=pointed))


@_FUZZ
@given(st.lists(st.text(alphabet="abcdefghijklmnopqrstuvwxyz", min_size=3, max_size=9),
                max_size=10))
def test_misspelt_words_give_a_normalised_nbest(words):
    _check(_PARSER.parse(" ".join(words)))
