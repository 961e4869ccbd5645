"""What the speech tests share: skip marks with their reason, and the played scenarios."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[4]
KITCHEN = str(ROOT / "examples" / "kitchen.yaml")

needs_espeak = pytest.mark.skipif(
    shutil.which("espeak-ng") is None,
    reason="espeak-ng is not installed (apt-get install espeak-ng; .ci/run installs it)")
needs_pocketsphinx = pytest.mark.skipif(
    importlib.util.find_spec("pocketsphinx") is None,
    reason="pocketsphinx is not installed (pip install 'bahis[speech]')")
needs_speech = [needs_espeak, needs_pocketsphinx]


def manager(scenario: str = "flat", policy: str = "ba-hdc"):
    """A fresh BA-HDC manager of a played scenario's first user."""
    from scenarios.app.chat import make_manager
    from scenarios.world.situation import Situation, load_scenario

    situation = Situation(load_scenario(scenario))
    situation.play()
    return make_manager(situation, policy)
