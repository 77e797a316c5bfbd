"""The logical equations (21)–(22) on the hard cases, each against a closed form:
a locked brake under a pulsating load, a huge brake switched on by a step at tight
tolerances, statically indeterminate locked sets, a brake engaging on a gearbox at rest,
and an engagement that crosses zero inside a table segment."""

from __future__ import annotations

import copy
import math
import random
import threading
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn import signals


def _pulsating_brake_events(
    cap: float, amp: float, t_end: float, skip: float = 1e-4
) -> list[tuple[float, str]]:
    """J = 1 at rest, brake `cap`, moment amp sin(2 pi t). Locked: it breaks away when
    amp |sin| = cap (21), slipping in the direction of the moment s; then
    w(t) = amp/(2 pi) (cos 2 pi t_u - cos 2 pi t) - cap s (t - t_u) until w = 0 (22),
    looked for from t_u + skip on."""
    w = 2 * math.pi
    t1 = math.asin(cap / amp) / w
    out: list[tuple[float, str]] = []
    t = 0.0
    while True:
        # next breakaway after t: amp |sin(w t)| = cap, at k/2 + t1 (k = 0, 1, ...)
        k = math.floor((t - t1) * 2) + 1
        tu = k / 2 + t1
        if tu <= t + 1e-12:
            tu += 0.5
        if tu >= t_end:
            return out
        out.append((tu, "unlock"))
        s = 1.0 if math.sin(w * tu) > 0 else -1.0

        def omega(x: float, tu: float = tu, s: float = s) -> float:
            return amp / w * (math.cos(w * tu) - math.cos(w * x)) - cap * s * (x - tu)

        grid = np.linspace(tu + skip, tu + 2.0, 200001)  # past the rounding of w ~ (t-tu)^2
        vals = np.array([omega(x) for x in grid])
        z = int(np.flatnonzero(np.sign(vals) == -s)[0])
        tl = brentq(omega, grid[z - 1], grid[z], xtol=1e-15)
        if tl >= t_end:
            return out
        assert abs(amp * math.sin(w * tl)) < cap  # it holds once stopped: locked
        out.append((tl, "lock"))
        t = tl


def test_a_locked_brake_under_a_pulsating_load_breaks_away_every_half_period() -> None:
    # finding 1: the state stands still while locked, so only the guard sees the load
    s = scheme(
        [{"id": "J", "inertia": 1.0, "omega0": 0.0}],
        [{"id": "B", "kind": "brake", "links": ["J"], "capacity": 10.0}],
        [torque("M", "J", {"sine": {"amplitude": 15.0, "frequency": 1.0}})],
        t_end=3.0,
    )
    r = vsdyn.simulate(s)  # default settings
    want = _pulsating_brake_events(10.0, 15.0, 3.0)
    assert want[0][0] == pytest.approx(math.asin(10 / 15) / (2 * math.pi))  # 0.1161 s
    assert len(want) >= 10
    got = [(e.time, e.event) for e in r.events]
    assert [g[1] for g in got] == [w[1] for w in want]
    np.testing.assert_allclose([g[0] for g in got], [w[0] for w in want], atol=1e-7, rtol=0)


@pytest.mark.parametrize("amp", [10.2, 10.02, 10.002])
def test_a_locked_brake_breaks_away_under_a_load_that_barely_passes_its_capacity(
    amp: float,
) -> None:
    # the same with the moment's peak 2, 0.2 and 0.02 % above the capacity: each breakaway
    # lasts 2 acos(10 / amp) / (2 pi) = 64, 20 and 6.4 ms, between the guard samples of a
    # step of up to an eighth of the period (31 ms apart). The dips are found on the quartic
    # through the samples; before, none of the 12 events at 10.02 or 10.002 was found
    s = scheme(
        [{"id": "J", "inertia": 1.0}],
        [{"id": "B", "kind": "brake", "links": ["J"], "capacity": 10.0}],
        [torque("M", "J", {"sine": {"amplitude": amp, "frequency": 1.0}})],
        t_end=3.0,
    )
    r = vsdyn.simulate(s)
    want = _pulsating_brake_events(10.0, amp, 3.0)
    assert len(want) == 12
    got = [(e.time, e.event) for e in r.events]
    assert [g[1] for g in got] == [w[1] for w in want]
    np.testing.assert_allclose([g[0] for g in got], [w[0] for w in want], atol=1e-7, rtol=0)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
@pytest.mark.parametrize("excess", [1e-5, 1e-6, 1e-7])
def test_a_locked_brake_breaks_away_under_a_load_that_grazes_its_capacity(
    excess: float, tol: float
) -> None:
    # the same with the peak 1e-5, 1e-6 and 1e-7 over the capacity: the moment is over it
    # for (pi - 2 asin(1 / (1 + excess))) / (2 pi) = 1.4, 0.45 and 0.14 ms per half period,
    # and the slip lasts 1.5 times that. Neither the samples of a step (31 ms apart) nor the
    # quartic through them see it: the parabola through the samples around their least puts
    # it within their differences of zero, and the guard's least is sought on the dense
    # output. Before, none of the 12 events was found at 1e-5 and below (default settings)
    amp = 10.0 * (1.0 + excess)
    s = scheme(
        [{"id": "J", "inertia": 1.0}],
        [{"id": "B", "kind": "brake", "links": ["J"], "capacity": 10.0}],
        [torque("M", "J", {"sine": {"amplitude": amp, "frequency": 1.0}})],
        t_end=3.0,
    )
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    want = _pulsating_brake_events(10.0, amp, 3.0, skip=1e-5)
    assert len(want) == 12
    got = [(e.time, e.event) for e in r.events]
    assert [g[1] for g in got] == [w[1] for w in want]
    # (a lock ends a slip of ~1e-10 rad/s at 1e-7, below atol = 1e-6: 2e-9 s off there)
    np.testing.assert_allclose([g[0] for g in got], [w[0] for w in want], atol=1e-8, rtol=0)
    assert float(np.max(np.abs(r["omega.J"]))) < 1e-6  # the slips are that short


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
@pytest.mark.parametrize("excess", [1e-3, 1e-5, 1e-6])
def test_a_freewheel_beside_a_locked_clutch_lets_go_for_every_pull_however_short(
    excess: float, tol: float
) -> None:
    # In (J 1) held by brake B, Out (J 1.5) by clutch C; the freewheel W beside C (free
    # while Out runs ahead) carries the moment T = 5 (1 + excess) sin(4 pi t) - 5 on Out
    # while it pushes (T < 0, weight 1e6 in the split) and lets go while it pulls: for
    # (pi - 2 asin(1 / (1 + excess))) / (4 pi) = 11, 1.1 and 0.36 ms around t = 1/8 and
    # 5/8. It locks again where T turns back to pushing (exactly: its guard is its share),
    # and lets go where T passes its share's rounding band (OWC_TOL of the set's capacities,
    # 1.1 uN·m here, against peaks of 5 mN·m to 5 uN·m: up to 5 % of the window late).
    # Nothing moves. Before, the windows at 1e-5 and 1e-6 were missed at default settings,
    # as for the brake above
    a, b = 5.0 * (1.0 + excess), 5.0
    s = scheme(
        [{"id": "In", "inertia": 1.0}, {"id": "Out", "inertia": 1.5}],
        [
            {"id": "W", "kind": "one_way_clutch", "links": ["Out", "In"]},
            {"id": "C", "kind": "clutch", "links": ["In", "Out"], "capacity": 100.0},
            {"id": "B", "kind": "brake", "links": ["In"], "capacity": 300.0},
        ],
        [torque("T", "Out", {"sine": {"amplitude": a, "frequency": 2.0, "offset": -b}})],
        t_end=1.0,
    )
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    th = math.asin(b / a)
    windows = [
        ((th + 2 * math.pi * n) / (4 * math.pi), (math.pi - th + 2 * math.pi * n) / (4 * math.pi))
        for n in (0, 1)
    ]
    got = [(e.time, e.device, e.event) for e in r.events]
    assert [(d, k) for _, d, k in got] == [("W", "unlock"), ("W", "lock")] * 2, got
    for (t_on, t_off), (tu, _, _), (tl, _, _) in zip(windows, got[0::2], got[1::2], strict=True):
        assert tl == pytest.approx(t_off, abs=1e-9)
        assert t_on - 1e-9 <= tu <= t_on + 0.1 * (t_off - t_on)
    np.testing.assert_allclose(r["omega.In"], 0.0, atol=1e-12)
    np.testing.assert_allclose(r["omega.Out"], 0.0, atol=1e-12)


def test_a_huge_brake_switched_on_by_a_step_at_tight_tolerances_ends() -> None:
    # finding 2: a rejected step next to a breakpoint used to restore h for ever. J = 1
    # at 10 rad/s; brake 5000 N·m from t = 0.5: stops at 0.5 + 10/5000 = 0.502 s
    # the kernel is compiled before the clock starts (cold, under load, that takes tens of s)
    vsdyn.simulate(scheme([{"id": "J", "inertia": 1.0, "omega0": 1.0}], t_end=0.01))
    for cap, tol in ((5000.0, 1e-10), (5e7, None)):
        s = scheme(
            [{"id": "J", "inertia": 1.0, "omega0": 10.0}],
            [
                {
                    "id": "B",
                    "kind": "brake",
                    "links": ["J"],
                    "capacity": cap,
                    "engagement": {"step": {"time": 0.5}},
                }
            ],
            t_end=1.0,
        )
        cancel = vsdyn.Cancel()
        timer = threading.Timer(60.0, cancel.set)  # a hang shows as "stopped", not for ever
        timer.start()
        try:
            r = vsdyn.simulate(s, rtol=tol, atol=tol, cancel=cancel)
        finally:
            timer.cancel()
        assert r.status == "finished"
        assert [(e.device, e.event) for e in r.events] == [("B", "lock")]
        assert r.events[0].time == pytest.approx(0.5 + 10.0 / cap, abs=1e-9)
        assert r.final("omega.J") == 0.0


def test_the_cancel_flag_stops_the_compiled_stepper() -> None:
    cancel = vsdyn.Cancel()
    cancel.set()
    r = vsdyn.simulate("mzkt7922", cancel=cancel)
    assert r.status == "stopped" and r.summary["t_reached"] == 0.0


def test_two_brakes_on_masses_joined_by_a_shaft_stop_together_and_share_by_capacity() -> None:
    # finding 3a: J1 = J2 = 1 at 10 rad/s joined by a shaft; brakes 30 on J1 and 10 on J2
    # stop them at t = 2 * 10 / 40 = 0.5. Held, the moment 200 (t - 0.5) on J1 is shared
    # 3 : 1 (least squares by capacity) until it reaches 30 + 10 = 40 at t = 0.7; then
    # 2 w' = 200 (t - 0.5) - 40, w = 50 (t - 0.7)^2.
    s = scheme(
        [
            {"id": "J1", "inertia": 1.0, "omega0": 10.0},
            {"id": "J2", "inertia": 1.0, "omega0": 10.0},
        ],
        [
            {"id": "S", "kind": "shaft", "links": ["J1", "J2"]},
            {"id": "B1", "kind": "brake", "links": ["J1"], "capacity": 30.0},
            {"id": "B2", "kind": "brake", "links": ["J2"], "capacity": 10.0},
        ],
        [torque("T", "J1", {"table": [[0, 0], [0.5, 0], [1, 100]]})],
        output_interval=0.01,
    )
    assert not [d for d in vsdyn.validate(s) if d.severity == "error"]
    r = vsdyn.simulate(s)
    ev = sorted((e.time, e.device, e.event) for e in r.events)
    assert [(d, k) for _, d, k in ev] == [
        ("B1", "lock"),
        ("B2", "lock"),
        ("B1", "unlock"),
        ("B2", "unlock"),
    ]
    np.testing.assert_allclose([t for t, _, _ in ev], [0.5, 0.5, 0.7, 0.7], atol=1e-7)
    i = int(np.searchsorted(r.time, 0.6))  # T = 20: 15 + 5, the shaft carries B2's 5
    assert r["torque.B1"][i] == pytest.approx(15.0, rel=1e-9)
    assert r["torque.B2"][i] == pytest.approx(5.0, rel=1e-9)
    assert r["torque.S"][i] == pytest.approx(5.0, rel=1e-9)
    i = int(np.searchsorted(r.time, 0.9))
    assert r["omega.J1"][i] == pytest.approx(50.0 * (r.time[i] - 0.7) ** 2, rel=1e-8)


def test_a_one_way_clutch_beside_a_friction_clutch_locks_with_it() -> None:
    # finding 3b: A (J 1, 10 rad/s), B (J 2, at rest, 20 N·m on it), a one-way clutch W
    # and a clutch C of 5 N·m, both A-B. C slips: w_A = 10 - 5 t, w_B = 12.5 t, equal at
    # t = 4/7; both lock. Then w' = 20/3 for both, and A needs -M = 20/3 from the pair:
    # the one-way clutch can push (M <= 0), so it carries it; C carries ~0 (<= 5).
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 10.0}, {"id": "B", "inertia": 2.0, "omega0": 0.0}],
        [
            {"id": "W", "kind": "one_way_clutch", "links": ["A", "B"]},
            {"id": "C", "kind": "clutch", "links": ["A", "B"], "capacity": 5.0},
        ],
        [torque("TB", "B", 20.0)],
        t_end=2.0,
    )
    r = vsdyn.simulate(s)
    assert sorted((e.device, e.event) for e in r.events) == [("C", "lock"), ("W", "lock")]
    for e in r.events:
        assert e.time == pytest.approx(4.0 / 7.0, abs=1e-7)
    i = int(np.searchsorted(r.time, 1.5))
    w = 10.0 - 5.0 * 4.0 / 7.0 + 20.0 / 3.0 * (r.time[i] - 4.0 / 7.0)
    assert r["omega.A"][i] == pytest.approx(w, rel=1e-9)
    assert r["omega.B"][i] == pytest.approx(w, rel=1e-9)
    total = r["torque.W"][i] + r["torque.C"][i]
    assert total == pytest.approx(-20.0 / 3.0, rel=1e-9)
    assert r["torque.W"][i] <= 0 and abs(r["torque.C"][i]) <= 5.0


def _static_residual(r: vsdyn.Result, s: dict[str, Any], i: int) -> float:
    """Largest |M_B - sum_k A_jk M_k| over the masses at row i: (19) with w' = 0."""
    srm = vsdyn.srm(s)
    moments = np.array([r[f"torque.{d}"][i] for d in srm.devices])
    ext = np.zeros(len(srm.masses))
    for ld in s["loads"]:
        ext[srm.masses.index(ld["mass"])] += ld["torque"]
    return float(np.max(np.abs(ext - srm.A @ moments)))


def test_a_third_brake_engaging_on_a_gearbox_at_rest_locks_and_shares() -> None:
    # finding 4: a 2-DOF differential (u = -1: w1 + w2 - 2 w3 = 0) held at rest by brakes
    # F1 on J1 and F2 on J2 under 5 N·m on J3; F3 on J3 engages at 0.5 s: it locks with no
    # slip and takes a share; nothing unlocks, nothing moves, every mass stays in balance.
    s = scheme(
        [{"id": f"J{k}", "inertia": 1.0, "omega0": 0.0} for k in (1, 2, 3)],
        [
            {"id": "D", "kind": "differential", "links": ["J1", "J2", "J3"], "ratio": -1.0},
            {"id": "F1", "kind": "brake", "links": ["J1"], "capacity": 200.0},
            {"id": "F2", "kind": "brake", "links": ["J2"], "capacity": 200.0},
            {
                "id": "F3",
                "kind": "brake",
                "links": ["J3"],
                "capacity": 200.0,
                "engagement": {"step": {"time": 0.5}},
            },
        ],
        [torque("T", "J3", 5.0)],
        output_interval=0.01,
    )
    r = vsdyn.simulate(s)
    assert [(e.device, e.event) for e in r.events] == [("F3", "lock")]
    assert r.events[0].time == pytest.approx(0.5, abs=1e-12)
    after = r.time > 0.5
    assert np.all(r["lambda.F3"][after] == 0.0)
    for k in (1, 2, 3):
        np.testing.assert_allclose(r[f"omega.J{k}"], 0.0, atol=1e-12)
    for i in (10, 60, 99):
        assert _static_residual(r, s, i) < 1e-12
    # before: the differential splits 5 N·m on the carrier into 2.5 + 2.5 on the brakes;
    # after: least squares by capacity (200 each) over F1, F2, F3
    assert r["torque.F1"][10] == pytest.approx(2.5, rel=1e-12)
    assert abs(r["torque.F3"][60]) < 5.0
    assert r["torque.F1"][60] == pytest.approx(r["torque.F2"][60], rel=1e-12)


def test_an_engagement_that_crosses_zero_inside_a_table_segment_is_a_breakpoint() -> None:
    # finding 5: engagement -1 -> 1 over 0..2 s crosses 0 at t = 1 (the capacity's kink)
    assert signals.breakpoints(
        signals.pack(vsdyn.load_scheme(_zero_crossing()).devices[0].engagement),
        10.0,
        engagement=True,
    ) == [1.0, 2.0]  # type: ignore[union-attr]  # noqa: E501
    # J1 = J2 = 1, w1(0) = 10; capacity 80 max(0, t - 1): w1 = 10 - 40 (t - 1)^2,
    # w2 = 40 (t - 1)^2, equal (5) at t = 1 + sqrt(1/8)
    r = vsdyn.simulate(_zero_crossing())
    tl = 1.0 + math.sqrt(1.0 / 8.0)
    assert [(e.device, e.event) for e in r.events] == [("C", "lock")]
    assert r.events[0].time == pytest.approx(tl, abs=1e-7)
    t = r.time
    w1 = np.where(t < 1, 10.0, np.where(t < tl, 10.0 - 40.0 * (t - 1) ** 2, 5.0))
    np.testing.assert_allclose(r["omega.J1"], w1, atol=1e-6 * 10.0)


