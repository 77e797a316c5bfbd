"""The shipped MSL examples, and two of MSL's regression tests (ModelicaTest), against the
Modelica Association's published Dymola 2020x reference results (tests/data/msl, provenance
in its README).

Dymola ran at its Tolerance 1e-6, and the tests allow for that. Where a closed form exists,
the same tests show that the gap between the two is Dymola's.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

import vsdyn
from vsdyn.examples import example_data

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import reference_models  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data" / "msl"
GRID = 0.0005  # the reference's output interval


def _reference(name: str) -> tuple[list[str], np.ndarray]:
    with open(DATA / f"{name}.csv", newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def _run(example: str) -> vsdyn.Result:
    s = example_data(example)
    s["simulation"]["output_interval"] = GRID
    return vsdyn.simulate(s)


def _on_grid(t: np.ndarray) -> np.ndarray:
    """Rows at a multiple of the interval (not an event's two rows, which fall between)."""
    return np.abs(t / GRID - np.round(t / GRID)) < 1e-6


def _compare(r: vsdyn.Result, t: np.ndarray, ref: np.ndarray, mine: np.ndarray) -> float:
    """Largest deviation on the reference's grid rows, relative to the reference's peak."""
    on = _on_grid(t)
    got = np.interp(t[on], r.time, mine)
    return float(np.max(np.abs(got - ref[on])) / np.max(np.abs(ref)))


def _transitions(t: np.ndarray, mode: np.ndarray) -> list[tuple[float, int, int]]:
    return [
        (t[i], int(mode[i - 1]), int(mode[i])) for i in range(1, len(t)) if mode[i] != mode[i - 1]
    ]


@pytest.mark.parametrize(
    "name, example", [("LossyGearDemo1", "msl_lossy_gear1"), ("LossyGearDemo3", "msl_lossy_gear3")]
)
def test_lossy_gear_demos_against_dymola(name: str, example: str) -> None:
    h, a = _reference(name)
    t = a[:, 0]
    r = _run(example)
    assert _compare(r, t, a[:, h.index("Inertia2.w")], r["omega.Inertia2"]) < 2e-6
    # gear.mode: -1 / 0 / +1 backward, stuck, forward. Its changes to and from 0 (after
    # Dymola's start at t = 0+, where both begin stuck) are our lock / unlock events.
    want = [
        (tt, "lock" if new == 0 else "unlock")
        for tt, _, new in _transitions(t, a[:, h.index("gear.mode")])
        if tt > 1e-6
    ]
    got = [(e.time, e.event) for e in r.events if e.device == "gear.loss"]
    assert [k for _, k in got] == [k for _, k in want]
    np.testing.assert_allclose([g for g, _ in got], [w for w, _ in want], atol=1e-7)


def test_lossy_gear_demo2_against_dymola() -> None:
    # The gear and the bearing stick together: their moments are indeterminate, and Dymola's
    # mode flags then disagree with its motion (gear.mode is -1 from 0.456 s while the speed
    # stays at -5e-11). The motion is unique: it stops where both flags say stuck and starts
    # where the last of them leaves it.
    h, a = _reference("LossyGearDemo2")
    t = a[:, 0]
    r = _run("msl_lossy_gear2")
    assert _compare(r, t, a[:, h.index("Inertia2.w")], r["omega.Inertia2"]) < 2e-6
    gear = _transitions(t, a[:, h.index("gear.mode")])
    bearing = _transitions(t, a[:, h.index("bearingFriction.mode")])
    stops = [tt for tt, _, new in gear if new == 0]
    starts = [gear[2][0], bearing[-1][0]]  # forward at 0.2304 s, backward at 0.4727 s
    ours = [e for e in r.events if e.device == "gear.loss"]
    np.testing.assert_allclose([e.time for e in ours if e.event == "lock"], stops, atol=1e-7)
    np.testing.assert_allclose([e.time for e in ours if e.event == "unlock"], starts, atol=1e-7)
    bf = [e.time for e in r.events if e.device == "bearingFriction"]
    np.testing.assert_allclose(bf, [e.time for e in ours], atol=1e-9)  # they move together


def test_backlash_against_dymola_and_the_closed_form() -> None:
    h, a = _reference("Backlash")
    t = a[:, 0]
    r = _run("msl_backlash")
    # our relative angle is phi_a - phi_b with a the ground: MSL's w_rel is the inertia's ω
    sd = a[:, h.index("springDamper.w_rel")]
    bl = a[:, h.index("elastoBacklash.w_rel")]
    assert _compare(r, t, sd, r["omega.I1"]) < 1.5e-5
    assert _compare(r, t, bl, r["omega.I2"]) < 2.5e-5
    # the spring-damper branch has a closed form: J φ'' = -c φ - d φ', φ(0) = π/2, φ'(0) = 0.
    # Dymola is 1.1e-5 of the peak off it, vsdyn far closer
    J, c, d, phi0 = 5.0, 20000.0, 50.0, np.pi / 2
    al = d / (2 * J)
    wd = np.sqrt(c / J - al**2)
    on = _on_grid(t)
    tt = t[on]
    exact = -phi0 * (al**2 / wd + wd) * np.exp(-al * tt) * np.sin(wd * tt)
    peak = np.max(np.abs(exact))
    dymola = np.max(np.abs(sd[on] - exact)) / peak
    ours = np.max(np.abs(np.interp(tt, r.time, r["omega.I1"]) - exact)) / peak
    assert 5e-6 < dymola < 2e-5 and ours < 1e-8, (dymola, ours)
    # contact and free flight: each of ours is one of Dymola's events (two rows at one time;
    # Dymola has more: the pieces of the contact characteristic too)
    dup = np.array(sorted({t[i] for i in range(1, len(t)) if t[i] == t[i - 1]}))
    mine = [e.time for e in r.events if e.device == "BL"]
    assert len(mine) > 10
    assert max(float(np.min(np.abs(dup - x))) for x in mine) < 2e-6


def test_one_way_clutch_against_dymola() -> None:
    h, a = _reference("OneWayClutch")
    t = a[:, 0]
    r = _run("msl_one_way_clutch")
    # MSL's w_rel = w_b - w_a of its OneWayClutch (input -> output)
    assert _compare(r, t, a[:, h.index("inertiaIn.w")], r["omega.In"]) < 4e-5
    assert (
        _compare(r, t, a[:, h.index("oneWayClutch.w_rel")], r["omega.Out"] - r["omega.In"]) < 4e-5
    )
    # the freewheel unlocks where the drive 10 sin(6 pi t) turns, at 1/6 s exactly: vsdyn to
    # 1e-9, Dymola 1.6e-6 late — where the small gap between the two comes from
    first = [e.time for e in r.events if e.device == "W" and e.event == "unlock"][0]
    assert first == pytest.approx(1 / 6, abs=1e-9)
    dup = sorted({t[i] for i in range(1, len(t)) if t[i] == t[i - 1]})
    assert dup[1] - 1 / 6 > 1e-6


def test_friction_against_dymola_and_a_hand_written_model() -> None:
    # MSL's clutch.w_rel = w_b - w_a (inertia2 - inertia3), spring.w_rel = inertia1 - inertia2
    h, a = _reference("Friction")
    t = a[:, 0]
    r = _run("msl_friction")
    w3, w2, w1 = r["omega.inertia3"], r["omega.inertia2"], r["omega.inertia1"]
    dymola = [
        (a[:, h.index("inertia3.w")], w3),
        (a[:, h.index("clutch.w_rel")], w2 - w3),
        (a[:, h.index("spring.w_rel")], w1 - w2),
    ]
    apart = [_compare(r, t, ref, mine) for ref, mine in dymola]
    assert max(apart) < 2e-5, apart  # observed 1.6e-6, 3.3e-6, 1.2e-5
    # mode: -1 / 0 / +1 backward, stuck, forward sliding, 2 free (no normal force). Its
    # changes to and from 0 are our lock / unlock events: the clutch locks, is torn loose by
    # the sine, locks, is torn loose by the brake's step, locks; the brake holds from 0.64 s
    for dev in ("clutch", "brake"):
        want = [
            (tt, "lock" if new == 0 else "unlock")
            for tt, old, new in _transitions(t, a[:, h.index(f"{dev}.mode")])
            if new == 0 or old == 0
        ]
        got = [(e.time, e.event) for e in r.events if e.device == dev]
        assert [k for _, k in got] == [k for _, k in want], dev
        np.testing.assert_allclose([g for g, _ in got], [w for w, _ in want], atol=5e-6)
    # the gap is Dymola's: a hand-written solve_ivp model (bench/reference_models.py, at
    # 1e-12) is as far from Dymola, and vsdyn at its defaults is within 1e-8 of its peak
    # (observed 1.6e-9; the accuracy target is 1e-6)
    hand = reference_models.run(reference_models.MSLFriction(), r.time, rtol=1e-12, atol=1e-12)
    h3, h2, h1 = (hand.omega[k] for k in ("inertia3", "inertia2", "inertia1"))
    for (ref, mine), theirs, gap in zip(dymola, (h3, h2 - h3, h1 - h2), apart, strict=True):
        assert np.max(np.abs(mine - theirs)) < 1e-8 * np.max(np.abs(theirs))
        assert _compare(r, t, ref, theirs) == pytest.approx(gap, rel=1e-3)
    assert [(e, d) for _, d, e in hand.events] == [(e.event, e.device) for e in r.events]
    times = [x for x, _, _ in hand.events]
    np.testing.assert_allclose(times, [e.time for e in r.events], atol=1e-9)
    # until the clutch first locks, inertia3 is driven by the sine against the clutch's 80
    # N m: ω3 = 100 + 2 (1 - cos 100 t) - 80 t
    first = r.events[0].time
    on = r.time < first
    exact = 100.0 + 2.0 * (1.0 - np.cos(100.0 * r.time[on])) - 80.0 * r.time[on]
    assert np.max(np.abs(w3[on] - exact)) < 1e-9 * 100.0


def test_first_against_dymola_and_the_exact_solution() -> None:
    # linear: the gear puts inertia1 (0.1) on inertia2 as 10² x 0.1 = 10 and its drive as
    # 10 x 10 sin(10 pi t). x = [phi2, w2, phi3, w3, sin, cos] solves x' = A x exactly:
    # x(t) = expm(A t) x(0), the sine and cosine carried as two more states
    Je, J3, c, d, w, F = 2.0 + 10.0**2 * 0.1, 2.0, 1e4, 10.0, 10 * np.pi, 100.0
    A = np.zeros((6, 6))
    A[0, 1] = A[2, 3] = 1.0
    A[1] = [-c / Je, -d / Je, c / Je, 0.0, F / Je, 0.0]
    A[3] = [c / J3, 0.0, -c / J3, 0.0, 0.0, 0.0]
    A[4, 5], A[5, 4] = w, -w
    h, a = _reference("First")
    t = a[:, 0]
    r = _run("msl_first")
    X = np.array([scipy.linalg.expm(A * x) @ [0, 0, 0, 0, 0, 1.0] for x in r.time[::10]])
    for k, col in ((1, "omega.inertia2"), (3, "omega.inertia3")):
        peak = np.max(np.abs(X[:, k]))
        assert np.max(np.abs(r[col][::10] - X[:, k])) < 1e-8 * peak  # observed 4.6e-9
    assert abs(r["omega.inertia1"] - 10.0 * r["omega.inertia2"]).max() < 1e-12
    # Dymola (its Tolerance 1e-6) is 8.2e-5 (w2) and 4.2e-4 (w3) of the peak off: we are as
    # far from it as the exact solution is. MSL's damper.w_rel = 0 - w2 (flange_b fixed)
    on = _on_grid(t)
    for col, mine, k in (
        ("inertia3.w", "omega.inertia3", 3),
        ("damper.w_rel", "omega.inertia2", 1),
    ):
        sign = -1.0 if col == "damper.w_rel" else 1.0
        gap = _compare(r, t, a[:, h.index(col)], sign * r[mine])
        Xd = np.array([scipy.linalg.expm(A * x) @ [0, 0, 0, 0, 0, 1.0] for x in t[on][::8]])
        theirs = np.max(np.abs(a[on, h.index(col)][::8] - sign * Xd[:, k]))
        assert 5e-5 < gap < 5e-4
        assert theirs / np.max(np.abs(a[:, h.index(col)])) == pytest.approx(gap, rel=0.05)


def _freewheel_alone(t_end: float) -> tuple[list[tuple[float, str]], Any]:
    """OneWayClutchDisengaged in closed form. Free: w_in' = 0.3 + 10 sin 4 pi t, w_out' =
    -0.3; the freewheel locks where w_in catches up. Locked: w' = 5 sin 4 pi t (J 1 + 1),
    it carries 0.3 + 5 sin 4 pi t and lets go where that turns negative. Events and a
    function of t giving (w_in, w_out)."""
    k = 10.0 / (4 * np.pi)
    t0, wi0, wo0, events, pieces = 0.0, -0.5, 0.0, [], []
    while t0 < t_end:

        def gap(x: float, t0: float = t0, d0: float = wi0 - wo0) -> float:
            return d0 + 0.6 * (x - t0) + k * (np.cos(4 * np.pi * t0) - np.cos(4 * np.pi * x))

        xs = np.linspace(t0 + 1e-9, t_end, 20001)
        up = np.flatnonzero(
            (np.array([gap(x) for x in xs[:-1]]) < 0) & (np.array([gap(x) for x in xs[1:]]) >= 0)
        )
        tl = brentq(gap, xs[up[0]], xs[up[0] + 1], xtol=1e-15) if up.size else t_end
        pieces.append(("free", t0, tl, wi0, wo0))
        if not up.size:
            break
        wl = wo0 - 0.3 * (tl - t0)
        events.append((tl, "lock"))
        base = (np.pi + np.arcsin(0.06)) / (4 * np.pi)
        tu = base + 0.5 * np.ceil((tl - base) / 0.5)
        tu = min(tu, t_end)
        pieces.append(("locked", tl, tu, wl, wl))
        if tu >= t_end:
            break
        events.append((tu, "unlock"))
        w = wl + 5.0 / (4 * np.pi) * (np.cos(4 * np.pi * tl) - np.cos(4 * np.pi * tu))
        t0, wi0, wo0 = tu, w, w

    def speeds(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        wi, wo = np.empty_like(t), np.empty_like(t)
        for kind, a, b, w1, w2 in pieces:
            on = (t >= a) & (t <= b)
            x = t[on]
            if kind == "free":
                wi[on] = w1 + 0.3 * (x - a) + k * (np.cos(4 * np.pi * a) - np.cos(4 * np.pi * x))
                wo[on] = w2 - 0.3 * (x - a)
            else:
                wi[on] = wo[on] = w1 + 5.0 / (4 * np.pi) * (
                    np.cos(4 * np.pi * a) - np.cos(4 * np.pi * x)
                )
        return wi, wo

    return events, speeds


def test_one_way_clutch_disengaged_against_dymola_and_the_closed_form() -> None:
    h, a = _reference("OneWayClutchDisengaged")
    t = a[:, 0]
    r = _run("msl_one_way_clutch_disengaged")
    events, speeds = _freewheel_alone(2.0)
    assert len(events) == 8
    assert [(e.device, e.event) for e in r.events] == [("W", kind) for _, kind in events]
    np.testing.assert_allclose([e.time for e in r.events], [x for x, _ in events], atol=1e-9)
    wi, wo = speeds(r.time)
    assert np.max(np.abs(r["omega.In"] - wi)) < 1e-8 * np.max(np.abs(wi))
    assert np.max(np.abs(r["omega.Out"] - wo)) < 1e-8 * np.max(np.abs(wo))
    # Dymola: speeds within 3.4e-5 of the peak; its events (two rows at one time) 2.4e-6 s
    # late at most. MSL's w_rel = w_b - w_a (input -> output)
    assert _compare(r, t, a[:, h.index("inertiaIn.w")], r["omega.In"]) < 4e-5
    assert (
        _compare(r, t, a[:, h.index("oneWayClutch.w_rel")], r["omega.Out"] - r["omega.In"]) < 2e-5
    )
    dup = np.array(sorted({t[i] for i in range(1, len(t)) if t[i] == t[i - 1]}))
    assert max(float(np.min(np.abs(dup - x))) for x, _ in events) < 3e-6


def test_simple_gear_shift_approaches_dymola_as_the_ring_loses_its_inertia() -> None:
    # MSL's planetary ring is massless; a clutch and a brake sit on it, so here it is a mass
    # (1e-4 kg m² in the example). Its inertia is the only difference of the model: vsdyn's
    # gap to Dymola falls tenfold with it, and Dymola's massless ring is its limit
    h, a = _reference("SimpleGearShift")
    t = a[:, 0]
    on = np.abs(t / 0.005 - np.round(t / 0.005)) < 1e-6
    gaps, runs = [], []
    for J in (1e-3, 1e-4, 1e-5):
        s = example_data("msl_simple_gear_shift")
        s["masses"][1]["inertia"] = J
        r = vsdyn.simulate(s)
        runs.append(r)
        gaps.append(
            max(
                float(np.max(np.abs(np.interp(t[on], r.time, r[f"omega.{m}"]) - a[on, k])))
                for m, k in (("engine", h.index("engine.w")), ("load", h.index("load.w")))
            )
        )
    assert 8.0 < gaps[0] / gaps[1] < 12.0, gaps  # observed 3.3e-3, 3.1e-4, 2.6e-5 rad/s
    assert gaps[2] < 5e-5  # of a peak of 11.3 rad/s
    # the brake breaks away at 2.0408 s and the clutch locks at 2.1108 s (Dymola's mode
    # changes 0 -> 1 and -1 -> 0); the brake is free from 2.1 s (mode 2: no event here)
    want = [
        (tt, dev, "unlock" if old == 0 else "lock")
        for dev in ("brake", "clutch")
        for tt, old, new in _transitions(t, a[:, h.index(f"{dev}.mode")])
        if old == 0 or new == 0
    ]
    got = [(e.time, e.device, e.event) for e in runs[2].events]
    assert [(d, k) for _, d, k in got] == [(d, k) for _, d, k in want]
    np.testing.assert_allclose([x for x, _, _ in got], [x for x, _, _ in want], atol=1e-5)
    # from 0.5 s to 2 s the brake holds the ring: one degree of freedom, the carrier with
    # J = 10 + 2.5² x 1 against 2.5 x 20 - 20 (w / w_n)²: w = W tanh(k (t - 0.5)), W = sqrt(a/b),
    # k = sqrt(a b). The table of the load is at most 1.1e-4 N m above the parabola: 1.1e-5
    # rad/s over 1.5 s at most (observed 6.7e-6); Dymola is 6.4e-7 off it
    r = runs[1]
    wn = 10.471975511966
    a_, b_ = 50.0 / 16.25, 20.0 / (wn**2 * 16.25)
    m = (r.time >= 0.5) & (r.time <= 2.0)
    exact = np.sqrt(a_ / b_) * np.tanh(np.sqrt(a_ * b_) * (r.time[m] - 0.5))
    assert np.max(np.abs(r["omega.load"][m] - exact)) < 1.1e-5
    assert np.max(np.abs(r["omega.engine"][m] - 2.5 * exact)) < 2.5 * 1.1e-5
    assert np.all(r["omega.engine"][r.time < 0.5] == 0.0)


def test_coupled_clutches_against_dymola_2020x() -> None:
    # MSL's w_rel = w_b - w_a of each clutch along J1 -> J2 -> J3 -> J4: the four speeds
    h, a = _reference("CoupledClutches")
    t = a[:, 0]
    w = np.cumsum(a[:, [h.index(c) for c in ("J1.w", *(f"clutch{k}.w_rel" for k in (1, 2, 3)))]], 1)
    r = _run("coupled_clutches")
    for k, m in enumerate(("J1", "J2", "J3", "J4")):  # observed 6.6e-6 of the peak at most
        assert _compare(r, t, w[:, k], r[f"omega.{m}"]) < 2e-5, m
    # clutch.mode: -1 / 0 / +1 backward, stuck, forward, 2 free (engagement 0). Its changes to
    # and from 0 are our lock / unlock events: the same six, within 1e-5 s (observed 4.1e-6)
    want = sorted(
        (tt, f"clutch{k}", "lock" if new == 0 else "unlock")
        for k in (1, 2, 3)
        for tt, old, new in _transitions(t, a[:, h.index(f"clutch{k}.mode")])
        if 0 in (old, new)
    )
    got = [(e.time, e.device, e.event) for e in r.events]
    assert [(d, x) for _, d, x in got] == [(d, x) for _, d, x in want]
    np.testing.assert_allclose([x for x, _, _ in got], [x for x, _, _ in want], atol=1e-5)
    # the gap is Dymola's (its Tolerance 1e-6): while only clutch1 slips (t <= 0.4 s)
    # w2 = 25 sin(0.4 pi t) / pi, w1 = 10 + (1 - cos(10 pi t)) / pi - w2 (test_reference.py);
    # Dymola's J1 is 3.9e-5 rad/s off it there, vsdyn 5e-10
    on = _on_grid(t) & (t <= 0.4)
    w2 = 25.0 * np.sin(0.4 * np.pi * t[on]) / np.pi
    w1 = 10.0 + (1.0 - np.cos(10.0 * np.pi * t[on])) / np.pi - w2
    assert 1e-5 < np.max(np.abs(w[on, 0] - w1)) < 1e-4
    assert np.max(np.abs(np.interp(t[on], r.time, r["omega.J1"]) - w1)) < 1e-8


def test_rolling_wheel_against_dymola_and_the_closed_form() -> None:
    # J 1 + m r² = 2 driven by 10 N·m from 0.1 s against 0.4 ω|ω|: 2 ω' = 10 - 0.4 ω², so
    # ω = W tanh(k (t - 0.1)) with W = sqrt(5 / 0.2) = 5 and k = sqrt(5 x 0.2) = 1
    h, a = _reference("RollingWheel")
    t = a[:, 0]
    r = _run("msl_rolling_wheel")

    def exact(x: np.ndarray) -> np.ndarray:
        return np.where(x > 0.1, 5.0 * np.tanh(np.maximum(x - 0.1, 0.0)), 0.0)

    assert np.max(np.abs(r["omega.wheel"] - exact(r.time))) < 1e-8 * 5.0  # observed 1.6e-9
    # Dymola (its Tolerance 1e-6) is 7.2e-7 of the peak off the closed form, and as far from us
    dymola = a[:, h.index("inertia.w")]
    on = _on_grid(t)
    theirs = np.max(np.abs(dymola[on] - exact(t[on]))) / 5.0
    gap = _compare(r, t, dymola, r["omega.wheel"])
    assert gap < 2e-6
    assert gap == pytest.approx(theirs, rel=0.01)
    assert r.events == [] and np.all(r["omega.wheel"][r.time <= 0.1] == 0.0)
    # the road load's whole moment is the drag (f = 0): 10 N·m at the equilibrium
    w = r["omega.wheel"]
    np.testing.assert_allclose(r["torque.road.total"], 0.4 * w * np.abs(w), rtol=1e-12)
    assert r["torque.road.total"][-1] == pytest.approx(10.0, rel=1e-3)


def _elastic_bearing_exact(t: np.ndarray) -> np.ndarray:
    """ElasticBearing with MSL's massless gear output, exactly: q = [phi_shaft, phi_housing,
    phi_load], the output at phi_s / 3 + 2 phi_h / 3 (the gear 3 on its support); x = [q, q',
    tau, tau'] with the drive 20 t N·m up to 5 s, then 100, solves x' = A x piece by piece."""
    Mi = np.diag([1.0, 1 / 5.0, 1 / 50.0])
    g = np.array([1 / 3, 2 / 3, -1.0])  # the spring's stretch phi_out - phi_load per q
    K = 1e3 * np.outer(g, g) + np.diag([0.0, 1e5, 0.0])
    A = np.zeros((8, 8))
    A[0:3, 3:6] = np.eye(3)
    A[3:6, 0:3] = -Mi @ K
    A[3:6, 3:6] = -Mi @ np.diag([0.0, 5.0, 0.0])
    A[3:6, 6] = Mi @ [1.0, 0.0, 0.0]
    A[6, 7] = 1.0
    x0 = np.zeros(8)
    x0[7] = 20.0
    x5 = scipy.linalg.expm(A * 5.0) @ x0
    x5[7] = 0.0
    return np.array(
        [
            scipy.linalg.expm(A * x) @ x0 if x <= 5.0 else scipy.linalg.expm(A * (x - 5.0)) @ x5
            for x in t
        ]
    )


def test_elastic_bearing_against_dymola_and_the_exact_solution() -> None:
    h, a = _reference("ElasticBearing")
    t = a[:, 0]
    on = np.abs(t / 0.005 - np.round(t / 0.005)) < 1e-6
    X = _elastic_bearing_exact(t[on][::4])
    gaps = []
    for J in (1e-4, 1e-6):  # the output's inertia (MSL: none)
        s = example_data("msl_elastic_bearing")
        s["masses"][3]["inertia"] = J
        r = vsdyn.simulate(s)
        got = {
            m: np.interp(t[on][::4], r.time, r[f"omega.{m}"]) for m in ("shaft", "housing", "load")
        }
        gaps.append(
            {
                m: np.max(np.abs(got[m] - X[:, k])) / np.max(np.abs(X[:, k]))
                for m, k in (("shaft", 3), ("housing", 4), ("load", 5))
            }
        )
    # the shaft and the load converge on the massless output as its inertia falls (observed
    # 2.1e-6 -> 1.7e-8 of the peak); the housing (a peak of 6.8e-4 rad/s) is 4e-5 of its peak
    # off at the default tolerance (2.7e-8 rad/s; 1.2e-9 at 1e-10)
    assert gaps[0]["shaft"] / gaps[1]["shaft"] > 50.0
    assert gaps[1]["shaft"] < 1e-7 and gaps[1]["load"] < 1e-7
    assert gaps[1]["housing"] < 1e-4
    # Dymola (its Tolerance 1e-6) is 6.9e-9 (shaft), 1.2e-9 (load) and 3.0e-4 (housing: MSL's
    # springDamper.w_rel, flange_a on the ground) of the peak off the exact solution, and
    # within that of vsdyn
    for col, m, k, tol in (
        ("shaft.w", "shaft", 3, 2e-8),
        ("load.w", "load", 5, 2e-8),
        ("springDamper.w_rel", "housing", 4, 1e-3),
    ):
        ref = a[on, h.index(col)][::4]
        theirs = np.max(np.abs(ref - X[:, k])) / np.max(np.abs(X[:, k]))
        assert theirs < tol, (col, theirs)
        assert _compare(r, t, a[:, h.index(col)], r[f"omega.{m}"]) < 2.0 * tol
    assert r.events == []


def _two_inertias(c: float, d: float, t: np.ndarray) -> np.ndarray:
    """J 1.1 driven by 10 sin(4 pi t), joined to J 2.2 by c, d, from rest, exactly:
    x = [phi_a, w_a, phi_b, w_b, sin, cos] with x' = A x."""
    Ja, Jb, w = 1.1, 2.2, 4 * np.pi
    A = np.zeros((6, 6))
    A[0, 1] = A[2, 3] = 1.0
    A[1] = [-c / Ja, -d / Ja, c / Ja, d / Ja, 10.0 / Ja, 0.0]
    A[3] = [c / Jb, d / Jb, -c / Jb, -d / Jb, 0.0, 0.0]
    A[4, 5], A[5, 4] = w, -w
    return np.array([scipy.linalg.expm(A * x) @ [0, 0, 0, 0, 0, 1.0] for x in t])


def test_generation_of_fmus_against_dymola_and_the_exact_solution() -> None:
    h, a = _reference("GenerationOfFMUs")
    t = a[:, 0]
    on = _on_grid(t)
    tt = t[on][::2]
    r = _run("msl_generation_of_fmus")
    X2, X3 = _two_inertias(1e4, 100.0, tt), _two_inertias(1e4, 0.0, tt)
    exact = {  # the rigid pair is one mass of 3.3: w = 10 (1 - cos 4 pi t) / (4 pi 3.3)
        "directInertia": (
            "directInertia.inertia.w",
            (1 - np.cos(4 * np.pi * tt)) / (0.4 * np.pi * 3.3),
        ),
        "inertia2a": ("inertia2a.w", X2[:, 1]),
        "inertia2b": ("inertia2b.w", X2[:, 3]),
        "inertia3a": ("inertia3a.w", X3[:, 1]),
        "inertia3b": ("inertia3b.w", X3[:, 3]),
    }
    # vsdyn within 2.8e-9 of the peak (the undamped spring), Dymola (its Tolerance 1e-6) up to
    # 9.3e-4 there (2.8e-8 for the rigid pair, 3.6e-6 with the damper)
    for m, (col, e) in exact.items():
        peak = np.max(np.abs(e))
        assert np.max(np.abs(np.interp(tt, r.time, r[f"omega.{m}"]) - e)) < 1e-8 * peak, m
        theirs = np.max(np.abs(a[on, h.index(col)][::2] - e)) / peak
        assert theirs < 2e-3, (col, theirs)
        assert _compare(r, t, a[:, h.index(col)], r[f"omega.{m}"]) < 1.1 * theirs + 1e-8
    assert np.max(np.abs(r["omega.directInertia"] - r["omega.inverseInertia"])) < 1e-12


def _eddy_brake(t_end: float, grid: np.ndarray) -> np.ndarray:
    """MSL's EddyCurrentTorque on J 1 from 20 rad/s into an adiabatic disc (C 1 J/K), by
    hand: w' = -2 tau x / (1 + x²), x = w / (w_n (1 + a (T - T_ref))), C T' = -M w."""
    from scipy.integrate import solve_ivp

    def f(_t: float, y: np.ndarray) -> list[float]:
        w, temp = y
        x = w / (10.0 * (1.0 + 0.00392 * (temp - 293.15)))
        m = 2.0 * 100.0 * x / (1.0 + x * x)
        return [-m, m * w]

    s = solve_ivp(
        f, (0.0, t_end), [20.0, 293.15], method="DOP853", rtol=1e-13, atol=1e-13, dense_output=True
    )
    return np.asarray(s.sol(grid))


def test_eddy_current_brake_against_dymola_and_a_hand_written_model() -> None:
    h, a = _reference("EddyCurrentBrake")
    t = a[:, 0]
    r = _run("msl_eddy_current_brake")
    w, temp, m = (
        r["omega.inertia"],
        r["temperature.eddyCurrentTorque"],
        r["torque.eddyCurrentTorque"],
    )
    hand = _eddy_brake(1.0, r.time)
    assert np.max(np.abs(w - hand[0])) < 1e-8 * 20.0
    assert np.max(np.abs(temp - hand[1])) < 1e-8 * 200.0
    # adiabatic: the disc takes the kinetic energy, C (T - T0) = J (w0² - w²) / 2
    np.testing.assert_allclose(temp - 293.15, 0.5 * (400.0 - w**2), rtol=0, atol=1e-8 * 200.0)
    # Kloss' equation at the disc's temperature (torque.<id>: positive brakes w > 0)
    x = w / (10.0 * (1.0 + 0.00392 * (temp - 293.15)))
    np.testing.assert_allclose(m, 200.0 * x / (1.0 + x * x), rtol=1e-12)
    e = r.summary["energy"]
    assert e["damping_loss"] == pytest.approx(200.0 - 0.5 * w[-1] ** 2, rel=1e-9)
    assert abs(e["relative_residual"]) < 1e-9
    # Dymola (its Tolerance 1e-6): the temperature within 8.4e-4 K of the hand model's (of
    # 200 K), the loss power within 2e-3 W (of 1600); vsdyn is as close to Dymola
    on = _on_grid(t)
    ref = _eddy_brake(1.0, t[on])
    theirs_t = np.max(np.abs(a[on, h.index("heatCapacitor.T")] - ref[1]))
    ours_t = np.max(np.abs(np.interp(t[on], r.time, temp) - a[on, h.index("heatCapacitor.T")]))
    assert theirs_t < 2e-3 and ours_t < 1.01 * theirs_t + 1e-6
    loss = a[:, h.index("eddyCurrentTorque.lossPower")]
    assert _compare(r, t, loss, m * w) < 1e-5


# ModelicaTest.Rotational (MSL's regression tests, same source and Dymola version): lines of
# J 1 that each test one friction element or one braking source, run side by side

_SINE = {"sine": {"amplitude": 10.0, "frequency": 1.0}}
_AT_HALF = {"step": {"time": 0.5, "before": 0.0, "after": 1.0}}  # f_normalized 100 * fn_max 1

TEST_FRICTION: dict[str, Any] = {
    "format": "vsdyn.scheme/1",
    "name": "ModelicaTest.Rotational.TestFriction",
    "masses": [
        {"id": m, "inertia": 1.0, "omega0": 0.0}
        for m in ("inertia", "inertia1", "inertia2", "inertia3", "inertia4", "inertia5")
    ],
    "devices": [
        # MSL's defaults: tau_pos [0, 1], peak 1; the brake and the clutch cgeo 1 x fn 100 x
        # mu 0.5 = 50 N m from 0.5 s
        {
            "id": "bearingFriction",
            "kind": "bearing_friction",
            "links": ["inertia"],
            "tau_pos": [[0.0, 1.0]],
        },
        {
            "id": "brake",
            "kind": "brake",
            "links": ["inertia1"],
            "capacity": 50.0,
            "engagement": _AT_HALF,
        },
        {
            "id": "clutch",
            "kind": "clutch",
            "links": ["inertia2", "inertia3"],
            "capacity": 50.0,
            "engagement": _AT_HALF,
        },
        # MSL's OneWayClutch (flange_b inertia4, flange_a inertia5) as a freewheel beside a
        # clutch: the same motion here, where inertia4 never falls behind inertia5
        {"id": "freewheel", "kind": "one_way_clutch", "links": ["inertia4", "inertia5"]},
        {
            "id": "oneWayClutch",
            "kind": "clutch",
            "links": ["inertia4", "inertia5"],
            "capacity": 50.0,
            "engagement": _AT_HALF,
        },
    ],
    "loads": [
        {"id": f"torque{k}", "kind": "torque", "mass": m, "torque": _SINE}
        for k, m in enumerate(("inertia", "inertia1", "inertia2", "inertia4"))
    ],
    "simulation": {"t_end": 1.1, "output_interval": 0.00022},
}


def test_modelica_test_friction_against_dymola_and_the_closed_form() -> None:
    r = vsdyn.simulate(TEST_FRICTION)
    tt = r.time
    w = 10.0 / (2.0 * np.pi)  # the sine's speed amplitude: ∫ 10 sin 2πt dt = w (1 - cos 2πt)

    def cos(x: Any) -> Any:
        return np.cos(2.0 * np.pi * x)

    # the bearing sticks until 10 sin 2πt = 1, slides forward against 1 N m until it stops,
    # where the sine (-8.7 N m) turns it at once: backward sliding, with no lock
    t0 = np.arcsin(0.1) / (2.0 * np.pi)
    t1 = brentq(lambda x: w * (cos(t0) - cos(x)) - (x - t0), 0.5, 1.0)
    bearing = np.where(
        tt < t0,
        0.0,
        np.where(tt < t1, w * (cos(t0) - cos(tt)) - (tt - t0), w * (cos(t1) - cos(tt)) + tt - t1),
    )
    # the brake's 50 N m from 0.5 s stops inertia1 and holds it; the clutch's 50 N m brings
    # inertia3 up and inertia2 down until they lock, then the pair shares the sine
    tb = brentq(lambda x: w * (1.0 - cos(x)) - 50.0 * (x - 0.5), 0.5001, 0.7)
    tc = brentq(lambda x: w * (1.0 - cos(x)) - 100.0 * (x - 0.5), 0.5001, 0.7)
    free = w * (1.0 - cos(tt))
    braked = np.where(tt < 0.5, free, np.maximum(free - 50.0 * (tt - 0.5), 0.0) * (tt < tb))
    driven = np.where(tt < 0.5, free, np.where(tt < tc, free - 50.0 * (tt - 0.5), free / 2))
    dragged = np.where(tt < 0.5, 0.0, np.where(tt < tc, 50.0 * (tt - 0.5), free / 2))
    exact = {
        "inertia": bearing,
        "inertia1": braked,
        "inertia2": driven,
        "inertia3": dragged,
        "inertia4": driven,
        "inertia5": dragged,
    }
    for m, want in exact.items():
        assert np.max(np.abs(r[f"omega.{m}"] - want)) < 1e-8 * 3.2, m  # peak 3.18 rad/s
    got = [(e.device, e.event) for e in r.events]
    assert got == [
        ("bearingFriction", "unlock"),
        ("clutch", "lock"),
        ("freewheel", "lock"),
        ("oneWayClutch", "lock"),
        ("brake", "lock"),
        ("freewheel", "unlock"),  # the sine drives forward again at 1 s; the clutch holds
    ]
    np.testing.assert_allclose([e.time for e in r.events][:5], [t0, tc, tc, tc, tb], atol=1e-9)
    # a locked freewheel lets go when its moment passes OWC_TOL (abs(m) + 51 N m) = 1.8e-7
    # N m, 5.8e-9 s after the moment 5 sin 2πt changes sign
    assert 1.0 <= r.events[5].time < 1.0 + 1e-8
    # Dymola: every speed within 1.5e-5 of its peak (observed 9.8e-6, the bearing); its
    # modes change at the same instants, 1.9e-6 s late at most
    h, a = _reference("TestFriction")
    t = a[:, 0]
    on = np.abs(t / 0.00022 - np.round(t / 0.00022)) < 1e-6
    pairs = {
        "inertia.w": r["omega.inertia"],
        "inertia1.w": r["omega.inertia1"],
        "inertia2.w": r["omega.inertia2"],
        "clutch.w_rel": r["omega.inertia3"] - r["omega.inertia2"],
        "inertia5.w": r["omega.inertia5"],
        "oneWayClutch.w_rel": r["omega.inertia4"] - r["omega.inertia5"],
    }
    for name, mine in pairs.items():
        ref = a[:, h.index(name)]
        assert np.max(np.abs(np.interp(t[on], tt, mine) - ref[on])) < 1.5e-5 * 3.2, name
    modes = {
        dev: [x for x, _, _ in _transitions(t, a[:, h.index(f"{dev}.mode")])]
        for dev in ("bearingFriction", "brake", "clutch")
    }
    np.testing.assert_allclose(modes["bearingFriction"], [t0, t1], atol=2.5e-6)
    np.testing.assert_allclose(modes["brake"], [0.5, tb], atol=2.5e-6)
    np.testing.assert_allclose(modes["clutch"], [0.5, tc], atol=2.5e-6)


TEST_BRAKING: dict[str, Any] = {
    "format": "vsdyn.scheme/1",
    "name": "ModelicaTest.Rotational.TestBraking",
    "masses": [
        {"id": f"inertia{k}", "inertia": 1.0, "omega0": 20.0 if k == 5 else 100.0}
        for k in range(1, 6)
    ],
    "devices": [
        # LinearSpeedDependentTorque -100 w / 100: a damper of 1 N m s
        {"id": "linear", "kind": "damper", "links": ["inertia1"], "damping": 1.0},
        # QuadraticSpeedDependentTorque -100 (w / 100)²: air drag rho/2 cd_a r³ = 0.01
        {
            "id": "quadratic",
            "kind": "road_load",
            "links": ["inertia2"],
            "vehicle_mass": 1.0,
            "wheel_radius": 1.0,
            "cd_a": 0.02,
            "air_density": 1.0,
        },
        # SignTorque -100 sign(w) (MSL smooths the sign below w0 = 1): a brake of 100 N m
        {"id": "sign", "kind": "brake", "links": ["inertia4"], "capacity": 100.0},
        {
            "id": "eddy",
            "kind": "eddy_current_brake",
            "links": ["inertia5"],
            "tau_nominal": 100.0,
            "w_nominal": 10.0,
            "alpha20": 0.00392,
            "t_ref": 293.15,
            "heat_capacity": 1.0,
            "temperature0": 293.15,
        },
    ],
    "loads": [{"id": "constant", "kind": "torque", "mass": "inertia3", "torque": -100.0}],
    "simulation": {"t_end": 2.0, "output_interval": 0.0004},
}


def test_modelica_test_braking_against_dymola_and_the_closed_forms() -> None:
    r = vsdyn.simulate(TEST_BRAKING)
    tt = r.time
    exact = {
        "inertia1": 100.0 * np.exp(-tt),  # w' = -w
        "inertia2": 100.0 / (1.0 + tt),  # w' = -w² / 100
        "inertia3": 100.0 - 100.0 * tt,  # the constant moment turns it backward
        "inertia4": np.maximum(100.0 - 100.0 * tt, 0.0),  # stops at 1 s and is held
        "inertia5": _eddy_brake(2.0, tt)[0],
    }
    for m, want in exact.items():
        assert np.max(np.abs(r[f"omega.{m}"] - want)) < 1e-9 * 100.0, m
    assert [(e.device, e.event) for e in r.events] == [("sign", "lock")]
    assert r.events[0].time == pytest.approx(1.0, abs=1e-12)
    # Dymola is up to 5.1e-6 of the peak off these (the eddy line; the linear and quadratic
    # 8.6e-7 and 1.0e-6), and vsdyn as far from Dymola: the gap is Dymola's. But the sign
    # line near its stop, where MSL's smoothed sign leaves it 9.6e-3 rad/s at 1 s
    h, a = _reference("TestBraking")
    t = a[:, 0]
    on = np.abs(t / 0.0004 - np.round(t / 0.0004)) < 1e-6
    for k in range(1, 6):
        ref = a[on, h.index(f"inertia{k}.w")]
        want = np.interp(t[on], tt, exact[f"inertia{k}"])
        away = np.abs(t[on] - 1.0) > 2e-3 if k == 4 else np.ones(on.sum(), dtype=bool)
        theirs = np.max(np.abs(ref - want)[away])
        ours = np.max(np.abs(np.interp(t[on], tt, r[f"omega.inertia{k}"]) - ref)[away])
        assert theirs < 6e-6 * np.max(np.abs(ref)), k
        assert ours < 1.01 * theirs + 1e-8 * np.max(np.abs(ref)), k
    near = np.abs(t - 1.0) <= 2e-3
    assert (
        np.max(np.abs(a[near, h.index("inertia4.w")] - np.maximum(100 - 100 * t[near], 0))) < 1.2e-2
    )
