"""Signals of time: a number, a table (piecewise linear, held outside), a step, a sine.

A compiled signal is a small packed array so the solver can evaluate it fast; the
breakpoints (table corners, step times) are where the integrator must not step across.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vsdyn.scheme import Signal, SineSignal, StepSignal, TableSignal

FloatArray = NDArray[np.float64]

# kind codes of a packed signal: [kind, ...parameters]
CONST, TABLE, STEP, SINE = 0, 1, 2, 3


def pack(sig: Signal) -> FloatArray:
    """Packed form: CONST v | TABLE n t0..tn-1 v0..vn-1 | STEP T before after | SINE A f phi c."""
    if isinstance(sig, TableSignal):
        pts = np.asarray(sig.table, dtype=float).reshape(-1, 2)
        return np.concatenate(([TABLE, len(pts)], pts[:, 0], pts[:, 1]))
    if isinstance(sig, StepSignal):
        s = sig.step
        return np.array([STEP, s.time, s.before, s.after])
    if isinstance(sig, SineSignal):
        w = sig.sine
        return np.array([SINE, w.amplitude, w.frequency, w.phase, w.offset])
    return np.array([CONST, float(sig)])


def value(p: FloatArray, t: float) -> float:
    """Evaluate a packed signal at time t."""
    kind = int(p[0])
    if kind == CONST:
        return float(p[1])
    if kind == TABLE:
        n = int(p[1])
        return float(np.interp(t, p[2 : 2 + n], p[2 + n : 2 + 2 * n]))
    if kind == STEP:
        return float(p[3] if t >= p[1] else p[2])
    return float(p[4] + p[1] * math.sin(2.0 * math.pi * p[2] * t + p[3]))


def breakpoints(p: FloatArray) -> list[float]:
    """Times where the signal or its slope jumps."""
    kind = int(p[0])
    if kind == TABLE:
        n = int(p[1])
        return [float(x) for x in p[2 : 2 + n]]
    if kind == STEP:
        return [float(p[1])]
    return []


def signal_values(sig: Signal) -> list[float]:
    """Every number a signal holds (for finiteness checks)."""
    if isinstance(sig, TableSignal):
        return [v for pt in sig.table for v in pt]
    if isinstance(sig, StepSignal):
        return [sig.step.time, sig.step.before, sig.step.after]
    if isinstance(sig, SineSignal):
        w = sig.sine
        return [w.amplitude, w.frequency, w.phase, w.offset]
    return [float(sig)]
