"""The shipped MSL examples against the Modelica Association's published Dymola 2020x
reference results (tests/data/msl, provenance in its README).

Dymola ran at its Tolerance 1e-6, and the tests allow for that. Where a closed form exists,
the same tests show that the gap between the two is Dymola's.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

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
