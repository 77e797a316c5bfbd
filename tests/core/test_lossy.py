"""The lossy gear of devices/lossy.py (issue 9, item 3; MSL LossyGear), against closed forms
and against an independent event-driven solution of MSL's equations written here with
scipy (MSL LossyGearDemo1 and LossyGearDemo2: no published reference result is at hand).

Signs: ω_a = u ω_b; τ_a is the moment on link a (torque.<gear>), link b gets -u (τ_a - L),
L the loss (torque.<gear>.loss). Rolling with link a driving: τ_a - L = η_mf1 τ_a (minus
the bearing friction); link b driving: τ_a - L = τ_a / η_mf2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn.examples import example_data


def _gear(**kw: Any) -> dict[str, Any]:
    return {"id": "G", "kind": "lossy_gear", "links": ["A", "B"], **kw}


def _pair(
    ja: float,
    jb: float,
    gear: dict[str, Any],
    loads: list[dict[str, Any]],
    t_end: float = 1.0,
    **sim: Any,
) -> dict[str, Any]:
    return scheme(
        [{"id": "A", "inertia": ja, "omega0": sim.pop("w0", 0.0)}, {"id": "B", "inertia": jb}],
        [gear],
        loads,
        t_end=t_end,
        output_interval=0.001,
        **sim,
    )


def _at(r: vsdyn.Result, name: str, t: float) -> float:
    return float(np.interp(t, r.time, r[name]))


@pytest.mark.parametrize("eta", [0.8, 0.5, 1.0])
def test_link_a_driving_transmits_eta_times_its_moment(eta: float) -> None:
    # T on A, B free, from rest: it breaks away at once (L_max(0) = 0) and rolls forward
    # with A driving: J_b ω_b' = u η τ_a, τ_a = T - J_a u ω_b'  =>  ω_b' = u η T/(J_b + η u² J_a)
    ja, jb, u, T = 0.2, 3.0, 4.0, 10.0
    r = vsdyn.simulate(
        _pair(ja, jb, _gear(ratio=u, eta_mf1=eta, eta_mf2=0.3), [torque("T", "A", T)])
    )
    acc = u * eta * T / (jb + eta * u * u * ja)
    t = r.time
    np.testing.assert_allclose(r["omega.B"], acc * t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["omega.A"], u * acc * t, rtol=1e-9, atol=1e-12)
    tau_a = T - ja * u * acc
    k = t > 0
    np.testing.assert_allclose(r["torque.G"][k], tau_a, rtol=1e-9)
    # the loss moment (1 - η) τ_a; the moment on B is u η τ_a (Newton on B)
    np.testing.assert_allclose(r["torque.G.loss"][k], (1 - eta) * tau_a, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(jb * acc, u * (r["torque.G"] - r["torque.G.loss"])[k], rtol=1e-9)
    # loss power (1 - η) τ_a ω_a and its work, in the energy balance
    np.testing.assert_allclose(
        r["power.G.loss"], (1 - eta) * tau_a * r["omega.A"], rtol=1e-9, atol=1e-12
    )
    work = (1 - eta) * tau_a * u * acc * t[-1] ** 2 / 2
    assert r.summary["friction"]["G.loss"]["work"] == pytest.approx(work, rel=1e-8, abs=1e-12)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-8
    assert [e.event for e in r.events] == []


def test_link_b_driving_uses_eta_mf2_and_the_side_is_found_at_the_start() -> None:
    # T on B, A free: B drives, τ_a = -J_a u ω_b' < 0 forward... J_b ω_b' = T + u τ_a / η2
    #  =>  ω_b' = T / (J_b + u² J_a / η2)
    ja, jb, u, T, e2 = 0.5, 2.0, 3.0, 6.0, 0.7
    r = vsdyn.simulate(
        _pair(ja, jb, _gear(ratio=u, eta_mf1=0.9, eta_mf2=e2), [torque("T", "B", T)])
    )
    acc = T / (jb + u * u * ja / e2)
    np.testing.assert_allclose(r["omega.B"], acc * r.time, rtol=1e-9, atol=1e-12)
    tau_a = -ja * u * acc
    np.testing.assert_allclose(r["torque.G"][1:], tau_a, rtol=1e-9)
    np.testing.assert_allclose(r["torque.G.loss"][1:], (1 - 1 / e2) * tau_a, rtol=1e-9)


def test_bearing_friction_holds_below_it_and_is_a_constant_loss_above() -> None:
    # η = 1, τ_bf = 2 (both sides): T = 1.5 on A is held, T = 5 rolls with
    # (J_a + J_b / u²) ω_a' = T - 2
    ja, jb, u = 0.4, 1.6, 2.0
    g = _gear(ratio=u, tau_bf1=2.0, tau_bf2=2.0)
    held = vsdyn.simulate(_pair(ja, jb, g, [torque("T", "A", 1.5)]))
    assert np.max(np.abs(held["omega.A"])) < 1e-12 and np.all(held["lambda.G.loss"] == 0.0)
    np.testing.assert_allclose(held["torque.G.loss"], 1.5, rtol=1e-12)
    r = vsdyn.simulate(_pair(ja, jb, g, [torque("T", "A", 5.0)]))
    acc = (5.0 - 2.0) / (ja + jb / u**2)
    np.testing.assert_allclose(r["omega.A"], acc * r.time, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["torque.G.loss"][1:], 2.0, rtol=1e-9)


def test_the_driving_side_changes_where_the_moment_turns_and_the_loss_stays_continuous() -> None:
    # B spinning at 10 rad/s, T = 10 - 20 t on A: A drives until T = 0 at 0.5 s, then B's
    # momentum drives A. ω_b' = u c T / (J_b + c u² J_a), c = η1 then 1/η2 (τ_a = T J_b/(...))
    ja, jb, u, e1, e2 = 0.3, 2.0, 2.0, 0.9, 0.6
    s = _pair(
        ja,
        jb,
        _gear(ratio=u, eta_mf1=e1, eta_mf2=e2),
        [torque("T", "A", {"table": [[0.0, 10.0], [1.0, -10.0]]})],
        w0=20.0,
    )

    def acc(t: float) -> float:
        T = 10.0 - 20.0 * t
        c = e1 if T >= 0 else 1 / e2
        return u * c * T / (jb + c * u * u * ja)

    r = vsdyn.simulate(s)
    for t in (0.25, 0.5, 0.75, 1.0):
        want = 10.0 + quad(acc, 0.0, t, points=[0.5])[0]
        assert _at(r, "omega.B", t) == pytest.approx(want, rel=1e-9)
    assert r.summary["rejected_steps"] <= 2  # the kink is located, not stepped over
    loss = r["torque.G.loss"]
    assert np.max(np.abs(np.diff(loss))) < 0.02  # no jump at 0.5 s


def test_two_lossy_gears_in_series() -> None:
    # A -G1(u1, η1)-> B -G2(u2, η2)-> C, T on A, all a-driven. Unknowns ω_c', τ1, τ2:
    # J_c ω_c' = u2 η2 τ2;  J_b u2 ω_c' = u1 η1 τ1 - τ2;  J_a u1 u2 ω_c' = T - τ1
    ja, jb, jc, u1, u2, n1, n2, T = 0.1, 0.5, 4.0, 3.0, 2.5, 0.85, 0.7, 20.0
    s = scheme(
        [{"id": "A", "inertia": ja}, {"id": "B", "inertia": jb}, {"id": "C", "inertia": jc}],
        [
            {"id": "G1", "kind": "lossy_gear", "links": ["A", "B"], "ratio": u1, "eta_mf1": n1},
            {"id": "G2", "kind": "lossy_gear", "links": ["B", "C"], "ratio": u2, "eta_mf1": n2},
        ],
        [torque("T", "A", T)],
        t_end=0.5,
    )
    M = np.array([[jc, 0, -u2 * n2], [jb * u2, -u1 * n1, 1.0], [ja * u1 * u2, 1.0, 0.0]])
    acc, tau1, tau2 = np.linalg.solve(M, [0.0, 0.0, T])
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.C"], acc * r.time, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["torque.G1"][1:], tau1, rtol=1e-9)
    np.testing.assert_allclose(r["torque.G2"][1:], tau2, rtol=1e-9)


def test_efficiency_over_speed_from_the_loss_table() -> None:
    # η1(|ω_a|) = 0.9 - 0.004 |ω_a| on [0, 100]: ω_b' = u η T / (J_b + η u² J_a), ω_a = u ω_b
    ja, jb, u, T = 0.2, 1.0, 2.0, 8.0
    table = [[0.0, 0.9, 0.9, 0.0, 0.0], [100.0, 0.5, 0.5, 0.0, 0.0]]
    r = vsdyn.simulate(
        _pair(ja, jb, _gear(ratio=u, loss_table=table), [torque("T", "A", T)], t_end=2.0)
    )

    def f(_t: float, w: np.ndarray) -> list[float]:
        eta = 0.9 - 0.004 * min(abs(u * w[0]), 100.0)
        return [u * eta * T / (jb + eta * u * u * ja)]

    ref = solve_ivp(f, (0.0, 2.0), [0.0], rtol=1e-12, atol=1e-14, dense_output=True)
    np.testing.assert_allclose(r["omega.B"], ref.sol(r.time)[0], rtol=1e-8, atol=1e-10)


# --- MSL LossyGearDemo1 / Demo2 against an independent solution ----------------------------

J1, J2, U, ETA = 1.0, 1.5, 2.0, 0.5


def _t1(t: float) -> float:
    return 10.0 * math.sin(2 * math.pi * t)


def _t2(t: float) -> float:
    return -10.0 + 2.5 * t


def _tau_bf(w: float) -> float:  # Demo2's bearing friction table [[0, 0.5], [1, 1]]
    return 0.5 + 0.5 * min(abs(w), 1.0)


def _msl_bounds(mu: float) -> tuple[float, float]:
    """Loss a stuck gear holds at ideal-gear moment mu: roots of L = q(mu + L) with MSL's
    quadrant losses at w_a = 0+ and 0- (no bearing friction: tau_bf_a_0 = 0)."""

    def qp(ta: float) -> float:
        return (1 - ETA) * ta if ta > 0 else (1 - 1 / ETA) * ta

    def qm(ta: float) -> float:
        return (1 - 1 / ETA) * ta if ta > 0 else (1 - ETA) * ta

    big = 1e3 * (1 + abs(mu))
    return (
        brentq(lambda L: L - qm(mu + L), -big, big, xtol=1e-14),
        brentq(lambda L: L - qp(mu + L), -big, big, xtol=1e-14),
    )


def _reference(bearing: bool, t_end: float = 0.5) -> tuple[list[float], Callable[[float], float]]:
    """MSL's equations for the two inertias and the lossy gear (one degree of freedom,
    ω1 = U ω2), integrated phase by phase: rolling (the driving side from the sign of τ_a),
    stuck while T1 - μ (μ = -T2/U) is within the gear's and the bearing's static range."""
    static = 0.5 if bearing else 0.0
    pieces: list[tuple[float, float, Any]] = []
    events: list[float] = []

    def rolling_acc(t: float, w2: float, s: float) -> float:
        f = s * _tau_bf(U * w2) if bearing else 0.0
        for c in (ETA, 1 / ETA):
            a = (_t2(t) + U * c * (_t1(t) - f)) / (J2 + c * U * U * J1)
            tau_a = _t1(t) - f - J1 * U * a
            if (s * tau_a >= 0) == (c == ETA):
                return a
        raise AssertionError("no consistent driving side")

    def margin(t: float) -> tuple[float, float]:  # (forward, backward) breakaway margins
        mu = -_t2(t) / U
        lo, hi = _msl_bounds(mu)
        need = _t1(t) - mu
        return hi + static - need, need - (lo - static)

    t, w2, stuck = 0.0, 0.0, True
    while t < t_end - 1e-12:
        if stuck:
            grid = np.linspace(t, t_end, 2001)
            fw = [margin(x)[0] for x in grid]
            bw = [margin(x)[1] for x in grid]
            k = next((i for i in range(len(grid)) if fw[i] < 0 or bw[i] < 0), None)
            if k is None:
                pieces.append((t, t_end, None))
                break
            if k == 0:
                t_br = t
            else:
                side = 0 if fw[k] < 0 else 1
                t_br = brentq(
                    lambda x, side=side: margin(x)[side], grid[k - 1], grid[k], xtol=1e-15
                )
                events.append(t_br)
            pieces.append((t, t_br, None))
            s = 1.0 if margin(t_br + 1e-9)[0] < 0 else -1.0
            t, stuck = t_br, False
        else:

            def zero(_t: float, y: np.ndarray, t0: float = t, s0: float = s) -> float:
                return float(y[0]) if _t > t0 + 1e-9 else s0

            zero.terminal = True  # type: ignore[attr-defined]
            sol = solve_ivp(
                lambda x, y, s0=s: [rolling_acc(x, y[0], s0)],
                (t, t_end),
                [w2],
                events=zero,
                rtol=1e-12,
                atol=1e-14,
                dense_output=True,
            )
            pieces.append((t, float(sol.t[-1]), sol.sol))
            if sol.status != 1:
                break
            t, w2 = float(sol.t_events[0][0]), 0.0
            events.append(t)
            fwd, bwd = margin(t + 1e-9)
            stuck = fwd >= 0 and bwd >= 0
            if not stuck:
                s = -s

    def omega2(x: float) -> float:
        for a, b, sol in pieces:
            if a <= x <= b:
                return 0.0 if sol is None else float(sol(x)[0])
        return 0.0

    return events, omega2


@pytest.mark.parametrize("name, bearing", [("msl_lossy_gear1", False), ("msl_lossy_gear2", True)])
def test_msl_lossy_gear_demos_against_an_independent_solution(name: str, bearing: bool) -> None:
    r = vsdyn.simulate(example_data(name))
    events, omega2 = _reference(bearing)
    got = sorted({round(e.time, 9) for e in r.events if e.device == "gear.loss"})
    assert len(got) == len(events) == 4, (got, events)
    np.testing.assert_allclose(got, events, atol=1e-8)
    kinds = [e.event for e in r.events if e.device == "gear.loss"]
    assert kinds == ["lock", "unlock", "lock", "unlock"]
    want = np.array([omega2(t) for t in r.time])
    np.testing.assert_allclose(r["omega.Inertia2"], want, atol=1e-7)
    np.testing.assert_allclose(r["omega.Inertia1"], U * want, atol=2e-7)
    # MSL's check: the power lost in the gear (sum over its flanges) is the loss power
    lost = (
        r["torque.gear"] * r["omega.Inertia1"]
        - U * (r["torque.gear"] - r["torque.gear.loss"]) * r["omega.Inertia2"]
    )
    np.testing.assert_allclose(lost, r["power.gear.loss"], atol=1e-9)
    assert np.all(r["power.gear.loss"] >= -1e-12)
    # the target (1.6e-6 in Demo2 when the works were not error-controlled)
    assert abs(r.summary["energy"]["relative_residual"]) <= 1e-8


@pytest.mark.parametrize(
    "gear, path, words",
    [
        ({"ratio": 2.0, "eta_mf1": 0.0}, "eta_mf1", "> 0"),
        ({"ratio": 2.0, "eta_mf2": 1.2}, "eta_mf2", "<= 1"),
        ({"ratio": 2.0, "eta_mf1": 0.9, "tau_bf1": -1.0}, "tau_bf1", ">= 0"),
        ({"ratio": 0.0}, "ratio", "0"),
        ({"ratio": 2.0, "tau_bf1": 1.0}, "tau_bf2", "tau_bf1 must equal tau_bf2"),
        (
            {"ratio": 2.0, "loss_table": [[1, 0.9, 0.9, 0, 0], [0.5, 0.9, 0.9, 0, 0]]},
            "loss_table",
            "must increase",
        ),
        ({"ratio": 2.0, "loss_table": [[0, 0.9, 1.5, 0, 0]]}, "loss_table", "efficiencies"),
    ],
)
def test_lossy_gear_rules_name_the_device_and_field(
    gear: dict[str, Any], path: str, words: str
) -> None:
    s = _pair(1.0, 1.0, _gear(**gear), [torque("T", "A", 1.0)])
    errors = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert [(d.path, d.device) for d in errors] == [(f"devices[0].{path}", "G")], errors
    assert words in errors[0].message
    with pytest.raises(vsdyn.SchemeInvalid):
        vsdyn.simulate(s)


@pytest.mark.parametrize("eta", [1.0, 0.9])
def test_planetary_set_with_mesh_efficiency_on_the_inner_ratio(eta: float) -> None:
    # sun S (link 1) driven by T, ring R (link 2) held by a brake, carrier C (link 3) the
    # output; u = -2 (ring/sun teeth 2). The mesh loses in the carrier's frame (MSL LossyGear
    # on the carrier as support): C gets τ_a (1 - u η), so ω_c' = (1 - u η) T / (J_c + (1 -
    # u η)(1 - u) J_s): the set's efficiency (1 - u η)/(1 - u) beats the mesh's.
    js, jc, u, T = 0.05, 2.0, -2.0, 30.0
    s = scheme(
        [{"id": "S", "inertia": js}, {"id": "R", "inertia": 0.5}, {"id": "C", "inertia": jc}],
        [
            {
                "id": "P",
                "kind": "lossy_differential",
                "links": ["S", "R", "C"],
                "ratio": u,
                "eta_mf1": eta,
                "eta_mf2": 0.5,
            },
            {"id": "HOLD", "kind": "brake", "links": ["R"], "capacity": 1e6},
        ],
        [torque("T", "S", T)],
        t_end=0.5,
        output_interval=0.001,
    )
    r = vsdyn.simulate(s)
    acc = (1 - u * eta) * T / (jc + (1 - u * eta) * (1 - u) * js)
    np.testing.assert_allclose(r["omega.C"], acc * r.time, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["omega.S"], (1 - u) * acc * r.time, rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(r["omega.R"])) < 1e-12
    # the loss is (1 - η) τ_a times the relative speed ω_s - ω_c
    tau_a = T - js * (1 - u) * acc
    want = (1 - eta) * tau_a * (r["omega.S"] - r["omega.C"])
    np.testing.assert_allclose(r["power.P.loss"], want, rtol=1e-9, atol=1e-9)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-8


def test_msl_lossy_gear_demo3_where_the_driving_side_is_not_obvious() -> None:
    # lossTable [0, 0.25, 0.25, 0.625, 2.5], u = 1, J = 1e-3 both at 10 rad/s, no drive:
    # tau_bf_a = (0.625 - 2.5)/(0.25 - 4) = 0.5. A driving: -τ_a = J ω' = 0.25 τ_a - 0.625;
    # B driving: -τ_a = 4 τ_a - 2.5: both τ_a = 0.5 = tau_bf_a (the boundary), ω' = -500, so
    # it sticks at 0.02 s; L = 1 then, and the 1 N·m step at 0.5 s on B stays below the
    # 1.375 N·m it holds (L_max(μ = -1), quadrant 2: (η - 1) μ + η τ_bf2).
    r = vsdyn.simulate(example_data("msl_lossy_gear3"))
    assert [(e.time, e.event) for e in r.events] == [(pytest.approx(0.02, abs=1e-12), "lock")]
    want = np.maximum(10.0 - 500.0 * r.time, 0.0)
    np.testing.assert_allclose(r["omega.Inertia1"], want, atol=1e-9)
    np.testing.assert_allclose(r["omega.Inertia2"], want, atol=1e-9)
    coast = r.time < 0.02
    np.testing.assert_allclose(r["torque.gear"][coast], 0.5, rtol=1e-9)
    np.testing.assert_allclose(r["torque.gear.loss"][coast], 1.0, rtol=1e-9)
    # held: B's moment balance -1 = μ on B, A's 0 = τ_a; the loss carries the step
    late = r.time > 0.5
    np.testing.assert_allclose(r["torque.gear.loss"][late], 1.0, rtol=1e-9)
    assert r.summary["steps"] < 20  # no chatter between the two equal driving sides


def test_a_lossy_gear_on_a_large_scheme_uses_the_sparse_factor() -> None:
    # 299 masses joined by rigid shafts (n k > SMALL_SIZE: the sparse band path, reordered
    # by RCM), then a lossy gear to one more mass: one inertia J_a = 299 J on side a
    n, j, u, eta, T = 300, 0.01, 3.0, 0.75, 40.0
    masses = [{"id": f"M{i}", "inertia": j} for i in range(n)]
    shafts = [
        {"id": f"S{i}", "kind": "shaft", "links": [f"M{i}", f"M{i + 1}"]} for i in range(n - 2)
    ]
    gear = {"id": "G", "kind": "lossy_gear", "links": [f"M{n - 2}", f"M{n - 1}"], "ratio": u}
    gear["eta_mf1"] = eta
    s = scheme(masses, [*shafts, gear], [torque("T", "M0", T)], t_end=0.2, output_interval=0.01)
    ja = (n - 1) * j
    acc = u * eta * T / (j + eta * u * u * ja)
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r[f"omega.M{n - 1}"], acc * r.time, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["omega.M0"], u * acc * r.time, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("t_max", [250.0, 400.0])
def test_a_stuck_gear_and_a_locked_brake_behind_it_start_moving_when_no_split_holds(
    t_max: float,
) -> None:
    # A (0.5) -> lossy gear u = 2, η1 = 0.9 -> B (2.0), a 400 N·m brake on B stops both at
    # 0.575 s (ω_B = 50 - 10.53 at the end of the 0.2 s ramp, then -400/3.8 rad/s²). Then a
    # moment T on A ramps up from 1 s: stuck, τ_a = T, the brake carries u μ <= 400 and the
    # loss L = T - μ <= L_max(μ) = (1 - η) μ / η. A split exists while 0.9 T <= 200, so the
    # motion starts at T = 222.2 N·m, whatever the split said before (indeterminate set).
    s = _pair(
        0.5,
        2.0,
        _gear(ratio=2.0, eta_mf1=0.9, eta_mf2=0.8),
        [torque("T", "A", {"table": [[0.0, 0.0], [1.0, 0.0], [1.2, t_max]]})],
        t_end=1.5,
    )
    s["masses"][0]["omega0"] = 100.0
    s["masses"][1]["omega0"] = 50.0
    s["devices"].append(
        {
            "id": "K",
            "kind": "brake",
            "links": ["B"],
            "capacity": 400.0,
            "engagement": {"table": [[0.0, 0.0], [0.2, 1.0]]},
        }
    )
    r = vsdyn.simulate(s)
    stop = 0.2 + (50.0 - 40.0 / 3.8) / (400.0 / 3.8)
    locks = [e for e in r.events if e.event == "lock"]
    assert {e.device for e in locks} == {"G.loss", "K"}
    assert all(e.time == pytest.approx(stop, abs=1e-9) for e in locks)
    start = 1.0 + 0.2 * (200.0 / 0.9) / t_max
    moving = r.time[np.abs(r["omega.A"]) > 1e-9]
    assert moving[moving > 1.0][0] == pytest.approx(start, abs=1.5e-3)  # the next grid row
    gear_unlock = [e.time for e in r.events if e.device == "G.loss" and e.event == "unlock"]
    assert gear_unlock == [pytest.approx(start, abs=1e-9)]
    assert r.summary["steps"] < 40
