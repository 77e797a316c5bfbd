"""The equations of one structural state, compiled: moments M_(j), internal moments (17),
motion (19), elastic moments (18), the guards of (21)–(22) and the output row.

This is the only implementation of the physics. Each device family adds its own law
(:mod:`vsdyn.devices`); the functions here sum them and solve (17) with the band
Cholesky factor of the structure. State vector y = [ω (masses) | M_Y (elastic devices) |
T (temperatures of thermal friction devices) | W_F (friction work per friction device) |
W_ext, W_diss, W_conv].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vsdyn.devices import converter, eddy, elastic, friction, loads, lossy
from vsdyn.layout import (
    F_AREA,
    F_J,
    F_STIFF,
    H_E,
    H_N,
    H_NBL,
    H_NCOLS,
    H_NCV,
    H_NEB,
    H_NERR,
    H_NF,
    H_NG,
    H_NLG,
    H_NRL,
    H_NT,
    H_NTC,
    H_NTR,
    I_KNS,
    I_LGC,
    I_LGF,
    I_MUL,
    I_RLF,
    I_TCL,
    I_TCO,
    I_TCP,
    I_TCT,
    S_ACT,
    S_BW,
    S_CB,
    S_DNS,
    S_GC,
    S_GI,
    S_GP,
    S_K,
    S_LAM,
    S_RD,
    W_B,
    W_F,
    W_LEN,
    W_M,
    W_MB,
    W_MF,
    W_ML,
    W_MS,
    W_REL,
    FloatArray,
    IntArray,
)


@njit(cache=True, error_model="numpy", inline="always")
def _band_solve(sf: FloatArray, ocb: int, k: int, bw: int, w: FloatArray, ob: int, ox: int) -> None:
    """Solve L L^T x = b, L the lower band Cholesky factor in scipy's layout L[i, j] =
    cb[i - j, j], cb row-major at sf[ocb:]; b at w[ob:ob+k], x to w[ox:ox+k]."""
    for i in range(k):
        acc = w[ob + i]
        for j in range(max(0, i - bw), i):
            acc -= sf[ocb + (i - j) * k + j] * w[ox + j]
        w[ox + i] = acc / sf[ocb + i]
    for i in range(k - 1, -1, -1):
        acc = w[ox + i]
        for j in range(i + 1, min(k, i + bw + 1)):
            acc -= sf[ocb + (j - i) * k + i] * w[ox + j]
        w[ox + i] = acc / sf[ocb + i]


@njit(cache=True, error_model="numpy")
def moments(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
) -> tuple[float, float, float]:
    """M_(j) (every moment but the rigid ones, slipping friction included) to w[W_F:], the
    capacities, and the internal moments of (17), a mu = G^T J^-1 M_(j), to w[W_M:].
    Returns the powers of external moments, of damping, and lost in converters."""
    n = mi[H_N]
    oF = si[W_F]
    for j in range(n):
        w[oF + j] = 0.0
    p_ext = loads.add_moments(t, y, mf, mi, w, oF)
    p_diss = elastic.add_moments(y, mf, mi, w, oF, si[W_REL])
    p_conv = converter.add_moments(y, mf, mi, w, oF)
    if mi[H_NEB]:
        p_diss += eddy.add_moments(t, y, mf, mi, w, oF)
    if mi[H_NRL]:
        p_ext += friction.add_roads(y, mf, mi, w, oF)
    if mi[H_NF]:
        friction.capacities(t, y, mf, mi, w, si)
        friction.add_slipping(y, mf, mi, sf, si, w, oF)
    nlg = mi[H_NLG]
    skew = lossy.before_solve(y, mf, mi, sf, si, w, oF) if nlg else False
    k = si[S_K]
    if si[S_DNS]:  # a small set: mu = R M_(j), R = a^-1 G^T J^-1
        oR, oM = si[S_RD], si[W_M]
        for c in range(k):
            acc = 0.0
            r0 = oR + c * n
            for j in range(n):
                acc += sf[r0 + j] * w[oF + j]
            w[oM + c] = acc
    else:
        oJ, ob = mi[F_J], si[W_B]
        ogp, ogi, ogc = si[S_GP], si[S_GI], si[S_GC]
        for c in range(k):
            acc = 0.0
            for p in range(si[ogp + c], si[ogp + c + 1]):
                j = si[ogi + p]
                acc += sf[ogc + p] * w[oF + j] / mf[oJ + j]
            w[ob + c] = acc
        if k:
            _band_solve(sf, si[S_CB], k, si[S_BW], w, ob, si[W_M])
    if nlg:  # rolling lossy gears: (17) is non-symmetric, corrected on the factor
        if skew:
            lossy.correct(mi, sf, si, w)
        lossy.after_solve(mi, si, w, oF, si[W_MF])
    return p_ext, p_diss, p_conv


@njit(cache=True, error_model="numpy")
def rhs(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    dy: FloatArray,
) -> None:
    """dy/dt: motion (19), elastic moments (18), friction work, energy accumulators."""
    n, e, nf = mi[H_N], mi[H_E], mi[H_NF]
    p_ext, p_diss, p_conv = moments(t, y, mf, mi, sf, si, w)
    oF, oM, oMf, orel = si[W_F], si[W_M], si[W_MF], si[W_REL]
    ogp, ogi, ogc = si[S_GP], si[S_GI], si[S_GC]
    for c in range(si[S_K]):
        mc = w[oM + c]
        for p in range(si[ogp + c], si[ogp + c + 1]):
            w[oF + si[ogi + p]] -= sf[ogc + p] * mc
    oJ = mi[F_J]
    for j in range(n):
        dy[j] = w[oF + j] / mf[oJ + j]  # (19)
    ostiff = mi[F_STIFF]
    for q in range(e):
        dy[n + q] = mf[ostiff + q] * w[orel + q]  # (18)
    ow = mi[H_NERR]  # the friction works follow the temperatures
    for i in range(nf):
        dy[ow + i] = w[oMf + i] * friction.slip(i, y, mf, mi)
    if mi[H_NT]:
        friction.add_heat(y, mf, mi, w, oMf, dy)
    if mi[H_NEB]:
        eddy.add_heat(t, y, mf, mi, dy)
    dy[-3] = p_ext
    dy[-2] = p_diss
    dy[-1] = p_conv


@njit(cache=True, error_model="numpy")
def guards(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
) -> bool:
    """The guards of (21)–(22) at (t, y) to g; returns whether the state must be resolved."""
    if mi[H_NF]:
        if mi[H_NLG] or friction.any_locked(mi, si):
            moments(t, y, mf, mi, sf, si, w)
        else:
            friction.capacities(t, y, mf, mi, w, si)
    return guards_after_rhs(y, mf, mi, sf, si, w, g)


@njit(cache=True, error_model="numpy")
def guards_after_rhs(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
) -> bool:
    """:func:`guards` with the moments and capacities at (t, y) already in w (by
    :func:`rhs` at the same t and y, which leaves them there)."""
    if mi[H_NBL]:
        elastic.guard_values(y, mf, mi, g)
    if mi[H_NTR]:
        friction.trigger_guards(y, mf, mi, g)
    if mi[H_NF] == 0:
        return False
    resolve = friction.guard_values(y, mf, mi, sf, si, w, g)
    if mi[H_NLG]:
        lossy.side_guards(y, mf, mi, si, sf, w, g)
    return resolve


@njit(cache=True, error_model="numpy", inline="always")
def n_knots(mi: IntArray) -> int:
    """Tables over a state, each with a guard of its piece: one per speed curve, converter
    and friction device; none when no table has a kink (no curve, no converter, no mu table
    of more than one point). Then the kinks of each lossy gear's limits while it is stuck
    (lossy.KINKS each). 0: the stepper looks at none."""
    return _table_knots(mi) + lossy.KINKS * int(mi[H_NLG])


@njit(cache=True, error_model="numpy", inline="always")
def _table_knots(mi: IntArray) -> int:
    omul = mi[I_MUL]
    kinked = mi[H_NCV] + mi[H_NTC] > 0
    for i in range(mi[H_NF]):
        kinked = kinked or mi[omul + i] > 1
    return int(mi[H_NCV] + mi[H_NTC] + mi[H_NF]) if kinked else 0


@njit(cache=True, error_model="numpy")
def hold_pieces(y: FloatArray, mf: FloatArray, mi: IntArray, si: IntArray, on: bool) -> None:
    """Hold every table over a state (speed curves, converters, slipping devices' mu) on
    the piece its argument is on at y (``on``: the stepper, for the steps that follow), or
    release them (looked up again: Python's evaluations between runs of the stepper). The
    lossy gears' kinks are taken again where next evaluated."""
    loads.hold_pieces(y, mf, mi, on)
    converter.hold_pieces(y, mf, mi, on)
    if mi[H_NF]:
        friction.hold_pieces(y, mf, mi, si, on)
    if mi[H_NLG]:
        lossy.hold_kinks(mi)


@njit(cache=True, error_model="numpy")
def knot_guards(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
    o: int,
) -> None:
    """The guards of the held pieces to g[o:], positive while each table's argument is
    inside its piece: a knot is a kink of the law, and the stepper cuts its step there
    instead of stepping across it (the law is held on the piece up to the crossing). Then
    the stuck lossy gears' kinks, from the moments in w (guards() at y computed them)."""
    n = _table_knots(mi)
    if n:
        loads.knot_guards(y, mf, mi, g, o)
        converter.knot_guards(y, mf, mi, g, o + mi[H_NCV])
        if mi[H_NF]:
            friction.knot_guards(y, mf, mi, si, g, o + mi[H_NCV] + mi[H_NTC])
    if mi[H_NLG]:
        lossy.knot_guards(mf, mi, sf, si, w, g, o + n)


@njit(cache=True, error_model="numpy")
def device_moments(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    out: FloatArray,
) -> None:
    """The moment on the first link of every SRM column to out: friction (20) or locked
    (17, split if statically indeterminate), rigid (17), elastic (M_Y; a backlash's moment)."""
    e, nf, ncols = mi[H_E], mi[H_NF], mi[H_NCOLS]
    moments(t, y, mf, mi, sf, si, w)
    friction.split(mf, mi, sf, si, w)
    for c in range(ncols):
        out[c] = 0.0
    oMB, oact = si[W_MB], si[S_ACT]
    for c in range(si[S_K]):
        out[si[oact + c]] = w[oMB + c]
    oML = si[W_ML]
    for i in range(nf):
        out[i] = w[oML + i]
    olgc, olgf = mi[I_LGC], mi[I_LGF]
    for q in range(mi[H_NLG]):  # a lossy gear's moment on link a: tau_a = mu + L
        out[mi[olgc + q]] += w[oML + mi[olgf + q]]
    for q in range(e):
        out[ncols - e + q] = elastic.moment(q, y, mf, mi)


@njit(cache=True, error_model="numpy")
def row(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    out: FloatArray,
    r: int,
) -> None:
    """Output row r at (t, y), in the order of :func:`vsdyn.model.series_names`."""
    n, e, nf, ntc, ncols = mi[H_N], mi[H_E], mi[H_NF], mi[H_NTC], mi[H_NCOLS]
    for j in range(n):
        out[r, j] = y[j]
    device_moments(t, y, mf, mi, sf, si, w, out[r, n : n + ncols])
    base = n + ncols
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    oks = mi[I_KNS] + mi[H_NCV]
    for q in range(ntc):
        wp, wt = y[mi[otcp + q]], y[mi[otct + q]]
        mp, mt = converter.moments(wp, wt, mf, mi[otco + q], mi[otcl + q], mi[oks + q])
        out[r, base + q] = mp
        out[r, base + ntc + q] = mt
    base += 2 * ntc
    olam, oarea = si[S_LAM], mi[F_AREA]
    for i in range(nf):
        lam = si[olam + i]
        out[r, base + i] = float(lam)
        pw = out[r, n + i] * friction.slip(i, y, mf, mi) if lam == 1 else 0.0
        wk = y[mi[H_NERR] + i]
        area = mf[oarea + i]
        if math.isfinite(area):
            pw /= area
            wk /= area
        out[r, base + nf + i] = pw
        out[r, base + 2 * nf + i] = wk
    base += 3 * nf
    nth = mi[H_NERR] - n - e  # temperatures: friction devices', then eddy current brakes'
    for q in range(nth):
        out[r, base + q] = y[n + e + q]
    base += nth
    orlf = mi[I_RLF]
    for q in range(mi[H_NRL]):
        out[r, base + q] = friction.road_total(q, y, mf, mi, out[r, n + mi[orlf + q]])
    base += mi[H_NRL]
    for q in range(mi[H_NEB]):
        out[r, base + q] = eddy.braking(q, t, y, mf, mi)


# --- entry points for Python (the switching logic and tests) -----------------------------


@njit(cache=True, error_model="numpy")
def eval_moments(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> FloatArray:
    out = np.zeros(mi[H_NCOLS])
    device_moments(t, y, mf, mi, sf, si, np.empty(si[W_LEN]), out)
    return out


@njit(cache=True, error_model="numpy")
def eval_guards(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> tuple[FloatArray, bool]:
    g = np.zeros(mi[H_NG])
    resolve = guards(t, y, mf, mi, sf, si, np.empty(si[W_LEN]), g)
    return g, resolve


@njit(cache=True, error_model="numpy")
def eval_rhs(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> FloatArray:
    dy = np.empty(y.size)
    rhs(t, y, mf, mi, sf, si, np.empty(si[W_LEN]), dy)
    return dy


@njit(cache=True, error_model="numpy")
def eval_capacities(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, si: IntArray
) -> FloatArray:
    """Static capacities at (t, y) (inf for one-way clutches)."""
    w = np.empty(si[W_LEN])
    friction.capacities(t, y, mf, mi, w, si)
    o = si[W_MS]
    return w[o : o + mi[H_NF]].copy()
