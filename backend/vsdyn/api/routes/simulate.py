"""POST /api/simulate: the whole result at once."""

from __future__ import annotations

import json
import math
import threading
import time
from typing import Annotated, Any

import anyio
import numpy as np
from fastapi import APIRouter, Body, Depends, Query, Request
from fastapi.responses import Response
from starlette.concurrency import run_in_threadpool

from vsdyn.api.deps import get_runner, get_settings, get_storage, scheme_examples
from vsdyn.api.errors import SCHEME_ERRORS
from vsdyn.api.models import MAX_ID, ErrorBody, SimulationResult
from vsdyn.api.runner import (
    Runner,
    check_limits,
    check_result_size,
    clean_json,
)
from vsdyn.api.settings import Settings
from vsdyn.api.storage import SchemeMismatch, Storage
from vsdyn.api.strict import StrictRoute
from vsdyn.result import Result
from vsdyn.scheme import Scheme

router = APIRouter(tags=["simulation"], route_class=StrictRoute)


def result_data(result: Result) -> dict[str, Any]:
    """``Result.to_dict()`` made strict JSON (no NaN or infinity anywhere)."""
    data = result.to_dict()
    data["time"] = clean_json(data["time"])
    data["events"] = clean_json(data["events"])
    data["summary"] = clean_json(data["summary"])
    return data


@router.post(
    "/api/simulate",
    response_model=SimulationResult,
    summary="Run a simulation and answer with the whole result",
    description=(
        "Runs in a worker thread, at most VSDYN_MAX_CONCURRENT_RUNS at once. A run past "
        "VSDYN_MAX_WALL_TIME is stopped and answered with status 'stopped' and a message. "
        "With `scheme_id` the run is stored under that saved scheme and `run_id` is set; "
        "the body must then equal the scheme's stored version (else 409). A result of more "
        "than VSDYN_MAX_RESULT_VALUES numbers is refused before the run (422)."
    ),
    responses={
        **{k: {**v, "model": ErrorBody} for k, v in SCHEME_ERRORS.items()},
        404: {"model": ErrorBody, "description": "scheme_id names no saved scheme"},
        409: {"model": ErrorBody, "description": "The body is not scheme_id's stored version"},
    },
)
async def simulate(
    request: Request,
    scheme: Annotated[Scheme, Body(openapi_examples=scheme_examples())],
    settings: Annotated[Settings, Depends(get_settings)],
    storage: Annotated[Storage, Depends(get_storage)],
    runner: Annotated[Runner, Depends(get_runner)],
    scheme_id: Annotated[
        int | None, Query(ge=1, le=MAX_ID, description="Store the run under this saved scheme")
    ] = None,
) -> Any:
    started = time.monotonic()
    check_limits(scheme, settings)
    runner.ensure_run_capacity()
    version: int | None = None
    if scheme_id is not None:
        version = await run_in_threadpool(storage.matching_version, scheme_id, scheme.to_dict())
    names, warnings = await runner.check("validation", "prepare", scheme)
    check_result_size(scheme, len(names), settings)
    spent = time.monotonic() - started

    stop = threading.Event()  # set when the client goes away: the solver stops at its next step
    done = anyio.Event()

    async def watch_disconnect() -> None:
        while not done.is_set():
            if await request.is_disconnected():
                stop.set()
                return
            with anyio.move_on_after(0.25):
                await done.wait()

    result: Result | None = None
    failure: Exception | None = None
    async with anyio.create_task_group() as tg:
        tg.start_soon(watch_disconnect)
        try:
            result = await runner.run(scheme, stop=stop, spent=spent, warnings=warnings)
        except Exception as exc:  # re-raised below, outside the task group's ExceptionGroup
            failure = exc
        finally:
            done.set()
    if failure is not None:
        raise failure
    assert result is not None

    # encoded in a worker thread, series by series: a large result neither holds up the event
    # loop nor makes a Python list of every number (tested equal to Result.to_dict())
    body = await run_in_threadpool(encode_result, result)
    if scheme_id is not None:
        note = ""
        meta = {
            "status": result.status,
            "message": result.message,
            "summary": clean_json(result.summary),
        }
        try:
            run = await run_in_threadpool(storage.add_run, scheme_id, meta, version, body)
            body = body[:-1] + f',"run_id":{run.id}}}'.encode()
        except LookupError:  # the scheme was deleted while the run went on: keep the result
            note = f"not stored: scheme {scheme_id} was deleted"
        except SchemeMismatch as exc:  # saved again while the run went on
            note = f"not stored: {exc}"
        if note:
            result.message = f"{result.message}; {note}" if result.message else note
            body = await run_in_threadpool(encode_result, result)
    return Response(body, media_type="application/json")


def _array_json(a: Any) -> bytes:
    values = np.asarray(a, dtype=float)
    items: list[float | None] = values.tolist()
    if not np.isfinite(values).all():
        items = [v if v is not None and math.isfinite(v) else None for v in items]
    return json.dumps(items, separators=(",", ":")).encode()


def encode_result(result: Result) -> bytes:
    """The JSON of ``result_data(result)``, built one series at a time."""
    parts = [b'{"time":', _array_json(result.time), b',"series":{']
    for i, (name, values) in enumerate(result.series.items()):
        parts += [b"," if i else b"", encode_json(name), b":", _array_json(values)]
    rest = {
        "events": clean_json([e.to_dict() for e in result.events]),
        "summary": clean_json(result.summary),
        "status": result.status,
        "message": result.message,
    }
    parts += [b"},", encode_json(rest)[1:]]
    return b"".join(parts)


def encode_json(data: Any) -> bytes:
    return json.dumps(data, allow_nan=False, separators=(",", ":")).encode("utf-8")
