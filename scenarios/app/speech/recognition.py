"""Speech recognition with pocketsphinx: a recording -> an N-best list of word strings.

Two language models, chosen by `RecognitionConfig.language_model`:

- ``"ontology"`` (the default): a trigram model estimated from the domain's sentences
  (`scenarios.app.speech.language.DomainLanguage`) with pocketsphinx's own ARPA builder (fixed
  back-off mass), every other word the parser knows added as a unigram, and a pronunciation
  dictionary of exactly those words taken from the CMU dictionary pocketsphinx ships. So a new
  ontology gets its recogniser with no code; it is regenerated whenever a recogniser is built
  (quickly), never cached on disk.
- ``"generic"``: pocketsphinx's general US English model and full dictionary, the baseline.

A word the dictionary lacks is spelt with an apostrophe where one makes it known ("dont" ->
"don't") or split into two known words ("worktop" -> "work" + "top"); what still has no
pronunciation is left out of the model and listed in `Recogniser.unpronounceable`.

Two things the recogniser does to every recording, measured on the synthesiser's audio: 0.3 s
of silence before and after (the acoustic model needs silence around speech: without it "bring
me" was heard as "really"), and a floor of Gaussian noise (an exact digital zero has no
log-energy, so a synthesiser's pauses made the front end lose whole words: on the clean half of
a 312-recording corpus, concept accuracy was 0.65 with a dither of 2, 0.87 with 20, 0.88 with
60, the default; a microphone's own noise floor is of that order). The noise is seeded, so a
recording always gives the same result.

Confidences: pocketsphinx scores each path of its lattice; the N-best list keeps the first
``max_nbest`` distinct word strings and turns their scores into confidences with a softmax,
``exp(score_scale · (ln s_i − ln s_best))`` normalised to sum 1: the P(o|u) the belief update
expects. The scale was chosen on recorded N-best lists (benchmarks/bench_speech.py re-weights
them with each scale): the mean negative log-likelihood of the meant act was 1.00 at 10, 0.93 at
30, 0.87 at 100, 1.01 at 300 and 1.43 at 1000 on 156 clean recordings; 100 is the default.
"""

from __future__ import annotations

import math
import re
import tempfile
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from scenarios.app.speech.audio import Audio, resample
from scenarios.app.speech.errors import SpeechError, SpeechUnavailable
from scenarios.app.speech.language import DomainLanguage

LANGUAGE_MODELS = ("ontology", "generic")
SAMPLE_RATE = 16_000
"""The rate pocketsphinx's English acoustic model was trained at."""
_ALTERNATE = re.compile(r"\(\d+\)")


def pocketsphinx() -> ModuleType:
    """The pocketsphinx module, or a one-line error saying how to install it."""
    try:
        import pocketsphinx as module
    except ImportError:
        raise SpeechUnavailable("speech recognition needs pocketsphinx: pip install "
                                "'bahis[speech]' (or pip install pocketsphinx)") from None
    return module


@dataclass(frozen=True)
class RecognitionConfig:
    """How recordings are recognised.

    Attributes:
        language_model: ``"ontology"`` (generated from the domain) or ``"generic"``.
        max_nbest: the longest N-best list (the study's recogniser gave at most 5).
        nbest_paths: lattice paths read to find ``max_nbest`` distinct word strings (paths
            differing only in silences and pronunciations repeat a string).
        score_scale: how sharply path scores become confidences (see the module docstring).
        padding_s: silence added before and after each recording.
        dither: standard deviation of the noise floor added, in 16-bit units.
        seed: the dither's seed.
        language_weight: pocketsphinx's language-model weight (its ``lw``).
    """

    language_model: str = "ontology"
    max_nbest: int = 5
    nbest_paths: int = 40
    score_scale: float = 100.0
    padding_s: float = 0.3
    dither: float = 60.0
    seed: int = 0
    language_weight: float = 6.5

    def __post_init__(self) -> None:
        if self.language_model not in LANGUAGE_MODELS:
            from ontology.errors import UnknownNameError

            raise UnknownNameError("language model", self.language_model, LANGUAGE_MODELS)
        if not 1 <= self.max_nbest <= self.nbest_paths:
            raise SpeechError(f"RecognitionConfig: need 1 <= max_nbest <= nbest_paths, got "
                              f"{self.max_nbest} and {self.nbest_paths}")
        for name in ("score_scale", "language_weight"):
            if not getattr(self, name) > 0:
                raise SpeechError(f"RecognitionConfig.{name} must be > 0, got "
                                  f"{getattr(self, name)!r}")
        if self.padding_s < 0 or self.dither < 0:
            raise SpeechError("RecognitionConfig: padding_s and dither must be >= 0")


