"""Figures of a run: one number each, from a :class:`vsdyn.Result` (docs/study-api.md, "Figures").

``None`` is a figure that the run leaves undefined (a device that never unlocks)."""

from __future__ import annotations

import math

import numpy as np

from vsdyn.result import Result
from vsdyn.scheme import Scheme
from vsdyn.studies.study import (
    DeviceFigure,
    EnergyFigure,
    MassFigure,
    ShiftDuration,
    StudyError,
)

AnyFigure = ShiftDuration | DeviceFigure | MassFigure | EnergyFigure
FRICTION = ("clutch", "brake", "one_way_clutch")


def check(i: int, fig: AnyFigure, scheme: Scheme, series: list[str], set_fields: set[str]) -> None:
    """Refuse a figure that cannot be computed for this scheme, before any run.
    ``set_fields``: '<id>.<field>' that a parameter of the study sets."""
    where = f"figures[{i}]"
    masses = {m.id for m in scheme.masses}
    devices = {d.id: d for d in scheme.devices}
    if isinstance(fig, ShiftDuration):
        for attr in ("release", "apply"):
            ident = getattr(fig, attr)
            d = devices.get(ident)
            if d is None or d.kind not in FRICTION:
                what = f"a {d.kind}" if d is not None else "no device"
                raise StudyError(
                    f"{where}.{attr}: '{ident}' is {what}; shift_duration needs a clutch, "
                    "brake or one-way clutch"
                )
        if fig.release == fig.apply:
            raise StudyError(
                f"{where}.apply: '{fig.apply}' is also the device released; shift_duration "
                "runs from the release of one device to the lock of another"
            )
    elif isinstance(fig, MassFigure):
        if fig.mass not in masses:
            raise StudyError(f"{where}.mass: no mass '{fig.mass}'")
    elif isinstance(fig, DeviceFigure):
        d = devices.get(fig.device)
        if d is None:
            raise StudyError(f"{where}.device: no device '{fig.device}'")
        kind = fig.kind
        if kind in ("peak_torque", "rms_torque") and f"torque.{fig.device}" not in series:
            raise StudyError(f"{where}.device: {d.kind} {fig.device} has no moment series")
        if kind in ("friction_work", "peak_specific_power") and d.kind not in ("clutch", "brake"):
            raise StudyError(
                f"{where}.device: {kind} needs a clutch or brake, {fig.device} is a {d.kind}"
            )
        if (
            kind == "peak_specific_power"
            and getattr(d, "friction_area", None) is None
            and f"{fig.device}.friction_area" not in set_fields
        ):
            raise StudyError(
                f"{where}.device: peak_specific_power {fig.device}: the device has no "
                "friction_area (the specific power is per unit area)"
            )
        if kind == "peak_temperature" and f"temperature.{fig.device}" not in series:
            raise StudyError(
                f"{where}: peak_temperature {fig.device}: the result has no series "
                f"temperature.{fig.device} (the device has no thermal model)"
            )


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def value(fig: AnyFigure, r: Result) -> float | None:
    """The figure of one run."""
    if isinstance(fig, ShiftDuration):
        t_off = next(
            (e.time for e in r.events if e.device == fig.release and e.event == "unlock"), None
        )
        if t_off is None:
            return None
        t_on = next(
            (
                e.time
                for e in r.events
                if e.device == fig.apply and e.event == "lock" and e.time >= t_off
            ),
            None,
        )
        return None if t_on is None else t_on - t_off
    if isinstance(fig, EnergyFigure):
        return _finite(float(r.summary["energy"]["relative_residual"]))
    if isinstance(fig, MassFigure):
        w = r.series[f"omega.{fig.mass}"]
        if fig.kind == "final_speed":
            return _finite(float(w[-1]))
        return _finite(peak_jerk(r.time, w))
    kind, d = fig.kind, fig.device
    if kind == "friction_work":
        return _finite(float(r.summary["friction"][d]["work"]))
    name = {
        "peak_torque": "torque",
        "rms_torque": "torque",
        "peak_specific_power": "power",
        "peak_temperature": "temperature",
    }[kind]
    x = r.series[f"{name}.{d}"]
    if kind == "rms_torque":
        span = float(r.time[-1] - r.time[0])
        if span <= 0:
            return _finite(float(abs(x[0])))
        return _finite(math.sqrt(float(np.trapezoid(x * x, r.time)) / span))
    if kind == "peak_torque":
        return _finite(float(np.max(np.abs(x))))
    return _finite(float(np.max(x)))


def peak_jerk(t: np.ndarray, w: np.ndarray) -> float:
    """max |d²ω/dt²| by second differences on a (possibly non-uniform) grid."""
    if len(t) < 3:
        return 0.0
    h1 = np.diff(t)[:-1]
    h2 = np.diff(t)[1:]
    d2 = 2.0 * (h1 * w[2:] - (h1 + h2) * w[1:-1] + h2 * w[:-2]) / (h1 * h2 * (h1 + h2))
    return float(np.max(np.abs(d2)))
