"""Configured limits: 413 for the body size, 422 naming the limit for everything else."""

from __future__ import annotations

import copy
import json

import pytest
from fastapi.testclient import TestClient

from tests.api.helpers import CLUTCH, PROMPT, clutch


def many_masses(n: int) -> dict:  # type: ignore[type-arg]
    s = copy.deepcopy(CLUTCH)
    s["masses"] += [{"id": f"M{i}", "inertia": 1.0} for i in range(n)]
    return s


def test_oversize_body_is_413(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_request_bytes=2000)
    big = clutch()
    big["description"] = "x" * 5000
    r = c.post("/api/validate", json=big)
    assert r.status_code == 413
    assert "VSDYN_MAX_REQUEST_BYTES" in r.json()["detail"]
    # also without a Content-Length header (chunked upload)
    body = json.dumps(big).encode()
    r = c.post(
        "/api/simulate",
        content=iter([body[:1000], body[1000:]]),
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 413
    assert c.post("/api/validate", json=CLUTCH).status_code == 200


@pytest.mark.parametrize("route", ["/api/validate", "/api/srm", "/api/simulate"])
def test_count_limits_are_422(make_client, route: str) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_masses=5, max_devices=0)
    r = c.post(route, json=many_masses(10))
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert "limit" in detail and ("VSDYN_MAX_MASSES" in detail or "VSDYN_MAX_DEVICES" in detail)


def test_mass_and_device_limits(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_masses=5)
    r = c.post("/api/simulate", json=many_masses(10))
    assert r.status_code == 422
    assert r.json()["detail"].startswith("masses: 12 masses exceed the limit of 5")
    c = make_client(max_devices=0)
    r = c.post("/api/schemes", json={"name": "x", "scheme": CLUTCH})
    assert r.status_code == 422 and "VSDYN_MAX_DEVICES" in r.json()["detail"]


def test_output_points_and_t_end_limits(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_output_points=1000, max_t_end=10.0)
    r = c.post("/api/simulate", json=clutch(output_interval=1e-4))
    assert r.status_code == 422
    d = r.json()["detail"]
    assert d.startswith("simulation.output_interval") and "VSDYN_MAX_OUTPUT_POINTS" in d
    r = c.post("/api/simulate", json=clutch(t_end=100.0, output_interval=0.5))
    assert r.status_code == 422
    assert (
        r.json()["detail"].startswith("simulation.t_end")
        and "VSDYN_MAX_T_END" in (r.json()["detail"])
    )
    # default output interval t_end/1000 gives 1001 points
    r = c.post("/api/simulate", json={**clutch(), "simulation": {"t_end": 1.0}})
    assert r.status_code == 422
    assert c.post("/api/simulate", json=clutch(output_interval=0.01)).status_code == 200


def test_limits_apply_to_the_stream(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(max_request_bytes=2000, max_masses=5)
    big = clutch()
    big["description"] = "x" * 5000
    for first in ({"scheme": big}, {"scheme": many_masses(10)}):
        with c.websocket_connect("/api/simulate/ws") as ws:
            ws.send_json(first)
            m = ws.receive_json()
            assert m["type"] == "error"
            assert "VSDYN_MAX_" in m["message"]


def test_server_keeps_answering_during_runs(make_client) -> None:  # type: ignore[no-untyped-def]
    """While the worker threads are busy, other requests are still answered at once."""
    import time

    from tests.api.helpers import long_run

    c: TestClient = make_client(max_concurrent_runs=1)
    with c.websocket_connect("/api/simulate/ws") as ws:
        ws.send_json({"scheme": long_run()})
        assert ws.receive_json()["type"] == "header"
        ws.receive_json()
        t0 = time.monotonic()
        assert c.get("/api/health").status_code == 200
        assert c.post("/api/validate", json=CLUTCH).status_code == 200
        assert time.monotonic() - t0 < PROMPT
        ws.send_json({"type": "cancel"})
        while ws.receive_json()["type"] != "summary":
            pass
