"""/api/studies: design studies (sweeps) stored in SQLite and run in the background
(docs/study-api.md)."""

from __future__ import annotations

import functools
import json
import math
import time
from datetime import datetime
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Body, Depends, Path, Request, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.concurrency import run_in_threadpool

from vsdyn.api.deps import get_runner, get_settings
from vsdyn.api.errors import SCHEME_ERRORS
from vsdyn.api.models import MAX_ID, ErrorBody, SimulationResult
from vsdyn.api.routes.simulate import encode_result
from vsdyn.api.runner import LimitExceeded, Runner, check_limits, check_result_size
from vsdyn.api.settings import Settings
from vsdyn.api.storage import NotFound
from vsdyn.api.strict import StrictRoute
from vsdyn.api.studies import StudyManager
from vsdyn.api.study_storage import ACTIVE, StoredStudy, StudyStore
from vsdyn.simulate import series_names
from vsdyn.studies import Batch, Study, load_study, plan
from vsdyn.studies.execute import table_csv

router = APIRouter(tags=["studies"], route_class=StrictRoute)
IdPath = Annotated[int, Path(ge=1, le=MAX_ID, description="Study id")]
Status = Literal["queued", "running", "done", "failed", "cancelled"]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "No study with that id"}
}


class StudyCreated(BaseModel):
    id: int
    status: Status
    total: int = Field(description="Number of variants")
    done: int = Field(description="Variants finished (failed ones included)")
    created: datetime


class StudyItem(StudyCreated):
    name: str


class StudyInfo(StudyItem):
    failed: int = Field(description="Variants that failed")
    error: str | None = Field(description="Why the study as a whole failed, else null")
    columns: list[str] = Field(description="Parameter references, then figure names")
    scheme_format: str = Field(description="Format of the study's scheme (vsdyn.scheme/1)")
    vsdyn_version: str = Field(description="VSDyn version that stored the study")


class FailedPoint(BaseModel):
    index: int
    error: str


class StudyResults(BaseModel):
    columns: list[str]
    rows: list[list[float | None]] = Field(
        description="rows[i] is variant i: parameter values, then figures (null: not done, "
        "failed or undefined)"
    )
    failed: list[FailedPoint]
    status: Status
    done: int
    total: int


def get_store(request: Request) -> StudyStore:
    store: StudyStore = request.app.state.study_store
    return store


def get_manager(request: Request) -> StudyManager:
    manager: StudyManager = request.app.state.study_manager
    return manager


