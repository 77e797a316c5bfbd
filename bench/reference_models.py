"""Hand-written reference models: scipy ``solve_ivp`` with events, no vsdyn code.

Each model is written the way a careful user would write it from METHOD.md with the
scheme's numbers in hand: one right-hand side per structural state (which clutches are
locked), event functions that are positive while that state holds (slip speed times its
direction for a slipping clutch (22); static capacity minus the locked moment for a locked
one (21)), a restart of the integrator at every event and at every breakpoint of a
signal, and the speeds equalised with the momentum of the joined masses at a lock.

The locked moments come from each model's own mechanics (a cluster of rigidly joined
masses, Lagrange multipliers of the gearbox constraints), not from the matrix a_ik of
the method, so the models check vsdyn's equations (16)-(22) independently.

Used by ``bench/run.py`` (timing against ``vsdyn.simulate``) and by
``tests/core/test_reference.py`` (accuracy against ``vsdyn.simulate``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

FloatArray = NDArray[np.float64]
Mode = tuple[Any, ...]
Rhs = Callable[[float, FloatArray], FloatArray]
Guard = Callable[[float, FloatArray], float]
EventRecord = tuple[float, str, str]  # (time, device, "lock" | "unlock")

# a locked moment may exceed the static capacity by this fraction before the device slips
CAPACITY_TOL = 1e-12
EXAMPLES = Path(__file__).resolve().parents[1] / "backend" / "vsdyn" / "examples"


def output_grid(t_end: float, dt: float) -> FloatArray:
    """0, dt, 2 dt, ... and t_end last (the grid of SCHEME-FORMAT's ``output_interval``)."""
    n = int(math.floor(t_end / dt + 1e-9)) + 1
    if t_end - (n - 1) * dt > 1e-9 * dt:
        n += 1
    grid = np.arange(n, dtype=np.float64) * dt
    grid[-1] = t_end
    return grid


def sign(x: float) -> int:
    return 1 if x >= 0.0 else -1


@dataclass
class HandResult:
    time: FloatArray
    omega: dict[str, FloatArray]
    events: list[EventRecord]
    nfev: int = 0
    segments: int = 0
    torque: dict[str, FloatArray] = field(default_factory=dict)  # with moments=True


class HybridModel(Protocol):
    """What the driver needs from a model. ``t_mid`` is the middle of the current segment
    between breakpoints: a model evaluates its step signals there, so that no stage of the
    last step before a step time sees the value after it."""

    @property
    def masses(self) -> list[str]: ...

    @property
    def t_end(self) -> float: ...

    @property
    def devices(self) -> list[str]: ...

    def breakpoints(self) -> list[float]: ...

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]: ...

    def rhs(self, mode: Mode, t_mid: float) -> Rhs: ...

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        """(key, event function) pairs; the key of the one that fires goes to switch."""
        ...

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]: ...

    def speeds(self, Y: FloatArray) -> FloatArray: ...

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        """Moment on the first link of each device (locked: the one it carries; slipping:
        the friction moment; elastic: M_Y)."""
        ...


def _terminal(g: Guard) -> Guard:
    g.terminal = True  # type: ignore[attr-defined]
    g.direction = -1.0  # type: ignore[attr-defined]
    return g


