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


def test_a_speed_curve_is_cut_at_its_knot() -> None:
    # J w' = M(w), M piecewise linear over the speed: 100 - 4 w up to w = 5, then
    # 80 - 16 (w - 5). From rest, w = 25 (1 - exp(-4 t)) until w = 5 at t1 = ln(1.25) / 4,
    # then w = 10 - 5 exp(-16 (t - t1)). The slope of M jumps at the knot: a step across
    # it fails its error test again and again; the stepper cuts its step at the knot.
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}],
        [],
        [
            {
                "id": "ENG",
                "kind": "speed_curve",
                "mass": "A",
                "speed": [0.0, 5.0, 10.0],
                "torque": [100.0, 80.0, 0.0],
            }
        ],
        t_end=0.5,
        output_interval=1e-3,
    )
    r = vsdyn.simulate(s)
    t, t1 = r.time, math.log(1.25) / 4.0
    exact = np.where(t < t1, 25.0 * (1.0 - np.exp(-4.0 * t)), 10.0 - 5.0 * np.exp(-16.0 * (t - t1)))
    np.testing.assert_allclose(r["omega.A"], exact, atol=1e-8 * 10.0, rtol=0)
    # stepping over the knot: 20 rejected tries; cut there, the step of the steeper piece
    # is found anew (two tries)
    assert r.summary["rejected_steps"] <= 2


def test_a_mu_table_is_cut_at_its_knot_and_the_brake_stops_on_time() -> None:
    # a brake C = 10 with mu over the slip speed: 1 from 10 to 5 rad/s, then 0.5 + 0.1 w.
    # J = 1 from w = 10: w = 10 - 10 t to w = 5 at t = 0.5, then w' = -(5 + w), so
    # w = -5 + 10 exp(-(t - 0.5)): it stops at t = 0.5 + ln 2 and stays locked (no load).
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 10.0}],
        [
            {
                "id": "B",
                "kind": "brake",
                "links": ["A"],
                "capacity": 10.0,
                "mu_pos": [[0.0, 0.5], [5.0, 1.0], [10.0, 1.0]],
            }
        ],
        t_end=1.5,
        output_interval=1e-3,
    )
    r = vsdyn.simulate(s)
    t, ts = r.time, 0.5 + math.log(2.0)
    exact = np.where(t < 0.5, 10.0 - 10.0 * t, np.maximum(-5.0 + 10.0 * np.exp(-(t - 0.5)), 0.0))
    np.testing.assert_allclose(r["omega.A"], exact, atol=1e-8 * 10.0, rtol=0)
    assert [e.event for e in r.events] == ["lock"]
    assert abs(r.events[0].time - ts) < 1e-8
    # stepping over the kink at 5 rad/s and over zero slip (a |slip| folded there): 33
    # rejected tries; held on their pieces, one
    assert r.summary["rejected_steps"] <= 1


def test_a_converter_and_an_engine_curve_cross_their_knots_without_a_cascade() -> None:
    # a pump (an engine's curve on it) drives a turbine with a load through a converter;
    # from 150 rad/s and rest the speed ratio rises to 0.89 across six knots of its table
    # and the engine's speed across its knot at 200 rad/s: seven kinks. Against the
    # converged answer (rtol = atol = 1e-12); at most one rejected try per kink.
    tc = {
        "id": "TC",
        "kind": "torque_converter",
        "links": ["P", "T"],
        "speed_ratio": [0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0],
        "pump_coefficient": [8.0, 8.1, 8.0, 7.7, 7.3, 6.6, 6.0, 4.8, 2.8, 0.0],
        "torque_ratio": [2.6, 2.25, 1.9, 1.55, 1.38, 1.2, 1.1, 1.0, 1.0, 1.0],
    }
    tc["pump_coefficient"] = [v * 1e-3 for v in tc["pump_coefficient"]]
    s = scheme(
        [{"id": "P", "inertia": 1.0, "omega0": 150.0}, {"id": "T", "inertia": 5.0, "omega0": 0.0}],
        [tc],
        [
            {
                "id": "ENG",
                "kind": "speed_curve",
                "mass": "P",
                "speed": [0.0, 100.0, 200.0, 300.0],
                "torque": [300.0, 320.0, 300.0, 0.0],
            },
            torque("L", "T", -100.0),
        ],
        t_end=3.0,
        output_interval=1e-3,
    )
    ref = vsdyn.simulate(s, rtol=1e-12, atol=1e-12)
    r = vsdyn.simulate(s)
    ratio = ref["omega.T"] / ref["omega.P"]
    assert ratio.max() > 0.85 and ref["omega.P"].max() > 200.0  # the seven kinks are crossed
    for name in ("omega.P", "omega.T"):
        peak = float(np.abs(ref[name]).max())
        np.testing.assert_allclose(r[name], ref[name], atol=1e-8 * peak, rtol=0, err_msg=name)
    assert r.summary["rejected_steps"] <= 7


def test_the_step_bound_is_the_stability_region_over_the_spectral_radius() -> None:
    # J1 = J2 = 1 on a spring c = 2500: eigenvalues 0 and +-i sqrt(2 c), rho = sqrt(5000);
    # a free chain of 100 unit masses on springs c = 1e4 (199 states: the power iteration)
    # has rho = 2 sqrt(c) sin(99 pi / 200) (its highest mode). The bound is STIFF_CAP / rho
    # from an estimate of rho that is never below it (so the bound is inside the region)
    from vsdyn.model import compile_model
    from vsdyn.switching import Switching

    def cap(s: dict) -> float:  # type: ignore[type-arg]
        m = compile_model(vsdyn.load_scheme(s))
        y, st = Switching(m).initial()
        return rk.stability_cap(0.0, y, m.mf, m.mi, st.sf, st.si)

    exact = rk.STIFF_CAP / math.sqrt(5000.0)
    assert 0.95 * exact <= cap(_oscillator(2500.0, 1.0, 1.0, 1.0)[0]) <= exact
    n = 100
    masses = [{"id": f"M{k}", "inertia": 1.0, "omega0": math.sin(k)} for k in range(n)]
    springs = [
        {"id": f"E{k}", "kind": "spring_damper", "links": [f"M{k}", f"M{k + 1}"], "stiffness": 1e4}
        for k in range(n - 1)
    ]
    rho = 2.0 * math.sqrt(1e4) * math.sin((n - 1) * math.pi / (2 * n))
    bound = cap(scheme(masses, springs))
    assert 0.6 * rk.STIFF_CAP / rho <= bound <= rk.STIFF_CAP / rho
