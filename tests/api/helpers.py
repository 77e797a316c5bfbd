"""Small schemes for the API tests."""

from __future__ import annotations

import copy
from typing import Any

CLUTCH: dict[str, Any] = {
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


def clutch(**simulation: Any) -> dict[str, Any]:
    s = copy.deepcopy(CLUTCH)
    s["simulation"].update(simulation)
    return s


# an answer "at once": far below the long run's minutes and a slow check's 30 s, with room
# for a loaded machine (tight bounds of 2-3 s failed now and then while other suites ran)
PROMPT = 10.0  # s


def long_run() -> dict[str, Any]:
    """A spring-mass oscillator forced by a sine, with a tiny max_step: many seconds of CPU
    (1.5e7 steps, under the 2e7 a run may take)."""
    return {
        "format": "vsdyn.scheme/1",
        "name": "Long run",
        "masses": [
            {"id": "J1", "inertia": 0.1, "omega0": 1.0},
            {"id": "J2", "inertia": 0.2},
        ],
        "devices": [
            {
                "id": "S1",
                "kind": "spring_damper",
                "links": ["J1", "J2"],
                "stiffness": 1000.0,
                "damping": 0.01,
            },
        ],
        "loads": [
            {
                "id": "T1",
                "kind": "torque",
                "mass": "J1",
                "torque": {"sine": {"amplitude": 5.0, "frequency": 3.0}},
            },
        ],
        "simulation": {"t_end": 150.0, "output_interval": 0.01, "max_step": 1e-5},
    }


def chatty_run(t_end: float = 2000.0, interval: float = 0.01) -> dict[str, Any]:
    """A lightly damped oscillator with a dense output grid: the solver makes rows far
    faster than a client that does not read can take them."""
    s = long_run()
    s["simulation"] = {"t_end": t_end, "output_interval": interval}
    return s
