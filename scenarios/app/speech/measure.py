"""The speech channel measured: word error rate, concept accuracy, N-best oracle accuracy, speed.

Each recording of a corpus (`scenarios.app.speech.corpus`) is recognised with each language model
and understood by the dialogue manager of its scenario (`scenarios.app.speech.understanding`).
What it should have been understood as is the parser's reading of the words actually said
(with the same gesture), so concept accuracy measures what the recogniser costs the dialogue
manager, not the parser's own limits:

- **word error rate**: word-level edit distance to the reference over the reference's words,
  summed over the recordings of a condition (alphabetic words, normalised like the parser's
  input);
- **concept accuracy**: the share of recordings whose best act (type and slot values) is the
  reference's;
- **N-best oracle accuracy**: the share whose N-best list of acts contains it anywhere;
- **real-time factor**: decoding time over audio time, summed.

The (meant act, heard N-best) pairs are what the simulated users' ``asr`` error model is fitted
on (`scenarios.simulation.asr_model`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from multiprocessing import get_context

import numpy as np

from his.acts import DialogueAct, NBest
from his.lexicon import normalise
from his.manager import DialogueManager
from scenarios.app.speech.audio import read_wav
from scenarios.app.speech.corpus import Recording
from scenarios.app.speech.language import DomainLanguage
from scenarios.app.speech.recognition import (
    LANGUAGE_MODELS,
    Recogniser,
    Recognition,
    RecognitionConfig,
)
from scenarios.app.speech.understanding import understand


@dataclass(frozen=True)
class Trial:
    """One recording recognised with one language model.

    Attributes:
        recording: the recording.
        language_model: ``ontology`` or ``generic``.
        recognition: the recogniser's N-best word strings.
        meant: the parser's reading of the words said (the reference concept).
        heard: the N-best list of acts the manager received.
        word_errors: edit distance between the best word string and the reference.
        words: the reference's word count.
    """

    recording: Recording
    language_model: str
    recognition: Recognition
    meant: DialogueAct
    heard: NBest
    word_errors: int
    words: int

    @property
    def correct(self) -> bool:
        """The best act is the meant one."""
        return self.heard.best == self.meant

    @property
    def in_nbest(self) -> bool:
        """The meant act is somewhere in the N-best list."""
        return self.meant in self.heard.acts()


@dataclass(frozen=True)
class Score:
    """The measures of one condition and language model."""

    condition: str
    language_model: str
    recordings: int
    wer: float
    concept_accuracy: float
    nbest_oracle_accuracy: float
    rtf: float
    median_decode_s: float

    def as_json(self) -> dict[str, object]:
        """The benchmark's JSON line."""
        return {"name": f"speech/{self.language_model}/{self.condition}",
                "median_s": round(self.median_decode_s, 4), "condition": self.condition,
                "language_model": self.language_model, "recordings": self.recordings,
                "wer": round(self.wer, 4), "concept_accuracy": round(self.concept_accuracy, 4),
                "nbest_oracle_accuracy": round(self.nbest_oracle_accuracy, 4),
                "rtf": round(self.rtf, 4)}


def word_errors(reference: Sequence[str], hypothesis: Sequence[str]) -> int:
    """Word-level Levenshtein distance.

    >>> word_errors("bring me the book".split(), "really the book".split())
    2
    """
    previous = list(range(len(hypothesis) + 1))
    for i, ref in enumerate(reference, 1):
        current = [i]
        for j, hyp in enumerate(hypothesis, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1,
                               previous[j - 1] + (ref != hyp)))
        previous = current
    return previous[-1]


def words_of(text: str) -> list[str]:
    """The alphabetic words of a text, normalised like the parser's input."""
    return [w for w in normalise(text) if w.isalpha()]


class Bench:
    """The dialogue managers and recognisers of the corpus's scenarios, built on first use.

    Args:
        language_models: which models to run.
        config: the recognisers' parameters (their ``language_model`` is set per model).
    """

    def __init__(self, language_models: Sequence[str] = LANGUAGE_MODELS,
                 config: RecognitionConfig | None = None) -> None:
        self.language_models = tuple(language_models)
        self.config = config or RecognitionConfig()
        self._managers: dict[str, DialogueManager] = {}
        self._recognisers: dict[tuple[str, str], Recogniser] = {}

    def manager(self, scenario: str) -> DialogueManager:
        """The BA-HDC manager of a scenario's first user, after its events."""
        if scenario not in self._managers:
            from scenarios.app.chat import make_manager
            from scenarios.world.situation import Situation, load_scenario

            situation = Situation(load_scenario(scenario))
            situation.play()
            self._managers[scenario] = make_manager(situation, "ba-hdc")
        return self._managers[scenario]

    def recogniser(self, scenario: str, language_model: str) -> Recogniser:
        """The recogniser of a scenario (the generic one is shared by all)."""
        key = (scenario if language_model == "ontology" else "", language_model)
        if key not in self._recognisers:
            config = replace(self.config, language_model=language_model)
            language = DomainLanguage.of(self.manager(scenario)) \
                if language_model == "ontology" else None
            self._recognisers[key] = Recogniser(language, config)
        return self._recognisers[key]

    def trials(self, recording: Recording) -> list[Trial]:
        """One recording, recognised with every language model."""
        utterance = recording.utterance
        manager = self.manager(utterance.scenario)
        meant = manager.parser.parse(utterance.text, utterance.pointing).best
        reference = words_of(utterance.text)
        audio = read_wav(recording.path)
        found = []
        for model in self.language_models:
            recognition = self.recogniser(utterance.scenario, model).recognise(audio)
            heard = understand(manager.parser, recognition, utterance.pointing)
            found.append(Trial(recording, model, recognition, meant, heard,
                               word_errors(reference, recognition.best.split()),
                               len(reference)))
        return found


