"""Friction laws of devices/friction.py (issue 9, items 1, 2 and 5), each against a closed
form: MSL's fn_max/cgeo/f_normalized form equals today's capacity, a slipping moment that
follows mu(|Δω|) with the static value peak * mu(0), clutch heat (adiabatic and with a
conductance), fade by mu(T), bearing friction to the ground, and the rules between fields."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque


def _i(r: vsdyn.Result, t: float) -> int:
    return int(np.searchsorted(r.time, t - 1e-12))


def _engagement(**law: Any) -> dict[str, Any]:
    # J1 0.5 at 100 rad/s driven by 50, J2 2.0 braked by 20: a 60 N·m clutch locks at ~2.5 s
    return scheme(
        [{"id": "J1", "inertia": 0.5, "omega0": 100.0}, {"id": "J2", "inertia": 2.0}],
        [{"id": "F1", "kind": "clutch", "links": ["J1", "J2"], **law}],
        [torque("T1", "J1", 50.0), torque("T2", "J2", -20.0)],
        t_end=3.0,
        output_interval=0.001,
    )


@pytest.mark.parametrize(
    "msl",
    [
        # cgeo fn_max mu = 0.15 * 1000 * 0.4 = 60, f_normalized the same ramp
        {"fn_max": 1000.0, "cgeo": 0.15, "mu_pos": [[0.0, 0.4]]},
        # MSL's default mu_pos [0, 0.5]: 120 * 0.5 = 60
        {"fn_max": 120.0},
        # a constant table over slip is a constant mu
        {"fn_max": 400.0, "cgeo": 0.3, "mu_pos": [[0.0, 0.5], [50.0, 0.5], [200.0, 0.5]]},
    ],
)
def test_constant_mu_gives_todays_capacity_exactly(msl: dict[str, Any]) -> None:
    ramp = {"table": [[0, 0], [0.1, 1]]}
    old = vsdyn.simulate(_engagement(capacity=60.0, engagement=ramp, static_factor=1.2))
    new = vsdyn.simulate(_engagement(**msl, f_normalized=ramp, peak=1.2))
    assert old.series_names == new.series_names
    assert [(e.device, e.event) for e in old.events] == [("F1", "lock")]
    assert [(e.device, e.event) for e in new.events] == [("F1", "lock")]
    assert new.events[0].time == pytest.approx(old.events[0].time, rel=1e-12)
    for name in old.series_names:
        np.testing.assert_allclose(new[name], old[name], rtol=1e-12, atol=1e-9, err_msg=name)


def _stribeck(peak: float) -> dict[str, Any]:
    # J 1 at 10 rad/s, brake C = 100 with mu(w) = 0.5 - 0.02 w (w in [0, 10]); a load
    # 100 (t - 0.5) from 0.5 s on
    return scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 10.0}],
        [
            {
                "id": "B",
                "kind": "brake",
                "links": ["A"],
                "capacity": 100.0,
                "mu_pos": [[0.0, 0.5], [10.0, 0.3]],
                "peak": peak,
            }
        ],
        [torque("T", "A", {"table": [[0, 0], [0.5, 0], [2.5, 200]]})],
        t_end=1.3,
        output_interval=0.001,
    )


def test_slipping_moment_follows_mu_of_slip_and_breakaway_uses_peak_mu0() -> None:
    # slipping: w' = -100 (0.5 - 0.02 w) = 2 w - 50 -> w = 25 - 15 e^{2t}, at rest at
    # t_s = ln(5/3)/2 with the friction work J w0^2 / 2 = 50 J. Held, it breaks away when
    # 100 (t - 0.5) = peak mu(0) C = 1.2 * 50 = 60, at 1.1 s; then (kinetic 50 < 60)
    # w' - 2 w = 100 t - 100 -> w = 25 - 50 t + 30 e^{2 (t - 1.1)}.
    r = vsdyn.simulate(_stribeck(1.2))
    ev = [(e.device, e.event) for e in r.events]
    assert ev == [("B", "lock"), ("B", "unlock")]
    t_s = math.log(5.0 / 3.0) / 2.0
    assert r.events[0].time == pytest.approx(t_s, abs=1e-9)
    assert r.events[1].time == pytest.approx(1.1, abs=1e-9)
    t = r.time
    before = t < t_s - 1e-9
    np.testing.assert_allclose(r["omega.A"][before], 25 - 15 * np.exp(2 * t[before]), atol=1e-7)
    after = t > 1.1 + 1e-9
    want = 25 - 50 * t[after] + 30 * np.exp(2 * (t[after] - 1.1))
    np.testing.assert_allclose(r["omega.A"][after], want, atol=1e-7)
    np.testing.assert_allclose(
        r["torque.B"][before], 100 * (0.5 - 0.02 * r["omega.A"][before]), rtol=1e-9
    )
    assert r["work.B"][_i(r, 1.0)] == pytest.approx(50.0, rel=1e-9)
    e = r.summary["energy"]
    assert abs(e["relative_residual"]) < 1e-9, e


def test_without_peak_the_brake_breaks_away_at_mu0() -> None:
    # static = mu(0) C = 50: the load 100 (t - 0.5) reaches it at 1.0 s
    r = vsdyn.simulate(_stribeck(1.0))
    assert r.events[1].event == "unlock"
    assert r.events[1].time == pytest.approx(1.0, abs=1e-9)


def _heated(heat: dict[str, Any], **kw: Any) -> dict[str, Any]:
    return scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 10.0}],
        [{"id": "B", "kind": "brake", "links": ["A"], "capacity": 20.0, **heat}],
        **kw,
    )


def test_adiabatic_temperature_rise_is_friction_work_over_heat_capacity() -> None:
    # J 1 at 10 rad/s stopped by 20 N·m at 0.5 s: friction work J w0^2 / 2 = 50 J, so with
    # C_th = 25 J/K and no conductance T rises by W(t) / C_th, 2 K in all
    r = vsdyn.simulate(_heated({"heat_capacity": 25.0, "temperature0": 300.0}, t_end=1.0))
    w = 10.0 - 20.0 * np.minimum(r.time, 0.5)
    work = (100.0 - w**2) / 2.0
    np.testing.assert_allclose(r["temperature.B"], 300.0 + work / 25.0, atol=1e-9)
    f = r.summary["friction"]["B"]
    assert f["peak_temperature"] == pytest.approx(302.0, abs=1e-9)
    assert f["final_temperature"] == pytest.approx(302.0, abs=1e-9)
    assert f["work"] == pytest.approx(50.0, rel=1e-9)


def test_temperature_with_conductance_is_the_first_order_lag() -> None:
    # A turns at 10 rad/s against the brake, held there by a 20 N·m drive: friction power
    # P = 200 W. C_th dT/dt = P - G (T - T_a), T(0) = T_a: T = T_a + (P / G)(1 - e^{-t/tau}),
    # tau = C_th / G = 2 s, P / G = 4 K
    s = _heated(
        {"heat_capacity": 100.0, "thermal_conductance": 50.0, "ambient_temperature": 290.0},
        loads=[torque("T", "A", 20.0)],
        t_end=4.0,
        output_interval=0.01,
    )
    r = vsdyn.simulate(s)
    np.testing.assert_allclose(r["omega.A"], 10.0, rtol=1e-12)
    want = 290.0 + 4.0 * (1.0 - np.exp(-r.time / 2.0))
    np.testing.assert_allclose(r["temperature.B"], want, atol=1e-8)
    assert r.summary["friction"]["B"]["peak_temperature"] == pytest.approx(want[-1], abs=1e-8)
    # no thermal model: no temperature series, None in the summary
    r0 = vsdyn.simulate(_heated({}, t_end=0.1))
    assert not [n for n in r0.series_names if n.startswith("temperature.")]
    assert r0.summary["friction"]["B"]["peak_temperature"] is None


def test_fade_by_mu_of_temperature_stops_the_mass_later() -> None:
    # mu_T = 1 - k (T - T0), k = 0.005 /K; adiabatic, T - T0 = (J w0^2 - J w^2) / (2 C_th).
    # So w' = -(C/J)(1 - a w0^2 + a w^2), a = k J / (2 C_th): with b^2 = (1 - a w0^2)/a,
    # w(t) = b tan(atan(w0/b) - C a b t / J), at rest at t_s = J atan(w0/b) / (C a b)
    J, w0, C, cth, k = 1.0, 20.0, 50.0, 20.0, 0.005
    s = scheme(
        [{"id": "A", "inertia": J, "omega0": w0}],
        [
            {
                "id": "B",
                "kind": "brake",
                "links": ["A"],
                "capacity": C,
                "heat_capacity": cth,
                "temperature0": 300.0,
                "mu_temperature": [[300.0, 1.0], [400.0, 0.5]],
            }
        ],
        t_end=0.5,
        output_interval=0.001,
    )
    r = vsdyn.simulate(s)
    a = k * J / (2 * cth)
    b = math.sqrt((1 - a * w0**2) / a)
    t_s = J * math.atan(w0 / b) / (C * a * b)
    assert t_s > w0 * J / C  # later than without fade (0.4 s)
    assert [(e.device, e.event) for e in r.events] == [("B", "lock")]
    assert r.events[0].time == pytest.approx(t_s, abs=1e-9)
    t = r.time[r.time < t_s]
    want = b * np.tan(math.atan(w0 / b) - C * a * b * t / J)
    np.testing.assert_allclose(r["omega.A"][: t.size], want, atol=1e-8)
    assert r.summary["friction"]["B"]["peak_temperature"] == pytest.approx(
        300.0 + J * w0**2 / (2 * cth), abs=1e-8
    )


def _bearing(w0: float, tau: list[list[float]], peak: float = 1.0, **kw: Any) -> dict[str, Any]:
    return scheme(
        [{"id": "A", "inertia": 1.0, "omega0": w0}],
        [{"id": "BF", "kind": "bearing_friction", "links": ["A"], "tau_pos": tau, "peak": peak}],
        **kw,
    )


@pytest.mark.parametrize("sense", [1.0, -1.0])
def test_bearing_friction_slows_sticks_and_breaks_away_at_peak_tau0(sense: float) -> None:
    # tau(|w|) = 2 + 0.2 |w| against the rotation: from 10 rad/s w = 20 e^{-t/5} - 10, at rest
    # at 5 ln 2. Held, a load (t - 4) breaks it away at peak tau(0) = 3, t = 7; then
    # w' + 0.2 w = t - 6 -> w = 5 t - 55 + 20 e^{-(t - 7)/5}. Mirrored for the other sense.
    s = _bearing(
        10.0 * sense,
        [[0.0, 2.0], [10.0, 4.0]],
        peak=1.5,
        loads=[torque("T", "A", {"table": [[0, 0], [4, 0], [9, 5 * sense]]})],
        t_end=8.0,
        output_interval=0.01,
    )
    r = vsdyn.simulate(s)
    assert [(e.device, e.event) for e in r.events] == [("BF", "lock"), ("BF", "unlock")]
    assert r.events[0].time == pytest.approx(5 * math.log(2), abs=1e-9)
    assert r.events[1].time == pytest.approx(7.0, abs=1e-9)
    t = r.time
    early = t < 5 * math.log(2) - 1e-9
    np.testing.assert_allclose(
        r["omega.A"][early], sense * (20 * np.exp(-t[early] / 5) - 10), atol=1e-7
    )
    held = (t > 3.5) & (t < 7.0 - 1e-9)
    np.testing.assert_allclose(r["omega.A"][held], 0.0, atol=1e-12)
    late = t > 7.0 + 1e-9
    want = 5 * t[late] - 55 + 20 * np.exp(-(t[late] - 7) / 5)
    np.testing.assert_allclose(r["omega.A"][late], sense * want, atol=1e-7)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-9


def test_bearing_friction_without_static_moment_passes_zero_speed_smoothly() -> None:
    # tau(|w|) = |w| (|w| <= 1), no moment at rest, so it never sticks: with a load -0.5
    # w' = -0.5 - w on both sides of zero, w = -0.5 + e^{-t} through 0 at ln 2, no event
    s = _bearing(0.5, [[0.0, 0.0], [1.0, 1.0]], loads=[torque("T", "A", -0.5)], t_end=3.0)
    r = vsdyn.simulate(s)
    assert r.events == []
    np.testing.assert_allclose(r["omega.A"], -0.5 + np.exp(-r.time), atol=1e-8)


@pytest.mark.parametrize(
    ("law", "path", "words"),
    [
        ({"capacity": 10.0, "fn_max": 100.0}, "capacity", "either capacity or fn_max"),
        ({}, "capacity", "either capacity or fn_max"),
        ({"capacity": 10.0, "cgeo": 0.2}, "cgeo", "with fn_max only"),
        ({"capacity": 10.0, "engagement": 0.5, "f_normalized": 1.0}, "f_normalized", "not both"),
        ({"capacity": 10.0, "peak": 1.5, "static_factor": 1.2}, "peak", "not both"),
        ({"capacity": 10.0, "mu_pos": [[1.0, 0.3], [0.5, 0.4]]}, "mu_pos", "must increase"),
        ({"capacity": 10.0, "mu_pos": [[0.0, -0.1]]}, "mu_pos", ">= 0"),
        ({"capacity": 10.0, "thermal_conductance": 5.0}, "thermal_conductance", "heat_capacity"),
        ({"capacity": 10.0, "heat_capacity": 0.0}, "heat_capacity", "> 0"),
        ({"fn_max": -1.0}, "fn_max", ">= 0"),
        ({"capacity": 10.0, "peak": 0.5}, "peak", ">= 1"),
    ],
)
def test_friction_rules_name_the_device_and_field(
    law: dict[str, Any], path: str, words: str
) -> None:
    s = _engagement(**law)
    errors = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert [(d.path, d.device) for d in errors] == [(f"devices[0].{path}", "F1")], errors
    assert words in errors[0].message
    with pytest.raises(vsdyn.SchemeInvalid):
        vsdyn.simulate(s)


def test_a_saved_scheme_with_every_default_stays_valid() -> None:
    # Scheme.to_dict writes the defaults of the new fields (cgeo 1, ambient 293.15 K, ...):
    # the rules look at values, so the saved file loads and validates as it was
    for name in ("mzkt7922", "coupled_clutches", "msl_backlash"):
        data = vsdyn.load_scheme(name).to_dict()
        assert "cgeo" in data["devices"][0] or data["devices"][0]["kind"] != "clutch"
        assert not [d for d in vsdyn.validate(data) if d.severity == "error"], name


def test_bearing_friction_table_rules() -> None:
    errors = vsdyn.validate(_bearing(1.0, [[0.0, 1.0], [0.0, 2.0]]))
    assert [(d.path, d.device) for d in errors] == [("devices[0].tau_pos", "BF")]
    errors = vsdyn.validate(_bearing(1.0, [[0.0, -1.0]]))
    assert [(d.path, d.device) for d in errors] == [("devices[0].tau_pos", "BF")]


def _upshift(**trigger: Any) -> dict[str, Any]:
    # A (J 1) from rest under 10 N·m; brake B (20 N·m) whose 0.1 s ramp starts on a trigger
    return scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}],
        [
            {
                "id": "B",
                "kind": "brake",
                "links": ["A"],
                "capacity": 20.0,
                "engagement": {"table": [[0.0, 0.0], [0.1, 1.0]]},
                "trigger": trigger,
            }
        ],
        [torque("T", "A", 10.0)],
        t_end=1.5,
        output_interval=0.001,
    )


def test_a_trigger_starts_the_engagement_when_the_speed_crosses_its_value() -> None:
    # w = 10 t reaches 5 at 0.5 s: the ramp runs from there, w = 5 + 10 s - 100 s^2
    # (s = t - 0.5 <= 0.1), then w' = 10 - 20: w = 5 - 10 (s - 0.1), at rest at t = 1.1,
    # where the brake locks and holds the 10 N·m
    r = vsdyn.simulate(_upshift(series="omega.A", above=5.0))
    assert [(e.device, e.event) for e in r.events] == [("B", "trigger"), ("B", "lock")]
    np.testing.assert_allclose([e.time for e in r.events], [0.5, 1.1], atol=1e-9)
    t = r.time
    s = t - 0.5
    want = np.where(
        s < 0, 10 * t, np.where(s < 0.1, 5 + 10 * s - 100 * s**2, np.maximum(5 - 10 * (s - 0.1), 0))
    )
    np.testing.assert_allclose(r["omega.A"], want, atol=1e-9)
    np.testing.assert_allclose(r["torque.B"][t > 1.1 + 1e-9], 10.0, rtol=1e-9)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-9


@pytest.mark.parametrize(
    "trigger",
    [
        # lock-up at a speed ratio: omega.T / omega.P above 0.8
        {"series": "omega.T", "ratio_to": "omega.P", "above": 0.8},
        # a slip falling to a value: slip.F = w_P - w_T below 20
        {"series": "slip.F", "below": 20.0},
    ],
)
def test_a_trigger_on_a_speed_ratio_or_a_slip_is_located(trigger: dict[str, Any]) -> None:
    # P coasts at 100 rad/s, T (J 1) accelerated by 50 N·m: w_T = 50 t; both conditions
    # hold from w_T = 80, t = 1.6; then the clutch (100 N·m after a 10 ms ramp) locks the two
    s = scheme(
        [{"id": "P", "inertia": 1.0, "omega0": 100.0}, {"id": "T", "inertia": 1.0}],
        [
            {
                "id": "F",
                "kind": "clutch",
                "links": ["P", "T"],
                "capacity": 100.0,
                "engagement": {"table": [[0.0, 0.0], [0.01, 1.0]]},
                "trigger": trigger,
            }
        ],
        [torque("M", "T", 50.0)],
        t_end=2.0,
    )
    r = vsdyn.simulate(s)
    assert [(e.device, e.event) for e in r.events] == [("F", "trigger"), ("F", "lock")]
    assert r.events[0].time == pytest.approx(1.6, abs=1e-9)
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-9
    # before the trigger the clutch is open: P keeps its speed
    before = r.time < 1.6
    np.testing.assert_allclose(r["omega.P"][before], 100.0, rtol=1e-12)


@pytest.mark.parametrize(
    ("trigger", "path", "words"),
    [
        ({"series": "omega.X", "above": 1.0}, "trigger.series", "no series"),
        (
            {"series": "omega.J1", "ratio_to": "work.F1", "above": 1.0},
            "trigger.ratio_to",
            "no series",
        ),
        ({"series": "omega.J1", "above": 1.0, "below": 2.0}, "trigger", "either above or below"),
        ({"series": "omega.J1"}, "trigger", "either above or below"),
    ],
)
def test_trigger_rules_name_the_field(trigger: dict[str, Any], path: str, words: str) -> None:
    errors = [d for d in vsdyn.validate(_engagement(capacity=10.0, trigger=trigger))]
    assert [(d.path, d.device) for d in errors] == [(f"devices[0].{path}", "F1")], errors
    assert words in errors[0].message


def _road(w0: float, **road: Any) -> dict[str, Any]:
    # a 1000 kg vehicle on wheels of r = 0.3 m, reduced to one mass J = m r^2 = 90 kg·m²
    return scheme(
        [{"id": "V", "inertia": 90.0, "omega0": w0}],
        [
            {
                "id": "RL",
                "kind": "road_load",
                "links": ["V"],
                "vehicle_mass": 1000.0,
                "wheel_radius": 0.3,
                **road,
            }
        ],
        t_end=10.0,
        output_interval=0.01,
    )


def test_air_drag_coast_down() -> None:
    # J w' = -k w^2, k = rho/2 cd_a r^3 = 0.6 * 0.6 * 0.027: w = w0 / (1 + k w0 t / J)
    r = vsdyn.simulate(_road(100.0, cd_a=0.6))
    k = 0.5 * 1.2 * 0.6 * 0.3**3
    np.testing.assert_allclose(r["omega.V"], 100.0 / (1 + k * 100.0 * r.time / 90.0), rtol=1e-9)
    # the whole road load in the device's sign (positive brakes w > 0): the drag alone
    np.testing.assert_allclose(r["torque.RL.total"], k * r["omega.V"] ** 2, rtol=1e-12)
    assert np.all(r["torque.RL"] == 0.0)
    e = r.summary["energy"]
    assert e["work_external"] == pytest.approx(e["kinetic_change"], rel=1e-9)
    assert r.events == []


@pytest.mark.parametrize(("f", "holds"), [(0.06, True), (0.01, False)])
def test_rolling_resistance_holds_a_vehicle_on_a_grade_or_it_rolls_back(
    f: float, holds: bool
) -> None:
    # grade 0.05 rad: m g r sin = 147.03 N·m downhill. Rolling resistance f m g r holds a
    # standing vehicle like a brake: f = 0.06 gives 176.5 (held, carrying the grade moment);
    # f = 0.01 gives 29.4, and it rolls back with J w' = -147.03 + 29.42
    g = 9.80665
    down = 1000 * g * 0.3 * math.sin(0.05)
    roll = f * 1000 * g * 0.3
    r = vsdyn.simulate(_road(0.0, grade=0.05, rolling_resistance=f))
    assert r.events == []
    if holds:
        np.testing.assert_allclose(r["omega.V"], 0.0, atol=1e-12)
        np.testing.assert_allclose(r["torque.RL"], -down, rtol=1e-12)
        assert r["lambda.RL"][-1] == 0.0
        # the whole road load on a held vehicle: the rolling resistance carries the grade
        np.testing.assert_allclose(r["torque.RL.total"], 0.0, atol=1e-12 * down)
    else:
        np.testing.assert_allclose(r["omega.V"], (-down + roll) / 90.0 * r.time, rtol=1e-9)
        np.testing.assert_allclose(r["torque.RL"][1:], -roll, rtol=1e-12)
        # J w' = -(the whole road load): down - roll, braking the roll back
        np.testing.assert_allclose(r["torque.RL.total"][1:], down - roll, rtol=1e-12)
        e = r.summary["energy"]
        assert e["friction_loss"] == pytest.approx(roll * 0.5 * (down - roll) / 90 * 100, rel=1e-9)
        assert abs(e["relative_residual"]) < 1e-12


# --- wheel-road contact (issue 9, item 6) -----------------------------------------------

JW, JV = 1.0, 1500.0 * 0.3**2  # wheel, vehicle reduced to rotation at the wheel (m r^2)
NR = 5000.0 * 0.3  # N r: 1500 N·m per unit mu


def _wheel(mu: list[list[float]], loads: list[dict[str, Any]], extra: list[Any], **sim: Any):  # type: ignore[no-untyped-def]
    contact = {"id": "W", "kind": "wheel_contact", "links": ["WHEEL", "CAR"]}
    contact |= {"normal_load": 5000.0, "wheel_radius": 0.3, "mu_slip": mu, "peak": 1.2}
    return scheme(
        [{"id": "WHEEL", "inertia": JW, "omega0": sim.pop("w0", 0.0)},
         {"id": "CAR", "inertia": JV, "omega0": sim.pop("v0", 0.0)}],
        [contact, *extra],
        loads,
        **sim,
    )  # fmt: skip


def test_wheel_spins_at_launch_when_the_contact_needs_more_than_its_static_grip() -> None:
    # drive M = 1000 t on the wheel; rolling, the contact carries M JV / (JW + JV); it holds
    # up to 1.2 mu N r = 1800: spin at t* = 1.8 (JW + JV) / JV; then JV w_v' = mu N r = 1500
    s = _wheel([[0.0, 1.0]], [torque("M", "WHEEL", {"table": [[0, 0], [10, 10000]]})], [],
               t_end=3.0, output_interval=0.001)  # fmt: skip
    r = vsdyn.simulate(s)
    t_spin = 1.8 * (JW + JV) / JV
    assert [(e.device, e.event) for e in r.events] == [("W", "unlock")]
    assert r.events[0].time == pytest.approx(t_spin, abs=1e-7)
    t = r.time
    v_spin = 500.0 * t_spin**2 / (JW + JV)
    car = np.where(t < t_spin, 500.0 * t**2 / (JW + JV), v_spin + NR * (t - t_spin) / JV)
    np.testing.assert_allclose(r["omega.CAR"], car, rtol=0, atol=1e-6 * car.max())
    wheel = np.where(
        t < t_spin, car, v_spin + (500.0 * (t**2 - t_spin**2) - NR * (t - t_spin)) / JW
    )
    np.testing.assert_allclose(r["omega.WHEEL"], wheel, rtol=0, atol=1e-6 * wheel.max())
    assert abs(r.summary["energy"]["relative_residual"]) <= 1e-8


def test_the_slipping_wheel_follows_mu_over_the_slip_ratio() -> None:
    # spinning from the start (wheel 40, car 20 rad/s, no drive): the contact moment is
    # mu(|dw| / w_car) N r with mu falling from 0.9 at 20 % slip to 0.6 at full slip
    mu = [[0.0, 0.9], [0.2, 0.9], [1.0, 0.6]]
    r = vsdyn.simulate(_wheel(mu, [], [], w0=40.0, v0=20.0, t_end=0.01, output_interval=1e-5))
    w, v = r["omega.WHEEL"], r["omega.CAR"]
    ratio = np.abs(w - v) / np.maximum(np.abs(v), 1.0)
    slipping = r["lambda.W"] == 1
    assert slipping.all() and ratio[0] == pytest.approx(1.0)
    law = np.interp(ratio, [0.0, 0.2, 1.0], [0.9, 0.9, 0.6]) * NR
    np.testing.assert_allclose(np.abs(r["torque.W"]), law, rtol=1e-9)
    # and the speeds obey it: JV dv/dt = the contact moment (finite differences, O(h^2))
    dv = np.gradient(v, r.time)[1:-1] * JV
    np.testing.assert_allclose(dv, law[1:-1], rtol=2e-4)


def test_a_braked_wheel_slides_and_locks() -> None:
    # car and wheel at 50 rad/s, brake 2000 t on the wheel: rolling, the contact carries
    # C_b JV / (JW + JV) and slides at 1800 (t1 = 0.9 (JW + JV) / JV); then the wheel
    # JW w' = 1500 - 2000 t reaches 0 and the brake locks it (lock-up)
    from scipy.optimize import brentq

    brake = {"id": "B", "kind": "brake", "links": ["WHEEL"], "capacity": 20000.0,
             "engagement": {"table": [[0, 0], [10, 1]]}}  # fmt: skip
    r = vsdyn.simulate(_wheel([[0.0, 1.0]], [], [brake], w0=50.0, v0=50.0, t_end=1.5))
    t1 = 0.9 * (JW + JV) / JV
    w1 = 50.0 - 1000.0 * t1**2 / (JW + JV)

    def wheel(t: float) -> float:
        return w1 + NR * (t - t1) - 1000.0 * (t**2 - t1**2)

    t2 = brentq(wheel, t1, 1.5, xtol=1e-14)
    got = [(e.device, e.event) for e in r.events]
    assert got == [("W", "unlock"), ("B", "lock")]
    assert r.events[0].time == pytest.approx(t1, abs=1e-7)
    assert r.events[1].time == pytest.approx(t2, abs=1e-7)
    assert r.final("omega.WHEEL") == 0.0
    assert r.final("omega.CAR") == pytest.approx(w1 - NR * (1.5 - t1) / JV, rel=1e-9)


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("normal_load", 0.0, "normal_load must be > 0"),
        ("mu_slip", [[0.0, 0.9], [0.0, 0.8]], "first column (slip ratio) must increase"),
        ("mu_slip", [[0.0, -0.1]], "values must be >= 0"),
    ],
)
def test_bad_wheel_contacts_are_named(field: str, value: Any, rule: str) -> None:
    s = _wheel([[0.0, 1.0]], [], [], t_end=1.0)
    s["devices"][0][field] = value
    errors = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert errors and all(d.device == "W" for d in errors)
    assert any(rule in d.message and d.path.startswith("devices[0]") for d in errors)


def test_a_hot_clutch_engagement_matches_a_hand_written_model() -> None:
    # all of the law at once, against the equations written out by hand and solve_ivp
    # (rtol 1e-13, the lock as a terminal event): C = fn_max cgeo = 800 N m per unit mu,
    # mu over |slip| from a table, mu_T over T from a table, C_th T' = M_F slip - G (T - T_a).
    # Locked, both masses take (120 - 40) / (J1 + J2) and T relaxes with G / C_th; the clutch
    # carries J2 a + 40 = 116.19 N m, under its static 800 * 0.35 * 1.1 * mu_T
    from scipy.integrate import solve_ivp

    mu_tab, mut_tab = [[0.0, 0.35], [30.0, 0.3], [150.0, 0.25]], [[293.15, 1.0], [393.15, 0.9]]
    c, j1, j2, cth, g, ta = 800.0, 0.3, 6.0, 600.0, 3.0, 293.15
    s = scheme(
        [{"id": "J1", "inertia": j1, "omega0": 100.0}, {"id": "J2", "inertia": j2, "omega0": 0.0}],
        [
            {
                "id": "F1",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "fn_max": 4000.0,
                "cgeo": 0.2,
                "mu_pos": mu_tab,
                "peak": 1.1,
                "heat_capacity": cth,
                "thermal_conductance": g,
                "temperature0": ta,
                "ambient_temperature": ta,
                "mu_temperature": mut_tab,
            }
        ],
        [torque("T1", "J1", 120.0), torque("T2", "J2", -40.0)],
        output_interval=1e-3,
    )
    r = vsdyn.simulate(s)

    def law(slip: float, temp: float) -> float:
        mu = np.interp(abs(slip), *zip(*mu_tab, strict=True))
        return float(c * mu * np.interp(temp, *zip(*mut_tab, strict=True)) * np.sign(slip))

    def f(t: float, y: np.ndarray) -> list[float]:
        m = law(y[0] - y[1], y[2])
        return [(120.0 - m) / j1, (m - 40.0) / j2, (m * (y[0] - y[1]) - g * (y[2] - ta)) / cth]

    def lock(t: float, y: np.ndarray) -> float:
        return float(y[0] - y[1])

    lock.terminal = True  # type: ignore[attr-defined]
    h = solve_ivp(f, (0, 1), [100.0, 0.0, ta], "DOP853", rtol=1e-13, atol=1e-13, events=lock,
                  dense_output=True, max_step=1e-3)  # fmt: skip
    t_lock, y_lock = float(h.t_events[0][0]), h.y_events[0][0]
    assert [(e.device, e.event) for e in r.events] == [("F1", "lock")]
    assert r.events[0].time == pytest.approx(t_lock, abs=1e-9)
    slip = r.time <= t_lock
    y = h.sol(r.time[slip])
    np.testing.assert_allclose(r["omega.J1"][slip], y[0], atol=1e-8 * 100.0)
    np.testing.assert_allclose(r["omega.J2"][slip], y[1], atol=1e-8 * 100.0)
    np.testing.assert_allclose(r["temperature.F1"][slip], y[2], atol=1e-7)
    dt = r.time[~slip] - t_lock
    a = (120.0 - 40.0) / (j1 + j2)
    np.testing.assert_allclose(r["omega.J2"][~slip], y_lock[1] + a * dt, rtol=1e-9)
    temp = ta + (y_lock[2] - ta) * np.exp(-g / cth * dt)
    np.testing.assert_allclose(r["temperature.F1"][~slip], temp, atol=1e-7)
    np.testing.assert_allclose(r["torque.F1"][~slip], j2 * a + 40.0, rtol=1e-9)


def test_the_dual_method_finds_the_minimum_the_faces_find() -> None:
    # the split's QP, min 1/2 x^T H x - q^T x s.t. G x <= h, solved two ways: over the faces
    # of its active limits (nd <= 3 in the kernel) and by Goldfarb and Idnani's dual method
    # (beyond): on 400 random problems of 1-5 variables and 2-10 limits whose unconstrained
    # minimum is outside, the same minimum (or both find none within the limits). Each
    # minimum also keeps the KKT conditions
    from vsdyn.devices.friction import _qp_dual, _qp_faces

    rng = np.random.default_rng(5)
    found = empty = 0
    for _ in range(400):
        nd = int(rng.integers(1, 6))
        nc = int(rng.integers(2, 11))
        a = rng.normal(size=(nd, nd))
        H = a @ a.T + 0.1 * np.eye(nd)
        q = rng.normal(size=nd) * 3.0
        G = rng.normal(size=(nc, nd))
        h = rng.uniform(-0.5, 2.0, size=nc)
        if np.all(G @ np.linalg.solve(H, q) <= h):
            continue  # the kernel asks only where the unconstrained minimum is outside
        x1 = _qp_faces(H, q, G, h, nc, 1e-12)
        x2 = _qp_dual(H, q, G, h, nc, 1e-12)
        assert x1.size == x2.size
        if x1.size == 0:
            empty += 1
            continue
        found += 1
        np.testing.assert_allclose(x2, x1[:nd], atol=1e-8)
        assert np.all(G @ x2 <= h + 1e-9)
        # stationarity with multipliers >= 0 on the active limits: H x - q = -G_A^T nu
        active = np.flatnonzero(G @ x2 >= h - 1e-9)
        nu, *_ = np.linalg.lstsq(-G[active].T, H @ x2 - q, rcond=None)
        assert np.all(nu >= -1e-8)
        np.testing.assert_allclose(-G[active].T @ nu, H @ x2 - q, atol=1e-8)
    assert found > 100 and empty > 20, (found, empty)
