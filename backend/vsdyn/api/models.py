"""Request and response models of the HTTP API (they make the OpenAPI document)."""

from __future__ import annotations

from datetime import datetime
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from vsdyn.scheme import Scheme

MAX_ID = 2**63 - 1  # SQLite INTEGER


class Health(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={"examples": [{"status": "ok", "version": "0.1.0"}]}
    )
    status: Literal["ok"] = "ok"
    version: str


class ExampleInfo(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "case3",
                    "title": "Case 3: two-speed planetary shift",
                    "description": "...",
                }
            ]
        }
    )
    name: str = Field(description="Name to pass to GET /api/examples/{name}")
    title: str = Field(description="The scheme's own name")
    description: str


class DiagnosticModel(BaseModel):
    path: str = Field(description="Field path, e.g. devices[3].links")
    device: str | None = Field(description="Device (or mass, load) id concerned, if any")
    message: str
    severity: Literal["error", "warning"]


class ValidationReport(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "valid": False,
                    "diagnostics": [
                        {
                            "path": "devices[0].links[1]",
                            "device": "F1",
                            "message": "clutch F1 links to unknown mass 'J9'",
                            "severity": "error",
                        }
                    ],
                }
            ]
        }
    )
    valid: bool = Field(description="True when no diagnostic has severity 'error'")
    diagnostics: list[DiagnosticModel]


class ErrorBody(BaseModel):
    """Every 4xx answer. ``detail`` is a text, or FastAPI's list of field errors for a
    request of the wrong shape (each with ``loc``, ``msg``, ``type`` and our ``path``)."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "detail": "masses: 612 masses exceed the limit of 500 (VSDYN_MAX_MASSES)",
                    "message": "masses: 612 masses exceed the limit of 500 (VSDYN_MAX_MASSES)",
                    "diagnostics": [],
                }
            ]
        }
    )

    detail: str | list[dict[str, Any]]
    message: str | None = Field(None, description="One-line summary naming the field or limit")
    diagnostics: list[DiagnosticModel] = Field(
        default_factory=list, description="Scheme diagnostics, when the scheme was at fault"
    )


class SRMModel(BaseModel):
    masses: list[str] = Field(description="Row labels of A (mass ids), in the solver's order")
    devices: list[str] = Field(description="Column labels of A (device ids)")
    kinds: list[str] = Field(default_factory=list, description="Device kind of each column")
    groups: list[str] = Field(description="Group of each column: friction, rigid or elastic")
    A: list[list[float]] = Field(description="Structure-distribution matrix, masses x devices")
    a_devices: list[str] = Field(description="Row and column labels of a_ik")
    a: list[list[float]] = Field(description="Matrix a_ik of the internal-moment equations")


class GearsRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    scheme: Scheme
    input: str = Field(description="Input mass id")
    output: str = Field(description="Output mass id")


class GearRow(BaseModel):
    elements: list[str] = Field(description="Shift elements engaged (locked) together")
    outcome: Literal[
        "gear", "locks input", "locks output", "locks input and output", "free", "redundant"
    ]
    ratio: float | None = Field(description="omega_input / omega_output for a gear, else null")


class GearTableModel(BaseModel):
    input: str
    output: str
    masses: list[str] = Field(description="Masses of the box between input and output")
    shift_elements: list[str] = Field(description="Clutches and brakes of the box")
    dof: int = Field(description="Degrees of freedom of the box with every element open")
    rows: list[GearRow]


class EventModel(BaseModel):
    time: float
    device: str
    event: Literal["lock", "unlock", "contact", "free", "trigger"]


class SimulationResult(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "time": [0.0, 0.5, 1.0],
                    "series": {"omega.J1": [100.0, 40.2, 32.0], "omega.J2": [0.0, 30.1, 32.0]},
                    "events": [{"time": 0.448, "device": "F1", "event": "lock"}],
                    "summary": {"t_end": 1.0, "steps": 6},
                    "status": "finished",
                    "message": "",
                    "run_id": 7,
                }
            ]
        }
    )
    time: list[float] = Field(description="Output times (s)")
    series: dict[str, list[float | None]] = Field(
        description="Series by name (omega.<mass>, torque.<device>, ...); null = not finite"
    )
    events: list[EventModel]
    summary: dict[str, Any]
    status: Literal["finished", "stopped"]
    message: str
    run_id: int | None = Field(None, description="Id of the stored run (when scheme_id given)")


class StoredRunResult(SimulationResult):
    scheme_id: int
    created: datetime


class SchemeCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=200)
    scheme: Scheme


class SchemeUpdate(SchemeCreate):
    version: int = Field(
        ge=1, le=MAX_ID, description="The version the client last read; stale -> 409"
    )


class SchemeRecord(BaseModel):
    id: int
    name: str
    scheme: dict[str, Any] = Field(description="The scheme JSON (vsdyn.scheme/1)")
    version: int
    created: datetime
    updated: datetime


class SchemeListItem(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": 1,
                    "name": "My shift",
                    "version": 2,
                    "created": "2026-01-01T12:00:00Z",
                    "updated": "2026-01-01T12:00:00Z",
                }
            ]
        }
    )
    id: int
    name: str
    version: int
    created: datetime
    updated: datetime


class RunInfo(BaseModel):
    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": 7,
                    "scheme_id": 1,
                    "scheme_version": 2,
                    "created": "2026-01-01T12:00:00Z",
                    "status": "finished",
                    "message": "",
                    "summary": {"t_end": 1.0, "steps": 6},
                }
            ]
        }
    )
    id: int
    scheme_id: int
    scheme_version: int = Field(description="Version of the stored scheme when the run was saved")
    created: datetime
    status: Literal["finished", "stopped"]
    message: str
    summary: dict[str, Any]