@dataclass(frozen=True)
class Transcript:
    """One recognised word string, the recogniser's confidence in it, and the natural log of
    its path score (what the confidence was computed from)."""

    text: str
    confidence: float
    log_score: float = 0.0

    def as_json(self) -> dict[str, object]:
        """``{"text", "confidence"}`` as ``chat --json`` shows it."""
        return {"text": self.text, "confidence": round(self.confidence, 4)}


@dataclass(frozen=True)
class Recognition:
    """What the recogniser made of one recording.

    Attributes:
        hypotheses: distinct word strings, best first, confidences summing to 1 (empty when
            nothing was recognised).
        audio_s: the recording's length.
        elapsed_s: decoding time (the N-best search included).
    """

    hypotheses: tuple[Transcript, ...]
    audio_s: float
    elapsed_s: float

    @property
    def best(self) -> str:
        """The most confident word string ("" when nothing was recognised)."""
        return self.hypotheses[0].text if self.hypotheses else ""

    @property
    def rtf(self) -> float:
        """Real-time factor: decoding time over the recording's length."""
        return self.elapsed_s / self.audio_s if self.audio_s > 0 else float("nan")


class Recogniser:
    """A pocketsphinx decoder with the ontology's or the generic language model.

    Args:
        language: the domain's words and sentences (needed for the ontology model; ignored by
            the generic one).
        config: the recogniser's parameters.

    Raises:
        SpeechUnavailable: pocketsphinx is not installed.
        SpeechError: the ontology model was asked for without a language.
    """

    def __init__(self, language: DomainLanguage | None = None,
                 config: RecognitionConfig | None = None) -> None:
        self.config = config = config or RecognitionConfig()
        ps = pocketsphinx()
        self.unpronounceable: tuple[str, ...] = ()
        options: dict[str, Any] = {"loglevel": "FATAL", "lw": config.language_weight}
        if config.language_model == "generic":
            self._decoder = ps.Decoder(**options)
            return
        if language is None:
            raise SpeechError("the ontology language model needs the domain's language "
                              "(DomainLanguage.of(manager))")
        dictionary = Path(ps.get_model_path("en-us/cmudict-en-us.dict"))
        entries, self.unpronounceable = pronunciations(language.words, dictionary)
        with tempfile.TemporaryDirectory(prefix="bahis-speech-") as work:
            lm_path, dict_path = Path(work, "domain.lm"), Path(work, "domain.dict")
            lm_path.write_text(arpa_model(language, set(entries)), encoding="utf-8")
            dict_path.write_text(_dictionary_text(entries), encoding="utf-8")
            self._decoder = ps.Decoder(lm=str(lm_path), dict=str(dict_path), **options)

    def recognise(self, audio: Audio) -> Recognition:
        """The N-best word strings of one recording (one utterance)."""
        config = self.config
        samples = _prepared(audio, config)
        start = time.perf_counter()
        decoder = self._decoder
        decoder.start_utt()
        decoder.process_raw(samples.tobytes(), full_utt=True)
        decoder.end_utt()
        best = decoder.hyp()
        scored: dict[str, float] = {}
        if best is not None and best.hypstr.strip():
            for index, path in enumerate(decoder.nbest() or ()):
                if path is None or index >= config.nbest_paths \
                        or len(scored) >= config.max_nbest:
                    break
                text = _clean(path.hypstr)
                if text and text not in scored:
                    scored[text] = _log(path.score)
            top = _clean(best.hypstr)
            if top not in scored:  # the best path of the lattice may not head the A* list
                scored = {top: max(scored.values(), default=0.0), **scored}
                scored = dict(list(scored.items())[: config.max_nbest])
        elapsed = time.perf_counter() - start
        return Recognition(confidences(scored, config.score_scale), audio.seconds, elapsed)


def confidences(scores: Mapping[str, float], scale: float) -> tuple[Transcript, ...]:
    """Word strings with their log path scores -> confidences summing to 1, best first.

    >>> [(t.text, round(t.confidence, 3)) for t in confidences({"a": -1.0, "b": -1.002}, 500)]
    [('a', 0.731), ('b', 0.269)]
    """
    finite = {text: s for text, s in scores.items() if math.isfinite(s)}
    if not finite:  # every score underflowed: keep the best string alone
        first = next(iter(scores), None)
        return (Transcript(first, 1.0),) if first else ()
    top = max(finite.values())
    weights = {text: math.exp(scale * (s - top)) for text, s in finite.items()}
    total = sum(weights.values())
    ranked = sorted(weights.items(), key=lambda kv: (-kv[1], kv[0]))
    return tuple(Transcript(text, w / total, finite[text]) for text, w in ranked)


