"""The measured ``asr`` error model: counted from observations, saved, loaded, drawn from."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sim_world import played_flat

from his.acts import DialogueAct, NBest
from his.taskmodel import TaskModel
from scenarios.app.cli import main
from scenarios.simulation.asr_model import (
    AsrModelError,
    bundled_path,
    confusion_kind,
    fit,
    load_asr_model,
)
from scenarios.simulation.channel import Channel, ChannelConfig

BOOK = DialogueAct.parse("inform(task=BringTask,type=Book)")
BALL = DialogueAct.parse("inform(task=BringTask,type=Ball)")
YES = DialogueAct.parse("affirm()")


def observations():
    wrong = NBest([(BALL, 0.7), (BOOK, 0.3)])
    return [("clean", BOOK, NBest.of(BOOK)), ("clean", BOOK, wrong), ("clean", YES, NBest.of(YES)),
            ("snr10", YES, NBest.of("null()")), ("snr10", BOOK, wrong)]


def test_confusions_are_counted_per_condition_and_pooled():
    model = fit(observations(), "test")
    clean, pooled = model.condition("clean"), model.condition("all")
    assert clean.recordings == 3 and pooled.recordings == 5
    assert clean.correct["inform/2"] == (1, 2) and clean.error_rate == pytest.approx(1 / 3)
    assert clean.values == {"type": {"Book": {"Ball": 1}}}
    assert pooled.kinds == {"value": 2, "null": 1}
    assert clean.rank == (0, 1, 0, 0, 0)  # the meant act was second
    assert clean.lengths_wrong == (0, 1, 0, 0, 0)
    assert confusion_kind(YES, DialogueAct.parse("negate()")) == "type"
    assert confusion_kind(BOOK, DialogueAct.parse("inform(type=Book)")) == "drop"
    with pytest.raises(KeyError, match="did you mean clean"):
        model.condition("claen")


def test_a_saved_model_loads_back_equal(tmp_path):
    model = fit(observations(), "test")
    assert load_asr_model(model.save(tmp_path / "m.json")) == model


@pytest.mark.parametrize("content, message", [
    (None, "cannot read the asr error model"),
    ("{not json", "not an asr error model \\(line 1"),
    ('{"format": "other"}', "expected format"),
    ('{"format": "bahis-asr-error-model", "version": 99}', "version 99"),
    ('{"format": "bahis-asr-error-model", "version": 1, "conditions": {"x": {}}}',
     "malformed asr error model"),
])
def test_a_missing_or_corrupt_file_is_a_one_line_error(tmp_path, content, message):
    path = tmp_path / "m.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(AsrModelError, match=message) as raised:
        load_asr_model(path)
    assert str(path) in str(raised.value) and "\n" not in str(raised.value)


def test_the_shipped_model_is_measured_on_every_condition():
    model = load_asr_model()
    assert {"clean", "snr20", "snr10", "all"} <= set(model.conditions)
    assert "bench_speech.py" in model.source
    assert 0.0 < model.condition("all").error_rate < 1.0


def test_the_asr_channel_draws_valid_nbest_lists_reproducibly(tmp_path):
    kb = played_flat().kb
    path = fit(observations(), "test").save(tmp_path / "m.json")
    config = ChannelConfig(error_model="asr", error_model_file=str(path), asr_condition="clean")
    channel = Channel(TaskModel.from_kb(kb, kb.domain), kb, config)
    draws = [channel.speech(BOOK, np.random.default_rng(seed)) for seed in range(200)]
    again = [channel.speech(BOOK, np.random.default_rng(seed)) for seed in range(200)]
    assert draws == again
    assert all(1 <= len(d) <= 5 and sum(c for _, c in d) == pytest.approx(1.0) for d in draws)
    wrong = [d[0][0] for d in draws if d[0][0] != BOOK]
    assert 0.3 < len(wrong) / len(draws) < 0.7  # measured: 1 of 2 informs wrong
    assert BALL in wrong  # the measured value confusion


def test_simulate_with_the_asr_model_and_a_corrupt_file(capsys, tmp_path):
    code = main(["simulate", "flat", "--policy", "ba-hdc", "--dialogues", "12", "--workers",
                 "1", "--error-model", "asr", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["dialogues"] == 12 and out["error_model"]["model"] == "asr"
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    code = main(["simulate", "flat", "--policy", "hdc", "--dialogues", "2", "--error-model",
                 "asr", "--error-model-file", str(bad)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and f"{bad}: not an asr error model" in err
    assert bundled_path().name == "asr_error_model.json"
