import csv
import io
import math

from fastapi.testclient import TestClient

import vsdyn
from tests.api.helpers import CLUTCH


def test_run_json_and_csv(client: TestClient, tmp_path) -> None:  # type: ignore[no-untyped-def]
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    post = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH).json()
    run_id = post["run_id"]

    runs = client.get(f"/api/schemes/{sid}/runs").json()
    assert len(runs) == 1
    info = runs[0]
    assert {"id", "scheme_id", "created", "status", "summary"} <= set(info)
    assert info["id"] == run_id and info["scheme_id"] == sid and info["status"] == "finished"
    assert info["summary"] == post["summary"]

    stored = client.get(f"/api/runs/{run_id}").json()
    for key in ("time", "series", "events", "summary", "status", "message"):
        assert stored[key] == post[key], key

    r = client.get(f"/api/runs/{run_id}.csv")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == ["time", *post["series"]]
    assert len(rows) == len(post["time"]) + 1
    assert [float(v) for v in rows[1]][0] == post["time"][0]

    # the same text as Result.to_csv
    result = vsdyn.simulate(vsdyn.load_scheme(CLUTCH))
    result.to_csv(tmp_path / "r.csv")
    expected = (tmp_path / "r.csv").read_text(encoding="utf-8")
    got = [[float(v) for v in row] for row in rows[1:]]
    want = [[float(v) for v in row.split(",")] for row in expected.splitlines()[1:]]
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert all(
            math.isclose(a, b, rel_tol=0, abs_tol=0) or (a != a and b != b)
            for a, b in zip(g, w, strict=True)
        )


def test_runs_are_stored_compressed(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "c", "scheme": CLUTCH}).json()["id"]
    run_id = client.post(f"/api/simulate?scheme_id={sid}", json=CLUTCH).json()["run_id"]
    storage = client.app.state.storage  # type: ignore[attr-defined]
    from vsdyn.api.storage import RunRow

    with storage._tx() as s:
        blob = s.get(RunRow, run_id).result_zlib
    assert blob[:1] == b"x"  # a zlib stream
    assert len(blob) < len(client.get(f"/api/runs/{run_id}").content) / 2


def test_unknown_run_is_404(client: TestClient) -> None:
    assert client.get("/api/runs/4242").status_code == 404
    assert client.get("/api/runs/4242.csv").status_code == 404
    assert client.get("/api/runs/x.csv").status_code == 422
