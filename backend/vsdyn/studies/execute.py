"""Running a study's variants: in this process, in local worker processes (the default), or
on a ``dask.distributed`` cluster. Every path runs the same :func:`run_chunk` on the same
payload, so the numbers are the same wherever they were computed."""

from __future__ import annotations

import concurrent.futures as cf
import csv
import hashlib
import io
import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from vsdyn.studies.batch import Batch, Plan, plan, run_point
from vsdyn.studies.study import Study, load_study

# figures (or None) and the error (or None) of the variant with this index
Point = tuple[int, list[float | None] | None, str | None]
Chunk = list[tuple[int, list[float]]]
# fewer variants than this run in the calling process by default (workers cost a start)
IN_PROCESS_BELOW = 32
# variants per task: few enough for prompt progress and cancel (a running task finishes)
MAX_CHUNK = 8


class SchedulerError(RuntimeError):
    """The Dask scheduler cannot be used (unreachable, distributed not installed)."""


class Stop(Protocol):
    def is_set(self) -> bool: ...


_BATCHES: dict[str, Batch] = {}  # per process: a study's compiled batch, built once


def run_chunk(
    payload: dict[str, Any],
    chunk: Chunk,
    max_wall_time: float | None = None,
    stop: Stop | None = None,
) -> list[Point]:
    """The points of ``chunk`` (in a worker process, a Dask worker or here). ``stop`` (in
    this process only) ends the chunk at once: the run it interrupts is left out."""
    key = hashlib.sha256(json.dumps([payload, max_wall_time], sort_keys=True).encode()).hexdigest()
    batch = _BATCHES.get(key)
    if batch is None:
        try:
            batch = Batch(payload, max_wall_time)
        except Exception as exc:  # the base itself cannot run: every point says why
            return [(i, None, f"{type(exc).__name__}: {exc}") for i, _ in chunk]
        if len(_BATCHES) >= 4:
            _BATCHES.pop(next(iter(_BATCHES)))
        _BATCHES[key] = batch
    out: list[Point] = []
    for i, values in chunk:
        if stop is not None and stop.is_set():
            break
        figs, err = run_point(batch, values, stop)
        if stop is not None and stop.is_set():
            break
        out.append((i, figs, err))
    return out


def chunks(items: list[tuple[int, list[float]]], workers: int) -> list[Chunk]:
    size = max(1, min(MAX_CHUNK, math.ceil(len(items) / max(1, 4 * workers))))
    return [items[k : k + size] for k in range(0, len(items), size)]


def _context() -> Any:
    try:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["vsdyn", "vsdyn.studies.execute"])
        return ctx
    except ValueError:
        return multiprocessing.get_context("spawn")


def local_pool(workers: int) -> cf.ProcessPoolExecutor:
    """Worker processes for studies (forkserver: safe beside a server's threads)."""
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=_context())


def run_points(
    payload: dict[str, Any],
    items: list[tuple[int, list[float]]],
    on_points: Callable[[list[Point]], None],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    pool: cf.Executor | None = None,
    stop: Stop | None = None,
    max_wall_time: float | None = None,
) -> bool:
    """Run every item, handing each finished chunk's points to ``on_points``; False when
    ``stop`` was set before the end (pending work is cancelled)."""
    if not items:
        return True

    def stopped() -> bool:
        return stop is not None and stop.is_set()

    if scheduler:
        return _run_dask(payload, items, on_points, scheduler, stopped, max_wall_time)
    if pool is None and workers <= 1:
        for c in chunks(items, 1):
            if stopped():
                return False
            on_points(run_chunk(payload, c, max_wall_time, stop))
        return not stopped()
    own = pool is None
    executor = pool if pool is not None else local_pool(workers)
    todo = chunks(items, workers)
    futures = {executor.submit(run_chunk, payload, c, max_wall_time): c for c in todo}
    try:
        for fut in _as_completed(futures, stopped):
            on_points(_points(fut, futures[fut]))
        return not stopped()
    finally:
        for f in futures:
            f.cancel()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def _as_completed(futures: Iterable[cf.Future[Any]], stopped: Callable[[], bool]) -> Any:
    pending = set(futures)
    while pending:
        if stopped():
            return
        done, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
        yield from done


def _points(fut: Any, chunk: Chunk) -> list[Point]:
    try:
        out: list[Point] = [(int(i), f, e) for i, f, e in fut.result()]
        return out
    except Exception as exc:  # a worker died: its variants failed, the study goes on
        return [(i, None, f"the worker failed: {type(exc).__name__}: {exc}") for i, _ in chunk]


