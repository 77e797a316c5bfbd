"""Elastic devices: the spring-damper (elastic shaft, gear or differential with its damper),
the elastic shaft with backlash (MSL ElastoBacklash) and the free damper to the ground.

Spring-damper: elastic moment M_Y is a state, dM_Y/dt = c * (relative speed) (18); the
moment on the first link is M_Y + d * (relative speed). Damper: -d omega_a on its mass.

Backlash: the same state M_Y = c (phi_rel - phi_rel0), phi_rel = phi_a - phi_b; in the gap
|M_Y| <= c b / 2 no moment; in contact the spring moment tau_c = M_Y -+ c b / 2 and the
damping d w_rel limited as in MSL (never pulling, and |tau_d| <= |tau_c|, so the moment is
continuous when contact begins). Contact and free flight are events: the state (+1, -1, 0)
changes only at a located crossing of its guard.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar, Literal

import numpy as np
from numba import njit

from vsdyn.layout import (
    F_DAMP,
    F_DMD,
    F_ELC,
    F_GAP,
    H_E,
    H_N,
    H_NBL,
    H_NDM,
    H_NF,
    H_NG,
    I_BLM,
    I_BLQ,
    I_DMM,
    I_ELI,
    I_ELP,
    Buffers,
    FloatArray,
    IntArray,
)
from vsdyn.params import DeviceBase, Num, param, ratio_rules

# a backlash below this is none (MSL's bEps): the device is a spring-damper
BACKLASH_EPS = 1e-10


class SpringDamper(DeviceBase):
    kind: Literal["spring_damper"]
    stiffness: Num = param("Torsional stiffness c", "N·m/rad", gt=0.0)
    damping: Num = param("Damping d", "N·m·s/rad", ge=0.0, default=0.0)
    ratio: Num = param("Ratio u: relative speed omega_a - u omega_b", ne=0.0, default=1.0)
    torque0: Num = param("Initial elastic moment", "N·m", default=0.0)
    GROUP: ClassVar[str] = "elastic"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio]

    def rules(self) -> Iterator[tuple[str, str]]:
        """Rules between fields (validate reports them with the device's path)."""
        yield from ratio_rules(self.ratio, carrier=False)


class ElastoBacklash(DeviceBase):
    """MSL ElastoBacklash between two masses: backlash b in series with a spring c and a
    damper d. The relative angle is phi_a - phi_b (MSL's phi_rel is phi_b - phi_a)."""

    kind: Literal["elasto_backlash"]
    c: Num = param("Spring constant", "N·m/rad", gt=0.0)
    d: Num = param("Damping constant", "N·m·s/rad", ge=0.0, default=0.0)
    b: Num = param("Total backlash", "rad", ge=0.0, default=0.0)
    phi_rel0: Num = param(
        "Unstretched angle (centre of the gap) of phi_a - phi_b", "rad", default=0.0
    )
    phi_rel_start: Num = param("Relative angle phi_a - phi_b at t = 0", "rad", default=0.0)
    GROUP: ClassVar[str] = "elastic"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]

    @property
    def stiffness(self) -> float:
        return self.c

    @property
    def damping(self) -> float:
        return self.d

    @property
    def torque0(self) -> float:
        """The state M_Y = c (phi_rel - phi_rel0) at t = 0."""
        return self.c * (self.phi_rel_start - self.phi_rel0)

    def half_gap(self) -> float:
        """c b / 2 in moment units; -1 when b is below MSL's minimum (a plain spring)."""
        return self.c * self.b / 2.0 if self.b > BACKLASH_EPS else -1.0


class Damper(DeviceBase):
    kind: Literal["damper"]
    damping: Num = param("Damping d: moment -d omega_a to the ground", "N·m·s/rad", ge=0.0)
    GROUP: ClassVar[str] = "other"
    LINKS: ClassVar[tuple[str, ...]] = ("a",)


