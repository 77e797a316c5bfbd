"""Strict JSON for request bodies and WebSocket messages.

Python's ``json`` accepts ``NaN``, ``Infinity`` and ``-Infinity``, reads ``1e999`` as
infinity, gives lone surrogates (``"\\ud800"``) as strings that cannot be stored or encoded,
and recurses without bound. :func:`strict_loads` refuses all of these with
:class:`JSONRejected`, which names the place (``devices[0].capacity``) and, for the nesting
depth, the setting ``VSDYN_MAX_JSON_DEPTH``.

:class:`StrictRoute` makes every FastAPI route parse its JSON body this way; a refusal is a
422 like any other field error.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Coroutine
from typing import Any

import anyio
import anyio.to_thread
import numpy as np
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from starlette.requests import Request
from starlette.responses import Response

from vsdyn.api.runner import check_counts

Path = tuple[str | int, ...]
OFFLOAD_BYTES = 64 * 1024  # larger bodies are parsed in a worker thread
# routes that queue for a check (and a run): refused with 503 before their body is parsed
GATED = frozenset({"/api/validate", "/api/srm", "/api/gears", "/api/simulate"})


class JSONRejected(ValueError):
    def __init__(self, path: Path, message: str) -> None:
        self.path = path
        self.message = message
        super().__init__(f"{format_path(path)}: {message}")


class _NonFinite:
    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text


def format_path(path: Path) -> str:
    """('devices', 0, 'links', 1) -> 'devices[0].links[1]'; () -> '(body)'."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(body)"


def _has_surrogate(s: str) -> bool:
    if s.isascii():
        return False
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


# what may make a lone surrogate: a \uD800-\uDFFF escape, or its CESU-8 bytes
_SURROGATE = re.compile(rb"\\u[dD][89a-fA-F]|\xed[\xa0-\xbf]")
# an exponent of 3 digits or more: the number may overflow to infinity
_BIG_EXPONENT = re.compile(rb"[eE][+-]?\d{3}")


def scan(raw: bytes) -> tuple[int, int]:
    """(deepest nesting of arrays and objects, longest run of digits) of JSON text, without
    parsing it: a few vector passes over the bytes."""
    text = raw.replace(b"\\\\", b"").replace(b'\\"', b"")  # escaped quotes are no quotes
    a = np.frombuffer(text, dtype=np.uint8)
    if not a.size:
        return 0, 0
    outside = (np.cumsum(a == 34, dtype=np.int32) & 1) == 0  # after an even number of quotes
    opens = (a == 91) | (a == 123)
    closes = (a == 93) | (a == 125)
    step = (opens & outside).astype(np.int32) - (closes & outside).astype(np.int32)
    depth = int(np.cumsum(step, dtype=np.int32).max(initial=0))
    digit = (a - np.uint8(48)) < 10
    count = np.cumsum(digit, dtype=np.int32)
    run = count - np.maximum.accumulate(np.where(digit, 0, count))
    return depth, int(run.max(initial=0))


def strict_loads(data: str | bytes, max_depth: int) -> Any:
    """``json.loads`` that refuses non-finite numbers, lone surrogates and deep nesting.

    Raises ``json.JSONDecodeError`` for text that is not JSON, :class:`JSONRejected` for the rest.
    The cost over ``json.loads`` is a few regular-expression scans of the text: the parsed value
    is walked only when the text may hold a bad value, to name its place.
    """
    raw = data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data
    depth, digits = scan(raw)
    if depth > max_depth:
        raise JSONRejected(
            (), f"nested deeper than the limit of {max_depth} (VSDYN_MAX_JSON_DEPTH)"
        )
    bad: list[bool] = []

    def constant(text: str) -> _NonFinite:
        bad.append(True)
        return _NonFinite(text)

    def big_float(text: str) -> float | _NonFinite:
        x = float(text)
        if math.isfinite(x):
            return x
        bad.append(True)
        return _NonFinite(text)

    hooks: dict[str, Any] = {"parse_constant": constant}
    if digits >= 300 or _BIG_EXPONENT.search(raw):
        hooks["parse_float"] = big_float
    try:
        obj = json.loads(raw, **hooks)
    except RecursionError as exc:
        raise JSONRejected(
            (), f"nested deeper than the limit of {max_depth} (VSDYN_MAX_JSON_DEPTH)"
        ) from exc
    except UnicodeDecodeError as exc:
        raise JSONRejected((), f"not UTF-8 text: {exc.reason}") from exc
    except json.JSONDecodeError:
        raise
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise JSONRejected((), f"unreadable number: {exc}") from exc
    if bad or _SURROGATE.search(raw):
        check(obj, max_depth)
    return obj


