"""The run: integrate between structure changes in the compiled stepper, apply the logical
equations (21)–(22) at guard crossings and breakpoints, and go on (the paper's Fig. 14)."""

from __future__ import annotations

import math
import time as _time
from typing import Any

import numpy as np

from vsdyn.devices.elastic import elastic_energy
from vsdyn.equations import eval_rhs, row
from vsdyn.integrate import H_FLOOR, advance, initial_step, stability_cap
from vsdyn.layout import (
    AT_STOP,
    CANCELLED,
    CROSSING,
    RESOLVE,
    UNDERFLOW,
    W_LEN,
    FloatArray,
)
from vsdyn.model import Model, Structure, compile_model, names_of
from vsdyn.model import series_names as model_series
from vsdyn.recorder import Recorder, StepCallback
from vsdyn.result import Result, Summary
from vsdyn.scheme import Scheme, load_scheme
from vsdyn.signals import SINE_STEP_FRACTION
from vsdyn.structure import InitialState, kinetic_energy
from vsdyn.switching import SimulationError, Switching
from vsdyn.validate import MAX_STEPS, Checked, SchemeInvalid, check

__all__ = ["Cancel", "SchemeInvalid", "SimulationError", "series_names", "simulate"]

DEFAULT_RTOL = 1e-9
DEFAULT_ATOL = 1e-9
# from this many steps on (and at each doubling) the steps still needed are projected from
# the rates so far: a run that would need more than twice MAX_STEPS stops there, not later
STEP_CHECK = 250_000
# the compiled stepper returns to Python (callback, progress) after this many tries
BATCH_TRIES = 256
FIRST_BATCH = 8  # the first rows reach a streaming client at once


class Cancel:
    """A flag the compiled stepper polls on every try: ``set()`` stops the run at once,
    from any thread (the stepper runs without the GIL)."""

    def __init__(self) -> None:
        self.flag = np.zeros(1, dtype=np.int64)

    def set(self) -> None:
        self.flag[0] = 1

    def is_set(self) -> bool:
        return bool(self.flag[0])


def series_names(scheme: Any, validated: bool = False) -> list[str]:
    """Result series of a scheme in their order (SCHEME-FORMAT "Results"); from its SRM,
    without compiling it (``validated=True`` for a :class:`Scheme` already validated)."""
    if isinstance(scheme, Model):
        return model_series(scheme)
    s = scheme if validated and isinstance(scheme, Scheme) else prepare(scheme)[0]
    return names_of(s)


def _checked(scheme: Any, **overrides: float | None) -> tuple[Scheme, Checked]:
    s = load_scheme(scheme)
    upd = {k: v for k, v in overrides.items() if v is not None}
    if upd:
        s = s.model_copy(update={"simulation": s.simulation.model_copy(update=upd)})
    return s, check(s)


def prepare(scheme: Any, **overrides: float | None) -> tuple[Scheme, list[str]]:
    """Load and validate a scheme once, with run options applied: (scheme, warnings)."""
    s, checked = _checked(scheme, **overrides)
    return s, [w.message for w in checked.warnings]


def simulate(
    scheme: Any,
    *,
    t_end: float | None = None,
    output_interval: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    max_step: float | None = None,
    step_callback: StepCallback | None = None,
    cancel: Cancel | None = None,
    validated: bool = False,
) -> Result:
    """Simulate a scheme (path, dict, JSON text, model or example name).

    Options override the scheme's ``simulation`` block. ``step_callback(info)`` is called
    as the run goes on (after every event and every few hundred steps) with the new output
    rows and events; returning ``False`` stops the run (``status == "stopped"``), and so
    does ``cancel.set()``. ``validated=True`` skips validation of a :class:`Scheme` that
    the caller has already validated (with the options applied). A compiled
    :class:`vsdyn.model.Model` (a study's batch) runs as it is, without options.
    Raises :class:`SchemeInvalid` (with ``diagnostics``) or :class:`SimulationError`.
    """
    opts = {
        "t_end": t_end,
        "output_interval": output_interval,
        "rtol": rtol,
        "atol": atol,
        "max_step": max_step,
    }
    warnings: list[str] = []
    if isinstance(scheme, Model):  # compiled by the caller (a study's batch)
        s, model, init = scheme.scheme, scheme, None
    elif validated and isinstance(scheme, Scheme) and all(v is None for v in opts.values()):
        s, model, init = scheme, compile_model(scheme), None
    else:  # the run reuses what the checks built
        s, checked = _checked(scheme, **opts)
        warnings = [w.message for w in checked.warnings]
        model, init = compile_model(s, checked.srm), checked.initial
    run = _Run(model, step_callback, cancel or Cancel(), init)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        result = run.execute()
    result.summary["warnings"] = warnings
    return result