# contact states of a backlash device: 0 free; on the side s = sign(state) (s M_Y beyond
# the gap) the spring part tau_c and damping tau_d = d w_rel give u = s tau_c >= 0,
# v = s tau_d, and MSL's moment tau_c + min(tau_c, tau_d) (side +) has three smooth pieces:
# 1 damping limited by the spring (v >= u, moment 2 tau_c), 2 plain (|v| < u, tau_c + tau_d),
# 3 cut to 0 as it would pull (v <= -u). Each piece is a state, so every kink is an event.
FREE, LIMITED, PLAIN, CUT = 0, 1, 2, 3


def _pieces(m_y: float, r: float, d: float, gap: float) -> tuple[int, float, float]:
    """(side, u, v) of a backlash at M_Y = m_y, relative speed r (side 0 in the gap)."""
    if m_y > gap:
        side = 1
    elif m_y < -gap:
        side = -1
    else:
        return 0, 0.0, 0.0
    return side, side * m_y - gap, side * d * r


def contact_state(m_y: float, r: float, d: float, gap: float) -> int:
    """The state of a backlash at M_Y = m_y and relative speed r."""
    side, u, v = _pieces(m_y, r, d, gap)
    if side == 0:
        return FREE
    return side * (LIMITED if v >= u else (CUT if v <= -u else PLAIN))


def next_state(state: int, m_y: float, r: float, d: float, gap: float) -> int:
    """The state after the guard of `state` has crossed zero at (m_y, r)."""
    if state == FREE:  # contact begins, the damping limited by the spring (0 at first)
        side = 1 if m_y > 0 else -1
        return side * (LIMITED if side * d * r > 0 else PLAIN)
    side, piece = (1 if state > 0 else -1), abs(state)
    u, v = side * m_y - gap, side * d * r
    if piece == LIMITED:
        return side * PLAIN
    if piece == PLAIN:  # which edge: v = u (to LIMITED) or v = -u (cut, or free if v >= 0)
        if abs(u - v) < abs(u + v):
            return side * LIMITED
        return side * CUT if v < 0 else FREE
    return FREE if abs(u) <= abs(u + v) else side * PLAIN  # CUT: tau_c = 0, or it pushes again


def pack(b: Buffers, ed: list[Any], n_fric: int) -> list[int]:
    """Gaps and contact states of the elastic devices into the model buffers; returns the
    indices (among the elastic devices) of those with a backlash. The states are set from
    the initial speeds by the switching logic."""
    gaps = [d.half_gap() if isinstance(d, ElastoBacklash) else -1.0 for d in ed]
    bl = [q for q, g in enumerate(gaps) if g >= 0.0]
    b.floats(F_GAP, gaps)
    b.ints(I_BLQ, bl)
    b.ints(I_BLM, [FREE for _ in bl])
    b.head[H_NBL] = len(bl)
    b.head[H_NG] = n_fric + len(bl)
    return bl


@njit(cache=True, error_model="numpy", inline="always")
def _backlash(m_y: float, r: float, d: float, gap: float, state: int) -> tuple[float, float]:
    """(moment on the first link, spring part tau_c) of a backlash in contact state
    `state` (MSL ElastoBacklash's characteristic, piece by piece)."""
    if state == FREE:
        return 0.0, 0.0
    side = 1.0 if state > 0 else -1.0
    # each piece's law is extended smoothly past its edges (where the state only is until
    # its guard's crossing is located), so the moment and the energy rates stay smooth
    tc = m_y - side * gap
    piece = state if state > 0 else -state
    if piece == LIMITED:
        return 2.0 * tc, tc
    if piece == PLAIN:
        return tc + d * r, tc
    return 0.0, tc


@njit(cache=True, error_model="numpy", inline="always")
def _state(q: int, mi: IntArray) -> int:
    """Contact state of backlash device q."""
    for k in range(mi[H_NBL]):
        if mi[mi[I_BLQ] + k] == q:
            return int(mi[mi[I_BLM] + k])
    return FREE


