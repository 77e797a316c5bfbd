"""The run: integrate between structure changes, locate them inside the step, apply the
logical equations (21)–(22) and go on (METHOD §4–5, the paper's Fig. 14).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np

from vsdyn import integrate as rk
from vsdyn.equations import (
    FloatArray,
    Model,
    SimulationError,
    Structure,
    compile_model,
    converter_moments,
)
from vsdyn.result import Event, Result, StepInfo
from vsdyn.scheme import Scheme, Simulation, load_scheme
from vsdyn.structure import initial_state, kinetic_energy
from vsdyn.validate import SchemeInvalid, require_valid

__all__ = ["SchemeInvalid", "SimulationError", "series_names", "simulate"]

DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-6
# a locked moment may exceed the static capacity by this fraction before it slips
CAPACITY_TOL = 1e-12
# event times are located to this fraction of the step (plus an absolute floor)
EVENT_XTOL = 1e-10
MAX_STEPS = 5_000_000
# the compiled kernel returns to Python (callback, progress) after this many steps
BATCH_STEPS = 256
FIRST_BATCH = 8  # the first rows reach a streaming client at once

StepCallback = Callable[[StepInfo], bool | None]


def output_grid(sim: Simulation) -> FloatArray:
    """The output times: 0, dt, 2 dt, ... and t_end itself last."""
    n = sim.output_points()
    if n is None:
        raise ValueError("simulation: t_end and output_interval give no output grid")
    grid = np.arange(n, dtype=np.float64) * sim.interval()
    grid[-1] = sim.t_end
    return grid


def series_names(scheme: Scheme | Model) -> list[str]:
    """Result series in their order (SCHEME-FORMAT "Results")."""
    model = scheme if isinstance(scheme, Model) else compile_model(load_scheme(scheme))
    srm = model.srm
    fric = [srm.devices[c] for c in model.fric]
    return (
        [f"omega.{m}" for m in srm.masses]
        + [f"torque.{d}" for d in srm.devices]
        + [f"torque.{d}" for d in model.tc_ids]
        + [f"torque.{d}.turbine" for d in model.tc_ids]
        + [f"lambda.{d}" for d in fric]
        + [f"power.{d}" for d in fric]
        + [f"work.{d}" for d in fric]
    )


def simulate(
    scheme: Any,
    *,
    t_end: float | None = None,
    output_interval: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    max_step: float | None = None,
    step_callback: StepCallback | None = None,
    engine: Literal["fast", "plain"] = "fast",
) -> Result:
    """Simulate a scheme (path, dict, JSON text, model or example name).

    Options override the scheme's ``simulation`` block. ``step_callback(info)`` is called
    as the run goes on (after every event and at least every few hundred steps) with the
    new output rows and events; returning ``False`` stops the run (``status == "stopped"``).
    ``engine="fast"`` steps in the compiled kernel of :mod:`vsdyn.fast`; ``"plain"`` is the
    same algorithm in numpy, step by step, kept as the reference.
    Raises :class:`SchemeInvalid` (with ``diagnostics``) or :class:`SimulationError`.
    """
    s = load_scheme(scheme)
    overrides = {
        "t_end": t_end,
        "output_interval": output_interval,
        "rtol": rtol,
        "atol": atol,
        "max_step": max_step,
    }
    if any(v is not None for v in overrides.values()):
        sim = s.simulation.model_copy(update={k: v for k, v in overrides.items() if v is not None})
        s = s.model_copy(update={"simulation": sim})
    warnings = require_valid(s)
    if engine not in ("fast", "plain"):
        raise ValueError(f"engine must be 'fast' or 'plain', not {engine!r}")
    run = _Run(compile_model(s), step_callback, engine)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        result = run.execute()  # overflow shows as a rejected step or a clear error
    result.summary["warnings"] = [w.message for w in warnings]
    return result


class _Run:
    def __init__(self, model: Model, callback: StepCallback | None, engine: str = "fast"):
        self.m = model
        sim = model.scheme.simulation
        self.t_end = float(sim.t_end)
        self.rtol = sim.rtol or DEFAULT_RTOL
        self.atol = sim.atol or DEFAULT_ATOL
        self.max_step = sim.max_step or math.inf
        self.grid: FloatArray = output_grid(sim)
        self.next_out = 0
        self.names = series_names(model)
        self.engine = engine
        self.kernel: _Kernel | None = None
        self.out = np.zeros((len(self.grid), len(self.names)))
        self.events: list[Event] = []
        self.callback = callback
        self.sent_rows = 0
        self.sent_events = 0
        self.nfev = 0
        self.steps = 0
        self.rejected = 0
        self.w_lock = 0.0  # kinetic energy removed by projections at locking
        self.bps = [b for b in model.breakpoints if 0.0 < b < self.t_end]

    # --- helpers -----------------------------------------------------------------

    def fun(self, st: Structure) -> rk.Rhs:
        def f(t: float, y: FloatArray) -> FloatArray:
            self.nfev += 1
            return self.m.rhs(t, y, st)

        return f

    def row(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        m = self.m
        n, e, nf = m.n, m.n_elastic, m.n_fric
        moments = m.device_moments(t, y, st)
        omega = y[:n]
        tc = []
        for k in range(len(m.tc_ids)):
            tc.append(
                converter_moments(
                    omega[m.tc_pump[k]], omega[m.tc_turbine[k]], m.tc_i[k], m.tc_lam[k], m.tc_K[k]
                )
            )
        lam = np.array(st.lam, dtype=float)
        slip = m.slip(y)
        power = np.where(lam == 1, moments[:nf] * slip, 0.0)
        work = y[n + e : n + e + nf].copy()
        per_area = np.isfinite(m.area)
        power[per_area] /= m.area[per_area]
        work[per_area] /= m.area[per_area]
        return np.concatenate(
            (omega, moments, [p for p, _ in tc], [q for _, q in tc], lam, power, work)
        )

    def emit(self, step: rk.Step, upto: float, st: Structure) -> None:
        """Output-grid points in (step.t0, upto] from the dense output."""
        g = self.grid
        while self.next_out < len(g) and g[self.next_out] <= upto * (1 + 1e-15) + 1e-300:
            tg = float(g[self.next_out])
            yg = step.y1 if tg >= step.t1 else step(tg)
            self.out[self.next_out] = self.row(tg, yg, st)
            self.next_out += 1

    def notify(self, t: float) -> bool:
        if self.callback is None:
            return True
        info = StepInfo(
            t=t,
            t_end=self.t_end,
            series_names=self.names,
            time=self.grid[self.sent_rows : self.next_out].copy(),
            rows=self.out[self.sent_rows : self.next_out].copy(),
            events=self.events[self.sent_events :],
        )
        self.sent_rows = self.next_out
        self.sent_events = len(self.events)
        return self.callback(info) is not False

    # --- logic (21)–(22) --------------------------------------------------------------

    def locked_violation(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        """How far each locked friction device is over its limit (> 0 means it must slip).
        Parallel devices are judged together: the group's moment against their summed
        static capacity."""
        m = self.m
        moments = m.device_moments(t, y, st)[: m.n_fric]
        ms = m.static_capacity(t)
        out = np.full(m.n_fric, -np.inf)
        for i, kind in enumerate(m.fric_kind):
            if st.lam[i] != 0 or m.rep[i] != i:
                continue
            if kind == "one_way_clutch":
                out[i] = moments[i]  # it may only push: M <= 0 (the driven side a is held up)
                continue
            members = m.group(i)
            total = sum(moments[k] * m.factor[k] for k in members)
            cap = sum(ms[k] for k in members)
            out[i] = abs(total) - cap * (1 + CAPACITY_TOL)
            if cap <= 0:
                out[i] = max(out[i], 1.0)
            for k in members:
                out[k] = out[i]
        return out

    def resolve(
        self,
        t: float,
        y: FloatArray,
        st: Structure,
        try_lock: set[int],
        no_lock: frozenset[int] = frozenset(),
    ) -> tuple[FloatArray, Structure]:
        """Find the consistent structure at (t, y): lock the candidates, release any locked
        device whose required moment exceeds its static capacity (the worst first), and
        project the speeds onto the locked constraints. No chatter: a candidate that would
        need more than its capacity keeps slipping, in the direction of that moment."""
        m = self.m
        ms = m.static_capacity(t)
        slip = m.slip(y)
        lam = list(st.lam)
        s = list(st.s)
        for i in range(m.n_fric):
            if i in no_lock:
                continue
            if lam[i] == 1 and ms[i] > 0 and (i in try_lock or s[i] * slip[i] <= 0):
                for k in m.group(i):
                    lam[k] = 0
        released: set[int] = set(no_lock)
        y_in = y
        for _ in range(2 * m.n_fric + 2):
            new = m.structure(tuple(lam), tuple(s))
            # speeds equalised by the locked constraints, from the speeds before any trial
            y, loss = self.project(y_in, new)
            viol = self.locked_violation(t, y, new)
            worst = int(np.argmax(viol)) if viol.size else -1
            if worst < 0 or viol[worst] <= 0:
                break
            moments = m.device_moments(t, y, new)
            for k in m.group(worst):
                lam[k] = 1
                released.add(k)
                s[k] = 1 if m.fric_kind[k] == "one_way_clutch" or moments[k] >= 0 else -1
        else:  # pragma: no cover - the loop releases one device per pass
            raise SimulationError(f"no consistent clutch state found at t = {t:.9g} s")
        self.w_lock += loss
        # a slipping device keeps or takes the direction of its slip
        slip = m.slip(y)
        for i in range(m.n_fric):
            if lam[i] == 1 and i not in released and slip[i] != 0:
                s[i] = 1 if slip[i] > 0 else -1
        new = m.structure(tuple(lam), tuple(s))
        for i in range(m.n_fric):
            if lam[i] != st.lam[i]:
                dev = m.srm.devices[m.fric[i]]
                self.events.append(Event(t, dev, "lock" if lam[i] == 0 else "unlock"))
        return y, new

    def project(self, y: FloatArray, st: Structure) -> tuple[FloatArray, float]:
        """Speeds projected onto the locked constraints, and the kinetic energy it removes."""
        m = self.m
        if st.active.size == 0:
            return y, 0.0
        omega = y[: m.n]
        G = st.factor.Gd
        viol = G.T @ omega
        if np.max(np.abs(viol), initial=0.0) == 0.0:
            return y, 0.0
        # omega+ = omega - J^-1 G a^-1 G^T omega, with the cached factor of a (METHOD §4)
        new = omega - (G @ st.factor.solve(viol)) / m.J
        loss = kinetic_energy(omega, m.J) - kinetic_energy(new, m.J)
        y = y.copy()
        y[: m.n] = new
        return y, loss

    def guards(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        """Event functions, positive while the structure holds: s·Δω for slipping devices
        (22), static capacity − |M| (21) or −M (one-way clutch) for locked ones."""
        m = self.m
        if m.n_fric == 0:
            return np.zeros(0)
        slip = m.slip(y)
        g = np.array(st.s, dtype=float) * slip
        locked = [i for i in range(m.n_fric) if st.lam[i] == 0]
        if locked:
            g[locked] = -self.locked_violation(t, y, st)[locked]
        return g

    def xtol(self, step: rk.Step) -> float:
        return EVENT_XTOL * max(step.t1 - step.t0, 1e-300) + 4e-16 * abs(step.t1)

    def locate(self, step: rk.Step, st: Structure, i: int) -> float:
        """Earliest time in the step where guard i falls to <= 0: a bracketing
        regula falsi (Illinois) that returns the right end, where the guard is <= 0."""

        def g(t: float) -> float:
            return float(self.guards(t, step(t), st)[i])

        a, b = step.t0, step.t1
        ga, gb = g(a), g(b)
        xtol = self.xtol(step)
        side = 0
        for _ in range(200):
            if b - a <= xtol:
                break
            c = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
            if not (a < c < b):
                c = 0.5 * (a + b)
            # keep the bracket shrinking from both sides
            c = min(max(c, a + 0.01 * (b - a)), b - 0.01 * (b - a))
            gc = g(c)
            if gc > 0:
                a, ga = c, gc
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b, gb = c, gc
                if side == 1:
                    ga *= 0.5
                side = 1
        return b

    # --- the loop ------------------------------------------------------------------

    def initial(self) -> tuple[FloatArray, Structure]:
        m = self.m
        scheme = m.scheme
        nf = m.n_fric
        omega, locked_cols, _ = initial_state(scheme, m.srm)
        cols = list(m.rigid) + locked_cols
        y = np.zeros(m.size)
        y[: m.n] = omega
        y[m.n : m.n + m.n_elastic] = m.torque0
        locked = set(cols)
        groups = {m.rep[i] for i in range(nf) if m.fric[i] in locked}
        lam = tuple(0 if m.rep[i] in groups else 1 for i in range(nf))
        slip = m.slip(y)
        s = tuple(
            1 if (m.fric_kind[i] == "one_way_clutch" or slip[i] >= 0) else -1 for i in range(nf)
        )
        st = m.structure(lam, s)
        y, st = self.resolve(0.0, y, st, set())
        self.events.clear()  # the starting state is not an event
        self.w_lock = 0.0  # nor is its projection a loss of the run: y_start is after it
        return y, st

    def execute(self) -> Result:
        wall0 = _time.perf_counter()
        t = 0.0
        y, st = self.initial()
        y_start = y.copy()
        fun = self.fun(st)
        f = fun(t, y)
        bad = [self.m.srm.masses[j] for j in np.flatnonzero(~np.isfinite(f[: self.m.n]))]
        if bad or not np.all(np.isfinite(f)):
            raise SimulationError(
                f"the accelerations at t = 0 are not finite (masses {', '.join(bad) or '-'}): "
                "an inertia too small or a moment too large for floating point"
            )
        self.out[0] = self.row(t, y, st)
        self.next_out = 1
        h = rk.initial_step(fun, t, y, f, self.rtol, self.atol, self.max_step)
        status: str = "finished"
        message = ""
        bp = 0
        kernel = self.kernel = _Kernel(self) if self.engine == "fast" else None
        while t < self.t_end:
            if self.steps >= MAX_STEPS:
                raise SimulationError(f"more than {MAX_STEPS} steps at t = {t:.9g} s")
            while bp < len(self.bps) and self.bps[bp] <= t * (1 + 1e-14):
                bp += 1
            t_stop = self.bps[bp] if bp < len(self.bps) else self.t_end
            if kernel is not None:
                t, y, f, st, h = kernel.advance(t, y, f, st, h, t_stop)
            else:
                t, y, f, st, h = self.plain_step(t, y, f, st, h, t_stop)
            if not self.notify(t):
                status, message = "stopped", f"stopped by the caller at t = {t:.6g} s"
                break
        wall = _time.perf_counter() - wall0
        return self.finish(y_start, t, y, st, status, message, wall)

    def plain_step(
        self, t: float, y: FloatArray, f: FloatArray, st: Structure, h: float, t_stop: float
    ) -> tuple[float, FloatArray, FloatArray, Structure, float]:
        """One accepted Dormand–Prince step (after any rejected tries) and its logic."""
        fun = self.fun(st)
        while True:
            h = min(h, self.max_step)
            at_stop = t + h >= t_stop * (1 - 1e-13)
            if at_stop:
                h = t_stop - t
            y1, f1, K = rk.rk_step(fun, t, y, f, h)
            err = rk.error_norm(K, h, y, y1, self.rtol, self.atol)
            if np.isfinite(err) and err <= 1.0:
                break
            self.rejected += 1
            h *= rk.MIN_FACTOR if not np.isfinite(err) else rk.step_factor(err)
            if h < 1e-14 * max(1.0, abs(t)):
                raise SimulationError(f"step size underflow at t = {t:.9g} s")
        self.steps += 1
        t1 = t_stop if at_stop else t + h
        step = rk.Step(t, t1, y, y1, f1, K)
        return self.after_step(step, st, at_stop, h * rk.step_factor(err))

    def after_step(
        self, step: rk.Step, st: Structure, at_stop: bool, h_next: float
    ) -> tuple[float, FloatArray, FloatArray, Structure, float]:
        """Logical equations after an accepted step: locate a guard crossing inside it and
        apply it, or emit the step's output and settle the structure at a breakpoint."""
        m = self.m
        k = self.kernel
        g0 = k.guards(step.t0, step.y0, st) if k else self.guards(step.t0, step.y0, st)
        g1 = k.guards(step.t1, step.y1, st) if k else self.guards(step.t1, step.y1, st)
        # a guard falls to zero, or leaves zero downwards (a structure that starts at its
        # limit, e.g. a one-way clutch locked with no moment when a moment comes)
        crossing = [
            i for i in range(m.n_fric) if (g0[i] > 0 and g1[i] <= 0) or (g0[i] >= 0 and g1[i] < 0)
        ]
        if crossing:
            locate = k.locate if k else self.locate
            times = {i: locate(step, st, i) for i in crossing}
            t_ev = min(times.values())
            first = {i for i, te in times.items() if te <= t_ev}
            y = step(t_ev)
            self.emit(step, t_ev, st)
            y, st = self.apply(t_ev, y, st, first)
            return t_ev, y, self.fun(st)(t_ev, y), st, h_next
        self.emit(step, step.t1, st)
        t, y, f = step.t1, step.y1, step.f1
        return (t, *self.settle(t, y, f, st, at_stop), h_next)

    def settle(
        self, t: float, y: FloatArray, f: FloatArray, st: Structure, at_stop: bool
    ) -> tuple[FloatArray, FloatArray, Structure]:
        """At a breakpoint, or where a friction direction is undefined, resolve the state."""
        if at_stop or self.needs_resolve(t, y, st):
            y2, st2 = self.resolve(t, y, st, set())
            if at_stop or st2.lam != st.lam or st2.s != st.s or y2 is not y:
                return y2, self.fun(st2)(t, y2), st2
        return y, f, st

    def needs_resolve(self, t: float, y: FloatArray, st: Structure) -> bool:
        """A slipping, engaged device with no slip (or slip against its direction): the
        friction direction is undefined; or a locked device past its limit that did not
        cross it (it started there, e.g. a one-way clutch locked with no moment). Decide
        lock or slip now."""
        m = self.m
        if m.n_fric == 0:
            return False
        g = self.guards(t, y, st)
        ms = m.static_capacity(t)
        return any(
            (st.lam[i] == 1 and ms[i] > 0 and g[i] <= 0) or (st.lam[i] == 0 and g[i] < 0)
            for i in range(m.n_fric)
        )

    def apply(
        self, t: float, y: FloatArray, st: Structure, devs: set[int]
    ) -> tuple[FloatArray, Structure]:
        """Apply guard crossings at t: slipping -> try to lock; locked -> release."""
        m = self.m
        devs = {k for i in devs for k in m.group(i)}
        lam = list(st.lam)
        s = list(st.s)
        try_lock: set[int] = set()
        for i in devs:
            if lam[i] == 1:
                if m.static_capacity(t)[i] > 0:
                    try_lock.add(i)
                else:  # an open clutch: the slip just reverses
                    s[i] = -s[i]
        st = m.structure(tuple(lam), tuple(s))
        release = {i for i in devs if lam[i] == 0}
        if release:
            moments = m.device_moments(t, y, st)
            for i in release:
                lam[i] = 1
                s[i] = 1 if m.fric_kind[i] == "one_way_clutch" or moments[i] >= 0 else -1
            st = m.structure(tuple(lam), tuple(s))
            for i in release:
                self.events.append(Event(t, m.srm.devices[m.fric[i]], "unlock"))
            return self.resolve(t, y, st, try_lock, frozenset(release))
        return self.resolve(t, y, st, try_lock)

    def finish(
        self,
        y0: FloatArray,
        t: float,
        y: FloatArray,
        st: Structure,
        status: str,
        message: str,
        wall: float,
    ) -> Result:
        m = self.m
        n, e, nf = m.n, m.n_elastic, m.n_fric
        if status == "finished" and self.next_out < len(self.grid):
            # the last grid point is t_end itself
            self.out[self.next_out] = self.row(self.t_end, y, st)
            self.next_out += 1
        if status == "finished":
            self.notify(t)  # the last rows
        rows = self.out[: self.next_out]
        series = {name: rows[:, k].copy() for k, name in enumerate(self.names)}
        time = self.grid[: self.next_out].copy()

        def pe(z: FloatArray) -> float:
            return float(np.sum(z[n : n + e] ** 2 / (2 * m.stiffness))) if e else 0.0

        w_ext, w_diss, w_conv = (float(v) for v in y[-3:])
        w_fric = float(np.sum(y[n + e : n + e + nf]))
        dke = kinetic_energy(y[:n], m.J) - kinetic_energy(y0[:n], m.J)
        dpe = pe(y) - pe(y0)
        residual = w_ext - (dke + dpe + w_diss + w_conv + w_fric + self.w_lock)
        scale = max(
            abs(w_ext), abs(dke), abs(dpe), w_diss, abs(w_conv), w_fric, abs(self.w_lock), 1e-300
        )
        fric_ids = [m.srm.devices[c] for c in m.fric]
        summary: dict[str, Any] = {
            "t_end": self.t_end,
            "t_reached": t,
            "steps": self.steps,
            "rejected_steps": self.rejected,
            "rhs_evaluations": self.nfev,
            "events": len(self.events),
            "structures": len(m._cache),
            "wall_time": wall,
            "energy": {
                "work_external": w_ext,
                "kinetic_change": dke,
                "elastic_change": dpe,
                "damping_loss": w_diss,
                "converter_loss": w_conv,
                "friction_loss": w_fric,
                "locking_loss": self.w_lock,
                "residual": residual,
                "relative_residual": residual / scale,
            },
            "friction": {
                d: {
                    "work": float(y[n + e + i]),
                    "peak_power": float(np.max(series[f"power.{d}"], initial=0.0)),
                    "peak_specific_work": float(series[f"work.{d}"][-1]),
                    "per_area": bool(np.isfinite(m.area[i])),
                }
                for i, d in enumerate(fric_ids)
            },
            "final": {f"omega.{mid}": float(y[j]) for j, mid in enumerate(m.srm.masses)},
        }
        return Result(
            time=time,
            series=series,
            events=list(self.events),
            summary=summary,
            status="stopped" if status == "stopped" else "finished",
            message=message,
        )


