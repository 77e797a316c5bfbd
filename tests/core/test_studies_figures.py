"""Each figure of a study on a case with a closed form (vsdyn.studies.figures).

The figures are computed through ``vsdyn.sweep`` (one variant each), so the reference
resolution, the batch path and the figure are all under test."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn.result import Result
from vsdyn.studies import figures
from vsdyn.studies.study import DeviceFigure

# --- two masses and a clutch of constant capacity, engaged from t = 0, no loads -----------
# Slip speed dw(t) = dw0 - C (1/J1 + 1/J2) t until it reaches 0 at t* = dw0 / (C (1/J1+1/J2));
# then both turn at (J1 w1 + J2 w2) / (J1 + J2) with no moment in the clutch.
J1, J2, W0, C, AREA = 0.5, 2.0, 100.0, 150.0, 0.02
T_LOCK = W0 / (C * (1 / J1 + 1 / J2))  # 0.2667 s
DT = 1e-3


def clutch_case() -> dict[str, Any]:
    return scheme(
        [{"id": "J1", "inertia": J1, "omega0": W0}, {"id": "J2", "inertia": J2, "omega0": 0.0}],
        [
            {
                "id": "F1",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "capacity": C,
                "engagement": 1.0,
                "friction_area": AREA,
            }
        ],
        output_interval=DT,
    )


def one(case: dict[str, Any], figs: list[dict[str, Any]], ref: str = "J1.inertia") -> list[Any]:
    """The figures of the single variant whose parameter keeps its base value."""
    base = vsdyn.load_scheme(case).to_dict()
    node: Any = base
    parts = ref.split(".")
    node = next(x for x in base["masses"] + base["devices"] if x["id"] == parts[0])
    table = vsdyn.sweep(case, parameters=[{"ref": ref, "values": [node[parts[1]]]}], figures=figs)
    assert table.failed == []
    return table.rows[0][1:]


def test_clutch_engagement_figures() -> None:
    work, final, sp, peak, rms, resid = one(
        clutch_case(),
        [
            {"kind": "friction_work", "device": "F1"},
            {"kind": "final_speed", "mass": "J2"},
            {"kind": "peak_specific_power", "device": "F1"},
            {"kind": "peak_torque", "device": "F1"},
            {"kind": "rms_torque", "device": "F1"},
            {"kind": "energy_residual"},
        ],
    )
    # the work of friction is the kinetic energy lost: 1/2 J1 J2 / (J1 + J2) dw0^2
    assert work == pytest.approx(0.5 * J1 * J2 / (J1 + J2) * W0**2, rel=1e-9)
    assert final == pytest.approx(J1 * W0 / (J1 + J2), rel=1e-9)
    # C |dw| / S is largest at t = 0 (a grid point)
    assert sp == pytest.approx(C * W0 / AREA, rel=1e-12)
    # the friction moment is C while slipping, the locked moment 0 after
    assert peak == pytest.approx(C, rel=1e-12)
    # M^2 = C^2 on [0, t*), 0 after: the trapezoid on the grid is off by at most C^2 dt / 2
    t_end = 1.0
    assert abs(rms**2 * t_end - C**2 * T_LOCK) <= C**2 * DT / 2
    assert rms == pytest.approx(C * math.sqrt(T_LOCK / t_end), rel=5e-3)
    # no external work and every loss accounted for
    assert abs(resid) < 1e-9


# --- the torsional oscillator (paper Fig. 11): J1 -c- J2, no damping ----------------------
# dw = dw0 cos(wn t), M = c dw0 / wn sin(wn t), wn^2 = c (J1 + J2) / (J1 J2);
# J2 dw2/dt = M (up to the sign convention), so the jerk d2w2/dt2 = c dw(t) / J2.
OJ1, OJ2, OC, ODW = 1.0, 3.0, 1000.0, 10.0
WN = math.sqrt(OC * (OJ1 + OJ2) / (OJ1 * OJ2))
ODT = 1e-4


def oscillator(periods: int = 2) -> dict[str, Any]:
    return scheme(
        [{"id": "J1", "inertia": OJ1, "omega0": ODW}, {"id": "J2", "inertia": OJ2, "omega0": 0.0}],
        [{"id": "E", "kind": "spring_damper", "links": ["J1", "J2"], "stiffness": OC}],
        t_end=periods * 2 * math.pi / WN,
        output_interval=ODT,
    )


def test_oscillator_peak_rms_and_jerk() -> None:
    peak, rms, jerk = one(
        oscillator(),
        [
            {"kind": "peak_torque", "device": "E"},
            {"kind": "rms_torque", "device": "E"},
            {"kind": "peak_jerk", "mass": "J2"},
        ],
    )
    amp = OC * ODW / WN
    # sampled on the grid the peak is missed by at most amp (1 - cos(wn dt / 2))
    assert amp * math.cos(WN * ODT / 2) - 1e-9 * amp <= peak <= amp * (1 + 1e-9)
    # over whole periods the RMS of a sine is amp / sqrt 2
    assert rms == pytest.approx(amp / math.sqrt(2), rel=1e-5)
    # second differences: relative error wn^2 dt^2 / 12 (~1e-6), sampling as for the peak
    assert jerk == pytest.approx(OC * ODW / OJ2, rel=1e-4)


# --- a shift: brake F1 on J2 holds a load until its engagement steps to 0 at 0.2 s; -------
# clutch F2 (J1-J2) engages at 0.3 s. J2 then turns at 40 (t - 0.2) (20 N·m on 0.5 kg·m²),
# the slip at 0.3 s is 50 - 4 = 46 rad/s and falls at C/J1 + (C + 20)/J2 = 60 + 160 = 220 rad/s²:
# F2 locks at 0.3 + 46/220 s; after it the pair accelerates at 20/1.5 and F2 carries
# J1 * 13.3 = 13.3 N·m < 60, so it stays locked.
def shift_case(t_end: float = 1.0) -> dict[str, Any]:
    return scheme(
        [
            {"id": "J1", "inertia": 1.0, "omega0": 50.0},
            {"id": "J2", "inertia": 0.5, "omega0": 0.0},
        ],
        [
            {
                "id": "F1",
                "kind": "brake",
                "links": ["J2"],
                "capacity": 100.0,
                "engagement": {"step": {"time": 0.2, "before": 1.0, "after": 0.0}},
            },
            {
                "id": "F2",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "capacity": 60.0,
                "engagement": {"step": {"time": 0.3, "before": 0.0, "after": 1.0}},
            },
        ],
        [torque("T2", "J2", 20.0)],
        t_end=t_end,
    )


SHIFT = [{"kind": "shift_duration", "release": "F1", "apply": "F2"}]


def test_shift_duration() -> None:
    (duration,) = one(shift_case(), SHIFT, ref="F2.capacity")
    assert duration == pytest.approx(0.3 + 46 / 220 - 0.2, abs=1e-9)


def test_shift_duration_is_null_when_the_apply_device_never_locks() -> None:
    (duration,) = one(shift_case(t_end=0.45), SHIFT, ref="F2.capacity")
    assert duration is None


def test_shift_duration_follows_the_capacity() -> None:
    # the closed form for capacity C: lock at 0.3 + 46 / (C + (C + 20) / 0.5)
    caps = [40.0, 60.0, 90.0]
    t = vsdyn.sweep(
        shift_case(), parameters=[{"ref": "F2.capacity", "values": caps}], figures=SHIFT
    )
    got = t.column("shift_duration.F1.F2")
    want = [0.1 + 46 / (c + (c + 20) / 0.5) for c in caps]
    np.testing.assert_allclose(got, want, atol=1e-9)


def test_peak_temperature_from_a_temperature_series() -> None:
    # 20 + 5 sin(2 pi t) on [0, 1] peaks at 25 at t = 0.25 (a grid point)
    t = np.linspace(0.0, 1.0, 401)
    r = Result(time=t, series={"temperature.F1": 20 + 5 * np.sin(2 * np.pi * t)}, events=[])
    fig = DeviceFigure(kind="peak_temperature", device="F1")
    assert figures.value(fig, r) == pytest.approx(25.0, rel=1e-12)


def test_peak_temperature_without_a_thermal_model_names_the_device() -> None:
    with pytest.raises(vsdyn.StudyError, match=r"figures\[0\].*F1.*temperature\.F1"):
        vsdyn.sweep(
            clutch_case(),
            parameters=[{"ref": "F1.capacity", "values": [C]}],
            figures=[{"kind": "peak_temperature", "device": "F1"}],
        )


def test_peak_jerk_second_differences_of_a_cubic() -> None:
    # w = t^3 has d2w/dt2 = 6 t, largest at the last interior point of a non-uniform grid
    t = np.array([0.0, 0.1, 0.25, 0.5, 0.6, 1.0])
    w = t**3
    # three-point second differences are exact for quadratics, off by (h2 - h1) w'''/3 here
    h1, h2 = 0.1, 0.4
    want = 6 * 0.6 + (h2 - h1) * 6 / 3
    assert figures.peak_jerk(t, w) == pytest.approx(want, rel=1e-12)
