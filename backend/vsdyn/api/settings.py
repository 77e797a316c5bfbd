"""Settings of the service, read from ``VSDYN_*`` environment variables (pydantic-settings)."""

from __future__ import annotations

from pathlib import Path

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
        0.03, description="WebSocket: least time between two row messages (s); the first is at once"
    )
    warmup: bool = Field(
        True, description="Run a tiny simulation at start-up so the first request is fast"
    )

    def database_path(self) -> Path:
        if self.db_path is not None:
            return self.db_path
        if self.data_dir is not None:
            return self.data_dir / "vsdyn.sqlite3"
        return Path("vsdyn.sqlite3")
