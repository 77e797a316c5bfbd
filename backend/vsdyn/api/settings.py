"""Settings of the service, read from ``VSDYN_*`` environment variables (pydantic-settings)."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Every field can be set by the environment variable ``VSDYN_<FIELD NAME>``."""

    model_config = SettingsConfigDict(env_prefix="VSDYN_", extra="ignore")

    host: str = Field("127.0.0.1", description="Address uvicorn binds to")
    port: int = Field(8000, description="Port uvicorn listens on")
    data_dir: Path | None = Field(
        None, description="Folder for the database when db_path is not set (created if missing)"
    )
    db_path: Path | None = Field(
        None, description="SQLite file; default <data_dir>/vsdyn.sqlite3 or ./vsdyn.sqlite3"
    )
    static_dir: Path | None = Field(
        None, description="Built frontend to serve at / (SPA fallback); unset: / redirects to /docs"
    )
    max_request_bytes: int = Field(2_000_000, description="Largest request body (413 above)")
    max_masses: int = Field(500, description="Most masses in one scheme")
    max_devices: int = Field(1000, description="Most devices in one scheme")
    max_loads: int = Field(1000, description="Most loads in one scheme")
    max_output_points: int = Field(
        200_001, description="Most output points per run: t_end / output_interval + 1"
    )
    max_t_end: float = Field(3600.0, description="Longest simulated time t_end (s)")
    max_wall_time: float = Field(
        60.0, description="Wall time per run (s); a run past it is stopped with status 'stopped'"
    )
    max_concurrent_runs: int = Field(2, description="Solver runs at once; more wait their turn")
    stream_interval: float = Field(
        0.03,
        description="WebSocket: time between sends of rows and events (s), the first one after it",
    )
    warmup: bool = Field(
        True, description="Run a tiny simulation at start-up so the first request is fast"
    )
    # --- studies -----------------------------------------------------------------------
    study_workers: int = Field(
        2, description="Local worker processes of a study's runs (0 or 1: in the service)"
    )
    dask_scheduler: str | None = Field(
        None,
        description="Run studies on this dask.distributed scheduler (tcp://host:8786) "
        "instead of local worker processes",
    )
    max_study_runs: int = Field(100_000, description="Most variants of one study (422 above)")
    # --- bounded work ----------------------------------------------------------------
    max_links_per_device: int = Field(3, description="Most links of one device (422 above)")
    max_links: int = Field(3000, description="Most links of all devices together (422 above)")
    max_json_depth: int = Field(32, description="Deepest nesting of arrays/objects in a body")
    max_result_values: int = Field(
        2_000_000,
        description="POST /api/simulate and stored runs: most numbers in one result, "
        "output points x (series + 1); 422 above",
    )
    max_stream_values: int = Field(
        20_000_000,
        description="WebSocket: most numbers in one streamed result (the solver keeps them); "
        "422-like error above",
    )
    max_concurrent_checks: int = Field(
        2, description="Validation / SRM / gear-table computations at once (own threads)"
    )
    check_workers: Literal["process", "thread"] = Field(
        "process",
        description="Where checks run: worker processes (killed at the time budget) or threads",
    )
    max_check_time: float = Field(
        2.0, description="Time budget of the checks before a run or for /api/validate (s)"
    )
    max_queued_runs: int = Field(
        8, description="Requests that may wait for a solver slot; more get 503 + Retry-After"
    )
    max_queued_checks: int = Field(
        16, description="Requests that may wait for a check slot; more get 503 + Retry-After"
    )
    queue_timeout: float = Field(
        30.0, description="Longest wait for a solver or check slot (s), then 503 + Retry-After"
    )
    ws_send_timeout: float = Field(
        10.0,
        description="WebSocket: a client that reads nothing for this long is disconnected (s)",
    )
    # --- who may talk to it ----------------------------------------------------------
    allowed_hosts: str = Field(
        "",
        description="More Host names to accept (comma-separated) besides localhost, "
        "127.0.0.1, ::1 and the bind address; '*' accepts any",
    )
    api_token: str | None = Field(
        None,
        description="Bearer token required on every route and the WebSocket; needed to "
        "bind a non-loopback address",
    )
    csp: str | None = Field(
        None,
        description="Content-Security-Policy of the editor and the API (unset: the built-in "
        "one, see docs/api.md)",
    )
    header_timeout: float = Field(
        10.0, description="uvicorn: time to send a request's headers (s), then closed"
    )
    keep_alive_timeout: float = Field(5.0, description="uvicorn: idle keep-alive (s)")
    max_header_bytes: int = Field(
        16384, description="uvicorn/h11: largest request head (431/400 above)"
    )
    max_connections: int | None = Field(
        200, description="uvicorn limit_concurrency: connections at once (503 above)"
    )

    def host_allowlist(self) -> set[str]:
        """Host names (no port) accepted in Host and Origin headers."""
        names = {"localhost", "127.0.0.1", "::1", self.host.strip("[]").lower()}
        names.update(h.strip().strip("[]").lower() for h in self.allowed_hosts.split(","))
        names.discard("")
        return names

    def database_path(self) -> Path:
        if self.db_path is not None:
            return self.db_path
        if self.data_dir is not None:
            return self.data_dir / "vsdyn.sqlite3"
        return Path("vsdyn.sqlite3")
