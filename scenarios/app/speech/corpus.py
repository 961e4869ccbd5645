"""A measured speech corpus: what the users of a domain say, spoken by espeak-ng.

The utterances are generated, never written down: the simulated users of a scenario
(`scenarios.simulation`) talk to the dialogue manager in words through a perfect channel, and
every distinct thing they say is an utterance (requests, answers, corrections, acceptances),
with the gesture that went with it. Callers add their own sentences (the study's, a test's).
Each utterance is spoken by every voice at every speed, then kept clean and mixed with white
noise at each signal-to-noise ratio (`scenarios.app.speech.audio.mix_noise`), seeded per
recording, so the same configuration always gives the same files.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scenarios.app.speech.audio import mix_noise, write_wav
from scenarios.app.speech.errors import SpeechError
from scenarios.app.speech.synthesis import SynthesisConfig, Synthesiser

CLEAN = "clean"


def condition_name(snr_db: float | None) -> str:
    """``"clean"``, or ``"snr20"`` for noise at 20 dB.

    >>> condition_name(None), condition_name(10.0)
    ('clean', 'snr10')
    """
    return CLEAN if snr_db is None else f"snr{snr_db:g}"


@dataclass(frozen=True)
class Utterance:
    """One thing a user says.

    Attributes:
        scenario: the scenario it is said in (a bundled name or a path).
        text: the words.
        pointing: the individual she points at while saying it, if any.
    """

    scenario: str
    text: str
    pointing: str | None = None


@dataclass(frozen=True)
class CorpusConfig:
    """How the corpus is spoken.

    Attributes:
        voices: espeak-ng voices (at least one).
        speeds: words per minute (at least one).
        snr_db: the noise conditions, None for clean.
        seed: the noise's seed.
    """

    voices: tuple[str, ...] = ("en-us", "en-gb", "en-us+f3")
    speeds: tuple[int, ...] = (140, 180)
    snr_db: tuple[float | None, ...] = (None, 20.0, 10.0)
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.voices or not self.speeds or not self.snr_db:
            raise SpeechError("CorpusConfig needs at least one voice, speed and condition")

    @property
    def conditions(self) -> tuple[str, ...]:
        """The condition names, in order."""
        return tuple(condition_name(s) for s in self.snr_db)


@dataclass(frozen=True)
class Recording:
    """One recording of the corpus.

    Attributes:
        utterance: what is said.
        voice, speed: how.
        condition: ``clean`` or ``snrN``.
        path: the WAV file.
    """

    utterance: Utterance
    voice: str
    speed: int
    condition: str
    path: Path

    def as_json(self) -> dict[str, object]:
        """One line of the corpus manifest."""
        u = self.utterance
        return {"scenario": u.scenario, "text": u.text, "pointing": u.pointing,
                "voice": self.voice, "speed": self.speed, "condition": self.condition,
                "path": str(self.path)}


def dialogue_utterances(scenario: str, dialogues: int = 40, seed: int = 0,
                        limit: int | None = None) -> list[Utterance]:
    """The distinct utterances of ``dialogues`` simulated dialogues (all six test users, a
    perfect channel), in the order first said; at most ``limit``."""
    from scenarios.simulation.runner import SimulationConfig, read_log, run_simulation

    found: dict[tuple[str, str | None], None] = {}
    with tempfile.TemporaryDirectory(prefix="bahis-corpus-") as work:
        log = Path(work, "dialogues.jsonl")
        run_simulation(scenario, "ba-hdc", dialogues, error_rate=0.0, seed=seed, workers=1,
                       progress=False, config=SimulationConfig(text=True), log_path=log)
        for record in read_log(log):
            for turn in record["turns"]:
                said = turn.get("user")
                if said and said.get("text"):
                    words = " ".join(w for w in str(said["text"]).split() if not w.startswith("@"))
                    found.setdefault((words, said.get("pointing")), None)
    utterances = [Utterance(scenario, text, pointing) for text, pointing in found if text]
    return utterances[:limit] if limit is not None else utterances


def render(utterances: Sequence[Utterance], config: CorpusConfig, out_dir: str | Path
           ) -> list[Recording]:
    """Speak every utterance in every voice, speed and condition into ``out_dir`` (WAV files
    and ``corpus.jsonl``, one line per recording).

    Raises:
        SpeechUnavailable: espeak-ng is not installed.
    """
    out = Path(out_dir)
    recordings: list[Recording] = []
    for voice in config.voices:
        for speed in config.speeds:
            speaker = Synthesiser(SynthesisConfig(voice, speed))
            for index, utterance in enumerate(utterances):
                clean = speaker.audio(utterance.text)
                for number, snr in enumerate(config.snr_db):
                    condition = condition_name(snr)
                    audio = clean
                    if snr is not None:
                        rng = np.random.default_rng([config.seed, index, speed, number,
                                                     *map(ord, voice)])
                        audio = mix_noise(clean, snr, rng)
                    path = out / f"{index:03d}-{_safe(voice)}-{speed}-{condition}.wav"
                    write_wav(path, audio)
                    recordings.append(Recording(utterance, voice, speed, condition, path))
    write_manifest(out / "corpus.jsonl", recordings)
    return recordings


def write_manifest(path: Path, recordings: Iterable[Recording]) -> Path:
    """The corpus's recordings, one JSON line each."""
    from scenarios.files import atomic_write_text

    return atomic_write_text(path, "".join(json.dumps(r.as_json(), ensure_ascii=False) + "\n"
                                           for r in recordings))


def _safe(voice: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in voice)


__all__ = ["CLEAN", "CorpusConfig", "Recording", "Utterance", "condition_name",
           "dialogue_utterances", "render", "write_manifest"]
