from fastapi.testclient import TestClient

import vsdyn


def test_health(client: TestClient) -> None:
    r = client.get("/api/health")
    assert r.status_code == 200
    assert r.json() == {"status": "ok", "version": vsdyn.__version__}


def test_root_redirects_to_docs_without_frontend(client: TestClient) -> None:
    r = client.get("/", follow_redirects=False)
    assert r.status_code in (302, 307)
    assert r.headers["location"] == "/docs"


def test_openapi_documents_every_route(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    paths = doc["paths"]
    for p in [
        "/api/health",
        "/api/examples",
        "/api/examples/{name}",
        "/api/validate",
        "/api/srm",
        "/api/gears",
        "/api/simulate",
        "/api/schemes",
        "/api/schemes/{scheme_id}",
        "/api/schemes/{scheme_id}/runs",
        "/api/runs/{run_id}",
        "/api/runs/{run_id}.csv",
    ]:
        assert p in paths, p
    for p, ops in paths.items():
        for method, op in ops.items():
            ok = [c for c in op["responses"] if c.startswith("2")]
            assert ok, (p, method)
            for code in ok:
                if code == "204":
                    continue
                content = op["responses"][code].get("content", {})
                assert content, (p, method, code)
    body = paths["/api/simulate"]["post"]["requestBody"]["content"]["application/json"]
    assert body["examples"], "the simulate body has an example scheme"


def test_static_frontend_with_spa_fallback(make_client, tmp_path) -> None:  # type: ignore[no-untyped-def]
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<html>app</html>")
    (dist / "assets" / "a.js").write_text("console.log(1)")
    c = make_client(static_dir=dist)
    assert c.get("/").text == "<html>app</html>"
    assert c.get("/assets/a.js").text == "console.log(1)"
    assert c.get("/some/client/route").text == "<html>app</html>"
    assert c.get("/../../etc/passwd").text == "<html>app</html>"
    assert c.get("/api/nothing-here").status_code == 404
    assert c.get("/api/health").status_code == 200