def _zero_crossing() -> dict[str, Any]:
    return scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": 10.0}, {"id": "J2", "inertia": 1.0, "omega0": 0.0}],
        [
            {
                "id": "C",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "capacity": 80.0,
                "engagement": {"table": [[0.0, -1.0], [2.0, 1.0]]},
            }
        ],
        t_end=3.0,
    )


def test_a_clutch_engaged_on_a_slip_that_reversed_while_open_slips_then_locks() -> None:
    # J1 = J2 = 1; w1 = 10, w2 = 0; 40 N·m on J2: w2 = 40 t passes w1 at 0.25 s while the
    # clutch is open (no event, no breakpoint). Engaged at 0.5 s (30 N·m) on slip
    # 10 - 20 = -10 it must slip: w1' = +30, w2' = 40 - 30 = 10, the slip closes at
    # 20 rad/s^2: lock at 1.0 s at 25 rad/s; then both at 40 / 2 = 20 rad/s^2 (the
    # clutch carries 20 <= 30). Locking at 0.5 s with a jump was the error.
    s = scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": 10.0}, {"id": "J2", "inertia": 1.0, "omega0": 0.0}],
        [
            {
                "id": "C",
                "kind": "clutch",
                "links": ["J1", "J2"],
                "capacity": 30.0,
                "engagement": {"step": {"time": 0.5}},
            }
        ],
        [torque("T", "J2", 40.0)],
        t_end=1.5,
    )
    r = vsdyn.simulate(s)
    assert [(e.device, e.event) for e in r.events] == [("C", "lock")]
    assert r.events[0].time == pytest.approx(1.0, abs=1e-7)
    assert r.final("omega.J1") == pytest.approx(35.0, rel=1e-9)
    assert r.summary["energy"]["locking_loss"] == pytest.approx(0.0, abs=1e-9)


def test_the_msl_one_way_clutch_example_runs_through_its_indeterminate_locks() -> None:
    # finding 3c: MSL Rotational.Examples.OneWayClutch (a freewheel in parallel with an
    # engaged clutch). While both are locked the pair is one constraint held by two
    # devices: the speeds are equal, the freewheel only pushes (M <= 0), the clutch stays
    # within its static capacity 25 x 1.5 N·m; the first version stopped with a tie-up.
    r = vsdyn.simulate("msl_one_way_clutch")
    both = (r["lambda.W"] == 0) & (r["lambda.C"] == 0)
    assert both.sum() > 100
    np.testing.assert_allclose(r["omega.In"][both], r["omega.Out"][both], atol=1e-9)
    assert np.all(r["torque.W"][r["lambda.W"] == 0] <= 1e-9)
    assert np.all(np.abs(r["torque.C"][r["lambda.C"] == 0]) <= 37.5 * (1 + 1e-12))
    # engaged at 0.3 s on a slip, the clutch slips first (kinetic 1.5 N·m), no jump
    lock = [e.time for e in r.events if e.device == "C" and e.event == "lock"]
    assert lock and lock[0] > 0.3 + 1e-3
    assert r.summary["energy"]["locking_loss"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_freewheel_held_by_a_locked_clutch_locks_when_it_could_carry_the_moment(
    tol: float,
) -> None:
    # MSL OneWayClutch with the clutch C locked (0.43 s to 0.95 s): In and Out (J 1 each)
    # move as one under 10 sin(6 pi t) on In, so the pair passes 5 sin(6 pi t) to Out. The
    # freewheel W can only push (M_W <= 0): it carries it while 5 sin(6 pi t) > 0 and is
    # free while it is < 0, i.e. it unlocks at 1/2 and 5/6 and locks again at 2/3 s. Held
    # at zero slip by C, W's slip says nothing: its lock was found at 0.675, 0.686 and
    # 0.779 s at these tolerances before its guard was the moment it would carry.
    r = vsdyn.simulate("msl_one_way_clutch", rtol=tol, atol=tol)
    w = [(e.time, e.event) for e in r.events if e.device == "W" and 0.45 < e.time < 0.9]
    assert [k for _, k in w] == ["unlock", "lock", "unlock"]
    for (t, _), exact in zip(w, (0.5, 2.0 / 3.0, 5.0 / 6.0), strict=True):
        assert t == pytest.approx(exact, abs=1e-9)
    on = (r.time > 0.45) & (r.time < 0.9)
    transmitted = 5.0 * np.sin(6.0 * np.pi * r.time[on])
    carried = r["torque.W"][on] - r["torque.C"][on]  # W links Out -> In, C In -> Out
    np.testing.assert_allclose(carried, -transmitted, atol=1e-7)
    assert np.all(r["torque.W"][on] <= 1e-9)
    free = r["lambda.W"][on] == 1
    np.testing.assert_allclose(r["torque.C"][on][free], transmitted[free], atol=1e-7)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_brake_at_its_capacity_in_a_locked_set_holds_while_another_split_fits(
    tol: float,
) -> None:
    # A and B (at rest) joined by a gear w_A = u w_B (u = 1/2), brakes BA (C_A = 10 N·m) on
    # A and BB (C_B = 2) on B, a load T(t) = 12 t, then 12 (2 - t) on A. At rest
    # M_BA + M_BB / u = T, split by least squares weighted by the capacities:
    # M_BA = T C_A / (C_A + C_B / u^2) = 10 T / 18, M_BB = (T / 18) C_B / u = 4 T / 18.
    # That split puts BB past C_B from T = 9 (t = 0.75), but the set holds up to
    # T = C_A + C_B / u = 14: BB carries C_B and BA T - C_B / u (the split within the limits
    # nearest to the least-squares one) until the load falls to 9 again at 1.25 s. No
    # device slips. Before, BB was released at 0.75 s (slipping at zero slip, its speed held
    # by BA and the gear) and locked again at 1.25 s
    s = scheme(
        [{"id": "A", "inertia": 1.0}, {"id": "B", "inertia": 2.0}],
        [
            {"id": "G", "kind": "gear", "links": ["A", "B"], "ratio": 0.5},
            {"id": "BA", "kind": "brake", "links": ["A"], "capacity": 10.0},
            {"id": "BB", "kind": "brake", "links": ["B"], "capacity": 2.0},
        ],
        [torque("T", "A", {"table": [[0, 0], [1, 12], [2, 0]]})],
        t_end=2.0,
        output_interval=0.01,
    )
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    assert r.events == []
    t = r.time
    load = np.where(t <= 1.0, 12.0 * t, 12.0 * (2.0 - t))
    limit = (t > 0.75) & (t < 1.25)
    np.testing.assert_allclose(np.abs(r["torque.BB"][limit]), 2.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.BA"][limit]), load[limit] - 4.0, atol=1e-9)
    shared = ~limit
    np.testing.assert_allclose(np.abs(r["torque.BB"][shared]), 4.0 * load[shared] / 18.0, atol=1e-9)
    np.testing.assert_allclose(
        np.abs(r["torque.BA"][shared]), 10.0 * load[shared] / 18.0, atol=1e-9
    )
    np.testing.assert_allclose(r["omega.A"], 0.0, atol=1e-9)


@pytest.mark.parametrize("tau", [2.5e-4, 2.5e-5, 2.5e-6])
@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_freewheel_released_at_zero_slip_locks_when_the_slip_comes_back(
    tol: float, tau: float
) -> None:
    # In and Out (J 1) at rest, a clutch C holds them together until it opens at t1 = 0.5 s;
    # T_o = A (t1 + tau - t) on Out, A = 100 N·m/s. While C holds, Out pulls In, which the
    # freewheel W (free while Out runs ahead) cannot: W is free, held at zero slip. When C
    # opens, Out runs ahead for a moment: v = w_Out - w_In, v' = A (tau - s), s = t - t1, so
    # v = A (tau s - s^2 / 2) comes back to 0 at s = 2 tau: W locks at t1 + 2 tau with no
    # overrun and no loss. Released at zero slip, W's slip was -1e-16 by rounding once, and
    # its direction was taken from it: at tau = 25 us, rtol 1e-12 it never locked and In
    # overran Out by 12 rad/s.
    a, t1 = 100.0, 0.5
    s = scheme(
        [{"id": "In", "inertia": 1.0, "omega0": 0.0}, {"id": "Out", "inertia": 1.0, "omega0": 0.0}],
        [
            {"id": "W", "kind": "one_way_clutch", "links": ["Out", "In"]},
            {
                "id": "C",
                "kind": "clutch",
                "links": ["In", "Out"],
                "capacity": 1000.0,
                "engagement": {"step": {"time": t1, "before": 1.0, "after": 0.0}},
            },
        ],
        [torque("T", "Out", {"table": [[0.0, a * (t1 + tau)], [1.0, a * (t1 + tau - 1.0)]]})],
        t_end=1.0,
    )
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    lock = [e.time for e in r.events if e.device == "W" and e.event == "lock"]
    assert lock and lock[0] == pytest.approx(t1 + 2.0 * tau, abs=1e-9)
    assert float(np.min(r["omega.Out"] - r["omega.In"])) > -1e-9  # In never overruns Out
    assert r.summary["energy"]["locking_loss"] == pytest.approx(0.0, abs=1e-9)


SINE_ON_OUT = {
    "amplitude": 21.317660325399853,
    "frequency": 7.822847849117473,
    "phase": 0.805375547559656,
}


def test_a_freewheel_whose_slip_comes_back_inside_a_quarter_step_is_not_overrun() -> None:
    # MSL OneWayClutch with a weaker clutch (1.78 N·m, static factor 23.1) and a sine on
    # Out: when C opens at 0.95 s, W's slip leaves zero and comes back 0.48 ms later, inside
    # the first quarter of a 3.8 ms step, whose guard samples all saw it below zero: the lock
    # came at the step's end, In 4e-3 rad/s (rtol 1e-12) to 0.1 rad/s (1e-6) past Out. A
    # freewheel is never overrun, and a lock at zero relative speed loses no energy; the
    # lock times agree at every tolerance.
    s = vsdyn.load_scheme("msl_one_way_clutch").to_dict()
    for d in s["devices"]:
        if d["id"] == "C":
            d["capacity"], d["static_factor"] = 1.779353459884222, 23.14019266683645
    s["loads"].append({"id": "X", "kind": "torque", "mass": "Out", "torque": {"sine": SINE_ON_OUT}})
    locks = []
    for tol in (1e-6, 1e-9, 1e-12):
        r = vsdyn.simulate(s, rtol=tol, atol=tol)
        assert float(np.min(r["omega.Out"] - r["omega.In"])) > -1e-8
        assert abs(r.summary["energy"]["locking_loss"]) < 1e-9
        locks.append([e.time for e in r.events if e.device == "W" and e.event == "lock"])
    assert len(locks[0]) == len(locks[1]) == len(locks[2])
    np.testing.assert_allclose(locks[0], locks[2], atol=1e-8)
    np.testing.assert_allclose(locks[1], locks[2], atol=1e-8)


def _parallel_brakes(engagement: Any, load: float) -> dict[str, Any]:
    return scheme(
        [{"id": "A", "inertia": 2.0, "omega0": 0.0}],
        [
            {"id": "B1", "kind": "brake", "links": ["A"], "capacity": 30.0},
            {
                "id": "B2",
                "kind": "brake",
                "links": ["A"],
                "capacity": 10.0,
                "engagement": engagement,
            },
        ],
        [torque("T", "A", load)],
        output_interval=0.1,
    )


@pytest.mark.parametrize("released", [True, False])
def test_a_zero_capacity_member_of_a_locked_parallel_group_is_not_reported_locked(
    released: bool,
) -> None:
    # issue 9 item 8: A at rest under 5 N·m held by brakes 30 and 10, shares 3.75 : 1.25 (in
    # proportion to capacity). B2's engagement steps 1 -> 0 at 0.5 s (or 0 -> 1): from 0.5 s
    # on (the grid point itself included, the right limit of the step) an open B2 is λ = 1
    # and carries nothing, B1 all 5; an engaged one is locked and carries its 1.25.
    before, after = (1.0, 0.0) if released else (0.0, 1.0)
    r = vsdyn.simulate(
        _parallel_brakes({"step": {"time": 0.5, "before": before, "after": after}}, 5.0)
    )
    assert [(e.time, e.device, e.event) for e in r.events] == [
        (pytest.approx(0.5, abs=1e-12), "B2", "unlock" if released else "lock")
    ]
    lam_b2 = np.where(r.time >= 0.5 - 1e-12, after == 0.0, before == 0.0).astype(float)
    np.testing.assert_array_equal(r["lambda.B2"], lam_b2)
    share = np.where(lam_b2 == 1.0, 0.0, 1.25)
    np.testing.assert_allclose(r["torque.B2"], share, atol=1e-9)
    np.testing.assert_allclose(r["torque.B1"], 5.0 - share, atol=1e-9)
    np.testing.assert_array_equal(r["lambda.B1"], 0.0)
    np.testing.assert_allclose(r["omega.A"], 0.0, atol=1e-12)


def _friction_laws_hold(r: vsdyn.Result, devices: list[dict[str, Any]]) -> None:
    """(20)-(22) along a run: slipping friction never delivers power (it opposes its slip),
    a locked clutch or brake stays within C e(t) * static_factor (no mu table here), a
    locked one-way clutch only pushes."""
    t = r.time
    for d in devices:
        if d["kind"] not in ("clutch", "brake", "one_way_clutch"):
            continue
        lam, m = r[f"lambda.{d['id']}"], r[f"torque.{d['id']}"]
        assert np.all(r[f"power.{d['id']}"] >= -1e-9), d["id"]
        locked = lam == 0
        if d["kind"] == "one_way_clutch":  # it only pushes, and it is free one way only
            assert np.all(m[locked] <= 1e-9), d["id"]
            a, b = d["links"]
            slip = r[f"omega.{a}"] - r[f"omega.{b}"]
            assert np.all(slip[~locked] >= -1e-9), d["id"]
            continue
        if "capacity" not in d:  # MSL's form (mu over the slip, heat): the power only
            continue
        e = d.get("engagement", 1.0)
        x, v = zip(*e["table"], strict=True) if isinstance(e, dict) else ([0.0], [e])
        cap = d["capacity"] * np.maximum(np.interp(t, x, v), 0.0) * d.get("static_factor", 1.0)
        assert np.all(np.abs(m[locked]) <= cap[locked] * (1 + 1e-9) + 1e-9), d["id"]


def _same_at_every_tolerance(
    s: dict[str, Any], tols: tuple[float, ...] = (1e-9, 1e-12), atol: float = 1e-7
) -> list[vsdyn.Result]:
    """Runs of s at each tolerance: the friction laws hold along each, and each has the
    events of the tightest, at times within atol of its."""
    runs = [vsdyn.simulate(s, rtol=tol, atol=tol) for tol in tols]
    for r in runs:
        _friction_laws_hold(r, s["devices"])
    last = runs[-1]
    for r in runs[:-1]:
        assert [(e.device, e.event) for e in r.events] == [(e.device, e.event) for e in last.events]
        np.testing.assert_allclose(
            [e.time for e in r.events], [e.time for e in last.events], atol=atol, rtol=0
        )
    return runs


# two schemes found by a random search over small drivetrains (gears, clutches, brakes,
# freewheels, springs; moments constant, tabled or sine) whose runs broke (20)-(21)
RELEASED_TOGETHER = {
    "masses": [
        {"id": "J0", "inertia": 2.198, "omega0": 7.93},
        {"id": "J1", "inertia": 2.608, "omega0": 0.0},
        {"id": "J2", "inertia": 1.759, "omega0": 0.0},
        {"id": "J3", "inertia": 2.182, "omega0": -17.15},
        {"id": "J4", "inertia": 2.255, "omega0": 4.15},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "spring_damper",
            "links": ["J0", "J1"],
            "stiffness": 665.7,
            "damping": 4.42,
        },
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J0", "J2"],
            "capacity": 28.08,
            "engagement": {"table": [[0, 1], [0.077, 0], [1.645, 0.5]]},
            "static_factor": 1.2,
        },
        {"id": "D2", "kind": "one_way_clutch", "links": ["J1", "J3"]},
        {"id": "D3", "kind": "gear", "links": ["J2", "J4"], "ratio": 3.0},
        {"id": "D4", "kind": "gear", "links": ["J0", "J3"], "ratio": -2.0},
        {
            "id": "D5",
            "kind": "spring_damper",
            "links": ["J2", "J0"],
            "stiffness": 1211.5,
            "damping": 3.81,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 16.78,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 23.24,
            "engagement": {"table": [[0, 1], [0.874, 0], [1.956, 0.5]]},
            "static_factor": 1.3,
        },
    ],
    "loads": [{"id": "L0", "kind": "torque", "mass": "J2", "torque": -6.413}],
}
BLOCKED_WAY = {
    "masses": [
        {"id": "J0", "inertia": 2.947, "omega0": 0.0},
        {"id": "J1", "inertia": 2.284, "omega0": 0.0},
        {"id": "J2", "inertia": 1.961, "omega0": -15.66},
        {"id": "J3", "inertia": 0.87, "omega0": 0.0},
        {"id": "J4", "inertia": 2.66, "omega0": 18.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "spring_damper",
            "links": ["J0", "J1"],
            "stiffness": 471.6,
            "damping": 0.48,
        },
        {"id": "D1", "kind": "gear", "links": ["J1", "J2"], "ratio": 0.5},
        {"id": "D2", "kind": "one_way_clutch", "links": ["J0", "J3"]},
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J3", "J4"],
            "capacity": 7.87,
            "engagement": {"table": [[0, 0], [0.156, 0], [1.475, 0.5]]},
            "static_factor": 1.2,
        },
        {
            "id": "D4",
            "kind": "clutch",
            "links": ["J4", "J2"],
            "capacity": 12.79,
            "engagement": {"table": [[0, 1], [0.833, 1], [1.732, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "D5",
            "kind": "clutch",
            "links": ["J1", "J0"],
            "capacity": 9.66,
            "engagement": {"table": [[0, 0], [0.422, 1], [1.08, 1]]},
            "static_factor": 1.2,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 2.54,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 10.09,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 24.84,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "table": [[0.0, 18.103], [0.8712, 21.941], [1.4648, 8.645], [1.6536, -3.106]]
            },
        }
    ],
}
HELD_AT_ZERO_LOAD = {
    "masses": [
        {"id": "J0", "inertia": 2.446, "omega0": 9.38},
        {"id": "J1", "inertia": 2.808, "omega0": -5.43},
    ],
    "devices": [
        {"id": "D0", "kind": "gear", "links": ["J0", "J1"], "ratio": 0.5},
        {"id": "D1", "kind": "one_way_clutch", "links": ["J1", "J0"]},
        {
            "id": "D2",
            "kind": "spring_damper",
            "links": ["J0", "J1"],
            "stiffness": 1535.6,
            "damping": 1.43,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 14.88,
            "engagement": {"table": [[0, 0], [0.675, 0], [1.917, 1]]},
            "static_factor": 1.3,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 14.6,
            "engagement": {"table": [[0, 0], [1.031, 0], [1.464, 0.5]]},
            "static_factor": 1.3,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "table": [[0.0, 0.802], [0.8268, -25.087], [0.8709, 0.462], [0.9162, -7.205]]
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "table": [
                    [0.0, -8.926],
                    [0.2674, 20.932],
                    [0.9156, 24.019],
                    [1.2557999999999998, 17.85],
                ]
            },
        },
    ],
}
AT_THE_LIMIT = {
    "masses": [
        {"id": "J0", "inertia": 1.919, "omega0": 0.0},
        {"id": "J1", "inertia": 0.847, "omega0": 0.0},
        {"id": "J2", "inertia": 1.752, "omega0": 3.28},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "capacity": 2.14,
            "engagement": {"table": [[0, 0], [0.959, 1], [0.997, 0]]},
            "static_factor": 1.2,
        },
        {"id": "D1", "kind": "one_way_clutch", "links": ["J0", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J2", "J0"],
            "capacity": 30.9,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 24.93,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 2.39,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "sine": {"amplitude": 32.753, "frequency": 2.807, "phase": 0.833, "offset": -5.39}
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J1",
            "torque": {
                "sine": {"amplitude": 32.589, "frequency": 2.396, "phase": 6.03, "offset": 3.387}
            },
        },
    ],
}
ENGAGED_FROM_ZERO = {
    "masses": [
        {"id": "J0", "inertia": 1.605, "omega0": 7.66},
        {"id": "J1", "inertia": 1.111, "omega0": 12.62},
        {"id": "J2", "inertia": 1.689, "omega0": 0.0},
        {"id": "J3", "inertia": 2.282, "omega0": 0.0},
    ],
    "devices": [
        {"id": "D0", "kind": "gear", "links": ["J0", "J1"], "ratio": -0.5},
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J1", "J2"],
            "capacity": 33.06,
            "engagement": {"table": [[0, 0], [0.615, 1], [0.951, 0]]},
            "static_factor": 1.2,
        },
        {"id": "D2", "kind": "one_way_clutch", "links": ["J2", "J3"]},
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J2", "J1"],
            "capacity": 8.28,
            "engagement": {"table": [[0, 0], [0.169, 1], [1.269, 0.5]]},
            "static_factor": 1.0,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 6.51,
            "engagement": {"table": [[0, 1], [0.037, 1], [1.013, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 28.72,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 33.24,
            "engagement": {"table": [[0, 1], [0.405, 0], [0.776, 1]]},
            "static_factor": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J2",
            "torque": {
                "sine": {"amplitude": 32.133, "frequency": 0.706, "phase": 5.23, "offset": 0.583}
            },
        }
    ],
}

IMPULSE_AT_START = {
    "masses": [
        {"id": "J0", "inertia": 0.289, "omega0": 0.0},
        {"id": "J1", "inertia": 1.26, "omega0": -6.73},
        {"id": "J2", "inertia": 0.674, "omega0": -8.81},
        {"id": "J3", "inertia": 1.184, "omega0": 0.0},
        {"id": "J4", "inertia": 0.546, "omega0": 0.0},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J1", "J2"],
            "capacity": 8.63,
            "engagement": {"table": [[0, 1], [0.67, 0], [0.714, 1]]},
            "static_factor": 1.2,
        },
        {"id": "D2", "kind": "shaft", "links": ["J1", "J3"]},
        {"id": "D3", "kind": "one_way_clutch", "links": ["J2", "J4"]},
        {
            "id": "D4",
            "kind": "clutch",
            "links": ["J0", "J4"],
            "capacity": 2.59,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 8.6,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 38.2,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "table": [[0.0, -26.08], [1.1921, 19.561], [1.6133, -23.564], [1.896, 12.934]]
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J3",
            "torque": {
                "table": [[0.0, -0.392], [0.5031, 25.686], [0.775, -19.024], [0.8629, 18.154]]
            },
        },
    ],
}

