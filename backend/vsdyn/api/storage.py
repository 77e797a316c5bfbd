"""SQLite persistence of schemes and runs (SQLAlchemy 2, one transaction per operation).

Every write is a single transaction, so a write interrupted half-way (crash, kill, power
loss) leaves the previous committed state intact; the database runs in WAL mode.
Run results are stored as zlib-compressed JSON.
"""

from __future__ import annotations

import json
import threading
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sqlalchemy import (
    DateTime,
    ForeignKey,
    Integer,
    LargeBinary,
    String,
    Text,
    TypeDecorator,
    create_engine,
    delete,
    event,
    select,
    update,
)
from sqlalchemy.engine import Dialect, Engine
from sqlalchemy.orm import DeclarativeBase, Mapped, Session, mapped_column, sessionmaker


class _UTCDateTime(TypeDecorator[datetime]):
    """Stored naive in UTC (SQLite has no time zones), read back as aware UTC."""

    impl = DateTime
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect: Dialect) -> datetime | None:
        if value is None:
            return None
        return value.astimezone(UTC).replace(tzinfo=None)

    def process_result_value(self, value: datetime | None, dialect: Dialect) -> datetime | None:
        return None if value is None else value.replace(tzinfo=UTC)


class Base(DeclarativeBase):
    pass


class SchemeRow(Base):
    __tablename__ = "schemes"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    scheme_json: Mapped[str] = mapped_column(Text)
    version: Mapped[int] = mapped_column(Integer, default=1)
    created: Mapped[datetime] = mapped_column(_UTCDateTime)
    updated: Mapped[datetime] = mapped_column(_UTCDateTime)


class RunRow(Base):
    __tablename__ = "runs"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    scheme_id: Mapped[int] = mapped_column(ForeignKey("schemes.id", ondelete="CASCADE"), index=True)
    scheme_version: Mapped[int] = mapped_column(Integer)
    created: Mapped[datetime] = mapped_column(_UTCDateTime)
    status: Mapped[str] = mapped_column(String(20))
    message: Mapped[str] = mapped_column(Text, default="")
    summary_json: Mapped[str] = mapped_column(Text)
    result_zlib: Mapped[bytes] = mapped_column(LargeBinary)


@dataclass
class StoredScheme:
    id: int
    name: str
    scheme: dict[str, Any]
    version: int
    created: datetime
    updated: datetime


@dataclass
class SchemeItem:
    id: int
    name: str
    version: int
    created: datetime
    updated: datetime


@dataclass
class StoredRun:
    id: int
    scheme_id: int
    scheme_version: int
    created: datetime
    status: str
    message: str
    summary: dict[str, Any]


class NotFound(LookupError):
    pass


class StaleVersion(Exception):
    def __init__(self, current: int) -> None:
        super().__init__(f"stale version: the stored version is {current}")
        self.current = current


class SchemeMismatch(Exception):
    """A run was to be stored under a scheme whose stored version is not the body run (409)."""

    def __init__(self, scheme_id: int, version: int, changed: bool = False) -> None:
        self.scheme_id = scheme_id
        self.version = version
        what = "changed to" if changed else "is not the body of"
        super().__init__(
            f"scheme_id={scheme_id}: the scheme sent {what} the stored version {version} of "
            f"scheme {scheme_id}; save it first (PUT /api/schemes/{scheme_id}) or leave out "
            "scheme_id to run it without storing the run"
        )


def _canonical(scheme: dict[str, Any]) -> Any:
    return json.loads(json.dumps(scheme, ensure_ascii=False))


def _now() -> datetime:
    return datetime.now(UTC)


def _scheme(row: SchemeRow) -> StoredScheme:
    return StoredScheme(
        id=row.id,
        name=row.name,
        scheme=json.loads(row.scheme_json),
        version=row.version,
        created=row.created,
        updated=row.updated,
    )


def _run(row: RunRow) -> StoredRun:
    return StoredRun(
        id=row.id,
        scheme_id=row.scheme_id,
        scheme_version=row.scheme_version,
        created=row.created,
        status=row.status,
        message=row.message,
        summary=json.loads(row.summary_json),
    )


def compress(data: dict[str, Any]) -> bytes:
    return zlib.compress(json.dumps(data, separators=(",", ":")).encode("utf-8"), 6)


def decompress(blob: bytes) -> dict[str, Any]:
    out: dict[str, Any] = json.loads(zlib.decompress(blob).decode("utf-8"))
    return out


