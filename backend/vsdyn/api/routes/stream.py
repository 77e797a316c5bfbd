"""WebSocket /api/simulate/ws: the result in chunks while the solver runs.

Protocol (JSON text messages):

client -> server, first: ``{"scheme": {...}, "scheme_id": optional int, "rows_format":
optional "json" | "f32" | "f64"}``; any time later: ``{"type": "cancel"}``.

server -> client, in order: ``header`` (series names, t_end, rows_format), then ``rows``,
``event`` and ``progress`` messages, and last ``summary`` (status, message, summary, events,
run_id); or ``error`` (message, diagnostics) and the socket is closed.

``rows_format`` (negotiated by the client; "json" by default): with "f32" or "f64" every
``rows`` message is a binary frame instead of JSON text — little-endian float32 / float64,
row-major, one row per output time: the time, then one value per series in the header's order;
a value that JSON sends as null (not finite) is NaN. The other messages stay JSON text.
"""

from __future__ import annotations

import json
import math
import threading
import time
from typing import Any

import anyio
import anyio.from_thread
import anyio.to_thread
import numpy as np
from anyio.streams.memory import MemoryObjectReceiveStream, MemoryObjectSendStream
from fastapi import APIRouter, WebSocket
from pydantic import ValidationError
from starlette.websockets import WebSocketState

import vsdyn
from vsdyn.api.deps import runner_of, settings_of, storage_of
from vsdyn.api.models import MAX_ID
from vsdyn.api.routes.simulate import result_data
from vsdyn.api.runner import (
    Busy,
    CheckFailed,
    LimitExceeded,
    check_counts,
    check_limits,
    check_result_size,
    clean_json,
    result_values,
)
from vsdyn.api.settings import Settings
from vsdyn.api.storage import NotFound, SchemeMismatch
from vsdyn.api.strict import JSONRejected, format_path, strict_loads
from vsdyn.result import StepInfo
from vsdyn.scheme import Scheme, validation_messages

router = APIRouter()

Message = dict[str, Any]
FIRST_CHUNK_ROWS = 20
MAX_ROWS = 2000
# messages that may wait for the client; the solver thread waits when the queue is full
QUEUE_MESSAGES = 8
# kinds of message dropped once the client has cancelled: it waits only for the summary
DROPPED_AFTER_CANCEL = ("rows", "progress", "event")
# how the rows go out (the first message's optional "rows_format"): JSON text, or binary frames
# of little-endian floats (one row: the time, then the series in the header's order)
ROWS_FORMATS: dict[str, str | None] = {"json": None, "f32": "<f4", "f64": "<f8"}


