"""/api/schemes: create, list, read, versioned update (409), delete; restart; atomic writes."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

from fastapi.testclient import TestClient

from tests.api.helpers import CLUTCH, clutch


def test_crud_and_versions(client: TestClient) -> None:
    r = client.post("/api/schemes", json={"name": "first", "scheme": CLUTCH})
    assert r.status_code == 201
    rec = r.json()
    assert rec["version"] == 1 and rec["name"] == "first"
    assert rec["scheme"]["masses"][0]["id"] == "J1"
    assert rec["created"] == rec["updated"]
    sid = rec["id"]

    listed = client.get("/api/schemes").json()
    assert [(s["id"], s["name"], s["version"]) for s in listed] == [(sid, "first", 1)]
    assert "scheme" not in listed[0]

    assert client.get(f"/api/schemes/{sid}").json() == rec

    r = client.put(
        f"/api/schemes/{sid}", json={"name": "second", "scheme": clutch(t_end=2.0), "version": 1}
    )
    assert r.status_code == 200
    upd = r.json()
    assert upd["version"] == 2 and upd["name"] == "second"
    assert upd["scheme"]["simulation"]["t_end"] == 2.0
    assert upd["updated"] >= upd["created"]

    # a client still holding version 1 is refused, and nothing changes
    r = client.put(f"/api/schemes/{sid}", json={"name": "stale", "scheme": CLUTCH, "version": 1})
    assert r.status_code == 409
    assert "version is 2" in r.json()["detail"]
    assert client.get(f"/api/schemes/{sid}").json() == upd

    r = client.delete(f"/api/schemes/{sid}")
    assert r.status_code == 204 and r.content == b""
    assert client.get(f"/api/schemes/{sid}").status_code == 404
    assert client.delete(f"/api/schemes/{sid}").status_code == 404
    assert client.get("/api/schemes").json() == []


def test_errors(client: TestClient) -> None:
    assert client.get("/api/schemes/77").status_code == 404
    assert client.get("/api/schemes/77/runs").status_code == 404
    r = client.put("/api/schemes/77", json={"name": "x", "scheme": CLUTCH, "version": 1})
    assert r.status_code == 404
    assert client.post("/api/schemes", json={"name": "", "scheme": CLUTCH}).status_code == 422
    r = client.post("/api/schemes", json={"name": "x", "scheme": {"masses": 3}})
    assert r.status_code == 422
    assert r.json()["detail"][0]["path"].startswith("scheme.")
    assert client.get("/api/schemes/abc").status_code == 422


def test_delete_removes_runs(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    run_id = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH).json()["run_id"]
    assert client.get(f"/api/runs/{run_id}").status_code == 200
    client.delete(f"/api/schemes/{sid}")
    assert client.get(f"/api/runs/{run_id}").status_code == 404


def test_persistence_across_restart(make_client, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    db = tmp_path / "shared.sqlite3"
    a = make_client(db_path=db)
    rec = a.post("/api/schemes", json={"name": "kept", "scheme": CLUTCH}).json()
    rec = a.put(
        f"/api/schemes/{rec['id']}", json={"name": "kept2", "scheme": CLUTCH, "version": 1}
    ).json()
    run = a.post(f"/api/simulate?scheme_id={rec['id']}", json=CLUTCH).json()
    a.__exit__(None, None, None)  # shut the first app down (lifespan end disposes the engine)

    b = make_client(db_path=db)
    assert b.get(f"/api/schemes/{rec['id']}").json() == rec
    runs = b.get(f"/api/schemes/{rec['id']}/runs").json()
    assert [r["id"] for r in runs] == [run["run_id"]]
    stored = b.get(f"/api/runs/{run['run_id']}").json()
    assert stored["series"] == run["series"] and stored["time"] == run["time"]


def test_interrupted_write_leaves_previous_version(make_client, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A process killed in the middle of an update transaction changes nothing."""
    db = tmp_path / "crash.sqlite3"
    a = make_client(db_path=db)
    rec = a.post("/api/schemes", json={"name": "before", "scheme": CLUTCH}).json()
    backend = Path(__file__).resolve().parents[2] / "backend"
    code = textwrap.dedent(
        f"""
        import os, sys
        sys.path.insert(0, {str(backend)!r})
        from sqlalchemy import update
        from vsdyn.api.storage import SchemeRow, Storage
        st = Storage({str(db)!r})
        with st._tx() as s:
            s.execute(update(SchemeRow).where(SchemeRow.id == {rec["id"]})
                      .values(name="half-written", scheme_json="{{", version=99))
            s.flush()
            os._exit(3)  # dies before the commit
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], timeout=60)
    assert proc.returncode == 3
    assert a.get(f"/api/schemes/{rec['id']}").json() == rec
    b = make_client(db_path=db)
    assert b.get(f"/api/schemes/{rec['id']}").json() == rec


def test_sliders_are_stored_and_given_back(client: TestClient) -> None:
    """The optional `sliders` field of vsdyn.scheme/1 round-trips through the API; a slider of
    a parameter that does not exist is refused naming it."""
    s = clutch()
    s["sliders"] = [{"ref": "F1.capacity", "min": 50.0, "max": 300.0, "step": 5.0}]
    rec = client.post("/api/schemes", json={"name": "with sliders", "scheme": s}).json()
    assert client.get(f"/api/schemes/{rec['id']}").json()["scheme"]["sliders"] == s["sliders"]
    assert client.post("/api/validate", json=s).json()["valid"] is True

    s["sliders"] = [{"ref": "F7.capacity", "min": 50.0, "max": 300.0}]
    r = client.post("/api/validate", json=s)
    assert r.status_code == 422
    assert "sliders[0].ref 'F7.capacity': no mass, device or load" in r.text
