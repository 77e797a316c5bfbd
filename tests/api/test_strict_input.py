"""Issue 12.6/12.7: strict JSON on every route and the WebSocket; no 500 for odd input.

The assertions are on the status (4xx) and on the field named in the answer, not on a
library's wording, so that they hold with a lax or a strict scheme model alike."""

from __future__ import annotations

import copy
import json
from typing import Any

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from tests.api.helpers import CLUTCH, PROMPT, clutch

SCHEME_ROUTES = ["/api/validate", "/api/srm", "/api/simulate", "/api/schemes", "/api/gears"]


def wrap(route: str, scheme_text: str) -> str:
    if route == "/api/schemes":
        return f'{{"name": "x", "scheme": {scheme_text}}}'
    if route == "/api/gears":
        return f'{{"scheme": {scheme_text}, "input": "J1", "output": "J2"}}'
    return scheme_text


def post_raw(client: TestClient, route: str, text: str) -> Any:
    return client.post(route, content=text.encode(), headers={"content-type": "application/json"})


def text_of(r: Any) -> str:
    return json.dumps(r.json())


@pytest.mark.parametrize("route", SCHEME_ROUTES)
@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e999", "-1e400"])
def test_non_finite_numbers_are_422_naming_the_field(
    client: TestClient, route: str, token: str
) -> None:
    text = json.dumps(CLUTCH).replace('"capacity": 150.0', f'"capacity": {token}')
    assert token in text
    r = post_raw(client, route, wrap(route, text))
    assert r.status_code == 422, r.text
    assert "capacity" in r.json()["message"]
    assert r.json()["diagnostics"] and "capacity" in r.json()["diagnostics"][0]["path"]


@pytest.mark.parametrize("route", SCHEME_ROUTES)
@pytest.mark.parametrize(
    "signal, path",
    [
        ({"sine": {"amplitude": "x"}}, "engagement.sine.amplitude"),
        ({"sine": {"amplitude": 1.0, "stp": 1.0}}, "engagement.sine.stp"),
        ({"table": [[0, 0], [1, "a"]]}, "engagement.table[1][1]"),
        ({"step": {"time": None}}, "engagement.step.time"),
    ],
)
def test_a_bad_signal_is_422_naming_its_own_field(
    client: TestClient, route: str, signal: dict[str, Any], path: str
) -> None:
    # the signal is a union (number, table, step, sine): the answer names the field of the
    # kind the signal has, not "not a number" from the number member
    s = copy.deepcopy(CLUTCH)
    s["devices"][0]["engagement"] = signal
    r = post_raw(client, route, wrap(route, json.dumps(s)))
    assert r.status_code == 422, r.text
    body = r.json()
    where = ("scheme." if route in ("/api/schemes", "/api/gears") else "") + f"devices[0].{path}"
    assert body["message"].startswith(f"{where}: "), body["message"]
    assert [d["path"] for d in body["diagnostics"]] == [where]


