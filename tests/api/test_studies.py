"""/api/studies: create, progress, cancel, results as JSON and CSV, a variant's full run,
delete; stored in SQLite and resumed after a restart."""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

import vsdyn
from tests.api.helpers import clutch
from vsdyn.api.storage import Storage
from vsdyn.api.study_storage import StudyStore

TORQUE_SCHEME: dict[str, Any] = {
    "format": "vsdyn.scheme/1",
    "name": "one mass",
    "masses": [{"id": "J1", "inertia": 2.0, "omega0": 1.0}],
    "devices": [],
    "loads": [{"id": "T", "kind": "torque", "mass": "J1", "torque": 1.0}],
    "simulation": {"t_end": 1.0, "output_interval": 0.01},
}


def torque_study(values: list[float]) -> dict[str, Any]:
    return {
        "format": "vsdyn.study/1",
        "name": "torque sweep",
        "scheme": TORQUE_SCHEME,
        "parameters": [{"ref": "T.torque", "values": values}],
        "figures": [{"kind": "final_speed", "mass": "J1"}],
    }


def mzkt_study(n: int) -> dict[str, Any]:
    return {
        "format": "vsdyn.study/1",
        "name": "MZKT F2 capacity",
        "scheme": vsdyn.load_scheme("mzkt7922").to_dict(),
        "parameters": [{"ref": "F2.capacity", "range": {"start": 2500, "stop": 4500, "num": n}}],
        "figures": [{"kind": "shift_duration", "release": "F1", "apply": "F2"}],
    }


def wait_for(client: TestClient, sid: int, test: Callable[[dict[str, Any]], bool]) -> Any:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        info = client.get(f"/api/studies/{sid}").json()
        if test(info):
            return info
        time.sleep(0.05)
    raise AssertionError(f"study {sid} never got there: {info}")


def test_create_run_and_download(make_client: Callable[..., TestClient]) -> None:
    client = make_client(study_workers=1)
    r = client.post("/api/studies", json=torque_study([0.0, 2.0, 4.0]))
    assert r.status_code == 201, r.text
    created = r.json()
    assert set(created) >= {"id", "status", "total", "done", "created"}
    assert created["total"] == 3 and created["status"] in ("queued", "running", "done")
    sid = created["id"]
    info = wait_for(client, sid, lambda i: i["status"] == "done")
    assert info["done"] == 3 and info["failed"] == 0 and info["error"] is None
    assert info["columns"] == ["T.torque", "final_speed.J1"]
    assert info["scheme_format"] == "vsdyn.scheme/1" and info["vsdyn_version"]

    res = client.get(f"/api/studies/{sid}/results").json()
    assert res["columns"] == ["T.torque", "final_speed.J1"] and res["failed"] == []
    # w(1) = w0 + T t / J = 1 + T / 2
    assert [r[0] for r in res["rows"]] == [0.0, 2.0, 4.0]
    for t, w in res["rows"]:
        assert abs(w - (1 + t / 2)) < 1e-12

    c = client.get(f"/api/studies/{sid}/results.csv")
    assert c.status_code == 200 and c.headers["content-type"].startswith("text/csv")
    assert "attachment" in c.headers["content-disposition"]
    rows = list(csv.reader(io.StringIO(c.text)))
    assert rows[0] == ["index", "T.torque", "final_speed.J1", "error"]
    assert [float(x[2]) for x in rows[1:]] == [r[1] for r in res["rows"]]

    assert [s["id"] for s in client.get("/api/studies").json()] == [sid]

    # a variant's full run is the same as POST /api/simulate of that variant
    run = client.get(f"/api/studies/{sid}/runs/2")
    assert run.status_code == 200, run.text
    variant = {**TORQUE_SCHEME, "loads": [{**TORQUE_SCHEME["loads"][0], "torque": 4.0}]}
    single = client.post("/api/simulate", json=variant).json()
    assert run.json()["series"] == single["series"] and run.json()["time"] == single["time"]
    assert client.get(f"/api/studies/{sid}/runs/3").status_code == 404

    assert client.delete(f"/api/studies/{sid}").status_code == 204
    assert client.get(f"/api/studies/{sid}").status_code == 404
    assert client.get(f"/api/studies/{sid}/results").status_code == 404