def run_trials(recordings: Sequence[Recording], language_models: Sequence[str] = LANGUAGE_MODELS,
               config: RecognitionConfig | None = None, workers: int = 1) -> list[Trial]:
    """Every recording with every language model, in recording order (``workers`` processes
    share the recordings; the results do not depend on how many)."""
    if workers <= 1 or len(recordings) < 2:
        bench = Bench(language_models, config)
        return [t for r in recordings for t in bench.trials(r)]
    chunks = [list(recordings[i::workers]) for i in range(workers)]
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        parts = list(pool.map(_run_chunk, chunks, [tuple(language_models)] * workers,
                              [config] * workers))
    order = {id(r): i for i, r in enumerate(recordings)}
    by_path = {r.path: order[id(r)] for r in recordings}
    return sorted((t for part in parts for t in part),
                  key=lambda t: (by_path[t.recording.path],
                                 language_models.index(t.language_model)))


def _run_chunk(recordings: list[Recording], language_models: tuple[str, ...],
               config: RecognitionConfig | None) -> list[Trial]:
    bench = Bench(language_models, config)
    return [t for r in recordings for t in bench.trials(r)]


def scores(trials: Iterable[Trial]) -> list[Score]:
    """The measures per condition and language model (conditions in first-seen order), and
    over all conditions (``"all"``)."""
    groups: dict[tuple[str, str], list[Trial]] = {}
    for trial in trials:
        groups.setdefault((trial.recording.condition, trial.language_model), []).append(trial)
        groups.setdefault(("all", trial.language_model), []).append(trial)
    return [_score(condition, model, group) for (condition, model), group in groups.items()]


def _score(condition: str, model: str, trials: Sequence[Trial]) -> Score:
    words = sum(t.words for t in trials)
    audio = sum(t.recognition.audio_s for t in trials)
    return Score(condition, model, len(trials),
                 sum(t.word_errors for t in trials) / words if words else float("nan"),
                 float(np.mean([t.correct for t in trials])),
                 float(np.mean([t.in_nbest for t in trials])),
                 sum(t.recognition.elapsed_s for t in trials) / audio if audio else float("nan"),
                 float(np.median([t.recognition.elapsed_s for t in trials])))


def calibration(trials: Sequence[Trial], scales: Sequence[float],
                language_model: str = "ontology") -> dict[float, tuple[float, float]]:
    """How well each score scale turns path scores into confidences: per scale, the mean
    negative log-likelihood of the meant act under the combined N-best list (floored at 1e-6)
    and the concept accuracy. The recordings are not decoded again: the trials' word strings
    and log scores are re-weighted and re-parsed."""
    from scenarios.app.speech.recognition import confidences

    bench = Bench((language_model,))
    mine = [t for t in trials if t.language_model == language_model]
    parses = {}
    for trial in mine:
        parser = bench.manager(trial.recording.utterance.scenario).parser
        for h in trial.recognition.hypotheses:
            key = (trial.recording.utterance.scenario, h.text, trial.recording.utterance.pointing)
            if key not in parses:
                parses[key] = parser.parse(h.text, trial.recording.utterance.pointing)
    found = {}
    for scale in scales:
        losses, right = [], []
        for trial in mine:
            u = trial.recording.utterance
            weights = confidences({h.text: h.log_score for h in trial.recognition.hypotheses},
                                  scale)
            recognition = Recognition(weights, trial.recognition.audio_s, 0.0)
            heard = understand(_Parsed(parses, u.scenario), recognition, u.pointing)
            p = dict((h.act, h.confidence) for h in heard).get(trial.meant, 0.0)
            losses.append(-np.log(max(p, 1e-6)))
            right.append(heard.best == trial.meant)
        found[scale] = (float(np.mean(losses)), float(np.mean(right)))
    return found


class _Parsed:
    """The parses `calibration` made once, served as a parser."""

    def __init__(self, parses: dict, scenario: str) -> None:
        self.parses, self.scenario = parses, scenario

    def parse(self, text: str, pointing: str | None = None) -> NBest:
        return self.parses[(self.scenario, text, pointing)]


def observations(trials: Iterable[Trial], language_model: str = "ontology"
                 ) -> list[tuple[str, DialogueAct, NBest]]:
    """``(condition, meant act, heard N-best)`` of one language model's trials: what the
    ``asr`` error model is fitted on."""
    return [(t.recording.condition, t.meant, t.heard) for t in trials
            if t.language_model == language_model]


__all__ = ["Bench", "Score", "Trial", "calibration", "observations", "run_trials", "scores",
           "word_errors", "words_of"]
