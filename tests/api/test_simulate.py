import time

from fastapi.testclient import TestClient

import vsdyn
from tests.api.helpers import CLUTCH, clutch, long_run


def test_simulate_matches_the_core(client: TestClient) -> None:
    r = client.post("/api/simulate", json=CLUTCH)
    assert r.status_code == 200
    body = r.json()
    expected = vsdyn.simulate(vsdyn.load_scheme(CLUTCH)).to_dict()
    assert body["time"] == expected["time"]
    assert body["series"] == expected["series"]
    assert body["events"] == expected["events"]
    assert body["status"] == "finished"
    assert "run_id" not in body or body["run_id"] is None
    assert body["events"][0]["device"] == "F1" and body["events"][0]["event"] == "lock"


def test_simulate_invalid_scheme_is_422_with_diagnostics(client: TestClient) -> None:
    s = clutch()
    s["masses"][1]["inertia"] = -1.0
    r = client.post("/api/simulate", json=s)
    assert r.status_code == 422
    assert r.json()["diagnostics"]


def test_simulate_unknown_scheme_id_is_404(client: TestClient) -> None:
    r = client.post("/api/simulate?scheme_id=999", json=CLUTCH)
    assert r.status_code == 404


def test_simulate_stores_run_when_scheme_id_given(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    r = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH)
    assert r.status_code == 200
    body = r.json()
    run_id = body["run_id"]
    stored = client.get(f"/api/runs/{run_id}").json()
    assert stored["series"] == body["series"] and stored["time"] == body["time"]
    assert stored["scheme_id"] == sid


def test_compiling_before_the_first_step_is_not_counted_against_the_wall_time(
    make_client,
    monkeypatch,  # type: ignore[no-untyped-def]
) -> None:
    # the first run after a start may compile the kernel (numba, ~100 s with a cold cache)
    # inside vsdyn.simulate, before it steps: stand-in, a 0.6 s pause there against a limit
    # of 0.5 s (the request's checks do count: in threads here, a few ms)
    real = vsdyn.simulate

    def slow_start(*args, **kwargs):  # type: ignore[no-untyped-def]
        time.sleep(0.6)
        return real(*args, **kwargs)

    monkeypatch.setattr(vsdyn, "simulate", slow_start)
    c = make_client(max_wall_time=0.5, check_workers="thread")
    r = c.post("/api/simulate", json=clutch())
    assert r.status_code == 200 and r.json()["status"] == "finished", r.json()


def test_wall_time_limit_stops_the_run(make_client) -> None:  # type: ignore[no-untyped-def]
    c = make_client(max_wall_time=0.3)
    t0 = time.monotonic()
    r = c.post("/api/simulate", json=long_run())
    elapsed = time.monotonic() - t0
    assert r.status_code == 200
    body = r.json()
    assert body["status"] == "stopped"
    assert "wall-time limit" in body["message"] and "VSDYN_MAX_WALL_TIME" in body["message"]
    assert elapsed < 10  # the limit is checked after each solver step (and after any JIT load)
    assert body["time"] and body["time"][-1] < 1000
