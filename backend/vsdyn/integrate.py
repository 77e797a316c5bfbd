"""The stepper: Dormand–Prince 8(5,3) with its 7th-order dense output, step control, guard
crossings located on the dense output, and output rows on the grid — compiled.

The method is data: its tableau, error weights and dense-output matrix are those of
:class:`scipy.integrate.DOP853`. The error norm is over the masses' speeds, the elastic
moments and the temperatures; the energy and friction-work accumulators have a norm of
their own, and a step must pass both (in one norm the accumulators loosened it by ~√2).
Guards (21)–(22) are looked at on every step end and at GUARD_SAMPLES points inside it,
so a locked device under a varying load breaks away even while the state stands still; a
guard that dips between the samples is looked for on the quartic through them, and one whose
samples have a least near zero (a graze) has that least sought on the dense output.
A table over a state (an engine's curve, a converter's, a friction law's mu) is held on the
piece its argument is on, and the piece's guard is looked at like the others: where the
argument crosses a knot (a kink of the law) the step is cut at the located crossing and the
next one starts on the new piece, so no step integrates across a kink.
Near a steady state the error test cannot see an unstable step (the state hardly moves),
so the caller bounds the step by the stability boundary, STIFF_CAP / rho with rho the
spectral radius of the structure's Jacobian (:func:`spectral_radius`). An estimate of
h |lambda| from the last two stages (Hairer's) is no substitute: in a gearbox's elastic
speed-moment pairs the Jacobian is far from normal, the estimate ran to 10 times rho and
rejected good steps, and it sees the stiff mode only once the step is already too long.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from vsdyn.devices import friction
from vsdyn.equations import (
    guards,
    guards_after_rhs,
    hold_pieces,
    knot_guards,
    n_knots,
    rhs,
    row,
)
from vsdyn.layout import (
    AT_STOP,
    BATCH,
    CANCELLED,
    CROSSING,
    F_J,
    F_STIFF,
    H_E,
    H_N,
    H_NERR,
    H_NF,
    H_NG,
    H_NLG,
    RESOLVE,
    S_LAM,
    UNDERFLOW,
    W_LEN,
    FloatArray,
    IntArray,
)

N_STAGES = _dop.N_STAGES  # 12
N_EXTENDED = _dop.N_STAGES_EXTENDED  # 16: three more stages for the dense output
RK_A = np.ascontiguousarray(_dop.A, dtype=np.float64)
RK_B = np.ascontiguousarray(_dop.B, dtype=np.float64)
RK_C = np.ascontiguousarray(_dop.C, dtype=np.float64)
RK_E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
RK_E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
RK_D = np.ascontiguousarray(_dop.D, dtype=np.float64)
N_DENSE = _dop.INTERPOLATOR_POWER  # 7
ERROR_EXPONENT = -1.0 / 8.0  # 1 / (error estimator order + 1)
SAFETY = 0.9  # step-size safety factor
MIN_FACTOR = 0.2  # largest step decrease per try
MAX_FACTOR = 10.0  # largest step increase per step
GUARD_SAMPLES = 3  # guards looked at inside each step (at 1/4, 1/2, 3/4): 5 samples
H_FLOOR = 64.0 * 2.220446049250313e-16  # smallest step, relative to |t| (or 1 s)
STIFF_CAP = 4.0  # largest h |lambda| (the stability boundary is near 6 in every direction)
DENSE_JACOBIAN = 64  # up to this many speeds and elastic moments rho is from eigenvalues
POWER_STEPS = 40  # ... above, from this many steps of a power iteration
EVENT_XTOL = 1e-12  # event times to this fraction of the step (and a few ulps of t)
MAX_SHRINKS = 8  # steps cut by 8 to see a slip that leaves zero and comes back (per call)


def _dip_weights(nodes: int, per: int) -> FloatArray:
    """Lagrange weights of the polynomial through ``nodes`` equally spaced samples on
    [0, 1], at ``per - 1`` points inside each interval between them (row k: point k)."""
    xs = np.linspace(0.0, 1.0, nodes)
    pts = [(p + j / per) / (nodes - 1) for p in range(nodes - 1) for j in range(1, per)]
    out = np.ones((len(pts), nodes))
    for k, x in enumerate(pts):
        for m in range(nodes):
            for q in range(nodes):
                if q != m:
                    out[k, m] *= (x - xs[q]) / (xs[m] - xs[q])
    return np.ascontiguousarray(out)


# a guard that falls below zero and comes back between two samples is looked for on the
# quartic through its five samples (at 8 points per interval); a quartic through values
# >= v_min stays above v_min - 1.3 (v_max - v_min) (its Lebesgue constant is 2.2), so
# only guards whose smallest sample is below 1.3 times their spread are looked at
DIP_PER = 8
DIP_W = _dip_weights(GUARD_SAMPLES + 2, DIP_PER)
DIP_SPREAD = 1.3


@njit(cache=True, error_model="numpy")
def initial_step(
    t: float,
    y: FloatArray,
    f: FloatArray,
    rtol: float,
    atol: float,
    max_step: float,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
) -> float:
    """Hairer, Nørsett & Wanner's starting step, for order 8."""
    ne = mi[H_NERR]
    d0 = 0.0
    d1 = 0.0
    for q in range(ne):
        sc = atol + abs(y[q]) * rtol
        d0 += (y[q] / sc) ** 2
        d1 += (f[q] / sc) ** 2
    d0 = math.sqrt(d0 / max(ne, 1))
    d1 = math.sqrt(d1 / max(ne, 1))
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = max(min(h0, max_step), H_FLOOR * max(1.0, abs(t)))
    y1 = y + h0 * f
    f1 = np.empty(y.size)
    rhs(t + h0, y1, mf, mi, sf, si, np.empty(si[W_LEN]), f1)
    d2 = 0.0
    for q in range(ne):
        sc = atol + abs(y[q]) * rtol
        d2 += ((f1[q] - f[q]) / sc) ** 2
    d2 = math.sqrt(d2 / max(ne, 1)) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, max_step)


