"""Limits and the execution of solver runs in worker threads.

A run goes to a worker thread (``anyio.to_thread.run_sync``) behind a capacity limiter, so
that the event loop keeps answering and at most ``max_concurrent_runs`` solvers use the CPU.
The solver's ``step_callback`` is the only place a run can be stopped: it returns False when
the client cancelled or went away, or when the wall-time limit has passed.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

import anyio
import anyio.to_thread

import vsdyn
from vsdyn.api.settings import Settings
from vsdyn.result import Result, StepInfo
from vsdyn.scheme import Scheme

StepHook = Callable[[StepInfo], bool | None]


class LimitExceeded(ValueError):
    """A request is over one of the configured limits (answered with 422)."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.path = path
        self.message = message


def output_points(scheme: Scheme) -> int | None:
    """Number of output points a run makes, or None if the interval is not usable."""
    return scheme.simulation.output_points()  # the validator reports unusable ones


def check_limits(scheme: Scheme, settings: Settings) -> None:
    """Raise :class:`LimitExceeded` naming the field and the setting if a limit is passed."""
    for path, count, limit, env in (
        ("masses", len(scheme.masses), settings.max_masses, "VSDYN_MAX_MASSES"),
        ("devices", len(scheme.devices), settings.max_devices, "VSDYN_MAX_DEVICES"),
        ("loads", len(scheme.loads), settings.max_loads, "VSDYN_MAX_LOADS"),
    ):
        if count > limit:
            raise LimitExceeded(path, f"{count} {path} exceed the limit of {limit} ({env})")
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
    """Runs simulations for one app: a bounded number at once, each under the wall-time limit."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self._limiter: anyio.CapacityLimiter | None = None
        self.active = 0
        self._lock = threading.Lock()

    @property
    def limiter(self) -> anyio.CapacityLimiter:
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(max(1, self.settings.max_concurrent_runs))
        return self._limiter

    def run_sync(
        self, scheme: Scheme, on_step: StepHook | None = None, stop: threading.Event | None = None
    ) -> Result:
        """Run in the calling thread (a worker). Raises the core's SchemeInvalid and
        SimulationError as they come."""
        limit = self.settings.max_wall_time
        deadline = time.monotonic() + limit
        why: list[str] = []

        def callback(info: StepInfo) -> bool | None:
            if on_step is not None and on_step(info) is False:
                why.append("")
                return False
            if stop is not None and stop.is_set():
                why.append("cancelled by the client")
                return False
            if time.monotonic() > deadline:
                why.append(
                    f"stopped at t = {info.t:.6g} s: the wall-time limit of {limit:g} s per run "
                    "was reached (VSDYN_MAX_WALL_TIME)"
                )
                return False
            return None

        with self._lock:
            self.active += 1
        try:
            result = vsdyn.simulate(scheme, step_callback=callback)
        finally:
            with self._lock:
                self.active -= 1
        if result.status == "stopped" and why and why[0]:
            result.message = why[0]
        return result

    async def run(
        self, scheme: Scheme, on_step: StepHook | None = None, stop: threading.Event | None = None
    ) -> Result:
        """Run in a worker thread; waits for a free slot first."""
        return await anyio.to_thread.run_sync(
            self.run_sync, scheme, on_step, stop, limiter=self.limiter
        )
