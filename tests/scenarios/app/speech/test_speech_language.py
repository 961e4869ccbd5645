"""The recogniser's language comes from the loaded domain: synonyms, determiners, no code."""

from __future__ import annotations

from scenarios.app.speech.language import (
    DomainLanguage,
    english_determiners,
    synonym_table,
    synonym_variants,
    word_variants,
)


def test_the_flat_sentences_say_the_study_request_and_its_synonyms(flat_manager):
    language = DomainLanguage.of(flat_manager)
    sentences = set(language.sentences)
    assert "bring me the book on the bedside table" in sentences
    assert "bring me the book on my bedside table" in sentences  # a determiner of english.yaml
    assert "fetch me the book on the bedside table" in sentences  # the task's altLabel
    assert "ok bring it to me" in sentences
    assert {"yes", "no"} <= sentences


def test_the_kitchen_gets_its_own_words_with_no_code(kitchen_manager, flat_manager):
    kitchen = DomainLanguage.of(kitchen_manager)
    flat = DomainLanguage.of(flat_manager)
    assert {"cup", "mug", "ceramic", "porcelain", "worktop", "cupboard"} <= kitchen.words
    assert "bring me the blue cup" in kitchen.sentences
    assert "bring me the blue mug" in kitchen.sentences  # skos:altLabel of ex:Cup
    assert "ceramic" not in flat.words and "bedside" not in kitchen.words


def test_every_word_is_one_the_parser_knows_or_a_simulated_users_frame(flat_manager):
    language = DomainLanguage.of(flat_manager)
    parser_words = {w for key in flat_manager.parser.lexicon.phrases for w in key}
    said = {w for s in language.sentences for w in s.split()}
    unknown = said - parser_words
    assert unknown <= {"sorry", "say"}, unknown  # "sorry, can you say that again?"


def test_synonyms_are_substituted_one_at_a_time(flat_manager):
    table = synonym_table(flat_manager.parser.lexicon)
    variants = set(synonym_variants("bring me the mug", table))
    assert "bring me the cup" in variants and "fetch me the mug" in variants
    assert "fetch me the cup" not in variants
    assert "take me me the mug" not in variants  # "take me" + "me"


def test_word_variants_and_the_determiners_of_the_function_word_file():
    assert list(word_variants("the book", "the", ["my", "a"])) == ["my book", "a book"]
    assert "my" in english_determiners()
