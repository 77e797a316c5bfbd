"""Limits and the execution of solver runs in worker threads.

A run goes to a worker thread (``anyio.to_thread.run_sync``) behind a capacity limiter, so
that the event loop keeps answering and at most ``max_concurrent_runs`` solvers use the CPU.
The solver's ``step_callback`` is the only place a run can be stopped: it returns False when
the client cancelled or went away, or when the wall-time limit has passed.
"""

from __future__ import annotations

import asyncio
import math
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import anyio
import anyio.to_thread

import vsdyn
from vsdyn.api import checks
from vsdyn.api.checks import CheckTimeout, shared_pool
from vsdyn.api.settings import Settings
from vsdyn.result import Result, StepInfo
from vsdyn.scheme import Scheme
from vsdyn.validate import Diagnostic

StepHook = Callable[[StepInfo], bool | None]
T = TypeVar("T")


class LimitExceeded(ValueError):
    """A request is over one of the configured limits (answered with 422)."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.path = path
        self.message = message


class Busy(Exception):
    """Every slot is taken and the queue is full, or the wait was too long (503)."""

    def __init__(self, message: str, retry_after: int) -> None:
        super().__init__(message)
        self.message = message
        self.retry_after = retry_after


def output_points(scheme: Scheme) -> int | None:
    """Number of output points a run makes, or None if the interval is not usable."""
    try:
        return scheme.simulation.output_points()  # the validator reports unusable ones
    except (OverflowError, ValueError) as exc:  # e.g. output_interval = 5e-324
        raise LimitExceeded(
            "simulation.output_interval",
            f"t_end / output_interval cannot be counted ({exc}); it must give at most "
            f"the VSDYN_MAX_OUTPUT_POINTS limit of output points",
        ) from exc


def check_counts(body: Any, settings: Settings) -> None:
    """The count limits on a scheme still as parsed JSON (``body`` or ``body["scheme"]``), so
    that an oversized scheme is refused before the model is built (the costly part)."""
    candidates = [body, body.get("scheme")] if isinstance(body, dict) else []
    for raw in candidates:
        if not isinstance(raw, dict):
            continue
        for path, limit, env in (
            ("masses", settings.max_masses, "VSDYN_MAX_MASSES"),
            ("devices", settings.max_devices, "VSDYN_MAX_DEVICES"),
            ("loads", settings.max_loads, "VSDYN_MAX_LOADS"),
        ):
            items = raw.get(path)
            if isinstance(items, list) and len(items) > limit:
                raise LimitExceeded(
                    path, f"{len(items)} {path} exceed the limit of {limit} ({env})"
                )
        devices = raw.get("devices")
        if isinstance(devices, list):
            total = 0
            for i, device in enumerate(devices):
                links = device.get("links") if isinstance(device, dict) else None
                if isinstance(links, list):
                    total += len(links)
                    if len(links) > settings.max_links_per_device:
                        raise LimitExceeded(
                            f"devices[{i}].links",
                            f"{len(links)} links exceed the limit of "
                            f"{settings.max_links_per_device} per device "
                            "(VSDYN_MAX_LINKS_PER_DEVICE)",
                        )
            if total > settings.max_links:
                raise LimitExceeded(
                    "devices",
                    f"{total} links in all exceed the limit of {settings.max_links} "
                    "(VSDYN_MAX_LINKS)",
                )


def check_limits(scheme: Scheme, settings: Settings) -> None:
    """Raise :class:`LimitExceeded` naming the field and the setting if a limit is passed."""
    for path, count, limit, env in (
        ("masses", len(scheme.masses), settings.max_masses, "VSDYN_MAX_MASSES"),
        ("devices", len(scheme.devices), settings.max_devices, "VSDYN_MAX_DEVICES"),
        ("loads", len(scheme.loads), settings.max_loads, "VSDYN_MAX_LOADS"),
    ):
        if count > limit:
            raise LimitExceeded(path, f"{count} {path} exceed the limit of {limit} ({env})")
    total = 0
    for i, device in enumerate(scheme.devices):
        n = len(device.links)
        total += n
        if n > settings.max_links_per_device:
            raise LimitExceeded(
                f"devices[{i}].links",
                f"{n} links exceed the limit of {settings.max_links_per_device} per device "
                "(VSDYN_MAX_LINKS_PER_DEVICE)",
            )
    if total > settings.max_links:
        raise LimitExceeded(
            "devices",
            f"{total} links in all exceed the limit of {settings.max_links} (VSDYN_MAX_LINKS)",
        )
    t_end = scheme.simulation.t_end
    if not t_end <= settings.max_t_end:
        raise LimitExceeded(
            "simulation.t_end",
            f"t_end = {t_end} s exceeds the limit of {settings.max_t_end} s (VSDYN_MAX_T_END)",
        )
    points = output_points(scheme)
    if points is None and scheme.simulation.output_interval is not None:
        if not math.isfinite(scheme.simulation.output_interval):
            raise LimitExceeded("simulation.output_interval", "must be a finite number")
    if points is not None and not points <= settings.max_output_points:
        raise LimitExceeded(
            "simulation.output_interval",
            f"t_end / output_interval gives {points} output points, more than the limit of "
            f"{settings.max_output_points} (VSDYN_MAX_OUTPUT_POINTS)",
        )


def result_values(scheme: Scheme, series: int) -> int:
    """Numbers in the result of a run: output points x (series + time)."""
    return (output_points(scheme) or 0) * (series + 1)


def check_result_size(
    scheme: Scheme, series: int, settings: Settings, streamed: bool = False
) -> None:
    """Refuse a run whose result would hold more than VSDYN_MAX_RESULT_VALUES numbers
    (VSDYN_MAX_STREAM_VALUES for the WebSocket, which sends it in bounded pieces)."""
    points = output_points(scheme) or 0
    values = result_values(scheme, series)
    limit, env = (
        (settings.max_stream_values, "VSDYN_MAX_STREAM_VALUES")
        if streamed
        else (settings.max_result_values, "VSDYN_MAX_RESULT_VALUES")
    )
    if values > limit:
        raise LimitExceeded(
            "simulation.output_interval",
            f"the result would hold {points} output points x {series + 1} columns = {values} "
            f"numbers, more than the limit of {limit} ({env}): raise output_interval or "
            "shorten t_end",
        )


class CheckFailed(ValueError):
    """The pre-solver work raised a plain ValueError (e.g. an unknown mass for the gear
    table) or an overflow: 422 with its message."""


def _result(outcome: tuple[str, Any]) -> Any:
    """The value of a check's outcome, or its exception raised here."""
    kind, value = outcome
    if kind == "ok":
        return value
    if kind == "invalid":
        raise vsdyn.SchemeInvalid([Diagnostic(**d) for d in value])
    if kind == "scheme":
        raise vsdyn.SchemeError(value)
    if kind == "value":
        raise CheckFailed(value)
    raise RuntimeError(f"the check failed: {value}")