@njit(cache=True, error_model="numpy")
def spectral_radius(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> float:
    """rho of d f / d y over the speeds and elastic moments (forward differences). Up to
    DENSE_JACOBIAN of them ||J^64||^(1/64) by repeated squaring (>= rho, and within a few
    per cent of it); above, the growth of a power iteration on J v, times 1.25."""
    nen = mi[H_N] + mi[H_E]
    w = np.empty(si[W_LEN])
    f0 = np.empty(y.size)
    f1 = np.empty(y.size)
    rhs(t, y, mf, mi, sf, si, w, f0)
    yp = y.copy()
    if nen <= DENSE_JACOBIAN:
        b = np.empty((nen, nen))
        for q in range(nen):
            eps = 1e-7 * max(1.0, abs(y[q]))
            yp[q] = y[q] + eps
            rhs(t, yp, mf, mi, sf, si, w, f1)
            yp[q] = y[q]
            for r in range(nen):
                b[r, q] = (f1[r] - f0[r]) / eps
        log_c = 0.0  # J^(2^m) = b * exp(log_c)
        for _ in range(6):
            norm = math.sqrt(np.sum(b * b))
            if norm == 0.0 or not math.isfinite(norm):
                return 0.0 if norm == 0.0 else math.inf
            b /= norm
            log_c = 2.0 * (log_c + math.log(norm))
            b = b @ b
        norm = math.sqrt(np.sum(b * b))
        return math.exp((math.log(norm) + log_c) / 64.0) if norm > 0.0 else 0.0
    v = np.empty(nen)
    for q in range(nen):
        v[q] = 1.0 + 0.5 * math.sin(1.7 * q + 0.3)  # fixed, touches every mode
    scale = 0.0
    for q in range(nen):
        scale = max(scale, abs(y[q]))
    log_g = 0.0
    for k in range(POWER_STEPS):
        norm = math.sqrt(np.sum(v * v))
        eps = 1e-7 * max(1.0, scale) / norm
        for q in range(nen):
            yp[q] = y[q] + eps * v[q]
        rhs(t, yp, mf, mi, sf, si, w, f1)
        for q in range(nen):
            v[q] = (f1[q] - f0[q]) / eps / norm
        growth = math.sqrt(np.sum(v * v))
        if growth == 0.0:
            return 0.0
        if k >= POWER_STEPS // 2:  # the late growth factors' geometric mean
            log_g += math.log(growth)
    return 1.25 * math.exp(log_g / (POWER_STEPS - POWER_STEPS // 2))


def stability_cap(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> float:
    """The longest step inside the stability region for the structure at (t, y):
    STIFF_CAP / rho (inf where rho is 0)."""
    rho = float(spectral_radius(t, y, mf, mi, sf, si))
    return STIFF_CAP / rho if rho > 0.0 and math.isfinite(rho) else math.inf


@njit(cache=True, error_model="numpy", inline="always")
def _stiffness(
    y12: FloatArray, ynew: FloatArray, K: FloatArray, mf: FloatArray, mi: IntArray
) -> float:
    """||f(y_new) - f(y_12)|| / ||y_new - y_12|| over the speeds and elastic moments, in the
    energy norm; 0 where the two states differ by rounding only."""
    n, ne = mi[H_N], mi[H_E]
    oJ, oc = mi[F_J], mi[F_STIFF]
    num = 0.0
    den = 0.0
    size = 0.0
    for q in range(n + ne):
        if q < n:
            w2 = mf[oJ + q]
        else:
            c = mf[oc + q - n]
            w2 = 1.0 / c if c > 0.0 else 0.0
        d = ynew[q] - y12[q]
        num += w2 * (K[N_STAGES, q] - K[N_STAGES - 1, q]) ** 2
        den += w2 * d * d
        size += w2 * ynew[q] * ynew[q]
    if not den > 1e-24 * size or not math.isfinite(num):
        return 0.0
    return math.sqrt(num / den)


@njit(cache=True, error_model="numpy", inline="always")
def _factor(err: float) -> float:
    if err == 0.0:
        return MAX_FACTOR
    return float(min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)))


@njit(cache=True, error_model="numpy", inline="always")
def _error(
    h: float,
    y: FloatArray,
    ynew: FloatArray,
    K: FloatArray,
    lo: int,
    hi: int,
    rtol: float,
    atol: float,
    scale: float,
) -> tuple[float, int]:
    """The 8(5,3) error estimate over y[lo:hi] (scipy's DOP853 norm), each relative to its
    own size (scale < 0) or to ``scale``, and the state whose 5th-order estimate is the
    worst."""
    e5 = 0.0
    e3 = 0.0
    worst = 0.0
    iw = lo
    for q in range(lo, hi):
        if scale < 0.0:
            sc = atol + rtol * max(abs(y[q]), abs(ynew[q]))
        else:  # relative to the energy in play (atol is no measure of an energy)
            sc = rtol * scale + 1e-3 * atol
        a5 = 0.0
        a3 = 0.0
        for r in range(N_STAGES + 1):
            a5 += RK_E5[r] * K[r, q]
            a3 += RK_E3[r] * K[r, q]
        a5 /= sc
        a3 /= sc
        e5 += a5 * a5
        e3 += a3 * a3
        if a5 * a5 > worst:
            worst = a5 * a5
            iw = q
    if e5 == 0.0 and e3 == 0.0:
        return 0.0, iw
    return h * e5 / math.sqrt((e5 + 0.01 * e3) * max(hi - lo, 1)), iw


@njit(cache=True, error_model="numpy", inline="always")
def _stage(
    s: int,
    t: float,
    h: float,
    y: FloatArray,
    K: FloatArray,
    ytmp: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    t_cap: float,
) -> None:
    """Stage s: its state y + h sum_r a_sr K_r to ytmp, its slope to K[s]; its time is
    held below t_cap (a step that ends on a breakpoint sees the signals' left limit)."""
    size = y.size
    for q in range(size):
        ytmp[q] = 0.0
    for r in range(s):
        a = RK_A[s, r]
        if a != 0.0:
            for q in range(size):
                ytmp[q] += a * K[r, q]
    for q in range(size):
        ytmp[q] = y[q] + h * ytmp[q]
    rhs(min(t + RK_C[s] * h, t_cap), ytmp, mf, mi, sf, si, w, K[s])


@njit(cache=True, error_model="numpy")
def _dense_coefficients(
    t: float,
    h: float,
    y_old: FloatArray,
    y: FloatArray,
    K: FloatArray,
    Fd: FloatArray,
    ytmp: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    t_cap: float,
) -> None:
    """The three extra stages and the 7 coefficient rows of the dense output (scipy's
    DOP853 layout) to Fd."""
    size = y.size
    for s in range(N_STAGES + 1, N_EXTENDED):
        _stage(s, t, h, y_old, K, ytmp, mf, mi, sf, si, w, t_cap)
    for q in range(size):
        dy = y[q] - y_old[q]
        Fd[0, q] = dy
        Fd[1, q] = h * K[0, q] - dy
        Fd[2, q] = 2.0 * dy - h * (K[N_STAGES, q] + K[0, q])
    for p in range(4):
        for q in range(size):
            acc = 0.0
            for r in range(N_EXTENDED):
                acc += RK_D[p, r] * K[r, q]
            Fd[3 + p, q] = h * acc


@njit(cache=True, error_model="numpy", inline="always")
def _dense(x: float, y_old: FloatArray, Fd: FloatArray, out: FloatArray) -> None:
    """The dense output at the fraction x of the step."""
    for q in range(out.size):
        v = 0.0
        for i in range(N_DENSE):
            v += Fd[N_DENSE - 1 - i, q]
            v *= x if i % 2 == 0 else 1.0 - x
        out[q] = v + y_old[q]


@njit(cache=True, error_model="numpy", inline="always")
def _crosses(a: float, b: float) -> bool:
    """A guard falls to zero, or leaves zero downwards (a state that starts at its limit,
    e.g. a one-way clutch locked with no moment when a moment comes)."""
    return (a > 0.0 and b <= 0.0) or (a >= 0.0 and b < 0.0)


@njit(cache=True, error_model="numpy")
def _locate(
    i: int,
    ta: float,
    tb: float,
    ga: float,
    gb: float,
    t0: float,
    h: float,
    y_old: FloatArray,
    Fd: FloatArray,
    yt: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
    xtol: float,
    nd: int,
) -> float:
    """Earliest time in [ta, tb] where guard i falls to <= 0, on the dense output:
    bracketing regula falsi (Illinois); returns the right end, where the guard is <= 0.
    Where three tries have not halved the bracket, a bisection (a guard may jump to below
    zero: a locked set whose last split within the limits is gone). Guards from nd on are
    the tables' pieces'."""
    a, b = ta, tb
    side = 0
    width = b - a
    for k in range(200):
        if b - a <= xtol:
            break
        c = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        c = min(max(c, a + 0.01 * (b - a)), b - 0.01 * (b - a))
        if k % 3 == 2:
            if b - a > 0.5 * width:
                c = 0.5 * (a + b)
            width = b - a
        _dense((c - t0) / h, y_old, Fd, yt)
        if i < nd or mi[H_NLG]:  # a lossy gear's kinks are in the moments guards() leaves
            guards(c, yt, mf, mi, sf, si, w, g)
        if i >= nd:
            knot_guards(yt, mf, mi, sf, si, w, g, nd)
        gc = g[i]
        if gc > 0.0:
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


@njit(cache=True, error_model="numpy")
def _dip(
    t: float,
    h: float,
    y_old: FloatArray,
    Fd: FloatArray,
    yt: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    gs: FloatArray,
    ts: FloatArray,
    ng: int,
    nd: int,
    first: int,
) -> int:
    """The interval p (up to ``first``, the first with a crossing, if any) of the samples
    in which a guard falls to <= 0 on the quartic through them, and also at that point on
    the dense output: the guards there replace sample p + 1 (a crossing in [ts[p], that
    time]); -1 if none."""
    ns = GUARD_SAMPLES + 2
    last = DIP_W.shape[0] if first < 0 else (first + 1) * (DIP_PER - 1)
    best = last
    upto = ns if first < 0 else first + 1  # the samples that start those intervals
    for i in range(ng):
        lo, hi, low = gs[0, i], gs[0, i], gs[0, i]
        for m in range(1, ns):
            lo = min(lo, gs[m, i])
            hi = max(hi, gs[m, i])
            if m < upto:
                low = min(low, gs[m, i])
        # above zero up to the first crossing (it may fall below after it), and near zero
        if low <= 0.0 or low > DIP_SPREAD * (hi - lo):
            continue
        for k in range(best):
            q = 0.0
            for m in range(ns):
                q += DIP_W[k, m] * gs[m, i]
            if q <= 0.0:
                best = k
                break
    if best == last:
        return -1
    p = best // (DIP_PER - 1)
    x = (p + (best % (DIP_PER - 1) + 1) / DIP_PER) / (ns - 1.0)
    tc = t + x * h
    _dense(x, y_old, Fd, yt)
    g = np.empty(ng)
    if nd:
        guards(tc, yt, mf, mi, sf, si, w, g)
    if ng > nd:
        knot_guards(yt, mf, mi, sf, si, w, g, nd)
    found = False
    for i in range(ng):
        found = found or _crosses(gs[p, i], g[i])
    if not found:
        return -1
    ts[p + 1] = tc
    for i in range(ng):
        gs[p + 1, i] = g[i]
    return p


@njit(cache=True, error_model="numpy", inline="always")
def _guard_at(
    i: int,
    x: float,
    t: float,
    h: float,
    y_old: FloatArray,
    Fd: FloatArray,
    yt: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
    nd: int,
) -> float:
    """Every guard at the fraction x of the step, on the dense output, to g; returns g[i]."""
    _dense(x, y_old, Fd, yt)
    if nd:
        guards(t + x * h, yt, mf, mi, sf, si, w, g)
    if g.size > nd:
        knot_guards(yt, mf, mi, sf, si, w, g, nd)
    return float(g[i])


@njit(cache=True, error_model="numpy")
def _graze(
    t: float,
    h: float,
    y_old: FloatArray,
    Fd: FloatArray,
    yt: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g0: FloatArray,
    gs: FloatArray,
    ts: FloatArray,
    ng: int,
    nd: int,
    first: int,
) -> int:
    """A guard that grazes zero between its samples: a sample at a local minimum (above
    zero; at either end of the step, the end's interval) where the parabola through it and
    its neighbours has its vertex, whose value is within twice their third and fourth
    differences of zero (a brake whose load peaks just over its capacity: 1e-5 over it, the
    dip lasts 0.2 % of the load's period, and neither the samples nor the quartic through
    them see it). The guard's least there is sought on the dense output (parabolic steps,
    golden ones where they fail); where it is <= 0, that point replaces the sample after it
    and the crossing is in the interval before it, which is returned; -1 if none. Not the
    tables' pieces' guards (a knot grazed is no event). ``g0``: the samples as taken (at
    uniform fractions of the step); only intervals before ``first`` (a crossing found
    already) are looked at."""
    ns = GUARD_SAMPLES + 2
    dx = 1.0 / (ns - 1.0)
    g = np.empty(ng)
    for i in range(nd):
        lo, hi = g0[0, i], g0[0, i]
        for m in range(1, ns):
            lo = min(lo, g0[m, i])
            hi = max(hi, g0[m, i])
        if lo <= 0.0 or not hi - lo > 1e3 * 2.220446049250313e-16 * hi:
            continue  # a crossing (the samples see it), constant, or rounding only
        d4 = g0[0, i] - 4.0 * g0[1, i] + 6.0 * g0[2, i] - 4.0 * g0[3, i] + g0[4, i]
        d3a = g0[3, i] - 3.0 * g0[2, i] + 3.0 * g0[1, i] - g0[0, i]
        d3b = g0[4, i] - 3.0 * g0[3, i] + 3.0 * g0[2, i] - g0[1, i]
        err = abs(d4) + abs(d3a) + abs(d3b)
        for p in range(ns):
            if first >= 0 and p + 1 > first:
                break
            gm = g0[p, i]
            if p == 0:
                if not g0[1, i] > gm:
                    continue
                c, ia, ib = 1, 0, 1
            elif p == ns - 1:
                if not g0[p - 1, i] > gm:
                    continue
                c, ia, ib = p - 1, p - 1, p
            else:
                if not (g0[p - 1, i] > gm and g0[p + 1, i] > gm):
                    continue
                c, ia, ib = p, p - 1, p + 1
            gl, gc, gr = g0[c - 1, i], g0[c, i], g0[c + 1, i]
            d2 = gl - 2.0 * gc + gr
            if not d2 > 0.0:
                continue  # concave: its least is a sample
            # the parabola's vertex, in samples: inside the interval, give or take a quarter
            # (the least just past a step's end may be found just before it, and the next
            # step's samples may put it before its start)
            v = c + 0.5 * (gl - gr) / d2
            if not ia - 0.25 <= v <= ib + 0.25 or gc - (gr - gl) ** 2 / (8.0 * d2) > 2.0 * err:
                continue  # its least is a sample, or clear of zero
            xl, xr = ia * dx, ib * dx
            fl, fr = g0[ia, i], g0[ib, i]
            hit = -1.0
            bracket = ib - ia == 2
            xm, fm = p * dx, gm
            if not bracket:
                # the least is inside the end's interval or at its lower end: probe from the
                # parabola's vertex, then towards the lower end, for a point below both ends
                xm = v * dx
                xm = min(max(xm, xl + 0.05 * (xr - xl)), xr - 0.05 * (xr - xl))
                for _k in range(40):
                    fm = _guard_at(i, xm, t, h, y_old, Fd, yt, mf, mi, sf, si, w, g, nd)
                    if fm <= 0.0:
                        hit = xm
                        break
                    if fm < fl and fm < fr:
                        bracket = True
                        break
                    if fl <= fr:
                        xr, fr = xm, fm
                        xm = xl + 0.381966 * (xr - xl)
                    else:
                        xl, fl = xm, fm
                        xm = xr - 0.381966 * (xr - xl)
                    if xr - xl <= 1e-12:
                        break
            # minimise on [xl, xr] from xm (fl > fm < fr): parabolic steps through the three
            # points, a golden one where a step would not stay inside or move enough
            for _k in range(60 if bracket and hit < 0.0 else 0):
                if xr - xl <= 1e-12:
                    break
                num = (xm - xl) ** 2 * (fm - fr) - (xm - xr) ** 2 * (fm - fl)
                den = (xm - xl) * (fm - fr) - (xm - xr) * (fm - fl)
                u = xm - 0.5 * num / den if den != 0.0 else -1.0
                if xl < u < xr and xr - xl <= 0.25 * dx:
                    # the parabola's least, clear of zero by 100 times its gap below fm, once
                    # the interval is down to a quarter of the samples' spacing (it holds there)
                    c2 = ((fr - fm) / (xr - xm) - (fm - fl) / (xm - xl)) / (xr - xl)
                    pv = fl + (fm - fl) / (xm - xl) * (u - xl) + c2 * (u - xl) * (u - xm)
                    if pv > 0.0 and fm - pv <= 1e-2 * pv:
                        break
                lim = 1e-3 * (xr - xl)
                if not (xl + lim < u < xr - lim) or abs(u - xm) < lim:
                    u = (
                        xm + 0.381966 * (xr - xm)
                        if xr - xm > xm - xl
                        else xm - 0.381966 * (xm - xl)
                    )
                fu = _guard_at(i, u, t, h, y_old, Fd, yt, mf, mi, sf, si, w, g, nd)
                if fu <= 0.0:
                    hit = u
                    break
                if fu < fm:
                    if u > xm:
                        xl, fl = xm, fm
                    else:
                        xr, fr = xm, fm
                    xm, fm = u, fu
                elif u > xm:
                    xr, fr = u, fu
                else:
                    xl, fl = u, fu
            if hit < 0.0:
                continue
            q = min(max(int(hit / dx), ia), ib - 1)  # the sample before it (above zero)
            ts[q + 1] = t + hit * h
            for k in range(ng):
                gs[q + 1, k] = g[k]
            return q
    return -1


@njit(cache=True, error_model="numpy")
def _advance(
    t: float,
    y: FloatArray,
    f: FloatArray,
    h: float,
    t_stop: float,
    rtol: float,
    atol: float,
    max_step: float,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    grid: FloatArray,
    next_out: int,
    out: FloatArray,
    max_attempts: int,
    crossed: IntArray,
    counters: IntArray,
    cancel: IntArray,
) -> tuple[int, float, float, int]:
    """:func:`advance`, with the tables held on their pieces."""
    size = y.size
    nf = mi[H_NG]  # guards: friction devices', then the other devices' (backlash)
    ng = nf + n_knots(mi)  # ... then the tables' pieces' (a crossing is a kink: cut there)
    ne = mi[H_NERR]
    oJ = mi[F_J]
    w = np.empty(si[W_LEN])
    K = np.empty((N_EXTENDED, size))
    Fd = np.empty((N_DENSE, size))
    g0 = np.empty(ng)
    g1 = np.empty(ng)
    gs = np.empty((GUARD_SAMPLES + 2, ng))
    g_taken = np.empty((GUARD_SAMPLES + 2, ng))
    ts = np.empty(GUARD_SAMPLES + 2)
    ynew = np.empty(size)
    y_old = np.empty(size)
    ytmp = np.empty(size)
    guards(t, y, mf, mi, sf, si, w, g0)
    if ng > nf:
        knot_guards(y, mf, mi, sf, si, w, g0, nf)
    for i in range(nf):
        crossed[i] = 0
    shrinks = 0
    for _attempt in range(max_attempts):
        if cancel[0] != 0:
            return CANCELLED, t, h, next_out
        remaining = t_stop - t
        if remaining <= H_FLOOR * max(1.0, abs(t_stop)):
            t = t_stop  # nothing left to integrate at this time's resolution
            return AT_STOP, t, h, next_out
        h = min(h, max_step)
        at_stop = h >= remaining
        if at_stop:
            h = remaining
        if h < H_FLOOR * max(1.0, abs(t)):
            return UNDERFLOW, t, h, next_out
        # one Dormand–Prince 8(5,3) step
        for q in range(size):
            K[0, q] = f[q]
        # a step onto a breakpoint integrates the signals' left limit there
        t_cap = t_stop - 4.4e-16 * abs(t_stop) if at_stop else math.inf
        for s in range(1, N_STAGES):
            _stage(s, t, h, y, K, ytmp, mf, mi, sf, si, w, t_cap)
        for q in range(size):
            acc = 0.0
            for r in range(N_STAGES):
                acc += RK_B[r] * K[r, q]
            ynew[q] = y[q] + h * acc
        t1 = t_stop if at_stop else t + h
        rhs(min(t1, t_cap), ynew, mf, mi, sf, si, w, K[N_STAGES])
        counters[2] += N_STAGES
        err, worst = _error(h, y, ynew, K, 0, ne, rtol, atol, -1.0)
        counters[3] = worst
        # the friction works and energy accumulators on their own, relative to the energy in
        # play (the largest of them, or the kinetic energy): a long step where the state
        # stands still (a stuck set) must still integrate them to the tolerance, and in one
        # norm with the state their errors would loosen it
        energy = 0.0
        for q in range(mi[H_N]):
            energy += 0.5 * mf[oJ + q] * ynew[q] * ynew[q]
        for q in range(ne, size):
            energy = max(energy, abs(ynew[q]))
        err = max(err, _error(h, y, ynew, K, ne, size, rtol, atol, energy)[0])
        if not math.isfinite(err) or err > 1.0:
            counters[1] += 1
            h *= _factor(err) if math.isfinite(err) else MIN_FACTOR
            continue
        counters[0] += 1
        h_next = h * _factor(err)
        # the stiffness the step met (Hairer's DOP853 test): h |lambda| ~ h ||f(y_new) -
        # f(y_12)|| / ||y_new - y_12|| (stage 12 is at t + h too), in the energy norm (speeds
        # by sqrt(J), elastic moments by 1/sqrt(c)). It follows a stiffness that grows with
        # the state (a converter's with the pump speed), which the structure's cap, taken
        # where it began, does not: past it the dense output between the steps fails
        rho = _stiffness(ytmp, ynew, K, mf, mi)
        if rho * h_next > STIFF_CAP:
            h_next = STIFF_CAP / rho
        # at a breakpoint the guards see the signals' values just before it (their left
        # limit): what the breakpoint itself switches on is resolved there, not a crossing
        tg1 = min(t1, t_cap)
        # the last stage's rhs at (tg1, ynew) left the moments there in w
        resolve = guards_after_rhs(ynew, mf, mi, sf, si, w, g1) if nf else False
        if ng > nf:
            knot_guards(ynew, mf, mi, sf, si, w, g1, nf)
        for q in range(size):
            y_old[q] = y[q]
        dense_ready = False
        first = -1
        if ng:
            _dense_coefficients(t, h, y_old, ynew, K, Fd, ytmp, mf, mi, sf, si, w, t_cap)
            counters[2] += N_EXTENDED - N_STAGES - 1
            dense_ready = True
            ts[0] = t
            ts[GUARD_SAMPLES + 1] = tg1
            for i in range(ng):
                gs[0, i] = g0[i]
                gs[GUARD_SAMPLES + 1, i] = g1[i]
            for p in range(1, GUARD_SAMPLES + 1):
                x = p / (GUARD_SAMPLES + 1.0)
                ts[p] = t + x * h
                _dense(x, y_old, Fd, ytmp)
                guards(ts[p], ytmp, mf, mi, sf, si, w, gs[p])
                if ng > nf:
                    knot_guards(ytmp, mf, mi, sf, si, w, gs[p], nf)
            # a slip that starts on zero (below it by rounding) and is below zero by more at
            # the next sample leaves zero the wrong way: a crossing at the start (a freewheel
            # released at zero slip whose slip, at first with no rate, runs its blocked way)
            band = 0.0
            for q in range(mi[H_N]):
                band = max(band, abs(y_old[q]))
            band = 64.0 * 2.220446049250313e-16 * (1.0 + band)
            for i in range(mi[H_NF]):
                if -band <= gs[0, i] < 0.0 and gs[1, i] < -band:
                    if friction.slip_guard(i, mi, si, w):
                        gs[0, i] = 0.0
            # likewise another device's guard (a backlash's) that starts below zero by no more
            # than its fall over the events' time tolerance: its state came from a crossing
            # located within that tolerance of another one, where its new state's guard was
            # still just past zero; it crosses at the start (it would never cross from below)
            near = 4.0 * (EVENT_XTOL * h + 4.0 * 2.220446049250313e-16 * abs(t1)) / (ts[1] - t)
            for i in range(mi[H_NF], nf):
                if gs[0, i] < 0.0 and gs[1, i] < gs[0, i]:
                    if -gs[0, i] <= near * (gs[0, i] - gs[1, i]):
                        gs[0, i] = 0.0
            for p in range(GUARD_SAMPLES + 1):
                for i in range(ng):
                    if _crosses(gs[p, i], gs[p + 1, i]):
                        first = p
                        break
                if first >= 0:
                    break
            # a guard that dips below zero between samples, up to the first crossing: the
            # sample after the dip moves to its bottom
            for p in range(GUARD_SAMPLES + 2):
                for i in range(ng):
                    g_taken[p, i] = gs[p, i]
            dip = _dip(t, h, y_old, Fd, ytmp, mf, mi, sf, si, w, gs, ts, ng, nf, first)
            if dip >= 0:
                first = dip
            # ... and one that grazes zero between the samples, below the quartic's reach
            graze = _graze(t, h, y_old, Fd, ytmp, mf, mi, sf, si, w, g_taken, gs, ts, ng, nf, first)
            if graze >= 0:
                first = graze
            # a locked device's margin whose samples (up to the first crossing) have a local
            # minimum above zero but below their fourth difference is not resolved by them:
            # next to it the margin may fall below zero and come back unseen (while another
            # device slips for a moment). Half the step, and again
            if shrinks < MAX_SHRINKS:
                upto = GUARD_SAMPLES + 2 if first < 0 else first + 1
                coarse = False
                for i in range(mi[H_NF]):
                    # ... and likewise a slip that passes near zero (a clutch whose slip
                    # turned back within 0.3 ms, stuck for that moment, its friction driving)
                    slips = si[si[S_LAM] + i] != 0
                    if slips and not friction.slip_guard(i, mi, si, w):
                        continue
                    if gs[0, i] <= 0.0:
                        continue
                    # a slip in the rounding band is none, and a slip's guard at the step's
                    # start may be an open device's 1 (its capacity rises from zero there)
                    floor, p0 = (band, 2) if slips else (0.0, 1)
                    d4 = gs[0, i] - 4.0 * gs[1, i] + 6.0 * gs[2, i] - 4.0 * gs[3, i] + gs[4, i]
                    # inner samples only: a margin that starts near zero and rises (a device
                    # locked where its capacity rises from zero) is no dip, and halving
                    # would never resolve it
                    for p in range(p0, min(upto, GUARD_SAMPLES + 1)):
                        v = gs[p, i]
                        if v <= floor:
                            break
                        if gs[p - 1, i] > v and gs[p + 1, i] > v and abs(d4) > v:
                            coarse = True  # a sample at a local minimum, near zero
                            break
                    if coarse:
                        break
                if coarse:
                    shrinks += 1
                    counters[0] -= 1
                    counters[1] += 1
                    h *= 0.5
                    continue
            # a device released at zero slip starts on its guard's zero (either side, by
            # rounding) and its slip rises: if no sample sees it above zero, it came back
            # inside the first quarter unseen. Try again with a step short enough to see it
            if first < 0 and shrinks < MAX_SHRINKS:
                short = False
                for i in range(mi[H_NF]):
                    if gs[0, i] <= 0.0 and friction.leaves_zero(i, K[0], mf, mi, sf, si):
                        short = True
                        for p in range(1, GUARD_SAMPLES + 2):
                            short = short and gs[p, i] <= 0.0
                        if short:
                            break
                if short:
                    shrinks += 1
                    counters[0] -= 1
                    counters[1] += 1
                    h = (ts[1] - t) / 8.0
                    continue
        t_new = t1
        kink = False
        if first >= 0:
            xtol = EVENT_XTOL * h + 4.0 * 2.220446049250313e-16 * abs(t1)
            times = np.full(ng, np.inf)
            end = ts[first + 1]
            g_end = gs[first + 1].copy()
            t_ev = end
            for again in range(5):
                for i in range(ng):
                    if times[i] == math.inf and _crosses(gs[first, i], g_end[i]):
                        times[i] = _locate(
                            i,
                            ts[first],
                            end,
                            gs[first, i],
                            g_end[i],
                            t,
                            h,
                            y_old,
                            Fd,
                            ytmp,
                            mf,
                            mi,
                            sf,
                            si,
                            w,
                            g1,
                            xtol,
                            nf,
                        )
                        t_ev = min(t_ev, times[i])
                if again > 0 and t_ev >= end:
                    break
                # a guard past zero at t_ev but not at the interval's end dipped below zero
                # and came back inside it, unseen (a stuck lossy gear's margin, up to a kink
                # of its limits that another guard located): it crosses too, maybe earlier
                end = t_ev
                _dense((end - t) / h, y_old, Fd, ytmp)
                if nf:
                    guards(end, ytmp, mf, mi, sf, si, w, g_end)
                if ng > nf:
                    knot_guards(ytmp, mf, mi, sf, si, w, g_end, nf)
            kink = True  # only tables' pieces cross: the step is cut there, the run goes on
            for i in range(nf):
                crossed[i] = 1 if times[i] <= t_ev + xtol else 0
                kink = kink and crossed[i] == 0
            t_new = t_ev
        # output rows on the grid inside (t, t_new]
        while next_out < grid.size and grid[next_out] <= t_new * (1.0 + 1e-15) + 1e-300:
            tg = grid[next_out]
            if at_stop and first < 0 and tg >= t1 * (1.0 - 1e-15) - 1e-300:
                break  # a row at a breakpoint is written after its switch (right limit)
            if tg >= t1:
                row(tg, ynew, mf, mi, sf, si, w, out, next_out)
            else:
                if not dense_ready:
                    _dense_coefficients(t, h, y_old, ynew, K, Fd, ytmp, mf, mi, sf, si, w, t_cap)
                    counters[2] += N_EXTENDED - N_STAGES - 1
                    dense_ready = True
                _dense((tg - t) / h, y_old, Fd, ytmp)
                row(tg, ytmp, mf, mi, sf, si, w, out, next_out)
            next_out += 1
        if first >= 0:
            if t_new >= t1:
                for q in range(size):
                    y[q] = ynew[q]
            else:
                _dense((t_new - t) / h, y_old, Fd, y)
            if kink:  # on from the knot, on the new piece (t_stop is not reached)
                hold_pieces(y, mf, mi, si, True)
                rhs(t_new, y, mf, mi, sf, si, w, f)
                counters[2] += 1
                resolve = guards(t_new, y, mf, mi, sf, si, w, g0) if nf else False
                if ng > nf:
                    knot_guards(y, mf, mi, sf, si, w, g0, nf)
                t = t_new
                h = h_next
                if resolve:
                    return RESOLVE, t, h, next_out
                continue
            rhs(t_new, y, mf, mi, sf, si, w, f)
            return CROSSING, t_new, h_next, next_out
        for q in range(size):
            y[q] = ynew[q]
            f[q] = K[N_STAGES, q]
        if at_stop:  # the next step starts from the right limit
            rhs(t1, y, mf, mi, sf, si, w, f)
            counters[2] += 1
        for i in range(ng):
            g0[i] = g1[i]
        t = t1
        h = h_next
        if at_stop:
            return AT_STOP, t, h, next_out
        if resolve:
            return RESOLVE, t, h, next_out
    return BATCH, t, h, next_out


@njit(cache=True, error_model="numpy", nogil=True)
def advance(
    t: float,
    y: FloatArray,
    f: FloatArray,
    h: float,
    t_stop: float,
    rtol: float,
    atol: float,
    max_step: float,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    grid: FloatArray,
    next_out: int,
    out: FloatArray,
    max_attempts: int,
    crossed: IntArray,
    counters: IntArray,
    cancel: IntArray,
) -> tuple[int, float, float, int]:
    """Step from t towards t_stop until a guard crosses zero (the run stops at the
    crossing, y = y(t_event), crossed[i] = 1 for the devices that cross then), t_stop is
    reached, the state must be resolved, max_attempts tries are done or cancel[0] is set.
    y and f are updated in place; rows of the grid up to the new t are written to out.
    counters += [steps, rejected, nfev, worst state at underflow].
    Returns (status, t, h, next_out). The tables over a state are held on their pieces
    while it runs (and looked up again after it)."""
    hold_pieces(y, mf, mi, si, True)
    res = _advance(
        t,
        y,
        f,
        h,
        t_stop,
        rtol,
        atol,
        max_step,
        mf,
        mi,
        sf,
        si,
        grid,
        next_out,
        out,
        max_attempts,
        crossed,
        counters,
        cancel,
    )
    hold_pieces(y, mf, mi, si, False)
    return res
