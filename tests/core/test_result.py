"""Result writers and the step callback (the seam of the streaming API)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import vsdyn
from vsdyn.result import StepInfo, read_csv


def test_csv_and_json_round_trip(tmp_path: Path) -> None:
    r = vsdyn.simulate("case3")
    r.to_csv(tmp_path / "r.csv")
    t, series = read_csv(tmp_path / "r.csv")
    np.testing.assert_array_equal(t, r.time)
    assert list(series) == r.series_names
    np.testing.assert_array_equal(series["omega.J1"], r["omega.J1"])
    r.to_json(tmp_path / "r.json")
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["events"][0] == {"time": r.events[0].time, "device": "F2", "event": "unlock"}
    assert set(data["series"]) == set(r.series) and len(data["time"]) == len(r.time)


def test_series_names_follow_the_format() -> None:
    names = vsdyn.series_names(vsdyn.load_scheme("case3"))
    assert names[:4] == ["omega.J1", "omega.J2", "omega.J3", "omega.J4"]
    for want in ("torque.F1", "torque.D", "torque.E", "lambda.F2", "power.F1", "work.F2"):
        assert want in names


def test_callback_chunks_concatenate_to_the_result() -> None:
    chunks: list[StepInfo] = []
    r = vsdyn.simulate("case3", step_callback=lambda info: chunks.append(info) is None)
    time = np.concatenate([c.time for c in chunks])
    rows = np.concatenate([c.rows for c in chunks if len(c.rows)])
    np.testing.assert_array_equal(time, r.time)  # every row once, the first one too
    for k, name in enumerate(r.series_names):
        np.testing.assert_array_equal(rows[:, k], r[name], err_msg=name)
    assert [e for c in chunks for e in c.events] == r.events


def test_events_of_one_instant_reach_the_callback_as_the_result_has_them() -> None:
    # SIX_AT_REST releases six devices at one instant, 0.68383 s; the result lists an
    # instant's events in the order of the devices' names, and so does the stream: an event
    # at the solver's time waits for the next call (another resolve may add one before it),
    # and a call's rows never come after its events
    from tests.core.test_switching import SIX_AT_REST, scheme

    s = scheme(**SIX_AT_REST, t_end=0.9, output_interval=0.001)  # type: ignore[arg-type]
    chunks: list[StepInfo] = []
    r = vsdyn.simulate(s, step_callback=lambda info: chunks.append(info) is None)
    assert [e for c in chunks for e in c.events] == r.events == vsdyn.simulate(s).events
    group = [e.device for e in r.events if abs(e.time - 0.6838307) < 1e-7]
    assert group == sorted(group) and len(group) == 6
    np.testing.assert_array_equal(np.concatenate([c.time for c in chunks]), r.time)
    for c in chunks:
        if c.events and len(c.time):
            assert c.time[-1] <= min(e.time for e in c.events)
        assert all(e.time <= c.t for e in c.events)


def test_the_recorder_holds_an_instants_events_until_the_solver_moves_on() -> None:
    # the switching logic puts a later event of an instant before an earlier one of a
    # device with a later name (Switching._event); so the recorder hands an event at the
    # solver's own time over only at the next call, after every resolve there
    from vsdyn.recorder import Recorder
    from vsdyn.result import Event
    from vsdyn.scheme import Simulation

    events: list[Event] = []
    chunks: list[StepInfo] = []
    rec = Recorder(Simulation(t_end=2.0, output_interval=0.5), ["x"], events, chunks.append)
    rec.out[:, 0] = 1.0
    rec.next_out = 3  # rows at 0, 0.5 and 1
    events.append(Event(1.0, "F", "unlock"))
    rec.notify(1.0)
    events.insert(0, Event(1.0, "B", "lock"))  # a second resolve at 1.0
    rec.next_out = 4
    rec.notify(1.5)
    rec.next_out = 5
    rec.notify(2.0, final=True)
    assert [e for c in chunks for e in c.events] == events
    assert [list(c.time) for c in chunks] == [[0.0, 0.5, 1.0], [], [1.5], [2.0]]
    assert [len(c.events) for c in chunks] == [0, 2, 0, 0]


def test_callback_can_stop_the_run() -> None:
    seen: list[float] = []

    def cb(info: StepInfo) -> bool:
        seen.append(info.t)
        return info.t < 0.5

    r = vsdyn.simulate("case3", step_callback=cb)
    assert r.status == "stopped" and "stopped" in r.message
    # the run ends at the callback that said stop: no step and no call after it
    assert r.summary["t_reached"] == seen[-1] and 0.5 <= seen[-1] < 2.0
    assert all(t < 0.5 for t in seen[:-1])
    assert r.time[-1] <= r.summary["t_reached"] and len(r.time) == len(r["omega.J1"])
