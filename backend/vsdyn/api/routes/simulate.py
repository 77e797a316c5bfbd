"""POST /api/simulate: the whole result at once."""

from __future__ import annotations

import threading
from typing import Annotated, Any

import anyio
from fastapi import APIRouter, Body, Depends, Query, Request
from fastapi.responses import JSONResponse
from starlette.concurrency import run_in_threadpool

from vsdyn.api.deps import get_runner, get_settings, get_storage, scheme_examples
from vsdyn.api.errors import SCHEME_ERRORS
from vsdyn.api.models import MAX_ID, ErrorBody, SimulationResult
from vsdyn.api.runner import Runner, check_limits, clean_json
from vsdyn.api.settings import Settings
from vsdyn.api.storage import NotFound, Storage
from vsdyn.result import Result
from vsdyn.scheme import Scheme

router = APIRouter(tags=["simulation"])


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
        "With `scheme_id` the run is stored under that saved scheme and `run_id` is set."
    ),
    responses={
        **{k: {**v, "model": ErrorBody} for k, v in SCHEME_ERRORS.items()},
        404: {"model": ErrorBody, "description": "scheme_id names no saved scheme"},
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
    check_limits(scheme, settings)
    if scheme_id is not None and not await run_in_threadpool(storage.scheme_exists, scheme_id):
        raise NotFound(f"no scheme with id {scheme_id}")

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
            result = await runner.run(scheme, stop=stop)
        except Exception as exc:  # re-raised below, outside the task group's ExceptionGroup
            failure = exc
        finally:
            done.set()
    if failure is not None:
        raise failure
    assert result is not None

    data = result_data(result)
    if scheme_id is not None:
        try:
            run = await run_in_threadpool(storage.add_run, scheme_id, data)
            data = {**data, "run_id": run.id}
        except LookupError:  # the scheme was deleted while the run went on: keep the result
            note = f"not stored: scheme {scheme_id} was deleted"
            data = {**data, "message": f"{data['message']}; {note}" if data["message"] else note}
    return JSONResponse(data)