class _Kernel:
    """The compiled stepping loop of :mod:`vsdyn.fast` between structure changes."""

    def __init__(self, run: _Run):
        from vsdyn import fast

        self.fast = fast
        self.run = run
        m = run.m
        self.mf, self.mi = fast.pack_model(m)
        self.packed: dict[tuple[tuple[int, ...], tuple[int, ...]], tuple[FloatArray, Any]] = {}
        self.K = np.empty((rk.N_STAGES + 1, m.size))
        self.y_old = np.empty(m.size)
        self.g0 = np.empty(m.n_fric)
        self.counters = np.zeros(3, dtype=np.int64)

    def pack(self, st: Structure) -> tuple[FloatArray, Any]:
        key = (st.lam, st.s)
        if key not in self.packed:
            self.packed[key] = self.fast.pack_structure(self.run.m, st)
        return self.packed[key]

    def guards(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        g: FloatArray = self.fast.guards(t, y, self.mf, self.mi, *self.pack(st))
        return g

    def locate(self, step: rk.Step, st: Structure, i: int) -> float:
        return float(
            self.fast.locate(
                step.t0,
                step.t1,
                step.y0,
                step.K,
                self.mf,
                self.mi,
                *self.pack(st),
                i,
                self.run.xtol(step),
            )
        )

    def advance(
        self, t: float, y: FloatArray, f: FloatArray, st: Structure, h: float, t_stop: float
    ) -> tuple[float, FloatArray, FloatArray, Structure, float]:
        run, fast = self.run, self.fast
        sf, si = self.pack(st)
        y = np.array(y, dtype=np.float64)
        f = np.array(f, dtype=np.float64)
        self.counters[:] = 0
        code, t1, t0, h, run.next_out = fast.advance(
            t,
            y,
            f,
            h,
            t_stop,
            run.rtol,
            run.atol,
            run.max_step,
            self.mf,
            self.mi,
            sf,
            si,
            run.grid,
            run.next_out,
            run.out,
            FIRST_BATCH if run.steps == 0 else BATCH_STEPS,
            self.K,
            self.y_old,
            self.g0,
            self.counters,
        )
        run.steps += int(self.counters[0])
        run.rejected += int(self.counters[1])
        run.nfev += int(self.counters[2])
        if code == fast.UNDERFLOW:
            raise SimulationError(f"step size underflow at t = {t1:.9g} s")
        if code == fast.CROSSING:
            step = rk.Step(t0, t1, self.y_old.copy(), y, f, self.K.copy())
            return run.after_step(step, st, t1 == t_stop, h)
        if code in (fast.AT_STOP, fast.RESOLVE):
            return (t1, *run.settle(t1, y, f, st, code == fast.AT_STOP), h)
        return t1, y, f, st, h