def test_progress_and_cancel(make_client: Callable[..., TestClient]) -> None:
    client = make_client(study_workers=2)  # local worker processes, as the service runs them
    sid = client.post("/api/studies", json=mzkt_study(400)).json()["id"]
    seen = wait_for(client, sid, lambda i: i["status"] == "running" and i["done"] > 0)
    assert 0 < seen["done"] < 400
    r = client.post(f"/api/studies/{sid}/cancel")
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    time.sleep(2.0)  # chunks that were running when it was cancelled may still report
    after = client.get(f"/api/studies/{sid}").json()
    time.sleep(1.0)
    assert client.get(f"/api/studies/{sid}").json()["done"] == after["done"] < 400
    assert after["status"] == "cancelled"
    res = client.get(f"/api/studies/{sid}/results").json()
    assert res["status"] == "cancelled" and len(res["rows"]) == 400
    done = [r for r in res["rows"] if r[1] is not None]
    assert len(done) == after["done"]
    # the shift gets shorter with more capacity (the apply clutch closes the slip faster)
    done.sort()
    assert all(b[1] < a[1] for a, b in zip(done, done[1:], strict=False) if b[0] > a[0])
    # cancelling a finished or cancelled study changes nothing
    assert client.post(f"/api/studies/{sid}/cancel").json()["status"] == "cancelled"


def test_bad_studies_are_422_naming_the_place(make_client: Callable[..., TestClient]) -> None:
    client = make_client(study_workers=1, max_study_runs=10)
    cases: list[tuple[dict[str, Any], str]] = [
        ({**torque_study([1.0]), "parameters": [{"ref": "T.grip", "values": [1.0]}]},
         "parameters[0].ref: 'T.grip'"),
        ({**torque_study([1.0]), "figures": [{"kind": "final_speed", "mass": "J9"}]},
         "figures[0].mass: no mass 'J9'"),
        ({**torque_study([1.0]), "parameters": [{"ref": "J1.inertia", "values": [-1.0]}]},
         "'J1.inertia' must be > 0"),
        (torque_study([float(i) for i in range(11)]),
         "11 variants exceed the limit of 10 (VSDYN_MAX_STUDY_RUNS)"),
        ({**torque_study([1.0]), "parameters": [{"ref": "simulation.t_end", "values": [1e9]}]},
         "VSDYN_MAX_T_END"),
        ({**torque_study([1.0]), "design": "zap"}, "design"),
    ]  # fmt: skip
    for body, message in cases:
        r = client.post("/api/studies", json=body)
        assert r.status_code == 422, (body, r.text)
        assert message in r.json()["message"], r.json()
    # an invalid scheme: 422 with the scheme's diagnostics
    bad = clutch()
    bad["devices"][0]["links"] = ["J1", "J9"]
    r = client.post("/api/studies", json={**torque_study([1.0]), "scheme": bad})
    assert r.status_code == 422
    assert any(d["device"] == "F1" for d in r.json()["diagnostics"])
    assert client.get("/api/studies").json() == []


def test_unreachable_scheduler_fails_the_study(make_client: Callable[..., TestClient]) -> None:
    client = make_client(dask_scheduler="tcp://127.0.0.1:9")
    sid = client.post("/api/studies", json=torque_study([1.0])).json()["id"]
    info = wait_for(client, sid, lambda i: i["status"] == "failed")
    assert "cannot reach the Dask scheduler tcp://127.0.0.1:9" in info["error"]


def test_an_unfinished_study_is_resumed_after_a_restart(
    make_client: Callable[..., TestClient], tmp_path: Path
) -> None:
    first = make_client(study_workers=1)
    sid = first.post("/api/studies", json=mzkt_study(200)).json()["id"]
    wait_for(first, sid, lambda i: i["done"] > 0)
    first.__exit__(None, None, None)  # the service stops in the middle of the study
    storage = Storage(tmp_path / "vsdyn.sqlite3")  # what the database file holds now
    left = StudyStore(storage).get(sid)
    storage.close()
    assert left.status == "running" and 0 < left.done < 200
    second = make_client(study_workers=1)
    info = wait_for(second, sid, lambda i: i["status"] == "done")
    assert info["done"] == 200 and info["failed"] == 0
    rows = second.get(f"/api/studies/{sid}/results").json()["rows"]
    assert all(r[1] is not None for r in rows)


