"""Device laws: torque converter, one-way clutch, parallel brakes, speed curves."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque

TC = {
    "speed_ratio": [0.0, 0.5, 0.85, 1.0],
    "pump_coefficient": [0.08, 0.07, 0.05, 0.0],
    "torque_ratio": [2.5, 1.6, 1.0, 1.0],
}


def k(r: vsdyn.Result, t: float) -> int:
    return int(np.searchsorted(r.time, t))


def test_torque_converter_stall_moment() -> None:
    # turbine held by a brake; pump driven by exactly its load lambda(0) wp^2 -> wp constant.
    wp = 150.0
    s = scheme(
        [{"id": "P", "inertia": 1.0, "omega0": wp}, {"id": "T", "inertia": 0.5, "omega0": 0.0}],
        [
            {"id": "TC", "kind": "torque_converter", "links": ["P", "T"], **TC},
            {"id": "HOLD", "kind": "brake", "links": ["T"], "capacity": 1e5},
        ],
        [torque("ENG", "P", 0.08 * wp**2)],
        rtol=1e-10,
        atol=1e-10,
    )
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.P"], wp, rtol=1e-8)
    np.testing.assert_allclose(r["torque.TC"], 0.08 * wp**2, rtol=1e-8)
    # turbine moment K(0) lambda(0) wp^2, held by the brake
    np.testing.assert_allclose(r["torque.TC.turbine"], 2.5 * 0.08 * wp**2, rtol=1e-8)
    np.testing.assert_allclose(r["torque.HOLD"], 2.5 * 0.08 * wp**2, rtol=1e-8)
    assert r.events == []


def test_torque_converter_at_coupling_point_and_at_rest() -> None:
    # i = 1: lambda(1) = 0, nothing is transmitted; both at rest: nothing either
    for w in (100.0, 0.0):
        s = scheme(
            [{"id": "P", "inertia": 1.0, "omega0": w}, {"id": "T", "inertia": 1.0, "omega0": w}],
            [{"id": "TC", "kind": "torque_converter", "links": ["P", "T"], **TC}],
        )
        r = vsdyn.simulate(s)
        np.testing.assert_allclose(r["omega.T"], w, rtol=1e-12)
        assert np.all(r["torque.TC"] == 0.0)


def test_torque_converter_overrun_acts_as_a_coupling() -> None:
    # turbine 100, pump 50: the turbine drives the pump with lambda(0.5) wt^2 on both sides
    s = scheme(
        [{"id": "P", "inertia": 1.0, "omega0": 50.0}, {"id": "T", "inertia": 1.0, "omega0": 100.0}],
        [{"id": "TC", "kind": "torque_converter", "links": ["P", "T"], **TC}],
        t_end=0.01,
        rtol=1e-10,
        atol=1e-10,
    )
    r = vsdyn.simulate(s)
    m = 0.07 * 100.0**2
    assert r["torque.TC"][0] == pytest.approx(-m) and r["torque.TC.turbine"][0] == pytest.approx(-m)
    assert r["omega.T"][1] < 100.0 and r["omega.P"][1] > 50.0
    assert r.summary["energy"]["converter_loss"] > 0


def test_a_converter_drive_matches_a_hand_written_model_at_default_settings() -> None:
    # pump J 0.5 from 60 rad/s under 600 N m, turbine J 2 from rest against a damper of 2;
    # the converter's law by hand: M_p = lambda(i) w_p^2, M_t = K(i) M_p, i = w_t / w_p, both
    # tables linear between their knots (solve_ivp, rtol 1e-13, steps <= 1 ms). Near the
    # coupling point (i -> 0.98 at 280 rad/s) the converter is stiff (~200 1/s, growing with
    # the pump speed) and M_p is steep in w_t (93 N m per rad/s): the steps must stay inside
    # the stability region there, or the grid between them is off (torque.TC was 1.5e-6 of
    # its peak off at default settings, with the stability bound taken at t = 0)
    from scipy.integrate import solve_ivp

    jp, jt, m_eng, d = 0.5, 2.0, 600.0, 2.0
    s = scheme(
        [{"id": "P", "inertia": jp, "omega0": 60.0}, {"id": "T", "inertia": jt, "omega0": 0.0}],
        [
            {"id": "TC", "kind": "torque_converter", "links": ["P", "T"], **TC},
            {"id": "D", "kind": "damper", "links": ["T"], "damping": d},
        ],
        [torque("ENG", "P", m_eng)],
        t_end=3.0,
        output_interval=0.01,
    )

    def law(wp: np.ndarray, wt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        i = wt / wp
        mp = np.interp(i, TC["speed_ratio"], TC["pump_coefficient"]) * wp * wp
        return mp, np.interp(i, TC["speed_ratio"], TC["torque_ratio"]) * mp

    def f(t: float, y: np.ndarray) -> list[float]:
        mp, mt = law(y[0], y[1])
        return [(m_eng - mp) / jp, (mt - d * y[1]) / jt]

    r = vsdyn.simulate(s)
    h = solve_ivp(
        f, (0.0, 3.0), [60.0, 0.0], "DOP853", r.time, rtol=1e-13, atol=1e-13, max_step=1e-3
    )
    mp, mt = law(h.y[0], h.y[1])
    assert (h.y[1] / h.y[0]).max() > 0.97  # the stiff end of the last table segment is reached
    for name, exact in [
        ("omega.P", h.y[0]),
        ("omega.T", h.y[1]),
        ("torque.TC", mp),
        ("torque.TC.turbine", mt),
    ]:
        np.testing.assert_allclose(r[name], exact, atol=1e-6 * np.abs(exact).max(), err_msg=name)
    assert r.events == []


def _owc(torque2: object) -> vsdyn.Result:
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 10.0}, {"id": "B", "inertia": 2.0, "omega0": 0.0}],
        [{"id": "W", "kind": "one_way_clutch", "links": ["A", "B"]}],
        [torque("TB", "B", torque2)],
        t_end=3.0,
        rtol=1e-10,
        atol=1e-10,
    )
    return vsdyn.simulate(s)


def test_one_way_clutch_overruns_then_locks_when_the_driver_catches_up() -> None:
    # B: w = 10 t reaches A's 10 rad/s at t = 1, then both accelerate at 20/3
    r = _owc(20.0)
    assert [(e.device, e.event) for e in r.events] == [("W", "lock")]
    assert r.events[0].time == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(r["omega.A"][r.time < 1.0], 10.0, rtol=1e-12)
    assert np.all(r["torque.W"][r.time < 1.0] == 0.0)
    i = k(r, 2.0)
    assert r["omega.A"][i] == pytest.approx(10.0 + 20.0 / 3.0 * (r.time[i] - 1.0), rel=1e-9)
    # the clutch pushes A forward: M = -J_A * 20/3 < 0, the only sign it can carry
    assert r["torque.W"][i] == pytest.approx(-20.0 / 3.0, rel=1e-9)


def test_one_way_clutch_releases_instead_of_pulling() -> None:
    # the driving moment reverses at t = 2: holding A would need M > 0, so it unlocks at once
    r = _owc({"step": {"time": 2.0, "before": 20.0, "after": -20.0}})
    assert [(e.device, e.event) for e in r.events] == [("W", "lock"), ("W", "unlock")]
    assert r.events[1].time == pytest.approx(2.0, abs=1e-9)
    i = k(r, 2.5)
    w2 = 10.0 + 20.0 / 3.0
    assert r["omega.A"][i] == pytest.approx(w2, rel=1e-9)  # A coasts
    assert r["omega.B"][i] == pytest.approx(w2 - 10.0 * (r.time[i] - 2.0), rel=1e-9)
    assert np.all(r["torque.W"] <= 1e-9)


def test_parallel_brakes_lock_together_and_share_by_capacity() -> None:
    # J = 2 at 10 rad/s, brakes 30 + 10: stops at t = 2*10/40 = 0.5; the moment ramp
    # 200 (t - 0.5) exceeds the summed capacity 40 at t = 0.7; shares 3 : 1 while held
    s = scheme(
        [{"id": "A", "inertia": 2.0, "omega0": 10.0}],
        [
            {"id": "B1", "kind": "brake", "links": ["A"], "capacity": 30.0},
            {"id": "B2", "kind": "brake", "links": ["A"], "capacity": 10.0},
        ],
        [torque("T", "A", {"table": [[0, 0], [0.5, 0], [1, 100]]})],
        rtol=1e-10,
        atol=1e-10,
        output_interval=0.01,
    )
    r = vsdyn.simulate(s)
    assert [(e.time, e.event) for e in r.events][::2] == [
        (pytest.approx(0.5, abs=1e-9), "lock"),
        (pytest.approx(0.7, abs=1e-9), "unlock"),
    ]
    i = k(r, 0.6)
    assert r["torque.B1"][i] == pytest.approx(15.0) and r["torque.B2"][i] == pytest.approx(5.0)
    i = k(r, 0.9)
    assert r["omega.A"][i] == pytest.approx(
        50.0 * (r.time[i] - 0.7) ** 2, rel=1e-8
    )  # (T - 40)/J = 100 (t - 0.7)


def test_speed_curve_is_piecewise_linear_and_held() -> None:
    # M(w) = 10 - w on [0, 10] with J = 1: w = 10 (1 - exp(-t))
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}],
        [],
        [
            {
                "id": "C",
                "kind": "speed_curve",
                "mass": "A",
                "speed": [0.0, 10.0],
                "torque": [10.0, 0.0],
                "scale": 1.0,
            }
        ],
        rtol=1e-10,
        atol=1e-10,
    )
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.A"], 10 * (1 - np.exp(-r.time)), atol=1e-8)


def test_one_way_clutch_locked_with_no_moment_releases_when_a_overruns() -> None:
    # both at rest, locked with M = 0; from t = 0.5 a moment ramps on A (0 -> 10 over 1 s):
    # A overruns at once, B stays at rest; w_A(2) = 10 * 1^2 / 2 + 10 * 0.5 = 10
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}, {"id": "B", "inertia": 1.0, "omega0": 0.0}],
        [{"id": "W", "kind": "one_way_clutch", "links": ["A", "B"]}],
        [torque("T", "A", {"table": [[0.5, 0], [1.5, 10]]})],
        t_end=2.0,
    )
    r = vsdyn.simulate(s)
    assert [(e.device, e.event) for e in r.events] == [("W", "unlock")]
    assert r.events[0].time == pytest.approx(0.5, abs=1e-6)
    assert abs(r["omega.B"][-1]) < 1e-9 and r["omega.A"][-1] == pytest.approx(10.0, rel=1e-9)


# --- eddy current brake (MSL EddyCurrentTorque) ----------------------------------------


def _eddy(**brake: Any) -> dict[str, Any]:
    return scheme(
        [{"id": "J", "inertia": 2.0, "omega0": 30.0}],
        [{"id": "EB", "kind": "eddy_current_brake", "links": ["J"], **brake}],
        t_end=0.5,
        output_interval=0.005,
    )


def test_an_eddy_current_brake_at_a_fixed_temperature_follows_its_closed_form() -> None:
    # M = 2 tau x / (1 + x²), x = w / w_n: J w' = -M separates, J (ln w + w² / (2 w_n²))
    # = -2 tau t / w_n + const; at 313.15 K with alpha 0.004 the nominal speed is 8 x 1.08
    tau, wn = 50.0, 8.0 * (1.0 + 0.004 * 20.0)
    r = vsdyn.simulate(_eddy(tau_nominal=50.0, w_nominal=8.0, alpha20=0.004, temperature0=313.15))
    w = r["omega.J"]
    lhs = 2.0 * (np.log(w / 30.0) + (w**2 - 900.0) / (2.0 * wn**2))
    np.testing.assert_allclose(lhs, -2.0 * tau * r.time / wn, rtol=0, atol=1e-8 * 100.0)
    x = w / wn
    np.testing.assert_allclose(r["torque.EB"], 2.0 * tau * x / (1.0 + x * x), rtol=1e-12)
    assert "temperature.EB" not in r.series and r.events == []
    e = r.summary["energy"]
    assert e["damping_loss"] == pytest.approx(-e["kinetic_change"], rel=1e-9)


def test_an_eddy_current_brake_with_no_excitation_before_its_ramp_and_a_cooled_disc() -> None:
    # excitation 0 until 0.1 s (values below 0 mean 0): the speed holds; then it ramps to 1
    # at 0.2 s and the disc heats, cooled through G to the ambient: C T' = P - G (T - T_a).
    # Against the law written out by hand (solve_ivp on each piece of the ramp)
    from scipy.integrate import solve_ivp

    r = vsdyn.simulate(
        _eddy(
            tau_nominal=50.0,
            w_nominal=8.0,
            excitation={"table": [[0.0, -1.0], [0.1, 0.0], [0.2, 1.0]]},
            alpha20=0.004,
            heat_capacity=5.0,
            thermal_conductance=2.0,
            ambient_temperature=300.0,
        )
    )
    before = r.time <= 0.1
    assert np.all(r["omega.J"][before] == 30.0) and np.all(r["torque.EB"][before] == 0.0)

    def f(t: float, y: np.ndarray) -> list[float]:
        w, temp = y
        e = min(1.0, max(0.0, (t - 0.1) * 10.0))
        x = w / (8.0 * (1.0 + 0.004 * (temp - 293.15)))
        m = 2.0 * 50.0 * e * x / (1.0 + x * x)
        return [-m / 2.0, (m * w - 2.0 * (temp - 300.0)) / 5.0]

    y, hand = [30.0, 300.0], np.empty((2, r.time.size))
    for a, b in ((0.0, 0.1), (0.1, 0.2), (0.2, 0.5)):
        sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=1e-13, atol=1e-13, dense_output=True)
        on = (r.time >= a) & (r.time <= b)
        hand[:, on] = sol.sol(r.time[on])
        y = list(sol.y[:, -1])
    np.testing.assert_allclose(r["omega.J"], hand[0], rtol=0, atol=1e-8 * 30.0)
    np.testing.assert_allclose(r["temperature.EB"], hand[1], rtol=0, atol=1e-8 * 300.0)
    assert r["temperature.EB"][-1] > 310.0
    e = r.summary["energy"]
    assert e["damping_loss"] == pytest.approx(-e["kinetic_change"], rel=1e-9)


@pytest.mark.parametrize(
    ("brake", "field", "words"),
    [
        ({"thermal_conductance": 1.0}, "thermal_conductance", "needs heat_capacity"),
        ({"alpha20": 0.01, "temperature0": 150.0}, "alpha20", "must stay > 0"),
        ({"w_nominal": 0.0}, "w_nominal", "> 0"),
    ],
)
def test_eddy_current_brake_rules_name_the_field(
    brake: dict[str, Any], field: str, words: str
) -> None:
    s = _eddy(**{"tau_nominal": 10.0, "w_nominal": 5.0, **brake})
    errors = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert [(d.path, d.device) for d in errors] == [(f"devices[0].{field}", "EB")], errors
    assert words in errors[0].message