HELD_BY_TWO_CLUTCHES = {
    "masses": [
        {"id": "J0", "inertia": 2.726, "omega0": 3.65},
        {"id": "J1", "inertia": 1.199, "omega0": -0.77},
        {"id": "J2", "inertia": 1.439, "omega0": -18.37},
        {"id": "J3", "inertia": 1.686, "omega0": 12.73},
        {"id": "J4", "inertia": 2.051, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "capacity": 15.19,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "D1", "kind": "gear", "links": ["J1", "J2"], "ratio": 3.0},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J0", "J3"],
            "capacity": 7.58,
            "engagement": {"table": [[0, 0], [0.731, 1], [1.354, 1]]},
            "static_factor": 1.2,
        },
        {
            "id": "D3",
            "kind": "spring_damper",
            "links": ["J3", "J4"],
            "stiffness": 872.2,
            "damping": 2.85,
        },
        {"id": "D4", "kind": "one_way_clutch", "links": ["J1", "J3"]},
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J1",
            "torque": {
                "table": [[0.0, 14.904], [0.6562, 20.513], [1.204, -24.27], [1.6964, 15.796]]
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "table": [
                    [0.0, -0.511],
                    [0.6887, -13.512],
                    [1.1442, -6.928],
                    [1.4412999999999998, 18.491],
                ]
            },
        },
        {
            "id": "L2",
            "kind": "torque",
            "mass": "J3",
            "torque": {
                "table": [[0.0, 20.517], [0.6751, 9.442], [1.1554, 29.675], [1.8353, 5.013]]
            },
        },
    ],
}

LOCKED_FROM_ZERO = {
    "masses": [
        {"id": "J0", "inertia": 0.678, "omega0": 0.0},
        {"id": "J1", "inertia": 0.666, "omega0": 0.0},
        {"id": "J2", "inertia": 2.841, "omega0": 0.0},
        {"id": "J3", "inertia": 0.756, "omega0": -5.14},
        {"id": "J4", "inertia": 2.814, "omega0": 0.0},
    ],
    "devices": [
        {"id": "D0", "kind": "gear", "links": ["J0", "J1"], "ratio": -2.0},
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J1", "J2"],
            "capacity": 26.01,
            "engagement": {"table": [[0, 1], [0.235, 1], [0.442, 0.5]]},
            "static_factor": 1.0,
        },
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 10.16,
            "engagement": {"table": [[0, 0], [0.496, 1], [0.936, 0.5]]},
            "static_factor": 1.0,
        },
        {"id": "D3", "kind": "gear", "links": ["J0", "J4"], "ratio": 3.0},
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 37.78,
            "engagement": {"table": [[0, 1], [0.108, 0], [0.145, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 33.24,
            "engagement": {"table": [[0, 1], [0.404, 0], [1.374, 1]]},
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 3.74,
            "engagement": {"table": [[0, 1], [0.402, 1], [0.452, 0.5]]},
            "static_factor": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J3",
            "torque": {
                "sine": {"amplitude": 4.366, "frequency": 1.997, "phase": 4.817, "offset": -8.279}
            },
        }
    ],
}


TURNED_BESIDE = {
    "masses": [
        {"id": "J0", "inertia": 0.651, "omega0": 16.85},
        {"id": "J1", "inertia": 1.351, "omega0": 13.92},
        {"id": "J2", "inertia": 1.14, "omega0": 14.68},
        {"id": "J3", "inertia": 2.786, "omega0": -19.97},
        {"id": "J4", "inertia": 1.268, "omega0": 0.0},
        {"id": "J5", "inertia": 2.121, "omega0": -5.5},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {"id": "D1", "kind": "one_way_clutch", "links": ["J0", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 35.71,
            "engagement": {"table": [[0, 1], [0.962, 1], [1.375, 0]]},
            "static_factor": 1.2,
        },
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J3", "J4"],
            "capacity": 31.29,
            "engagement": {"table": [[0, 1], [1.026, 1], [1.429, 0.5]]},
            "static_factor": 1.2,
        },
        {
            "id": "D4",
            "kind": "spring_damper",
            "links": ["J3", "J5"],
            "stiffness": 628.0,
            "damping": 1.73,
            "ratio": -2.0,
            "torque0": 18.02,
        },
        {
            "id": "D5",
            "kind": "clutch",
            "links": ["J3", "J5"],
            "capacity": 29.21,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 30.44,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 20.8,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 24.16,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W0", "kind": "damper", "links": ["J0"], "damping": 2.36},
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "sine": {"amplitude": 12.496, "frequency": 1.677, "phase": 5.536, "offset": -5.08}
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "table": [[0.0, 4.279], [0.186, -4.106], [0.6206, 12.308], [1.6212, -9.923]]
            },
        },
        {
            "id": "L2",
            "kind": "torque",
            "mass": "J1",
            "torque": {
                "sine": {"amplitude": 35.395, "frequency": 3.474, "phase": 1.813, "offset": -6.063}
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J1",
            "speed": [-24.4, 7.8, 12.0],
            "torque": [8.3, 0.9, 26.2],
        },
    ],
}


FREED_AT_REST = {
    "masses": [
        {"id": "J0", "inertia": 0.706, "omega0": 13.94},
        {"id": "J1", "inertia": 2.411, "omega0": -19.25},
        {"id": "J2", "inertia": 2.212, "omega0": 0.0},
        {"id": "J3", "inertia": 2.014, "omega0": 0.0},
        {"id": "J4", "inertia": 1.973, "omega0": 0.0},
        {"id": "J5", "inertia": 0.893, "omega0": 19.2},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "capacity": 11.19,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "D1", "kind": "gear", "links": ["J0", "J2"], "ratio": 3.0},
        {"id": "D2", "kind": "one_way_clutch", "links": ["J2", "J3"]},
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J0", "J4"],
            "capacity": 1.56,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "D4", "kind": "one_way_clutch", "links": ["J4", "J5"]},
        {"id": "D5", "kind": "one_way_clutch", "links": ["J3", "J0"]},
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 25.84,
            "engagement": {"table": [[0, 1], [0.996, 1], [1.23, 0.5]]},
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 20.86,
            "engagement": {"table": [[0, 1], [0.657, 0], [1.735, 0]]},
            "static_factor": 1.0,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 11.25,
            "engagement": {"table": [[0, 1], [0.524, 0], [1.662, 0.5]]},
            "static_factor": 1.3,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J2",
            "torque": {
                "sine": {"amplitude": 35.142, "frequency": 2.865, "phase": 2.919, "offset": 9.958}
            },
        }
    ],
}


THROUGH_ZERO_AT_REST = {
    "masses": [
        {"id": "J0", "inertia": 0.665, "omega0": -13.78},
        {"id": "J1", "inertia": 2.758, "omega0": -5.37},
        {"id": "J2", "inertia": 0.484, "omega0": 0.0},
        {"id": "J3", "inertia": 2.939, "omega0": 0.0},
        {"id": "J4", "inertia": 1.766, "omega0": -18.21},
        {"id": "J5", "inertia": 1.284, "omega0": 10.48},
    ],
    "devices": [
        {"id": "D0", "kind": "differential", "links": ["J0", "J1", "J3"], "ratio": -2.0},
        {"id": "D1", "kind": "one_way_clutch", "links": ["J0", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 9.72,
            "engagement": {"table": [[0, 1], [0.492, 0], [0.542, 0]]},
            "static_factor": 1.0,
        },
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J2", "J4"],
            "capacity": 3.98,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {"id": "D4", "kind": "one_way_clutch", "links": ["J3", "J5"]},
        {
            "id": "D5",
            "kind": "spring_damper",
            "links": ["J5", "J2"],
            "stiffness": 1390.9,
            "damping": 0.79,
            "ratio": 3.0,
        },
        {
            "id": "D6",
            "kind": "clutch",
            "links": ["J2", "J3"],
            "capacity": 22.02,
            "engagement": {"table": [[0, 1], [0.629, 0], [0.728, 0.5]]},
            "static_factor": 1.0,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 19.62,
            "engagement": {"table": [[0, 1], [1.389, 0], [1.761, 1]]},
            "static_factor": 1.3,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 11.19,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 31.93,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 31.96,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 0.94},
    ],
    "loads": [
        {"id": "L0", "kind": "torque", "mass": "J3", "torque": 17.845},
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J3",
            "speed": [-18.6, -17.9, -12.2],
            "torque": [-26.8, -20.7, 16.9],
        },
    ],
}


SHARE_TURNS_AT_A_KNOT = {
    "masses": [
        {"id": "J0", "inertia": 0.293, "omega0": 0.0},
        {"id": "J1", "inertia": 1.632, "omega0": 0.0},
        {"id": "J2", "inertia": 2.295, "omega0": 0.0},
        {"id": "J3", "inertia": 1.88, "omega0": 0.0},
        {"id": "J4", "inertia": 1.782, "omega0": 0.0},
        {"id": "J5", "inertia": 2.087, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "capacity": 37.58,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J0", "J2"],
            "capacity": 19.57,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {"id": "D2", "kind": "gear", "links": ["J0", "J3"], "ratio": 3.0},
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J3", "J4"],
            "capacity": 16.73,
            "engagement": {"table": [[0, 0], [0.083, 0], [1.13, 1]]},
            "static_factor": 1.0,
        },
        {"id": "D4", "kind": "gear", "links": ["J3", "J5"], "ratio": 3.0},
        {"id": "D5", "kind": "one_way_clutch", "links": ["J1", "J3"]},
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 20.33,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 4.89,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 10.85,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W3", "kind": "damper", "links": ["J3"], "damping": 1.06},
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "table": [
                    [0.0, 3.979],
                    [0.7345, -22.989],
                    [1.0269, 27.267],
                    [1.0419999999999998, -28.928],
                ]
            },
        }
    ],
}


STOPPED_BY_A_FREEWHEEL = {
    "masses": [
        {"id": "J0", "inertia": 2.255, "omega0": -0.22},
        {"id": "J1", "inertia": 2.192, "omega0": 0.0},
        {"id": "J2", "inertia": 1.012, "omega0": -1.16},
        {"id": "J3", "inertia": 1.405, "omega0": 19.72},
        {"id": "J4", "inertia": 0.325, "omega0": 0.0},
        {"id": "J5", "inertia": 2.323, "omega0": 10.9},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {"id": "D1", "kind": "gear", "links": ["J0", "J2"], "ratio": 2.0},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J0", "J3"],
            "capacity": 3.64,
            "engagement": {"table": [[0, 1], [0.304, 1], [1.044, 0]]},
            "static_factor": 1.0,
        },
        {"id": "D3", "kind": "one_way_clutch", "links": ["J2", "J4"]},
        {"id": "D4", "kind": "one_way_clutch", "links": ["J0", "J5"]},
        {"id": "D5", "kind": "differential", "links": ["J4", "J0", "J2"], "ratio": 0.4},
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 26.19,
            "engagement": {"table": [[0, 1], [0.548, 0], [0.609, 1]]},
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 15.65,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 25.56,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W3", "kind": "damper", "links": ["J3"], "damping": 1.14},
    ],
    "loads": [
        {"id": "L0", "kind": "torque", "mass": "J1", "torque": -10.722},
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "table": [[0.0, -26.126], [0.508, -8.659], [0.5668, -16.836], [1.9788, 29.856]]
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J4",
            "speed": [-7.8, 11.9, 27.0],
            "torque": [-5.6, -8.1, 6.8],
        },
    ],
}


BLOCKED_FROM_ZERO = {
    "masses": [
        {"id": "J0", "inertia": 0.329, "omega0": 0.0},
        {"id": "J1", "inertia": 2.145, "omega0": -11.01},
        {"id": "J2", "inertia": 2.623, "omega0": 8.31},
        {"id": "J3", "inertia": 0.629, "omega0": 0.0},
        {"id": "J4", "inertia": 0.97, "omega0": 17.64},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {"id": "D1", "kind": "one_way_clutch", "links": ["J1", "J2"]},
        {"id": "D2", "kind": "differential", "links": ["J1", "J0", "J3"], "ratio": -2.0},
        {
            "id": "D3",
            "kind": "spring_damper",
            "links": ["J0", "J4"],
            "stiffness": 391.3,
            "damping": 0.49,
            "torque0": 4.74,
        },
        {
            "id": "D4",
            "kind": "clutch",
            "links": ["J0", "J2"],
            "capacity": 36.86,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 30.45,
            "engagement": {"table": [[0, 1], [0.276, 1], [1.785, 1]]},
            "static_factor": 1.3,
        },
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 1.93},
    ],
    "loads": [{"id": "L0", "kind": "torque", "mass": "J0", "torque": -17.328}],
}


