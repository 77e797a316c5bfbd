from fastapi.testclient import TestClient

from vsdyn import examples


def test_list_examples(client: TestClient) -> None:
    r = client.get("/api/examples")
    assert r.status_code == 200
    items = r.json()
    assert [i["name"] for i in items] == examples.example_names()
    for item in items:
        assert set(item) == {"name", "title", "description"}
        assert item["title"] == examples.load_example(item["name"]).name


def test_get_each_example(client: TestClient) -> None:
    for name in examples.example_names():
        r = client.get(f"/api/examples/{name}")
        assert r.status_code == 200, name
        assert r.json() == examples.load_example(name).to_dict()
        assert r.json()["format"] == "vsdyn.scheme/1"


def test_unknown_example_is_404(client: TestClient) -> None:
    r = client.get("/api/examples/no_such_thing")
    assert r.status_code == 404
    assert "no_such_thing" in r.json()["detail"]
