"""The service's study runner: studies wait in a queue and run one at a time in a thread of
their own, their variants in local worker processes (VSDYN_STUDY_WORKERS) or on a Dask
cluster (VSDYN_DASK_SCHEDULER); finished points are stored as they arrive."""

from __future__ import annotations

import concurrent.futures as cf
import logging
import queue
import threading
from typing import Any

from vsdyn.api.settings import Settings
from vsdyn.api.study_storage import ACTIVE, StudyStore
from vsdyn.studies import load_study, plan
from vsdyn.studies.execute import SchedulerError, local_pool, run_points

log = logging.getLogger("vsdyn.api")


class StudyManager:
    def __init__(self, settings: Settings, store: StudyStore) -> None:
        self.settings = settings
        self.store = store
        self._queue: queue.Queue[int | None] = queue.Queue()
        self._stops: dict[int, threading.Event] = {}
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._pool: cf.ProcessPoolExecutor | None = None
        self.closed = threading.Event()

    def _ensure_thread(self) -> None:
        with self._lock:
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(
                    target=self._loop, name="vsdyn-studies", daemon=True
                )
                self._thread.start()

    def submit(self, study_id: int) -> None:
        with self._lock:
            self._stops.setdefault(study_id, threading.Event())
        self._queue.put(study_id)
        self._ensure_thread()

    def resume(self) -> None:
        """Queue the studies a previous run of the service left unfinished."""
        for sid in self.store.active():
            self.submit(sid)

    def cancel(self, study_id: int) -> None:
        """Stop a submitted study (one not submitted here is stopped by its status)."""
        with self._lock:
            ev = self._stops.get(study_id)
        if ev is not None:
            ev.set()

    def close(self) -> None:
        """Stop at once; a running study stays 'running' in the database and is resumed
        when the service starts again."""
        self.closed.set()
        with self._lock:
            for ev in self._stops.values():
                ev.set()
        self._queue.put(None)
        if self._thread is not None:
            self._thread.join(10)
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)

    def _loop(self) -> None:
        while not self.closed.is_set():
            sid = self._queue.get()
            if sid is None:
                return
            try:
                self._run(sid)
            except Exception as exc:  # never lose the thread; the study says why
                log.exception("study %s failed", sid)
                try:
                    self.store.set_status(sid, "failed", f"{type(exc).__name__}: {exc}", ACTIVE)
                except Exception:
                    pass

    def pool(self) -> cf.ProcessPoolExecutor | None:
        if self.settings.study_workers <= 1:
            return None
        if self._pool is None:
            self._pool = local_pool(self.settings.study_workers)
        return self._pool

    def _run(self, sid: int) -> None:
        with self._lock:
            stop = self._stops.setdefault(sid, threading.Event())
        try:
            self._run_study(sid, stop)
        finally:
            with self._lock:
                self._stops.pop(sid, None)

    def _run_study(self, sid: int, stop: threading.Event) -> None:
        try:
            info = self.store.get(sid)
        except LookupError:
            return
        if info.status not in ACTIVE or stop.is_set() or self.closed.is_set():
            return
        if not self.store.set_status(sid, "running", None, ACTIVE):
            return  # cancelled or deleted meanwhile
        p = plan(load_study(self.store.document(sid)), validated=True)
        have = self.store.points(sid)
        items = [(i, v) for i, v in enumerate(p.variants()) if i not in have]

        def on_points(points: list[Any]) -> None:
            self.store.add_points(sid, points)

        try:
            finished = run_points(
                p.payload,
                items,
                on_points,
                workers=self.settings.study_workers,
                scheduler=self.settings.dask_scheduler,
                pool=self.pool(),
                stop=stop,
                max_wall_time=self.settings.max_wall_time,
            )
        except SchedulerError as exc:
            self.store.set_status(sid, "failed", str(exc), ACTIVE)
            return
        if finished and not self.closed.is_set():
            self.store.set_status(sid, "done", None, ("running",))
