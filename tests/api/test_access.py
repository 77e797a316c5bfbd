"""Issue 12.9-12.11: Host allowlist, Origin on the WebSocket (and on writes), API token,
the bind check, security headers on the served editor."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse
from starlette.websockets import WebSocketDisconnect

from tests.api.helpers import CLUTCH
from vsdyn.api import Settings
from vsdyn.api.server import UnsafeBind, check_bind


def ws_refused(c: TestClient, headers: dict[str, str]) -> int:
    """Status of a refused upgrade (0: accepted)."""
    try:
        with c.websocket_connect("/api/simulate/ws", headers=headers) as ws:
            ws.send_json({"scheme": CLUTCH})
            ws.receive_json()
            return 0
    except WebSocketDenialResponse as exc:
        return int(exc.status_code)
    except WebSocketDisconnect as exc:
        return 1000 + int(exc.code)


def test_foreign_host_is_refused(client: TestClient) -> None:
    """A DNS-rebinding page sends its own name as Host: nothing is read, changed or deleted."""
    sid = client.post("/api/schemes", json={"name": "mine", "scheme": CLUTCH}).json()["id"]
    evil = {"Host": "attacker.example"}
    for method, path in [
        ("GET", "/api/schemes"),
        ("GET", f"/api/schemes/{sid}"),
        ("DELETE", f"/api/schemes/{sid}"),
        ("GET", "/api/health"),
        ("GET", "/"),
    ]:
        r = client.request(method, path, headers=evil)
        assert r.status_code == 400, (method, path)
        assert "VSDYN_ALLOWED_HOSTS" in r.json()["detail"]
    assert client.get(f"/api/schemes/{sid}").status_code == 200
    assert ws_refused(client, evil) in (400, 1008 + 1000)


@pytest.mark.parametrize(
    "host", ["localhost", "localhost:8000", "127.0.0.1:5173", "[::1]:8000", "LOCALHOST."]
)
def test_default_hosts_are_allowed(make_client, host: str) -> None:  # type: ignore[no-untyped-def]
    c = make_client(allowed_hosts="")
    assert c.get("/api/health", headers={"Host": host}).status_code == 200
    assert c.get("/api/health").status_code == 400  # "testserver" is not a default


def test_bind_address_and_setting_extend_the_allowlist(make_client) -> None:  # type: ignore[no-untyped-def]
    c = make_client(allowed_hosts="vsdyn.lan, other.example", host="10.1.2.3", api_token="t")
    auth = {"Authorization": "Bearer t"}
    for host in ("vsdyn.lan", "other.example:443", "10.1.2.3:8000"):
        assert c.get("/api/health", headers={"Host": host, **auth}).status_code == 200
    assert c.get("/api/health", headers={"Host": "x.example", **auth}).status_code == 400
    star = make_client(allowed_hosts="*")
    assert star.get("/api/health", headers={"Host": "any.example"}).status_code == 200


@pytest.mark.parametrize(
    "origin", ["https://evil.example", "null", "http://127.0.0.1.evil.example", "file://"]
)
def test_websocket_refuses_foreign_origin(client: TestClient, origin: str) -> None:
    assert ws_refused(client, {"Origin": origin}) in (403, 1008 + 1000)


@pytest.mark.parametrize(
    "origin", ["http://127.0.0.1:8000", "http://localhost:5173", "https://testserver"]
)
def test_websocket_accepts_allowed_origin(client: TestClient, origin: str) -> None:
    assert ws_refused(client, {"Origin": origin}) == 0
    assert ws_refused(client, {}) == 0  # no Origin: not a browser


def test_writes_from_a_foreign_origin_are_refused(client: TestClient) -> None:
    sid = client.post("/api/schemes", json={"name": "mine", "scheme": CLUTCH}).json()["id"]
    evil = {"Origin": "https://evil.example"}
    assert client.delete(f"/api/schemes/{sid}", headers=evil).status_code == 403
    r = client.post("/api/schemes", json={"name": "x", "scheme": CLUTCH}, headers=evil)
    assert r.status_code == 403 and "Origin" in r.json()["detail"]
    assert client.get(f"/api/schemes/{sid}", headers=evil).status_code == 200  # a read is fine
    same = {"Origin": "http://localhost:8000"}
    assert client.delete(f"/api/schemes/{sid}", headers=same).status_code == 204


def test_api_token_on_every_route_and_the_websocket(make_client) -> None:  # type: ignore[no-untyped-def]
    c: TestClient = make_client(api_token="s3cret")
    ok = {"Authorization": "Bearer s3cret"}
    for headers in ({}, {"Authorization": "Bearer wrong"}, {"Authorization": "s3cret"}):
        for path in ("/api/health", "/api/schemes", "/api/examples", "/", "/openapi.json"):
            r = c.get(path, headers=headers)
            assert r.status_code == 401, (path, headers)
            assert "VSDYN_API_TOKEN" in r.json()["detail"]
            assert r.headers["www-authenticate"].startswith("Bearer")
        assert ws_refused(c, headers) in (401, 1008 + 1000)
    assert c.get("/api/health", headers=ok).status_code == 200
    r = c.post("/api/validate", json=CLUTCH, headers=ok)
    assert r.status_code == 200 and r.json()["valid"]
    assert ws_refused(c, ok) == 0


@pytest.mark.parametrize(
    "host,token,ok",
    [
        ("127.0.0.1", None, True),
        ("localhost", None, True),
        ("::1", None, True),
        ("127.0.0.2", None, True),
        ("0.0.0.0", None, False),
        ("192.168.1.5", None, False),
        ("::", None, False),
        ("myhost.example", None, False),
        ("0.0.0.0", "tok", True),
    ],
)
def test_non_loopback_bind_needs_a_token(host: str, token: str | None, ok: bool) -> None:
    s = Settings(host=host, api_token=token)
    if ok:
        check_bind(s)
    else:
        with pytest.raises(UnsafeBind, match="VSDYN_API_TOKEN"):
            check_bind(s)


def test_main_refuses_before_binding(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    import uvicorn

    from vsdyn.api import __main__ as entry

    calls: list[dict[str, Any]] = []
    monkeypatch.setattr(uvicorn, "run", lambda app, **kw: calls.append(kw))
    monkeypatch.setenv("VSDYN_DB_PATH", str(tmp_path / "x.sqlite3"))
    monkeypatch.setenv("VSDYN_HOST", "0.0.0.0")
    monkeypatch.delenv("VSDYN_API_TOKEN", raising=False)
    with pytest.raises(SystemExit):
        entry.main()
    assert calls == []
    monkeypatch.setenv("VSDYN_API_TOKEN", "tok")
    entry.main()
    (kw,) = calls
    assert kw["host"] == "0.0.0.0"
    assert kw["timeout_keep_alive"] > 0 and kw["h11_max_incomplete_event_size"] > 0
    assert kw["limit_concurrency"] and kw["http"].header_timeout > 0


def test_security_headers_on_the_editor(make_client, tmp_path) -> None:  # type: ignore[no-untyped-def]
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<html>app</html>")
    (dist / "assets" / "a.js").write_text("console.log(1)")
    c = make_client(static_dir=dist)
    for path in ("/", "/assets/a.js", "/some/route", "/api/health", "/api/nothing"):
        h = c.get(path).headers
        assert h["x-content-type-options"] == "nosniff", path
        assert h["x-frame-options"] == "DENY", path
        csp = h["content-security-policy"]
        assert "frame-ancestors 'none'" in csp, path
        assert "default-src 'self'" in csp and "script-src 'self'" in csp, path
        script = next(d for d in csp.split(";") if d.strip().startswith("script-src"))
        assert "unsafe-inline" not in script and "*" not in script and "http" not in script
    strict = "default-src 'self'; script-src 'self'; frame-ancestors 'none'"
    assert (
        make_client(static_dir=dist, csp=strict).get("/").headers["content-security-policy"]
        == strict
    )
    docs = c.get("/docs").headers
    assert "frame-ancestors 'none'" in docs["content-security-policy"]
    assert docs["x-frame-options"] == "DENY"
