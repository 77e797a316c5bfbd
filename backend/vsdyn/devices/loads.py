"""External moments M_B: a moment over time, and a speed curve (an engine's full-load
characteristic, a road load) scaled over time."""

from __future__ import annotations

import math
from typing import Literal

from numba import njit

from vsdyn.layout import (
    H_NCV,
    H_NTL,
    I_CVL,
    I_CVM,
    I_CVO,
    I_CVS,
    I_KNS,
    I_SK,
    I_SL,
    I_SO,
    I_TLM,
    I_TLS,
    FloatArray,
    IntArray,
)
from vsdyn.params import Id, Num, Placed, Signal, param
from vsdyn.signals import at, interp_on, margin, segment


class TorqueLoad(Placed):
    id: Id
    kind: Literal["torque"]
    mass: str = param("Mass the moment acts on")
    torque: Signal = param("External moment M_B over time", "N·m")


class SpeedCurveLoad(Placed):
    id: Id
    kind: Literal["speed_curve"]
    mass: str = param("Mass the moment acts on")
    speed: list[Num] = param("Speeds, increasing", "rad/s")
    torque: list[Num] = param("Moments at those speeds (piecewise linear, held at the ends)", "N·m")
    scale: Signal = param("Scale over time (e.g. throttle)", default=1.0)


@njit(cache=True, error_model="numpy", inline="always")
def signal(k: int, t: float, mf: FloatArray, mi: IntArray) -> float:
    """Signal number k of the model (loads first, then engagements) at t."""
    return at(mi[mi[I_SK] + k], mf, mi[mi[I_SO] + k], mi[mi[I_SL] + k], t)


@njit(cache=True, error_model="numpy", inline="always")
def add_moments(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int
) -> float:
    """External moments into M_(j) at w[oF:]; returns their power."""
    p_ext = 0.0
    otlm, otls = mi[I_TLM], mi[I_TLS]
    for q in range(mi[H_NTL]):
        j = mi[otlm + q]
        v = signal(mi[otls + q], t, mf, mi)
        w[oF + j] += v
        p_ext += v * y[j]
    ocvm, ocvo, ocvl, ocvs, oks = mi[I_CVM], mi[I_CVO], mi[I_CVL], mi[I_CVS], mi[I_KNS]
    for q in range(mi[H_NCV]):
        j = mi[ocvm + q]
        o, n = mi[ocvo + q], mi[ocvl + q]
        v = signal(mi[ocvs + q], t, mf, mi) * interp_on(y[j], mf, o, o + n, n, mi[oks + q])
        w[oF + j] += v
        p_ext += v * y[j]
    return p_ext


@njit(cache=True, error_model="numpy", inline="always")
def hold_pieces(y: FloatArray, mf: FloatArray, mi: IntArray, on: bool) -> None:
    """Hold each speed curve on the piece its mass's speed is on (``on``), or release it."""
    ocvm, ocvo, ocvl, oks = mi[I_CVM], mi[I_CVO], mi[I_CVL], mi[I_KNS]
    for q in range(mi[H_NCV]):
        n = mi[ocvl + q]
        mi[oks + q] = segment(y[mi[ocvm + q]], mf, mi[ocvo + q], n) if on and n > 1 else -1


@njit(cache=True, error_model="numpy", inline="always")
def knot_guards(y: FloatArray, mf: FloatArray, mi: IntArray, g: FloatArray, o: int) -> None:
    """Guards to g[o:]: how far each held speed curve's speed is inside its piece."""
    ocvm, ocvo, ocvl, oks = mi[I_CVM], mi[I_CVO], mi[I_CVL], mi[I_KNS]
    for q in range(mi[H_NCV]):
        seg = mi[oks + q]
        x = y[mi[ocvm + q]]
        g[o + q] = margin(x, mf, mi[ocvo + q], mi[ocvl + q], seg, math.inf) if seg >= 0 else 1.0
