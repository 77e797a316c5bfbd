"""GET /api/health."""

from __future__ import annotations

from fastapi import APIRouter

import vsdyn
from vsdyn.api.models import Health

router = APIRouter(tags=["service"])


@router.get("/api/health", response_model=Health, summary="Liveness and version")
async def health() -> Health:
    # async: answered on the event loop, never behind busy worker threads
    return Health(status="ok", version=vsdyn.__version__)
