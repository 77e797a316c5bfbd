"""Elastic shaft with backlash (MSL ElastoBacklash, devices/elastic.py; issue 9 item 4)
against closed forms: free flight across the gap takes b/Δω, an undamped contact is the
half period of the two-mass oscillator and swaps equal masses' speeds, no moment in the
gap, damping that never pulls, and b = 0 is the spring-damper."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme


def _pair(b: float, c: float = 1e4, d: float = 0.0, **kw: Any) -> dict[str, Any]:
    # A (J 1) at 2 rad/s, B (J 1) at rest; the relative angle phi_a - phi_b starts at -b/2,
    # the edge of the gap on the side A leaves
    return scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 2.0}, {"id": "B", "inertia": 1.0, "omega0": 0.0}],
        [
            {
                "id": "BL",
                "kind": "elasto_backlash",
                "links": ["A", "B"],
                "c": c,
                "d": d,
                "b": b,
                "phi_rel_start": -b / 2,
            }
        ],
        **kw,
    )


def test_free_flight_takes_b_over_slip_and_an_elastic_contact_swaps_the_speeds() -> None:
    # free: Δω = 2 crosses the gap b = 0.1 in b/Δω = 0.05 s. In contact (d = 0) the pair is
    # the oscillator w_n^2 = c (J1 + J2)/(J1 J2) = 2c: contact lasts pi / w_n, and equal
    # masses leave it with their speeds swapped; Δω = -2 then crosses back in 0.05 s.
    b, c = 0.1, 1e4
    r = vsdyn.simulate(_pair(b, c, t_end=0.2, output_interval=0.001), rtol=1e-10, atol=1e-10)
    tc = math.pi / math.sqrt(2 * c)
    want = [
        (0.05, "contact"),
        (0.05 + tc, "free"),
        (0.1 + tc, "contact"),
        (0.1 + 2 * tc, "free"),
        (0.15 + 2 * tc, "contact"),
    ]
    assert [e.event for e in r.events] == [k for _, k in want]
    np.testing.assert_allclose([e.time for e in r.events], [t for t, _ in want], atol=1e-9)
    i = int(np.searchsorted(r.time, 0.09))  # free after the first contact: swapped
    assert r["omega.A"][i] == pytest.approx(0.0, abs=1e-7)
    assert r["omega.B"][i] == pytest.approx(2.0, abs=1e-7)
    free = (r.time < 0.05 - 1e-9) | ((r.time > 0.05 + tc + 1e-9) & (r.time < 0.1 + tc - 1e-9))
    np.testing.assert_array_equal(r["torque.BL"][free], 0.0)  # no moment in the gap
    e = r.summary["energy"]
    assert abs(e["relative_residual"]) < 1e-9 and abs(e["damping_loss"]) < 1e-9, e


def test_damped_contact_never_pulls() -> None:
    # MSL's characteristic: with strong damping the contact moment would turn to pulling
    # as the masses separate; it is cut to 0 instead (the moment has the sign of the
    # contact's side), and energy is only lost
    s = _pair(0.1, 1e4, d=150.0, t_end=0.3, output_interval=0.0005)
    r = vsdyn.simulate(s, rtol=1e-10, atol=1e-10)
    ev = [(e.time, e.event) for e in r.events]
    assert [k for _, k in ev] == ["contact", "free", "contact"]  # the third on the side -
    first = r.time < ev[2][0]
    m = r["torque.BL"][first]
    assert np.all(m >= 0.0)  # on the side +, the moment only pushes
    # and it is cut: the linear law c (phi - b/2) + d w_rel would pull before separation
    dw = (r["omega.A"] - r["omega.B"])[first]
    angle = -0.05 + np.r_[0.0, np.cumsum(np.diff(r.time[first]) * 0.5 * (dw[1:] + dw[:-1]))]
    contact = angle > 0.05
    linear = 1e4 * (angle - 0.05) + 150.0 * dw
    assert np.min(linear[contact]) < -0.1 * np.max(m)
    np.testing.assert_array_equal(m[linear < 0], 0.0)
    e = r.summary["energy"]
    assert e["damping_loss"] > 0 and abs(e["relative_residual"]) < 1e-9, e


def test_without_backlash_it_is_the_spring_damper() -> None:
    # b = 0 (below MSL's 1e-10): c (phi_rel - phi_rel0) + d w_rel, as a spring_damper with
    # torque0 = c (phi_rel_start - phi_rel0)
    bl = _pair(0.0, 1e4, d=3.0, t_end=0.2)
    bl["devices"][0].update(phi_rel_start=0.01, phi_rel0=-0.02)
    sd = _pair(0.0, t_end=0.2)
    sd["devices"] = [
        {
            "id": "BL",
            "kind": "spring_damper",
            "links": ["A", "B"],
            "stiffness": 1e4,
            "damping": 3.0,
            "torque0": 1e4 * 0.03,
        }
    ]
    a, s = vsdyn.simulate(bl), vsdyn.simulate(sd)
    assert a.events == []
    for name in s.series_names:
        np.testing.assert_allclose(a[name], s[name], rtol=1e-12, atol=1e-9, err_msg=name)


def test_the_msl_backlash_example_lowers_the_eigenfrequency() -> None:
    # I1 on the spring: w_d = sqrt(c/J - (d/2J)^2), w = -phi0 (w_n^2/w_d) e^{-d t/2J} sin w_d t
    r = vsdyn.simulate("msl_backlash", rtol=1e-10, atol=1e-10)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-9
    J, c, d, phi0 = 5.0, 20e3, 50.0, math.pi / 2
    sig, wn2 = d / (2 * J), c / J
    wd = math.sqrt(wn2 - sig**2)
    t = r.time
    want = -phi0 * (wn2 / wd) * np.exp(-sig * t) * np.sin(wd * t)
    np.testing.assert_allclose(r["omega.I1"], want, atol=1e-6 * np.max(np.abs(want)))
    # I2 starts in contact, so its first event is free flight; it comes back later than I1
    # would (the gap adds b / |w|)
    assert r.events[0].device == "BL" and r.events[0].event == "free"
    assert np.all(r["omega.Fixed"] == 0.0)
    assert r.events[1].time > math.pi / wd * 0.5


@pytest.mark.parametrize(
    ("field", "value", "words"), [("c", 0.0, "> 0"), ("b", -0.1, ">= 0"), ("d", -1.0, ">= 0")]
)
def test_backlash_bounds_name_the_field(field: str, value: float, words: str) -> None:
    s = _pair(0.1)
    s["devices"][0][field] = value
    errors = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert [(d.path, d.device) for d in errors] == [(f"devices[0].{field}", "BL")]
    assert words in errors[0].message
