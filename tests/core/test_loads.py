"""External moments: the road load of a vehicle (devices/loads.py) against closed forms."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme

M, R, U = 1500.0, 0.3, 4.0  # vehicle kg, wheel radius m, mass speed per wheel speed
JV = M * R**2 / U**2  # the vehicle reduced to rotation at the mass: 8.4375 kg·m²


def _vehicle(omega0: float, t_end: float, **road: Any) -> dict[str, Any]:
    load = {"id": "ROAD", "kind": "road_load", "mass": "V", "vehicle_mass": M}
    load |= {"wheel_radius": R, "ratio": U, **road}
    return scheme([{"id": "V", "inertia": JV, "omega0": omega0}], [], [load], t_end=t_end)


def test_aerodynamic_drag_coast_down() -> None:
    # J w' = -k w^2, k = rho cdA r^3 / (2 u^3): w = w0 / (1 + k w0 t / J)
    rho, cda, w0 = 1.2, 0.8, 400.0
    r = vsdyn.simulate(_vehicle(w0, 20.0, drag_area=cda, air_density=rho))
    k = 0.5 * rho * cda * R**3 / U**3
    exact = w0 / (1.0 + k * w0 * r.time / JV)
    np.testing.assert_allclose(r["omega.V"], exact, rtol=0, atol=1e-6 * w0)
    # the moment is the external load's: work done = the kinetic energy lost
    e = r.summary["energy"]
    assert abs(e["relative_residual"]) <= 1e-8
    assert e["work_external"] == pytest.approx(0.5 * JV * (exact[-1] ** 2 - w0**2), rel=1e-6)


def test_grade_and_rolling_resistance_decelerate_uniformly() -> None:
    # above the rolling speed: J w' = -m g (sin a + f_r cos a) r / u, a constant
    a, fr, g, w0 = 0.05, 0.012, 9.81, 300.0
    r = vsdyn.simulate(_vehicle(w0, 5.0, grade=a, rolling_resistance=fr))
    decel = M * g * (math.sin(a) + fr * math.cos(a)) * R / U / JV
    np.testing.assert_allclose(r["omega.V"], w0 - decel * r.time, rtol=0, atol=1e-6 * w0)


def test_grade_over_time_is_a_signal() -> None:
    # flat until 1 s, then 0.1 rad uphill: the speed falls only after the step
    w0 = 200.0
    r = vsdyn.simulate(_vehicle(w0, 2.0, grade={"step": {"time": 1.0, "after": 0.1}}))
    decel = M * 9.81 * math.sin(0.1) * R / U / JV
    exact = w0 - decel * np.maximum(r.time - 1.0, 0.0)
    np.testing.assert_allclose(r["omega.V"], exact, rtol=0, atol=1e-6 * w0)


def test_a_vehicle_at_rest_on_a_flat_road_stays_at_rest() -> None:
    r = vsdyn.simulate(_vehicle(0.0, 1.0, rolling_resistance=0.015, drag_area=0.7))
    assert np.max(np.abs(r["omega.V"])) == 0.0


def test_rolling_resistance_fades_below_the_rolling_speed() -> None:
    # below v0 the force is f_r m g v / v0: J w' = -c w, c = f_r m g r^2 / (u^2 v0)
    fr, v0 = 0.01, 0.5
    w0 = 0.2 * v0 * U / R  # 0.1 m/s
    r = vsdyn.simulate(_vehicle(w0, 2.0, rolling_resistance=fr, rolling_speed=v0))
    c = fr * M * 9.81 * R**2 / (U**2 * v0)
    np.testing.assert_allclose(r["omega.V"], w0 * np.exp(-c * r.time / JV), atol=1e-6 * w0)


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("vehicle_mass", 0.0, "vehicle_mass must be > 0"),
        ("wheel_radius", -0.3, "wheel_radius must be > 0"),
        ("ratio", 0.0, "ratio must be != 0"),
        ("rolling_resistance", -0.01, "rolling_resistance must be >= 0"),
        ("grade", 2.0, "within (-pi/2, pi/2)"),
        ("grade", {"sine": {"amplitude": 1.0, "offset": 1.0}}, "within (-pi/2, pi/2)"),
    ],
)
def test_bad_road_load_parameters_are_named(field: str, value: Any, rule: str) -> None:
    s = _vehicle(10.0, 1.0, **{field: value})
    diags = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert [(d.path, d.device) for d in diags] == [(f"loads[0].{field}", "ROAD")]
    assert rule in diags[0].message