def run(
    model: HybridModel,
    grid: FloatArray,
    *,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_step: float = math.inf,
    moments: bool = False,
) -> HandResult:
    """Integrate segment by segment: a segment ends at a breakpoint or at an event.
    ``moments``: also the devices' moments on the grid (off for the timing in the bench)."""
    t_end = model.t_end
    stops = sorted({b for b in model.breakpoints() if 0.0 < b < t_end} | {t_end})
    y, mode, events = model.initial()
    rows = np.empty((grid.size, len(model.masses)))
    rows[0] = model.speeds(y[:, None])[0]
    trows = np.full((grid.size, len(model.devices)), np.nan)
    if moments:
        trows[0] = model.moments(0.0, y, mode, 0.5 * _next(stops, 0.0, t_end))
    k = 1
    t = 0.0
    nfev = 0
    segments = 0
    same_time = 0
    while t < t_end:
        t_stop = next(b for b in stops if b > t * (1 + 1e-14) + 1e-300)
        t_mid = 0.5 * (t + t_stop)
        if t_stop - t <= 1e-13 * max(1.0, t_stop):  # an event right at the breakpoint
            t = t_stop
            y, mode, new = model.switch(t, y, mode, None, 0.5 * (t + _next(stops, t, t_end)))
            events += new
            continue
        pts = grid[k:]
        pts = pts[pts <= t_stop]
        t_eval = pts if pts.size and pts[-1] == t_stop else np.append(pts, t_stop)
        keyed = model.guards(mode, t_mid)
        guards = [_terminal(g) for _, g in keyed]
        sol = solve_ivp(
            model.rhs(mode, t_mid),
            (t, t_stop),
            y,
            method=method,
            t_eval=t_eval,
            events=guards or None,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
        nfev += int(sol.nfev)
        segments += 1
        done = min(np.asarray(sol.t).size, pts.size)
        if done:
            Y = np.asarray(sol.y)[:, :done]
            rows[k : k + done] = model.speeds(Y)
            if moments:
                for i in range(done):
                    trows[k + i] = model.moments(float(grid[k + i]), Y[:, i], mode, t_mid)
            k += done
        if sol.status == 1:  # a guard fell to zero: the earliest one
            fired = min(
                (i for i, te in enumerate(sol.t_events) if te.size),
                key=lambda i: float(sol.t_events[i][0]),
            )
            t_ev = float(sol.t_events[fired][0])
            same_time = same_time + 1 if t_ev == t else 0
            if same_time > 50:
                raise RuntimeError(f"the structure does not settle at t = {t_ev}")
            t, y = t_ev, np.array(sol.y_events[fired][0], dtype=float)
            y, mode, new = model.switch(t, y, mode, keyed[fired][0], t_mid)
        else:
            t, y = t_stop, np.array(sol.y[:, -1], dtype=float)
            t_next = 0.5 * (t + _next(stops, t, t_end))
            y, mode, new = model.switch(t, y, mode, None, t_next)
            if done and pts[done - 1] == t_stop:  # a grid point on the breakpoint: after it
                rows[k - 1] = model.speeds(y[:, None])[0]
                if moments:
                    trows[k - 1] = model.moments(t, y, mode, t_next)
        events += new
    if k < grid.size:  # a grid point at t_end exactly, after a final event
        rows[k:] = model.speeds(y[:, None])[0]
        if moments:
            trows[k:] = model.moments(t_end, y, mode, t_end)
    omega = {name: rows[:, j].copy() for j, name in enumerate(model.masses)}
    torque = {name: trows[:, j].copy() for j, name in enumerate(model.devices)} if moments else {}
    return HandResult(grid.copy(), omega, events, nfev, segments, torque)


def _next(stops: Sequence[float], t: float, t_end: float) -> float:
    later = [b for b in stops if b > t * (1 + 1e-14)]
    return later[0] if later else t_end


# --- (a), (b): masses in a line joined by friction clutches -------------------------------


Signal = Callable[[float, float], float]  # (t, t_mid) -> value


@dataclass
class ClutchLine:
    """Masses 0..n-1 in a line, clutch k between masses k and k+1 (first link k).

    A locked clutch joins its masses into a cluster with one acceleration
    a = (sum of the cluster's moments) / (sum of its inertias); the moment a locked clutch
    k carries on its first link is what the masses left of it need:
    M_k = sum_{j in cluster, j <= k} (F_j - J_j a). A slipping clutch puts -C_k s_k on
    mass k and +C_k s_k on mass k+1, C_k = capacity * max(engagement, 0).
    """

    masses: list[str]
    clutches: list[str]
    J: list[float]
    omega0: list[float]
    capacity: list[float]
    engagement: list[Signal]
    static_factor: list[float]
    torque: list[Signal]  # external moment on each mass
    t_end: float
    kinks: list[float] = field(default_factory=list)

    def breakpoints(self) -> list[float]:
        return list(self.kinks)

    def cap(self, k: int, t: float, t_mid: float) -> float:
        return self.capacity[k] * max(self.engagement[k](t, t_mid), 0.0)

    def clusters(self, locked: Sequence[bool]) -> list[tuple[int, int]]:
        out, start = [], 0
        for k, lk in enumerate(locked):
            if not lk:
                out.append((start, k))
                start = k + 1
        out.append((start, len(self.masses) - 1))
        return out

    def forces(self, t: float, t_mid: float, mode: Mode) -> FloatArray:
        locked, s = mode
        F = np.array([m(t, t_mid) for m in self.torque])
        for k, lk in enumerate(locked):
            if not lk:
                m = self.cap(k, t, t_mid) * s[k]
                F[k] -= m
                F[k + 1] += m
        return F

    def accel(self, F: FloatArray, locked: Sequence[bool]) -> FloatArray:
        a = np.empty(len(self.masses))
        J = np.asarray(self.J)
        for p, q in self.clusters(locked):
            a[p : q + 1] = F[p : q + 1].sum() / J[p : q + 1].sum()
        return a

    def locked_moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        locked, _ = mode
        F = self.forces(t, t_mid, mode)
        a = self.accel(F, locked)
        J = np.asarray(self.J)
        M = np.zeros(len(self.clutches))
        for p, q in self.clusters(locked):
            for k in range(p, q):
                M[k] = float(np.sum(F[p : k + 1] - J[p : k + 1] * a[p : k + 1]))
        return M

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        def f(t: float, y: FloatArray) -> FloatArray:
            return self.accel(self.forces(t, t_mid, mode), mode[0])

        return f

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        locked, s = mode
        out: list[tuple[int, Guard]] = []
        for k, lk in enumerate(locked):
            if lk:
                out.append((k, self._holds(k, mode, t_mid)))
            elif self.cap(k, t_mid, t_mid) > 0:  # an open clutch has no direction to keep
                out.append((k, self._slips(k, s[k])))
        return out

    def _holds(self, k: int, mode: Mode, t_mid: float) -> Guard:
        """(21): static capacity minus the moment the locked clutch carries."""

        def g(t: float, y: FloatArray) -> float:
            M = float(self.locked_moments(t, y, mode, t_mid)[k])
            return self.static_factor[k] * self.cap(k, t, t_mid) - abs(M)

        return g

    def _slips(self, k: int, s: int) -> Guard:
        """(22): the slip speed in the direction of the slip."""

        def g(t: float, y: FloatArray) -> float:
            return float(s * (y[k] - y[k + 1]))

        return g

    def equalise(self, y: FloatArray, locked: Sequence[bool]) -> FloatArray:
        """Momentum-preserving common speed of each cluster."""
        J = np.asarray(self.J)
        out = y.copy()
        for p, q in self.clusters(locked):
            out[p : q + 1] = np.dot(J[p : q + 1], y[p : q + 1]) / J[p : q + 1].sum()
        return out

    def resolve(
        self, t: float, y_in: FloatArray, locked: list[bool], s: list[int], t_mid: float
    ) -> tuple[FloatArray, Mode]:
        """Release the worst overloaded locked clutch until every one holds (21)."""
        for k in range(len(locked)):  # an open clutch being engaged slips the way it slips now
            slip = y_in[k] - y_in[k + 1]
            if not locked[k] and abs(slip) > 1e-12 * (1 + abs(y_in[k])):
                s[k] = sign(slip)
        for _ in range(2 * len(locked) + 2):
            y = self.equalise(y_in, locked)
            mode = (tuple(locked), tuple(s))
            M = self.locked_moments(t, y, mode, t_mid)
            viol = [
                (
                    abs(M[k])
                    - self.static_factor[k] * self.cap(k, t, t_mid) * (1 + CAPACITY_TOL)
                    + (1.0 if self.cap(k, t, t_mid) <= 0 else 0.0)
                )
                if locked[k]
                else -math.inf
                for k in range(len(locked))
            ]
            worst = int(np.argmax(viol))
            if viol[worst] <= 0:
                break
            locked[worst] = False
            s[worst] = sign(M[worst])
        for k in range(len(locked)):  # a slipping clutch takes the direction of its slip
            slip = y[k] - y[k + 1]
            if not locked[k] and slip != 0.0 and abs(slip) > 1e-12 * (1 + abs(y[k])):
                s[k] = sign(slip)
        return y, (tuple(locked), tuple(s))

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        y0 = np.asarray(self.omega0, dtype=float)
        locked = [
            self.cap(k, 0.0, 0.0) > 0 and y0[k] == y0[k + 1] for k in range(len(self.clutches))
        ]
        s = [sign(y0[k] - y0[k + 1]) for k in range(len(self.clutches))]
        y, mode = self.resolve(0.0, y0, locked, s, 0.0)
        return y, mode, []

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        locked, s = list(mode[0]), list(mode[1])
        before = tuple(locked)
        if fired is not None and locked[fired]:  # (21): slip in the direction of the moment
            M = self.locked_moments(t, y, mode, t_mid)[fired]
            locked[fired] = False
            s[fired] = sign(M)
        else:
            if fired is not None:
                if self.cap(fired, t, t_mid) > 0:  # (22): the slip changed sign
                    locked[fired] = True
                else:  # an open clutch: only the slip direction turns
                    s[fired] = -s[fired]
        if fired is None:  # a breakpoint: an engaged clutch with no slip (but rounding) locks
            for k in range(len(locked)):
                still = abs(y[k] - y[k + 1]) <= 1e-12 * (1 + abs(y[k]))
                if not locked[k] and self.cap(k, t, t_mid) > 0 and still:
                    locked[k] = True
        y, new = self.resolve(t, y, locked, s, t_mid)
        evs = [
            (t, self.clutches[k], "lock" if new[0][k] else "unlock")
            for k in range(len(locked))
            if new[0][k] != before[k]
        ]
        return y, new, evs

    def speeds(self, Y: FloatArray) -> FloatArray:
        out: FloatArray = Y.T
        return out

    @property
    def devices(self) -> list[str]:
        return self.clutches

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        locked, s = mode
        M = self.locked_moments(t, y, mode, t_mid)
        for k, lk in enumerate(locked):
            if not lk:
                M[k] = self.cap(k, t, t_mid) * s[k]
        return M


def _signal(sig: Any, engagement: bool, t_end: float) -> tuple[Signal, list[float]]:
    """A vsdyn signal (number, step, table, sine from t = 0 on) as a function of (t, t_mid),
    and its kinks in (0, t_end): a step's time, a table's knots, an engagement's zeros."""
    if isinstance(sig, int | float):
        v = float(sig)
        return (lambda t, tm: v), []
    if "step" in sig:
        st = sig["step"]
        T, a, b = float(st["time"]), float(st.get("before", 0.0)), float(st.get("after", 1.0))
        return (lambda t, tm: b if tm >= T else a), [T]
    if "table" in sig:
        xs = [float(r[0]) for r in sig["table"]]
        vs = [float(r[1]) for r in sig["table"]]
        kinks = list(xs)
        if engagement:
            kinks += [
                x0 - v0 * (x1 - x0) / (v1 - v0)
                for x0, x1, v0, v1 in zip(xs, xs[1:], vs, vs[1:], strict=False)
                if v0 * v1 < 0
            ]
        return (lambda t, tm: float(np.interp(t, xs, vs))), kinks
    sn = sig["sine"]
    if sn.get("start", 0.0) != 0.0 or sn.get("stop") is not None:
        raise ValueError("a sine with a start or a stop")
    A, f = float(sn.get("amplitude", 1.0)), float(sn.get("frequency", 1.0))
    ph, c = float(sn.get("phase", 0.0)), float(sn.get("offset", 0.0))
    kinks = []
    if engagement and f > 0 and abs(c) < abs(A):
        th = math.asin(-c / A)
        for base in (th, math.pi - th):
            for k in range(-1, int(f * t_end) + 2):
                kinks.append((base + 2 * math.pi * k - ph) / (2 * math.pi * f))
    return (lambda t, tm: c + A * math.sin(2 * math.pi * f * t + ph)), kinks


def clutch_line(scheme: dict[str, Any]) -> ClutchLine:
    """The hand model of a vsdyn scheme whose masses are in a line, clutch k joining masses
    k and k + 1 (in the order of the scheme's masses), with moments on the masses."""
    ids = [m["id"] for m in scheme["masses"]]
    t_end = float(scheme["simulation"]["t_end"])
    devs = scheme["devices"]
    if len(devs) != len(ids) - 1 or any(
        d["kind"] != "clutch" or d["links"] != ids[k : k + 2] for k, d in enumerate(devs)
    ):
        raise ValueError("not a line of masses joined by clutches")
    kinks: list[float] = []
    engagement = []
    for d in devs:
        f, ks = _signal(d.get("engagement", 1.0), True, t_end)
        engagement.append(f)
        kinks += ks
    torque: list[Signal] = [lambda t, tm: 0.0] * len(ids)
    for ld in scheme.get("loads", []):
        f, ks = _signal(ld["torque"], False, t_end)
        j = ids.index(ld["mass"])
        prev = torque[j]
        torque[j] = lambda t, tm, f=f, prev=prev: prev(t, tm) + f(t, tm)
        kinks += ks
    return ClutchLine(
        masses=ids,
        clutches=[d["id"] for d in devs],
        J=[float(m["inertia"]) for m in scheme["masses"]],
        omega0=[float(m.get("omega0", 0.0)) for m in scheme["masses"]],
        capacity=[float(d["capacity"]) for d in devs],
        engagement=engagement,
        static_factor=[float(d.get("static_factor", 1.0)) for d in devs],
        torque=torque,
        t_end=t_end,
        kinks=sorted({k for k in kinks if 0.0 < k < t_end}),
    )


def two_mass_clutch(
    J1: float = 1.0,
    J2: float = 2.0,
    w1: float = 100.0,
    M1: float = 50.0,
    capacity: float = 150.0,
    t_end: float = 1.0,
) -> ClutchLine:
    """(a) J1 driven by M1 and spinning at w1, J2 at rest, a clutch of constant capacity."""
    return ClutchLine(
        masses=["J1", "J2"],
        clutches=["F1"],
        J=[J1, J2],
        omega0=[w1, 0.0],
        capacity=[capacity],
        engagement=[lambda t, tm: 1.0],
        static_factor=[1.0],
        torque=[lambda t, tm: M1, lambda t, tm: 0.0],
        t_end=t_end,
    )


def two_mass_scheme(
    J1: float = 1.0,
    J2: float = 2.0,
    w1: float = 100.0,
    M1: float = 50.0,
    capacity: float = 150.0,
    t_end: float = 1.0,
) -> dict[str, Any]:
    return {
        "format": "vsdyn.scheme/1",
        "name": "two-mass clutch engagement",
        "masses": [
            {"id": "J1", "inertia": J1, "omega0": w1},
            {"id": "J2", "inertia": J2, "omega0": 0.0},
        ],
        "devices": [
            {"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": capacity},
        ],
        "loads": [{"id": "M1", "kind": "torque", "mass": "J1", "torque": M1}],
        "simulation": {"t_end": t_end, "output_interval": 0.001},
    }


@dataclass(frozen=True)
class MSLCoupledClutches:
    """Parameters of Modelica.Mechanics.Rotational.Examples.CoupledClutches (MSL 4)."""

    J: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    w1: float = 10.0
    sin1_amplitude: float = 10.0  # torque on J1, N·m
    sin1_f: float = 5.0  # Hz
    f: float = 0.2  # clutch1: f_normalized = sin(2π f t + π/2)
    T2: float = 0.4  # clutch2: step to 1
    T3: float = 0.9  # clutch3: step to 1
    fn_max: float = 20.0
    cgeo: float = 1.0
    mu: float = 0.5  # mu_pos = [0, 0.5]: constant
    peak: float = 1.1
    t_end: float = 1.5  # experiment(StopTime=1.5)

    @property
    def capacity(self) -> float:
        return self.fn_max * self.cgeo * self.mu


def coupled_clutches(p: MSLCoupledClutches | None = None) -> ClutchLine:
    """(b) MSL CoupledClutches: clutch capacity = fn_max cgeo mu f_normalized; the clutch
    is free where f_normalized <= 0 (clutch1 from t = 1/(4 f) = 1.25 s on)."""
    p = p or MSLCoupledClutches()
    w = 2 * math.pi * p.f
    A, ws = p.sin1_amplitude, 2 * math.pi * p.sin1_f
    return ClutchLine(
        masses=["J1", "J2", "J3", "J4"],
        clutches=["clutch1", "clutch2", "clutch3"],
        J=list(p.J),
        omega0=[p.w1, 0.0, 0.0, 0.0],
        capacity=[p.capacity] * 3,
        engagement=[
            lambda t, tm: math.sin(w * t + math.pi / 2),
            lambda t, tm: 1.0 if tm >= p.T2 else 0.0,
            lambda t, tm: 1.0 if tm >= p.T3 else 0.0,
        ],
        static_factor=[p.peak] * 3,
        torque=[lambda t, tm: A * math.sin(ws * t)] + [lambda t, tm: 0.0] * 3,
        t_end=p.t_end,
        kinks=[p.T2, p.T3, 1.0 / (4 * p.f)],
    )


# --- the locked brake under a pulsating load ---------------------------------------------


@dataclass
class BrakedMass:
    """One mass J with a brake of capacity C to the ground and a moment A sin(2π f t).
    Locked: the brake carries the moment, M_b = A sin(2π f t); slipping: J ω' = M - C s."""

    J: float = 1.0
    C: float = 10.0
    A: float = 15.0
    f: float = 1.0
    t_end: float = 3.0
    masses: list[str] = field(default_factory=lambda: ["J1"])

    def breakpoints(self) -> list[float]:
        return []

    def moment(self, t: float) -> float:
        return self.A * math.sin(2 * math.pi * self.f * t)

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        return np.zeros(1), (True, 1), []

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        locked, s = mode

        def f(t: float, y: FloatArray) -> FloatArray:
            if locked:
                return np.zeros(1)
            return np.array([(self.moment(t) - self.C * s) / self.J])

        return f

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        locked, s = mode
        if locked:
            return [(0, lambda t, y: self.C - abs(self.moment(t)))]
        return [(0, lambda t, y: float(s * y[0]))]

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        if fired is None:
            return y, mode, []
        locked, _ = mode
        if locked:
            return y, (False, sign(self.moment(t))), [(t, "B", "unlock")]
        if abs(self.moment(t)) <= self.C * (1 + CAPACITY_TOL):
            return np.zeros(1), (True, 1), [(t, "B", "lock")]
        return np.zeros(1), (False, sign(self.moment(t))), []

    def speeds(self, Y: FloatArray) -> FloatArray:
        out: FloatArray = Y.T
        return out

    @property
    def devices(self) -> list[str]:
        return ["B"]

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        locked, s = mode
        return np.array([self.moment(t) if locked else self.C * s])


def braked_mass_scheme(m: BrakedMass) -> dict[str, Any]:
    return {
        "format": "vsdyn.scheme/1",
        "name": "locked brake, pulsating load",
        "masses": [{"id": "J1", "inertia": m.J, "omega0": 0.0}],
        "devices": [{"id": "B", "kind": "brake", "links": ["J1"], "capacity": m.C}],
        "loads": [
            {
                "id": "M",
                "kind": "torque",
                "mass": "J1",
                "torque": {"sine": {"amplitude": m.A, "frequency": m.f}},
            }
        ],
        "simulation": {"t_end": m.t_end, "output_interval": 0.001},
    }


# --- (c) MZKT-7922, 1 -> 2 shift ---------------------------------------------------------


def _table(tab: Sequence[Sequence[float]]) -> Callable[[float], float]:
    ts = np.array([p[0] for p in tab], dtype=float)
    vs = np.array([p[1] for p in tab], dtype=float)
    return lambda t: float(np.interp(t, ts, vs))


@dataclass
class MZKTShift:
    """The shipped example ``mzkt7922`` reduced by hand to its moving part.

    In this scenario the lock-up clutch FB and the brake F4 stay locked, F3 and F5 stay
    open and the vehicle rolls forwards (ROLL slips with its full 628 N·m). Then:
    J2 and J3 turn together (the converter, at speed ratio 1 with λ(1) = 0, carries
    nothing), ω8 = 0, and the planetary box has two coordinates q = (ω4, ω9):
    D3 with ω8 = 0 gives ω7 = (1 - u3) ω9, D1 gives ω5 = (ω4 - (1 - u1) ω7) / u1,
    D2 gives ω6 = (ω4 - (1 - u2) ω7) / u2, and P gives ω10 = ω9 / uP: ω = T q.
    Lagrange: (Tᵀ J T) q' = Tᵀ F - Σ g_kᵀ λ_k with g_k q' = 0 for the locked shift
    elements (F1: ω5 = 0, F2: ω5 - ω6 = 0); λ_k is the moment on the element's first link.
    These assumptions are checked by guards during the run (an error if one breaks).
    State: [ω1, ω23, ω4, ω9, ω11, M_E1, M_E2, M_E3].
    """

    data: dict[str, Any]
    masses: list[str] = field(
        default_factory=lambda: [f"J{i}" for i in range(1, 12)]  # output order
    )

    def __post_init__(self) -> None:
        d = self.data
        m = {x["id"]: x for x in d["masses"]}
        dev = {x["id"]: x for x in d["devices"]}
        ld = {x["id"]: x for x in d["loads"]}
        self.t_end = float(d["simulation"]["t_end"])
        self.Jm = {k: float(v["inertia"]) for k, v in m.items()}
        self.u1 = float(dev["D1"]["ratio"])
        self.u2 = float(dev["D2"]["ratio"])
        self.u3 = float(dev["D3"]["ratio"])
        self.uP = float(dev["P"]["ratio"])
        self.el = {k: dev[k] for k in ("E1", "E2", "E3")}
        self.cap1, self.cap2 = float(dev["F1"]["capacity"]), float(dev["F2"]["capacity"])
        self.sf1 = float(dev["F1"].get("static_factor", 1.0))
        self.sf2 = float(dev["F2"].get("static_factor", 1.0))
        self.eng1 = _table(dev["F1"]["engagement"]["table"])
        self.eng2 = _table(dev["F2"]["engagement"]["table"])
        self.knots = [float(p[0]) for k in ("F1", "F2") for p in dev[k]["engagement"]["table"]]
        self.capB = float(dev["FB"]["capacity"]) * float(dev["FB"]["static_factor"])
        self.capF4 = float(dev["F4"]["capacity"]) * float(dev["F4"]["static_factor"])
        self.roll = float(dev["ROLL"]["capacity"])
        eng, air = ld["ENG"], ld["AIR"]
        self.eng_w = np.array(eng["speed"], dtype=float)
        self.eng_m = np.array(eng["torque"], dtype=float) * float(eng.get("scale", 1.0))
        self.air_w = np.array(air["speed"], dtype=float)
        self.air_m = np.array(air["torque"], dtype=float)
        self.grade = float(ld["GRADE"]["torque"])
        k7 = 1.0 - self.u3
        self.k7 = k7
        # rows: ω4, ω5, ω6, ω7, ω9, ω10 in terms of q = (ω4, ω9)
        self.T = np.array(
            [
                [1.0, 0.0],
                [1.0 / self.u1, -(1.0 - self.u1) * k7 / self.u1],
                [1.0 / self.u2, -(1.0 - self.u2) * k7 / self.u2],
                [0.0, k7],
                [0.0, 1.0],
                [0.0, 1.0 / self.uP],
            ]
        )
        Jb = np.array([self.Jm[j] for j in ("J4", "J5", "J6", "J7", "J9", "J10")])
        self.Jb = Jb
        self.Mq = self.T.T @ (Jb[:, None] * self.T)
        self.g = {1: self.T[1], 2: self.T[1] - self.T[2]}  # constraint rows of F1, F2
        self.J23 = self.Jm["J2"] + self.Jm["J3"]
        self._kkt: dict[tuple[int, ...], FloatArray] = {}

    def breakpoints(self) -> list[float]:
        return self.knots

    def cap(self, t: float) -> tuple[float, float]:
        return self.cap1 * max(self.eng1(t), 0.0), self.cap2 * max(self.eng2(t), 0.0)

    def _inv(self, locked: tuple[int, ...]) -> FloatArray:
        """Inverse of the KKT matrix [[Tᵀ J T, Gᵀ], [G, 0]] of the locked elements."""
        if locked not in self._kkt:
            G = np.array([self.g[k] for k in locked]).reshape(len(locked), 2)
            K = np.block([[self.Mq, G.T], [G, np.zeros((len(locked), len(locked)))]])
            self._kkt[locked] = np.linalg.inv(K)
        return self._kkt[locked]

    def solve(
        self, t: float, y: FloatArray, mode: Mode
    ) -> tuple[FloatArray, FloatArray, dict[int, float], FloatArray]:
        """(dy/dt, box accelerations [ω4..ω10]', locked moments {1|2: λ}, elastic moments)."""
        (l1, l2), (s1, s2) = mode
        w1, w23, w4, w9, w11, y1, y2, y3 = y
        c = [float(self.el[k]["damping"]) for k in ("E1", "E2", "E3")]
        w10 = w9 / self.uP
        ME1 = y1 + c[0] * (w1 - w23)
        ME2 = y2 + c[1] * (w23 - w4)
        ME3 = y3 + c[2] * (w10 - w11)
        C1, C2 = self.cap(t)
        # moments on the box masses (J4, J5, J6, J7, J9, J10) other than the rigid devices
        F = np.zeros(6)
        F[0] += ME2
        F[5] -= ME3
        if not l1:
            F[1] -= C1 * s1
        if not l2:
            F[1] -= C2 * s2
            F[2] += C2 * s2
        locked = tuple(k for k, lk in ((1, l1), (2, l2)) if lk)
        sol = self._inv(locked) @ np.concatenate((self.T.T @ F, np.zeros(len(locked))))
        qd = sol[:2]
        lam = {k: float(sol[2 + i]) for i, k in enumerate(locked)}
        M_eng = float(np.interp(w1, self.eng_w, self.eng_m))
        M_air = float(np.interp(w11, self.air_w, self.air_m))
        s_roll = 1.0 if w11 > 0 else -1.0
        dy = np.array(
            [
                (M_eng - ME1) / self.Jm["J1"],
                (ME1 - ME2) / self.J23,
                qd[0],
                qd[1],
                (ME3 + self.grade + M_air - self.roll * s_roll) / self.Jm["J11"],
                float(self.el["E1"]["stiffness"]) * (w1 - w23),
                float(self.el["E2"]["stiffness"]) * (w23 - w4),
                float(self.el["E3"]["stiffness"]) * (w10 - w11),
            ]
        )
        return dy, self.T @ qd, lam, np.array([ME1, ME2, ME3])

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        return lambda t, y: self.solve(t, y, mode)[0]

    def assumptions(self, t: float, y: FloatArray, mode: Mode) -> FloatArray:
        """Positive while FB and F4 hold and the vehicle rolls forwards."""
        dy, acc, _, Mel = self.solve(t, y, mode)
        M_FB = Mel[0] - self.Jm["J2"] * dy[1]  # J2 ω2' = M_E1 - M_FB
        # J10 ω10' = -M_E3 + M_P; J9 ω9' = (1 - u3) M_D3 - M_P; J8 ω8' = 0 = u3 M_D3 - M_F4
        M_P = self.Jm["J10"] * acc[5] + Mel[2]
        M_D3 = (self.Jm["J9"] * acc[4] + M_P) / self.k7
        M_F4 = self.u3 * M_D3
        return np.array([self.capB - abs(M_FB), self.capF4 - abs(M_F4), y[4]])

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        (l1, l2), (s1, s2) = mode
        out: list[tuple[int, Guard]] = []
        for k, lk, s in ((1, l1, s1), (2, l2, s2)):
            if lk:
                out.append((k - 1, self._holds(k, mode)))
            elif self.cap(t_mid)[k - 1] > 0:  # an open element has no direction to keep
                out.append((k - 1, self._slips(k, s)))
        for i in range(3):
            out.append((2 + i, self._assumed(i, mode)))
        return out

    def _holds(self, k: int, mode: Mode) -> Guard:
        sf = self.sf1 if k == 1 else self.sf2

        def g(t: float, y: FloatArray) -> float:
            lam = self.solve(t, y, mode)[2][k]
            return sf * self.cap(t)[k - 1] - abs(lam)

        return g

    def _slips(self, k: int, s: int) -> Guard:
        def g(t: float, y: FloatArray) -> float:
            return float(s * (self.g[k] @ y[2:4]))

        return g

    def _assumed(self, i: int, mode: Mode) -> Guard:
        def g(t: float, y: FloatArray) -> float:
            return float(self.assumptions(t, y, mode)[i])

        return g

    def project(self, y: FloatArray, locked: tuple[int, ...]) -> FloatArray:
        """Momentum-preserving projection of q onto the locked constraints."""
        if not locked:
            return y
        G = np.array([self.g[k] for k in locked])
        q = y[2:4]
        Minv = np.linalg.inv(self.Mq)
        q = q - Minv @ G.T @ np.linalg.solve(G @ Minv @ G.T, G @ q)
        out = y.copy()
        out[2:4] = q
        return out

    def resolve(
        self, t: float, y_in: FloatArray, lk: list[bool], s: list[int]
    ) -> tuple[FloatArray, Mode]:
        for _ in range(6):
            locked = tuple(k for k in (1, 2) if lk[k - 1])
            y = self.project(y_in, locked)
            mode = (tuple(lk), tuple(s))
            lam = self.solve(t, y, mode)[2]
            caps = self.cap(t)
            sf = (self.sf1, self.sf2)
            viol = [
                abs(lam[k])
                - sf[k - 1] * caps[k - 1] * (1 + CAPACITY_TOL)
                + (1.0 if caps[k - 1] <= 0 else 0.0)
                if k in lam
                else -math.inf
                for k in (1, 2)
            ]
            worst = int(np.argmax(viol))
            if viol[worst] <= 0:
                break
            lk[worst] = False
            s[worst] = sign(lam[worst + 1])
        for k in (1, 2):
            slip = float(self.g[k] @ y[2:4])
            if not lk[k - 1] and abs(slip) > 1e-12 * (1 + abs(y[2])):
                s[k - 1] = sign(slip)
        return y, (tuple(lk), tuple(s))

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        m = {x["id"]: x for x in self.data["masses"]}
        dev = {x["id"]: x for x in self.data["devices"]}
        w4 = float(m["J4"]["omega0"])
        w9 = float(m["J10"]["omega0"]) * self.uP
        y = np.array(
            [
                float(m["J1"]["omega0"]),
                float(m["J2"]["omega0"]),
                w4,
                w9,
                float(m["J11"]["omega0"]),
                float(dev["E1"].get("torque0", 0.0)),
                float(dev["E2"].get("torque0", 0.0)),
                float(dev["E3"].get("torque0", 0.0)),
            ]
        )
        caps = self.cap(0.0)
        lk = [caps[k - 1] > 0 and abs(self.g[k] @ y[2:4]) <= 1e-9 * (1 + w4) for k in (1, 2)]
        s = [sign(float(self.g[k] @ y[2:4])) for k in (1, 2)]
        y, mode = self.resolve(0.0, y, lk, s)
        return y, mode, []

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        if fired is not None and fired >= 2:
            raise RuntimeError(
                f"t = {t}: the reduced model no longer holds "
                f"({['FB slips', 'F4 slips', 'the vehicle stops'][fired - 2]})"
            )
        lk, s = list(mode[0]), list(mode[1])
        before = tuple(lk)
        caps = self.cap(t)
        if fired is not None and lk[fired]:
            lam = self.solve(t, y, mode)[2][fired + 1]
            lk[fired] = False
            s[fired] = sign(lam)
        elif fired is not None:
            if caps[fired] > 0:
                lk[fired] = True
            else:
                s[fired] = -s[fired]
        y, new = self.resolve(t, y, lk, s)
        names = ("F1", "F2")
        evs = [
            (t, names[k], "lock" if new[0][k] else "unlock")
            for k in (0, 1)
            if new[0][k] != before[k]
        ]
        return y, new, evs

    def speeds(self, Y: FloatArray) -> FloatArray:
        w1, w23, w4, w9, w11 = Y[0], Y[1], Y[2], Y[3], Y[4]
        box = self.T @ np.vstack((w4, w9))  # ω4, ω5, ω6, ω7, ω9, ω10
        zero = np.zeros_like(w1)
        out: FloatArray = np.vstack(
            (w1, w23, w23, box[0], box[1], box[2], box[3], zero, box[4], box[5], w11)
        ).T
        return out

    @property
    def devices(self) -> list[str]:
        return ["F1", "F2", "E1", "E2", "E3"]

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        lam = self.solve(t, y, mode)[2]
        caps = self.cap(t)
        (l1, l2), (s1, s2) = mode
        f1 = lam[1] if l1 else caps[0] * s1
        f2 = lam[2] if l2 else caps[1] * s2
        return np.array([f1, f2, y[5], y[6], y[7]])


def mzkt7922() -> MZKTShift:
    data = json.loads((EXAMPLES / "mzkt7922.json").read_text(encoding="utf-8"))
    return MZKTShift(data)


# --- (d) a chain of N masses on elastic shafts, a clutch at one end ------------------------


@dataclass
class ElasticChain:
    """Masses 0..N-1 of inertia J; a clutch of capacity C between 0 and 1; spring-dampers
    (c, d) between i and i+1 for i = 1..N-2; a damper d_end on mass N-1; a moment
    A sin(2π f t) on mass 0. Locked, masses 0 and 1 move as one and the clutch carries
    M = F_0 - J a on its first link. State: [ω (N), M_Y (N-2)]."""

    n: int
    J: float = 1.0
    C: float = 40.0
    c: float = 1.0e4
    d: float = 5.0
    d_end: float = 10.0
    A: float = 150.0
    f: float = 1.0
    t_end: float = 1.0

    @property
    def masses(self) -> list[str]:
        return [f"J{i}" for i in range(self.n)]

    def breakpoints(self) -> list[float]:
        return []

    def forces(self, t: float, y: FloatArray, mode: Mode) -> FloatArray:
        n = self.n
        w = y[:n]
        rel = w[1 : n - 1] - w[2:n]
        Mel = y[n:] + self.d * rel
        F = np.zeros(n)
        F[0] = self.A * math.sin(2 * math.pi * self.f * t)
        F[1 : n - 1] -= Mel
        F[2:n] += Mel
        F[n - 1] -= self.d_end * w[n - 1]
        locked, s = mode
        if not locked:
            F[0] -= self.C * s
            F[1] += self.C * s
        return F

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        n, locked = self.n, mode[0]

        def f(t: float, y: FloatArray) -> FloatArray:
            F = self.forces(t, y, mode)
            dy = np.empty_like(y)
            dy[:n] = F / self.J
            if locked:
                dy[0] = dy[1] = (F[0] + F[1]) / (2 * self.J)
            dy[n:] = self.c * (y[1 : n - 1] - y[2:n])
            return dy

        return f

    def clutch_moment(self, t: float, y: FloatArray) -> float:
        F = self.forces(t, y, (True, 1))
        return float(F[0] - self.J * (F[0] + F[1]) / (2 * self.J))

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        locked, s = mode
        if locked:
            return [(0, lambda t, y: self.C - abs(self.clutch_moment(t, y)))]
        return [(0, lambda t, y: float(s * (y[0] - y[1])))]

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        return np.zeros(2 * self.n - 2), (True, 1), []

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        if fired is None:
            return y, mode, []
        if mode[0]:
            return y, (False, sign(self.clutch_moment(t, y))), [(t, "C", "unlock")]
        y = y.copy()
        y[0] = y[1] = 0.5 * (y[0] + y[1])
        M = self.clutch_moment(t, y)
        if abs(M) <= self.C * (1 + CAPACITY_TOL):
            return y, (True, 1), [(t, "C", "lock")]
        return y, (False, sign(M)), []

    def speeds(self, Y: FloatArray) -> FloatArray:
        out: FloatArray = Y[: self.n].T
        return out

    @property
    def devices(self) -> list[str]:
        return ["C"]

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        locked, s = mode
        return np.array([self.clutch_moment(t, y) if locked else self.C * s])


def chain_scheme(m: ElasticChain, output_interval: float = 0.001) -> dict[str, Any]:
    n = m.n
    masses = [{"id": f"J{i}", "inertia": m.J, "omega0": 0.0} for i in range(n)]
    devices: list[dict[str, Any]] = [
        {"id": "C", "kind": "clutch", "links": ["J0", "J1"], "capacity": m.C}
    ]
    devices += [
        {
            "id": f"E{i}",
            "kind": "spring_damper",
            "links": [f"J{i}", f"J{i + 1}"],
            "stiffness": m.c,
            "damping": m.d,
        }
        for i in range(1, n - 1)
    ]
    devices.append({"id": "D", "kind": "damper", "links": [f"J{n - 1}"], "damping": m.d_end})
    return {
        "format": "vsdyn.scheme/1",
        "name": f"elastic chain of {n} masses, clutch at one end",
        "masses": masses,
        "devices": devices,
        "loads": [
            {
                "id": "M",
                "kind": "torque",
                "mass": "J0",
                "torque": {"sine": {"amplitude": m.A, "frequency": m.f}},
            }
        ],
        "simulation": {"t_end": m.t_end, "output_interval": output_interval},
    }


# --- MSL Rotational.Examples.Backlash ------------------------------------------------------


@dataclass
class MSLBacklash:
    """Two inertias J turned by phi0 against a fixed flange and released: one on a
    spring-damper, one on an ElastoBacklash (MSL's characteristic, written from its
    documentation in MSL's own sign: phi_rel = phi_b - phi_a, the flange a fixed). The
    contact state changes at events phi_rel = +-b/2."""

    J: float = 5.0
    c: float = 20e3
    d: float = 50.0
    b: float = math.pi / 4
    phi0: float = math.pi / 2
    t_end: float = 1.0
    masses: list[str] = field(default_factory=lambda: ["I1", "I2"])
    devices: list[str] = field(default_factory=lambda: ["SD", "BL"])

    def breakpoints(self) -> list[float]:
        return []

    def _state(self, phi: float) -> int:
        h = self.b / 2
        return 1 if phi > h else (-1 if phi < -h else 0)

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        return np.array([self.phi0, 0.0, self.phi0, 0.0]), (self._state(self.phi0),), []

    def tau_backlash(self, phi: float, w: float, state: int) -> float:
        """MSL ElastoBacklash: torque on flange_b in contact state +1 / -1 / 0."""
        h = self.b / 2
        if state == 0:
            return 0.0
        tc = self.c * (phi - h) if state == 1 else self.c * (phi + h)
        td = self.d * w
        if state == 1:
            return 0.0 if tc + td <= 0 else tc + min(tc, td)
        return 0.0 if tc + td >= 0 else tc + max(tc, td)

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        st = int(mode[0])

        def f(t: float, y: FloatArray) -> FloatArray:
            tau1 = self.c * y[0] + self.d * y[1]
            tau2 = self.tau_backlash(float(y[2]), float(y[3]), st)
            return np.array([y[1], -tau1 / self.J, y[3], -tau2 / self.J])

        return f

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        st, h = int(mode[0]), self.b / 2
        if st == 1:
            return [(0, lambda t, y: float(y[2] - h))]
        if st == -1:
            return [(0, lambda t, y: float(-y[2] - h))]
        return [(0, lambda t, y: float(min(h - y[2], h + y[2])))]

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        if fired is None:
            return y, mode, []
        if int(mode[0]) == 0:
            return y, (1 if y[2] > 0 else -1,), [(t, "BL", "contact")]
        return y, (0,), [(t, "BL", "free")]

    def speeds(self, Y: FloatArray) -> FloatArray:
        return np.asarray(Y[[1, 3]].T, dtype=np.float64)

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        """In vsdyn's sign (the moment on the first link, the fixed flange): the spring's
        elastic moment -c phi1 and the backlash's moment -tau."""
        tau2 = self.tau_backlash(float(y[2]), float(y[3]), int(mode[0]))
        return np.array([-self.c * y[0], -tau2])


# --- MSL Rotational.Examples.Friction ------------------------------------------------------


@dataclass
class MSLFriction:
    """inertia3 driven by A sin(w t) until t_stop, a clutch (C_c, engaged throughout) to
    inertia2, a spring-damper (c, d) from inertia2 to inertia1, and a brake (C_b) on inertia1
    applied by a step at t_brake. MSL's friction law with a constant mu: static = kinetic.

    State [w3, w2, w1, phi] with phi = phi2 - phi1; the spring's moment M_s = c phi +
    d (w2 - w1) pulls inertia2 back and inertia1 on. Mode (clutch locked, its slip
    direction, brake locked, its slip direction). Locked clutch: w3 = w2 move as one, and
    it carries M_c = T - J3 a (what inertia3 passes on)."""

    J3: float = 1.0
    J2: float = 0.05
    J1: float = 1.0
    w0: tuple[float, float, float] = (100.0, 90.0, 90.0)
    A: float = 200.0
    w: float = 100.0  # rad/s: MSL's f = 50 / pi Hz
    t_stop: float = 0.5  # MSL's step2: the drive ends
    C_c: float = 80.0  # fn_max cgeo mu = 160 x 1 x 0.5
    C_b: float = 800.0  # 1600 x 1 x 0.5
    t_brake: float = 0.5
    c: float = 160.0
    d: float = 1.0
    t_end: float = 3.0
    masses: list[str] = field(default_factory=lambda: ["inertia3", "inertia2", "inertia1"])
    devices: list[str] = field(default_factory=lambda: ["clutch", "spring", "brake"])

    def breakpoints(self) -> list[float]:
        return sorted({self.t_stop, self.t_brake})

    def drive(self, t: float, t_mid: float) -> float:
        return self.A * math.sin(self.w * t) if t_mid < self.t_stop else 0.0

    def spring(self, y: FloatArray) -> float:
        return float(self.c * y[3] + self.d * (y[1] - y[2]))

    def accel(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        cl, sc, bl, sb = mode
        T, Ms = self.drive(t, t_mid), self.spring(y)
        if cl:
            a3 = a2 = (T - Ms) / (self.J3 + self.J2)
        else:
            a3 = (T - self.C_c * sc) / self.J3
            a2 = (self.C_c * sc - Ms) / self.J2
        braking = t_mid >= self.t_brake
        a1 = 0.0 if braking and bl else (Ms - (self.C_b * sb if braking else 0.0)) / self.J1
        return np.array([a3, a2, a1])

    def clutch_moment(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> float:
        return float(self.drive(t, t_mid) - self.J3 * self.accel(t, y, mode, t_mid)[0])

    def initial(self) -> tuple[FloatArray, Mode, list[EventRecord]]:
        w3, w2, w1 = self.w0
        return np.array([w3, w2, w1, 0.0]), (False, sign(w3 - w2), False, sign(w1)), []

    def rhs(self, mode: Mode, t_mid: float) -> Rhs:
        def f(t: float, y: FloatArray) -> FloatArray:
            a = self.accel(t, y, mode, t_mid)
            return np.array([a[0], a[1], a[2], y[1] - y[2]])

        return f

    def guards(self, mode: Mode, t_mid: float) -> list[tuple[int, Guard]]:
        cl, sc, bl, sb = mode
        out: list[tuple[int, Guard]] = []
        if cl:
            out.append((0, lambda t, y: self.C_c - abs(self.clutch_moment(t, y, mode, t_mid))))
        else:
            out.append((0, lambda t, y: float(sc * (y[0] - y[1]))))
        if t_mid >= self.t_brake:
            if bl:
                out.append((1, lambda t, y: self.C_b - abs(self.spring(y))))
            else:
                out.append((1, lambda t, y: float(sb * y[2])))
        return out

    def switch(
        self, t: float, y: FloatArray, mode: Mode, fired: int | None, t_mid: float
    ) -> tuple[FloatArray, Mode, list[EventRecord]]:
        cl, sc, bl, sb = mode
        y = y.copy()
        evs: list[EventRecord] = []
        if fired == 0 and cl:  # (21): torn loose the way its moment pulls
            sc = sign(self.clutch_moment(t, y, mode, t_mid))
            cl = False
            evs.append((t, "clutch", "unlock"))
        elif fired == 0:  # (22): the slip reached zero; it locks if it then holds
            y[0] = y[1] = (self.J3 * y[0] + self.J2 * y[1]) / (self.J3 + self.J2)
            trial = (True, sc, bl, sb)
            if abs(self.clutch_moment(t, y, trial, t_mid)) <= self.C_c * (1 + CAPACITY_TOL):
                cl = True
                evs.append((t, "clutch", "lock"))
            else:
                sc = -sc
        elif fired == 1 and bl:
            sb, bl = sign(self.spring(y)), False
            evs.append((t, "brake", "unlock"))
        elif fired == 1:
            y[2] = 0.0
            if abs(self.spring(y)) <= self.C_b * (1 + CAPACITY_TOL):
                bl = True
                evs.append((t, "brake", "lock"))
            else:
                sb = -sb
        else:  # a breakpoint (the drive ends, the brake is applied): the clutch may let go
            sb = sign(y[2])
            if cl and abs(self.clutch_moment(t, y, mode, t_mid)) > self.C_c:
                sc, cl = sign(self.clutch_moment(t, y, mode, t_mid)), False
                evs.append((t, "clutch", "unlock"))
        return y, (cl, sc, bl, sb), evs

    def speeds(self, Y: FloatArray) -> FloatArray:
        return np.asarray(Y[:3].T, dtype=np.float64)

    def moments(self, t: float, y: FloatArray, mode: Mode, t_mid: float) -> FloatArray:
        cl, sc, bl, sb = mode
        mc = self.clutch_moment(t, y, mode, t_mid) if cl else self.C_c * sc
        braking = t_mid >= self.t_brake
        mb = self.spring(y) if braking and bl else (self.C_b * sb if braking else 0.0)
        return np.array([mc, -self.spring(y), mb])
