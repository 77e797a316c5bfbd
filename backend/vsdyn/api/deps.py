"""Shared pieces of the routes: access to the app's state, the OpenAPI example body."""

from __future__ import annotations

from typing import Any

from fastapi import Request
from starlette.requests import HTTPConnection

from vsdyn.api.runner import Runner
from vsdyn.api.settings import Settings
from vsdyn.api.storage import Storage

# A small scheme of the interchange format, used when no shipped example can be loaded.
CLUTCH_SCHEME: dict[str, Any] = {
    "format": "vsdyn.scheme/1",
    "name": "Clutch engagement",
    "masses": [
        {"id": "J1", "inertia": 0.5, "omega0": 100.0},
        {"id": "J2", "inertia": 2.0},
    ],
    "devices": [
        {
            "id": "F1",
            "kind": "clutch",
            "links": ["J1", "J2"],
            "capacity": 150.0,
            "engagement": {"table": [[0, 0], [0.1, 1]]},
            "static_factor": 1.0,
            "friction_area": 0.02,
        }
    ],
    "loads": [
        {"id": "T1", "kind": "torque", "mass": "J1", "torque": 50.0},
        {"id": "T2", "kind": "torque", "mass": "J2", "torque": -20.0},
    ],
    "simulation": {"t_end": 1.0, "output_interval": 0.001},
}

PREFERRED_EXAMPLES = ("case3", "mzkt", "MZKT")


def example_scheme() -> tuple[str, dict[str, Any]]:
    """(name, scheme JSON) of a shipped example for the OpenAPI document."""
    try:
        from vsdyn import examples

        names = examples.example_names()
        for name in [*PREFERRED_EXAMPLES, *names]:
            if name in names:
                return name, examples.load_example(name).to_dict()
    except Exception:  # the document must build even without examples
        pass
    return "clutch", CLUTCH_SCHEME


def scheme_examples() -> dict[str, dict[str, Any]]:
    name, scheme = example_scheme()
    return {
        name: {"summary": f"The shipped example '{name}'", "value": scheme},
        "clutch": {"summary": "Two masses and a clutch", "value": CLUTCH_SCHEME},
    }


def settings_of(conn: HTTPConnection) -> Settings:
    s: Settings = conn.app.state.settings
    return s


def storage_of(conn: HTTPConnection) -> Storage:
    s: Storage = conn.app.state.storage
    return s


def runner_of(conn: HTTPConnection) -> Runner:
    r: Runner = conn.app.state.runner
    return r


def get_settings(request: Request) -> Settings:
    return settings_of(request)


def get_storage(request: Request) -> Storage:
    return storage_of(request)


def get_runner(request: Request) -> Runner:
    return runner_of(request)
