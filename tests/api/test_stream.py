"""WebSocket /api/simulate/ws: order, completeness, cancel, disconnect, concurrency."""

from __future__ import annotations

import json
import time
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketTestSession
from starlette.websockets import WebSocketDisconnect

from tests.api.helpers import CLUTCH, PROMPT, clutch, long_run
from vsdyn import examples
from vsdyn.api.routes.stream import rows_frame


def collect(ws: WebSocketTestSession) -> list[dict[str, Any]]:
    msgs = []
    while True:
        m = ws.receive_json()
        msgs.append(m)
        if m["type"] in ("summary", "error"):
            return msgs


def check_order(msgs: list[dict[str, Any]]) -> None:
    assert msgs[0]["type"] == "header"
    assert msgs[-1]["type"] == "summary"
    assert {m["type"] for m in msgs[1:-1]} <= {"rows", "event", "progress"}
    last = -1.0
    for m in msgs:
        if m["type"] == "rows":
            assert m["time"][0] > last and m["time"] == sorted(m["time"])
            last = m["time"][-1]
            assert len(m["rows"]) == len(m["time"])
            assert all(len(r) == len(msgs[0]["series"]) for r in m["rows"])


def concatenate(msgs: list[dict[str, Any]]) -> tuple[list[float], dict[str, list[Any]]]:
    names = msgs[0]["series"]
    time_: list[float] = []
    series: dict[str, list[Any]] = {n: [] for n in names}
    for m in msgs:
        if m["type"] == "rows":
            time_ += m["time"]
            for row in m["rows"]:
                for n, v in zip(names, row, strict=True):
                    series[n].append(v)
    return time_, series


@pytest.mark.parametrize("scheme", [CLUTCH, "case3"])
def test_stream_equals_post_result(client: TestClient, scheme: Any) -> None:
    if isinstance(scheme, str):
        scheme = client.get(f"/api/examples/{scheme}").json()
    post = client.post("/api/simulate", json=scheme).json()
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": scheme})
        msgs = collect(ws)
    check_order(msgs)
    header, summary = msgs[0], msgs[-1]
    assert header["series"] == list(post["series"])
    assert header["t_end"] == scheme["simulation"]["t_end"]
    time_, series = concatenate(msgs)
    assert time_ == post["time"]
    assert series == post["series"]
    events = [{k: m[k] for k in ("time", "device", "event")} for m in msgs if m["type"] == "event"]
    assert events == post["events"] == summary["events"]
    assert summary["status"] == "finished" and summary["status"] == post["status"]
    assert set(summary["summary"]) == set(post["summary"])
    assert any(m["type"] == "progress" for m in msgs)


def _events_follow_their_rows(msgs: list[dict[str, Any]]) -> None:
    """Each event comes after the rows up to its time and before the rows after it."""
    last = -1.0
    pending: list[float] = []
    for m in msgs:
        if m["type"] == "rows":
            assert all(m["time"][0] >= t for t in pending)
            pending = []
            last = m["time"][-1]
        elif m["type"] == "event":
            assert last <= m["time"]
            pending.append(m["time"])


@pytest.mark.parametrize("interval", [60.0, 0.0])
def test_a_short_run_sends_its_rows_and_events_in_order_at_the_interval(
    make_client: Any, interval: float
) -> None:
    """Rows and events go out every VSDYN_STREAM_INTERVAL, the first time one interval after
    the start: a run done sooner (a live slider's) sends them all just before its summary, in
    one hop to the event loop instead of one per event, and with one progress message. With
    no interval every step's rows and events go at once."""
    c = make_client(stream_interval=interval)
    scheme = c.get("/api/examples/coupled_clutches").json()  # six switches in 1.5 s
    post = c.post("/api/simulate", json=scheme).json()
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": scheme})
        msgs = collect(ws)
    check_order(msgs)
    time_, series = concatenate(msgs)
    assert time_ == post["time"] and series == post["series"]
    events = [{k: m[k] for k in ("time", "device", "event")} for m in msgs if m["type"] == "event"]
    assert events == post["events"] and len(events) == 6
    _events_follow_their_rows(msgs)
    progress = [i for i, m in enumerate(msgs) if m["type"] == "progress"]
    if interval > 0:
        assert progress == [len(msgs) - 2]
    else:  # at every step: many, the first of them before the first event
        first_event = next(i for i, m in enumerate(msgs) if m["type"] == "event")
        assert len(progress) > 6 and progress[0] < first_event


