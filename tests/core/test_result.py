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
