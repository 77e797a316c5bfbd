"""/api/runs/{id} and /api/runs/{id}.csv: stored results."""

from __future__ import annotations

import csv
import io
import math
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Path, Response
from fastapi.responses import JSONResponse

from vsdyn.api.deps import get_storage
from vsdyn.api.models import MAX_ID, ErrorBody, StoredRunResult
from vsdyn.api.storage import Storage

IdPath = Annotated[int, Path(ge=1, le=MAX_ID, description="Id")]
router = APIRouter(tags=["runs"])
StorageDep = Annotated[Storage, Depends(get_storage)]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "No stored run with that id"}
}


def result_csv(result: dict[str, Any]) -> str:
    """The same CSV as ``Result.to_csv``: a header row, then one row per output time."""
    names = ["time", *result["series"]]
    cols = [result["time"], *result["series"].values()]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow(names)
    for i in range(len(result["time"])):
        w.writerow([repr(float(math.nan if c[i] is None else c[i])) for c in cols])
    return buf.getvalue()


# declared before /api/runs/{run_id}, which would otherwise take "5.csv" as the id
@router.get(
    "/api/runs/{run_id}.csv",
    response_class=Response,
    summary="A stored run as CSV (time and every series)",
    responses={
        200: {"content": {"text/csv": {"schema": {"type": "string"}}}, "description": "CSV"},
        **NOT_FOUND,
    },
)
def get_run_csv(run_id: IdPath, storage: StorageDep) -> Response:
    info, result = storage.get_run(run_id)
    return Response(
        result_csv(result),
        media_type="text/csv; charset=utf-8",
        headers={"Content-Disposition": f'attachment; filename="run-{info.id}.csv"'},
    )


@router.get(
    "/api/runs/{run_id}",
    response_model=StoredRunResult,
    summary="A stored run: the result as POST /api/simulate gave it",
    responses=NOT_FOUND,
)
def get_run(run_id: IdPath, storage: StorageDep) -> Any:
    info, result = storage.get_run(run_id)
    return JSONResponse(
        {
            **result,
            "run_id": info.id,
            "scheme_id": info.scheme_id,
            "created": info.created.isoformat(),
        }
    )
