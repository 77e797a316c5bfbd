"""Serving the app with uvicorn: the bind check and the connection limits.

* :func:`check_bind` refuses a non-loopback address unless ``VSDYN_API_TOKEN`` is set (the
  token is then required on every request by :class:`~vsdyn.api.security.SecurityMiddleware`).
* :class:`HeaderTimeoutH11Protocol` closes a connection that has not sent a complete request
  head within ``VSDYN_HEADER_TIMEOUT`` seconds of connecting or of its last answer: uvicorn's
  own ``timeout_keep_alive`` only runs between requests, so a client that trickles its headers
  (or sends nothing) would otherwise hold the connection forever.
"""

from __future__ import annotations

import asyncio
import ipaddress
from typing import Any

import h11
from uvicorn.config import Config
from uvicorn.protocols.http.h11_impl import H11Protocol

from vsdyn.api.settings import Settings


class UnsafeBind(SystemExit):
    pass


def is_loopback(host: str) -> bool:
    host = host.strip().strip("[]")
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name: it may resolve to anything


def check_bind(settings: Settings) -> None:
    """Raise :class:`UnsafeBind` (exit with a message) for a non-loopback bind without a token."""
    if not is_loopback(settings.host) and not settings.api_token:
        raise UnsafeBind(
            f"refusing to listen on {settings.host}: not a loopback address and no API token. "
            "Set VSDYN_API_TOKEN (clients then send 'Authorization: Bearer <token>'), or "
            "keep VSDYN_HOST=127.0.0.1 behind a reverse proxy (see README)."
        )


class HeaderTimeoutH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with a deadline for each request head."""

    header_timeout: float = 10.0

    def __init__(self, config: Config, *args: Any, **kwargs: Any) -> None:
        super().__init__(config, *args, **kwargs)
        self._head_timer: asyncio.TimerHandle | None = None

    def _arm(self) -> None:
        self._disarm()
        self._head_timer = self.loop.call_later(self.header_timeout, self._head_timeout)

    def _disarm(self) -> None:
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        super().connection_lost(exc)

    def handle_events(self) -> None:
        cycle = self.cycle
        super().handle_events()
        if self.cycle is not cycle or self.transport.get_protocol() is not self:
            self._disarm()  # a request head arrived (or the connection became a WebSocket)

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing():
            self._arm()

    def _head_timeout(self) -> None:
        self._head_timer = None
        if self.transport.get_protocol() is not self or self.transport.is_closing():
            return
        if self.cycle is not None and not self.cycle.response_complete:
            return  # a request is being answered
        if self.conn.their_state is h11.IDLE or self.conn.their_state is h11.DONE:
            try:
                self.conn.send(h11.ConnectionClosed())
            except h11.LocalProtocolError:
                pass
        self.transport.close()


def uvicorn_options(settings: Settings) -> dict[str, Any]:
    """The keyword arguments of ``uvicorn.run`` / ``uvicorn.Config`` for these settings."""
    protocol = type(
        "VSDynH11Protocol",
        (HeaderTimeoutH11Protocol,),
        {"header_timeout": settings.header_timeout},
    )
    return {
        "host": settings.host,
        "port": settings.port,
        "http": protocol,
        "ws": "websockets-sansio",
        "ws_max_size": max(settings.max_request_bytes + 1024, 1 << 20),
        "timeout_keep_alive": settings.keep_alive_timeout,
        "h11_max_incomplete_event_size": settings.max_header_bytes,
        "limit_concurrency": settings.max_connections,
        "timeout_graceful_shutdown": 5,
        "proxy_headers": False,
        "server_header": False,
    }