def collect_binary(ws: WebSocketTestSession) -> tuple[list[dict[str, Any]], list[bytes]]:
    """The JSON messages and the binary frames of a run, in order of arrival."""
    msgs: list[dict[str, Any]] = []
    frames: list[bytes] = []
    while True:
        raw = ws.receive()
        if raw.get("bytes") is not None:
            frames.append(raw["bytes"])
            continue
        m = json.loads(raw["text"])
        assert m["type"] != "rows", "rows must come as binary frames"
        msgs.append(m)
        if m["type"] in ("summary", "error"):
            return msgs, frames


@pytest.mark.parametrize("fmt", ["f64", "f32"])
def test_stream_binary_rows_equal_the_json_rows(client: TestClient, fmt: str) -> None:
    scheme = client.get("/api/examples/case3").json()
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": scheme})
        as_json = collect(ws)
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": scheme, "rows_format": fmt})
        msgs, frames = collect_binary(ws)
    header = msgs[0]
    assert header["type"] == "header" and header["rows_format"] == fmt
    assert header["series"] == as_json[0]["series"]
    assert "rows_format" not in as_json[0]  # a JSON client sees the header it always saw
    assert msgs[-1]["type"] == "summary" and msgs[-1]["status"] == "finished"
    assert frames
    width = 1 + len(header["series"])
    dtype = "<f8" if fmt == "f64" else "<f4"
    got = np.concatenate([np.frombuffer(f, dtype=dtype) for f in frames]).reshape(-1, width)
    time_, series = concatenate(as_json)
    want = np.column_stack(
        [time_] + [[np.nan if v is None else v for v in series[n]] for n in header["series"]]
    )
    assert got.shape == want.shape
    if fmt == "f64":  # the same doubles as the JSON text
        assert np.array_equal(got, want, equal_nan=True)
    else:
        assert np.array_equal(got, want.astype(np.float32), equal_nan=True)
    # the other messages are the same as with JSON rows
    kinds = [m["type"] for m in as_json if m["type"] != "rows"]
    assert [m["type"] for m in msgs] == kinds


def test_rows_frame_marks_what_is_not_finite_as_nan() -> None:
    t = np.array([0.0, 1.0])
    rows = np.array([[1.0, np.inf], [np.nan, 1e300]])
    f64 = np.frombuffer(rows_frame(t, rows, "<f8"), dtype="<f8").reshape(2, 3)
    assert f64[0, 1] == 1.0 and f64[1, 2] == 1e300
    assert np.isnan(f64[0, 2]) and np.isnan(f64[1, 1])
    f32 = np.frombuffer(rows_frame(t, rows, "<f4"), dtype="<f4").reshape(2, 3)
    assert np.isnan(f32[1, 2])  # beyond float32: NaN, not inf
    assert f32[1, 0] == 1.0 and f32[0, 1] == 1.0