LOSSY_LOOP = {
    "masses": [
        {"id": "J0", "inertia": 0.552, "omega0": 12.49},
        {"id": "J1", "inertia": 2.691, "omega0": 0.0},
        {"id": "J2", "inertia": 2.634, "omega0": 0.0},
        {"id": "J3", "inertia": 2.743, "omega0": 0.0},
        {"id": "J4", "inertia": 1.313, "omega0": -5.22},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "elasto_backlash",
            "links": ["J0", "J1"],
            "c": 2731.7,
            "d": 9.41,
            "b": 0.309,
        },
        {
            "id": "D1",
            "kind": "lossy_gear",
            "links": ["J0", "J2"],
            "ratio": 0.5,
            "eta_mf1": 0.566,
            "eta_mf2": 0.698,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J0", "J3"],
            "capacity": 8.43,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "D3", "kind": "one_way_clutch", "links": ["J1", "J4"]},
        {
            "id": "D4",
            "kind": "lossy_gear",
            "links": ["J3", "J2"],
            "ratio": 3.0,
            "eta_mf1": 0.668,
            "eta_mf2": 0.623,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "D5",
            "kind": "spring_damper",
            "links": ["J0", "J2"],
            "stiffness": 940.2,
            "damping": 0.39,
            "ratio": 3.0,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 28.3,
            "engagement": {"table": [[0, 1], [0.188, 1], [1.801, 0.5]]},
            "static_factor": 1.3,
        },
        {"id": "W2", "kind": "damper", "links": ["J2"], "damping": 1.61},
    ],
    "loads": [
        {"id": "L0", "kind": "torque", "mass": "J4", "torque": 0.29},
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "sine": {"amplitude": 31.414, "frequency": 2.926, "phase": 1.098, "offset": 5.07}
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J2",
            "speed": [-24.3, -7.4, 3.1],
            "torque": [-3.0, -6.6, -4.6],
        },
    ],
}


