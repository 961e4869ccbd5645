"""The HTTP face of a `Service`: a Starlette application (the JSON API, the SPARQL endpoint,
the event stream and the page).

Handlers are coroutines that read the request and hand the work to a worker thread
(``run_in_threadpool``), where the service's lock serialises it: the event loop never waits
for the reasoner, so the stream and other readers stay responsive. Every error is one line of
JSON, ``{"error": "..."}``, with a 4xx status (5xx only for a dialogue session that crashed).
"""

from __future__ import annotations

import asyncio
import hmac
import json
from collections.abc import AsyncIterator, Awaitable, Callable
from importlib import resources
from typing import TYPE_CHECKING, Any
from urllib.parse import parse_qs

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from ontology.errors import BahisError, UnknownNameError
from scenarios.app.serve.service import EXPORT_FORMATS, RequestError, Service
from scenarios.app.serve.sparql import check_query, results_json
from scenarios.app.serve.speech import MAX_BYTES, SpeechTurns

if TYPE_CHECKING:
    from scenarios.app.serve.trials import Trials

STREAM_QUEUE = 1000
"""Events kept for a slow stream reader; past that its stream ends (it reconnects)."""
KEEPALIVE_S = 15.0
"""A comment line on an idle stream this often, so proxies and clients keep it open."""
SPARQL_JSON = "application/sparql-results+json"
WAV_TYPES = ("audio/wav", "audio/x-wav", "audio/wave", "audio/vnd.wave",
             "application/octet-stream")

Handler = Callable[[Request], Awaitable[Response]]


def _error(message: str, status: int) -> JSONResponse:
    return JSONResponse({"error": " ".join(str(message).split())}, status_code=status)


def _static_dir() -> str:
    return str(resources.files("scenarios.app.serve") / "static")


