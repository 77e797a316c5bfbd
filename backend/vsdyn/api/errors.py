"""Exception handlers: every 4xx answer is an :class:`~vsdyn.api.models.ErrorBody`."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import compile_path

import vsdyn
from vsdyn.api.runner import Busy, CheckFailed, LimitExceeded
from vsdyn.api.storage import NotFound, SchemeMismatch, StaleVersion
from vsdyn.scheme import format_loc, matched_signal_errors

# answers documented on every route that takes a scheme
SCHEME_ERRORS: dict[int | str, dict[str, Any]] = {
    400: {"description": "The body could not be read (e.g. it is not UTF-8)"},
    413: {"description": "Request body over VSDYN_MAX_REQUEST_BYTES"},
    422: {"description": "Wrong shape (names the field), a limit passed, or an invalid scheme"},
    503: {"description": "Busy: the queue is full (VSDYN_MAX_QUEUED_*); see Retry-After"},
}


def field_path(loc: tuple[Any, ...] | list[Any]) -> str:
    """('body', 'devices', 0, 'clutch', 'links') -> 'devices[0].links'."""
    parts = tuple(loc)
    if parts and parts[0] == "body":
        return format_loc(parts[1:]) if len(parts) > 1 else "(body)"
    return ".".join(str(p) for p in parts)


def diagnostics_of_errors(errors: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [
        {"path": e["path"], "device": None, "message": e["msg"], "severity": "error"}
        for e in errors
    ]


def pydantic_errors(raw: Any) -> list[dict[str, Any]]:
    out = []
    for e in matched_signal_errors(list(raw)):
        e = dict(e)
        e.pop("input", None)  # may echo the whole body back
        e.pop("url", None)
        e["path"] = field_path(e.get("loc", ()))
        out.append(jsonable_encoder(e))
    return out


def error_response(
    status: int,
    detail: str | list[dict[str, Any]],
    message: str | None = None,
    diagnostics: list[dict[str, Any]] | None = None,
    headers: Mapping[str, str] | None = None,
) -> JSONResponse:
    body = {
        "detail": detail,
        "message": message if message is not None else (detail if isinstance(detail, str) else ""),
        "diagnostics": diagnostics or [],
    }
    return JSONResponse(body, status_code=status, headers=headers)


async def _validation(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = pydantic_errors(exc.errors())
    first = f"{errors[0]['path']}: {errors[0]['msg']}" if errors else "invalid request"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return error_response(422, errors, first + more, diagnostics_of_errors(errors))


async def _limit(request: Request, exc: Exception) -> JSONResponse:
    return error_response(422, str(exc))


async def _busy(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, Busy)
    return error_response(503, exc.message, headers={"Retry-After": str(exc.retry_after)})


async def _overflow(request: Request, exc: Exception) -> JSONResponse:
    return error_response(422, f"a number is out of range: {exc}")


async def _scheme_invalid(request: Request, exc: Exception) -> JSONResponse:
    diags = [d.to_dict() for d in getattr(exc, "diagnostics", [])]
    return error_response(422, str(exc), diagnostics=diags)


async def _scheme_error(request: Request, exc: Exception) -> JSONResponse:
    return error_response(422, str(exc))


async def _simulation_error(request: Request, exc: Exception) -> JSONResponse:
    return error_response(422, f"the simulation failed: {exc}")


async def _not_found(request: Request, exc: Exception) -> JSONResponse:
    return error_response(404, str(exc))


async def _stale(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StaleVersion)
    return error_response(
        409,
        f"stale version: the scheme was changed meanwhile, the stored version is {exc.current}",
    )


async def _mismatch(request: Request, exc: Exception) -> JSONResponse:
    return error_response(409, str(exc))


async def _http(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StarletteHTTPException)
    headers = dict(exc.headers or {})
    if exc.status_code == 405:
        # Starlette names only the methods of the first route of the path: list them all
        methods = allowed_methods(request.app, request.url.path)
        if methods:
            headers["Allow"] = ", ".join(methods)
    return error_response(exc.status_code, str(exc.detail), headers=headers)


def allowed_methods(app: FastAPI, path: str) -> list[str]:
    """The methods the OpenAPI document gives for the path template that ``path`` matches."""
    table: list[tuple[re.Pattern[str], list[str]]] | None = getattr(app.state, "allow", None)
    if table is None:
        table = []
        for template, ops in app.openapi().get("paths", {}).items():
            regex, _, _ = compile_path(template)
            table.append((regex, sorted(m.upper() for m in ops)))
        app.state.allow = table
    out: set[str] = set()
    for regex, methods in table:
        if regex.match(path):
            out.update(methods)
    return sorted(out)


def install(app: FastAPI) -> None:
    app.add_exception_handler(RequestValidationError, _validation)
    app.add_exception_handler(LimitExceeded, _limit)
    app.add_exception_handler(Busy, _busy)
    app.add_exception_handler(CheckFailed, _limit)
    app.add_exception_handler(OverflowError, _overflow)
    app.add_exception_handler(vsdyn.SchemeInvalid, _scheme_invalid)
    app.add_exception_handler(vsdyn.SchemeError, _scheme_error)
    app.add_exception_handler(vsdyn.SimulationError, _simulation_error)
    app.add_exception_handler(NotFound, _not_found)
    app.add_exception_handler(StaleVersion, _stale)
    app.add_exception_handler(SchemeMismatch, _mismatch)
    app.add_exception_handler(StarletteHTTPException, _http)