HELD_LOSSY_GEAR = {
    "masses": [
        {"id": "J0", "inertia": 1.204, "omega0": -3.66},
        {"id": "J1", "inertia": 2.387, "omega0": 0.0},
        {"id": "J2", "inertia": 2.31, "omega0": 12.86},
        {"id": "J3", "inertia": 0.439, "omega0": 0.0},
        {"id": "J4", "inertia": 1.02, "omega0": -1.9},
        {"id": "J5", "inertia": 0.615, "omega0": 0.0},
    ],
    "devices": [
        {"id": "D0", "kind": "shaft", "links": ["J0", "J1"]},
        {"id": "D1", "kind": "differential", "links": ["J1", "J0", "J2"], "ratio": -2.0},
        {"id": "D2", "kind": "differential", "links": ["J1", "J3", "J2"], "ratio": 0.4},
        {
            "id": "D3",
            "kind": "spring_damper",
            "links": ["J3", "J4"],
            "stiffness": 1808.6,
            "damping": 4.52,
            "torque0": -14.89,
        },
        {
            "id": "D4",
            "kind": "lossy_gear",
            "links": ["J0", "J5"],
            "ratio": 2.0,
            "eta_mf1": 0.823,
            "eta_mf2": 0.556,
            "tau_bf1": 0.606,
            "tau_bf2": 0.606,
        },
        {
            "id": "D5",
            "kind": "clutch",
            "links": ["J0", "J5"],
            "capacity": 36.22,
            "engagement": {"table": [[0, 0], [0.629, 0], [0.907, 0.5]]},
            "static_factor": 1.0,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 39.62,
            "engagement": {"table": [[0, 1], [0.726, 0], [0.99, 0]]},
            "static_factor": 1.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 39.57,
            "engagement": {"table": [[0, 1], [0.95, 0], [1.353, 0.5]]},
            "static_factor": 1.3,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 28.76,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W0", "kind": "damper", "links": ["J0"], "damping": 2.64},
        {
            "id": "F2",
            "kind": "bearing_friction",
            "links": ["J2"],
            "tau_pos": [[0.0, 0.88], [10.0, 4.96]],
            "peak": 1.2,
        },
        {
            "id": "F3",
            "kind": "bearing_friction",
            "links": ["J3"],
            "tau_pos": [[0.0, 0.32], [10.0, 1.41]],
            "peak": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J5",
            "torque": {
                "table": [
                    [0.0, 18.114],
                    [0.223, 1.399],
                    [0.4005, -0.384],
                    [1.8142999999999998, -16.022],
                ]
            },
        }
    ],
}


TWO_IMPACTS_IN_A_ROW = {
    "masses": [
        {"id": "J0", "inertia": 2.164, "omega0": 13.88},
        {"id": "J1", "inertia": 1.603, "omega0": -8.89},
        {"id": "J2", "inertia": 0.716, "omega0": 5.09},
        {"id": "J3", "inertia": 0.906, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "capacity": 11.57,
            "engagement": {"table": [[0, 1], [1.132, 1], [1.832, 1]]},
            "static_factor": 1.2,
        },
        {"id": "D1", "kind": "one_way_clutch", "links": ["J1", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 17.87,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {"id": "D3", "kind": "one_way_clutch", "links": ["J2", "J3"]},
        {"id": "D4", "kind": "one_way_clutch", "links": ["J0", "J2"]},
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 11.73,
            "engagement": {"table": [[0, 1], [0.827, 1], [1.24, 0.5]]},
            "static_factor": 1.3,
        },
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 1.3},
    ],
    "loads": [
        {"id": "L0", "kind": "torque", "mass": "J3", "torque": 26.043},
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J2",
            "torque": {
                "table": [
                    [0.0, 6.293],
                    [1.3626999999999998, -9.117],
                    [1.4742, 29.147],
                    [1.7511999999999999, 15.53],
                ]
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J3",
            "speed": [-21.3, -1.8, 26.3],
            "torque": [10.5, 6.2, -21.7],
        },
    ],
}


# found by the random search (seed 207, case 132): five masses come to rest at once with six
# friction devices on them
SIX_AT_REST = {
    "masses": [
        {"id": "J0", "inertia": 1.606, "omega0": 0.0},
        {"id": "J1", "inertia": 2.777, "omega0": -1.1},
        {"id": "J2", "inertia": 1.302, "omega0": -14.85},
        {"id": "J3", "inertia": 2.977, "omega0": 19.56},
        {"id": "J4", "inertia": 0.389, "omega0": 2.22},
        {"id": "J5", "inertia": 1.863, "omega0": 14.22},
    ],
    "devices": [
        {"id": "D0", "kind": "gear", "links": ["J0", "J1"], "ratio": 0.5},
        {"id": "D1", "kind": "one_way_clutch", "links": ["J1", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J0", "J3"],
            "capacity": 18.52,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {
            "id": "D3",
            "kind": "clutch",
            "links": ["J2", "J4"],
            "capacity": 39.3,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "D4",
            "kind": "spring_damper",
            "links": ["J1", "J5"],
            "stiffness": 1763.5,
            "damping": 4.11,
        },
        {"id": "D5", "kind": "shaft", "links": ["J1", "J4"]},
        {
            "id": "D6",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 32.19,
            "engagement": {"table": [[0, 0], [0.555, 1], [1.258, 0.5]]},
            "static_factor": 1.0,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 4.63,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 38.73,
            "engagement": {"table": [[0, 0], [0.327, 1], [0.874, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 32.39,
            "engagement": {"table": [[0, 1], [1.0, 1], [1.472, 0]]},
            "static_factor": 1.0,
        },
        {"id": "W0", "kind": "damper", "links": ["J0"], "damping": 1.13},
        {
            "id": "F0",
            "kind": "bearing_friction",
            "links": ["J0"],
            "tau_pos": [[0.0, 1.57], [10.0, 0.25]],
            "peak": 1.0,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "sine": {"amplitude": 8.758, "frequency": 2.557, "phase": 5.641, "offset": 3.608}
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J3",
            "torque": {"step": {"time": 0.973, "before": -24.42, "after": -2.14}},
        },
    ],
}


# found by the random search (seed 207, case 173): a lossy gear in a loop with a differential,
# stuck with a bearing friction beside it
LOSSY_SIDE_HOLDS = {
    "masses": [
        {"id": "J0", "inertia": 2.457, "omega0": 0.0},
        {"id": "J1", "inertia": 0.94, "omega0": -17.11},
        {"id": "J2", "inertia": 1.561, "omega0": 9.82},
        {"id": "J3", "inertia": 1.781, "omega0": 9.51},
        {"id": "J4", "inertia": 2.564, "omega0": 7.58},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "spring_damper",
            "links": ["J0", "J1"],
            "stiffness": 1063.0,
            "damping": 0.78,
        },
        {"id": "D1", "kind": "gear", "links": ["J0", "J2"], "ratio": 0.5},
        {
            "id": "D2",
            "kind": "spring_damper",
            "links": ["J0", "J3"],
            "stiffness": 972.8,
            "damping": 4.71,
        },
        {
            "id": "D3",
            "kind": "lossy_gear",
            "links": ["J1", "J4"],
            "ratio": 2.0,
            "eta_mf1": 0.568,
            "eta_mf2": 0.745,
            "tau_bf1": 0.029,
            "tau_bf2": 0.029,
        },
        {"id": "D4", "kind": "differential", "links": ["J2", "J1", "J4"], "ratio": -1.5},
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 0.1},
        {"id": "W2", "kind": "damper", "links": ["J2"], "damping": 1.72},
        {
            "id": "F2",
            "kind": "bearing_friction",
            "links": ["J2"],
            "tau_pos": [[0.0, 1.11], [10.0, 3.14]],
            "peak": 1.2,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J1",
            "torque": {"step": {"time": 0.594, "before": -27.24, "after": 28.71}},
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J4",
            "torque": {
                "sine": {"amplitude": 2.582, "frequency": 2.454, "phase": 2.244, "offset": -1.444}
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J0",
            "speed": [-21.8, -5.0, 2.2],
            "torque": [-14.3, -14.8, -15.8],
        },
    ],
}


# found by the random search (seed 213, case 88): three elasto-backlashes and a lossy gear
BACKLASH_AT_A_RELEASE = {
    "masses": [
        {"id": "J0", "inertia": 1.82, "omega0": 12.05},
        {"id": "J1", "inertia": 1.204, "omega0": 15.34},
        {"id": "J2", "inertia": 0.363, "omega0": 13.72},
        {"id": "J3", "inertia": 1.007, "omega0": 17.4},
        {"id": "J4", "inertia": 1.395, "omega0": -19.0},
    ],
    "devices": [
        {"id": "D0", "kind": "shaft", "links": ["J0", "J1"]},
        {
            "id": "D1",
            "kind": "elasto_backlash",
            "links": ["J1", "J2"],
            "c": 1204.8,
            "d": 6.6,
            "b": 0.314,
        },
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J2", "J3"],
            "capacity": 34.69,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "D3",
            "kind": "elasto_backlash",
            "links": ["J1", "J4"],
            "c": 639.9,
            "d": 2.09,
            "b": 0.118,
        },
        {
            "id": "D4",
            "kind": "lossy_gear",
            "links": ["J2", "J0"],
            "ratio": 2.0,
            "eta_mf1": 0.737,
            "eta_mf2": 0.754,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "D5",
            "kind": "elasto_backlash",
            "links": ["J0", "J2"],
            "c": 3951.9,
            "d": 2.28,
            "b": 0.253,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 36.78,
            "engagement": {"table": [[0, 0], [0.691, 1], [0.927, 1]]},
            "static_factor": 1.3,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 16.75,
            "engagement": {"table": [[0, 0], [1.205, 1], [1.885, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 17.33,
            "engagement": {"table": [[0, 0], [0.894, 0], [0.927, 0]]},
            "static_factor": 1.0,
        },
        {"id": "W3", "kind": "damper", "links": ["J3"], "damping": 2.04},
    ],
    "loads": [{"id": "L0", "kind": "torque", "mass": "J3", "torque": 5.139}],
}


# found by the random search (seed 212, case 59): two freewheels and a clutch on J1
IMPACT_TURNS_A_CLUTCH = {
    "masses": [
        {"id": "J0", "inertia": 1.143, "omega0": -2.73},
        {"id": "J1", "inertia": 0.416, "omega0": -8.87},
        {"id": "J2", "inertia": 0.786, "omega0": 0.0},
        {"id": "J3", "inertia": 0.894, "omega0": 4.21},
        {"id": "J4", "inertia": 0.517, "omega0": -11.2},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {
            "id": "D1",
            "kind": "clutch",
            "links": ["J1", "J2"],
            "capacity": 33.79,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "D2", "kind": "one_way_clutch", "links": ["J1", "J3"]},
        {
            "id": "D3",
            "kind": "elasto_backlash",
            "links": ["J3", "J4"],
            "c": 3384.1,
            "d": 2.63,
            "b": 0.278,
        },
        {
            "id": "D4",
            "kind": "spring_damper",
            "links": ["J4", "J0"],
            "stiffness": 321.6,
            "damping": 0.32,
            "torque0": 8.74,
        },
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 39.75,
            "engagement": {"table": [[0, 1], [0.103, 1], [0.251, 0.5]]},
            "static_factor": 1.0,
        },
        {"id": "W3", "kind": "damper", "links": ["J3"], "damping": 0.24},
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J1",
            "torque": {
                "sine": {"amplitude": 28.072, "frequency": 2.448, "phase": 4.608, "offset": 2.549}
            },
        }
    ],
}


# found by the random search (seed 223, case 78): six brakes and clutches, a freewheel and two
# lossy gears on six masses
SEVEN_WITH_LOSSY_GEARS = {
    "masses": [
        {"id": "J0", "inertia": 1.311, "omega0": 10.7},
        {"id": "J1", "inertia": 1.36, "omega0": 0.0},
        {"id": "J2", "inertia": 2.364, "omega0": 5.44},
        {"id": "J3", "inertia": 2.559, "omega0": 0.0},
        {"id": "J4", "inertia": 0.667, "omega0": 0.0},
        {"id": "J5", "inertia": 2.601, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "elasto_backlash",
            "links": ["J0", "J1"],
            "c": 4700.2,
            "d": 1.69,
            "b": 0.098,
        },
        {"id": "D1", "kind": "one_way_clutch", "links": ["J1", "J2"]},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J2", "J3"],
            "capacity": 21.87,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {
            "id": "D3",
            "kind": "lossy_gear",
            "links": ["J2", "J4"],
            "ratio": 3.0,
            "eta_mf1": 0.961,
            "eta_mf2": 0.556,
            "tau_bf1": 1.812,
            "tau_bf2": 1.812,
        },
        {
            "id": "D4",
            "kind": "elasto_backlash",
            "links": ["J3", "J5"],
            "c": 678.5,
            "d": 2.55,
            "b": 0.085,
        },
        {
            "id": "D5",
            "kind": "lossy_gear",
            "links": ["J1", "J2"],
            "ratio": 3.0,
            "eta_mf1": 0.593,
            "eta_mf2": 0.911,
            "tau_bf1": 1.577,
            "tau_bf2": 1.577,
        },
        {
            "id": "B1",
            "kind": "brake",
            "links": ["J1"],
            "capacity": 18.87,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 30.61,
            "engagement": {"table": [[0, 0], [0.607, 1], [1.441, 1]]},
            "static_factor": 1.0,
        },
        {
            "id": "B3",
            "kind": "brake",
            "links": ["J3"],
            "capacity": 17.37,
            "engagement": {"table": [[0, 1], [0.86, 0], [1.052, 0.5]]},
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 23.52,
            "engagement": {"table": [[0, 0], [0.779, 0], [0.949, 0]]},
            "static_factor": 1.3,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 34.18,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "F0",
            "kind": "bearing_friction",
            "links": ["J0"],
            "tau_pos": [[0.0, 0.21], [10.0, 3.89]],
            "peak": 1.2,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J3",
            "torque": {
                "table": [
                    [0.0, 16.137],
                    [0.2713, -10.789],
                    [1.2788, 6.704],
                    [1.8785999999999998, -14.451],
                ]
            },
        },
        {"id": "L1", "kind": "torque", "mass": "J2", "torque": -17.355},
        {
            "id": "L2",
            "kind": "torque",
            "mass": "J5",
            "torque": {
                "sine": {"amplitude": 18.22, "frequency": 2.412, "phase": 3.164, "offset": 8.975}
            },
        },
        {
            "id": "SC",
            "kind": "speed_curve",
            "mass": "J4",
            "speed": [-23.6, 23.0, 28.2],
            "torque": [-23.6, -7.7, -5.6],
        },
    ],
}


# found by a random search with MSL-form clutches, clutch heat and converters (seed 307,
# case 19)
SLIP_TURNS_BACK = {
    "masses": [
        {"id": "J0", "inertia": 1.888, "omega0": -18.68},
        {"id": "J1", "inertia": 1.114, "omega0": 7.67},
        {"id": "J2", "inertia": 1.998, "omega0": 0.0},
        {"id": "J3", "inertia": 2.741, "omega0": -6.84},
        {"id": "J4", "inertia": 0.264, "omega0": 0.0},
        {"id": "J5", "inertia": 2.689, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "clutch",
            "links": ["J0", "J1"],
            "fn_max": 99.6,
            "cgeo": 0.145,
            "mu_pos": [[0.0, 0.415], [4.99, 0.362], [26.28, 0.468]],
            "peak": 1.3,
            "f_normalized": 1.0,
            "heat_capacity": 218.3,
            "thermal_conductance": 3.51,
            "temperature0": 293.15,
            "mu_temperature": [[293.15, 1.0], [303.16, 0.783]],
        },
        {"id": "D1", "kind": "gear", "links": ["J1", "J2"], "ratio": -0.5},
        {"id": "D2", "kind": "one_way_clutch", "links": ["J1", "J3"]},
        {
            "id": "D3",
            "kind": "lossy_gear",
            "links": ["J3", "J4"],
            "ratio": -2.0,
            "eta_mf1": 0.578,
            "eta_mf2": 0.513,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "D4",
            "kind": "clutch",
            "links": ["J2", "J5"],
            "fn_max": 207.1,
            "cgeo": 0.181,
            "mu_pos": [[0.0, 0.193], [4.7, 0.357], [11.22, 0.339]],
            "peak": 1.3,
            "f_normalized": 1.0,
            "heat_capacity": 93.8,
            "thermal_conductance": 3.26,
            "temperature0": 293.15,
            "mu_temperature": [[293.15, 1.0], [311.73, 0.743]],
        },
        {
            "id": "D5",
            "kind": "spring_damper",
            "links": ["J5", "J0"],
            "stiffness": 1745.4,
            "damping": 2.94,
            "torque0": -19.44,
        },
        {
            "id": "D6",
            "kind": "clutch",
            "links": ["J4", "J5"],
            "capacity": 12.37,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 25.58,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "F5",
            "kind": "bearing_friction",
            "links": ["J5"],
            "tau_pos": [[0.0, 2.98], [10.0, 0.74]],
            "peak": 1.2,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J2",
            "torque": {
                "sine": {"amplitude": 31.892, "frequency": 2.17, "phase": 1.442, "offset": 4.324}
            },
        },
        {"id": "L1", "kind": "torque", "mass": "J5", "torque": -12.893},
    ],
}


# found by the random search (seed 225, case 20): a brake whose engagement rises from zero at
# the start, beside a lossy gear and a freewheel
BRAKE_OPEN_AT_START = {
    "masses": [
        {"id": "J0", "inertia": 2.092, "omega0": 2.75},
        {"id": "J1", "inertia": 1.708, "omega0": 0.0},
        {"id": "J2", "inertia": 1.771, "omega0": -11.3},
    ],
    "devices": [
        {"id": "D0", "kind": "one_way_clutch", "links": ["J0", "J1"]},
        {
            "id": "D1",
            "kind": "lossy_gear",
            "links": ["J0", "J2"],
            "ratio": 0.5,
            "eta_mf1": 0.559,
            "eta_mf2": 0.676,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 29.16,
            "engagement": {"table": [[0, 0], [0.445, 1], [0.591, 0]]},
            "static_factor": 1.3,
        },
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 1.31},
        {
            "id": "F1",
            "kind": "bearing_friction",
            "links": ["J1"],
            "tau_pos": [[0.0, 1.26], [10.0, 1.16]],
            "peak": 1.2,
        },
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "sine": {"amplitude": 15.179, "frequency": 2.787, "phase": 3.434, "offset": -1.158}
            },
        },
        {"id": "L1", "kind": "torque", "mass": "J1", "torque": 20.964},
        {"id": "L2", "kind": "torque", "mass": "J2", "torque": 4.93},
    ],
}


# found by the random search (seed 225, case 37): a backlash beside a stuck lossy gear
FREE_FLIGHT_PAST_AN_EDGE = {
    "masses": [
        {"id": "J0", "inertia": 1.993, "omega0": 5.32},
        {"id": "J1", "inertia": 0.665, "omega0": -4.92},
        {"id": "J2", "inertia": 2.015, "omega0": 0.0},
    ],
    "devices": [
        {
            "id": "D0",
            "kind": "elasto_backlash",
            "links": ["J0", "J1"],
            "c": 3492.6,
            "d": 3.37,
            "b": 0.289,
        },
        {
            "id": "D1",
            "kind": "lossy_gear",
            "links": ["J0", "J2"],
            "ratio": 0.5,
            "eta_mf1": 0.787,
            "eta_mf2": 0.522,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 22.47,
            "engagement": 1.0,
            "static_factor": 1.0,
        },
        {"id": "W0", "kind": "damper", "links": ["J0"], "damping": 2.59},
    ],
    "loads": [{"id": "L0", "kind": "torque", "mass": "J1", "torque": 16.298}],
}


# found by a random search with MSL-form clutches, heat and converters (seed 314, case 90):
# three brakes and a bearing friction on a rigid set through a lossy gear
HELD_WOULD_FIT = {
    "masses": [
        {"id": "J0", "inertia": 1.271, "omega0": -2.27},
        {"id": "J1", "inertia": 1.892, "omega0": 0.0},
        {"id": "J2", "inertia": 0.567, "omega0": -14.89},
        {"id": "J3", "inertia": 1.464, "omega0": -19.33},
        {"id": "J4", "inertia": 2.924, "omega0": 0.0},
        {"id": "J5", "inertia": 1.073, "omega0": 16.31},
    ],
    "devices": [
        {"id": "D0", "kind": "shaft", "links": ["J0", "J1"]},
        {"id": "D1", "kind": "shaft", "links": ["J1", "J2"]},
        {
            "id": "D2",
            "kind": "lossy_gear",
            "links": ["J2", "J3"],
            "ratio": 0.5,
            "eta_mf1": 0.516,
            "eta_mf2": 0.821,
            "tau_bf1": 0.0,
            "tau_bf2": 0.0,
        },
        {
            "id": "D3",
            "kind": "spring_damper",
            "links": ["J2", "J4"],
            "stiffness": 1458.7,
            "damping": 0.39,
        },
        {"id": "D4", "kind": "gear", "links": ["J3", "J5"], "ratio": -2.0},
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 1.34,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {
            "id": "B2",
            "kind": "brake",
            "links": ["J2"],
            "capacity": 34.58,
            "engagement": {"table": [[0, 0], [0.508, 0], [0.804, 0.5]]},
            "static_factor": 1.3,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 27.12,
            "engagement": 1.0,
            "static_factor": 1.3,
        },
        {"id": "W1", "kind": "damper", "links": ["J1"], "damping": 1.27},
        {
            "id": "F1",
            "kind": "bearing_friction",
            "links": ["J1"],
            "tau_pos": [[0.0, 1.12], [10.0, 0.7]],
            "peak": 1.0,
        },
    ],
    "loads": [
        {"id": "L0", "kind": "torque", "mass": "J4", "torque": 22.321},
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J3",
            "torque": {
                "table": [[0.0, 25.386], [0.1857, 13.116], [0.3714, -12.433], [0.5614, -18.762]]
            },
        },
        {"id": "L2", "kind": "torque", "mass": "J3", "torque": 19.769},
    ],
}

RELEASED_IN_ORDER = {
    "masses": [
        {"id": "J5", "inertia": 2.771, "omega0": 0.0},
        {"id": "J2", "inertia": 2.739, "omega0": 5.12},
        {"id": "J0", "inertia": 2.67, "omega0": 0.0},
        {"id": "J3", "inertia": 2.864, "omega0": 19.24},
        {"id": "J4", "inertia": 2.318, "omega0": 0.0},
        {"id": "J1", "inertia": 2.923, "omega0": 0.0},
    ],
    "devices": [
        {"id": "W2", "kind": "damper", "links": ["J2"], "damping": 2.3},
        {
            "id": "D6",
            "kind": "clutch",
            "links": ["J3", "J5"],
            "capacity": 5.7,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {
            "id": "D3",
            "kind": "spring_damper",
            "links": ["J0", "J4"],
            "stiffness": 1901.7,
            "damping": 1.73,
            "ratio": 0.5,
        },
        {"id": "W4", "kind": "damper", "links": ["J4"], "damping": 0.07},
        {"id": "D0", "kind": "gear", "links": ["J0", "J1"], "ratio": 3.0},
        {
            "id": "D2",
            "kind": "clutch",
            "links": ["J1", "J3"],
            "capacity": 26.94,
            "engagement": 1.0,
            "static_factor": 1.2,
        },
        {
            "id": "B5",
            "kind": "brake",
            "links": ["J5"],
            "capacity": 13.81,
            "engagement": {"table": [[0, 0], [0.212, 0], [0.711, 0.5]]},
            "static_factor": 1.3,
        },
        {"id": "D4", "kind": "one_way_clutch", "links": ["J4", "J5"]},
        {"id": "D1", "kind": "gear", "links": ["J1", "J2"], "ratio": 2.0},
        {
            "id": "B0",
            "kind": "brake",
            "links": ["J0"],
            "capacity": 20.88,
            "engagement": {"table": [[0, 1], [0.85, 1], [1.169, 0.5]]},
            "static_factor": 1.3,
        },
        {
            "id": "B4",
            "kind": "brake",
            "links": ["J4"],
            "capacity": 38.53,
            "engagement": {"table": [[0, 0], [0.231, 1], [0.874, 0.5]]},
            "static_factor": 1.3,
        },
        {"id": "D5", "kind": "gear", "links": ["J3", "J4"], "ratio": -2.0},
    ],
    "loads": [
        {
            "id": "L0",
            "kind": "torque",
            "mass": "J1",
            "torque": {
                "sine": {"amplitude": 34.363, "frequency": 3.976, "phase": 0.787, "offset": 3.36}
            },
        },
        {
            "id": "L1",
            "kind": "torque",
            "mass": "J0",
            "torque": {
                "table": [
                    [0.0, -3.744],
                    [0.1588, 3.516],
                    [1.004, -3.741],
                    [1.8783999999999998, -13.746],
                ]
            },
        },
    ],
}


def test_devices_released_together_slip_the_way_their_slips_start() -> None:
    # at 1.5908 s D1 slips, D2 locks and B0 and B4 reach their limits; B4 was released in
    # the direction of its moment before, but with B0 released too its slip starts the
    # other way, and its friction drove J4 for 14 ms (-0.066 W). Neither way is
    # consistent (its kinetic friction can hold it): it stays locked
    s = scheme(**RELEASED_TOGETHER, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    r = vsdyn.simulate(s)
    _friction_laws_hold(r, s["devices"])


def test_a_device_left_at_its_limit_by_a_release_goes_too_if_its_margin_falls() -> None:
    # J0 and J2, locked together by D2, come to rest on brakes B0 (24.93 N·m) and B2
    # (2.39) at 1.1077 s under a sine that peaks 0.04 N·m above both: the pair saturates
    # in both at once. B2 went, B0 stayed locked at exactly its limit, and the stepper's
    # first sample in the next step came after the peak: B0 carried 24.97 for 9 ms
    s = scheme(**AT_THE_LIMIT, t_end=1.5, output_interval=0.002)  # type: ignore[arg-type]
    r = vsdyn.simulate(s)
    _friction_laws_hold(r, s["devices"])


def test_a_freewheel_never_runs_its_blocked_way_when_a_clutch_beside_it_reverses() -> None:
    # at 0.1166 s the slip of clutch D5 passes zero while freewheel D2 carries 47 N·m;
    # locking D5 overloads the pair, and releasing one device at a time set D2 free with
    # D5 slipping on: then D2 ran its blocked way (its slip fell to -2 rad/s) until the
    # step's end locked it with a jump, at 0.149, 0.130 or 0.127 s by the tolerance (rtol
    # 1e-9, 1e-12, 1e-13). The states that hold (searched over the devices at zero slip):
    # D2 stays locked and D5 slips the other way
    s = scheme(**BLOCKED_WAY, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert abs(r.summary["energy"]["locking_loss"]) < 1e-9


def test_a_held_freewheel_locks_where_its_moment_turns_at_every_tolerance() -> None:
    # J0 and J1 at rest, held by the gear D0 and brake B0: freewheel D1 between them is held
    # at zero slip, free from 0.8666 s, and its moment if locked turns to pushing at
    # 0.8860 s. There its split share is zero, and locked it carried +1e-17 N·m by rounding
    # (pulling): released again at once, it was locked only at 0.9081 s with B0 let go (rtol
    # 1e-9; 0.8860 at 1e-12). A locked freewheel now pulls only past a band of rounding
    s = scheme(**HELD_AT_ZERO_LOAD, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    _same_at_every_tolerance(s)


def test_a_brake_whose_capacity_rises_from_zero_at_a_knot_holds_a_mass_at_rest() -> None:
    # J3 rests on brake B3, whose engagement falls to 0 at 0.405 s and rises again. Locked
    # together with freewheel D2 just after the knot, B3 took a floored share of the split
    # over its capacity of 1e-11 N·m and was released, D2 with it; its slip then started
    # the wrong way by less than the rates' rounding band, and its friction drove J3 to
    # -0.62 rad/s (-9.8 W) until 0.655 s. Nothing moves J3 and B3 can hold it: J3 rests
    s = scheme(**ENGAGED_FROM_ZERO, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for tol in (1e-6, 1e-9, 1e-12):
        r = vsdyn.simulate(s, rtol=tol, atol=tol)
        _friction_laws_hold(r, s["devices"])
        after = r.time >= 0.405 + 1e-9
        np.testing.assert_array_equal(r["lambda.B3"][after & (r.time < 0.9)], 0.0)
        assert float(np.max(np.abs(r["omega.J3"][r.time < 0.9]))) < 1e-12


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_held_brake_whose_capacity_rises_from_zero_locks_at_once(tol: float) -> None:
    # J2 under 10 N·m rests on brake B2 (30 N·m); J3 rests on B3, whose engagement falls to
    # 0 at 0.4 s and back to 1 at 0.8 s, and freewheel W (J3 -> J2) ties them. Near 0.4 s
    # B3 slips at zero slip, held by W and B2; as its capacity rises again its share of a
    # locked split, c^T lam C3 = C3 / 3, fits at once. It is locked from 0.4 s on, not
    # from the next knot, as soon as the split (whose weights are floored at 1e-12 of the
    # largest capacity) gives it no more than its capacity
    s = scheme(
        [{"id": "J2", "inertia": 1.0, "omega0": 0.0}, {"id": "J3", "inertia": 2.0, "omega0": 0.0}],
        [
            {"id": "W", "kind": "one_way_clutch", "links": ["J3", "J2"]},
            {"id": "B2", "kind": "brake", "links": ["J2"], "capacity": 30.0},
            {
                "id": "B3",
                "kind": "brake",
                "links": ["J3"],
                "capacity": 30.0,
                "engagement": {"table": [[0, 1], [0.4, 0], [0.8, 1]]},
            },
        ],
        [torque("T", "J2", 10.0)],
        t_end=1.0,
        output_interval=0.002,
    )
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    locks = [e.time for e in r.events if e.device == "B3" and e.event == "lock"]
    assert locks and locks[0] == pytest.approx(0.4, abs=1e-9)
    np.testing.assert_array_equal(r["lambda.B3"][r.time > 0.4 + 1e-9], 0.0)
    np.testing.assert_allclose(r["omega.J2"], 0.0, atol=1e-12)
    np.testing.assert_allclose(r["omega.J3"], 0.0, atol=1e-12)


def _impulse_at_start(brakes: bool, loads: bool) -> dict[str, Any]:
    d = IMPULSE_AT_START
    devices = [x for x in d["devices"] if brakes or x["kind"] != "brake"]
    return scheme(
        d["masses"], devices, d["loads"] if loads else [], t_end=2.0, output_interval=0.002
    )  # type: ignore[arg-type]


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_locking_impulses_at_the_start_pass_through_a_freewheel_that_pulls_after(
    tol: float,
) -> None:
    # J2 (-8.81 rad/s) runs freewheel D3 its blocked way against J4, which clutch D4 (at
    # zero slip) ties to J0 at rest: D3 locks with an impulse. That makes J0 slower than
    # J1 and J3 (shaft D2): freewheel D0 locks with an impulse too. Every mass then turns
    # at Σ J ω0 / Σ J (momentum), and with no load nothing changes. D3 pulls after the
    # impact and is released; its release was projected as if it had never locked, so J2
    # kept its speed and ran D3 its blocked way again: a state no step could start from
    # (step size underflow at t = 0, at 1e-12 even with no load)
    s = _impulse_at_start(brakes=False, loads=False)
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    J = np.array([m["inertia"] for m in s["masses"]])
    w0 = np.array([m["omega0"] for m in s["masses"]])
    common = float(J @ w0 / J.sum())
    for m in s["masses"]:
        np.testing.assert_allclose(r[f"omega.{m['id']}"], common, rtol=1e-12, atol=0)
    # all stays locked but D1, open for an instant where its engagement is zero (0.67 s):
    # the freewheels beside it stay locked (its friction then, in a direction given at
    # zero slip, pulled them past a band of 1e-11 N·m, and they were free until the next
    # knot; their band is now the rounding of their split share, OWC_TOL)
    assert [(e.device, e.event) for e in r.events] == [("D1", "unlock"), ("D1", "lock")]
    np.testing.assert_allclose([e.time for e in r.events], 0.67, atol=1e-9, rtol=0)
    for d in ("D0", "D3", "D4"):
        np.testing.assert_array_equal(r[f"lambda.{d}"], 0.0)


def test_a_run_that_starts_with_locking_impulses_is_the_same_at_every_tolerance() -> None:
    # the same start under the search's loads, with and without the two brakes (the case
    # as the random search found it: no step at rtol 1e-9 nor 1e-12)
    for brakes in (True, False):
        _same_at_every_tolerance(_impulse_at_start(brakes=brakes, loads=True))


def test_a_locked_brake_overloaded_while_another_slips_for_a_moment_is_released() -> None:
    # the scheme above run on to 2 s: B0 slips from 1.8166 to 1.8296 s, and meanwhile B2
    # alone holds J2 and J0 past its 2.39 N·m, for 5 ms (by 0.04 N·m). The step's guard
    # samples, 9.5 ms apart, saw B2's margin at 0.17 and 0.003 around that dip: B2 stayed
    # locked over its capacity. A margin with a local minimum near zero that its samples do
    # not resolve (their fourth difference is larger) halves the step
    s = scheme(**AT_THE_LIMIT, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    _same_at_every_tolerance(s)


def test_a_freewheel_held_by_two_locked_clutches_locks_where_its_share_turns() -> None:
    # J0, J1 and J3 are locked together by clutches D0 and D2, so freewheel D4 (J1 -> J3)
    # is held at zero slip; where its share turns to pushing (1.6602 s) it locks. Its moment
    # in the split comes from weights 1e6 times the capacities, so it is rounded to ~1e-9
    # N·m: locked there it pulled 9e-10 N·m and was released at once (rtol 1e-9; not at
    # 1e-12), and D2 slipped later instead. A locked freewheel pulls by that band first
    s = scheme(**HELD_BY_TWO_CLUTCHES, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12), atol=1e-6):
        locks = [e.time for e in r.events if e.device == "D4" and e.event == "lock"]
        assert any(abs(t - 1.6602) < 1e-3 for t in locks)


def test_a_brake_locked_again_as_its_capacity_rises_from_zero_lets_the_run_go_on() -> None:
    # B0's engagement touches zero at 0.108 s; B0 opens there and locks again at once, and
    # its margin then rises from zero. Read as a dip (a small first sample under a large
    # fourth difference), it halved the step until it underflowed at rtol 1e-9; before the
    # dip rule, the events there depended on the tolerance (B4 let go at 0.1207 s at rtol
    # 1e-9 and 1e-13, not at 1e-6 and 1e-12)
    s = scheme(**LOCKED_FROM_ZERO, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12)):
        b0 = [(e.event, e.time) for e in r.events if e.device == "B0"]
        assert [k for k, _ in b0] == ["unlock", "lock"]
        np.testing.assert_allclose([t for _, t in b0], 0.108, atol=1e-9, rtol=0)


def test_a_brake_that_reverses_where_its_slip_passes_zero_releases_the_clutch_it_overloads() -> (
    None
):
    # J1, J3 and J4 turn together (clutches D2 and D3 locked) while brakes B3 (J3) and B4
    # (J4) slip; at 0.5438 s their slip passes zero. Locked, they cannot hold the group:
    # released together, B3 took the direction of its moment in the split, which was the
    # wrong way (its friction would drive), and was turned. Turned, it loaded D3 with
    # 47.1 N·m against its 37.5 N·m, and D3 stayed locked over its capacity for 4 ms:
    # (21) is checked again after a device is turned
    s = scheme(**TURNED_BESIDE, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12), atol=1e-6):
        d3 = [e.time for e in r.events if e.device == "D3" and e.event == "unlock"]
        assert any(abs(t - 0.5438408) < 1e-6 for t in d3)


def test_freewheels_released_at_rest_on_a_locked_set_let_the_run_go_on() -> None:
    # at 1.7166 s the moment on J0 and J2 (sine load against clutch D0's friction) turns,
    # and freewheels D2 (J2 -> J3) and D5 (J3 -> J0), which held them, are released: J3,
    # with nothing else on it, rests. The rates of the locked masses are zero to ~1e-14, so
    # D5's slip seemed to leave zero (9e-15 rad/s²) and no sample saw it: the step was cut
    # by 32 eight times and the run ended in a step size underflow at every tolerance. A
    # slip rate within rounding of the masses' rates is none
    s = scheme(**FREED_AT_REST, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12), atol=1e-6):
        assert r.status == "finished" and r.time[-1] == 2.0
        rest = (r.time > 1.7166) & (r.time < 1.8163)  # until brake B0 breaks away
        for m in ("J0", "J2", "J3"):
            assert float(np.max(np.abs(r[f"omega.{m}"][rest]))) < 1e-12


def test_a_brake_slipping_at_zero_slip_keeps_its_direction_where_its_capacity_passes_zero() -> None:
    # brake B0's engagement falls to zero at the knot 1.389 s while J0 rests, held by
    # freewheel D1 and the locked set. Its least-squares share is past its capacity from
    # 1.3187 s; it was released there and slipped at zero slip, and where its capacity
    # passed zero its direction was taken again from the sign of its slip, ~1e-16 rad/s of
    # rounding: at rtol 1e-9 it turned, its friction pulled D1, which let go, and the events
    # from there on differed from those at 1e-6 and 1e-12. Now the set holds while a split
    # within every limit does: B0 carries a share within its capacity down to the knot, lets
    # go just before it (where its capacity falls below the share the set needs) and locks
    # again as its capacity rises from zero, at every tolerance the same (a limit just inside
    # a falling capacity was crossed by rounding at 1e-6 before: the limits are kept a few
    # ulps inside)
    s = scheme(**THROUGH_ZERO_AT_REST, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12), atol=1e-6):
        b0 = [(e.time, e.event) for e in r.events if e.device == "B0" and e.time > 1.0]
        assert [k for _, k in b0] == ["unlock", "lock"]
        assert 1.389 - 1e-8 < b0[0][0] <= 1.389 <= b0[1][0] < 1.389 + 1e-8
        held = (r.time > 1.3188) & (r.time < 1.41)
        np.testing.assert_array_equal(r["lambda.D1"][held], 0.0)


def test_a_freewheel_that_carries_nothing_is_released_where_its_share_turns_to_pulling() -> None:
    # all rests; at 0.083 s clutch D3's engagement starts to rise from zero and D3 locks at
    # zero slip. As its capacity (its weight in the split) grows, freewheel D5's share, zero
    # at the knot, turns to pulling (up to 6.3e-3 N·m). Its margin started inside its
    # rounding band and fell below zero right after: the samples of a 0.34 s step (all at
    # rest) never saw it at rtol 1e-6 and 1e-9, and D5 stayed locked, pulling, until 0.43 s;
    # at 1e-12 it was released. A one-way clutch that carries nothing is at its limit, and it
    # goes where its margin falls
    s = scheme(**SHARE_TURNS_AT_A_KNOT, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s, (1e-6, 1e-9, 1e-12), atol=1e-6):
        d5 = [(e.event, e.time) for e in r.events if e.device == "D5"][:2]
        assert [k for k, _ in d5] == ["unlock", "lock"]
        assert d5[0][1] == pytest.approx(0.083, abs=1e-9)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_freewheel_that_stops_a_gear_train_at_the_start_leaves_its_brakes_locked(
    tol: float,
) -> None:
    # gear D1 (w0 = 2 w2) and differential D5 (w4 = 0.4 w0 + 0.6 w2 = 1.4 w2) make J0, J2
    # and J4 one train, and freewheel D3 (w2 >= w4, i.e. w2 <= 0) lets it turn backwards
    # only. The given speeds, projected, turn it forwards: D3 locks with an impact that
    # stops it, and freewheels D0 and D4 (J1 and J5 ran ahead of J0) lock with it, so J1
    # and J5 stop too. Then J1 runs free under its -10.722 N·m, J5 rests, and brakes B2 and
    # B4 hold the train (their 34.0 and 35.8 N·m, reduced to w2, against 38.4). Projected
    # one at a time, the second impact pulled the train on and left D3 running its blocked
    # way; and brakes that the impact stopped slipped on, the wrong way (-20 W)
    s = scheme(**STOPPED_BY_A_FREEWHEEL, t_end=0.5, output_interval=0.002)  # type: ignore[arg-type]
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    t = r.time
    early = t <= 0.3  # clutch D2 pulls J3 with its full 3.64 N·m until 0.304 s
    for m in ("J0", "J2", "J4", "J5"):
        np.testing.assert_allclose(r[f"omega.{m}"], 0.0, atol=1e-9)
    np.testing.assert_allclose(r["omega.J1"], -10.722 * t / 2.192, rtol=1e-7, atol=1e-9)
    # J3 slips on D2 and brake B3 (3.64 + 15.65 N·m) under its damper 1.14 N·m·s/rad
    a, b, j = 3.64 + 15.65, 1.14, 1.405
    w3 = -a / b + (19.72 + a / b) * np.exp(-b * t / j)
    np.testing.assert_allclose(r["omega.J3"][early], w3[early], rtol=1e-7, atol=1e-7)
    np.testing.assert_array_equal(r["lambda.B2"][t > 0], 0.0)
    np.testing.assert_array_equal(r["lambda.B4"][t > 0], 0.0)


def test_a_freewheel_released_at_zero_slip_never_runs_its_blocked_way_from_there() -> None:
    # at 0.2144 s freewheels D0 (J0 -> J1) and D1 (J1 -> J2), which carry one moment, are
    # released together as it turns. D1's slip then starts with no rate and falls (-250
    # rad/s² at first); its guard began at -4e-26 by rounding, so no sample saw it cross,
    # and D1 ran its blocked way to -0.175 rad/s for 30 ms at rtol 1e-6 (final speeds 1.3e-4
    # off those at 1e-12). A slip that starts on zero and is below it at the next sample
    # crosses at the start: D1 locks again at once
    s = scheme(**BLOCKED_FROM_ZERO, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    runs = [vsdyn.simulate(s, rtol=tol, atol=tol) for tol in (1e-6, 1e-9, 1e-12)]
    for r in runs:
        _friction_laws_hold(r, s["devices"])
        d1 = [(e.event, e.time) for e in r.events if e.device == "D1" and 0.2 < e.time < 0.25]
        assert [k for k, _ in d1] == ["unlock", "lock"]
        assert d1[1][1] - d1[0][1] < 1e-9
    last = runs[-1]
    for r, off in zip(runs[:-1], (1e-5, 1e-6), strict=True):  # 1.3e-4 at rtol 1e-9 before
        for m in s["masses"]:
            k = f"omega.{m['id']}"
            assert abs(r.final(k) - last.final(k)) < off * (1 + abs(last.final(k)))


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_clutch_in_a_loop_of_lossy_gears_is_released_where_their_driving_sides_load_it(
    tol: float,
) -> None:
    # lossy gears D1 (J0 -> J2) and D4 (J3 -> J2) close a loop through clutch D2 (J0 ->
    # J3): locked, D2 stops the loop. Its moment depends on which side drives each gear.
    # At 0.117 s the locking was checked with the sides of a trial, not those of the final
    # states, and D2 was locked 2 % over its capacity; at 0.1265 s a gear's side changed
    # and left D2 45 % over it, released only at the end of a 43 ms step. The final
    # states' sides are checked, and a change of side that leaves a device past its limit
    # is resolved at once
    s = scheme(**LOSSY_LOOP, t_end=0.5, output_interval=0.001)  # type: ignore[arg-type]
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    for g in ("D1", "D4"):  # a gear's losses never deliver power
        assert np.all(r[f"power.{g}.loss"] >= -1e-9)


def test_a_lossy_gear_held_at_rest_by_a_locked_clutch_and_brake_lets_the_run_go_on() -> None:
    # clutch D5 beside lossy gear D4 (ratio 2) between J0 and J5, and brake B5 on J5,
    # locked: they hold J0 and J5 at rest, and D4 rolls there at zero speed. Its guard was
    # its speed, zero, so every step asked for the states again, and the run crawled at
    # steps of 1e-14 s from 0.8898 s (hours for the 2 s run). A rolling lossy gear whose
    # speed the locked set holds has no guard until the set lets go
    s = scheme(**HELD_LOSSY_GEAR, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    calls = [0]

    def budget(info: Any) -> bool:
        calls[0] += 1
        return calls[0] < 20_000

    for tol in (1e-6, 1e-9, 1e-12):
        calls[0] = 0
        r = vsdyn.simulate(s, rtol=tol, atol=tol, step_callback=budget)
        assert r.status == "finished", r.message
        _friction_laws_hold(r, s["devices"])


@pytest.mark.parametrize("t_end", [0.005, 2.0])
def test_freewheels_in_a_row_carry_their_impacts_at_the_start_together(t_end: float) -> None:
    # J1 (-8.89 rad/s) runs freewheel D1 (J1 -> J2) its blocked way: the given speeds put
    # J1 and J2 together at -4.57. That runs D3 (J2 -> J3, J3 at rest on brake B3) its
    # blocked way too; carried, D3 took J2 to J3 and left D1 blocked again, at -2.55 rad/s.
    # No step could start (step size underflow at t = 0 with t_end = 5 ms), and over 2 s the
    # run lost 2.6 J that no term accounts for. Each new blocked freewheel joins those that
    # carry the impact: J1, J2 and J3 turn at sum J w0 / sum J (brake B3 carries no impulse
    # and slips), and the energy balances
    s = scheme(**TWO_IMPACTS_IN_A_ROW, t_end=t_end, output_interval=t_end / 100)  # type: ignore[arg-type]
    r = vsdyn.simulate(s)
    J = {m["id"]: m["inertia"] for m in s["masses"]}
    w0 = {m["id"]: m["omega0"] for m in s["masses"]}
    common = sum(J[k] * w0[k] for k in ("J1", "J2", "J3")) / sum(J[k] for k in ("J1", "J2", "J3"))
    for k in ("J1", "J2", "J3"):
        assert r[f"omega.{k}"][0] == pytest.approx(common, rel=1e-12)
    assert r["lambda.B3"][0] == 1.0
    assert abs(r.summary["energy"]["relative_residual"]) < 1e-8
    _friction_laws_hold(r, s["devices"])


def test_six_friction_devices_at_rest_at_once_take_the_states_that_hold() -> None:
    # J0-J4 (gear D0, freewheel D1, clutch D3 and shaft D5 locked) stop together at
    # 0.78671 s, as brake B3 lets go: clutches D2 and D6, brakes B0, B1, B3 and bearing
    # F0 are all at zero slip. Releasing one at a time and turning directions ended in
    # states that do not hold, and a search of 8 devices (2 * 3^7 trials) was not tried:
    # D2 slipped on at its limit the way that drives (-0.85 W at rtol 1e-9) and locked
    # 8-19 ms later, at a time set by the tolerance. The states at zero slip solve one
    # complementarity problem (a bounded least squares of their slip rates): D2 locks
    # (J0 and J3 turn together), the others slip the way the load turns the set
    s = scheme(**SIX_AT_REST, t_end=0.9, output_interval=0.001)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        k = (r.time > 0.7868) & (r.time < 0.839)
        assert np.all(r["lambda.D2"][k] == 0.0)
        np.testing.assert_allclose(r["omega.J0"][k], r["omega.J3"][k], rtol=0, atol=1e-9)
        for d in ("B0", "B1", "B3", "D6"):
            assert np.all(r[f"lambda.{d}"][k] == 1.0)
        assert np.all(r["omega.J0"][k] < 0.0)


def test_a_lossy_gear_rolls_from_a_side_that_holds_or_the_friction_beside_it_slips() -> None:
    # lossy gear D3 (J1 -> J4; a loop through differential D4 and gear D1) and bearing
    # friction F2 on J2 are stuck together at rest. At 0.51839 s D3 rolls: with F2 locked,
    # neither of its driving sides held at the direction the release gave it, and the states
    # were taken as holding after sides() flipped once, to a side whose own guard was
    # negative. Flipped back, F2 was locked at -122 N m against its 1.332 N m (1.11 * 1.2)
    # for 9-20 ms, by the tolerance. A rolling lossy gear's side must hold too: F2 slips
    s = scheme(**LOSSY_SIDE_HOLDS, t_end=0.6, output_interval=0.0005)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        locked = r["lambda.F2"] == 0.0
        assert np.all(np.abs(r["torque.F2"][locked]) <= 1.11 * 1.2 * (1 + 1e-9) + 1e-9)
        assert np.all(r["power.F2"] >= -1e-9)
        assert np.all(r["power.D3.loss"] >= -1e-9)
        k = (r.time > 0.5186) & (r.time < 0.595)
        assert np.all(r["lambda.F2"][k] == 1.0)


def test_a_stuck_lossy_gear_is_released_where_its_margin_dips_between_the_kinks_of_its_limits() -> (
    None
):
    # the scheme of the test above, on to 2 s: D3 and F2 stuck at rest again and again. A
    # stuck gear's limits L_min(mu) <= L <= L_max(mu) turn where mu or the moment change
    # quadrant or sign, and so does the split of the set's moment between D3 and F2 (it is
    # weighted by the limits): their margins are kinked. D3's fell below zero at 0.95151 s
    # and came back above it 0.8 ms later, between two samples of a 13 ms step at rtol 1e-9
    # (seen at 1e-12); at 1.34747 s another guard, located at a kink, ended the step 0.8 ms
    # after D3's margin crossed. The kinks are guards of their own (the step is cut there),
    # and a guard past zero where the step is cut crosses too: the same events at every
    # tolerance, to 1e-7 s
    s = scheme(**LOSSY_SIDE_HOLDS, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        locked = r["lambda.F2"] == 0.0
        assert np.all(np.abs(r["torque.F2"][locked]) <= 1.11 * 1.2 * (1 + 1e-9) + 1e-9)
        assert np.all(r["power.D3.loss"] >= -1e-9)


def test_a_backlash_whose_new_state_starts_just_past_its_limit_leaves_it() -> None:
    # at 1.31271 s lossy gear D4's loss device unlocks and backlash D3 (J1 -> J4), in
    # contact, passes to another piece of its characteristic within 2.3e-14 s of it (inside
    # the events' time tolerance): both at the earlier time, where the new piece's guard was
    # -2.3e-11, still past zero. It never crossed from below: J4 ran on at -1.546 rad/s
    # through the gap and the wall beyond it, 11 % of the energy unaccounted for at rtol
    # 1e-9. A guard that starts below zero by no more than it falls over the time
    # tolerance crosses at the start
    s = scheme(**BACKLASH_AT_A_RELEASE, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert abs(r.summary["energy"]["relative_residual"]) < 1e-8
        # J4 meets the wall of the gap again (it ran on through it before)
        assert any(e.device == "D3" and e.event == "contact" and e.time > 1.32 for e in r.events)


def test_a_freewheel_left_pulling_where_an_impact_turns_a_clutch_runs_free() -> None:
    # freewheels D0 (J0 -> J1) and D2 (J1 -> J3) both run their blocked way at t = 0: the
    # impact takes J0, J1 and J3 to sum J w0 / sum J = -1.242 rad/s, and clutch D1 (J1 ->
    # J2, J2 at rest) slips the other way from then on. Its friction, turned, pulled J1
    # ahead of J3, but the locking had been checked with its direction before the impact:
    # D2 stayed locked pulling 5.65 N m for 48 us. Every direction an impact changes is
    # checked against (21) again. Both freewheels run free; up to D0's lock at 0.0139 s
    # J1 feels only its moment and D1's friction, J3 only its damper (closed forms)
    s = scheme(**IMPACT_TURNS_A_CLUTCH, t_end=0.01, output_interval=1e-4)  # type: ignore[arg-type]
    r = vsdyn.simulate(s)
    J = {m["id"]: m["inertia"] for m in s["masses"]}
    w0 = {m["id"]: m["omega0"] for m in s["masses"]}
    c = sum(J[k] * w0[k] for k in ("J0", "J1", "J3")) / (J["J0"] + J["J1"] + J["J3"])
    for k in ("J0", "J1", "J3"):
        assert r[f"omega.{k}"][0] == pytest.approx(c, rel=1e-12)
    assert np.all(r["lambda.D2"] == 1.0) and np.all(r["lambda.D0"] == 1.0)
    assert np.all(r["torque.D2"] == 0.0)
    assert r.events == []
    t = r.time
    a, f, ph, off = 28.072, 2.448, 4.608, 2.549  # L0 on J1; D1 slips at C = 33.79
    w = 2 * np.pi * f
    w1 = c + ((off + 33.79) * t - a / w * (np.cos(w * t + ph) - np.cos(ph))) / J["J1"]
    np.testing.assert_allclose(r["omega.J1"], w1, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["omega.J3"], c * np.exp(-0.24 * t / J["J3"]), rtol=0, atol=1e-9)
    _friction_laws_hold(r, s["devices"])


def test_devices_at_zero_slip_beside_lossy_gears_take_the_states_that_hold() -> None:
    # at 0.35594 s brake B1 lets go, and with it seven devices at zero slip are released
    # (clutch D2, brakes B2 and B3, freewheel D1, the losses of lossy gears D3 and D5): no
    # trial of one at a time held, there were too many to search, and the complementarity
    # problem left out every set with a lossy gear (its limits depend on its mesh moment).
    # D2 slipped on the way that drives (-2.1 W at rtol 1e-9) until its slip turned. Each
    # state of each lossy gear is now tried with the others solved as one problem: B3
    # stays locked, D2 slips the way its slip starts
    s = scheme(**SEVEN_WITH_LOSSY_GEARS, t_end=0.45, output_interval=0.001)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        k = (r.time > 0.356) & (r.time < 0.363)
        assert np.all(r["lambda.B3"][k] == 0.0)
        for g in ("D3", "D5"):
            assert np.all(r[f"power.{g}.loss"] >= -1e-9)


def test_a_clutch_whose_slip_turns_back_near_zero_sticks_for_that_moment() -> None:
    # clutch D4 (J2 -> J5; mu over its slip, heated) slips down to zero at 0.15822 s, sticks
    # and slips on 0.32 ms later. At rtol 1e-9 a 11.5 ms step sampled the slip guard at
    # 0.366, 0.166, 0.043, 2.3e-5 and 0.035: the slip fell to -8.5e-5 and came back between
    # two samples, unseen, and the friction drove (-6e-4 W) instead. A slip whose samples
    # have a local minimum above zero but below their fourth difference halves the step, as
    # a locked device's margin does
    s = scheme(**SLIP_TURNS_BACK, t_end=0.2, output_interval=5e-5)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert [(e.device, e.event) for e in r.events] == [("D4", "lock"), ("D4", "unlock")]
        assert np.all(r["power.D4"] >= -1e-9)


def test_a_brake_engaged_from_zero_at_the_start_lets_the_first_step_go_on() -> None:
    # brake B2's engagement rises from zero at t = 0: its guard is an open device's 1 at the
    # start and its slip (1e-12 rad/s and rising) from the first sample on. Read as a slip
    # with a local minimum near zero, that halved the first step 8 times per try, down to a
    # step size underflow at t = 0 (at rtol 1e-9 and 1e-12). A slip's first sample is no
    # local minimum, and a slip in the rounding band is none
    s = scheme(**BRAKE_OPEN_AT_START, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert r.status == "finished"
        assert abs(r.summary["energy"]["relative_residual"]) < 1e-8


def test_a_backlash_in_free_flight_meets_the_edge_of_its_gap_in_a_long_step() -> None:
    # at 0.45904 s lossy gear D1 and brake B2 stick and hold J0 at rest; J1 flies free in
    # backlash D0's gap under its 16.3 N m and meets the edge at 0.5028 s. Nothing else
    # moves, so the steps grow to 0.3 s; the free guard min(gap - M_Y, gap + M_Y) has a kink
    # at M_Y = 0, and the quartic through the samples missed M_Y passing the edge and
    # coming back: at rtol 1e-9 J1 ran through the wall for 0.2 s, 0.89 of the speeds off at
    # the end. The free guard is (gap - M_Y)(gap + M_Y) / 2 gap, smooth: the same events at
    # every tolerance, and the energy balances
    s = scheme(**FREE_FLIGHT_PAST_AN_EDGE, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert abs(r.summary["energy"]["relative_residual"]) < 1e-8
        # in free flight J1 turns against J0 by at most the gap, b = 0.289 rad
        stuck = next(
            e.time for e in r.events if e.device == "B2" and e.event == "lock" and e.time > 0.4
        )
        meet = next(e for e in r.events if e.device == "D0" and e.time > stuck)
        assert meet.event == "contact"
        k = (r.time >= stuck) & (r.time <= meet.time)
        turned = np.trapezoid(r["omega.J0"][k] - r["omega.J1"][k], r.time[k])
        assert abs(turned) <= 0.289


def test_devices_held_at_zero_slip_that_would_fit_if_locked_are_not_left_slipping() -> None:
    # at 1.82961 s lossy gear D2 rolls again; J0-J5 rest, one rigid set through shafts D0,
    # D1, D2 and gear D4. Released one at a time, only brake B0 stayed locked, and brakes B2,
    # B5 and bearing F1 slipped at zero slip, their slips held by B0: each would have fitted
    # if locked (the margins of their shares were -5.2, -8.1 and -0.16 N m), a state that
    # does not hold. Taken as it was, the next steps resolved it differently at each
    # tolerance (B5 locked at 1e-9, B0 again at 1e-12; the speeds 3e-3 apart at 2 s). Such
    # states are searched like those whose slips run the wrong way
    s = scheme(**HELD_WOULD_FIT, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    for r in _same_at_every_tolerance(s):
        assert abs(r.summary["energy"]["relative_residual"]) < 1e-8


# --- statically indeterminate sets that hold while some split fits -----------------------


def _brake(i: str, mass: str, cap: float) -> dict[str, Any]:
    return {"id": i, "kind": "brake", "links": [mass], "capacity": cap, "static_factor": 1.2}


def _clutch(i: str, a: str, b: str, cap: float) -> dict[str, Any]:
    d = _brake(i, a, cap)
    d.update(kind="clutch", links=[a, b])
    return d


# a loop: a brake on each of A and B and a clutch between them (one redundancy); static
# capacities 1.2, 1.8 and 1.2 N·m, kinetic 1, 1.5 and 1; a load of 2t N·m on A
HELD_BY_ANY_SPLIT = {
    "masses": [{"id": m, "inertia": 1.0, "omega0": 0.0} for m in ("A", "B")],
    "devices": [_brake("BA", "A", 1.0), _brake("BB", "B", 1.5), _clutch("C", "A", "B", 1.0)],
    "loads": [torque("T", "A", {"table": [[0, 0], [2, 4]]})],
}

# three masses, a brake on each and a clutch between each pair (three redundancies):
# static capacities 1.2 (BA and the clutches) and 1.8 (BB, BC); a load of 2t N·m on A
THREE_WAYS_TO_GROUND = {
    "masses": [{"id": m, "inertia": 1.0, "omega0": 0.0} for m in ("A", "B", "C")],
    "devices": [
        _brake("BA", "A", 1.0),
        _brake("BB", "B", 1.5),
        _brake("BC", "C", 1.5),
        _clutch("CAB", "A", "B", 1.0),
        _clutch("CAC", "A", "C", 1.0),
        _clutch("CBC", "B", "C", 1.0),
    ],
    "loads": [torque("T", "A", {"table": [[0, 0], [2, 4]]})],
}


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_loop_of_brakes_and_a_clutch_holds_while_a_split_within_the_limits_exists(
    tol: float,
) -> None:
    # at rest A needs M_BA + M_C = T = 2t and B M_BB = M_C. A split within the static
    # limits exists while T <= 1.2 + min(1.2, 1.8) = 2.4: nothing moves before t = 1.2 s.
    # The least-squares split (weights 1.2, 1.8, 1.2) M_C = M_BB = 0.375 T puts BA past
    # its 1.2 N·m from T = 1.92; there the split is BA 1.2, C = BB = T - 1.2. Before, BA
    # was released at 0.96 s and the kinetic 1 N·m it kept left C and BB 1.2 at T = 2.2:
    # A moved from 1.1 s. From 1.2 s BA and C slip (kinetic 1 each): w_A' = 2t - 2, so
    # w_A = t^2 - 2t + 0.96, and BB holds B against C's 1 N·m
    s = scheme(**HELD_BY_ANY_SPLIT, t_end=2.0, output_interval=0.01)  # type: ignore[arg-type]
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    assert [(e.device, e.event) for e in r.events] == [("BA", "unlock"), ("C", "unlock")]
    np.testing.assert_allclose([e.time for e in r.events], 1.2, atol=1e-9)
    t = r.time
    load = 2.0 * t
    np.testing.assert_allclose(
        r["omega.A"], np.where(t < 1.2, 0.0, t * t - 2 * t + 0.96), atol=1e-8
    )
    np.testing.assert_allclose(r["omega.B"], 0.0, atol=1e-9)
    ls, fit = t <= 0.96, (t > 0.96) & (t < 1.2)
    np.testing.assert_allclose(np.abs(r["torque.C"][ls]), 0.375 * load[ls], atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.BA"][ls]), 0.625 * load[ls], atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.BA"][fit]), 1.2, atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.C"][fit]), load[fit] - 1.2, atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.BB"][fit]), load[fit] - 1.2, atol=1e-9)
    after = t > 1.2
    np.testing.assert_array_equal(r["lambda.BB"][after], 0.0)
    np.testing.assert_allclose(np.abs(r["torque.BB"][after]), 1.0, atol=1e-9)


# the loop above, with BA's kinetic capacity 0.1 N·m (static 0.12) engaged by a ramp from
# 0.55 s to 0.7 s, while C and BB already hold A and B at rest
ENGAGED_IN_THE_LOOP = {
    **HELD_BY_ANY_SPLIT,
    "devices": [
        {
            **_brake("BA", "A", 0.1),
            "engagement": {"table": [[0, 0], [0.55, 0], [0.7, 1], [2, 1]]},
        },
        _brake("BB", "B", 1.5),
        _clutch("C", "A", "B", 1.0),
    ],
}


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_a_brake_engaging_in_a_loop_at_rest_locks_at_once_and_shares_to_its_limit(
    tol: float,
) -> None:
    # BA engages with e = (t - 0.55) / 0.15 while its slip is held at zero by C and BB.
    # Locked, a split within the limits exists while 2t <= 1.2 + 0.12 e (C's 1.2 and BA's
    # static 0.12 e: the least cut {BA, C}), i.e. until t* = 0.76 / 1.2 = 0.63333 s; the
    # least-squares share of BA, T 0.12 e / (0.12 e + 0.72), is past 0.12 e all along
    # (T >= 1.1), so BA carries its static limit and C = BB = 2t - 0.12 e. Before, BA
    # stayed slipping at zero slip (it locked only where that share fitted) with its
    # kinetic 0.1 e, and A moved from 2t = 1.2 + 0.1 e, t = 0.625 s. From t*, BA and C slip:
    # w_A' = 2t - 1 - 0.1 e = 4t/3 - 0.63333, w_A = 2 (t^2 - t*^2) / 3 - 0.63333 (t - t*)
    s = scheme(**ENGAGED_IN_THE_LOOP, t_end=0.7, output_interval=0.001)  # type: ignore[arg-type]
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    t_star = 0.76 / 1.2
    ev = [(e.device, e.event) for e in r.events]
    assert ev == [("BA", "lock"), ("BA", "unlock"), ("C", "unlock")], ev
    np.testing.assert_allclose(r.events[0].time, 0.55, atol=1e-9)
    np.testing.assert_allclose([e.time for e in r.events[1:]], t_star, atol=1e-9)
    t = r.time
    c0 = 0.76 / 1.2
    want = np.where(t < t_star, 0.0, 2 * (t * t - t_star**2) / 3 - c0 * (t - t_star))
    np.testing.assert_allclose(r["omega.A"], want, atol=1e-8)
    np.testing.assert_allclose(r["omega.B"], 0.0, atol=1e-9)
    e = np.clip((t - 0.55) / 0.15, 0.0, 1.0)
    fit = (t > 0.551) & (t < t_star - 1e-3)
    np.testing.assert_array_equal(r["lambda.BA"][fit], 0.0)
    np.testing.assert_allclose(np.abs(r["torque.BA"][fit]), 0.12 * e[fit], atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.C"][fit]), (2 * t - 0.12 * e)[fit], atol=1e-9)
    np.testing.assert_allclose(np.abs(r["torque.BB"][fit]), (2 * t - 0.12 * e)[fit], atol=1e-9)


def test_the_brake_loop_example_is_that_loop() -> None:
    # the shipped example (for the classroom) is the scheme of the test above, laid out
    from vsdyn.examples import example_data

    ex = example_data("brake_loop")

    def bare(items: list[dict[str, Any]]) -> list[dict[str, Any]]:
        return [{k: v for k, v in d.items() if k not in ("x", "y", "label")} for d in items]

    for part in ("masses", "devices", "loads"):
        assert bare(ex[part]) == bare(HELD_BY_ANY_SPLIT[part]), part  # type: ignore[arg-type]


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_three_brakes_and_three_clutches_hold_up_to_the_minimum_cut(tol: float) -> None:
    # the most that the locked set can hold on A is the least capacity of a cut between A
    # and the ground (max-flow min-cut): {A}: BA + CAB + CAC = 3.6 N·m, {A, B, C}: 4.8,
    # {A, B} and {A, C}: 5.4. So nothing moves until T = 2t = 3.6 at 1.8 s. Then A slips
    # against BA, CAB and CAC (kinetic 1 N·m each): w_A' = 2t - 3, w_A = t^2 - 3t + 2.16;
    # B and C, each pulled by 1 N·m, stay held by their brakes (1.8 N·m)
    s = scheme(**THREE_WAYS_TO_GROUND, t_end=2.0, output_interval=0.01)  # type: ignore[arg-type]
    r = vsdyn.simulate(s, rtol=tol, atol=tol)
    _friction_laws_hold(r, s["devices"])
    got = sorted((e.device, e.event) for e in r.events)
    assert got == [("BA", "unlock"), ("CAB", "unlock"), ("CAC", "unlock")]
    np.testing.assert_allclose([e.time for e in r.events], 1.8, atol=1e-9)
    t = r.time
    np.testing.assert_allclose(
        r["omega.A"], np.where(t < 1.8, 0.0, t * t - 3 * t + 2.16), atol=1e-8
    )
    np.testing.assert_allclose(r["omega.B"], 0.0, atol=1e-9)
    np.testing.assert_allclose(r["omega.C"], 0.0, atol=1e-9)
    # at rest, what A needs is what its three devices carry
    rest = t < 1.8
    carried = r["torque.BA"] + r["torque.CAB"] + r["torque.CAC"]
    np.testing.assert_allclose(carried[rest], 2.0 * t[rest], atol=1e-9)


def _random_locked_set(rng: random.Random) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """2-4 masses at rest, brakes and clutches (static factors up to 1.3) engaged on them,
    constant moments: the scheme, the SRM's columns G and the static capacities."""
    n = rng.randint(2, 4)
    masses = [{"id": f"J{i}", "inertia": rng.uniform(0.5, 3.0), "omega0": 0.0} for i in range(n)]
    devices, cols, caps = [], [], []
    pairs = [(i, -1) for i in range(n) if rng.random() < 0.7]
    pairs += [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.6]
    for i, j in pairs:
        cap, factor = rng.uniform(0.5, 3.0), rng.choice([1.0, rng.uniform(1.0, 1.3)])
        col = np.zeros(n)
        col[i] = 1.0
        if j < 0:
            d = _brake(f"B{i}", f"J{i}", cap)
        else:
            d = _clutch(f"C{i}{j}", f"J{i}", f"J{j}", cap)
            col[j] = -1.0
        d["static_factor"] = factor
        devices.append(d)
        cols.append(col)
        caps.append(cap * factor)
    moments = [rng.uniform(-4.0, 4.0) for _ in range(n)]
    loads = [torque(f"T{i}", f"J{i}", m) for i, m in enumerate(moments)]
    s = scheme(masses, devices, loads, t_end=0.05, output_interval=0.01)
    return s, np.array(cols).T.reshape(n, len(cols)), np.array(caps)


def test_random_locked_sets_hold_exactly_where_a_split_within_the_limits_exists() -> None:
    # an independent check: at rest under constant moments T the locked set holds iff some
    # split M has G M = T and |M_k| <= C_k (static), which scipy's linprog decides (the
    # largest common margin s, |M_k| <= C_k (1 - s), is > 0). 300 random sets (up to six
    # redundancies), none within 1e-3 of the edge. On the code before, 7 of the 91 with
    # redundancies that hold moved
    from scipy.optimize import linprog

    rng = random.Random(11)
    seen = {(r, h): 0 for r in (0, 1) for h in (False, True)}
    tried = 0
    while tried < 300:
        s, G, C = _random_locked_set(rng)
        k = len(C)
        if k == 0:
            continue
        T = np.array([ld["torque"] for ld in s["loads"]])
        a_ub = np.vstack([np.c_[np.eye(k), C], np.c_[-np.eye(k), C]])
        lp = linprog(
            np.r_[np.zeros(k), -1.0],
            A_ub=a_ub,
            b_ub=np.r_[C, C],
            A_eq=np.c_[G, np.zeros(len(T))],
            b_eq=T,
            bounds=[(None, None)] * k + [(None, 1.0)],
        )
        margin = -lp.fun if lp.status == 0 else -np.inf
        if abs(margin) < 1e-3:
            continue
        tried += 1
        r = vsdyn.simulate(s)
        held = all(np.max(np.abs(r[f"omega.{m['id']}"])) < 1e-9 for m in s["masses"])
        assert held == (margin > 0), (tried, margin)
        seen[(int(k > np.linalg.matrix_rank(G)), held)] += 1
    assert min(seen.values()) >= 5 and seen[(1, True)] >= 80, seen


def test_random_locked_sets_under_ramps_break_away_where_the_last_split_within_limits_goes() -> (
    None
):
    # the same kind of sets under moments T t rising from 0: the first device lets go at
    # t* = the largest t with a split G M = T t, |M_k| <= C_k (scipy's linprog), to 1e-6 s
    # (150 sets of up to five redundancies with 0.05 < t* < 1.5 s; observed 2.2e-12 s). On
    # the code before, 87 of them let a device go early, by up to 0.50 s (the least-squares
    # split past a limit). Where two limits are reached at t*, the guard jumps below zero
    # there: without its bisection the root search (Illinois) put that up to 1.4e-5 s late
    from scipy.optimize import linprog

    rng = random.Random(12)
    worst, tried = 0.0, 0
    while tried < 150:
        s, G, C = _random_locked_set(rng)
        k = len(C)
        if k == 0:
            continue
        T = np.array([ld["torque"] for ld in s["loads"]])
        lp = linprog(
            np.r_[np.zeros(k), -1.0],
            A_eq=np.c_[G, -T],
            b_eq=np.zeros(len(T)),
            bounds=[(-c, c) for c in C] + [(0.0, None)],
        )
        if lp.status != 0 or not 0.05 < -lp.fun < 1.5:
            continue
        tried += 1
        for ld in s["loads"]:
            ld["torque"] = {"table": [[0.0, 0.0], [2.0, 2.0 * ld["torque"]]]}
        s["simulation"].update(t_end=2.0, output_interval=0.01)
        r = vsdyn.simulate(s)
        first = min(e.time for e in r.events if e.event == "unlock")
        worst = max(worst, abs(first + lp.fun))
    assert worst < 1e-6, worst


def test_random_locked_sets_with_a_device_engaging_break_away_where_the_last_split_goes() -> None:
    # the same kind of sets at rest under moments T t rising from 0, one device engaged by a
    # ramp from t0 while the others already hold: its slip is held at zero by them, it locks
    # as its capacity rises, and the set lets go first at t* = the first t after t0 with no
    # split G M = T t, |M_k| <= C_k e_k(t) (scipy's linprog, the largest common margin; brentq
    # to 1e-12 s). 150 sets with t* > t0 + 0.02 s, to 1e-6 s (observed 2.4e-12 s). On the
    # code before, the engaging device locked only where its least-squares share fitted, and
    # 3 of them let go early, by up to 0.76 s
    from scipy.optimize import linprog

    def margin(
        t: float, G: np.ndarray, T: np.ndarray, C: np.ndarray, ramp: tuple[int, float, float]
    ) -> float:
        q, t0, t1 = ramp
        c = C.copy()
        c[q] *= min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        k = len(c)
        on = np.where(c > 0, c.max(), 0.0)
        lp = linprog(
            np.r_[np.zeros(k), -1.0],
            A_ub=np.vstack([np.c_[np.eye(k), on], np.c_[-np.eye(k), on]]),
            b_ub=np.r_[c, c],
            A_eq=np.c_[G, np.zeros(len(T))],
            b_eq=T * t,
            bounds=[(None, None)] * k + [(None, 1.0)],
        )
        return float(-lp.fun) if lp.status == 0 else -1.0

    rng = random.Random(5)
    worst, tried = 0.0, 0
    while tried < 150:
        s, G, C = _random_locked_set(rng)
        if len(C) < 2:
            continue
        q = rng.randrange(len(C))
        t0 = rng.uniform(0.05, 0.4)
        t1 = t0 + rng.uniform(0.1, 0.6)
        T = np.array([ld["torque"] for ld in s["loads"]])
        args = (G, T, C, (q, t0, t1))
        if margin(t0, *args) <= 1e-3:
            continue
        ts = np.linspace(t0, 2.0, 40)
        past = [i for i, t in enumerate(ts) if margin(t, *args) <= 0.0]
        if not past:
            continue
        t_star = brentq(margin, ts[past[0] - 1], ts[past[0]], args=args, xtol=1e-12)
        if t_star < t0 + 0.02:
            continue
        tried += 1
        s["devices"][q]["engagement"] = {"table": [[0, 0], [t0, 0], [t1, 1], [2.5, 1]]}
        for ld in s["loads"]:
            ld["torque"] = {"table": [[0.0, 0.0], [2.5, 2.5 * ld["torque"]]]}
        s["simulation"].update(t_end=2.0, output_interval=0.01)
        r = vsdyn.simulate(s)
        first = min(e.time for e in r.events if e.event == "unlock")
        worst = max(worst, abs(first - t_star))
    assert worst < 1e-6, worst


_HARD = sorted(
    k for k, v in dict(globals()).items() if k.isupper() and isinstance(v, dict) and "masses" in v
)


@pytest.mark.parametrize(
    "name",
    [*_HARD, "coupled_clutches", "mzkt7922", "case3", "msl_one_way_clutch", "clutch_startoff"],
)
def test_the_plain_path_of_a_resolve_finds_what_the_full_logic_finds(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # where nothing is to be decided a resolve takes its first trial's states without the
    # full logic (a cost of ~50 us instead of ~200); it must come to the same states: every
    # hard case of this module and five examples run the same, bit for bit, with it and
    # without it
    if name in _HARD:
        s: Any = scheme(**globals()[name], t_end=2.0, output_interval=0.002)
    else:
        s = vsdyn.load_scheme(name)
    from vsdyn.switching import Switching

    plain = Switching._plain
    taken = []

    def counted(self: Switching, *a: Any) -> Any:
        out = plain(self, *a)
        taken.append(out is not None)
        return out

    monkeypatch.setattr(Switching, "_plain", counted)
    fast = vsdyn.simulate(s)
    monkeypatch.setattr(Switching, "_plain", lambda self, *a: None)
    full = vsdyn.simulate(s)
    assert [(e.time, e.device, e.event) for e in fast.events] == [
        (e.time, e.device, e.event) for e in full.events
    ]
    for k in full.series:
        assert np.array_equal(fast[k], full[k], equal_nan=True), k
    if name not in _HARD:
        assert any(taken)  # the plain path is what the examples take


def _mirrored(s: dict[str, Any]) -> dict[str, Any]:
    """Every speed and moment of s negated (a one-way clutch's links swapped, so that its
    free way turns with them): the motion must be the same, negated."""

    def neg(v: Any) -> Any:
        if isinstance(v, (int, float)):
            return -float(v)
        if "table" in v:
            return {"table": [[x, -y] for x, y in v["table"]]}
        if "sine" in v:
            w = dict(v["sine"])
            w["amplitude"], w["offset"] = -w["amplitude"], -w.get("offset", 0.0)
            return {"sine": w}
        w = dict(v["step"])
        w["before"], w["after"] = -w["before"], -w["after"]
        return {"step": w}

    out = copy.deepcopy(s)
    for m in out["masses"]:
        m["omega0"] = -m.get("omega0", 0.0)
    for d in out["devices"]:
        if d["kind"] == "one_way_clutch":
            d["links"] = d["links"][::-1]
        if "torque0" in d:
            d["torque0"] = -d["torque0"]
    for load in out["loads"]:
        if load["kind"] == "speed_curve":
            load["speed"] = [-x for x in load["speed"][::-1]]
            load["torque"] = [-x for x in load["torque"][::-1]]
        else:
            load["torque"] = neg(load["torque"])
    return out


# the states that a lossy gear at rest takes beside the friction at zero slip next to it
# depend on the order of the devices in the scheme: shuffled, these cases move differently,
# by up to 0.4 rad/s (SEVEN_WITH_LOSSY_GEARS); an open defect, see the README
_ORDER_DEPENDENT = {
    "BRAKE_OPEN_AT_START",
    "HELD_WOULD_FIT",
    "LOSSY_SIDE_HOLDS",
    "SEVEN_WITH_LOSSY_GEARS",
}


# mirrored, this one is 7.7e-6 rad/s (8e-7 of its peak) from its own negated speeds: too
# near the bound to tell rounding from a rolling lossy gear's side taken differently
_MIRROR_APART = {"LOSSY_SIDE_HOLDS"}


@pytest.mark.parametrize("name", [n for n in _HARD if n not in _ORDER_DEPENDENT])
def test_a_hard_case_moves_the_same_whatever_the_order_of_its_parts_and_mirrored(
    name: str,
) -> None:
    # the physics does not depend on the order in which a scheme lists its masses, devices
    # and loads, nor on the sense of rotation: three shuffles and the mirror image (speeds
    # and moments negated) of every hard case of this module give the same speeds (the ties
    # among devices at zero slip are where an order could leak in)
    s = scheme(**globals()[name], t_end=2.0, output_interval=0.002)
    ref = vsdyn.simulate(s)
    speeds = [k for k in ref.series if k.startswith("omega.")]
    # 1e-6 of the peak speed, the accuracy the defaults promise: rounding in another order,
    # amplified by a backlash's impacts, stays far below it (at most 1.1e-7 here); a state
    # taken differently moves the masses apart by 1e-4 or more
    tol = 1e-6 * max(1.0, max(float(np.max(np.abs(ref[k]))) for k in speeds))
    rng = random.Random(1)
    for _ in range(3):
        t = copy.deepcopy(s)
        for key in ("masses", "devices", "loads"):
            rng.shuffle(t[key])
        r = vsdyn.simulate(t)
        for k in speeds:
            assert np.max(np.abs(r[k] - ref[k])) < tol, (k, [d["id"] for d in t["devices"]])
    if name in _MIRROR_APART:
        return
    r = vsdyn.simulate(_mirrored(s))
    for k in speeds:
        assert np.max(np.abs(r[k] + ref[k])) < tol, k


def test_the_devices_released_with_a_brake_do_not_depend_on_the_order_of_the_scheme() -> None:
    # (random search, seed 23, case 60) brakes B0, B4, B5 and clutches D4, D6 lock at 1.7258 s
    # in one statically indeterminate set; where B0 reaches its limit at 1.7424 s another goes
    # with it, and at 1.7492 s one of two brakes slipping at zero slip locks again. Which of
    # two states that both hold came first was the order of the devices in the scheme: in
    # this order the speeds were 1.4e-3 rad/s from those of the others at 2 s. The search
    # tries the devices at zero slip in the order of their names
    s = scheme(**RELEASED_IN_ORDER, t_end=2.0, output_interval=0.002)  # type: ignore[arg-type]
    ref = vsdyn.simulate(s)
    speeds = [k for k in ref.series if k.startswith("omega.")]
    rng = random.Random(2)
    for _ in range(4):
        t = copy.deepcopy(s)
        for key in ("masses", "devices", "loads"):
            rng.shuffle(t[key])
        r = vsdyn.simulate(t)
        for k in speeds:
            assert np.max(np.abs(r[k] - ref[k])) < 1e-8, (k, [d["id"] for d in t["devices"]])


def _scaled(s: dict[str, Any], k: float) -> dict[str, Any]:
    """s with every inertia and moment (and what makes one: capacities, stiffnesses,
    dampings, heat capacities and conductances) times k: the speeds are the same."""

    def times(v: Any) -> Any:
        if isinstance(v, (int, float)):
            return float(v) * k
        if "table" in v:
            return {"table": [[x, y * k] for x, y in v["table"]]}
        if "sine" in v:
            w = dict(v["sine"])
            w["amplitude"], w["offset"] = w["amplitude"] * k, w.get("offset", 0.0) * k
            return {"sine": w}
        w = dict(v["step"])
        w["before"], w["after"] = w["before"] * k, w["after"] * k
        return {"step": w}

    fields = ("capacity", "stiffness", "damping", "c", "d", "torque0", "tau_bf1", "tau_bf2")
    fields += ("fn_max", "heat_capacity", "thermal_conductance")
    out = copy.deepcopy(s)
    for m in out["masses"]:
        m["inertia"] *= k
    for d in out["devices"]:
        for f in fields:
            if f in d:
                d[f] *= k
        if "tau_pos" in d:
            d["tau_pos"] = [[x, y * k] for x, y in d["tau_pos"]]
    for load in out["loads"]:
        if load["kind"] == "speed_curve":
            load["torque"] = [x * k for x in load["torque"]]
        else:
            load["torque"] = times(load["torque"])
    return out


# scaled, this one's stuck lossy gear is released differently (1.6e-3 of its peak speed
# apart): an open defect beside the order dependence of lossy gears at rest (README)
_SCALE_APART = {"HELD_LOSSY_GEAR"}


@pytest.mark.parametrize("name", [n for n in _HARD if n not in _SCALE_APART])
def test_a_hard_case_moves_the_same_in_other_units_of_moment(name: str) -> None:
    # every inertia and moment times 1000 (N m -> mN m with kg m^2 -> g m^2 alike): the
    # speeds are the same, so no decision may rest on a moment's absolute size. Observed
    # within 2.4e-9 of the peak speed
    s = scheme(**globals()[name], t_end=2.0, output_interval=0.002)
    ref = vsdyn.simulate(s)
    speeds = [k for k in ref.series if k.startswith("omega.")]
    tol = 1e-6 * max(1.0, max(float(np.max(np.abs(ref[k]))) for k in speeds))
    r = vsdyn.simulate(_scaled(s, 1000.0))
    for k in speeds:
        assert np.max(np.abs(r[k] - ref[k])) < tol, k


def _split(s: dict[str, Any], mass: str, share: float, rng: random.Random) -> dict[str, Any]:
    """s with ``mass`` split in two joined by a shaft (``share`` of its inertia stays), about
    half of its devices and loads moved to the other half: the motion is the same."""
    out = copy.deepcopy(s)
    m = next(x for x in out["masses"] if x["id"] == mass)
    other = mass + "_b"
    out["masses"].append(
        {"id": other, "inertia": m["inertia"] * (1 - share), "omega0": m.get("omega0", 0.0)}
    )
    m["inertia"] *= share
    for d in out["devices"]:
        if rng.random() < 0.5:
            d["links"] = [other if x == mass else x for x in d["links"]]
    for load in out["loads"]:
        if load["mass"] == mass and rng.random() < 0.5:
            load["mass"] = other
    out["devices"].append({"id": "SPLIT", "kind": "shaft", "links": [mass, other]})
    return out


@pytest.mark.parametrize("name", _HARD)
def test_a_hard_case_moves_the_same_with_a_mass_split_in_two(name: str) -> None:
    # a flywheel is two halves on a rigid shaft: each of the first three masses of every hard
    # case split so (a quarter, half or three quarters of its inertia on the other half, some
    # of its devices and loads moved there) moves the same, to 1e-6 of the peak speed
    # (observed within 3.5e-8): the locked sets, their splits and the impacts see the rigid
    # set, not how its inertia is spread over its masses
    s = scheme(**globals()[name], t_end=2.0, output_interval=0.002)
    ref = vsdyn.simulate(s)
    speeds = [k for k in ref.series if k.startswith("omega.")]
    tol = 1e-6 * max(1.0, max(float(np.max(np.abs(ref[k]))) for k in speeds))
    rng = random.Random(5)
    for m in [x["id"] for x in s["masses"]][:3]:
        r = vsdyn.simulate(_split(s, m, rng.choice([0.25, 0.5, 0.75]), rng))
        for k in speeds:
            assert np.max(np.abs(r[k] - ref[k])) < tol, (m, k)
        assert np.max(np.abs(r[f"omega.{m}_b"] - ref[f"omega.{m}"])) < tol
