"""Benchmark of the speech channel: the ontology language model against pocketsphinx's generic one.

The corpus is generated: the study's false-belief utterances ("bring me the book on my bedside
table", "ok, bring it to me") and what the simulated users of the flat and of the kitchen
example say in 40 dialogues each (the first ``--per-scenario`` distinct utterances), spoken by
espeak-ng in three voices at two speeds, clean and with white noise at 20 and 10 dB SNR. Every
recording is recognised with both language models in the same run and understood by the
scenario's dialogue manager.

Prints one JSON line per condition and language model::

    {"name": "speech/ontology/clean", "median_s": ..., "wer": ..., "concept_accuracy": ...,
     "nbest_oracle_accuracy": ..., "rtf": ..., "recordings": ...}

then ``speech/confidence`` lines (the mean confidence of the best word string beside how often
it is exactly right), ``speech/score_scale`` lines (the mean negative log-likelihood of the
meant act and the concept accuracy with each score scale, the recorded N-best lists re-weighted:
how the recogniser's default was chosen) and a final ``speech/checks`` line:
the ontology model beats the generic one on concept accuracy in every condition, and its
real-time factor is below 0.5. ``--write-model [FILE]`` fits the simulated users' ``asr`` error
model on the ontology model's recordings and writes it (default: the file shipped in
scenarios/data, which is how that file was made).

Usage: ``python benchmarks/bench_speech.py [--per-scenario N] [--workers W] [--write-model [FILE]]``
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from scenarios.app.speech.corpus import CorpusConfig, Utterance, dialogue_utterances, render
from scenarios.app.speech.measure import (
    calibration,
    observations,
    run_trials,
    scores,
    words_of,
)
from scenarios.simulation.asr_model import bundled_path, fit

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("flat", str(ROOT / "examples" / "kitchen.yaml"))
SCALES = (10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0)
"""Score scales tried on the recorded N-best lists (the recogniser's default is one of them)."""
STUDY = (Utterance("flat", "bring me the book on my bedside table"),
         Utterance("flat", "ok, bring it to me"))


def corpus_utterances(per_scenario: int, dialogues: int = 40) -> list[Utterance]:
    """The study's utterances and the simulated users' of each scenario."""
    found = list(STUDY)
    for scenario in SCENARIOS:
        found += [u for u in dialogue_utterances(scenario, dialogues, limit=per_scenario + 2)
                  if u not in found][:per_scenario]
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-scenario", type=int, default=10,
                        help="simulated users' utterances per scenario (default 10)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--write-model", nargs="?", const=str(bundled_path()), metavar="FILE",
                        help="fit the asr error model and write it (default: the shipped file)")
    args = parser.parse_args()
    config = CorpusConfig()
    with tempfile.TemporaryDirectory(prefix="bahis-bench-speech-") as work:
        start = time.perf_counter()
        utterances = corpus_utterances(args.per_scenario)
        recordings = render(utterances, config, work)
        rendered = time.perf_counter() - start
        trials = run_trials(recordings, workers=args.workers)
    measured = scores(trials)
    for score in measured:
        print(json.dumps(score.as_json()), flush=True)
    for model in ("ontology", "generic"):
        mine = [t for t in trials if t.language_model == model]
        exact = [t.recognition.best.split() == words_of(t.recording.utterance.text) for t in mine]
        top = [t.recognition.hypotheses[0].confidence if t.recognition.hypotheses else 0.0
               for t in mine]
        print(json.dumps({"name": f"speech/confidence/{model}",
                          "mean_top_confidence": round(float(np.mean(top)), 4),
                          "top_string_exact": round(float(np.mean(exact)), 4)}), flush=True)
    for scale, (nll, accuracy) in calibration(trials, SCALES).items():
        print(json.dumps({"name": "speech/score_scale", "score_scale": scale,
                          "meant_act_nll": round(nll, 4), "concept_accuracy": round(accuracy, 4)}),
              flush=True)
    by_key = {(s.condition, s.language_model): s for s in measured}
    conditions = [*config.conditions, "all"]
    beats = {c: by_key[(c, "ontology")].concept_accuracy > by_key[(c, "generic")].concept_accuracy
             for c in conditions}
    rtf_ok = all(by_key[(c, "ontology")].rtf < 0.5 for c in conditions)
    checks = {"name": "speech/checks", "ontology_beats_generic_on_concepts": beats,
              "ontology_rtf_below_0.5": rtf_ok, "recordings": len(recordings),
              "utterances": len(utterances), "voices": list(config.voices),
              "speeds": list(config.speeds), "conditions": list(config.conditions),
              "render_s": round(rendered, 1), "elapsed_s": round(time.perf_counter() - start, 1)}
    print(json.dumps(checks), flush=True)
    if args.write_model:
        source = (f"bahis benchmarks/bench_speech.py --per-scenario {args.per_scenario}: "
                  f"{len(utterances)} utterances (flat, kitchen) x {len(config.voices)} voices x "
                  f"{len(config.speeds)} speeds x conditions {', '.join(config.conditions)}; "
                  "ontology language model")
        path = fit(observations(trials, "ontology"), source).save(args.write_model)
        print(json.dumps({"name": "speech/asr_error_model", "file": str(path)}), flush=True)
    return 0 if all(beats.values()) and rtf_ok else 1


if __name__ == "__main__":
    sys.exit(main())