class Storage:
    """Schemes and their runs in one SQLite file. Thread-safe: one session per call."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._engine: Engine | None = None
        self._sessions: sessionmaker[Session] | None = None
        self._open_lock = threading.Lock()

    @property
    def engine(self) -> Engine:
        """The engine; the file and tables are created on first use."""
        with self._open_lock:
            if self._engine is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                engine = create_engine(
                    f"sqlite:///{self.path}",
                    connect_args={"timeout": 30, "check_same_thread": False},
                )
                event.listen(engine, "connect", _on_connect)
                Base.metadata.create_all(engine)
                self._sessions = sessionmaker(engine, expire_on_commit=False)
                self._engine = engine
            return self._engine

    def close(self) -> None:
        with self._open_lock:
            if self._engine is not None:
                self._engine.dispose()
            self._engine = None
            self._sessions = None

    @contextmanager
    def _tx(self) -> Iterator[Session]:
        """One transaction: committed at the end of the block, rolled back on any error."""
        self.engine  # noqa: B018 - opens the database on first use
        assert self._sessions is not None
        with self._sessions.begin() as session:
            yield session

    # --- schemes ---------------------------------------------------------------------

    def create_scheme(self, name: str, scheme: dict[str, Any]) -> StoredScheme:
        now = _now()
        row = SchemeRow(
            name=name,
            scheme_json=json.dumps(scheme, ensure_ascii=False),
            version=1,
            created=now,
            updated=now,
        )
        with self._tx() as s:
            s.add(row)
            s.flush()
            return _scheme(row)

    def list_schemes(self) -> list[StoredScheme]:
        with self._tx() as s:
            rows = s.scalars(select(SchemeRow).order_by(SchemeRow.id)).all()
            return [_scheme(r) for r in rows]

    def list_scheme_items(self) -> list[SchemeItem]:
        """The saved schemes without their JSON: only the listed columns are read."""
        with self._tx() as s:
            rows = s.execute(
                select(
                    SchemeRow.id,
                    SchemeRow.name,
                    SchemeRow.version,
                    SchemeRow.created,
                    SchemeRow.updated,
                ).order_by(SchemeRow.id)
            ).all()
            return [SchemeItem(r.id, r.name, r.version, r.created, r.updated) for r in rows]

    def get_scheme(self, scheme_id: int) -> StoredScheme:
        with self._tx() as s:
            row = s.get(SchemeRow, scheme_id)
            if row is None:
                raise NotFound(f"no scheme with id {scheme_id}")
            return _scheme(row)

    def scheme_exists(self, scheme_id: int) -> bool:
        with self._tx() as s:
            return s.get(SchemeRow, scheme_id) is not None

    def update_scheme(
        self, scheme_id: int, name: str, scheme: dict[str, Any], version: int
    ) -> StoredScheme:
        """Replace name and scheme if ``version`` is the stored one; the version goes up by 1.

        The compare-and-set is one UPDATE statement, so two clients holding the same version
        cannot both win.
        """
        with self._tx() as s:
            res = s.execute(
                update(SchemeRow)
                .where(SchemeRow.id == scheme_id, SchemeRow.version == version)
                .values(
                    name=name,
                    scheme_json=json.dumps(scheme, ensure_ascii=False),
                    version=SchemeRow.version + 1,
                    updated=_now(),
                )
                .execution_options(synchronize_session=False)
            )
            row = s.get(SchemeRow, scheme_id, populate_existing=True)
            if row is None:
                raise NotFound(f"no scheme with id {scheme_id}")
            if getattr(res, "rowcount", 0) != 1:
                raise StaleVersion(row.version)
            return _scheme(row)

    def delete_scheme(self, scheme_id: int) -> None:
        with self._tx() as s:
            s.execute(delete(RunRow).where(RunRow.scheme_id == scheme_id))
            res = s.execute(delete(SchemeRow).where(SchemeRow.id == scheme_id))
            if getattr(res, "rowcount", 0) != 1:
                raise NotFound(f"no scheme with id {scheme_id}")

    # --- runs ------------------------------------------------------------------------

    def matching_version(self, scheme_id: int, scheme: dict[str, Any]) -> int:
        """The stored version of scheme ``scheme_id`` if its JSON equals ``scheme``; raises
        NotFound or :class:`SchemeMismatch`."""
        with self._tx() as s:
            row = s.get(SchemeRow, scheme_id)
            if row is None:
                raise NotFound(f"no scheme with id {scheme_id}")
            if json.loads(row.scheme_json) != _canonical(scheme):
                raise SchemeMismatch(scheme_id, row.version)
            return row.version

    def add_run(
        self,
        scheme_id: int,
        result: dict[str, Any],
        version: int | None = None,
        encoded: bytes | None = None,
    ) -> StoredRun:
        """Store a run of scheme ``scheme_id``; ``result`` is ``Result.to_dict()`` (or only its
        status, message and summary when ``encoded`` is its JSON). With ``version``, only if
        that is still the stored version (else :class:`SchemeMismatch`)."""
        with self._tx() as s:
            srow = s.get(SchemeRow, scheme_id)
            if srow is None:
                raise NotFound(f"no scheme with id {scheme_id}")
            if version is not None and srow.version != version:
                raise SchemeMismatch(scheme_id, srow.version, changed=True)
            row = RunRow(
                scheme_id=scheme_id,
                scheme_version=srow.version,
                created=_now(),
                status=str(result.get("status", "")),
                message=str(result.get("message", "")),
                summary_json=json.dumps(result.get("summary", {})),
                result_zlib=compress(result) if encoded is None else zlib.compress(encoded, 6),
            )
            s.add(row)
            s.flush()
            return _run(row)

    def list_runs(self, scheme_id: int) -> list[StoredRun]:
        with self._tx() as s:
            if s.get(SchemeRow, scheme_id) is None:
                raise NotFound(f"no scheme with id {scheme_id}")
            rows = s.scalars(
                select(RunRow).where(RunRow.scheme_id == scheme_id).order_by(RunRow.id)
            ).all()
            return [_run(r) for r in rows]

    def get_run(self, run_id: int) -> tuple[StoredRun, dict[str, Any]]:
        with self._tx() as s:
            row = s.get(RunRow, run_id)
            if row is None:
                raise NotFound(f"no run with id {run_id}")
            return _run(row), decompress(row.result_zlib)


def _on_connect(dbapi_connection: Any, connection_record: Any) -> None:
    cur = dbapi_connection.cursor()
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute("PRAGMA synchronous=FULL")
    cur.execute("PRAGMA foreign_keys=ON")
    cur.close()
