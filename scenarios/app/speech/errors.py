"""The errors of the speech channel: one-line messages that say what to install or to pass."""

from __future__ import annotations

from ontology.errors import BahisError


class SpeechError(BahisError, RuntimeError):
    """Speech in or out failed: an unreadable recording, a synthesiser that did not run."""


class SpeechUnavailable(SpeechError):
    """A speech tool or an audio device the command needs is not there (pocketsphinx,
    espeak-ng, an input or output device); the message says how to get it or what to use
    instead."""


__all__ = ["SpeechError", "SpeechUnavailable"]
