"""Who may talk to the service: Host allowlist, Origin check, API token, security headers.

One pure ASGI middleware, outermost, so that nothing of the app runs for a refused request:

* ``Host`` must name an allowed host (localhost, 127.0.0.1, ::1, the bind address and
  ``VSDYN_ALLOWED_HOSTS``): a DNS-rebinding page has its own name in ``Host``.
* ``Origin``, when a browser sends one, must name an allowed host too: always on the WebSocket
  (browsers do not apply the same-origin policy to it), and on every request that may change
  something (POST, PUT, PATCH, DELETE).
* With ``VSDYN_API_TOKEN`` set, every HTTP request and WebSocket needs
  ``Authorization: Bearer <token>``.
* Every HTTP answer gets ``X-Content-Type-Options: nosniff``, ``X-Frame-Options: DENY``,
  ``Referrer-Policy: no-referrer`` and a Content-Security-Policy (strict for the editor; only
  ``frame-ancestors 'none'`` for the interactive API docs, which load their own scripts).
"""

from __future__ import annotations

import hmac
import json
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Message, Receive, Scope, Send

SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})

# 'unsafe-eval' only because the browser tests' page.wait_for_function(<string>) needs it
# (the editor itself needs neither eval nor inline scripts: VSDYN_CSP can drop it); inline and
# foreign scripts stay blocked
EDITOR_CSP = (
    "default-src 'self'; script-src 'self' 'unsafe-eval'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data: blob:; font-src 'self' data:; connect-src 'self'; "
    "worker-src 'self' blob:; object-src 'none'; base-uri 'none'; form-action 'self'; "
    "frame-ancestors 'none'"
)
DOCS_CSP = "frame-ancestors 'none'; object-src 'none'; base-uri 'none'"
DOCS_PATHS = ("/docs", "/redoc")

SECURITY_HEADERS = [
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"no-referrer"),
]


def host_name(value: str) -> str:
    """'127.0.0.1:8000' -> '127.0.0.1', '[::1]:80' -> '::1', 'LocalHost.' -> 'localhost'."""
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        name = value[1:end] if end > 0 else value[1:]
    elif value.count(":") == 1:
        name = value.split(":", 1)[0]
    else:  # no port, or a bare IPv6 address
        name = value
    return name.rstrip(".")


def origin_host(origin: str) -> str | None:
    """The host name of an Origin header, or None for 'null' and anything unparsable."""
    try:
        parts = urlsplit(origin.strip())
        if parts.scheme not in ("http", "https") or not parts.hostname:
            return None
        return parts.hostname.rstrip(".").lower()
    except ValueError:
        return None


class SecurityMiddleware:
    def __init__(
        self,
        app: ASGIApp,
        allowed_hosts: set[str],
        api_token: str | None = None,
        csp: str | None = None,
    ) -> None:
        self.app = app
        self.csp = csp or EDITOR_CSP
        self.any_host = "*" in allowed_hosts
        self.allowed = {h.lower() for h in allowed_hosts}
        self.token = api_token or None

    def _refusal(self, scope: Scope) -> tuple[int, str, list[tuple[bytes, bytes]]] | None:
        headers: dict[bytes, bytes] = {}
        for k, v in scope.get("headers", []):
            headers.setdefault(k, v)
        host = headers.get(b"host", b"").decode("latin-1")
        if not self.any_host and host_name(host) not in self.allowed:
            return (
                400,
                f"Host {host!r} is not allowed: add it to VSDYN_ALLOWED_HOSTS to serve it",
                [],
            )
        origin = headers.get(b"origin")
        check_origin = scope["type"] == "websocket" or scope.get("method") not in SAFE_METHODS
        if origin is not None and check_origin and not self.any_host:
            text = origin.decode("latin-1")
            if origin_host(text) not in self.allowed:
                return (
                    403,
                    f"Origin {text!r} is not allowed: add its host to VSDYN_ALLOWED_HOSTS",
                    [],
                )
        if self.token is not None:
            auth = headers.get(b"authorization", b"").decode("latin-1")
            scheme, _, given = auth.partition(" ")
            if scheme.lower() != "bearer" or not hmac.compare_digest(
                given.strip().encode("utf-8", "replace"), self.token.encode("utf-8")
            ):
                return (
                    401,
                    "missing or wrong API token: send 'Authorization: Bearer <VSDYN_API_TOKEN>'",
                    [(b"www-authenticate", b'Bearer realm="vsdyn"')],
                )
        return None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        refusal = self._refusal(scope)
        if refusal is not None:
            status, detail, extra = refusal
            if scope["type"] == "http":
                await _send_json(send, status, detail, extra)
            else:
                await _deny_websocket(scope, send, status, detail, extra)
            return
        if scope["type"] == "websocket":
            scope["vsdyn.raw_send"] = send  # lets the stream abort a client that reads nothing
            await self.app(scope, receive, send)
            return
        path: str = scope.get("path", "")
        csp = DOCS_CSP if path.startswith(DOCS_PATHS) else self.csp

        async def send_with_headers(msg: Message) -> None:
            if msg["type"] == "http.response.start":
                headers = list(msg.get("headers", []))
                present = {k.lower() for k, _ in headers}
                for k, v in [*SECURITY_HEADERS, (b"content-security-policy", csp.encode())]:
                    if k not in present:
                        headers.append((k, v))
                msg = {**msg, "headers": headers}
            await send(msg)

        await self.app(scope, receive, send_with_headers)


def _body(detail: str) -> bytes:
    return json.dumps({"detail": detail, "message": detail, "diagnostics": []}).encode()


async def _send_json(
    send: Send, status: int, detail: str, extra: list[tuple[bytes, bytes]]
) -> None:
    body = _body(detail)
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                *SECURITY_HEADERS,
                *extra,
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


async def _deny_websocket(
    scope: Scope, send: Send, status: int, detail: str, extra: list[tuple[bytes, bytes]]
) -> None:
    """An HTTP answer to the upgrade request where the server supports it, else close 1008."""
    if "websocket.http.response" in scope.get("extensions", {}):
        body = _body(detail)
        await send(
            {
                "type": "websocket.http.response.start",
                "status": status,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    *extra,
                ],
            }
        )
        await send({"type": "websocket.http.response.body", "body": body})
    else:
        await send({"type": "websocket.close", "code": 1008, "reason": detail[:120]})