@njit(cache=True, error_model="numpy", inline="always")
def add_moments(
    y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int, orel: int
) -> float:
    """Elastic moments (18) and dampers into M_(j) at w[oF:]; relative speeds to w[orel:].
    Returns the dissipated power."""
    n = mi[H_N]
    p_diss = 0.0
    oelp, oeli, oelc, odamp, ogap = mi[I_ELP], mi[I_ELI], mi[F_ELC], mi[F_DAMP], mi[F_GAP]
    for q in range(mi[H_E]):
        p0, p1 = mi[oelp + q], mi[oelp + q + 1]
        r = 0.0
        for p in range(p0, p1):
            r += mf[oelc + p] * y[mi[oeli + p]]
        w[orel + q] = r
        d = mf[odamp + q]
        gap = mf[ogap + q]
        if gap < 0.0:
            mel = y[n + q] + d * r
            p_diss += d * r * r
        else:
            mel, tc = _backlash(y[n + q], r, d, gap, _state(q, mi))
            p_diss += (mel - tc) * r
        for p in range(p0, p1):
            w[oF + mi[oeli + p]] -= mf[oelc + p] * mel
    odmm, odmd = mi[I_DMM], mi[F_DMD]
    for q in range(mi[H_NDM]):
        j = mi[odmm + q]
        v = mf[odmd + q] * y[j]
        w[oF + j] -= v
        p_diss += v * y[j]
    return p_diss


@njit(cache=True, error_model="numpy", inline="always")
def moment(q: int, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """The reported moment of elastic device q: M_Y of a spring-damper, the moment a
    backlash transmits (on its first link)."""
    n = mi[H_N]
    gap = mf[mi[F_GAP] + q]
    if gap < 0.0:
        return float(y[n + q])
    r = 0.0
    oelp, oeli, oelc = mi[I_ELP], mi[I_ELI], mi[F_ELC]
    for p in range(mi[oelp + q], mi[oelp + q + 1]):
        r += mf[oelc + p] * y[mi[oeli + p]]
    return _backlash(y[n + q], r, mf[mi[F_DAMP] + q], gap, _state(q, mi))[0]


@njit(cache=True, error_model="numpy", inline="always")
def guard_values(y: FloatArray, mf: FloatArray, mi: IntArray, g: FloatArray) -> None:
    """Guards of the backlash devices to g[H_NF:], positive while the contact state holds
    (in moment units): free, how far M_Y is inside the gap (see below); in contact, the
    distance from the edges of its piece (u >= 0, and v against u)."""
    n, o = mi[H_N], mi[H_NF]
    oblq, oblm, ogap, odamp = mi[I_BLQ], mi[I_BLM], mi[F_GAP], mi[F_DAMP]
    oelp, oeli, oelc = mi[I_ELP], mi[I_ELI], mi[F_ELC]
    for k in range(mi[H_NBL]):
        q = mi[oblq + k]
        m_y, gap = y[n + q], mf[ogap + q]
        st = mi[oblm + k]
        if st == FREE:
            # (gap - M_Y)(gap + M_Y) / 2 gap: the distance from the nearer edge there, and
            # smooth across M_Y = 0 (min(gap - M_Y, gap + M_Y) has a kink there: the quartic
            # through a step's samples missed M_Y passing an edge and coming back)
            if gap > 0.0:
                g[o + k] = (gap - m_y) * (gap + m_y) / (2.0 * gap)
            else:
                g[o + k] = min(gap - m_y, gap + m_y)
            continue
        r = 0.0
        for p in range(mi[oelp + q], mi[oelp + q + 1]):
            r += mf[oelc + p] * y[mi[oeli + p]]
        side = 1.0 if st > 0 else -1.0
        u = side * m_y - gap
        v = side * mf[odamp + q] * r
        piece = st if st > 0 else -st
        if piece == LIMITED:
            g[o + k] = v - u
        elif piece == PLAIN:
            g[o + k] = min(u - v, u + v)
        else:
            g[o + k] = min(-(u + v), u)


def elastic_energy(m_y: Any, stiffness: Any, half_gap: Any) -> float:
    """Energy stored in the springs: M^2 / 2c, with M = |M_Y| - c b / 2 beyond a gap."""
    m = np.asarray(m_y, dtype=float)
    gap = np.asarray(half_gap, dtype=float)
    spring = np.where(gap < 0.0, m, np.maximum(np.abs(m) - np.maximum(gap, 0.0), 0.0))
    return float(np.sum(spring**2 / (2.0 * np.asarray(stiffness, dtype=float))))
