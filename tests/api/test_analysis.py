import copy
from typing import Any

from fastapi.testclient import TestClient

from tests.api.helpers import CLUTCH


def broken_links() -> dict[str, Any]:
    s = copy.deepcopy(CLUTCH)
    s["devices"][0]["links"] = ["J1", "J9"]
    return s


def test_validate_valid_scheme(client: TestClient) -> None:
    r = client.post("/api/validate", json=CLUTCH)
    assert r.status_code == 200
    body = r.json()
    assert body["valid"] is True
    assert all(d["severity"] == "warning" for d in body["diagnostics"])


def test_validate_invalid_scheme_gives_diagnostics(client: TestClient) -> None:
    r = client.post("/api/validate", json=broken_links())
    assert r.status_code == 200
    body = r.json()
    assert body["valid"] is False
    errors = [d for d in body["diagnostics"] if d["severity"] == "error"]
    assert errors
    d = errors[0]
    assert set(d) == {"path", "device", "message", "severity"}
    assert d["device"] == "F1"
    assert d["path"].startswith("devices[0]")


def test_validate_wrong_shape_is_422_naming_the_field(client: TestClient) -> None:
    s = copy.deepcopy(CLUTCH)
    del s["devices"][0]["links"]
    r = client.post("/api/validate", json=s)
    assert r.status_code == 422
    body = r.json()
    assert body["message"].startswith("devices[0].links")
    assert body["detail"][0]["path"] == "devices[0].links"
    assert body["diagnostics"][0]["path"] == "devices[0].links"

    r = client.post("/api/validate", json={"masses": "no"})
    assert r.status_code == 422


def test_validate_malformed_json_is_422(client: TestClient) -> None:
    r = client.post(
        "/api/validate", content=b'{"masses": [', headers={"content-type": "application/json"}
    )
    assert r.status_code == 422
    assert r.json()["detail"][0]["type"] == "json_invalid"


def test_srm_labels_and_shape(client: TestClient) -> None:
    r = client.post("/api/srm", json=CLUTCH)
    assert r.status_code == 200
    body = r.json()
    assert body["masses"] == ["J1", "J2"]
    assert body["devices"] == ["F1"]
    assert body["groups"] == ["friction"]
    assert len(body["A"]) == 2 and len(body["A"][0]) == 1
    assert body["a_devices"] == ["F1"]
    assert len(body["a"]) == 1 and len(body["a"][0]) == 1


def test_srm_of_invalid_scheme_is_422_with_diagnostics(client: TestClient) -> None:
    r = client.post("/api/srm", json=broken_links())
    assert r.status_code == 422
    body = r.json()
    assert body["diagnostics"] and body["diagnostics"][0]["device"] == "F1"


def test_gears(client: TestClient) -> None:
    import vsdyn
    from vsdyn import examples

    # J1 and J2 are joined by a clutch alone: no gear train between them
    r = client.post("/api/gears", json={"scheme": CLUTCH, "input": "J1", "output": "J2"})
    assert r.status_code == 422 and "not joined to J1" in r.json()["detail"]
    r = client.post("/api/gears", json={"scheme": CLUTCH, "input": "J1", "output": "J1"})
    assert r.status_code == 422 and "the same mass as the input" in r.json()["detail"]
    r = client.post("/api/gears", json={"scheme": CLUTCH})
    assert r.status_code == 422
    r = client.post("/api/gears", json={"scheme": CLUTCH, "input": "J1", "output": "J7"})
    assert r.status_code == 422 and "J7" in r.json()["detail"]
    if "mzkt7922" in examples.example_names():
        scheme = examples.load_example("mzkt7922")
        body = {"scheme": scheme.to_dict(), "input": "J4", "output": "J9"}
        r = client.post("/api/gears", json=body)
        assert r.status_code == 200
        assert r.json() == vsdyn.gear_table(scheme, "J4", "J9").to_dict()
        assert any(row["outcome"] == "gear" for row in r.json()["rows"])
