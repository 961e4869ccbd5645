"""Push-to-talk for the service's dialogue sessions: a recording in, the robot's turn out loud.

The page records the user while she holds the talk button and posts the recording as a WAV
file (16-bit PCM, any rate: the recogniser resamples). `SpeechTurns.hear` does with it what
``bahis chat --speech-in`` does with a file: the session's recogniser, whose language model is
generated from the domain (`scenarios.app.speech.language`), gives an N-best list of word
strings with confidences; each is parsed, with the pointing gesture, and the combined N-best
list of acts is the user's turn for the session's dialogue manager. Recognition runs outside
the service's lock (it needs no world), so the other sessions and the stream go on meanwhile;
understanding and the answer run inside it, like a typed turn.

`SpeechTurns.audio` speaks a system turn of a session with espeak-ng into WAV bytes, which the
page plays. Both tools are optional: `SpeechTurns.status` says which are there and, for a
missing one, what to install; a request that needs a missing tool is refused with that line.
"""

from __future__ import annotations

import shutil
import threading
from typing import TYPE_CHECKING, Any

from scenarios.app.serve.service import RequestError, Service, Session

if TYPE_CHECKING:
    from scenarios.app.speech.recognition import Recogniser
    from scenarios.app.speech.turns import Listener

MAX_SECONDS = 30.0
"""The longest recording taken (one utterance; a stuck button should not fill the memory)."""
MAX_BYTES = 8 * 1024 * 1024
"""The largest upload read: 30 s of 16-bit stereo at 48 kHz fits with room to spare."""
VOICE = "en-us"
"""The robot's espeak-ng voice."""
KEPT_RECOGNISERS = 8
"""Recognisers kept (one per user and world step); each holds its decoder and model."""

def recognition_missing() -> str | None:
    """Why the server cannot recognise speech (None: it can)."""
    from scenarios.app.speech.errors import SpeechUnavailable
    from scenarios.app.speech.recognition import pocketsphinx

    try:
        pocketsphinx()
    except SpeechUnavailable:
        return ("the server cannot recognise speech: pocketsphinx is not installed where it "
                "runs (pip install 'bahis[speech]')")
    return None


def synthesis_missing() -> str | None:
    """Why the server cannot speak (None: it can)."""
    from scenarios.app.speech.synthesis import PROGRAM

    if shutil.which(PROGRAM) is None:
        return (f"the server cannot speak: {PROGRAM} is not installed where it runs "
                f"(apt-get install {PROGRAM})")
    return None


class SpeechTurns:
    """The spoken turns of one service's sessions.

    Args:
        service: the service whose sessions listen and speak.
        voice: the espeak-ng voice of the robot.
    """

    def __init__(self, service: Service, voice: str = VOICE) -> None:
        self.service = service
        self.voice = voice
        self._recognisers: dict[tuple[str, int], tuple[Recogniser, threading.Lock]] = {}
        self._build = threading.Lock()

    @staticmethod
    def status() -> dict[str, Any]:
        """``GET /api/speech``: whether recordings can be recognised and turns spoken."""
        listen, speak = recognition_missing(), synthesis_missing()
        return {"recognition": {"available": listen is None, "reason": listen},
                "synthesis": {"available": speak is None, "reason": speak},
                "max_seconds": MAX_SECONDS}

    def _listener(self, session: Session) -> tuple[Listener, threading.Lock]:
        """A listener for the session, and the lock of its decoder. The recogniser is built
        from the manager's language (a fraction of a second to a few seconds) and shared by
        the sessions of the same user in the same world (the same step), whose languages are
        the same; the few most recent are kept."""
        from scenarios.app.speech.errors import SpeechUnavailable
        from scenarios.app.speech.language import DomainLanguage
        from scenarios.app.speech.recognition import Recogniser
        from scenarios.app.speech.turns import Listener

        with self._build:
            with self.service.lock:  # the language reads the knowledge base
                key = (session.user, self.service.situation.step)
                found = self._recognisers.pop(key, None)
                language = DomainLanguage.of(session.manager) if found is None else None
            if found is None:  # the decoder is built outside the lock
                try:
                    found = (Recogniser(language), threading.Lock())
                except SpeechUnavailable as error:
                    raise RequestError(str(error), status=503) from None
            self._recognisers[key] = found  # the most recent last
            while len(self._recognisers) > KEPT_RECOGNISERS:
                self._recognisers.pop(next(iter(self._recognisers)))
        recogniser, decoding = found
        return Listener(session.manager, recogniser=recogniser), decoding

    def hear(self, sid: str, data: bytes, gesture: str | None = None) -> dict[str, Any]:
        """``POST /api/dialogues/{id}/speech``: one recorded user turn, answered.

        Returns:
            ``{"heard": <the user record of chat --json>, "turn": <the robot's turn>,
            "speech": <where its audio is>}``.
        """
        from scenarios.app.speech.audio import wav_audio
        from scenarios.app.speech.errors import SpeechError

        missing = recognition_missing()
        if missing:
            raise RequestError(missing, status=503)
        if not data:
            raise RequestError("speech: empty body (expected a WAV recording)")
        try:
            audio = wav_audio(data, "speech")
        except SpeechError as error:
            raise RequestError(str(error)) from None
        if audio.seconds > MAX_SECONDS:
            raise RequestError(f"speech: the recording is {audio.seconds:.1f} s long, at most "
                               f"{MAX_SECONDS:.0f} s is taken (one utterance)", status=413)
        if audio.seconds < 0.05:
            raise RequestError(f"speech: the recording is {audio.seconds * 1000:.0f} ms long: "
                               "hold the button while speaking")
        session = self.service.live_session(sid)
        self.service.check_gesture(gesture)
        listener, decoding = self._listener(session)
        with decoding:  # a decoder recognises one recording at a time
            recognition = listener.recogniser.recognise(audio)
        with self.service.lock:
            session = self.service.live_session(sid)  # it may have ended meanwhile
            spoken = listener.understood(recognition, f"POST /api/dialogues/{sid}/speech",
                                         gesture)
            heard = dict(spoken.record["user"])  # type: ignore[call-overload]
            turn = self.service.answer(session, spoken.nbest, spoken.text or None, gesture,
                                       heard)
        return {"heard": heard, "turn": turn,
                "speech": f"/api/dialogues/{sid}/turns/{turn['turn']}/audio"}

    def audio(self, sid: str, number: int) -> bytes:
        """``GET /api/dialogues/{id}/turns/{n}/audio``: system turn ``n`` spoken, a WAV file."""
        from scenarios.app.speech.audio import wav_bytes
        from scenarios.app.speech.errors import SpeechError
        from scenarios.app.speech.synthesis import SynthesisConfig, Synthesiser

        missing = synthesis_missing()
        if missing:
            raise RequestError(missing, status=503)
        with self.service.lock:
            session = self.service.session(sid)
            said = [t["system"] for t in session.turns if t["system"]["turn"] == number]
        if not said:
            numbers = ", ".join(str(t["system"]["turn"]) for t in session.turns)
            raise RequestError(f"dialogue {sid} has no system turn {number} (it has "
                               f"{numbers})", status=404)
        try:
            return wav_bytes(Synthesiser(SynthesisConfig(voice=self.voice)).audio(
                said[0]["text"]))
        except SpeechError as error:
            raise RequestError(str(error), status=503) from None


__all__ = ["MAX_BYTES", "MAX_SECONDS", "SpeechTurns", "recognition_missing",
           "synthesis_missing"]