class Web:
    """Routes of one service; ``token``: the bearer token writes need (None: no check)."""

    def __init__(self, service: Service, token: str | None = None) -> None:
        self.service = service
        self.token = token
        self.speech = SpeechTurns(service)
        self._streams: set[Callable[[], None]] = set()
        self._loop: asyncio.AbstractEventLoop | None = None

    def end_streams(self) -> None:
        """Ends every open event stream (the server is stopping); safe from any thread and
        from a signal handler."""
        if self._loop is not None and self._streams:
            self._loop.call_soon_threadsafe(self._end_all)

    def _end_all(self) -> None:
        for end in list(self._streams):
            end()

    # ------------------------------------------------------------------ plumbing
    def _authorised(self, request: Request) -> None:
        if self.token is None:
            return
        given = request.headers.get("authorization", "")
        scheme, _, value = given.partition(" ")
        if scheme.lower() != "bearer" or not hmac.compare_digest(value.strip().encode(),
                                                                 self.token.encode()):
            raise RequestError("this request changes state: send 'Authorization: Bearer TOKEN' "
                               "with the server's --token", status=401)

    @staticmethod
    async def _json(request: Request) -> Any:
        body = await request.body()
        if not body.strip():
            raise RequestError("request body: empty (expected a JSON object)")
        try:
            return json.loads(body)
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            raise RequestError(f"request body: invalid JSON ({error})") from None

    def guard(self, handler: Handler) -> Handler:
        """Turns the service's errors into one-line JSON answers."""

        async def guarded(request: Request) -> Response:
            try:
                return await handler(request)
            except RequestError as error:
                return _error(str(error), error.status)
            except UnknownNameError as error:
                return _error(str(error), 404)
            except BahisError as error:
                return _error(str(error), 400)

        return guarded

    def write(self, handler: Callable[[Any, Request], Any]) -> Handler:
        """A state-changing JSON endpoint: token, body, then the service in a worker thread."""

        async def endpoint(request: Request) -> Response:
            self._authorised(request)
            document = await self._json(request)
            return JSONResponse(await run_in_threadpool(handler, document, request))

        return self.guard(endpoint)

    def read(self, handler: Callable[[Request], Any]) -> Handler:
        """A read-only JSON endpoint."""

        async def endpoint(request: Request) -> Response:
            return JSONResponse(await run_in_threadpool(handler, request))

        return self.guard(endpoint)

    # ------------------------------------------------------------------ SPARQL
    async def sparql(self, request: Request) -> Response:
        """``GET /api/sparql?query=...``; ``POST`` a form (``query=``) or
        ``application/sparql-query``; any update is 403."""
        if request.method == "GET":
            if "update" in request.query_params:
                raise RequestError("sparql: SPARQL Update is refused: this endpoint is "
                                   "read-only", status=403)
            query = request.query_params.get("query")
        else:
            kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
            if kind == "application/sparql-update":
                raise RequestError("sparql: SPARQL Update is refused: this endpoint is "
                                   "read-only", status=403)
            if kind == "application/x-www-form-urlencoded":
                # parsed here: Starlette's form parser needs python-multipart
                form = parse_qs((await request.body()).decode("utf-8", errors="replace"))
                if "update" in form:
                    raise RequestError("sparql: SPARQL Update is refused: this endpoint is "
                                       "read-only", status=403)
                query = form["query"][0] if "query" in form else None
            elif kind in ("application/sparql-query", "text/plain", ""):
                query = (await request.body()).decode("utf-8", errors="replace")
            else:
                raise RequestError(f"sparql: unsupported content type {kind!r} (send "
                                   "application/sparql-query or a form with query=)",
                                   status=415)
        if query is None:
            raise RequestError("sparql: missing the query parameter")
        check_query(query)
        result = await run_in_threadpool(self.service.sparql, query)
        return JSONResponse(results_json(result), media_type=SPARQL_JSON)

    # ------------------------------------------------------------------ speech
    async def hear(self, request: Request) -> Response:
        """``POST /api/dialogues/{id}/speech``: a WAV recording of the user's turn
        (``?gesture=ID`` points); answered with what was heard and the robot's turn."""
        self._authorised(request)
        kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if kind not in WAV_TYPES:
            raise RequestError(f"speech: unsupported content type {kind!r} (send the "
                               "recording as audio/wav)", status=415)
        declared = request.headers.get("content-length", "")
        if declared.isdigit() and int(declared) > MAX_BYTES:
            raise RequestError(f"speech: the recording is {int(declared)} bytes, at most "
                               f"{MAX_BYTES} are taken (one utterance)", status=413)
        data = bytearray()
        async for chunk in request.stream():
            data += chunk
            if len(data) > MAX_BYTES:
                raise RequestError(f"speech: the recording is over {MAX_BYTES} bytes (one "
                                   "utterance)", status=413)
        sid = request.path_params["sid"]
        gesture = request.query_params.get("gesture") or None
        return JSONResponse(await run_in_threadpool(self.speech.hear, sid, bytes(data), gesture))

    async def spoken(self, request: Request) -> Response:
        """``GET /api/dialogues/{id}/turns/{n}/audio``: a system turn spoken (WAV)."""
        number = request.path_params["n"]
        if not number.isdigit():
            raise RequestError(f"audio: the turn number must be a positive integer, got "
                               f"{number!r}")
        data = await run_in_threadpool(self.speech.audio, request.path_params["sid"],
                                       int(number))
        return Response(data, media_type="audio/wav", headers={"Cache-Control": "no-store"})

    # ------------------------------------------------------------------ the stream
    async def stream(self, request: Request) -> Response:
        """``GET /api/stream``: Server-Sent Events (``?limit=N`` ends after N events)."""
        limit_text = request.query_params.get("limit")
        limit = None
        if limit_text is not None:
            if not limit_text.isdigit() or int(limit_text) < 1:
                raise RequestError(f"stream: limit must be a positive integer, got "
                                   f"{limit_text!r}")
            limit = int(limit_text)
        loop = self._loop = asyncio.get_running_loop()
        queue: asyncio.Queue[tuple[str, dict[str, Any]] | None] = asyncio.Queue(STREAM_QUEUE)

        def put(item: tuple[str, dict[str, Any]] | None) -> None:
            try:
                queue.put_nowait(item)
            except asyncio.QueueFull:
                stop()
                queue._queue.clear()  # type: ignore[attr-defined]  # make room for the end
                queue.put_nowait(None)

        def listener(kind: str, data: dict[str, Any]) -> None:
            try:
                loop.call_soon_threadsafe(put, (kind, data))
            except RuntimeError:  # the loop is closed: this reader is gone
                stop()

        unlisten = self.service.listen(listener)

        def stop() -> None:
            unlisten()
            self._streams.discard(end)

        def end() -> None:
            stop()
            queue._queue.clear()  # type: ignore[attr-defined]  # the end goes first
            queue.put_nowait(("end", {}))

        self._streams.add(end)
        return StreamingResponse(self._events(request, queue, stop, limit),
                                 media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache",
                                          "X-Accel-Buffering": "no"})

    @staticmethod
    async def _events(request: Request,
                      queue: asyncio.Queue[tuple[str, dict[str, Any]] | None],
                      stop: Callable[[], None], limit: int | None) -> AsyncIterator[str]:
        sent = 0
        try:
            yield ": bahis event stream\n\n"
            while limit is None or sent < limit:
                try:
                    item = await asyncio.wait_for(queue.get(), KEEPALIVE_S)
                except TimeoutError:
                    if await request.is_disconnected():
                        return
                    yield ": keepalive\n\n"
                    continue
                if item is None:
                    yield "event: overflow\ndata: {}\n\n"
                    return
                kind, data = item
                if kind == "end":
                    return
                sent += 1
                yield f"id: {sent}\nevent: {kind}\ndata: {json.dumps(data)}\n\n"
        finally:
            stop()

    # ------------------------------------------------------------------ routes
    def routes(self) -> list[Route | Mount]:
        """The application's routes."""
        service = self.service

        def agent(request: Request, required: bool = False) -> str | None:
            value = request.query_params.get("agent")
            if required and not value:
                raise RequestError("missing the agent parameter (a human's id)")
            return value or None

        async def page(request: Request) -> Response:
            return FileResponse(f"{_static_dir()}/index.html")

        def flag(request: Request, name: str) -> bool:
            value = request.query_params.get(name, "false").lower()
            if value not in ("true", "false", "1", "0"):
                raise RequestError(f"{name}: expected true or false, got {value!r}")
            return value in ("true", "1")

        async def export(request: Request) -> Response:
            fmt = request.query_params.get("format", "trig")
            data = await run_in_threadpool(service.export, fmt)
            return Response(data, media_type=EXPORT_FORMATS[fmt])

        async def dialogue(request: Request) -> Response:
            sid = request.path_params["sid"]
            return JSONResponse(await run_in_threadpool(lambda: service.session(sid).as_json()))

        return [
            Route("/", page),
            Route("/api/agents", self.read(lambda r: service.agents())),
            Route("/api/world", self.read(lambda r: service.world(agent(r)))),
            Route("/api/facts", self.read(lambda r: service.facts(agent(r)))),
            Route("/api/divergence", self.read(lambda r: service.divergence(agent(r)))),
            Route("/api/beliefs", self.read(lambda r: service.beliefs(str(agent(r, True))))),
            Route("/api/provenance", self.read(lambda r: service.provenance(
                str(agent(r, True)), r.query_params.get("subject") or None,
                flag(r, "inferred")))),
            Route("/api/export", self.guard(export)),
            Route("/api/sparql", self.guard(self.sparql), methods=["GET", "POST"]),
            Route("/api/perception", self.write(lambda d, r: service.perceive(d)),
                  methods=["POST"]),
            Route("/api/events", self.write(lambda d, r: service.event(d)), methods=["POST"]),
            Route("/api/play", self.write(lambda d, r: service.play(d)), methods=["POST"]),
            Route("/api/dialogues", self.read(lambda r: service.dialogues()), methods=["GET"]),
            Route("/api/dialogues", self.write(lambda d, r: service.open_dialogue(d)),
                  methods=["POST"], name="open_dialogue"),
            Route("/api/dialogues/{sid}", self.guard(dialogue), methods=["GET"]),
            Route("/api/dialogues/{sid}/turns",
                  self.write(lambda d, r: service.turn(r.path_params["sid"], d)),
                  methods=["POST"]),
            Route("/api/dialogues/{sid}/speech", self.guard(self.hear), methods=["POST"]),
            Route("/api/dialogues/{sid}/turns/{n}/audio", self.guard(self.spoken),
                  methods=["GET"]),
            Route("/api/speech", self.read(lambda r: self.speech.status())),
            Route("/api/stream", self.guard(self.stream)),
            Mount("/static", StaticFiles(directory=_static_dir()), name="static"),
        ]


def make_app(service: Service, token: str | None = None, trials: Trials | None = None
             ) -> Starlette:
    """The ASGI application serving ``service`` (writes need ``token`` when one is given);
    with ``trials``, the trial page at ``/`` and the ``/api/trials`` endpoints."""

    async def http_error(request: Request, error: Exception) -> Response:
        status = error.status_code if isinstance(error, HTTPException) else 500
        detail = error.detail if isinstance(error, HTTPException) else "internal error"
        return _error(f"{request.method} {request.url.path}: {detail}", status)

    web = Web(service, token)
    routes = web.routes()
    if trials is not None:
        from scenarios.app.serve.trials import trial_routes

        routes = [*trial_routes(web, trials), *routes]  # its page first: it answers "/"
    app = Starlette(routes=routes, exception_handlers={HTTPException: http_error})
    app.state.service = service
    app.state.web = web
    return app
