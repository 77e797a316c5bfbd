"""Results of a run: series on the output grid, lock/unlock events, a summary; CSV and JSON."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, TypedDict

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Event:
    """A change of structure: a clutch, brake or one-way clutch locks or unlocks; a
    backlash comes into contact or leaves it (free flight)."""

    time: float
    device: str
    event: Literal["lock", "unlock", "contact", "free", "trigger"]

    def to_dict(self) -> dict[str, Any]:
        return {"time": self.time, "device": self.device, "event": self.event}


@dataclass
class StepInfo:
    """What a step callback sees after each accepted step of the solver.

    ``time`` and ``rows`` hold the output-grid points produced since the previous call
    (possibly none); ``rows[i, k]`` is series ``series_names[k]`` at ``time[i]``.
    """

    t: float
    t_end: float
    series_names: list[str]
    time: FloatArray
    rows: FloatArray
    events: list[Event]


class Energy(TypedDict):
    """Energy balance of a run (J): work_external = the rest, up to the residual."""

    work_external: float
    kinetic_change: float
    elastic_change: float
    damping_loss: float
    converter_loss: float
    friction_loss: float
    locking_loss: float
    residual: float
    relative_residual: float


class FrictionSummary(TypedDict):
    work: float
    peak_power: float
    peak_specific_work: float
    per_area: bool
    peak_temperature: float | None  # K, on the output grid; None without heat_capacity
    final_temperature: float | None


class Summary(TypedDict):
    """``Result.summary``: counts of the run, its energy balance and friction loads."""

    t_end: float
    t_reached: float
    steps: int
    rejected_steps: int
    rhs_evaluations: int
    events: int
    structures: int
    wall_time: float
    energy: Energy
    friction: dict[str, FrictionSummary]
    final: dict[str, float]
    warnings: list[str]


def _clean(x: float) -> float | None:
    return x if math.isfinite(x) else None


@dataclass
class Result:
    """The result of :func:`vsdyn.simulate`."""

    time: FloatArray
    series: dict[str, FloatArray]
    events: list[Event]
    summary: dict[str, Any] = field(default_factory=dict)
    status: Literal["finished", "stopped"] = "finished"
    message: str = ""

    @property
    def series_names(self) -> list[str]:
        return list(self.series)

    def __getitem__(self, name: str) -> FloatArray:
        if name == "time":
            return self.time
        return self.series[name]

    def final(self, name: str) -> float:
        return float(self[name][-1])

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": [float(t) for t in self.time],
            "series": {k: [_clean(float(v)) for v in a] for k, a in self.series.items()},
            "events": [e.to_dict() for e in self.events],
            "summary": self.summary,
            "status": self.status,
            "message": self.message,
        }

    def to_json(self, path: str | Path | None = None) -> str:
        text = json.dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    def to_csv(self, path: str | Path) -> None:
        names = ["time", *self.series]
        cols = [self.time, *self.series.values()]
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for i in range(len(self.time)):
                w.writerow([repr(float(c[i])) for c in cols])


def read_csv(path: str | Path) -> tuple[FloatArray, dict[str, FloatArray]]:
    """Read back a CSV written by :meth:`Result.to_csv`: (time, series)."""
    with open(path, newline="", encoding="utf-8") as fh:
        r = csv.reader(fh)
        names = next(r)
        data = np.array([[float(v) for v in row] for row in r], dtype=float)
    data = data.reshape(-1, len(names))
    return data[:, 0], {n: data[:, i] for i, n in enumerate(names) if i > 0}
