"""SQLite persistence of studies and their finished points, beside schemes and runs
(the same database file and transactions as :mod:`vsdyn.api.storage`).

A point is stored as soon as its chunk finishes, so progress survives a restart and an
unfinished study can be resumed from the points it lacks.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import (
    ForeignKey,
    Integer,
    LargeBinary,
    String,
    Text,
    delete,
    select,
    update,
)
from sqlalchemy.orm import Mapped, mapped_column

import vsdyn
from vsdyn.api.storage import Base, NotFound, Storage, _now, _UTCDateTime, compress, decompress
from vsdyn.scheme import FORMAT as SCHEME_FORMAT

ACTIVE = ("queued", "running")


class StudyRow(Base):
    __tablename__ = "studies"
    # ids are never reused: a client (or a cancel) holding a deleted study's id never meets
    # another study under it
    __table_args__ = {"sqlite_autoincrement": True}

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    created: Mapped[datetime] = mapped_column(_UTCDateTime)
    status: Mapped[str] = mapped_column(String(20))
    total: Mapped[int] = mapped_column(Integer)
    done: Mapped[int] = mapped_column(Integer, default=0)
    failed: Mapped[int] = mapped_column(Integer, default=0)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    columns_json: Mapped[str] = mapped_column(Text)
    study_zlib: Mapped[bytes] = mapped_column(LargeBinary)
    scheme_format: Mapped[str] = mapped_column(String(40))
    vsdyn_version: Mapped[str] = mapped_column(String(40))


class PointRow(Base):
    __tablename__ = "study_points"

    study_id: Mapped[int] = mapped_column(
        ForeignKey("studies.id", ondelete="CASCADE"), primary_key=True
    )
    idx: Mapped[int] = mapped_column(Integer, primary_key=True)
    figures_json: Mapped[str | None] = mapped_column(Text, nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)


@dataclass
class StoredStudy:
    id: int
    name: str
    created: datetime
    status: str
    total: int
    done: int
    failed: int
    error: str | None
    columns: list[str]
    scheme_format: str
    vsdyn_version: str

    def info(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "status": self.status,
            "total": self.total,
            "done": self.done,
            "failed": self.failed,
            "error": self.error,
            "columns": self.columns,
            "created": self.created,
            "scheme_format": self.scheme_format,
            "vsdyn_version": self.vsdyn_version,
        }


def _study(row: StudyRow) -> StoredStudy:
    return StoredStudy(
        id=row.id,
        name=row.name,
        created=row.created,
        status=row.status,
        total=row.total,
        done=row.done,
        failed=row.failed,
        error=row.error,
        columns=json.loads(row.columns_json),
        scheme_format=row.scheme_format,
        vsdyn_version=row.vsdyn_version,
    )


class StudyStore:
    """Studies in the app's database (tables created on first use)."""

    def __init__(self, storage: Storage) -> None:
        self.storage = storage
        self._ready = False
        self._lock = threading.Lock()

    def _tx(self) -> Any:
        with self._lock:
            if not self._ready:
                tables = [StudyRow.__table__, PointRow.__table__]
                Base.metadata.create_all(self.storage.engine, tables=tables)  # type: ignore[arg-type]
                self._ready = True
        return self.storage._tx()

    def create(self, doc: dict[str, Any], total: int, columns: list[str]) -> StoredStudy:
        row = StudyRow(
            name=str(doc.get("name", ""))[:200],
            created=_now(),
            status="queued",
            total=total,
            done=0,
            failed=0,
            error=None,
            columns_json=json.dumps(columns),
            study_zlib=compress(doc),
            scheme_format=SCHEME_FORMAT,
            vsdyn_version=vsdyn.__version__,
        )
        with self._tx() as s:
            s.add(row)
            s.flush()
            return _study(row)

    def all(self) -> list[StoredStudy]:
        with self._tx() as s:
            return [_study(r) for r in s.scalars(select(StudyRow).order_by(StudyRow.id)).all()]

    def get(self, study_id: int) -> StoredStudy:
        with self._tx() as s:
            row = s.get(StudyRow, study_id)
            if row is None:
                raise NotFound(f"no study with id {study_id}")
            return _study(row)

    def document(self, study_id: int) -> dict[str, Any]:
        with self._tx() as s:
            row = s.get(StudyRow, study_id)
            if row is None:
                raise NotFound(f"no study with id {study_id}")
            return decompress(row.study_zlib)

    def set_status(
        self, study_id: int, status: str, error: str | None = None, when: tuple[str, ...] = ()
    ) -> bool:
        """Set the status (only from one of ``when`` if given); True if it changed."""
        with self._tx() as s:
            q = update(StudyRow).where(StudyRow.id == study_id)
            if when:
                q = q.where(StudyRow.status.in_(when))
            res = s.execute(q.values(status=status, error=error))
            return bool(getattr(res, "rowcount", 0))

    def add_points(
        self,
        study_id: int,
        points: list[tuple[int, list[float | None] | None, str | None]],
        when: tuple[str, ...] = ("running",),
    ) -> bool:
        """Store finished points (one transaction) and count them, only while the study's
        status is one of ``when``: a point that finishes after a cancel is dropped, so what a
        cancelled study shows is final. A point already stored (a chunk run twice) is kept
        as it was. Returns whether they were taken."""
        with self._tx() as s:
            if s.get(StudyRow, study_id) is None:
                return False  # deleted meanwhile
            have = set(
                s.scalars(
                    select(PointRow.idx).where(
                        PointRow.study_id == study_id, PointRow.idx.in_([p[0] for p in points])
                    )
                ).all()
            )
            new = [p for p in points if p[0] not in have]
            n_failed = sum(1 for p in new if p[1] is None)
            # the count first, conditional on the status: the same transaction writes both
            res = s.execute(
                update(StudyRow)
                .where(StudyRow.id == study_id, StudyRow.status.in_(when))
                .values(done=StudyRow.done + len(new), failed=StudyRow.failed + n_failed)
            )
            if not getattr(res, "rowcount", 0):
                return False  # cancelled (or finished) meanwhile
            for i, figs, err in new:
                s.add(
                    PointRow(
                        study_id=study_id,
                        idx=i,
                        figures_json=None if figs is None else json.dumps(figs),
                        error=err,
                    )
                )
            return True

    def points(self, study_id: int) -> dict[int, tuple[list[float | None] | None, str | None]]:
        with self._tx() as s:
            rows = s.execute(
                select(PointRow.idx, PointRow.figures_json, PointRow.error).where(
                    PointRow.study_id == study_id
                )
            ).all()
            return {
                r.idx: (None if r.figures_json is None else json.loads(r.figures_json), r.error)
                for r in rows
            }

    def active(self) -> list[int]:
        with self._tx() as s:
            return list(
                s.scalars(
                    select(StudyRow.id).where(StudyRow.status.in_(ACTIVE)).order_by(StudyRow.id)
                ).all()
            )

    def delete(self, study_id: int) -> None:
        with self._tx() as s:
            s.execute(delete(PointRow).where(PointRow.study_id == study_id))
            res = s.execute(delete(StudyRow).where(StudyRow.id == study_id))
            if getattr(res, "rowcount", 0) != 1:
                raise NotFound(f"no study with id {study_id}")
