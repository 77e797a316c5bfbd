from pathlib import Path

import pytest

from vsdyn.api import Settings


def test_defaults_bind_to_localhost() -> None:
    s = Settings()
    assert s.host == "127.0.0.1" and s.port == 8000
    assert s.static_dir is None


def test_environment_variables(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("VSDYN_MAX_MASSES", "3")
    monkeypatch.setenv("VSDYN_MAX_WALL_TIME", "1.5")
    monkeypatch.setenv("VSDYN_DATA_DIR", str(tmp_path))
    s = Settings()
    assert s.max_masses == 3 and s.max_wall_time == 1.5
    assert s.database_path() == tmp_path / "vsdyn.sqlite3"
    monkeypatch.setenv("VSDYN_DB_PATH", str(tmp_path / "x.db"))
    assert Settings().database_path() == tmp_path / "x.db"


def test_default_database_in_working_directory(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("VSDYN_DB_PATH", "VSDYN_DATA_DIR"):
        monkeypatch.delenv(name, raising=False)
    assert Settings().database_path() == Path("vsdyn.sqlite3")


def test_app_creation_touches_no_file(tmp_path: Path) -> None:
    """Building the app (e.g. to dump its OpenAPI) creates no database until it is used."""
    from vsdyn.api import create_app

    create_app(Settings(db_path=tmp_path / "sub" / "db.sqlite3")).openapi()
    assert not (tmp_path / "sub").exists()