def check(obj: Any, max_depth: int) -> None:
    """Walk the parsed value (iteratively: no recursion limit) and refuse what JSON cannot be."""
    stack: list[tuple[Any, Path]] = [(obj, ())]
    while stack:
        value, path = stack.pop()
        if isinstance(value, _NonFinite):
            raise JSONRejected(path, f"{value.text} is not a finite number (only finite numbers)")
        if isinstance(value, str):
            if _has_surrogate(value):
                raise JSONRejected(path, "the text holds a lone surrogate (not valid Unicode)")
            continue
        if isinstance(value, dict | list):
            if len(path) >= max_depth:
                raise JSONRejected(
                    path, f"nested deeper than the limit of {max_depth} (VSDYN_MAX_JSON_DEPTH)"
                )
            if isinstance(value, dict):
                for k, v in value.items():
                    if _has_surrogate(k):
                        raise JSONRejected(path, "a key holds a lone surrogate")
                    stack.append((v, (*path, k)))
            else:
                stack.extend((v, (*path, i)) for i, v in enumerate(value))


def _is_json(content_type: str | None) -> bool:
    if not content_type:
        return True  # FastAPI reads a body without content type as JSON unless strict
    main = content_type.split(";", 1)[0].strip().lower()
    return main == "application/json" or (
        main.startswith("application/") and main.endswith("+json")
    )


def _parse_limiter(request: Request) -> anyio.CapacityLimiter:
    """Two large bodies parsed at once: parsing holds the GIL, and the event loop must get it."""
    state = request.app.state
    limiter: anyio.CapacityLimiter | None = getattr(state, "parse_limiter", None)
    if limiter is None:
        limiter = state.parse_limiter = anyio.CapacityLimiter(2)
    return limiter


def _settings(request: Request) -> Any:
    return getattr(request.app.state, "settings", None)


class StrictRoute(APIRoute):
    """Parses the JSON body with :func:`strict_loads` before FastAPI reads it (from the cache)."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()

        gated = self.path in GATED

        async def strict_handler(request: Request) -> Response:
            if gated:  # a full queue is answered before the body is read and parsed
                runner = getattr(request.app.state, "runner", None)
                if runner is not None:
                    runner.ensure_check_capacity()
                    if self.path == "/api/simulate":
                        runner.ensure_run_capacity()
            if request.method not in ("GET", "HEAD", "OPTIONS", "DELETE") and _is_json(
                request.headers.get("content-type")
            ):
                body = await request.body()
                if body:
                    settings = _settings(request)
                    try:
                        if len(body) > OFFLOAD_BYTES:  # not on the event loop
                            request._json = await anyio.to_thread.run_sync(
                                strict_loads,
                                body,
                                settings.max_json_depth,
                                limiter=_parse_limiter(request),
                            )
                        else:
                            request._json = strict_loads(body, settings.max_json_depth)
                    except JSONRejected as exc:
                        raise RequestValidationError(
                            [
                                {
                                    "type": "json_invalid",
                                    "loc": ("body", *exc.path),
                                    "msg": exc.message,
                                    "input": None,
                                }
                            ]
                        ) from exc
                    except json.JSONDecodeError:
                        pass  # FastAPI answers it (422 json_invalid with the position)
                    else:  # before the models are built (that is the costly part)
                        if len(body) > OFFLOAD_BYTES:
                            await anyio.to_thread.run_sync(
                                check_counts,
                                request._json,
                                settings,
                                limiter=_parse_limiter(request),
                            )
                        else:
                            check_counts(request._json, settings)
            return await handler(request)

        return strict_handler
