"""/api/schemes: saved schemes with a version counter (optimistic concurrency)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Body, Depends, Path, Response

from vsdyn.api.deps import example_scheme, get_settings, get_storage
from vsdyn.api.errors import SCHEME_ERRORS
from vsdyn.api.models import (
    MAX_ID,
    ErrorBody,
    RunInfo,
    SchemeCreate,
    SchemeListItem,
    SchemeRecord,
    SchemeUpdate,
)
from vsdyn.api.runner import check_limits
from vsdyn.api.settings import Settings
from vsdyn.api.storage import Storage, StoredRun, StoredScheme
from vsdyn.api.strict import StrictRoute

IdPath = Annotated[int, Path(ge=1, le=MAX_ID, description="Id")]
router = APIRouter(tags=["schemes"], route_class=StrictRoute)

_name, _scheme = example_scheme()
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "No saved scheme with that id"}
}
BODY_ERRORS: dict[int | str, dict[str, Any]] = {
    k: {**v, "model": ErrorBody} for k, v in SCHEME_ERRORS.items()
}
StorageDep = Annotated[Storage, Depends(get_storage)]
SettingsDep = Annotated[Settings, Depends(get_settings)]


def _record(s: StoredScheme) -> SchemeRecord:
    return SchemeRecord(
        id=s.id,
        name=s.name,
        scheme=s.scheme,
        version=s.version,
        created=s.created,
        updated=s.updated,
    )


def run_info(r: StoredRun) -> RunInfo:
    return RunInfo(
        id=r.id,
        scheme_id=r.scheme_id,
        scheme_version=r.scheme_version,
        created=r.created,
        status=r.status,
        message=r.message,
        summary=r.summary,
    )


@router.post(
    "/api/schemes",
    status_code=201,
    response_model=SchemeRecord,
    summary="Save a scheme (version 1)",
    responses=BODY_ERRORS,
)
def create_scheme(
    body: Annotated[
        SchemeCreate,
        Body(
            openapi_examples={
                _name: {"value": {"name": _scheme.get("name", _name), "scheme": _scheme}}
            }
        ),
    ],
    storage: StorageDep,
    settings: SettingsDep,
) -> SchemeRecord:
    check_limits(body.scheme, settings)
    return _record(storage.create_scheme(body.name, body.scheme.to_dict()))


@router.get(
    "/api/schemes",
    response_model=list[SchemeListItem],
    summary="The saved schemes, without their scheme JSON (fetch one by id for that)",
)
def list_schemes(storage: StorageDep) -> list[SchemeListItem]:
    return [
        SchemeListItem(
            id=s.id, name=s.name, version=s.version, created=s.created, updated=s.updated
        )
        for s in storage.list_scheme_items()
    ]


@router.get(
    "/api/schemes/{scheme_id}",
    response_model=SchemeRecord,
    summary="One saved scheme",
    responses=NOT_FOUND,
)
def get_scheme(scheme_id: IdPath, storage: StorageDep) -> SchemeRecord:
    return _record(storage.get_scheme(scheme_id))


@router.put(
    "/api/schemes/{scheme_id}",
    response_model=SchemeRecord,
    summary="Replace a saved scheme; `version` must be the stored one (else 409)",
    responses={
        **BODY_ERRORS,
        **NOT_FOUND,
        409: {"model": ErrorBody, "description": "Stale version: someone saved meanwhile"},
    },
)
def update_scheme(
    scheme_id: IdPath,
    body: Annotated[
        SchemeUpdate,
        Body(
            openapi_examples={
                _name: {
                    "value": {"name": _scheme.get("name", _name), "scheme": _scheme, "version": 1}
                }
            }
        ),
    ],
    storage: StorageDep,
    settings: SettingsDep,
) -> SchemeRecord:
    check_limits(body.scheme, settings)
    return _record(storage.update_scheme(scheme_id, body.name, body.scheme.to_dict(), body.version))


@router.delete(
    "/api/schemes/{scheme_id}",
    status_code=204,
    response_class=Response,
    summary="Delete a saved scheme and its runs",
    responses=NOT_FOUND,
)
def delete_scheme(scheme_id: IdPath, storage: StorageDep) -> Response:
    storage.delete_scheme(scheme_id)
    return Response(status_code=204)


@router.get(
    "/api/schemes/{scheme_id}/runs",
    response_model=list[RunInfo],
    summary="The stored runs of a saved scheme, oldest first",
    responses=NOT_FOUND,
)
def list_runs(scheme_id: IdPath, storage: StorageDep) -> list[RunInfo]:
    return [run_info(r) for r in storage.list_runs(scheme_id)]
