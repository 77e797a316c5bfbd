"""The pre-solver work (validation, SRM, gear table) in worker processes that can be killed.

The rank checks of a large scheme can take minutes of pure-Python CPU, and Python cannot stop
a thread. So each check runs in one of ``VSDYN_MAX_CONCURRENT_CHECKS`` persistent worker
processes; a check past its time budget (``VSDYN_MAX_CHECK_TIME``) is answered with 422 and
its process is killed (and started again on the next use): the CPU spent on checks is bounded
by the number of workers times the budget.

The workers are started by a ``forkserver`` that has imported vsdyn (safe with the server's
threads, and a killed worker is replaced in milliseconds); they are shared by every
app of the interpreter with the same number of workers (one app in production; many in tests).
"""

from __future__ import annotations

import logging
import math
import multiprocessing
import queue
import threading
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

log = logging.getLogger("vsdyn.api")

# --- in the worker process ---------------------------------------------------------------


def _clean(x: Any) -> Any:
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and callable(x.item):
        return _clean(x.item())
    return x


def _do(name: str, args: tuple[Any, ...]) -> Any:
    import vsdyn

    if name == "validate":
        return [d.to_dict() for d in vsdyn.validate(args[0])]
    if name == "prepare":
        scheme = args[0]
        diags = vsdyn.validate(scheme)
        errors = [d for d in diags if d.severity == "error"]
        if errors:
            raise vsdyn.SchemeInvalid(errors)
        # validated once here: the run is told so, and gets the warnings from here
        return vsdyn.series_names(scheme, validated=True), [d.message for d in diags]
    if name == "srm":
        return _clean(vsdyn.srm(args[0]).to_dict())
    if name == "gears":
        scheme, inp, out = args
        return _clean(vsdyn.gear_table(scheme, inp, out).to_dict())
    if name == "sleep":  # for the tests of the time budget
        import time

        time.sleep(float(args[0]))
        return None
    raise ValueError(f"unknown check {name!r}")


def outcome(name: str, args: tuple[Any, ...]) -> tuple[str, Any]:
    import vsdyn

    try:
        return "ok", _do(name, args)
    except vsdyn.SchemeInvalid as exc:
        return "invalid", [d.to_dict() for d in exc.diagnostics]
    except vsdyn.SchemeError as exc:
        return "scheme", str(exc)
    except (OverflowError, ValueError, ZeroDivisionError, RecursionError) as exc:
        return "value", str(exc)
    except Exception as exc:  # reported, never a crash of the worker
        return "failed", f"{type(exc).__name__}: {exc}"


def worker_main(conn: Connection) -> None:
    import vsdyn  # noqa: F401 - the import is the slow part of a start: before "ready"

    conn.send(("ready", None))
    while True:
        try:
            name, args = conn.recv()
        except (EOFError, OSError):
            return
        conn.send(outcome(name, args))


# --- in the server -----------------------------------------------------------------------


class CheckTimeout(Exception):
    pass


def _context() -> Any:
    """forkserver with vsdyn preloaded: a new worker is a fork of a process that has already
    imported it (milliseconds, not the second of an import), and the server's threads are
    never forked. spawn where there is no forkserver."""
    global _ctx
    if _ctx is None:
        try:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(["vsdyn", "vsdyn.api.checks"])
            _ctx = ctx
        except ValueError:
            _ctx = multiprocessing.get_context("spawn")
    return _ctx


_ctx: Any = None


class CheckWorker:
    """One worker process: ``call`` blocks (run it in a thread) until the answer or the
    timeout, which kills the process."""

    def __init__(self) -> None:
        self._ctx = _context()
        self.process: BaseProcess | None = None
        self.conn: Connection | None = None
        self.started = 0  # processes started so far (the tests read it)
        self.warned = False

    def start(self) -> None:
        parent, child = self._ctx.Pipe()
        proc = self._ctx.Process(target=worker_main, args=(child,), name="vsdyn-check", daemon=True)
        proc.start()
        child.close()
        self.process, self.conn = proc, parent
        self.started += 1
        # wait until vsdyn is imported, so that a check's budget is the check's own time
        if not parent.poll(120) or parent.recv() != ("ready", None):
            self.kill()
            raise RuntimeError("the check worker did not start")

    def kill(self) -> None:
        if self.process is not None:
            self.process.kill()
            self.process.join(5)
        if self.conn is not None:
            self.conn.close()
        self.process, self.conn = None, None

    def call(self, name: str, args: tuple[Any, ...], timeout: float) -> tuple[str, Any]:
        if self.process is None or not self.process.is_alive():
            self.kill()
            try:
                self.start()
            except (RuntimeError, OSError, EOFError) as exc:
                # e.g. a program that embeds the app without an `if __name__ == "__main__"`
                # guard cannot spawn: check in this thread (still one per slot), say so once
                if not self.warned:
                    self.warned = True
                    log.warning("check workers cannot start (%s); checking in threads", exc)
                return outcome(name, args)
        assert self.conn is not None
        try:
            self.conn.send((name, args))
            if self.conn.poll(max(timeout, 0.0)):
                answer: tuple[str, Any] = self.conn.recv()
                return answer
        except (EOFError, OSError, BrokenPipeError):
            self.kill()
            return "failed", "the check worker died"
        self.kill()
        raise CheckTimeout


class CheckPool:
    """``size`` workers; a caller takes one for the duration of its call."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.workers = [CheckWorker() for _ in range(size)]
        self._free: queue.Queue[CheckWorker] = queue.Queue()
        for w in self.workers:
            self._free.put(w)

    def warm(self) -> None:
        """Start the worker processes (they import vsdyn: about a second each)."""
        taken = [self._free.get() for _ in self.workers]  # none is in use meanwhile
        try:
            for w in taken:
                if w.process is None:
                    w.start()
        finally:
            for w in taken:
                self._free.put(w)

    def call(self, name: str, args: tuple[Any, ...], timeout: float) -> tuple[str, Any]:
        worker = self._free.get()  # the caller holds a slot: one is free or being restarted
        try:
            return worker.call(name, args, timeout)
        finally:
            if worker.process is None:  # killed at the budget: start it again meanwhile
                threading.Thread(
                    target=self._restart, args=(worker,), name="vsdyn-check-restart", daemon=True
                ).start()
            else:
                self._free.put(worker)

    def _restart(self, worker: CheckWorker) -> None:
        try:
            worker.start()
        except (RuntimeError, OSError, EOFError):
            pass  # the next call tries again (or checks in its thread)
        finally:
            self._free.put(worker)

    def close(self) -> None:
        for w in self.workers:
            w.kill()


_pools: dict[int, CheckPool] = {}
_pools_lock = threading.Lock()


def shared_pool(size: int) -> CheckPool:
    with _pools_lock:
        pool = _pools.get(size)
        if pool is None:
            pool = _pools[size] = CheckPool(size)
        return pool
