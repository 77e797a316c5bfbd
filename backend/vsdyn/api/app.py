"""The FastAPI application: ``create_app(settings)``."""

from __future__ import annotations

import json
import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException
from fastapi.responses import FileResponse, RedirectResponse, Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

import vsdyn
from vsdyn.api import errors
from vsdyn.api.checks import shared_pool
from vsdyn.api.routes import (
    analysis,
    examples,
    health,
    runs,
    schemes,
    simulate,
    stream,
    studies,
)
from vsdyn.api.runner import Runner
from vsdyn.api.security import SecurityMiddleware
from vsdyn.api.settings import Settings
from vsdyn.api.storage import Storage
from vsdyn.api.studies import StudyManager
from vsdyn.api.study_storage import StudyStore
from vsdyn.examples import load_example

DESCRIPTION = """\
Simulation of drivetrains (variable-structure dynamics by the method of internal moments).

Schemes follow the interchange format `vsdyn.scheme/1`. Streaming results:
`WebSocket /api/simulate/ws` (see docs/api.md). Limits are set by `VSDYN_*` environment
variables; a request over a limit is answered with 413 (body size) or 422 naming the limit.
"""


def _too_large_detail(size: int, limit: int, more: bool) -> str:
    return (
        f"request body of {size}{'+' if more else ''} bytes exceeds the limit of {limit} bytes "
        "(VSDYN_MAX_REQUEST_BYTES)"
    )


class _TooLarge(HTTPException):
    """Raised from ``receive``: an HTTPException, so FastAPI's body reader passes it on and
    the app's handler answers 413."""

    def __init__(self, size: int, limit: int) -> None:
        super().__init__(413, _too_large_detail(size, limit, True))


class BodyLimitMiddleware:
    """413 with a JSON message naming the limit for an HTTP body over ``max_bytes``."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.max_bytes
        for key, value in scope.get("headers", []):
            if key == b"content-length":
                try:
                    size = int(value)
                except ValueError:
                    size = 0
                if size > limit:
                    await self._reject(send, size)
                    return
        received = 0
        started = False

        async def limited_receive() -> Message:
            nonlocal received
            msg = await receive()
            if msg["type"] == "http.request":
                received += len(msg.get("body", b""))
                if received > limit:
                    raise _TooLarge(received, limit)
            return msg

        async def tracking_send(msg: Message) -> None:
            nonlocal started
            if msg["type"] == "http.response.start":
                started = True
            await send(msg)

        try:
            await self.app(scope, limited_receive, tracking_send)
        except _TooLarge:
            if started:
                raise
            await self._reject(send, received)

    async def _reject(self, send: Send, size: int) -> None:
        detail = _too_large_detail(size, self.max_bytes, False)
        body = json.dumps({"detail": detail, "message": detail, "diagnostics": []}).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 413,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})


def _warmup() -> None:
    """Compile and load the solver's kernels before the first request needs them: a run
    whose clutches lock and unlock calls every compiled entry point (the Python switching
    logic's too), so no request compiles one later."""
    try:
        vsdyn.simulate(load_example("case3"))
    except Exception:  # never let a warm-up problem stop the service
        pass


def create_app(settings: Settings | None = None) -> FastAPI:
    """The application with its own storage and run limiter, configured by ``settings``."""
    settings = settings or Settings()
    storage = Storage(settings.database_path())
    study_store = StudyStore(storage)
    manager = StudyManager(settings, study_store)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if settings.warmup:
            threading.Thread(target=_warmup, name="vsdyn-warmup", daemon=True).start()
            if settings.check_workers == "process":
                pool = shared_pool(max(1, settings.max_concurrent_checks))
                threading.Thread(target=pool.warm, name="vsdyn-check-warmup", daemon=True).start()
        manager.resume()  # studies a previous run of the service left unfinished
        try:
            yield
        finally:
            manager.close()
            storage.close()

    app = FastAPI(
        title="VSDyn",
        version=vsdyn.__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.storage = storage
    app.state.runner = Runner(settings)
    app.state.study_store = study_store
    app.state.study_manager = manager
    errors.install(app)
    for module in (health, examples, analysis, simulate, stream, schemes, runs, studies):
        app.include_router(module.router)
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_request_bytes)
    # added last: the outermost, so that a refused request reaches nothing else
    app.add_middleware(
        SecurityMiddleware,
        allowed_hosts=settings.host_allowlist(),
        api_token=settings.api_token,
        csp=settings.csp,
    )
    _frontend(app, settings.static_dir)
    return app


def _frontend(app: FastAPI, static_dir: Path | None) -> None:
    """Serve the built frontend at / with an SPA fallback, or redirect / to the API docs."""
    if static_dir is None or not (static_dir / "index.html").is_file():

        @app.get("/", include_in_schema=False)
        def root() -> Response:
            return RedirectResponse("/docs")

        return

    root_dir = static_dir.resolve()

    @app.get("/{path:path}", include_in_schema=False)
    def spa(path: str) -> Any:
        if path == "api" or path.startswith("api/"):
            raise HTTPException(404, f"no API route /{path}")
        try:
            target = (root_dir / path).resolve()
            if path and target.is_file() and target.is_relative_to(root_dir):
                return FileResponse(target)
        except (ValueError, OSError):  # e.g. /%00 (embedded null byte), a name too long
            raise HTTPException(404, "no such file") from None
        return FileResponse(root_dir / "index.html")