class _BadRequest(Exception):
    def __init__(self, message: str, diagnostics: list[dict[str, Any]] | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.diagnostics = diagnostics or []


def _rows_json(rows: np.ndarray[Any, Any]) -> list[list[float | None]]:
    if np.isfinite(rows).all():
        out: list[list[float | None]] = rows.tolist()
        return out
    return [[v if math.isfinite(v) else None for v in row] for row in rows.tolist()]


def rows_frame(time_: np.ndarray[Any, Any], rows: np.ndarray[Any, Any], dtype: str) -> bytes:
    """The binary ``rows`` message: per row the time then the values, as ``dtype`` (``<f4`` or
    ``<f8``); what is not finite (null in JSON, or beyond float32's range) is NaN."""
    block = np.empty((len(time_), 1 + rows.shape[1]), dtype=dtype)
    with np.errstate(over="ignore", invalid="ignore"):
        block[:, 0] = time_
        block[:, 1:] = rows
    block[~np.isfinite(block)] = np.nan
    return block.tobytes()


class _Batcher:
    """Runs in the solver's thread: collects rows and events and sends them at most every
    ``interval`` seconds, the first time ``interval`` after the run started; a run done
    sooner sends everything with its summary. Each send is a hop to the event loop, which
    then encodes and sends while the solver goes on: a live slider's 10 ms run spent more
    time on three such hops than on solving."""

    def __init__(
        self,
        out: MemoryObjectSendStream[Message],
        interval: float,
        timeout: float,
        dtype: str | None = None,
    ) -> None:
        self.out = out
        self.dtype = dtype  # binary rows as this numpy dtype, or None for JSON
        self.interval = interval
        self.timeout = timeout
        self.times: list[np.ndarray[Any, Any]] = []
        self.rows: list[np.ndarray[Any, Any]] = []
        self.ready: list[Message] = []  # rows and events in order, not sent yet
        self.started = time.monotonic()
        self.last_send: float | None = None
        self.rows_sent = False
        self.t = 0.0
        self.t_end = 0.0
        self.broken = False

    async def _send(self, msgs: list[Message]) -> None:
        for msg in msgs:
            with anyio.fail_after(self.timeout):
                await self.out.send(msg)

    def _push(self, msgs: list[Message]) -> None:
        # blocks while the queue to the client is full: the solver runs no further ahead
        # of the client than QUEUE_MESSAGES, so a cancel takes effect at once; but never
        # longer than VSDYN_WS_SEND_TIMEOUT: a client that reads nothing loses its run.
        # The messages of one send go in one hop to the event loop
        if self.broken or not msgs:
            return
        try:
            anyio.from_thread.run(self._send, msgs)
        except (anyio.BrokenResourceError, anyio.ClosedResourceError, TimeoutError):
            self.broken = True
        except RuntimeError:  # the event loop is gone (shutdown)
            self.broken = True

    def _rows_messages(self) -> list[Message]:
        msgs: list[Message] = []
        if not self.times:
            return msgs
        t = np.concatenate(self.times)
        r = np.vstack(self.rows) if len(self.rows) > 1 else self.rows[0]
        self.times, self.rows = [], []
        # the very first message is kept small, so that it is encoded and sent at once;
        # the others hold at most MAX_ROWS rows, so a backlog stays small
        first = MAX_ROWS if self.rows_sent else FIRST_CHUNK_ROWS
        self.rows_sent = True
        cuts = [0, *range(min(first, len(t)), len(t), MAX_ROWS), len(t)]
        for a, b in zip(cuts, cuts[1:], strict=False):
            if self.dtype is not None:
                msgs.append({"type": "rows", "frame": rows_frame(t[a:b], r[a:b], self.dtype)})
                continue
            msgs.append(
                {
                    "type": "rows",
                    "time": _rows_json(t[None, a:b])[0],
                    "rows": _rows_json(r[a:b]),
                }
            )
        return msgs

    def pending_messages(self) -> list[Message]:
        """What is not sent yet, in order, and the progress."""
        msgs = self.ready + self._rows_messages()
        self.ready = []
        msgs.append({"type": "progress", "t": self.t, "t_end": self.t_end})
        return msgs

    def on_step(self, info: StepInfo) -> bool | None:
        if self.broken:
            return False
        self.t, self.t_end = float(info.t), float(info.t_end)
        if len(info.time):
            self.times.append(np.asarray(info.time, dtype=float))
            self.rows.append(np.asarray(info.rows, dtype=float).reshape(len(info.time), -1))
        if info.events:  # after the rows before them
            self.ready += self._rows_messages()
            self.ready += [{"type": "event", **ev.to_dict()} for ev in info.events]
        now = time.monotonic()
        last = self.started if self.last_send is None else self.last_send
        due = now - last >= self.interval or sum(len(x) for x in self.times) >= MAX_ROWS
        if due:
            self._push(self.pending_messages())
            self.last_send = now
        return False if self.broken else None


def _parse_first(data: str | bytes, settings: Settings) -> tuple[Scheme, int | None, str]:
    max_bytes, max_depth = settings.max_request_bytes, settings.max_json_depth
    size = len(data.encode("utf-8", "surrogatepass")) if isinstance(data, str) else len(data)
    if size > max_bytes:
        raise _BadRequest(
            f"message of {size} bytes exceeds the limit of {max_bytes} bytes "
            "(VSDYN_MAX_REQUEST_BYTES)"
        )
    try:
        msg = strict_loads(data, max_depth)
    except json.JSONDecodeError as exc:
        raise _BadRequest(
            f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from exc
    except JSONRejected as exc:
        path = format_path(exc.path)
        raise _BadRequest(
            f"{path}: {exc.message}",
            [{"path": path, "device": None, "message": exc.message, "severity": "error"}],
        ) from exc
    if not isinstance(msg, dict) or "scheme" not in msg:
        raise _BadRequest('the first message must be {"scheme": {...}, "scheme_id": optional}')
    sid = msg.get("scheme_id")
    if sid is not None and (
        isinstance(sid, bool) or not isinstance(sid, int) or not 1 <= sid <= MAX_ID
    ):
        raise _BadRequest("scheme_id: must be a positive integer or null")
    fmt = msg.get("rows_format", "json")
    if not isinstance(fmt, str) or fmt not in ROWS_FORMATS:
        raise _BadRequest(f"rows_format: must be one of {', '.join(map(repr, ROWS_FORMATS))}")
    check_counts(msg, settings)  # before the model is built
    try:
        scheme = Scheme.model_validate(msg["scheme"])
    except RecursionError as exc:
        raise _BadRequest("scheme: nested too deeply (VSDYN_MAX_JSON_DEPTH)") from exc
    except ValidationError as exc:
        diags = [
            {"path": p, "device": None, "message": m, "severity": "error"}
            for p, m in validation_messages(exc)
        ]
        raise _BadRequest(f"{diags[0]['path']}: {diags[0]['message']}", diags) from exc
    return scheme, sid, fmt


@router.websocket("/api/simulate/ws")
async def simulate_ws(ws: WebSocket) -> None:
    settings, storage, runner = settings_of(ws), storage_of(ws), runner_of(ws)
    await ws.accept()

    async def send(msg: Message) -> bool:
        """Send, within VSDYN_WS_SEND_TIMEOUT; a client that does not read loses its
        connection (the transport is aborted), and its run stops."""
        try:
            with anyio.fail_after(settings.ws_send_timeout):
                frame = msg.get("frame")
                if isinstance(frame, bytes):
                    await ws.send_bytes(frame)
                else:
                    await ws.send_text(json.dumps(msg, allow_nan=False))
            return True
        except TimeoutError:
            _abort(ws)
            return False
        except Exception:  # the client went away
            return False

    async def fail(message: str, diagnostics: list[dict[str, Any]] | None = None) -> None:
        await send({"type": "error", "message": message, "diagnostics": diagnostics or []})
        await _close(ws, 1008)

    started = time.monotonic()
    first: dict[str, Any] | None = None
    with anyio.move_on_after(settings.header_timeout):  # an idle socket is no free connection
        first = dict(await ws.receive())
    if first is None:
        await fail(f"no first message within {settings.header_timeout:g} s (VSDYN_HEADER_TIMEOUT)")
        return
    if first["type"] == "websocket.disconnect":
        return
    data: str | bytes | None = first.get("text")
    if data is None:
        data = first.get("bytes") or b""
    version: int | None = None
    unstored = ""
    rows_format = "json"
    try:
        scheme, scheme_id, rows_format = _parse_first(data, settings)
        check_limits(scheme, settings)
        runner.ensure_run_capacity()
        if scheme_id is not None:
            try:
                version = await anyio.to_thread.run_sync(
                    storage.matching_version, scheme_id, scheme.to_dict()
                )
            except SchemeMismatch as exc:
                # the editor runs its unsaved edits of a saved scheme: run, but store nothing
                unstored = f"not stored: {exc}"
                scheme_id = None
        names, warnings = await runner.check("validation", "prepare", scheme)
        check_result_size(scheme, len(names), settings, streamed=True)
        if scheme_id is not None and result_values(scheme, len(names)) > settings.max_result_values:
            unstored = (
                f"not stored: the result is over the limit of {settings.max_result_values} "
                "numbers for a stored run (VSDYN_MAX_RESULT_VALUES)"
            )
            scheme_id = None
    except _BadRequest as exc:
        await fail(exc.message, exc.diagnostics)
        return
    except vsdyn.SchemeInvalid as exc:
        await fail(str(exc), _diags(exc))
        return
    except NotFound as exc:
        await fail(f"scheme_id: {exc}")
        return
    except Busy as exc:
        await fail(f"{exc.message} (retry after {exc.retry_after} s)")
        return
    except (LimitExceeded, CheckFailed, vsdyn.SchemeError, SchemeMismatch, OverflowError) as exc:
        await fail(str(exc))
        return
    except Exception as exc:  # never a dropped connection without a word
        await fail(f"the request could not be handled: {type(exc).__name__}: {exc}")
        return
    spent = time.monotonic() - started

    header = {"type": "header", "series": names, "t_end": scheme.simulation.t_end}
    if rows_format != "json":  # JSON clients see the header they always saw
        header["rows_format"] = rows_format
    if not await send(header):
        return

    out: MemoryObjectSendStream[Message]
    inbox: MemoryObjectReceiveStream[Message]
    out, inbox = anyio.create_memory_object_stream[Message](QUEUE_MESSAGES)
    stop = threading.Event()
    batcher = _Batcher(
        out, settings.stream_interval, settings.ws_send_timeout, ROWS_FORMATS[rows_format]
    )
    recv_scope = anyio.CancelScope()

    async def receiver() -> None:
        with recv_scope:
            while True:
                msg = await ws.receive()
                if msg["type"] == "websocket.disconnect":
                    stop.set()
                    return
                try:
                    data = json.loads(msg.get("text") or "null")
                except json.JSONDecodeError:
                    continue
                if isinstance(data, dict) and data.get("type") == "cancel":
                    stop.set()

    async def producer() -> None:
        final: Message
        try:
            result = await runner.run(
                scheme, on_step=batcher.on_step, stop=stop, spent=spent, warnings=warnings
            )
            # the series went out in the rows messages: no copy of them as lists here
            final = {
                "type": "summary",
                "status": result.status,
                "message": result.message,
                "summary": clean_json(result.summary),
                "events": clean_json([e.to_dict() for e in result.events]),
            }
            if scheme_id is not None:
                data = await anyio.to_thread.run_sync(result_data, result)
                note = ""
                try:
                    run = await anyio.to_thread.run_sync(storage.add_run, scheme_id, data, version)
                    final["run_id"] = run.id
                except LookupError:
                    note = f"not stored: scheme {scheme_id} was deleted"
                except SchemeMismatch as exc:
                    note = f"not stored: {exc}"
                if note:
                    final["message"] = (final["message"] + "; " if final["message"] else "") + note
            if unstored:
                final["message"] = (final["message"] + "; " if final["message"] else "") + unstored
            msgs = batcher.pending_messages() + [final]
        except vsdyn.SchemeInvalid as exc:
            msgs = [{"type": "error", "message": str(exc), "diagnostics": _diags(exc)}]
        except (vsdyn.SimulationError, vsdyn.SchemeError) as exc:
            msgs = [
                {"type": "error", "message": f"the simulation failed: {exc}", "diagnostics": []}
            ]
        except Busy as exc:
            msgs = [{"type": "error", "message": exc.message, "diagnostics": []}]
        try:
            for m in msgs:
                await out.send(m)
        except (anyio.BrokenResourceError, anyio.ClosedResourceError):
            pass
        finally:
            out.close()

    ok = True
    async with anyio.create_task_group() as tg:
        tg.start_soon(receiver)
        tg.start_soon(producer)
        async with inbox:
            async for msg in inbox:
                if stop.is_set() and msg["type"] in DROPPED_AFTER_CANCEL:
                    continue
                if not await send(msg):
                    ok = False
                    stop.set()
                    break
        recv_scope.cancel()
    if ok:
        await _close(ws, 1000)


def _abort(ws: WebSocket) -> None:
    """Drop the connection at once, without a closing handshake that a client that reads
    nothing would never complete. Needs the server's transport (uvicorn); elsewhere the
    connection is closed when the handler returns."""
    raw = ws.scope.get("vsdyn.raw_send")  # the server's own send (SecurityMiddleware)
    protocol = getattr(raw, "__self__", None)  # uvicorn's protocol object
    transport = getattr(protocol, "transport", None)
    abort = getattr(transport, "abort", None)
    if callable(abort):
        abort()


def _diags(exc: Exception) -> list[dict[str, Any]]:
    return [d.to_dict() for d in getattr(exc, "diagnostics", [])]


async def _close(ws: WebSocket, code: int) -> None:
    if ws.application_state != WebSocketState.DISCONNECTED:
        try:
            await ws.close(code)
        except Exception:
            pass
