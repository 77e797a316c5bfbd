"""vsdyn.simulate against independent references: closed forms derived here, and the
hand-written scipy solve_ivp models of bench/reference_models.py (no vsdyn code in them).

Speeds on the output grid must agree to 1e-6 of each series' peak, event times to 1e-7 s,
with vsdyn at rtol = atol = 1e-10 and the hand models at 1e-12.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq

import vsdyn

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import reference_models as ref  # noqa: E402

SPEED_TOL = 1e-6  # of the series' peak
TIME_TOL = 1e-7  # s
VSDYN_TOL = 1e-10  # rtol = atol of vsdyn.simulate
HAND_TOL = 1e-12  # rtol = atol of the hand models


def _kind(ev: Any) -> str:
    return str(getattr(ev, "kind", None) or ev.event)


def _events(r: vsdyn.Result) -> list[tuple[float, str, str]]:
    return [(float(e.time), str(e.device), _kind(e)) for e in r.events]


def assert_events(got: list[tuple[float, str, str]], want: list[tuple[float, str, str]]) -> None:
    assert [(d, k) for _, d, k in got] == [(d, k) for _, d, k in want], (got, want)
    for (tg, d, k), (tw, _, _) in zip(got, want, strict=True):
        assert abs(tg - tw) <= TIME_TOL, f"{d} {k}: {tg!r} s, expected {tw!r} s"


def assert_speeds(r: vsdyn.Result, want: dict[str, np.ndarray], grid: np.ndarray) -> None:
    np.testing.assert_allclose(r.time, grid, rtol=0, atol=1e-12)
    for name, w in want.items():
        peak = float(np.max(np.abs(w)))
        got = r.series[f"omega.{name}"]
        dev = float(np.max(np.abs(got - w)))
        assert dev <= SPEED_TOL * max(peak, 1e-300), (
            f"omega.{name}: off by {dev:.3g} rad/s = {dev / peak:.3g} of its peak {peak:.4g}"
            f" at t = {grid[int(np.argmax(np.abs(got - w)))]:.4f} s"
        )


def assert_torques(r: vsdyn.Result, want: dict[str, np.ndarray], grid: np.ndarray) -> None:
    """Moments on the first link (locked: carried; slipping: friction), 1e-6 of the peak."""
    for name, w in want.items():
        peak = float(np.max(np.abs(w)))
        got = r.series[f"torque.{name}"]
        dev = float(np.max(np.abs(got - w)))
        assert dev <= SPEED_TOL * peak, (
            f"torque.{name}: off by {dev:.3g} N·m = {dev / peak:.3g} of its peak {peak:.4g}"
            f" at t = {grid[int(np.argmax(np.abs(got - w)))]:.4f} s"
        )


# --- (a) two masses, one clutch ---------------------------------------------------------

J1, J2, W1, CAP = 1.0, 2.0, 100.0, 150.0
# J1 driven (50 N·m), only spinning (0) or braked (-30 N·m) while the clutch takes J2 along
MOMENTS = [50.0, 0.0, -30.0]


def two_mass_closed_form(
    t: np.ndarray, M1: float
) -> tuple[float, float, dict[str, np.ndarray], np.ndarray]:
    """Slipping (ω1 > ω2): J1 ω1' = M1 - C, J2 ω2' = C; Δω = W1 + ((M1-C)/J1 - C/J2) t
    vanishes at t* = W1 / (C (1/J1 + 1/J2) - M1/J1), where ω* = C t*/J2. Locked, both
    accelerate at M1/(J1+J2) and the clutch carries M_F1 = J2 ω2' = M1 J2/(J1+J2); |M_F1| < C:
    it stays locked. Returns t*, ω*, the speeds and the clutch moment on the grid t."""
    t_lock = W1 / (CAP * (1 / J1 + 1 / J2) - M1 / J1)
    w_lock = CAP * t_lock / J2
    assert abs(M1 * J2 / (J1 + J2)) < CAP
    after = w_lock + M1 / (J1 + J2) * (t - t_lock)
    w1 = np.where(t <= t_lock, W1 + (M1 - CAP) / J1 * t, after)
    w2 = np.where(t <= t_lock, CAP / J2 * t, after)
    moment = np.where(t <= t_lock, CAP, M1 * J2 / (J1 + J2))
    return t_lock, w_lock, {"J1": w1, "J2": w2}, moment


def test_two_mass_closed_form_numbers() -> None:
    t_lock, w_lock, _, _ = two_mass_closed_form(np.zeros(1), 50.0)
    assert t_lock == pytest.approx(100 / 175, rel=1e-15)  # 150 * 1.5 - 50 = 175
    assert w_lock == pytest.approx(150 * 4 / 7 / 2, rel=1e-15)
    t_lock, w_lock, _, _ = two_mass_closed_form(np.zeros(1), 0.0)
    assert (t_lock, w_lock) == pytest.approx((100 / 225, 100 / 3), rel=1e-15)  # ω* = J1 W1/(J1+J2)


@pytest.mark.parametrize("M1", MOMENTS)
def test_two_mass_hand_model_matches_closed_form(M1: float) -> None:
    grid = ref.output_grid(1.0, 1e-3)
    model = ref.two_mass_clutch(J1, J2, W1, M1, CAP)
    h = ref.run(model, grid, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    t_lock, _, want, moment = two_mass_closed_form(grid, M1)
    assert_events(h.events, [(t_lock, "F1", "lock")])
    for k, w in want.items():
        np.testing.assert_allclose(h.omega[k], w, rtol=0, atol=1e-9 * np.max(np.abs(w)))
    np.testing.assert_allclose(h.torque["F1"], moment, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("M1", MOMENTS)
def test_two_mass_clutch_engagement(M1: float) -> None:
    grid = ref.output_grid(1.0, 1e-3)
    scheme = ref.two_mass_scheme(J1, J2, W1, M1, CAP)
    r = vsdyn.simulate(scheme, output_interval=1e-3, rtol=VSDYN_TOL, atol=VSDYN_TOL)
    t_lock, _, want, moment = two_mass_closed_form(grid, M1)
    assert_events(_events(r), [(t_lock, "F1", "lock")])
    assert_speeds(r, want, grid)
    assert_torques(r, {"F1": moment}, grid)
    h = ref.run(ref.two_mass_clutch(J1, J2, W1, M1, CAP), grid, rtol=HAND_TOL, atol=HAND_TOL)
    assert_events(_events(r), h.events)
    assert_speeds(r, h.omega, grid)


# --- random lines of clutches ----------------------------------------------------------

CLUTCH_LINES = json.loads(
    (Path(__file__).resolve().parents[1] / "data" / "clutch_lines.json").read_text()
)


@pytest.mark.parametrize("name", sorted(CLUTCH_LINES))
def test_random_clutch_lines_against_the_hand_written_model(name: str) -> None:
    # eight of 750 random lines of 2-5 clutches (tests/data/clutch_lines.json: constant,
    # step, ramp and sine engagements, static factors to 1.3, constant and sine moments),
    # those with most events, 15 to 70 locks and unlocks. The hand model's steps are held to
    # 1 ms, so that a locked clutch's margin cannot dip below zero and back unseen inside one
    s = CLUTCH_LINES[name]
    grid = ref.output_grid(s["simulation"]["t_end"], s["simulation"]["output_interval"])
    h = ref.run(ref.clutch_line(s), grid, max_step=1e-3, rtol=HAND_TOL, atol=HAND_TOL)
    assert len(h.events) >= 10
    r = vsdyn.simulate(s, rtol=VSDYN_TOL, atol=VSDYN_TOL)
    assert_events(_events(r), h.events)
    assert_speeds(r, h.omega, grid)


# --- (b) Modelica CoupledClutches ------------------------------------------------------


def test_coupled_clutches_example_has_the_msl_numbers() -> None:
    p = ref.MSLCoupledClutches()
    d = json.loads((ref.EXAMPLES / "coupled_clutches.json").read_text(encoding="utf-8"))
    dev = {x["id"]: x for x in d["devices"]}
    assert [m["inertia"] for m in d["masses"]] == list(p.J)
    assert [m["omega0"] for m in d["masses"]] == [p.w1, 0.0, 0.0, 0.0]
    for k in ("clutch1", "clutch2", "clutch3"):
        assert dev[k]["capacity"] == p.fn_max * p.cgeo * p.mu == 10.0
        assert dev[k]["static_factor"] == p.peak
    assert dev["clutch1"]["engagement"] == {
        "sine": {"amplitude": 1.0, "frequency": p.f, "phase": math.pi / 2}
    }
    assert dev["clutch2"]["engagement"]["step"]["time"] == p.T2
    assert dev["clutch3"]["engagement"]["step"]["time"] == p.T3
    assert d["loads"][0]["torque"] == {
        "sine": {"amplitude": p.sin1_amplitude, "frequency": p.sin1_f}
    }
    assert d["simulation"]["t_end"] == p.t_end


def test_coupled_clutches() -> None:
    model = ref.coupled_clutches()
    grid = ref.output_grid(model.t_end, 1e-3)
    h = ref.run(model, grid, max_step=0.025, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    # the reference itself: every clutch locks at least once, clutch1 also unlocks
    assert {(d, k) for _, d, k in h.events} >= {
        ("clutch1", "lock"),
        ("clutch1", "unlock"),
        ("clutch2", "lock"),
        ("clutch3", "lock"),
    }
    r = vsdyn.simulate("coupled_clutches", output_interval=1e-3, rtol=VSDYN_TOL, atol=VSDYN_TOL)
    assert_events(_events(r), h.events)
    assert_speeds(r, h.omega, grid)
    assert_torques(r, h.torque, grid)


DYMOLA = Path(__file__).resolve().parents[1] / "data" / "CoupledClutches_Dymola2019FD01_ref.csv"


def test_coupled_clutches_against_dymolas_published_result() -> None:
    # Dymola 2019 FD01's reference of the MSL example (tests/data/README.md). Dymola writes an
    # event as two rows at one time; besides the switches of the clutches it has rows at the
    # steps of clutch2 and clutch3 (0.4, 0.9 s), at the zero of clutch1's engagement
    # cos(0.4 pi t) (exactly 1.25 s; Dymola has 1.25063) and at the end. That 6e-4 s, and its
    # speeds being 1.2e-3 rad/s off the closed form at t = 0.1 s (test_coupled_clutches_
    # closed_form_while_one_clutch_slips), are the accuracy of the file: agreement within
    # 1e-3 s and 1e-3 of the peak speed is what it can show, and it fails for any change of
    # the physics (a capacity doubled moves omega.J2 by ~1 rad/s).
    data = np.loadtxt(DYMOLA, delimiter=",", skiprows=1)
    t = data[:, 0]
    stamps = sorted({float(x) for x in t[1:][np.diff(t) == 0]})
    inputs = [0.4, 0.9, 1.25, 1.5]
    switches = [x for x in stamps if min(abs(x - u) for u in inputs) > 2e-3]
    r = vsdyn.simulate("coupled_clutches", output_interval=1e-3)
    ours = [e.time for e in r.events]
    assert len(ours) == len(switches) == 6
    np.testing.assert_allclose(ours, switches, rtol=0, atol=1e-3)
    near = np.min(np.abs(t[:, None] - np.array(stamps)[None, :]), axis=1) < 2e-3
    for k, name in enumerate(["J1", "J2", "J3", "J4"]):
        got = np.interp(t, r.time, r.series[f"omega.{name}"])
        dev = np.abs(got - data[:, k + 1])[~near]
        assert dev.max() <= 1e-3 * 10.0, f"omega.{name} off Dymola's by {dev.max():.3g} rad/s"


def test_coupled_clutches_closed_form_while_one_clutch_slips() -> None:
    # Until clutch2 engages at 0.4 s only clutch1 acts, slipping (omega1 > omega2) with the
    # moment 10 cos(0.4 pi t); J1 = J2 = 1 and tau = 10 sin(10 pi t) on J1:
    # omega2 = 25 sin(0.4 pi t) / pi, omega1 = 10 + (1 - cos(10 pi t)) / pi - omega2.
    r = vsdyn.simulate("coupled_clutches", output_interval=1e-3)
    t = r.time[r.time <= 0.4]
    w2 = 25.0 * np.sin(0.4 * np.pi * t) / np.pi
    w1 = 10.0 + (1.0 - np.cos(10.0 * np.pi * t)) / np.pi - w2
    np.testing.assert_allclose(r.series["omega.J1"][: t.size], w1, rtol=0, atol=1e-6 * 10.0)
    np.testing.assert_allclose(r.series["omega.J2"][: t.size], w2, rtol=0, atol=1e-6 * 10.0)
    # Dymola's file is 1.2e-3 rad/s off this at 0.1 s (the scale of its agreement above)
    data = np.loadtxt(DYMOLA, delimiter=",", skiprows=1)
    i = int(np.argmin(np.abs(data[:, 0] - 0.1)))
    td = data[i, 0]
    exact = (
        10.0 + (1.0 - np.cos(10.0 * np.pi * td)) / np.pi - 25.0 * np.sin(0.4 * np.pi * td) / np.pi
    )
    assert 5e-4 < abs(data[i, 1] - exact) < 2e-3


# --- a locked brake under a pulsating load -------------------------------------------

J, C, A, F = 1.0, 10.0, 15.0, 1.0  # kg·m², N·m, N·m, Hz
T_END = 3.0


def brake_closed_form(
    t: np.ndarray,
) -> tuple[list[tuple[float, str, str]], np.ndarray, np.ndarray]:
    """Locked at rest, the brake carries M(t) = A sin(2π F t); it slips when |M| > C, first at
    t_u = asin(C/A)/(2π F), forwards. Then J ω' = A sin(2π F t) - C, so
    ω(t) = A/(2π F J) (cos(2π F t_u) - cos(2π F t)) - C/J (t - t_u),
    back at zero at t_l (the root after t_u), where |M(t_l)| <= C: it locks again, before
    the next breakaway at t_u + 1/(2F). M(t + 1/(2F)) = -M(t), so every half period
    repeats this mirrored: unlocks at t_u + k/(2F), locks at t_l + k/(2F)."""
    w = 2 * math.pi * F
    t_u = math.asin(C / A) / w

    def omega(x: float) -> float:
        return A / (w * J) * (math.cos(w * t_u) - math.cos(w * x)) - C / J * (x - t_u)

    half = 1 / (2 * F)
    assert omega(t_u + 1e-3) > 0 > omega(t_u + half)
    t_l = float(brentq(omega, t_u + 1e-3, t_u + half, xtol=1e-15, rtol=1e-15))
    assert abs(A * math.sin(w * t_l)) <= C
    events: list[tuple[float, str, str]] = []
    speed = np.zeros_like(t)
    moment = A * np.sin(w * t)  # locked: the brake carries the load
    k = 0
    while t_u + k * half < T_END:
        events.append((t_u + k * half, "B", "unlock"))
        if t_l + k * half < T_END:
            events.append((t_l + k * half, "B", "lock"))
        inside = (t >= t_u + k * half) & (t <= t_l + k * half)
        speed[inside] = (-1) ** k * np.array([omega(x - k * half) for x in t[inside]])
        moment[inside] = (-1) ** k * C  # slipping forwards, then backwards: friction ±C
        k += 1
    return events, speed, moment


def test_brake_closed_form_numbers() -> None:
    events, _, _ = brake_closed_form(np.zeros(1))
    assert events[0][0] == pytest.approx(0.11614, abs=1e-5)
    assert events[0][0] == pytest.approx(math.asin(2 / 3) / (2 * math.pi), rel=1e-15)
    assert len(events) == 11  # 6 breakaways and 5 re-locks in 3 s (the 6th at 3.029 s)
    assert events[1][0] == pytest.approx(0.52889, abs=1e-5)


def test_brake_hand_model_matches_closed_form() -> None:
    grid = ref.output_grid(T_END, 1e-3)
    model = ref.BrakedMass(J=J, C=C, A=A, f=F, t_end=T_END)
    h = ref.run(model, grid, max_step=0.125, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    events, speed, moment = brake_closed_form(grid)
    assert_events(h.events, events)
    np.testing.assert_allclose(h.omega["J1"], speed, rtol=0, atol=1e-9 * np.max(np.abs(speed)))
    np.testing.assert_allclose(h.torque["B"], moment, rtol=0, atol=1e-12)


def test_locked_brake_breaks_away_under_a_pulsating_load() -> None:
    grid = ref.output_grid(T_END, 1e-3)
    scheme = ref.braked_mass_scheme(ref.BrakedMass(J=J, C=C, A=A, f=F, t_end=T_END))
    r = vsdyn.simulate(scheme, output_interval=1e-3, rtol=VSDYN_TOL, atol=VSDYN_TOL)
    events, speed, moment = brake_closed_form(grid)
    assert_events(_events(r), events)
    assert_speeds(r, {"J1": speed}, grid)
    assert_torques(r, {"B": moment}, grid)


# --- more schemes against their hand models -------------------------------------------


def test_mzkt7922_shift() -> None:
    model = ref.mzkt7922()
    grid = ref.output_grid(model.t_end, 1e-3)
    h = ref.run(model, grid, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    assert [(d, k) for _, d, k in h.events] == [("F1", "unlock"), ("F2", "lock")]
    r = vsdyn.simulate("mzkt7922", output_interval=1e-3, rtol=VSDYN_TOL, atol=VSDYN_TOL)
    assert_events(_events(r), h.events)
    assert_speeds(r, {k: v for k, v in h.omega.items() if k != "J8"}, grid)
    assert np.max(np.abs(r.series["omega.J8"])) <= 1e-9
    assert_torques(r, h.torque, grid)


def test_elastic_chain_with_a_clutch() -> None:
    model = ref.ElasticChain(40)
    grid = ref.output_grid(model.t_end, 1e-3)
    h = ref.run(model, grid, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    assert h.events and h.events[0][2] == "unlock"
    r = vsdyn.simulate(
        ref.chain_scheme(model), output_interval=1e-3, rtol=VSDYN_TOL, atol=VSDYN_TOL
    )
    assert_events(_events(r), h.events)
    top = max(float(np.max(np.abs(v))) for v in h.omega.values())
    for k, w in h.omega.items():
        dev = float(np.max(np.abs(r.series[f"omega.{k}"] - w)))
        assert dev <= SPEED_TOL * top, f"omega.{k} off by {dev:.3g} rad/s (peak speed {top:.4g})"
    assert_torques(r, h.torque, grid)


def test_msl_backlash_against_the_hand_model() -> None:
    # MSL Rotational.Examples.Backlash: no Dymola result file is at hand, so the reference is
    # the hand-written solve_ivp model of MSL's ElastoBacklash characteristic (MSL's sign
    # convention, its own event functions at phi_rel = +-b/2)
    hand_model = ref.MSLBacklash()
    grid = ref.output_grid(hand_model.t_end, 0.001)
    hand = ref.run(hand_model, grid, rtol=HAND_TOL, atol=HAND_TOL, moments=True)
    r = vsdyn.simulate("msl_backlash", rtol=VSDYN_TOL, atol=VSDYN_TOL)
    assert_events(_events(r), hand.events)
    assert len(hand.events) >= 6
    for name in ("I1", "I2"):
        want = hand.omega[name]
        np.testing.assert_allclose(
            r[f"omega.{name}"], want, atol=SPEED_TOL * np.max(np.abs(want)), err_msg=name
        )
    for dev in hand_model.devices:
        want = hand.torque[dev]
        np.testing.assert_allclose(
            r[f"torque.{dev}"], want, atol=SPEED_TOL * np.max(np.abs(want)), err_msg=dev
        )
