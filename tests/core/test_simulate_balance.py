"""Conservation: energy balance of every example, Newton's balance of every mass, convergence."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import vsdyn
import vsdyn.examples
from vsdyn.examples import example_names


@pytest.mark.parametrize("name", example_names())
def test_energy_balance_of_every_example(name: str) -> None:
    # work of external moments = change of kinetic + elastic energy + friction, damping,
    # converter and locking losses (all accumulated as states of the same run)
    r = vsdyn.simulate(name, rtol=1e-10, atol=1e-10)
    e = r.summary["energy"]
    assert abs(e["relative_residual"]) < 1e-7, e
    assert e["friction_loss"] >= 0 and e["damping_loss"] >= 0 and e["locking_loss"] >= -1e-9


@pytest.mark.parametrize("name", example_names())
def _signal(sig: Any, t: NDArray[np.float64]) -> NDArray[np.float64]:
    """A signal of the format evaluated here, independently of the solver."""
    if isinstance(sig, int | float):
        return np.full_like(t, float(sig))
    if "table" in sig:
        pts = np.array(sig["table"], dtype=float)
        return np.interp(t, pts[:, 0], pts[:, 1])
    if "step" in sig:
        st = sig["step"]
        return np.where(t >= st["time"], st.get("after", 1.0), st.get("before", 0.0))
    w = sig["sine"]
    return w.get("offset", 0.0) + w.get("amplitude", 1.0) * np.sin(
        2 * np.pi * w.get("frequency", 1.0) * t + w.get("phase", 0.0)
    )


@pytest.mark.parametrize("name", ["case1", "case2", "case3", "clutch_startoff", "oscillator"])
def test_newton_balance_of_every_mass(name: str) -> None:
    # (19) from the outputs: J_j w_j' = M_B,j - sum_k A_jk M_k (every device's moment,
    # rigid, locked, slipping and elastic, as the result reports it), w' by central
    # differences away from events. Doubling any internal moment breaks it.
    data = vsdyn.examples.example_data(name)
    t_end = float(data["simulation"]["t_end"])
    r = vsdyn.simulate(data, rtol=1e-12, atol=1e-12, output_interval=t_end / 4000)
    srm = vsdyn.srm(data)
    t = r.time
    dt = t[1] - t[0]
    omega = np.array([r[f"omega.{m}"] for m in srm.masses])
    moments = np.array([r[f"torque.{d}"] for d in srm.devices])
    rhs = -(srm.A @ moments)
    for ld in data.get("loads", []):
        j = srm.masses.index(ld["mass"])
        if ld["kind"] == "torque":
            rhs[j] += _signal(ld["torque"], t)
        else:  # speed curve, scaled
            rhs[j] += _signal(ld.get("scale", 1.0), t) * np.interp(
                omega[j], ld["speed"], ld["torque"]
            )
    for d in data["devices"]:
        assert d["kind"] != "damper"
        if d["kind"] == "spring_damper":  # the damper part, d * relative speed
            col = srm.A[:, srm.devices.index(d["id"])]
            rhs -= np.outer(col, d.get("damping", 0.0) * (col @ omega))
    acc = (8 * (omega[:, 3:-1] - omega[:, 1:-3]) - (omega[:, 4:] - omega[:, :-4])) / (12 * dt)
    mid = t[2:-2]
    far = np.ones(mid.size, dtype=bool)
    for e in r.events:
        far &= np.abs(mid - e.time) > 3 * dt
    sigs = [ld.get("torque", ld.get("scale")) for ld in data.get("loads", [])]
    sigs += [d["engagement"] for d in data["devices"] if "engagement" in d]
    bps = [0.0, t_end] + [x for sig in sigs for x in _knots(sig)]
    for x in bps:
        far &= np.abs(mid - x) > 3 * dt
    for ld in data.get("loads", []):  # a speed curve's knots are kinks of w' too
        for v in ld.get("speed", []) if ld["kind"] == "speed_curve" else []:
            w = omega[srm.masses.index(ld["mass"])] - v
            for i in np.flatnonzero(np.sign(w[1:]) != np.sign(w[:-1])):
                far &= np.abs(mid - t[i]) > 4 * dt
    lhs = srm.inertia[:, None] * acc
    scale = np.abs(rhs).max() + 1e-300
    np.testing.assert_allclose(lhs[:, far], rhs[:, 2:-2][:, far], atol=1e-6 * scale)


def _knots(sig: Any) -> list[float]:
    if isinstance(sig, dict) and "table" in sig:
        return [float(p[0]) for p in sig["table"]]
    if isinstance(sig, dict) and "step" in sig:
        return [float(sig["step"]["time"])]
    return []


def test_event_times_and_final_speeds_converge_with_rtol() -> None:
    runs = [vsdyn.simulate("case3", rtol=tol, atol=tol) for tol in (1e-5, 1e-7, 1e-9, 1e-11)]
    times = np.array([[e.time for e in r.events] for r in runs])
    finals = np.array([r["omega.J4"][-1] for r in runs])
    d_t = np.abs(np.diff(times, axis=0)).max(axis=1)
    d_w = np.abs(np.diff(finals))
    assert d_t[-1] < 1e-7 and d_w[-1] < 1e-7
    # each tightening of the tolerance by 100 shrinks the differences
    assert d_t[2] < d_t[0] and d_w[2] < d_w[0]


def test_case3_switches_brake_then_clutch() -> None:
    r = vsdyn.simulate("case3")
    assert [(e.device, e.event) for e in r.events] == [("F2", "unlock"), ("F1", "lock")]
    t_unlock, t_lock = (e.time for e in r.events)
    assert 1.0 < t_unlock < t_lock < 1.15
    before = r.time < 0.9
    # first gear: F2 holds the ring, w1 = (1 - u) w3 = 3 w3
    np.testing.assert_allclose(r["omega.J1"][before], 3 * r["omega.J3"][before], rtol=1e-9)
    after = r.time > t_lock + 0.01
    np.testing.assert_allclose(r["omega.J1"][after], r["omega.J3"][after], rtol=1e-9)


def test_relative_residual_of_a_run_that_ends_where_it_began() -> None:
    # J = 1 at rest under 10 sin(6 pi t) for 1 s, three whole periods: w = (10 / 6 pi)(1 -
    # cos 6 pi t) ends at 0, and the external work ends at 0 too, so every term of the
    # balance is rounding; measured against them the residual was ~1 (noise over noise).
    # The largest kinetic energy on the way is 1/2 (20 / 6 pi)^2 = 0.563 J.
    s = {
        "format": "vsdyn.scheme/1",
        "name": "whole periods",
        "masses": [{"id": "J", "inertia": 1.0, "omega0": 0.0}],
        "devices": [],
        "loads": [
            {
                "id": "T",
                "kind": "torque",
                "mass": "J",
                "torque": {"sine": {"amplitude": 10.0, "frequency": 3.0}},
            }
        ],
        "simulation": {"t_end": 1.0, "output_interval": 0.001},
    }
    r = vsdyn.simulate(s)
    e = r.summary["energy"]
    assert abs(e["work_external"]) < 1e-8 and abs(e["kinetic_change"]) < 1e-8
    peak = 0.5 * float(np.max(r["omega.J"])) ** 2
    assert peak == pytest.approx(0.5 * (20.0 / (6.0 * np.pi)) ** 2, rel=1e-6)
    assert abs(e["relative_residual"]) < 1e-8


def test_relative_residual_of_a_run_at_rest() -> None:
    # J = 2 held by a brake of 50 N·m under 20 N·m: nothing moves, every term of the balance
    # is rounding (the external work was -7.5e-14 J in such a run) and so was the largest
    # kinetic energy: the ratio read -1. It is measured against the masses' kinetic
    # energy at 1 rad/s (1 J) at least
    s = {
        "format": "vsdyn.scheme/1",
        "name": "at rest",
        "masses": [{"id": "J", "inertia": 2.0, "omega0": 0.0}],
        "devices": [{"id": "B", "kind": "brake", "links": ["J"], "capacity": 50.0}],
        "loads": [{"id": "T", "kind": "torque", "mass": "J", "torque": 20.0}],
        "simulation": {"t_end": 1.0, "output_interval": 0.01},
    }
    r = vsdyn.simulate(s)
    assert r.events == [] and float(abs(r["omega.J"]).max()) < 1e-12
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-8