def test_stream_stores_run_with_scheme_id(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": CLUTCH, "scheme_id": sid})
        msgs = collect(ws)
    run_id = msgs[-1]["run_id"]
    stored = client.get(f"/api/runs/{run_id}").json()
    time_, series = concatenate(msgs)
    assert stored["time"] == time_ and stored["series"] == series
    assert [r["id"] for r in client.get(f"/api/schemes/{sid}/runs").json()] == [run_id]


def test_stream_cancel(client: TestClient) -> None:
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": long_run()})
        assert ws.receive_json()["type"] == "header"
        first = ws.receive_json()
        assert first["type"] in ("rows", "progress")
        t0 = time.monotonic()
        ws.send_json({"type": "cancel"})
        msgs = collect(ws)
        assert time.monotonic() - t0 < PROMPT
    summary = msgs[-1]
    assert summary["type"] == "summary"
    assert summary["status"] == "stopped"
    assert "cancel" in summary["message"]


def test_stream_disconnect_stops_the_solver(client: TestClient) -> None:
    runner = client.app.state.runner  # type: ignore[attr-defined]
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": long_run()})
        assert ws.receive_json()["type"] == "header"
        ws.receive_json()
        assert runner.active == 1
    deadline = time.monotonic() + 5
    while runner.active and time.monotonic() < deadline:
        time.sleep(0.01)
    assert runner.active == 0


def test_stream_errors(client: TestClient) -> None:
    bad = clutch()
    bad["devices"][0]["links"] = ["J1", "J9"]
    cases: list[Any] = [
        ("not json", None),
        ({"nothing": 1}, None),
        ({"scheme": {"masses": "no"}}, "masses"),
        ({"scheme": bad}, "devices[0]"),
        ({"scheme": CLUTCH, "scheme_id": 12345}, None),
        ({"scheme": clutch(t_end=1e9)}, None),
        ({"scheme": CLUTCH, "rows_format": "f16"}, None),
        ({"scheme": CLUTCH, "rows_format": 32}, None),
    ]
    for first, path in cases:
        with client.websocket_connect("/api/simulate/ws") as ws:
            if isinstance(first, str):
                ws.send_text(first)
            else:
                ws.send_json(first)
            m = ws.receive_json()
            assert m["type"] == "error", first
            assert m["message"]
            if path:
                assert m["diagnostics"] and m["diagnostics"][0]["path"].startswith(path)
            with pytest.raises(WebSocketDisconnect):
                ws.receive_json()


def test_stream_first_chunk_is_fast(client: TestClient) -> None:
    scheme = client.get("/api/examples/case3").json()
    client.post("/api/simulate", json=scheme)  # compile / load the kernels first
    with client.websocket_connect("/api/simulate/ws") as ws:
        t0 = time.monotonic()
        ws.send_json({"scheme": scheme})
        assert ws.receive_json()["type"] == "header"
        while (m := ws.receive_json())["type"] != "rows":
            pass
        latency = time.monotonic() - t0
        collect(ws)
    assert m["time"][0] == 0.0
    assert latency < 0.5  # ~ a few ms here; generous for a loaded CI machine


def test_concurrent_streams_get_their_own_results(make_client) -> None:  # type: ignore[no-untyped-def]
    c = make_client(max_concurrent_runs=2)
    schemes = [clutch(t_end=t) for t in (0.5, 0.8, 1.0)]
    for s, cap in zip(schemes, (150.0, 100.0, 200.0), strict=True):
        s["devices"][0]["capacity"] = cap
    # a longer run (about 0.6 s here) so that the streams really overlap
    for name in ("mzkt7922",):
        if name in examples.example_names():
            schemes.append(examples.load_example(name).to_dict())
    expected = [c.post("/api/simulate", json=s).json() for s in schemes]
    sockets = [c.websocket_connect("/api/simulate/ws") for _ in schemes]
    sessions = [ws.__enter__() for ws in sockets]
    try:
        for ws, s in zip(sessions, schemes, strict=True):
            ws.send_json({"scheme": s})
        results = [collect(ws) for ws in sessions]
    finally:
        for ws in sockets:
            ws.__exit__(None, None, None)
    for msgs, exp in zip(results, expected, strict=True):
        check_order(msgs)
        time_, series = concatenate(msgs)
        assert time_ == exp["time"]
        assert series == exp["series"]
