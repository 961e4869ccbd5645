"""The local process pool and a Ray cluster run the same jobs with the same numbers; Ray stays
an optional dependency, imported only by the ray backend."""

from __future__ import annotations

import subprocess
import sys

import pytest

from scenarios.app.cli import main
from scenarios.backends import Backend, BackendError
from scenarios.experiment.evaluation import EvaluationConfig
from scenarios.experiment.report import evaluation_json
from scenarios.experiment.run import evaluate
from scenarios.simulation.runner import run_simulation

SMALL = EvaluationConfig(seeds=2, test_dialogues=12, error_rates=(0.0, 0.15),
                         sweep_dialogues=4, asr_conditions=(), curve_dialogues=60,
                         curve_points=(0, 60), curve_test_dialogues=4, workers=2, control=False,
                         repair_bonus=10.0)


def _numbers(document: dict) -> dict:
    return {k: v for k, v in document.items() if k != "elapsed_s"}


@pytest.fixture(scope="module")
def ray_head():
    ray = pytest.importorskip("ray", reason='Ray is not installed (pip install "bahis[cluster]")')
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def test_evaluate_on_ray_gives_the_local_pools_json(ray_head):
    local = evaluation_json(evaluate("flat", config=SMALL, progress=False))
    on_ray = evaluation_json(evaluate("flat", config=SMALL, progress=False,
                                      backend=Backend("ray")))
    assert _numbers(on_ray) == _numbers(local)
    assert local["configs"]["BA-LEARNT"]["fb"]["belief_repair"]  # the learnt ones ran too
    # and were trained again with the repair bonus, on both backends
    assert set(local["belief_repair"]["bonus"]["configs"]) == {"LEARNT", "BA-LEARNT"}


def test_simulate_on_ray_gives_the_local_pools_outcomes(ray_head):
    local = run_simulation("flat", "ba-hdc", 30, seed=3, workers=2, progress=False)
    on_ray = run_simulation("flat", "ba-hdc", 30, seed=3, workers=2, progress=False,
                            backend=Backend("ray"))
    assert on_ray.outcomes == local.outcomes
    assert on_ray.as_json() == local.as_json()


def test_importing_bahis_does_not_import_ray():
    code = ("import sys, scenarios.app.cli, scenarios.simulation.runner, "
            "scenarios.experiment.run, scenarios.experiment.sweep; "
            "print('ray' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_without_ray_the_ray_backend_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(BackendError, match=r"pip install \"bahis\[cluster\]\""):
        run_simulation("flat", "hdc", 2, progress=False, backend=Backend("ray"))
    assert main(["simulate", "flat", "--policy", "hdc", "--dialogues", "2", "--backend", "ray",
                 "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bahis[cluster]" in err[0]


def test_bad_backends_are_one_line_errors(capsys):
    with pytest.raises(BackendError, match="did you mean ray"):
        Backend("rya")
    assert main(["simulate", "flat", "--policy", "hdc", "--address", "host:6379",
                 "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["bahis: error: an address ('host:6379') needs the ray backend"]