StoreDep = Annotated[StudyStore, Depends(get_store)]
ManagerDep = Annotated[StudyManager, Depends(get_manager)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
RunnerDep = Annotated[Runner, Depends(get_runner)]


def _check_run_limits(study: Study, settings: Settings) -> None:
    """The service's limits on the scheme and on values of the simulation block."""
    check_limits(study.scheme, settings)
    sim = study.scheme.simulation
    for i, p in enumerate(study.parameters):
        if p.ref not in ("simulation.t_end", "simulation.output_interval"):
            continue
        vals = [v for v in [*(p.values or []), p.low, p.high] if v is not None]
        if p.range is not None:
            vals += [p.range.start, p.range.stop]
        for v in vals:
            t_end = v if p.ref == "simulation.t_end" else sim.t_end
            dt = v if p.ref == "simulation.output_interval" else sim.interval()
            if t_end > settings.max_t_end:
                raise LimitExceeded(
                    f"parameters[{i}]",
                    f"t_end = {v:g} s exceeds the limit of {settings.max_t_end:g} s "
                    "(VSDYN_MAX_T_END)",
                )
            if dt > 0 and t_end / dt + 2 > settings.max_output_points:
                raise LimitExceeded(
                    f"parameters[{i}]",
                    f"{p.ref} = {v:g} gives more than the limit of {settings.max_output_points}"
                    " output points (VSDYN_MAX_OUTPUT_POINTS)",
                )


@router.post(
    "/api/studies",
    status_code=201,
    response_model=StudyCreated,
    summary="Create a study (vsdyn.study/1); it runs in the background",
    responses={**{k: {**v, "model": ErrorBody} for k, v in SCHEME_ERRORS.items()}},
)
async def create_study(
    study: Annotated[Study, Body()],
    settings: SettingsDep,
    runner: RunnerDep,
    store: StoreDep,
    manager: ManagerDep,
) -> Any:
    _check_run_limits(study, settings)
    await runner.check("validation", "prepare", study.scheme)
    p = await run_in_threadpool(plan, study, settings.max_study_runs, True)
    info = await run_in_threadpool(store.create, study.to_dict(), p.total, p.columns)
    manager.submit(info.id)
    return _created(info)


def _created(info: StoredStudy) -> dict[str, Any]:
    return {
        "id": info.id,
        "name": info.name,
        "status": info.status,
        "total": info.total,
        "done": info.done,
        "created": info.created,
    }


@router.get("/api/studies", response_model=list[StudyItem], summary="Every stored study")
async def list_studies(store: StoreDep) -> Any:
    return [_created(s) for s in await run_in_threadpool(store.all)]


@router.get(
    "/api/studies/{study_id}",
    response_model=StudyInfo,
    summary="A study's status and progress",
    responses=NOT_FOUND,
)
async def get_study(study_id: IdPath, store: StoreDep) -> Any:
    return (await run_in_threadpool(store.get, study_id)).info()


@router.post(
    "/api/studies/{study_id}/cancel",
    response_model=StudyInfo,
    summary="Cancel a queued or running study (the points done are kept)",
    responses=NOT_FOUND,
)
async def cancel_study(study_id: IdPath, store: StoreDep, manager: ManagerDep) -> Any:
    await run_in_threadpool(store.get, study_id)
    await run_in_threadpool(store.set_status, study_id, "cancelled", None, ACTIVE)
    manager.cancel(study_id)
    return (await run_in_threadpool(store.get, study_id)).info()


@router.delete(
    "/api/studies/{study_id}",
    status_code=204,
    response_class=Response,
    summary="Delete a study and its results (cancelled first if it runs)",
    responses=NOT_FOUND,
)
async def delete_study(study_id: IdPath, store: StoreDep, manager: ManagerDep) -> Response:
    manager.cancel(study_id)
    await run_in_threadpool(store.delete, study_id)
    return Response(status_code=204)


@functools.lru_cache(maxsize=16)
def _variants(study_id: int, created: datetime, doc_json: str) -> list[list[float]]:
    return plan(load_study(json.loads(doc_json)), validated=True).variants()


def _table(store: StudyStore, study_id: int) -> dict[str, Any]:
    info = store.get(study_id)
    doc = store.document(study_id)
    variants = _variants(study_id, info.created, json.dumps(doc, sort_keys=True))
    n_fig = len(info.columns) - len(variants[0]) if variants else 0
    points = store.points(study_id)
    rows: list[list[float | None]] = []
    failed = []
    for i, v in enumerate(variants):
        figs, err = points.get(i, (None, None))
        rows.append([*v, *(figs if figs is not None else [None] * n_fig)])
        if i in points and figs is None:
            failed.append({"index": i, "error": err or "failed"})
    clean = [[x if x is None or math.isfinite(x) else None for x in r] for r in rows]
    return {
        "columns": info.columns,
        "rows": clean,
        "failed": failed,
        "status": info.status,
        "done": info.done,
        "total": info.total,
    }


@router.get(
    "/api/studies/{study_id}/results.csv",
    response_class=Response,
    summary="A study's table as CSV: index, the columns, error",
    responses={
        200: {"content": {"text/csv": {"schema": {"type": "string"}}}, "description": "CSV"},
        **NOT_FOUND,
    },
)
async def get_results_csv(study_id: IdPath, store: StoreDep) -> Response:
    t = await run_in_threadpool(_table, store, study_id)
    text = await run_in_threadpool(table_csv, t["columns"], t["rows"], t["failed"])
    return Response(
        text,
        media_type="text/csv; charset=utf-8",
        headers={"Content-Disposition": f'attachment; filename="study-{study_id}.csv"'},
    )


@router.get(
    "/api/studies/{study_id}/results",
    response_model=StudyResults,
    summary="A study's table: a row per variant (parameter values, then figures)",
    responses=NOT_FOUND,
)
async def get_results(study_id: IdPath, store: StoreDep) -> Any:
    return JSONResponse(await run_in_threadpool(_table, store, study_id))


@router.get(
    "/api/studies/{study_id}/runs/{index}",
    response_model=SimulationResult,
    summary="The full result of one variant, as POST /api/simulate answers (run again)",
    responses={
        404: {"model": ErrorBody, "description": "No study with that id, or no such variant"},
        422: {"model": ErrorBody, "description": "The variant is invalid or its run failed"},
        503: {"model": ErrorBody, "description": "Busy: see Retry-After"},
    },
)
async def get_study_run(
    study_id: IdPath,
    index: Annotated[int, Path(ge=0, le=MAX_ID, description="Variant index (row)")],
    store: StoreDep,
    settings: SettingsDep,
    runner: RunnerDep,
) -> Any:
    started = time.monotonic()
    info = await run_in_threadpool(store.get, study_id)
    doc = await run_in_threadpool(store.document, study_id)
    variants = await run_in_threadpool(
        _variants, study_id, info.created, json.dumps(doc, sort_keys=True)
    )
    if index >= len(variants):
        raise NotFound(f"study {study_id} has no variant {index} (it has {len(variants)})")
    runner.ensure_run_capacity()
    p = await run_in_threadpool(plan, load_study(doc), None, True)
    batch = await run_in_threadpool(Batch, p.payload)
    scheme = await run_in_threadpool(batch.scheme, variants[index])
    check_limits(scheme, settings)
    check_result_size(scheme, len(series_names(scheme, validated=True)), settings)
    result = await runner.run(scheme, spent=time.monotonic() - started, warnings=batch.warnings)
    body = await run_in_threadpool(encode_result, result)
    return Response(body, media_type="application/json")