class _Run:
    """Stepper (compiled), switching logic and recorder, tied together."""

    def __init__(
        self,
        model: Model,
        callback: StepCallback | None,
        cancel: Cancel,
        init: InitialState | None = None,
    ):
        self.m = model
        self.init = init
        sim = model.scheme.simulation
        self.t_end = float(sim.t_end)
        self.rtol = sim.rtol or DEFAULT_RTOL
        self.atol = sim.atol or DEFAULT_ATOL
        self.max_step = sim.max_step or math.inf
        self.switching = Switching(model)
        self.rec = Recorder(sim, model_series(model), self.switching.events, callback)
        self.cancel = cancel
        self.counters = np.zeros(4, dtype=np.int64)
        self.crossed = np.zeros(model.n_guards, dtype=np.int64)
        self.bps = [b for b in model.breakpoints if 0.0 < b < self.t_end]
        self.caps: dict[int, float] = {}  # structure -> its stability bound on the step
        self.check = (STEP_CHECK, 0.0, 0)  # (next check at steps, t and steps of the last)

    def step_bound(self, t: float, y: FloatArray, st: Structure) -> float:
        """max_step, and the stability region of the structure (computed on its first use
        in the run: the stiff modes are the linear elastic ones)."""
        cap = self.caps.get(id(st))
        if cap is None:
            m = self.m
            cap = self.caps[id(st)] = stability_cap(t, y, m.mf, m.mi, st.sf, st.si)
        return min(self.signal_bound(t), cap)

    def signal_bound(self, t: float) -> float:
        """max_step, and the bound of each sine that runs from t on (up to the next
        breakpoint: its start and stop are breakpoints)."""
        out = self.max_step
        for start, stop, scale in self.m.time_scales:
            if start <= t < stop:
                out = min(out, scale)
        return out

    def rhs(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        out: FloatArray = eval_rhs(t, y, self.m.mf, self.m.mi, st.sf, st.si)
        return out

    def write_row(self, t: float, y: FloatArray, st: Structure) -> None:
        m, rec = self.m, self.rec
        row(t, y, m.mf, m.mi, st.sf, st.si, np.empty(st.si[W_LEN]), rec.out, rec.next_out)
        rec.next_out += 1

    def execute(self) -> Result:
        wall0 = _time.perf_counter()
        m, sw, rec = self.m, self.switching, self.rec
        t = 0.0
        y, st = sw.initial(self.init)
        self._merge_breakpoints(t)
        y_start = y.copy()
        f = self.rhs(t, y, st)
        if not np.all(np.isfinite(f)):
            bad = [m.srm.masses[j] for j in np.flatnonzero(~np.isfinite(f[: m.n]))]
            raise SimulationError(
                f"the accelerations at t = 0 are not finite (masses {', '.join(bad) or '-'}): "
                "an inertia too small or a moment too large for floating point"
            )
        self.write_row(t, y, st)
        h = float(
            initial_step(
                t, y, f, self.rtol, self.atol, self.signal_bound(t), m.mf, m.mi, st.sf, st.si
            )
        )
        status, message = "finished", ""
        bp = 0
        first = True
        while t < self.t_end:
            if self.counters[0] >= self.check[0]:
                self._project(t, y, st)
            while bp < len(self.bps) and self.bps[bp] <= t:
                bp += 1
            t_stop = self.bps[bp] if bp < len(self.bps) else self.t_end
            code, t, h, rec.next_out = advance(
                t, y, f, h, t_stop, self.rtol, self.atol, self.step_bound(t, y, st), m.mf, m.mi,
                st.sf, st.si, rec.grid, rec.next_out, rec.out,
                FIRST_BATCH if first else BATCH_TRIES, self.crossed, self.counters,
                self.cancel.flag,
            )  # fmt: skip
            first = False
            if code == UNDERFLOW:
                raise SimulationError(self._underflow(t, h, y, st))
            if code == CANCELLED:
                status, message = "stopped", f"stopped at t = {t:.6g} s"
                break
            if code == CROSSING:
                crossed = [int(i) for i in np.flatnonzero(self.crossed)]
                o = m.n_fric + len(m.backlash)
                o2 = o + len(m.triggers)
                sw.contact(t, y, [i - m.n_fric for i in crossed if m.n_fric <= i < o])
                sw.fire(t, [i - o for i in crossed if o <= i < o2])
                sw.flip([i - o2 for i in crossed if i >= o2])
                self._merge_breakpoints(t)
                crossed = [i for i in crossed if i < m.n_fric]
                if crossed:
                    y, st = sw.apply(t, y, st, crossed)
                f = self.rhs(t, y, st)
            elif code in (AT_STOP, RESOLVE):
                y2, st2 = sw.resolve(t, y, st, set())
                if y2 is not y or st2.lam != st.lam or st2.s != st.s or m.lossy:
                    y, st = y2, st2
                    f = self.rhs(t, y, st)
                if code == AT_STOP:  # the grid's row at a breakpoint, after the switch
                    while (
                        rec.next_out < len(rec.grid)
                        and rec.grid[rec.next_out] <= t * (1.0 + 1e-15) + 1e-300
                    ):
                        self.write_row(float(rec.grid[rec.next_out]), y, st)
            if not rec.notify(t):
                status, message = "stopped", f"stopped by the caller at t = {t:.6g} s"
                break
        wall = _time.perf_counter() - wall0
        if status == "finished":
            if rec.next_out < len(rec.grid):  # the last grid point is t_end itself
                self.write_row(self.t_end, y, st)
            rec.notify(t, final=True)
        return self.finish(y_start, t, y, status, message, wall)

    def _merge_breakpoints(self, t: float) -> None:
        """Breakpoints of profiles started by a trigger at t join the run's (all later)."""
        new = self.switching.new_breakpoints
        if new:
            self.bps = sorted(set(self.bps) | {b for b in new if t < b < self.t_end})
            new.clear()

    def _project(self, t: float, y: FloatArray, st: Structure) -> None:
        """Stop a run that cannot finish in MAX_STEPS: past it, or where the rate of the
        steps since the last check and the rate of the whole run both say that more than
        twice MAX_STEPS are needed; the message names the fastest mode."""
        steps = int(self.counters[0])
        _, t0, s0 = self.check
        rest = self.t_end - t
        need = min(
            steps + (steps - s0) / (t - t0) * rest if t > t0 else math.inf,
            steps + steps / t * rest if t > 0.0 else math.inf,
        )
        if steps >= MAX_STEPS:
            why = f"more than {MAX_STEPS} steps at t = {t:.9g} s"
        elif need > 2 * MAX_STEPS:
            why = (
                f"after {steps} steps, at t = {t:.6g} s, the run to t_end = {self.t_end:g} s "
                f"needs about {need:.2g} steps at the rate so far (the limit is {MAX_STEPS})"
            )
        else:
            self.check = (min(2 * steps, MAX_STEPS), t, steps)
            return
        bound = self.signal_bound(t)
        h_mean = (t - t0) / max(steps - s0, 1)
        if h_mean < 0.5 * bound:
            cause = self.fastest_mode(t, y, st)[1]
        elif bound == self.max_step:
            cause = f"simulation.max_step = {bound:g} s bounds every step"
        else:
            cause = (
                f"a sine of {SINE_STEP_FRACTION / bound:.3g} Hz bounds every step to "
                f"{SINE_STEP_FRACTION:g} of its period ({bound:.3g} s)"
            )
        raise SimulationError(f"{why}: {cause}")

    def fastest_mode(self, t: float, y: FloatArray, st: Structure) -> tuple[float, str]:
        """The eigenvalue of the largest modulus of the linearised equations at (t, y) and
        the mass and elastic device that carry most of its energy (ARPACK above 400 states): its
        modulus and a sentence."""
        m = self.m
        n = m.n + m.n_elastic
        f0 = self.rhs(t, y, st)[:n]
        if n > 400:  # large: the mode of largest modulus by ARPACK on J v = (f(y + e v) - f) / e
            import scipy.sparse.linalg as sla

            scale = 1e-7 * max(1.0, float(np.abs(y[:n]).max()))

            def jv(v: FloatArray) -> FloatArray:
                v = np.real(np.asarray(v, dtype=complex)).ravel()
                norm = float(np.linalg.norm(v)) or 1.0
                yp = y.copy()
                yp[:n] += scale / norm * v
                out: FloatArray = (self.rhs(t, yp, st)[:n] - f0) * (norm / scale)
                return out

            try:
                op = sla.LinearOperator((n, n), matvec=jv, dtype=float)
                lam, vec = sla.eigs(op, k=1, which="LM", tol=1e-3, maxiter=50 * n)
            except (sla.ArpackNoConvergence, ValueError, ArithmeticError):
                return math.nan, "a mode of the scheme is too fast for the steps to follow"
        else:
            jac = np.empty((n, n))
            for q in range(n):
                yp = y.copy()
                eps = 1e-7 * max(1.0, abs(float(y[q])))
                yp[q] += eps
                jac[:, q] = (self.rhs(t, yp, st)[:n] - f0) / eps
            if not np.all(np.isfinite(jac)):
                return math.inf, "the equations are not finite near this state"
            lam, vec = np.linalg.eig(jac)
        k = int(np.argmax(np.abs(lam)))
        ev, v = complex(lam[k]), np.abs(vec[:, k])
        if abs(ev.imag) > 0.1 * abs(ev):
            wn = abs(ev.imag)
            what = f"a natural frequency of {wn:.3g} rad/s ({wn / (2 * math.pi):.3g} Hz)"
        else:
            what = f"a time constant of {1.0 / abs(ev):.2g} s" if ev != 0 else "no motion"
        # the shares of its energy: J w^2 on the masses, M^2 / c on the elastic devices
        j = int(np.argmax(v[: m.n] * np.sqrt(m.J)))
        where = f"mass {m.srm.masses[j]} (inertia {m.J[j]:g} kg·m²)"
        if m.n_elastic:
            c = np.where(m.stiffness > 0, m.stiffness, np.inf)
            e = int(np.argmax(v[m.n :] / np.sqrt(c)))
            name = m.srm.devices[int(m.elastic[e])]
            where += f" and elastic device {name} (stiffness {m.stiffness[e]:g} N·m/rad)"
        fix = "the device softer or rigid" if "frequency" in what else "the damping smaller"
        return abs(ev), (
            f"the scheme's fastest mode, {what}, lives on {where}, and a step must follow "
            f"it: make that inertia larger, {fix}, or t_end shorter"
        )

    def _underflow(self, t: float, h: float, y: FloatArray, st: Structure) -> str:
        m = self.m
        q = int(self.counters[3])
        names = (
            [f"mass {x}" for x in m.srm.masses]
            + [f"elastic device {m.srm.devices[int(c)]}" for c in m.elastic]
            + [f"the temperature of {x}" for x in m.thermal_ids]
        )
        what = names[q] if q < len(names) else "the state"
        near = [
            m.device_name(i)
            for i in range(m.n_fric)
            if st.lam[i] == 0 or abs(m.slip(y)[i]) < 1e-6 * (1 + np.abs(y[: m.n]).max())
        ]
        at = f"; friction devices at their limit: {', '.join(near)}" if near else ""
        rate, mode = self.fastest_mode(t, y, st)
        shortest = max(h, H_FLOOR * max(1.0, abs(t)))
        stiff = f"; {mode}" if rate * shortest > 1.0 else ""  # too fast for the shortest step
        return (
            f"step size underflow at t = {t:.12g} s: the error of {what} cannot be met "
            f"(rtol {self.rtol:g}, atol {self.atol:g}){at}{stiff}"
        )

    def finish(
        self, y0: FloatArray, t: float, y: FloatArray, status: str, message: str, wall: float
    ) -> Result:
        m = self.m
        n, e, nf = m.n, m.n_elastic, m.n_fric
        ow = m.n_err  # friction works follow the temperatures
        time, series = self.rec.series()

        def pe(z: FloatArray) -> float:
            return elastic_energy(z[n : n + e], m.stiffness, m.half_gap) if e else 0.0

        w_lock = self.switching.w_lock
        w_ext, w_diss, w_conv = (float(v) for v in y[-3:])
        w_fric = float(y[ow : ow + nf].sum())
        ke0, ke1 = kinetic_energy(y0[:n], m.J), kinetic_energy(y[:n], m.J)
        pe0, pe1 = pe(y0), pe(y)
        dke = ke1 - ke0
        dpe = pe1 - pe0
        residual = w_ext - (dke + dpe + w_diss + w_conv + w_fric + w_lock)
        # relative to the largest energy in play: a term, the energy stored at either end, or
        # the largest kinetic energy on the grid (a run over whole periods of a sine drive
        # ends where it began: every term is rounding, and so would be their ratio), and
        # at least that of the masses at 1 rad/s (a run at rest, every device locked, has
        # nothing else in play)
        stored = [ke0 + pe0, ke1 + pe1]
        # the speed series are the recorder's first n columns: (n, rows), each row contiguous
        speeds = self.rec.out[: time.size, :n].T
        peak_ke = 0.0
        if speeds.size:
            peak_ke = float((0.5 * (m.J[:, None] * speeds**2).sum(axis=0)).max())
        scale = max(
            abs(w_ext),
            abs(dke),
            abs(dpe),
            w_diss,
            abs(w_conv),
            w_fric,
            abs(w_lock),
            *stored,
            peak_ke,
            0.5 * float(m.J.sum()),
        )
        fric_ids = [m.device_name(i) for i in range(nf)]
        summary: Summary = {
            "t_end": self.t_end,
            "t_reached": t,
            "steps": int(self.counters[0]),
            "rejected_steps": int(self.counters[1]),
            "rhs_evaluations": int(self.counters[2]),
            "events": len(self.switching.events),
            "structures": m.structures,
            "wall_time": wall,
            "energy": {
                "work_external": w_ext,
                "kinetic_change": dke,
                "elastic_change": dpe,
                "damping_loss": w_diss,
                "converter_loss": w_conv,
                "friction_loss": w_fric,
                "locking_loss": w_lock,
                "residual": residual,
                "relative_residual": residual / scale if scale > 0 else 0.0,
            },
            "friction": {
                d: {
                    "work": float(y[ow + i]),
                    "peak_power": float(series[f"power.{d}"].max(initial=0.0)),
                    "peak_specific_work": float(series[f"work.{d}"][-1]),
                    "per_area": math.isfinite(m.area[i]),
                    "peak_temperature": _peak(series.get(f"temperature.{d}")),
                    "final_temperature": _last(series.get(f"temperature.{d}")),
                }
                for i, d in enumerate(fric_ids)
            },
            "final": {f"omega.{mid}": float(y[j]) for j, mid in enumerate(m.srm.masses)},
            "warnings": [],
        }
        return Result(
            time=time,
            series=series,
            events=list(self.switching.events),
            summary=summary,  # type: ignore[arg-type]
            status="stopped" if status == "stopped" else "finished",
            message=message,
        )


def _peak(x: FloatArray | None) -> float | None:
    return None if x is None or x.size == 0 else float(x.max())


def _last(x: FloatArray | None) -> float | None:
    return None if x is None or x.size == 0 else float(x[-1])
