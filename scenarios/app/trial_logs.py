"""The logs of trials with people (``bahis serve --trial --log DIR``) and ``bahis trials DIR``.

A trial log is a JSON-lines file: one line per finished trial, in the record format of
``bahis simulate --log`` (the task, every turn, the execution, ``success``, ``length``,
``reward``, ``end``, ``repaired``), with what only a trial has: the ``configuration`` the
participant talked to (hidden from her), her ``participant`` id, her ``answer`` to the end
question ("was the task completed?", ``"yes"`` or ``"no"``) as ``perceived_success``, and when
the trial started and finished. ``success`` is the judged success: the robot executed exactly
the task's command.

Lines are appended by `append_record`: one ``write`` of the whole line to a file opened for
appending, under an exclusive lock, then ``fsync``; a line a crash cut short (the file does not
end with a newline) is cut off before the next line is written, so a crash never corrupts the
lines written before it, and never the next one.

`trials_metrics` turns the logs into the metrics of the experiment (CLASSIC, FB and ALL, with
the 95% intervals of `scenarios.simulation.metrics.summarise`) per configuration, once with the
judged success and once with the perceived one; `trials_table` prints them in the study's
Table 7.1 shape (`scenarios.simulation.metrics.study_table`), the perceived success rate beside
the judged one.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ontology.errors import BahisError
from scenarios.simulation.metrics import (
    KINDS,
    KindMetrics,
    Outcome,
    RewardConfig,
    study_table,
    summarise,
)

LOG_NAME = "trials.jsonl"
"""The file ``bahis serve --trial --log DIR`` appends to, in DIR."""
ANSWERS = ("yes", "no")


class TrialLogError(BahisError, ValueError):
    """A trial log that cannot be read: the message names the file and line."""


@dataclass(frozen=True)
class TrialRecord:
    """One logged trial, as `trials_metrics` needs it.

    Attributes:
        configuration: the configuration she talked to (``HDC``, ``BA-HDC``...).
        judged: the outcome with the judged success (the right command executed).
        perceived: the same outcome with her answer as the success (its reward with it).
        where: ``file:line`` of the record.
    """

    configuration: str
    judged: Outcome
    perceived: Outcome
    where: str


def append_record(path: Path, record: Mapping[str, Any]) -> None:
    """Append one record as a JSON line (see the module docstring: append-safe)."""
    data = (json.dumps(record, ensure_ascii=False) + "\n").encode("utf-8")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        size = os.fstat(fd).st_size
        if size and os.pread(fd, 1, size - 1) != b"\n":  # a line a crash cut short
            whole = os.pread(fd, size, 0)
            os.ftruncate(fd, whole.rfind(b"\n") + 1)
        view = memoryview(data)
        while view:
            written = os.write(fd, view)
            view = view[written:]
        os.fsync(fd)
    finally:
        os.close(fd)  # releases the lock


def _records(path: Path) -> Iterator[tuple[int, dict[str, Any]]]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise TrialLogError(f"{path}: not UTF-8 text ({error.reason})") from None
    except OSError as error:
        raise TrialLogError(f"{path}: cannot read ({error.strerror})") from None
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise TrialLogError(f"{path}:{number}: not a JSON line ({error.msg})") from None
        if not isinstance(record, dict):
            raise TrialLogError(f"{path}:{number}: expected a JSON object, got "
                                f"{type(record).__name__}")
        yield number, record


def _field(record: Mapping[str, Any], key: str, kind: type | tuple[type, ...], what: str,
           where: str) -> Any:
    value = record.get(key)
    if isinstance(value, bool) and kind is not bool:
        value = None  # true/false is not a number here
    if not isinstance(value, kind):
        got = "nothing" if key not in record else json.dumps(value)[:40]
        raise TrialLogError(f"{where}: field {key!r}: expected {what}, got {got}")
    return value


def _record(record: Mapping[str, Any], where: str, reward: RewardConfig) -> TrialRecord:
    configuration = _field(record, "configuration", str, "a configuration name", where)
    task = _field(record, "task", dict, "the task object", where)
    kind = task.get("kind")
    if kind not in ("classic", "fb"):
        raise TrialLogError(f"{where}: field 'task.kind': expected classic or fb, got "
                            f"{json.dumps(kind)[:40]}")
    success = _field(record, "success", bool, "true or false (judged success)", where)
    answer = _field(record, "answer", str, "yes or no", where)
    if answer not in ANSWERS:
        raise TrialLogError(f"{where}: field 'answer': expected yes or no, got {answer!r}")
    perceived = _field(record, "perceived_success", bool, "true or false", where)
    if perceived != (answer == "yes"):
        raise TrialLogError(f"{where}: field 'perceived_success': {perceived} contradicts the "
                            f"answer {answer!r}")
    length = _field(record, "length", int, "a number of system turns", where)
    if length < 0:
        raise TrialLogError(f"{where}: field 'length': expected a number of system turns, got "
                            f"{length}")
    value = float(_field(record, "reward", (int, float), "a number", where))
    end = _field(record, "end", str, "how the dialogue ended", where)
    index = _field(record, "index", int, "the trial's index", where)
    repaired = record.get("repaired")
    judged = Outcome(index, kind, success, length, value, end, str(record.get("participant")
                     or ""), str(task.get("id", "")),
                     repaired if isinstance(repaired, bool) else None)
    # the same dialogue, scored with her answer as the success
    perceived_reward = value + reward.success_reward * (int(perceived) - int(success))
    return TrialRecord(configuration, judged,
                       replace(judged, success=perceived, reward=perceived_reward), where)


def log_files(directory: str | Path) -> list[Path]:
    """The trial logs of a directory: its ``*.jsonl`` files, by name."""
    folder = Path(directory)
    if not folder.is_dir():
        raise TrialLogError(f"{folder}: no such directory (the --log DIR of bahis serve --trial)")
    files = sorted(p for p in folder.glob("*.jsonl") if p.is_file())
    if not files:
        raise TrialLogError(f"{folder}: no trial logs in it (*.jsonl files)")
    return files


def read_file(path: Path, reward: RewardConfig | None = None) -> list[TrialRecord]:
    """The records of one log, checked (`TrialLogError` names the file and line)."""
    reward = reward or RewardConfig()
    return [_record(record, f"{path}:{number}", reward) for number, record in _records(path)]


def read_trials(directory: str | Path, reward: RewardConfig | None = None
                ) -> list[TrialRecord]:
    """Every record of every log of a directory."""
    return [r for path in log_files(directory) for r in read_file(path, reward)]


def logged_seeds(path: Path) -> set[int]:
    """The schedule seeds the records of one log were drawn with (empty: no record yet)."""
    if not path.exists():
        return set()
    return {int(record["seed"]) for _, record in _records(path)
            if isinstance(record.get("seed"), int)}


@dataclass(frozen=True)
class TrialMetrics:
    """The metrics of one configuration's trials: judged and perceived, per task kind."""

    judged: dict[str, KindMetrics]
    perceived: dict[str, KindMetrics]
    agreement: float

    def as_json(self) -> dict[str, object]:
        """``{kind: {"dialogues", "avg_reward", "length", "success_rate",
        "perceived_avg_reward", "perceived_success_rate"}}`` (``[mean, lo, hi]`` each), and
        ``agreement``: the share of trials whose answer is the judged success."""
        document: dict[str, object] = {}
        for kind in KINDS:
            judged, perceived = self.judged[kind], self.perceived[kind]
            table = judged.as_table()
            document[kind] = {"dialogues": judged.dialogues,
                              "avg_reward": table["avg_reward"], "length": table["length"],
                              "success_rate": table["success_rate"],
                              "perceived_avg_reward": perceived.avg_reward.as_list(),
                              "perceived_success_rate": perceived.success_rate.as_list()}
        document["agreement"] = round(self.agreement, 4)
        return document