def test_non_finite_number_is_not_stored(client: TestClient) -> None:
    text = json.dumps(CLUTCH).replace('"inertia": 2.0', '"inertia": NaN')
    assert post_raw(client, "/api/schemes", wrap("/api/schemes", text)).status_code == 422
    assert client.get("/api/schemes").json() == []
    sid = client.post("/api/schemes", json={"name": "ok", "scheme": CLUTCH}).json()["id"]
    bad = f'{{"name": "v2", "version": 1, "scheme": {text}}}'
    r = client.put(f"/api/schemes/{sid}", content=bad, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "inertia" in r.json()["message"]
    assert client.get(f"/api/schemes/{sid}").json()["version"] == 1


@pytest.mark.parametrize(
    "route,where",
    [
        ("/api/schemes", "name"),
        ("/api/schemes", "scheme.description"),
        ("/api/validate", "description"),
        ("/api/simulate", "name"),
    ],
)
def test_lone_surrogate_is_422(client: TestClient, route: str, where: str) -> None:
    scheme = copy.deepcopy(CLUTCH)
    body: dict[str, Any] = {"name": "x", "scheme": scheme} if route == "/api/schemes" else scheme
    target = body
    *parents, last = where.split(".")
    for p in parents:
        target = target[p]
    target[last] = "PLACEHOLDER"
    text = json.dumps(body).replace("PLACEHOLDER", "a\\ud800b")
    r = post_raw(client, route, text)
    assert r.status_code == 422, r.text
    assert last in r.json()["message"]
    if route == "/api/schemes":
        assert client.get("/api/schemes").json() == []


def test_surrogate_pairs_are_fine(client: TestClient) -> None:
    text = json.dumps({"name": "\U0001f600 ok", "scheme": CLUTCH})  # escaped as a pair
    r = post_raw(client, "/api/schemes", text)
    assert r.status_code == 201 and r.json()["name"] == "\U0001f600 ok"


@pytest.mark.parametrize("route", SCHEME_ROUTES)
def test_deep_nesting_is_422_naming_the_limit(client: TestClient, route: str) -> None:
    for depth in (40, 100_000):
        deep = "[" * depth + "]" * depth
        text = (
            json.dumps(clutch())
            .replace('"description"', '"x"')
            .replace('"name": "Clutch engagement"', f'"name": "c", "description": {deep}')
        )
        r = post_raw(client, route, wrap(route, text))
        assert 400 <= r.status_code < 500, r.status_code
        assert r.status_code != 413
        assert "VSDYN_MAX_JSON_DEPTH" in r.json()["message"]


@pytest.mark.parametrize("route", SCHEME_ROUTES)
def test_tiny_output_interval_is_422_naming_the_field(client: TestClient, route: str) -> None:
    """5e-324 made t_end / output_interval overflow (a 500 on every route)."""
    text = json.dumps(clutch(output_interval=5e-324))
    r = post_raw(client, route, wrap(route, text))
    assert r.status_code == 422, r.text
    assert "output_interval" in r.text


def test_huge_integer_is_4xx(client: TestClient) -> None:
    text = json.dumps(CLUTCH).replace('"capacity": 150.0', '"capacity": ' + "9" * 5000)
    r = post_raw(client, "/api/validate", text)
    assert 400 <= r.status_code < 500


def test_nul_in_path_is_not_500(make_client, tmp_path) -> None:  # type: ignore[no-untyped-def]
    dist = tmp_path / "dist"
    dist.mkdir()
    (dist / "index.html").write_text("<html>app</html>")
    for c in (make_client(), make_client(static_dir=dist)):
        for path in ("/%00", "/a%00b", "/assets/%00.js", "/" + "x" * 5000):
            r = c.get(path)
            assert r.status_code < 500, (path, r.status_code)


WS_BAD_FIRST: dict[str, str | bytes] = {
    "deep nesting": '{"scheme": ' + "[" * 100_000 + "]" * 100_000 + "}",
    "deep nesting in the scheme": json.dumps({"scheme": {**CLUTCH, "description": []}}).replace(
        "[]", "[" * 50 + "]" * 50
    ),
    "NaN": json.dumps({"scheme": CLUTCH}).replace('"capacity": 150.0', '"capacity": NaN'),
    "Infinity": json.dumps({"scheme": CLUTCH}).replace('"inertia": 2.0', '"inertia": Infinity'),
    "lone surrogate": json.dumps({"scheme": {**CLUTCH, "name": "PH"}}).replace("PH", "\\udc00"),
    "tiny output_interval": json.dumps({"scheme": clutch(output_interval=5e-324)}),
    "not an object": "[1, 2, 3]",
    "bytes, not UTF-8": b"\xff\xfe{",
}


@pytest.mark.parametrize("case", list(WS_BAD_FIRST))
def test_websocket_bad_first_message_gets_an_error(client: TestClient, case: str) -> None:
    first = WS_BAD_FIRST[case]
    with client.websocket_connect("/api/simulate/ws") as ws:
        if isinstance(first, bytes):
            ws.send_bytes(first)
        else:
            ws.send_text(first)
        m = ws.receive_json()
        assert m["type"] == "error", m
        assert m["message"]
        with pytest.raises(WebSocketDisconnect):
            ws.receive_json()
    assert client.get("/api/health").status_code == 200


def test_websocket_without_a_first_message_is_closed(make_client) -> None:  # type: ignore[no-untyped-def]
    import time

    c: TestClient = make_client(header_timeout=0.5)
    with c.websocket_connect("/api/simulate/ws") as ws:
        t0 = time.monotonic()
        m = ws.receive_json()
        assert m["type"] == "error" and "VSDYN_HEADER_TIMEOUT" in m["message"]
        assert time.monotonic() - t0 < PROMPT
        with pytest.raises(WebSocketDisconnect):
            ws.receive_json()