def test_the_service_on_a_dask_cluster_gives_the_local_results(
    make_client: Callable[..., TestClient], tmp_path: Path
) -> None:
    # VSDYN_DASK_SCHEDULER: a real scheduler and two worker processes on 127.0.0.1
    import signal

    import distributed

    def fail(signum: int, frame: Any) -> None:
        raise TimeoutError("the Dask service test took longer than 240 s")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(240)
    try:
        local = make_client(study_workers=1)
        doc = mzkt_study(6)
        sid = local.post("/api/studies", json=doc).json()["id"]
        wait_for(local, sid, lambda i: i["status"] == "done")
        want = local.get(f"/api/studies/{sid}/results").json()
        with distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster:
            remote = make_client(
                dask_scheduler=cluster.scheduler_address, db_path=tmp_path / "remote.sqlite3"
            )
            rid = remote.post("/api/studies", json=doc).json()["id"]
            wait_for(remote, rid, lambda i: i["status"] == "done")
            got = remote.get(f"/api/studies/{rid}/results").json()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    assert got["rows"] == want["rows"] and got["failed"] == want["failed"] == []


def test_a_failed_variant_is_listed_and_its_run_is_422(
    make_client: Callable[..., TestClient],
) -> None:
    client = make_client(study_workers=1)
    # output_interval 2 > t_end 1 breaks a rule of two fields in variant 1 only
    doc = {
        **torque_study([0.0]),
        "parameters": [{"ref": "simulation.output_interval", "values": [0.5, 2.0]}],
    }
    sid = client.post("/api/studies", json=doc).json()["id"]
    info = wait_for(client, sid, lambda i: i["status"] == "done")
    assert info["done"] == 2 and info["failed"] == 1
    res = client.get(f"/api/studies/{sid}/results").json()
    assert [f["index"] for f in res["failed"]] == [1]
    assert "output_interval must not exceed t_end" in res["failed"][0]["error"]
    assert res["rows"][1] == [2.0, None]
    r = client.get(f"/api/studies/{sid}/runs/1")
    assert r.status_code == 422 and "output_interval" in r.json()["message"]
    assert client.get(f"/api/studies/{sid}/runs/0").status_code == 200
    csv_rows = list(csv.reader(io.StringIO(client.get(f"/api/studies/{sid}/results.csv").text)))
    assert csv_rows[2][:3] == ["1", "2.0", ""] and "output_interval" in csv_rows[2][3]


def test_delete_a_running_study(make_client: Callable[..., TestClient]) -> None:
    client = make_client(study_workers=1)
    sid = client.post("/api/studies", json=mzkt_study(400)).json()["id"]
    wait_for(client, sid, lambda i: i["status"] == "running" and i["done"] > 0)
    assert client.delete(f"/api/studies/{sid}").status_code == 204
    assert client.get(f"/api/studies/{sid}").status_code == 404
    assert client.delete(f"/api/studies/{sid}").status_code == 404
    # the service goes on: the next study runs
    nid = client.post("/api/studies", json=torque_study([1.0])).json()["id"]
    assert wait_for(client, nid, lambda i: i["status"] == "done")["done"] == 1


def test_points_that_finish_after_a_cancel_are_dropped(tmp_path: Path) -> None:
    # a worker's chunk that ends after the cancel must not change what the cancelled study
    # shows (its count was given to the client with the cancel): seen as an e2e test that
    # failed now and then ("cancelled: 12 of 60" in the page, 14 in the results)
    storage = Storage(tmp_path / "studies.sqlite3")
    store = StudyStore(storage)
    sid = store.create({"name": "s"}, 4, ["a", "b"]).id
    assert store.set_status(sid, "running", None, ("queued",))
    assert store.add_points(sid, [(0, [1.0], None), (1, [2.0], None)])
    assert store.set_status(sid, "cancelled", None, ("queued", "running"))
    assert not store.add_points(sid, [(2, [3.0], None)])
    info = store.get(sid)
    assert info.status == "cancelled" and info.done == 2
    assert sorted(store.points(sid)) == [0, 1]
    storage.close()
