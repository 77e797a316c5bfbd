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
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from starlette.requests import Request
from starlette.responses import Response

Path = tuple[str | int, ...]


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


def _parse_float(text: str) -> float | _NonFinite:
    x = float(text)
    return x if math.isfinite(x) else _NonFinite(text)


def _has_surrogate(s: str) -> bool:
    if s.isascii():
        return False
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def strict_loads(data: str | bytes, max_depth: int) -> Any:
    """``json.loads`` that refuses non-finite numbers, lone surrogates and deep nesting.

    Raises ``json.JSONDecodeError`` for text that is not JSON, :class:`JSONRejected` for the rest.
    """
    try:
        obj = json.loads(data, parse_constant=_NonFinite, parse_float=_parse_float)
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


def _max_depth(request: Request) -> int:
    settings = getattr(request.app.state, "settings", None)
    return int(getattr(settings, "max_json_depth", 32))


class StrictRoute(APIRoute):
    """Parses the JSON body with :func:`strict_loads` before FastAPI reads it (from the cache)."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()

        async def strict_handler(request: Request) -> Response:
            if request.method not in ("GET", "HEAD", "OPTIONS", "DELETE") and _is_json(
                request.headers.get("content-type")
            ):
                body = await request.body()
                if body:
                    try:
                        request._json = strict_loads(body, _max_depth(request))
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
            return await handler(request)

        return strict_handler
