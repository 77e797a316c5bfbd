"""GET /api/health."""

from __future__ import annotations

from fastapi import APIRouter

import vsdyn
from vsdyn.api.models import Health

router = APIRouter(tags=["service"])


@router.get("/api/health", response_model=Health, summary="Liveness and version")
def health() -> Health:
    return Health(status="ok", version=vsdyn.__version__)
