"""Friction devices of variable structure: clutch (two links), brake (one link, to the
ground), one-way clutch. Each adds only its law; the lock/slip machine that uses the
guards below lives once, in :mod:`vsdyn.switching`.

* Slipping (λ = 1): M_F = capacity * max(0, engagement(t)) * s on the first link, s the
  sign of the slip speed (20). A one-way clutch slips with no moment.
* Locked (λ = 0): a rigid constraint whose moment comes from (17). A locked set may be
  statically indeterminate (two brakes joined by a shaft, a one-way clutch beside a
  friction clutch): its moments are split by least squares weighted by the static
  capacities, min sum M_k^2 / C_k, which respects every capacity whenever a single
  redundancy allows it (for parallel devices it is the split in proportion to capacity).
* Guards, positive while the state holds: s * slip (22) when slipping; static capacity
  - |M| (21) when locked; -M for a locked one-way clutch (it may only push).
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

from numba import njit

from vsdyn.devices.loads import signal
from vsdyn.layout import (
    F_CAP,
    F_FRC,
    F_SF,
    H_NF,
    I_FRI,
    I_FRP,
    I_FRS,
    I_OWC,
    S_C,
    S_DEP,
    S_INV,
    S_INVF,
    S_K,
    S_LAM,
    S_ND,
    S_NI,
    S_POS,
    S_S,
    W_KIN,
    W_M,
    W_MB,
    W_MD,
    W_MF,
    W_ML,
    W_MS,
    W_SPL,
    FloatArray,
    IntArray,
)
from vsdyn.params import DeviceBase, Num, Signal, param

# a locked moment may exceed the static capacity by this fraction before it slips
CAPACITY_TOL = 1e-12
# weight of a one-way clutch in the split of a statically indeterminate set, relative to
# the friction devices' capacities: it carries what it can, the clutches the rest
OWC_WEIGHT = 1e6


class _Friction(DeviceBase):
    capacity: Num = param("Kinetic friction moment at engagement 1", "N·m", ge=0.0)
    engagement: Signal = param("Engagement 0..1 over time (values below 0 mean 0)", default=1.0)
    static_factor: Num = param("Static / kinetic capacity", ge=1.0, default=1.0)
    friction_area: Num | None = param(
        "Friction area; enables specific friction power and work", "m²", gt=0.0, default=None
    )
    GROUP: ClassVar[str] = "friction"


class Clutch(_Friction):
    kind: Literal["clutch"]
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]


class Brake(_Friction):
    kind: Literal["brake"]
    LINKS: ClassVar[tuple[str, ...]] = ("a",)

    def coefficients(self) -> list[float]:
        return [1.0]


class OneWayClutch(DeviceBase):
    """Free while omega_a > omega_b; locks when omega_a reaches omega_b, carries M <= 0."""

    kind: Literal["one_way_clutch"]
    GROUP: ClassVar[str] = "friction"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]


# --- kernel laws -----------------------------------------------------------------------


@njit(cache=True, inline="always")
def capacities(t: float, mf: FloatArray, mi: IntArray, w: FloatArray, si: IntArray) -> None:
    """Kinetic capacities at t to w[W_KIN:], static ones to w[W_MS:] (inf: one-way)."""
    okin, oms = si[W_KIN], si[W_MS]
    ocap, ofrs, oowc, osf = mi[F_CAP], mi[I_FRS], mi[I_OWC], mi[F_SF]
    for i in range(mi[H_NF]):
        if mi[oowc + i] == 1:
            w[okin + i] = 0.0
            w[oms + i] = math.inf
        else:
            e = signal(mi[ofrs + i], t, mf, mi)
            w[okin + i] = mf[ocap + i] * (e if e > 0.0 else 0.0)
            w[oms + i] = w[okin + i] * mf[osf + i]


@njit(cache=True, inline="always")
def slip(i: int, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """Slip speed of friction device i: sum_j A_ji omega_j."""
    s = 0.0
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
        s += mf[ofrc + p] * y[mi[ofri + p]]
    return s


@njit(cache=True, inline="always")
def add_slipping(
    mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray, oF: int
) -> None:
    """Friction moments of slipping devices (20) to w[W_MF:] and into M_(j) at w[oF:]."""
    olam, os_, okin, oMf = si[S_LAM], si[S_S], si[W_KIN], si[W_MF]
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    for i in range(mi[H_NF]):
        if si[olam + i] == 1:
            m = w[okin + i] * sf[os_ + i]
            w[oMf + i] = m
            if m != 0.0:
                for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
                    w[oF + mi[ofri + p]] -= mf[ofrc + p] * m
        else:
            w[oMf + i] = 0.0


@njit(cache=True, inline="always")
def _weight(i: int, mi: IntArray, w: FloatArray, oms: int, big: float) -> float:
    return big if mi[mi[I_OWC] + i] == 1 else w[oms + i]


@njit(cache=True)
def split(mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray) -> None:
    """Moments of every basis column to w[W_MB:], of every friction device to w[W_ML:].

    The internal moments mu of (17) at w[W_M:] are those of an independent basis of the
    locked constraints. A dependent locked device d has G_d = G_B C_d, so any split with
    M_B + C M_D = mu gives the same motion; the one with least sum M^2 / C_static is
    M_f = C_f lam, M_D = C_D C^T lam with (diag C_f + C C_D C^T) lam = mu_f."""
    k, nd, ni = si[S_K], si[S_ND], si[S_NI]
    oM, oMB, oMD, oML, oMf, oms = si[W_M], si[W_MB], si[W_MD], si[W_ML], si[W_MF], si[W_MS]
    for c in range(k):
        w[oMB + c] = w[oM + c]
    if nd > 0:
        odep, oinv, oinvf, oC, osp = si[S_DEP], si[S_INV], si[S_INVF], si[S_C], si[W_SPL]
        # weights: static capacities, floored so that the system stays regular
        top = 0.0
        for r in range(ni):
            f = si[oinvf + r]
            if f >= 0 and mi[mi[I_OWC] + f] == 0:
                top = max(top, w[oms + f])
        for d in range(nd):
            f = si[odep + d]
            if mi[mi[I_OWC] + f] == 0:
                top = max(top, w[oms + f])
        big = OWC_WEIGHT * (1.0 + top)
        floor = 1e-12 * top if top > 0.0 else 1.0
        oQ = osp
        ob = osp + ni * ni
        for a in range(ni):
            fa = si[oinvf + a]
            for b in range(ni):
                fb = si[oinvf + b]
                q = 0.0
                if fa >= 0 and fb >= 0:
                    for d in range(nd):
                        cd = max(_weight(si[odep + d], mi, w, oms, big), floor)
                        q += sf[oC + a * nd + d] * cd * sf[oC + b * nd + d]
                    if a == b:
                        q += max(_weight(fa, mi, w, oms, big), floor)
                elif a == b:
                    q = 1.0  # a rigid row: not a variable of the split
                w[oQ + a * ni + b] = q
            w[ob + a] = w[oM + si[oinv + a]] if fa >= 0 else 0.0
        _spd_solve(w, oQ, ob, ni)  # lam to w[ob:]
        for d in range(nd):
            cd = max(_weight(si[odep + d], mi, w, oms, big), floor)
            acc = 0.0
            for a in range(ni):
                if si[oinvf + a] >= 0:
                    acc += sf[oC + a * nd + d] * w[ob + a]
            w[oMD + d] = cd * acc
        for a in range(ni):
            c = si[oinv + a]
            fa = si[oinvf + a]
            if fa >= 0:
                w[oMB + c] = max(_weight(fa, mi, w, oms, big), floor) * w[ob + a]
            else:
                acc = 0.0
                for d in range(nd):
                    acc += sf[oC + a * nd + d] * w[oMD + d]
                w[oMB + c] = w[oM + c] - acc
    opos, olam = si[S_POS], si[S_LAM]
    for i in range(mi[H_NF]):
        if si[olam + i] == 1:
            w[oML + i] = w[oMf + i]
        else:
            p = si[opos + i]
            w[oML + i] = w[oMB + p] if p >= 0 else w[oMD + (-2 - p)]


@njit(cache=True, inline="always")
def _spd_solve(w: FloatArray, oQ: int, ob: int, n: int) -> None:
    """Solve Q x = b in place (Cholesky; Q symmetric positive definite, small)."""
    for j in range(n):
        s = w[oQ + j * n + j]
        for p in range(j):
            s -= w[oQ + j * n + p] ** 2
        s = math.sqrt(s) if s > 0.0 else 1e-300
        w[oQ + j * n + j] = s
        for i in range(j + 1, n):
            v = w[oQ + i * n + j]
            for p in range(j):
                v -= w[oQ + i * n + p] * w[oQ + j * n + p]
            w[oQ + i * n + j] = v / s
    for i in range(n):
        v = w[ob + i]
        for p in range(i):
            v -= w[oQ + i * n + p] * w[ob + p]
        w[ob + i] = v / w[oQ + i * n + i]
    for i in range(n - 1, -1, -1):
        v = w[ob + i]
        for p in range(i + 1, n):
            v -= w[oQ + p * n + i] * w[ob + p]
        w[ob + i] = v / w[oQ + i * n + i]


@njit(cache=True, inline="always")
def any_locked(mi: IntArray, si: IntArray) -> bool:
    olam = si[S_LAM]
    for i in range(mi[H_NF]):
        if si[olam + i] == 0:
            return True
    return False


@njit(cache=True)
def guard_values(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
) -> bool:
    """Guards of (21)–(22) with the capacities and moments at (t, y) in the workspace.
    Returns whether the state must be resolved now: a slipping, engaged device with no
    slip (its direction is undefined), or a locked one already past its limit."""
    nf = mi[H_NF]
    olam, os_, oms, oML = si[S_LAM], si[S_S], si[W_MS], si[W_ML]
    if any_locked(mi, si):
        split(mf, mi, sf, si, w)
    resolve = False
    for i in range(nf):
        if si[olam + i] == 1:
            if w[oms + i] > 0.0:
                g[i] = sf[os_ + i] * slip(i, y, mf, mi)
                if g[i] <= 0.0:
                    resolve = True
            else:
                g[i] = 1.0  # open: no moment either way, its slip may cross zero freely
        else:
            m = w[oML + i]
            if mi[mi[I_OWC] + i] == 1:
                g[i] = -m
            else:
                cap = w[oms + i]
                v = abs(m) - cap * (1.0 + CAPACITY_TOL)
                if cap <= 0.0 and v < 1.0:
                    v = 1.0
                g[i] = -v
            if g[i] < 0.0:
                resolve = True
    return resolve