def _run_dask(
    payload: dict[str, Any],
    items: list[tuple[int, list[float]]],
    on_points: Callable[[list[Point]], None],
    scheduler: str,
    stopped: Callable[[], bool],
    max_wall_time: float | None,
) -> bool:
    try:
        from distributed import Client
    except ImportError:
        raise SchedulerError(
            "dask.distributed is not installed (pip install 'vsdyn[cluster]')"
        ) from None
    try:
        client = Client(scheduler, timeout="10s", set_as_default=False)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
    with client:
        n = max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))
        todo = chunks(items, n)
        futures = [client.submit(run_chunk, payload, c, max_wall_time, pure=False) for c in todo]
        by_key = {f.key: c for f, c in zip(futures, todo, strict=True)}
        pending = set(futures)
        try:
            while pending:
                if stopped():
                    return False
                finished = [f for f in pending if f.done()]  # type: ignore[no-untyped-call]
                for fut in finished:
                    on_points(_points(fut, by_key[fut.key]))
                pending.difference_update(finished)
                if not finished:
                    time.sleep(0.05)
            return True
        finally:
            client.cancel(list(pending))  # type: ignore[no-untyped-call]


# --- the table of a study ------------------------------------------------------------------


@dataclass
class StudyTable:
    """A study's results: ``rows[i]`` is variant i (parameter values, then figures; None for
    a figure not computed or undefined), ``failed`` the variants that failed and why."""

    name: str
    columns: list[str]
    n_parameters: int
    rows: list[list[float | None]]
    failed: list[dict[str, Any]] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        k = self.columns.index(name)
        return np.array([np.nan if r[k] is None else r[k] for r in self.rows], dtype=float)

    def to_dict(self) -> dict[str, Any]:
        return {"columns": self.columns, "rows": self.rows, "failed": self.failed}

    def to_json(self, path: str | Path | None = None) -> str:
        text = json.dumps({"name": self.name, **self.to_dict()})
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    def csv_text(self) -> str:
        return table_csv(self.columns, self.rows, self.failed)

    def to_csv(self, path: str | Path) -> None:
        Path(path).write_text(self.csv_text(), encoding="utf-8")


def table_csv(
    columns: list[str], rows: list[list[float | None]], failed: list[dict[str, Any]]
) -> str:
    """``index,<columns...>,error``: one line per variant, empty cells for null."""
    errors = {int(f["index"]): str(f["error"]) for f in failed}
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow(["index", *columns, "error"])
    for i, row in enumerate(rows):
        w.writerow([i, *("" if v is None else repr(float(v)) for v in row), errors.get(i, "")])
    return buf.getvalue()


def default_workers(total: int) -> int:
    return 1 if total < IN_PROCESS_BELOW else max(1, os.cpu_count() or 1)


def sweep(
    study: Any,
    *,
    parameters: list[dict[str, Any]] | None = None,
    figures: list[dict[str, Any]] | None = None,
    design: Any = "grid",
    name: str = "Untitled study",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], Any] | None = None,
    cancel: Stop | None = None,
    max_wall_time: float | None = None,
) -> StudyTable:
    """Run a study and return its table.

    ``study``: a ``vsdyn.study/1`` document (path, JSON text, dict or :class:`Study`); or a
    scheme (anything ``vsdyn.load_scheme`` reads) with ``parameters`` and ``figures`` given
    here. ``workers``: local processes (0 or 1: this process; default one per core, in this
    process for fewer than 32 variants); ``scheduler``: a Dask scheduler address such as
    ``tcp://host:8786`` instead. ``progress(done, total)`` is called as variants finish;
    ``cancel.set()`` stops the study (the table then holds what was done).
    Raises :class:`vsdyn.StudyError` (or ``SchemeInvalid``) for a bad study, before any run.
    """
    if parameters is not None or figures is not None:
        from vsdyn.scheme import load_scheme

        doc: Any = {
            "format": "vsdyn.study/1",
            "name": name,
            "scheme": load_scheme(study).to_dict(),
            "parameters": parameters or [],
            "design": design,
            "figures": figures or [],
        }
        study = doc
    p = plan(load_study(study))
    return run_plan(p, workers=workers, scheduler=scheduler, progress=progress, cancel=cancel,
                    max_wall_time=max_wall_time)  # fmt: skip


def run_plan(
    p: Plan,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], Any] | None = None,
    cancel: Stop | None = None,
    max_wall_time: float | None = None,
) -> StudyTable:
    variants = p.variants()
    n_par = len(p.refs)
    n_fig = len(p.columns) - n_par
    rows: list[list[float | None]] = [[*v, *([None] * n_fig)] for v in variants]
    failed: list[dict[str, Any]] = []
    done = [0]

    def on_points(points: list[Point]) -> None:
        for i, figs, err in points:
            if figs is None:
                failed.append({"index": i, "error": err or "failed"})
            else:
                rows[i][n_par:] = figs
        done[0] += len(points)
        if progress is not None:
            progress(done[0], p.total)

    run_points(
        p.payload,
        list(enumerate(variants)),
        on_points,
        workers=default_workers(p.total) if workers is None else workers,
        scheduler=scheduler,
        stop=cancel,
        max_wall_time=max_wall_time,
    )
    failed.sort(key=lambda f: int(f["index"]))
    return StudyTable(p.study.name, p.columns, n_par, rows, failed)


__all__ = ["Study", "StudyTable", "load_study", "run_chunk", "run_points", "sweep"]
