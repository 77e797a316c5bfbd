"""Issue 12.2-12.5 and 12.8: bounded pre-solver work, bounded queues, bounded results,
the scheme list without the scheme JSON, runs stored only for the stored version."""

from __future__ import annotations

import asyncio
import copy
import sqlite3
import time
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.api.helpers import CLUTCH, PROMPT, clutch, long_run
from vsdyn.api.checks import shared_pool


def slow_scheme(n: int = 500) -> dict[str, Any]:
    """At the documented size limits (500 masses, 499 gears, 501 clutches): the core's rank
    checks take over a minute on it."""
    masses = [{"id": f"J{i}", "inertia": 1.0} for i in range(n)]
    devices: list[dict[str, Any]] = [
        {"id": f"G{i}", "kind": "gear", "links": [f"J{i}", f"J{i + 1}"], "ratio": 1.5}
        for i in range(n - 1)
    ]
    devices += [
        {
            "id": f"F{i}",
            "kind": "clutch",
            "links": [f"J{i % n}", f"J{(i + 7) % n}"],
            "capacity": 100.0,
            "engagement": 1.0,
        }
        for i in range(n + 1)
    ]
    return {**CLUTCH, "masses": masses, "devices": devices, "loads": []}


def test_links_per_device_and_in_all_are_limited(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client()
    s = clutch()
    s["devices"][0]["links"] = ["J1", "J2"] * 20_000  # 40 000 links took 18 s to validate
    for route in ("/api/validate", "/api/simulate", "/api/srm", "/api/schemes"):
        body = {"name": "x", "scheme": s} if route == "/api/schemes" else s
        t0 = time.monotonic()
        r = c.post(route, json=body)
        assert r.status_code == 422, route
        assert "VSDYN_MAX_LINKS_PER_DEVICE" in r.json()["message"]
        assert "devices[0].links" in r.json()["message"]
        assert time.monotonic() - t0 < PROMPT
    c = make_client(max_links=3)
    s = clutch()
    s["devices"].append({"id": "F2", "kind": "clutch", "links": ["J1", "J2"], "capacity": 1.0})
    r = c.post("/api/validate", json=s)
    assert r.status_code == 422 and "VSDYN_MAX_LINKS" in r.json()["message"]


def _wait_for_worker(worker: Any) -> Any:
    deadline = time.monotonic() + 10
    while (proc := worker.process) is None and time.monotonic() < deadline:
        time.sleep(0.01)  # being started again after a kill
    assert proc is not None and proc.is_alive()
    return proc


def test_check_time_budget_kills_the_work(make_client) -> None:  # type: ignore[no-untyped-def]
    """A check past VSDYN_MAX_CHECK_TIME is answered 422 at the budget and its worker process
    is killed (then replaced), so the next request has a slot at once. A check that sleeps
    30 s stands for any slow one, whatever the core's speed."""
    from vsdyn.api.runner import LimitExceeded

    c: TestClient = make_client(max_check_time=1.0, max_concurrent_checks=1)
    runner = c.app.state.runner  # type: ignore[attr-defined]
    pool = shared_pool(1)
    c.post("/api/validate", json=CLUTCH)  # the worker is started (and imports vsdyn)
    worker = pool.workers[0]
    started = worker.started
    for _ in range(2):
        proc = _wait_for_worker(worker)
        t0 = time.monotonic()
        with pytest.raises(LimitExceeded, match="VSDYN_MAX_CHECK_TIME"):
            c.portal.call(runner.check, "a slow check", "sleep", 30.0)  # type: ignore[union-attr]
        # answered at the 1 s budget, far before the 30 s sleep ends (the slack is for a
        # loaded machine: this failed once at 2.5 s while four test suites ran)
        assert time.monotonic() - t0 < PROMPT
        assert not proc.is_alive()  # killed: it burns no more CPU
    t0 = time.monotonic()
    assert c.post("/api/validate", json=CLUTCH).json()["valid"]
    assert time.monotonic() - t0 < PROMPT
    assert worker.started == started + 2  # a new process after each kill


def test_routes_answer_within_the_check_budget(make_client) -> None:  # type: ignore[no-untyped-def]
    """A scheme at the documented size limits: every route answers within about the budget
    (the core's checks took 82 s on it here; 422 naming VSDYN_MAX_CHECK_TIME then)."""
    c: TestClient = make_client(max_check_time=1.0, max_concurrent_checks=1)
    worker = shared_pool(1).workers[0]
    c.post("/api/validate", json=CLUTCH)
    body = slow_scheme()
    gears = {"scheme": body, "input": "J0", "output": "J499"}
    for route, payload in [
        ("/api/validate", body),
        ("/api/simulate", body),
        ("/api/srm", body),
        ("/api/gears", gears),
    ]:
        proc = _wait_for_worker(worker)
        t0 = time.monotonic()
        r = c.post(route, json=payload)
        took = time.monotonic() - t0
        assert r.status_code in (200, 422), (route, r.text)
        assert took < 3.0, (route, took)
        if "VSDYN_MAX_CHECK_TIME" in r.text:
            assert not proc.is_alive()


def test_thread_checks_keep_their_slot_until_done(make_client, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """With VSDYN_CHECK_WORKERS=thread the answer still comes at the budget, and the
    abandoned thread keeps its slot: no more checks run at once than the setting allows."""
    from vsdyn.api import checks

    real = checks.outcome

    def slow(name: str, args: tuple[Any, ...]) -> tuple[str, Any]:
        time.sleep(1.5)
        return real(name, args)

    monkeypatch.setattr(checks, "outcome", slow)
    c: TestClient = make_client(
        check_workers="thread", max_check_time=0.3, max_concurrent_checks=1, max_queued_checks=0
    )
    r = c.post("/api/validate", json=CLUTCH)
    assert r.status_code == 422 and "VSDYN_MAX_CHECK_TIME" in r.json()["message"]
    r = c.post("/api/validate", json=CLUTCH)  # the first thread still runs: no slot, no queue
    assert r.status_code == 503 and "VSDYN_MAX_QUEUED_CHECKS" in r.json()["message"]
    assert int(r.headers["retry-after"]) >= 1
    # refused before its body is read: not even parsed (else this would be a 422)
    r = c.post("/api/validate", content=b"not json", headers={"content-type": "application/json"})
    assert r.status_code == 503
    time.sleep(1.6)
    monkeypatch.setattr(checks, "outcome", real)
    assert c.post("/api/validate", json=CLUTCH).status_code == 200


def test_full_run_queue_is_503_with_retry_after(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_concurrent_runs=1, max_queued_runs=0)
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": long_run()})
        assert ws.receive_json()["type"] == "header"
        ws.receive_json()
        t0 = time.monotonic()
        r = c.post("/api/simulate", json=CLUTCH)
        assert time.monotonic() - t0 < PROMPT
        assert r.status_code == 503
        assert "VSDYN_MAX_QUEUED_RUNS" in r.json()["message"]
        assert int(r.headers["retry-after"]) >= 1
        with c.websocket_connect("/api/simulate/ws") as ws2:
            ws2.send_json({"scheme": CLUTCH})
            while (m := ws2.receive_json())["type"] not in ("error", "summary"):
                pass
            assert m["type"] == "error" and "VSDYN_MAX_QUEUED_RUNS" in m["message"]
        assert c.get("/api/health").status_code == 200
        ws.send_json({"type": "cancel"})
        while ws.receive_json()["type"] != "summary":
            pass
    assert c.post("/api/simulate", json=CLUTCH).status_code == 200


def test_queue_timeout_is_503(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_concurrent_runs=1, max_queued_runs=4, queue_timeout=0.5)
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": long_run()})
        assert ws.receive_json()["type"] == "header"
        ws.receive_json()
        t0 = time.monotonic()
        r = c.post("/api/simulate", json=CLUTCH)
        assert r.status_code == 503 and "VSDYN_QUEUE_TIMEOUT" in r.json()["message"]
        assert 0.4 < time.monotonic() - t0 < PROMPT
        ws.send_json({"type": "cancel"})
        while ws.receive_json()["type"] != "summary":
            pass


def test_result_size_is_limited(make_client) -> None:  # type: ignore[no-untyped-def]
    """A small request must not make a result of hundreds of MB: refused before the run."""
    c: TestClient = make_client(max_result_values=10_000, max_stream_values=100_000)
    big = clutch(t_end=1.0, output_interval=0.0001)  # 10 001 points x 8 columns
    r = c.post("/api/simulate", json=big)
    assert r.status_code == 422 and "VSDYN_MAX_RESULT_VALUES" in r.json()["message"]
    # the stream sends it in bounded pieces: a larger limit, but a limit
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": clutch(t_end=1.0, output_interval=0.00001)})
        m = ws.receive_json()
        assert m["type"] == "error" and "VSDYN_MAX_STREAM_VALUES" in m["message"]
    # streamed, but too large to be stored as a run: run, not stored, said so
    sid = c.post("/api/schemes", json={"name": "big", "scheme": big}).json()["id"]
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": big, "scheme_id": sid})
        while (m := ws.receive_json())["type"] not in ("summary", "error"):
            pass
        assert m["type"] == "summary" and "VSDYN_MAX_RESULT_VALUES" in m["message"]
        assert "run_id" not in m
    assert c.get(f"/api/schemes/{sid}/runs").json() == []
    assert c.post("/api/simulate", json=clutch(output_interval=0.01)).status_code == 200


def test_health_is_async(client: TestClient) -> None:
    """Answered on the event loop: never queued behind busy worker threads."""
    from vsdyn.api.routes import health

    assert asyncio.iscoroutinefunction(health.health)
    assert client.get("/api/health").status_code == 200


def test_scheme_list_reads_no_scheme_json(make_client, tmp_path) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client()
    ids = [
        c.post("/api/schemes", json={"name": f"s{i}", "scheme": CLUTCH}).json()["id"]
        for i in range(3)
    ]
    # damage the stored JSON: a list that parsed every scheme would fail
    with sqlite3.connect(tmp_path / "vsdyn.sqlite3") as db:
        db.execute("UPDATE schemes SET scheme_json = 'not json'")
    r = c.get("/api/schemes")
    assert r.status_code == 200
    assert [s["id"] for s in r.json()] == ids
    assert set(r.json()[0]) == {"id", "name", "version", "created", "updated"}


def test_scheme_id_stores_only_the_stored_version(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    other = copy.deepcopy(CLUTCH)
    other["devices"][0]["capacity"] = 99.0
    r = client.post(f"/api/simulate?scheme_id={sid}", json=other)
    assert r.status_code == 409
    assert f"scheme_id={sid}" in r.json()["message"] and "version 1" in r.json()["message"]
    # the stream (the editor runs unsaved edits of a saved scheme) runs it but stores nothing
    with client.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": other, "scheme_id": sid})
        while (m := ws.receive_json())["type"] not in ("summary", "error"):
            pass
        assert m["type"] == "summary" and m["status"] == "finished"
        assert "run_id" not in m and "not stored" in m["message"]
        assert f"scheme_id={sid}" in m["message"]
    assert client.get(f"/api/schemes/{sid}/runs").json() == []
    # the stored version itself is stored, with its version number
    r = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH)
    assert r.status_code == 200 and r.json()["run_id"]
    client.put(f"/api/schemes/{sid}", json={"name": "c", "scheme": other, "version": 1})
    assert client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH).status_code == 409
    r = client.post(f"/api/simulate?scheme_id={sid}", json=other)
    assert r.status_code == 200
    runs = client.get(f"/api/schemes/{sid}/runs").json()
    assert [x["scheme_version"] for x in runs] == [1, 2]


def test_scheme_changed_during_the_run_is_not_stored(client: TestClient, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from vsdyn.api.runner import Runner

    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    real = Runner.run_sync

    def run_and_save(self: Runner, *a: Any, **kw: Any) -> Any:
        out = real(self, *a, **kw)
        client.put(f"/api/schemes/{sid}", json={"name": "v2", "scheme": CLUTCH, "version": 1})
        return out

    monkeypatch.setattr(Runner, "run_sync", run_and_save)
    r = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH)
    assert r.status_code == 200 and r.json().get("run_id") is None
    assert "not stored" in r.json()["message"]
    assert client.get(f"/api/schemes/{sid}/runs").json() == []


def test_encoded_result_equals_result_data() -> None:
    """The POST answer is built series by series; it is the same JSON as result_data."""
    import json

    import numpy as np

    import vsdyn
    from vsdyn.api.routes.simulate import encode_result, result_data

    result = vsdyn.simulate(vsdyn.load_scheme(clutch(t_end=0.2)))
    name = next(iter(result.series))
    result.series[name] = np.array(result.series[name], dtype=float)
    result.series[name][1] = np.nan
    result.series[name][2] = np.inf
    result.summary["bad"] = float("nan")
    data = json.loads(encode_result(result))
    assert data == json.loads(json.dumps(result_data(result)))
    assert data["series"][name][1] is None and data["series"][name][2] is None
    assert data["summary"]["bad"] is None
