"""Exact solutions: Case 1, Case 2 (virtual work), the oscillator, clutch lock and breakaway."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque


def test_case1_internal_moment_and_common_acceleration() -> None:
    # METHOD §6: M_1 = (M_B1/J_1 - M_B2/J_2)/(1/J_1 + 1/J_2)
    J1, J2, MB1, MB2 = 1.0, 2.0, 100.0, -40.0
    r = vsdyn.simulate("case1", rtol=1e-10, atol=1e-10)
    M = (MB1 / J1 - MB2 / J2) / (1 / J1 + 1 / J2)
    assert M == pytest.approx(80.0)
    np.testing.assert_allclose(r["torque.S"], M, rtol=1e-9)
    acc = (MB1 + MB2) / (J1 + J2)
    np.testing.assert_allclose(r["omega.J1"], 10.0 + acc * r.time, rtol=1e-9)
    np.testing.assert_allclose(r["omega.J2"], r["omega.J1"], rtol=1e-12)


def _case2_by_virtual_work(
    J: np.ndarray, MB: np.ndarray, u: float
) -> tuple[np.ndarray, float, float]:
    """Independent coordinates q = (w1, w4): w2 = w1, w3 = (w2 - (1-u) w4)/u.
    Lagrange: (T^T J T) q'' = T^T M_B; internal moments from the masses' own equations."""
    T = np.array([[1, 0], [1, 0], [1 / u, -(1 - u) / u], [0, 1]], dtype=float)
    qdd = np.linalg.solve(T.T @ np.diag(J) @ T, T.T @ MB)
    wd = T @ qdd
    M_S = MB[0] - J[0] * wd[0]  # J1 w1' = M_B1 - M_S
    M_D = (J[2] * wd[2] - MB[2]) / u  # J3 w3' = M_B3 - (-u) M_D
    return wd, M_S, M_D


def test_case2_differential_split_matches_virtual_work() -> None:
    J = np.array([0.8, 0.1, 1.5, 3.0])
    MB = np.array([120.0, 0.0, -50.0, -200.0])
    u = -2.0
    wd, M_S, M_D = _case2_by_virtual_work(J, MB, u)
    r = vsdyn.simulate("case2", rtol=1e-10, atol=1e-10)
    assert r["torque.S"][5] == pytest.approx(M_S, rel=1e-9)
    assert r["torque.D"][5] == pytest.approx(M_D, rel=1e-9)
    for j, name in enumerate(["J1", "J2", "J3", "J4"]):
        np.testing.assert_allclose(r[f"omega.{name}"], wd[j] * r.time, rtol=1e-8, atol=1e-9)
    # the moment split of the differential: sun : ring : carrier = 1 : -u : -(1-u)
    assert -J[3] * wd[3] + MB[3] == pytest.approx((1 - u) * M_D * -1, rel=1e-9)


def test_oscillator_frequency_and_energy() -> None:
    J1, J2, c, w10 = 1.0, 2.0, 1000.0, 10.0
    r = vsdyn.simulate("oscillator", rtol=1e-10, atol=1e-10)
    wn = math.sqrt(c * (J1 + J2) / (J1 * J2))
    wbar = J1 * w10 / (J1 + J2)
    # exact: w1 = wbar + (w10 - wbar) cos(wn t), spring moment starts at 0
    np.testing.assert_allclose(r["omega.J1"], wbar + (w10 - wbar) * np.cos(wn * r.time), atol=1e-7)
    energy = 0.5 * (J1 * r["omega.J1"] ** 2 + J2 * r["omega.J2"] ** 2) + r["torque.E"] ** 2 / (
        2 * c
    )
    np.testing.assert_allclose(energy, 0.5 * J1 * w10**2, rtol=1e-8)


def _two_mass_clutch(
    w1: float,
    w2: float,
    cap: float,
    m1: object,
    m2: float,
    static_factor: float = 1.0,
    t_end: float = 3.0,
) -> dict[str, object]:
    return scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": w1}, {"id": "J2", "inertia": 2.0, "omega0": w2}],
        [
            {
                "id": "F",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "capacity": cap,
                "static_factor": static_factor,
            }
        ],
        [torque("M1", "J1", m1), torque("M2", "J2", m2)],
        t_end=t_end,
        output_interval=0.01,
        rtol=1e-10,
        atol=1e-10,
    )


