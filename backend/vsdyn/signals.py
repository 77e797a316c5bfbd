"""Signals of time: a number, a table (piecewise linear, held outside), a step, a sine
(from its start, up to its stop if it has one: the offset alone outside).

A signal is packed as ``[kind, ...parameters]`` and evaluated by one compiled function,
:func:`at`, that the kernel calls on its buffer and Python calls through :func:`value`.
Breakpoints (table corners, step times, and for engagements the instants where the value
crosses 0, since the capacity is cut there) are where the integrator must not step across.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vsdyn.params import Signal, SineSignal, StepSignal, TableSignal

FloatArray = NDArray[np.float64]

# kind codes of a packed signal: [kind, ...parameters]
CONST, TABLE, STEP, SINE = 0, 1, 2, 3
# a step never spans more than this fraction of a sine's period (guards are sampled inside)
SINE_STEP_FRACTION = 1.0 / 8.0
# zero crossings of a sine engagement become breakpoints up to this many
MAX_SINE_BREAKPOINTS = 10_000


def pack(sig: Signal) -> FloatArray:
    """Packed form: CONST v | TABLE n t0..tn-1 v0..vn-1 | STEP T before after |
    SINE A f phi c start stop (stop inf: none)."""
    if isinstance(sig, TableSignal):
        pts = np.asarray(sig.table, dtype=float).reshape(-1, 2)
        return np.concatenate(([TABLE, len(pts)], pts[:, 0], pts[:, 1]))
    if isinstance(sig, StepSignal):
        s = sig.step
        return np.array([STEP, s.time, s.before, s.after])
    if isinstance(sig, SineSignal):
        w = sig.sine
        stop = math.inf if w.stop is None else w.stop
        return np.array([SINE, w.amplitude, w.frequency, w.phase, w.offset, w.start, stop])
    return np.array([CONST, float(sig)])


KNOT_BAND = 1e-9  # relative: a table's argument this close to a knot is at it, not across


@njit(cache=True, error_model="numpy", inline="always")
def interp(x: float, buf: FloatArray, ox: int, of: int, n: int) -> float:
    """Piecewise linear in buf[ox:ox+n] -> buf[of:of+n], held at the ends (as np.interp)."""
    if x <= buf[ox]:
        return float(buf[of])
    if x >= buf[ox + n - 1]:
        return float(buf[of + n - 1])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if buf[ox + mid] <= x:
            lo = mid
        else:
            hi = mid
    x0, x1 = buf[ox + lo], buf[ox + hi]
    return float(buf[of + lo] + (buf[of + hi] - buf[of + lo]) * (x - x0) / (x1 - x0))


@njit(cache=True, error_model="numpy", inline="always")
def segment(x: float, buf: FloatArray, ox: int, n: int) -> int:
    """The piece of a table that x is on: the number of its knots buf[ox:ox+n] at or below
    x (0 and n: the held ends)."""
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if buf[ox + mid] <= x:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def interp_on(x: float, buf: FloatArray, ox: int, of: int, n: int, seg: int) -> float:
    """:func:`interp` on piece ``seg`` of the table, its line extended past its knots (as a
    friction law past zero slip, until the stepper has located the crossing); seg < 0: on
    x's own piece."""
    if seg < 0:
        return interp(x, buf, ox, of, n)
    if seg == 0:
        return float(buf[of])
    if seg >= n:
        return float(buf[of + n - 1])
    x0, x1 = buf[ox + seg - 1], buf[ox + seg]
    return float(buf[of + seg - 1] + (buf[of + seg] - buf[of + seg - 1]) * (x - x0) / (x1 - x0))


@njit(cache=True, error_model="numpy", inline="always")
def margin(x: float, buf: FloatArray, ox: int, n: int, seg: int, cap: float) -> float:
    """How far x is inside piece ``seg`` of the table (within -cap..cap), widened by a band
    of rounding: a guard, <= 0 once x has crossed a knot (a kink of the law)."""
    lo = buf[ox + seg - 1] if seg > 0 else -math.inf
    hi = buf[ox + seg] if seg < n else math.inf
    return min(x - max(lo, -cap), min(hi, cap) - x) + KNOT_BAND * (1.0 + abs(x))


@njit(cache=True, error_model="numpy", inline="always")
def at(kind: int, buf: FloatArray, o: int, n: int, t: float) -> float:
    """A signal's value at t; its parameters at buf[o:] (n table points for a table)."""
    if kind == CONST:
        return float(buf[o])
    if kind == TABLE:
        return interp(t, buf, o, o + n, n)
    if kind == STEP:
        return float(buf[o + 2] if t >= buf[o] else buf[o + 1])
    if t < buf[o + 4] or t >= buf[o + 5]:
        return float(buf[o + 3])
    x = 2.0 * math.pi * buf[o + 1] * (t - buf[o + 4]) + buf[o + 2]
    return float(buf[o + 3] + buf[o] * math.sin(x))


@njit(cache=True, error_model="numpy")
def _value(p: FloatArray, t: float) -> float:
    kind = int(p[0])
    return at(kind, p, 2 if kind == TABLE else 1, int(p[1]) if kind == TABLE else 0, t)


def value(p: FloatArray, t: float) -> float:
    """A packed signal at time t (the kernel's own evaluation)."""
    return float(_value(p, float(t)))


def breakpoints(p: FloatArray, t_end: float, engagement: bool = False) -> list[float]:
    """Times in (0, t_end) where the signal or its slope jumps; for an engagement also
    where it crosses 0 (the capacity is max(0, engagement))."""
    kind = int(p[0])
    out: list[float] = []
    if kind == TABLE:
        n = int(p[1])
        ts, vs = p[2 : 2 + n], p[2 + n : 2 + 2 * n]
        out += [float(x) for x in ts]
        if engagement:
            for a in range(n - 1):
                v0, v1 = vs[a], vs[a + 1]
                if (v0 < 0 < v1) or (v1 < 0 < v0):
                    out.append(float(ts[a] + (0.0 - v0) * (ts[a + 1] - ts[a]) / (v1 - v0)))
    elif kind == STEP:
        out.append(float(p[1]))
    elif kind == SINE:
        amp, f, phi, c, start, stop = (float(v) for v in p[1:7])
        out += [start] + ([stop] if math.isfinite(stop) else [])
        if engagement and f > 0 and abs(c) < abs(amp) and 2 * f * t_end <= MAX_SINE_BREAKPOINTS:
            # c + A sin(2 pi f (t - start) + phi) = 0 at 2 pi f (t - start) + phi = theta0 +
            # 2 pi k, pi - theta0 + 2 pi k (from the start on, before the stop)
            th = math.asin(-c / amp)
            w = 2 * math.pi * f
            for base in (th, math.pi - th):
                k0 = math.ceil((phi - base) / (2 * math.pi))
                for k in range(k0, k0 + int(f * max(t_end - start, 0.0)) + 2):
                    x = start + (base + 2 * math.pi * k - phi) / w
                    if x < stop:
                        out.append(x)
    return sorted(x for x in set(out) if 0.0 < x < t_end)


def time_scale(p: FloatArray) -> float:
    """The largest step that samples the signal well enough for the guards (inf if any)."""
    if int(p[0]) == SINE and p[2] > 0 and p[1] != 0:
        return SINE_STEP_FRACTION / float(p[2])
    return math.inf


def window(p: FloatArray) -> tuple[float, float]:
    """[start, stop) where the signal varies as a sine (all time for the other kinds)."""
    if int(p[0]) == SINE:
        return float(p[5]), float(p[6])
    return -math.inf, math.inf
