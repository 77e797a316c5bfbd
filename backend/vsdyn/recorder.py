"""The recorder: the output grid, the rows the kernel writes on it, the events, and the
step callback that sees them as the run goes on (the seam for streaming)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vsdyn.layout import FloatArray
from vsdyn.result import Event, StepInfo
from vsdyn.scheme import Simulation

StepCallback = Callable[[StepInfo], bool | None]


def output_grid(sim: Simulation) -> FloatArray:
    """The output times: 0, dt, 2 dt, ... and t_end itself last."""
    n = sim.output_points()
    if n is None:
        raise ValueError("simulation: t_end and output_interval give no output grid")
    grid = np.arange(n, dtype=np.float64) * sim.interval()
    grid[-1] = sim.t_end
    return grid


class Recorder:
    def __init__(
        self,
        sim: Simulation,
        names: list[str],
        events: list[Event],
        callback: StepCallback | None,
    ) -> None:
        self.t_end = float(sim.t_end)
        self.grid = output_grid(sim)
        self.names = names
        # column-major: each series is one contiguous column (the kernel fills every row
        # up to next_out before anything reads it). At least 2 x 2: an array with one row or
        # column is C- and F-contiguous at once, numba would type it 'C' and compile the
        # whole kernel again (12 s) for a scheme that small
        self.out = np.empty((max(len(self.grid), 2), max(len(names), 2)), order="F")
        self.width = len(names)
        self.next_out = 0
        self.events = events
        self.callback = callback
        self.sent_rows = 0
        self.sent_events = 0

    def notify(self, t: float, final: bool = False) -> bool:
        """Hand the new rows and events to the callback; False if it asks to stop.

        Events at t itself wait (another resolve at t may add one before them), but the last
        call's (``final``); a waiting event goes first in the next call, with only the rows
        up to its time: a call's rows never come after its events."""
        if self.callback is None:
            return True
        sent = len(self.events)
        while not final and sent > self.sent_events and self.events[sent - 1].time >= t:
            sent -= 1
        while self.sent_events < sent:
            first = self.events[self.sent_events]
            n = self.sent_events
            while n < sent and self.events[n].time == first.time:
                n += 1
            upto = self.sent_rows
            while upto < self.next_out and self.grid[upto] <= first.time:
                upto += 1
            if not self._send(self.callback, t, upto, n):
                return False
        return self._send(self.callback, t, self.next_out, self.sent_events)

    def _send(self, callback: StepCallback, t: float, rows: int, events: int) -> bool:
        """The rows before index ``rows`` and the events before ``events`` not yet sent."""
        info = StepInfo(
            t=t,
            t_end=self.t_end,
            series_names=self.names,
            time=self.grid[self.sent_rows : rows].copy(),
            rows=self.out[self.sent_rows : rows, : self.width].copy(),
            events=self.events[self.sent_events : events],
        )
        self.sent_rows = rows
        self.sent_events = events
        return callback(info) is not False

    def series(self) -> tuple[FloatArray, dict[str, FloatArray]]:
        rows = self.out[: self.next_out]
        return self.grid[: self.next_out].copy(), {
            name: rows[:, k] for k, name in enumerate(self.names)
        }
