"""Small schemes built in the tests, each with its derivation beside the assertions."""

from __future__ import annotations

from typing import Any


def scheme(
    masses: list[dict[str, Any]],
    devices: list[dict[str, Any]] | None = None,
    loads: list[dict[str, Any]] | None = None,
    **sim: Any,
) -> dict[str, Any]:
    return {
        "format": "vsdyn.scheme/1",
        "name": "test",
        "masses": masses,
        "devices": devices or [],
        "loads": loads or [],
        "simulation": {"t_end": 1.0, **sim},
    }


def torque(id_: str, mass: str, value: Any) -> dict[str, Any]:
    return {"id": id_, "kind": "torque", "mass": mass, "torque": value}
