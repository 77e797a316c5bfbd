"""The Dormand–Prince 8(5,3) stepper and its dense output against exact solutions, at the
default settings (finding 6 of core v2: every value on the grid within 1e-6 of the exact
answer relative to the series' peak, energy residual <= 1e-8)."""

from __future__ import annotations

import math

import numpy as np

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn import integrate as rk


def test_tableau_is_consistent() -> None:
    # c_i = sum_j a_ij (row sums), weights sum to 1, error weights annihilate constants
    np.testing.assert_allclose(
        rk.RK_A[: rk.N_STAGES, : rk.N_STAGES].sum(axis=1), rk.RK_C[: rk.N_STAGES], atol=1e-14
    )  # noqa: E501
    assert abs(rk.RK_B.sum() - 1.0) < 1e-14
    assert abs(rk.RK_E5.sum()) < 1e-14 and abs(rk.RK_E3.sum()) < 1e-14


def test_decay_through_a_damper_on_the_grid() -> None:
    # J w' = -d w: w = w0 exp(-d t / J); grid values come from the 7th-order dense output
    s = scheme(
        [{"id": "A", "inertia": 2.0, "omega0": 10.0}],
        [{"id": "D", "kind": "damper", "links": ["A"], "damping": 3.0}],
        t_end=5.0,
    )
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.A"], 10.0 * np.exp(-1.5 * r.time), atol=1e-6 * 10.0)


def _oscillator(c: float, j1: float, j2: float, periods: float) -> tuple[dict, float]:  # type: ignore[type-arg]
    wn = math.sqrt(c * (j1 + j2) / (j1 * j2))
    return scheme(
        [{"id": "J1", "inertia": j1, "omega0": 5.0}, {"id": "J2", "inertia": j2, "omega0": 0.0}],
        [{"id": "E", "kind": "spring_damper", "links": ["J1", "J2"], "stiffness": c}],
        t_end=periods * 2 * math.pi / wn,
    ), wn


def _check_oscillator(c: float, j1: float, j2: float, periods: float) -> vsdyn.Result:
    # relative speed w1 - w2 = 5 cos(wn t), momentum J1 w1 + J2 w2 = 5 J1 conserved,
    # spring moment M = 5 c sin(wn t) / wn
    s, wn = _oscillator(c, j1, j2, periods)
    r = vsdyn.simulate(s)
    t = r.time
    wc = 5.0 * j1 / (j1 + j2)  # speed of the centre
    rel = 5.0 * np.cos(wn * t)
    w1 = wc + rel * j2 / (j1 + j2)
    np.testing.assert_allclose(r["omega.J1"], w1, atol=1e-6 * np.abs(w1).max())
    m = 5.0 * c / wn * np.sin(wn * t)
    np.testing.assert_allclose(r["torque.E"], m, atol=1e-6 * np.abs(m).max())
    return r


def test_two_mass_oscillator_after_twelve_periods_at_default_settings() -> None:
    r = _check_oscillator(2500.0, 1.0, 1.0, 12.0)
    assert abs(r.summary["energy"]["relative_residual"]) <= 1e-8


def test_stiff_spring_at_default_settings() -> None:
    _check_oscillator(1e8, 1e-3, 1e-2, 5.0)


def test_grid_values_converge_with_the_tolerance() -> None:
    # a clutch engagement under a sine moment: no closed form; default settings against
    # rtol 1e-12 (the converged answer), relative to each series' peak
    s = scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": 10.0}, {"id": "J2", "inertia": 2.0, "omega0": 0.0}],
        [
            {"id": "C", "kind": "clutch", "links": ["J1", "J2"], "capacity": 8.0},
            {
                "id": "E",
                "kind": "spring_damper",
                "links": ["J2", "J3"],
                "stiffness": 400.0,
                "damping": 0.5,
            },  # noqa: E501
        ],
        [torque("M", "J1", {"sine": {"amplitude": 6.0, "frequency": 2.0}})],
        t_end=4.0,
    )
    s["masses"].append({"id": "J3", "inertia": 0.5, "omega0": 0.0})
    ref = vsdyn.simulate(s, rtol=1e-12, atol=1e-12)
    r = vsdyn.simulate(s)
    for name in ("omega.J1", "omega.J2", "omega.J3", "torque.E"):
        peak = float(np.abs(ref[name]).max())
        np.testing.assert_allclose(r[name], ref[name], atol=1e-6 * peak, err_msg=name)
    assert len(r.events) == len(ref.events) > 0
    np.testing.assert_allclose(
        [e.time for e in r.events], [e.time for e in ref.events], atol=1e-7, rtol=0
    )


def test_a_step_onto_a_breakpoint_where_a_moment_jumps_is_not_rejected() -> None:
    # J w' = M(t), M = 0 before 0.4 s and 10 after, w0 = 1 on a damper-free mass: the speed
    # is 1 and then 1 + 10 (t - 0.4) / J. The steps up to 0.4 s must integrate the moment's
    # left limit there; with its right limit in the last stage every try that lands on the
    # breakpoint failed its error test and the step crept up to 0.4 s in dozens of tries.
    s = scheme(
        [{"id": "A", "inertia": 2.0, "omega0": 1.0}],
        [],
        [torque("T", "A", {"step": {"time": 0.4, "before": 0.0, "after": 10.0}})],
        t_end=1.0,
        output_interval=0.01,
    )
    r = vsdyn.simulate(s)
    exact = 1.0 + 5.0 * np.maximum(r.time - 0.4, 0.0)
    np.testing.assert_allclose(r["omega.A"], exact, atol=1e-9 * 4.0)
    assert r.summary["rejected_steps"] == 0