def clean_json(x: Any) -> Any:
    """Replace non-finite floats (not valid JSON) by None, recursively."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): clean_json(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean_json(v) for v in x]
    if hasattr(x, "item") and callable(x.item):  # numpy scalar
        return clean_json(x.item())
    return x


class Runner:
    """Runs simulations for one app: a bounded number at once, each under the wall-time limit,
    with a bounded queue; and the checks before them (validation, SRM, gear table) in their
    own bounded pool of threads, each under a time budget."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self._limiter: anyio.CapacityLimiter | None = None
        self._check_limiter: anyio.CapacityLimiter | None = None
        self.active = 0
        self.checking = 0  # check threads that are running (abandoned ones included)
        self.waiting = {"runs": 0, "checks": 0}
        self._lock = threading.Lock()

    @property
    def limiter(self) -> anyio.CapacityLimiter:
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(max(1, self.settings.max_concurrent_runs))
        return self._limiter

    @property
    def check_limiter(self) -> anyio.CapacityLimiter:
        if self._check_limiter is None:
            self._check_limiter = anyio.CapacityLimiter(max(1, self.settings.max_concurrent_checks))
        return self._check_limiter

    def ensure_run_capacity(self) -> None:
        """Busy at once when a run could only be queued and the queue is full: no check is
        worth its CPU then."""
        if self.limiter.available_tokens < 1 and (
            self.waiting["runs"] >= self.settings.max_queued_runs
        ):
            raise Busy(
                f"busy: every solver slot is taken and {self.waiting['runs']} requests already "
                "wait (the limit of VSDYN_MAX_QUEUED_RUNS); retry later",
                max(1, math.ceil(min(self.settings.queue_timeout, 5.0))),
            )

    def ensure_check_capacity(self) -> None:
        """Busy at once when a check could only be queued and that queue is full."""
        if self.check_limiter.available_tokens < 1 and (
            self.waiting["checks"] >= self.settings.max_queued_checks
        ):
            raise Busy(
                f"busy: every check slot is taken and {self.waiting['checks']} requests "
                "already wait (the limit of VSDYN_MAX_QUEUED_CHECKS); retry later",
                max(1, math.ceil(min(self.settings.queue_timeout, 5.0))),
            )

    async def _acquire(self, limiter: anyio.CapacityLimiter, token: object, kind: str) -> None:
        """Take a slot, or wait in a bounded queue for at most VSDYN_QUEUE_TIMEOUT."""
        try:
            limiter.acquire_on_behalf_of_nowait(token)
            return
        except anyio.WouldBlock:
            pass
        s = self.settings
        max_waiting, env = (
            (s.max_queued_runs, "VSDYN_MAX_QUEUED_RUNS")
            if kind == "runs"
            else (s.max_queued_checks, "VSDYN_MAX_QUEUED_CHECKS")
        )
        retry = max(1, math.ceil(min(s.queue_timeout, 5.0)))
        if self.waiting[kind] >= max_waiting:
            raise Busy(
                f"busy: every slot is taken and {self.waiting[kind]} requests already wait for "
                f"{kind} (the limit of {env}); retry later",
                retry,
            )
        self.waiting[kind] += 1
        try:
            with anyio.fail_after(s.queue_timeout):
                await limiter.acquire_on_behalf_of(token)
        except TimeoutError:
            raise Busy(
                f"busy: no slot for {kind} within {s.queue_timeout:g} s (VSDYN_QUEUE_TIMEOUT); "
                "retry later",
                retry,
            ) from None
        finally:
            self.waiting[kind] -= 1

    async def check(self, what: str, name: str, *args: Any) -> Any:
        """The pre-solver work ``name`` (see :mod:`vsdyn.api.checks`) on ``args``, at most
        VSDYN_MAX_CONCURRENT_CHECKS at once (a bounded queue for more), answered within
        VSDYN_MAX_CHECK_TIME (422 past it).

        With VSDYN_CHECK_WORKERS=process (the default) the work runs in a worker process
        that is killed at the budget. With =thread it runs in a thread, which Python cannot
        stop: the request is answered at the budget, but the thread keeps its slot until it
        ends, so the CPU spent on checks stays bounded by the number of slots."""
        limiter = self.check_limiter
        token = object()
        await self._acquire(limiter, token, "checks")
        budget = self.settings.max_check_time
        if self.settings.check_workers == "process":
            pool = shared_pool(max(1, self.settings.max_concurrent_checks))
            try:
                with self._lock:
                    self.checking += 1
                outcome = await anyio.to_thread.run_sync(pool.call, name, args, budget)
            except CheckTimeout:
                raise self._over_budget(what, budget) from None
            finally:
                with self._lock:
                    self.checking -= 1
                limiter.release_on_behalf_of(token)
        else:
            outcome = await self._check_in_thread(what, name, args, limiter, token, budget)
        return _result(outcome)

    def _over_budget(self, what: str, budget: float) -> LimitExceeded:
        return LimitExceeded(
            "(scheme)",
            f"{what} took longer than the budget of {budget:g} s (VSDYN_MAX_CHECK_TIME): "
            "make the scheme smaller",
        )

    async def _check_in_thread(
        self,
        what: str,
        name: str,
        args: tuple[Any, ...],
        limiter: anyio.CapacityLimiter,
        token: object,
        budget: float,
    ) -> tuple[str, Any]:
        loop = asyncio.get_running_loop()
        state = ["pending"]  # -> "running" in the thread, or "abandoned" before it started
        lock = threading.Lock()

        def release() -> None:
            limiter.release_on_behalf_of(token)

        def work() -> tuple[str, Any]:
            with lock:
                if state[0] == "abandoned":
                    return "failed", "abandoned"
                state[0] = "running"
            with self._lock:
                self.checking += 1
            try:
                return checks.outcome(name, args)
            finally:
                with self._lock:
                    self.checking -= 1
                try:
                    loop.call_soon_threadsafe(release)
                except RuntimeError:  # the loop is closed: nothing waits any more
                    pass

        try:
            with anyio.fail_after(budget):
                return await anyio.to_thread.run_sync(work, abandon_on_cancel=True)
        except TimeoutError:
            with lock:
                never_started = state[0] == "pending"
                state[0] = "abandoned" if never_started else state[0]
            if never_started:
                release()
            raise self._over_budget(what, budget) from None

    def run_sync(
        self,
        scheme: Scheme,
        on_step: StepHook | None = None,
        stop: threading.Event | None = None,
        spent: float = 0.0,
        warnings: list[str] | None = None,
    ) -> Result:
        """Run in the calling thread (a worker). Raises the core's SchemeInvalid and
        SimulationError as they come. ``spent``: seconds already used by the checks of this
        request, counted against the wall-time limit."""
        limit = self.settings.max_wall_time
        # the clock starts at the stepper's first report: the first run after a start may
        # also compile the kernel (numba, ~100 s with a cold cache), which is not the run's
        deadline: list[float] = []
        why: list[str] = []

        def callback(info: StepInfo) -> bool | None:
            if on_step is not None and on_step(info) is False:
                why.append("")
                return False
            if stop is not None and stop.is_set():
                why.append("cancelled by the client")
                return False
            now = time.monotonic()
            if not deadline:
                deadline.append(now + limit - spent)
            if now > deadline[0]:
                why.append(
                    f"stopped at t = {info.t:.6g} s: the wall-time limit of {limit:g} s per run "
                    "was reached (VSDYN_MAX_WALL_TIME)"
                )
                return False
            return None

        with self._lock:
            self.active += 1
        try:
            if warnings is None:  # not validated yet
                result = vsdyn.simulate(scheme, step_callback=callback)
            else:  # validated by the checks of this request, once
                result = vsdyn.simulate(scheme, step_callback=callback, validated=True)
                result.summary["warnings"] = warnings
        finally:
            with self._lock:
                self.active -= 1
        if result.status == "stopped" and why and why[0]:
            result.message = why[0]
        return result

    async def run(
        self,
        scheme: Scheme,
        on_step: StepHook | None = None,
        stop: threading.Event | None = None,
        spent: float = 0.0,
        warnings: list[str] | None = None,
    ) -> Result:
        """Run in a worker thread; waits for a free slot first (bounded queue, else Busy).
        The slot is held until the solver thread has returned."""
        token = object()
        await self._acquire(self.limiter, token, "runs")
        try:
            return await anyio.to_thread.run_sync(
                self.run_sync, scheme, on_step, stop, spent, warnings
            )
        finally:
            self.limiter.release_on_behalf_of(token)