def pronunciations(words: Iterable[str], dictionary: Path
                   ) -> tuple[dict[str, tuple[str, ...]], tuple[str, ...]]:
    """Phones of each word from a CMU-style dictionary, and the words it cannot say.

    A missing word is tried with an apostrophe ("dont" -> "don't"), then as two known words
    ("worktop" -> "work top").
    """
    lexicon = _read_dictionary(dictionary)
    found: dict[str, tuple[str, ...]] = {}
    missing = []
    for word in sorted(set(words)):
        phones = lexicon.get(word) or _with_apostrophe(word, lexicon) or _compound(word, lexicon)
        if phones:
            found[word] = phones
        else:
            missing.append(word)
    return found, tuple(missing)


def arpa_model(language: DomainLanguage, pronounceable: set[str]) -> str:
    """The ARPA text of the domain's trigram model over the words that can be said."""
    from io import StringIO

    from pocketsphinx.lm import ArpaBoLM

    sentences = [s for s in language.sentences if set(s.split()) <= pronounceable]
    if not sentences:
        raise SpeechError("the domain has no sentence the recogniser can pronounce")
    model = ArpaBoLM(text="\n".join(sentences), add_start=True)
    for word in sorted(language.words & pronounceable):
        if word not in model.grams_1:
            model.grams_1[word] = 1  # known to the parser, said in no generated sentence
    model.compute()
    out = StringIO()
    model.write(out)
    return out.getvalue()


def _read_dictionary(path: Path) -> dict[str, tuple[str, ...]]:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as error:
        raise SpeechUnavailable(f"{path}: pocketsphinx's dictionary is missing "
                                f"({error.strerror}): reinstall pocketsphinx") from None
    table: dict[str, list[str]] = {}
    for line in lines:
        word, _, phones = line.partition(" ")
        if phones:
            table.setdefault(_ALTERNATE.sub("", word), []).append(phones.strip())
    return {w: tuple(p) for w, p in table.items()}


def _dictionary_text(entries: Mapping[str, tuple[str, ...]]) -> str:
    """A pocketsphinx dictionary: ``word PHONES``, alternates as ``word(2)``, ``word(3)``."""
    lines = [f"{word if i == 0 else f'{word}({i + 1})'} {phones}\n"
             for word, alternatives in sorted(entries.items())
             for i, phones in enumerate(alternatives)]
    return "".join(lines)


def _with_apostrophe(word: str, lexicon: Mapping[str, tuple[str, ...]]) -> tuple[str, ...]:
    for cut in range(len(word) - 1, 0, -1):
        phones = lexicon.get(f"{word[:cut]}'{word[cut:]}")
        if phones:
            return phones
    return ()


def _compound(word: str, lexicon: Mapping[str, tuple[str, ...]]) -> tuple[str, ...]:
    for cut in range(len(word) - 2, 1, -1):  # the longest known first part
        head, tail = lexicon.get(word[:cut]), lexicon.get(word[cut:])
        if head and tail:
            return (f"{head[0]} {tail[0]}",)
    return ()


def _prepared(audio: Audio, config: RecognitionConfig) -> np.ndarray:
    """16 kHz samples with silence around them and seeded dither (see the module docstring)."""
    samples = resample(audio, SAMPLE_RATE).samples.astype(np.float64)
    pad = np.zeros(int(round(config.padding_s * SAMPLE_RATE)))
    padded = np.concatenate([pad, samples, pad])
    if config.dither > 0:
        padded += np.random.default_rng(config.seed).normal(0.0, config.dither, len(padded))
    return np.clip(np.rint(padded), -32768, 32767).astype("<i2")


def _clean(text: str) -> str:
    return " ".join(_ALTERNATE.sub("", w) for w in text.split())


def _log(score: float) -> float:
    """The natural log of a path score pocketsphinx hands back as a probability-like number
    (it underflows to 0 for very long recordings: then minus infinity)."""
    return math.log(score) if score > 0 else -math.inf


__all__ = ["LANGUAGE_MODELS", "SAMPLE_RATE", "Recogniser", "Recognition", "RecognitionConfig",
           "Transcript", "arpa_model", "confidences", "pocketsphinx", "pronunciations"]