def trials_metrics(records: Sequence[TrialRecord], order: Sequence[str] = ()
                   ) -> dict[str, TrialMetrics]:
    """Configuration -> its metrics; configurations in ``order`` first, then the others."""
    names = [n for n in order if any(r.configuration == n for r in records)]
    names += sorted({r.configuration for r in records} - set(names))
    result = {}
    for name in names:
        mine = [r for r in records if r.configuration == name]
        agree = sum(r.judged.success == r.perceived.success for r in mine) / len(mine)
        result[name] = TrialMetrics(summarise([r.judged for r in mine]),
                                    summarise([r.perceived for r in mine]), agree)
    return result


def trials_table(metrics: Mapping[str, TrialMetrics]) -> str:
    """The study's Table 7.1 shape: ``R / len / succ / perc`` per configuration (perc: the
    perceived success rate), the 95% intervals below each row."""
    return study_table({n: m.judged for n, m in metrics.items()},
                       perceived={n: m.perceived for n, m in metrics.items()})


def trials_document(records: Sequence[TrialRecord], metrics: Mapping[str, TrialMetrics],
                    files: Sequence[Path]) -> dict[str, object]:
    """The ``bahis trials --json`` document."""
    from scenarios.experiment.report import clean_json

    return {"trials": len(records), "files": [str(f) for f in files],
            "by_task": {kind: sum(1 for r in records if r.judged.kind == kind)
                        for kind in ("classic", "fb")},
            "configurations": {n: clean_json(m.as_json()) for n, m in metrics.items()}}


__all__ = [
    "ANSWERS",
    "LOG_NAME",
    "TrialLogError",
    "TrialMetrics",
    "TrialRecord",
    "append_record",
    "log_files",
    "logged_seeds",
    "read_file",
    "read_trials",
    "trials_document",
    "trials_metrics",
    "trials_table",
]