def test_clutch_lock_time_and_common_speed_from_momentum() -> None:
    # slipping: w1' = (10 - 50)/1 = -40, w2' = (-5 + 50)/2 = 22.5 -> slip 100 - 62.5 t = 0
    r = vsdyn.simulate(_two_mass_clutch(100.0, 0.0, 50.0, 10.0, -5.0))
    t_lock = 100.0 / 62.5
    assert [(e.device, e.event) for e in r.events] == [("F", "lock")]
    assert r.events[0].time == pytest.approx(t_lock, abs=1e-9)
    # momentum: p(t) = p0 + (M1 + M2) t, shared by J1 + J2 after the lock
    w_common = (100.0 + 5.0 * t_lock) / 3.0
    k = int(np.searchsorted(r.time, 2.0))
    assert r["omega.J1"][k] == pytest.approx(w_common + 5.0 / 3.0 * (r.time[k] - t_lock), rel=1e-9)
    assert r["omega.J2"][k] == pytest.approx(r["omega.J1"][k], rel=1e-12)
    # the locked moment (M1/J1 - M2/J2)/(1/J1 + 1/J2) is well inside the capacity
    assert r["torque.F"][k] == pytest.approx((10.0 + 2.5) / 1.5, rel=1e-9)
    assert r["lambda.F"][k] == 0.0 and r["lambda.F"][0] == 1.0


def test_breakaway_under_ramped_moment_at_static_capacity() -> None:
    # locked: M = k t J2/(J1 + J2) = (200/3) t reaches M_static = 60 * 1.25 = 75 at t = 1.125
    r = vsdyn.simulate(
        _two_mass_clutch(0.0, 0.0, 60.0, {"table": [[0, 0], [3, 300]]}, 0.0, static_factor=1.25)
    )
    assert [(e.device, e.event) for e in r.events] == [("F", "unlock")]
    assert r.events[0].time == pytest.approx(75.0 / (200.0 / 3.0), abs=1e-9)
    k = int(np.searchsorted(r.time, 2.0))
    # after breakaway the kinetic capacity 60 acts, J1 overruns J2
    assert r["torque.F"][k] == pytest.approx(60.0, rel=1e-12)
    assert r["omega.J1"][k] > r["omega.J2"][k]
    # locked: both at w = k t^2 / (2 (J1 + J2)); then J2' = 60 / J2 = 30
    w_break = 100.0 * 1.125**2 / 2 / 3.0
    assert r["omega.J2"][k] == pytest.approx(w_break + 30.0 * (r.time[k] - 1.125), rel=1e-9)


def test_no_chatter_when_capacity_is_too_small_at_the_lock_instant() -> None:
    # J1 = 1 at 0, J2 = 2 at 10, M1 = 200, capacity 20: slip -10 -> 0 at t = 10/(220 + 10),
    # but holding the masses together needs (200/1)/(1 + 1/2) = 133 > 20: slip reverses.
    r = vsdyn.simulate(_two_mass_clutch(0.0, 10.0, 20.0, 200.0, 0.0, t_end=0.5))
    assert r.events == []
    assert set(r["lambda.F"]) == {1.0}
    slip = r["omega.J1"] - r["omega.J2"]
    assert slip[0] < 0 < slip[-1]
    t_cross = 10.0 / (220.0 + 10.0)  # w1' = 200 + 20 = 220, w2' = -20/2 = -10
    k = int(np.searchsorted(r.time, 0.3))
    assert r["omega.J1"][k] == pytest.approx(220 * t_cross + 180 * (r.time[k] - t_cross), rel=1e-9)


def test_open_clutch_lets_the_masses_pass_each_other() -> None:
    r = vsdyn.simulate(_two_mass_clutch(0.0, 1.0, 0.0, 1.0, 0.0, t_end=2.0))
    assert r.events == []
    np.testing.assert_allclose(r["omega.J1"], r.time, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r["omega.J2"], 1.0, rtol=1e-12)


def test_energy_balance_when_a_one_way_clutch_locks_at_the_start() -> None:
    # a slower than b: the clutch locks at t = 0 (a projection before the run, not a loss)
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}, {"id": "B", "inertia": 1.0, "omega0": 10.0}],
        [{"id": "W", "kind": "one_way_clutch", "links": ["A", "B"]}],
    )
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.A"], 5.0)
    assert r.summary["energy"]["locking_loss"] == 0.0
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-12
