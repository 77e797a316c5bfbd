"""Compiled kernel (numba) of the hot loop: Dormand–Prince steps, the right-hand side (19)
with the banded solve of (17), output rows on the grid and the guards of (21)–(22).

It implements the same equations as :mod:`vsdyn.equations` on flat arrays; the Python
driver in :mod:`vsdyn.simulate` calls it between structure changes and handles the events
(rare) with the plain code. ``tests/core/test_fast.py`` checks that both paths agree.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.sparse
from numba import njit

from vsdyn import integrate as rk
from vsdyn import signals
from vsdyn.equations import FloatArray, IntArray, Model, Structure

RK_A = np.ascontiguousarray(rk.A)
RK_B = np.ascontiguousarray(rk.B)
RK_C = np.ascontiguousarray(rk.C)
RK_E = np.ascontiguousarray(rk.E)
RK_P = np.ascontiguousarray(rk.P)

# status codes of advance()
AT_STOP, CROSSING, BATCH, UNDERFLOW, RESOLVE = 0, 1, 2, 3, 4


# --- packing (Python, once per model and once per structure) --------------------------


def _csr(m: Model, cols: IntArray | list[int]) -> tuple[IntArray, IntArray, FloatArray]:
    """SRM columns as sparse (pointers, row indices, coefficients)."""
    if len(cols) == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
    G = scipy.sparse.csc_array(m.A_sparse[:, [int(c) for c in cols]])
    G.sort_indices()
    return (G.indptr.astype(np.int64), G.indices.astype(np.int64), G.data.astype(np.float64))


class _Signals:
    def __init__(self) -> None:
        self.kind: list[int] = []
        self.off: list[int] = []
        self.len: list[int] = []
        self.buf: list[float] = []

    def add(self, p: FloatArray) -> int:
        kind = int(p[0])
        self.kind.append(kind)
        self.off.append(len(self.buf))
        if kind == signals.TABLE:
            n = int(p[1])
            self.len.append(n)
            self.buf.extend(float(v) for v in p[2 : 2 + 2 * n])
        else:
            self.len.append(len(p) - 1)
            self.buf.extend(float(v) for v in p[1:])
        return len(self.kind) - 1

    def arrays(self) -> tuple[IntArray, IntArray, IntArray, FloatArray]:
        return (
            np.array(self.kind, dtype=np.int64),
            np.array(self.off, dtype=np.int64),
            np.array(self.len, dtype=np.int64),
            np.array(self.buf + [0.0], dtype=np.float64),
        )


def _tables(tabs: list[list[FloatArray]]) -> tuple[IntArray, IntArray, FloatArray]:
    off: list[int] = []
    lens: list[int] = []
    buf: list[float] = []
    for group in tabs:
        off.append(len(buf))
        lens.append(len(group[0]))
        for arr in group:
            buf.extend(float(v) for v in arr)
    return (
        np.array(off, dtype=np.int64),
        np.array(lens, dtype=np.int64),
        np.array(buf + [0.0], dtype=np.float64),
    )


def pack_model(m: Model) -> tuple[Any, ...]:
    sg = _Signals()
    tl_sig = np.array([sg.add(p) for p in m.torque_sig], dtype=np.int64)
    cv_sig = np.array([sg.add(p) for p in m.curve_scale], dtype=np.int64)
    fr_sig = np.array([sg.add(p) for p in m.eng], dtype=np.int64)
    cv_off, cv_len, cv_buf = _tables(
        [[s, q] for s, q in zip(m.curve_speed, m.curve_torque, strict=True)]
    )
    tc_off, tc_len, tc_buf = _tables(
        [[i, la, k] for i, la, k in zip(m.tc_i, m.tc_lam, m.tc_K, strict=True)]
    )
    el_ptr, el_idx, el_coef = _csr(m, m.elastic)
    fr_ptr, fr_idx, fr_coef = _csr(m, m.fric)
    sk, so, sl, sb = sg.arrays()
    i64 = np.int64
    return (
        m.J.astype(np.float64),
        sk,
        so,
        sl,
        sb,
        m.torque_mass.astype(i64),
        tl_sig,
        m.curve_mass.astype(i64),
        cv_off,
        cv_len,
        cv_buf,
        cv_sig,
        el_ptr,
        el_idx,
        el_coef,
        m.stiffness.astype(np.float64),
        m.damping.astype(np.float64),
        m.damper_mass.astype(i64),
        m.damper_d.astype(np.float64),
        m.tc_pump.astype(i64),
        m.tc_turbine.astype(i64),
        tc_off,
        tc_len,
        tc_buf,
        fr_ptr,
        fr_idx,
        fr_coef,
        m.cap.astype(np.float64),
        m.static_factor.astype(np.float64),
        fr_sig,
        np.array([k == "one_way_clutch" for k in m.fric_kind], dtype=i64),
        np.array(m.rep, dtype=i64),
        m.factor.astype(np.float64),
        m.area.astype(np.float64),
        len(m.srm.devices),
        1 if m.has_groups else 0,
    )


def pack_structure(m: Model, st: Structure) -> tuple[Any, ...]:
    f = st.factor
    pos = np.full(m.n_fric, -1, dtype=np.int64)
    for c, col in enumerate(f.active):
        if col < m.n_fric:
            pos[int(col)] = c
    return (
        np.array(st.lam, dtype=np.int64),
        np.array(st.s, dtype=np.float64),
        f.g_ptr,
        f.g_idx,
        f.g_coef,
        np.ascontiguousarray(f.cb),
        f.active.astype(np.int64),
        pos,
    )


# --- kernel ------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _interp(x: float, buf: FloatArray, o: int, n: int) -> float:
    """Piecewise linear in buf[o:o+n] -> buf[o+n:o+2n], held at the ends (as np.interp)."""
    return _interp2(x, buf, o, o + n, n)


@njit(cache=True, inline="always")
def _sig(k: int, t: float, kind: IntArray, off: IntArray, ln: IntArray, buf: FloatArray) -> float:
    o = off[k]
    c = kind[k]
    if c == 0:
        return float(buf[o])
    if c == 1:
        return _interp(t, buf, o, ln[k])
    if c == 2:
        return float(buf[o + 2] if t >= buf[o] else buf[o + 1])
    return float(buf[o + 3] + buf[o] * math.sin(2.0 * math.pi * buf[o + 1] * t + buf[o + 2]))


@njit(cache=True, inline="always")
def _converter(wp: float, wt: float, buf: FloatArray, o: int, n: int) -> tuple[float, float]:
    """As :func:`vsdyn.equations.converter_moments`; tables i, lambda, K at buf[o:...]."""
    if abs(wt) <= abs(wp):
        if wp == 0.0:
            return 0.0, 0.0
        i = wt / wp
        mp = _interp(i, buf, o, n) * wp * abs(wp)
        # K(i): the same abscissae, values two tables on
        k = _interp2(i, buf, o, o + 2 * n, n)
        return mp, k * mp
    m = _interp(wp / wt, buf, o, n) * wt * abs(wt)
    return -m, -m


@njit(cache=True, inline="always")
def _interp2(x: float, buf: FloatArray, ox: int, of: int, n: int) -> float:
    """Like _interp with the values at buf[of:of+n]."""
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


@njit(cache=True, inline="always")
def _capacity(md: Any, t: float, static: bool, out: FloatArray) -> None:
    sk, so, sl, sb = md[1], md[2], md[3], md[4]
    cap, sf, fr_sig, fr_owc = md[27], md[28], md[29], md[30]
    for i in range(cap.size):
        if fr_owc[i] == 1:
            out[i] = np.inf if static else 0.0
        else:
            e = _sig(fr_sig[i], t, sk, so, sl, sb)
            v = cap[i] * (e if e > 0.0 else 0.0)
            out[i] = v * sf[i] if static else v


@njit(cache=True, inline="always")
def _band_solve(cb: FloatArray, b: FloatArray, x: FloatArray) -> None:
    """Solve L L^T x = b, L lower band Cholesky factor in scipy's layout L[i, j] = cb[i - j, j]."""
    k = b.size
    bw = cb.shape[0] - 1
    for i in range(k):
        acc = b[i]
        for j in range(max(0, i - bw), i):
            acc -= cb[i - j, j] * x[j]
        x[i] = acc / cb[0, i]
    for i in range(k - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, min(k, i + bw + 1)):
            acc -= cb[j - i, i] * x[j]
        x[i] = acc / cb[0, i]


@njit(cache=True)
def _moments(
    t: float,
    y: FloatArray,
    md: Any,
    st: Any,
    F: FloatArray,
    M: FloatArray,
    Mf: FloatArray,
    rel: FloatArray,
    kin: FloatArray,
    bvec: FloatArray,
) -> Any:
    """F = M_(j) with slipping friction, M internal moments (17), Mf friction moments."""
    J, sk, so, sl, sb = md[0], md[1], md[2], md[3], md[4]
    tl_mass, tl_sig = md[5], md[6]
    cv_mass, cv_off, cv_len, cv_buf, cv_sig = md[7], md[8], md[9], md[10], md[11]
    el_ptr, el_idx, el_coef, el_c, el_d = md[12], md[13], md[14], md[15], md[16]
    dm_mass, dm_d = md[17], md[18]
    tc_p, tc_t, tc_off, tc_len, tc_buf = md[19], md[20], md[21], md[22], md[23]
    fr_ptr, fr_idx, fr_coef = md[24], md[25], md[26]
    lam, s, g_ptr, g_idx, g_coef, cb = st[0], st[1], st[2], st[3], st[4], st[5]
    n = J.size
    for j in range(n):
        F[j] = 0.0
    p_ext = 0.0
    for q in range(tl_mass.size):
        j = tl_mass[q]
        v = _sig(tl_sig[q], t, sk, so, sl, sb)
        F[j] += v
        p_ext += v * y[j]
    for q in range(cv_mass.size):
        j = cv_mass[q]
        o, ln = cv_off[q], cv_len[q]
        v = _sig(cv_sig[q], t, sk, so, sl, sb) * _interp(y[j], cv_buf, o, ln)
        F[j] += v
        p_ext += v * y[j]
    p_diss = 0.0
    for q in range(el_c.size):  # elastic moments (18) on the first link
        r = 0.0
        for p in range(el_ptr[q], el_ptr[q + 1]):
            r += el_coef[p] * y[el_idx[p]]
        rel[q] = r
        mel = y[n + q] + el_d[q] * r
        for p in range(el_ptr[q], el_ptr[q + 1]):
            F[el_idx[p]] -= el_coef[p] * mel
        p_diss += el_d[q] * r * r
    for q in range(dm_mass.size):
        j = dm_mass[q]
        v = dm_d[q] * y[j]
        F[j] -= v
        p_diss += v * y[j]
    p_conv = 0.0
    for q in range(tc_p.size):
        wp, wt = y[tc_p[q]], y[tc_t[q]]
        o, ln = tc_off[q], tc_len[q]
        mp, mt = _converter(wp, wt, tc_buf, o, ln)
        F[tc_p[q]] -= mp
        F[tc_t[q]] += mt
        p_conv += mp * wp - mt * wt
    nf = lam.size
    if nf:
        _capacity(md, t, False, kin)
    for i in range(nf):  # slipping friction (20)
        if lam[i] == 1:
            mf = kin[i] * s[i]
            Mf[i] = mf
            if mf != 0.0:
                for p in range(fr_ptr[i], fr_ptr[i + 1]):
                    F[fr_idx[p]] -= fr_coef[p] * mf
        else:
            Mf[i] = 0.0
    k = M.size
    for c in range(k):  # internal moments (17): a M = G^T J^-1 F
        acc = 0.0
        for p in range(g_ptr[c], g_ptr[c + 1]):
            acc += g_coef[p] * F[g_idx[p]] / J[g_idx[p]]
        bvec[c] = acc
    if k:
        _band_solve(cb, bvec, M)
    return p_ext, p_diss, p_conv


@njit(cache=True)
def _rhs(t: float, y: FloatArray, md: Any, st: Any, dy: FloatArray, W: Any) -> None:
    F, M, Mf, rel, kin, bvec = W
    J = md[0]
    el_c = md[15]
    fr_ptr, fr_idx, fr_coef = md[24], md[25], md[26]
    g_ptr, g_idx, g_coef = st[2], st[3], st[4]
    n = J.size
    e = el_c.size
    nf = Mf.size
    p_ext, p_diss, p_conv = _moments(t, y, md, st, F, M, Mf, rel, kin, bvec)
    for c in range(M.size):
        for p in range(g_ptr[c], g_ptr[c + 1]):
            F[g_idx[p]] -= g_coef[p] * M[c]
    for j in range(n):
        dy[j] = F[j] / J[j]  # (19)
    for q in range(e):
        dy[n + q] = el_c[q] * rel[q]
    for i in range(nf):
        sl = 0.0
        for p in range(fr_ptr[i], fr_ptr[i + 1]):
            sl += fr_coef[p] * y[fr_idx[p]]
        dy[n + e + i] = Mf[i] * sl
    dy[-3] = p_ext
    dy[-2] = p_diss
    dy[-1] = p_conv


@njit(cache=True)
def _guards(
    t: float, y: FloatArray, md: Any, st: Any, g: FloatArray, W: Any, ms: FloatArray
) -> bool:
    """Guards of (21)–(22), positive while the structure holds; returns whether a slipping,
    engaged device has no slip (its friction direction is undefined: resolve now)."""
    F, M, Mf, rel, kin, bvec = W
    fr_ptr, fr_idx, fr_coef, fr_owc, rep = md[24], md[25], md[26], md[30], md[31]
    lam, s, pos = st[0], st[1], st[7]
    nf = lam.size
    if nf == 0:
        return False
    _capacity(md, t, True, ms)
    need_moments = False
    for i in range(nf):
        if lam[i] == 0:
            need_moments = True
    if need_moments:
        _moments(t, y, md, st, F, M, Mf, rel, kin, bvec)
    resolve = False
    for i in range(nf):
        if lam[i] == 1:
            sl = 0.0
            for p in range(fr_ptr[i], fr_ptr[i + 1]):
                sl += fr_coef[p] * y[fr_idx[p]]
            g[i] = s[i] * sl
            if ms[i] > 0.0 and g[i] <= 0.0:
                resolve = True
    for i in range(nf):
        kin[i] = 0.0
    for q in range(nf):  # summed static capacity of each parallel group
        kin[rep[q]] += ms[q]
    for i in range(nf):
        if lam[i] == 0 and rep[i] == i:
            total = M[pos[i]]
            if fr_owc[i] == 1:
                g[i] = -total
            else:
                cap = kin[i]
                v = abs(total) - cap * (1.0 + 1e-12)
                if cap <= 0.0 and v < 1.0:
                    v = 1.0
                g[i] = -v
    for i in range(nf):
        if lam[i] == 0 and rep[i] != i:
            g[i] = g[rep[i]]
    return resolve


@njit(cache=True)
def _row(
    t: float, y: FloatArray, md: Any, st: Any, row: FloatArray, W: Any, ms: FloatArray
) -> None:
    F, M, Mf, rel, kin, bvec = W
    J = md[0]
    tc_p, tc_t, tc_off, tc_len, tc_buf = md[19], md[20], md[21], md[22], md[23]
    fr_ptr, fr_idx, fr_coef = md[24], md[25], md[26]
    rep, factor, area, ncols = md[31], md[32], md[33], md[34]
    el_c = md[15]
    lam, active = st[0], st[6]
    n, e, nf = J.size, el_c.size, lam.size
    ntc = tc_p.size
    _moments(t, y, md, st, F, M, Mf, rel, kin, bvec)
    for j in range(n):
        row[j] = y[j]
    base = n
    for c in range(ncols):
        row[base + c] = 0.0
    for i in range(nf):
        row[base + i] = Mf[i]
    for c in range(M.size):
        row[base + active[c]] = M[c]
    if nf and md[35] == 1:
        _capacity(md, t, True, ms)
        pos = st[7]
        for i in range(nf):
            kin[i] = 0.0
        cnt = np.zeros(nf)
        for q in range(nf):
            kin[rep[q]] += ms[q]
            cnt[rep[q]] += 1.0
        for i in range(nf):  # a locked group's moment is shared by static capacity
            r = rep[i]
            if lam[i] == 0 and cnt[r] > 1.0:
                w = ms[i] / kin[r] if kin[r] > 0.0 else 1.0 / cnt[r]
                row[base + i] = M[pos[r]] * w / factor[i]
    for q in range(e):
        row[base + nf + (ncols - nf - e) + q] = y[n + q]
    base += ncols
    for q in range(ntc):
        wp, wt = y[tc_p[q]], y[tc_t[q]]
        o, ln = tc_off[q], tc_len[q]
        mp, mt = _converter(wp, wt, tc_buf, o, ln)
        row[base + q] = mp
        row[base + ntc + q] = mt
    base += 2 * ntc
    for i in range(nf):
        row[base + i] = float(lam[i])
        sl = 0.0
        for p in range(fr_ptr[i], fr_ptr[i + 1]):
            sl += fr_coef[p] * y[fr_idx[p]]
        pw = row[n + i] * sl if lam[i] == 1 else 0.0
        wk = y[n + e + i]
        if math.isfinite(area[i]):
            pw /= area[i]
            wk /= area[i]
        row[base + nf + i] = pw
        row[base + 2 * nf + i] = wk


@njit(cache=True, nogil=True)
def advance(
    t: float,
    y: FloatArray,
    f: FloatArray,
    h: float,
    t_stop: float,
    rtol: float,
    atol: float,
    max_step: float,
    md: Any,
    st: Any,
    grid: FloatArray,
    next_out: int,
    out: FloatArray,
    max_steps: int,
    K: FloatArray,
    y_old: FloatArray,
    g0: FloatArray,
    counters: IntArray,
) -> Any:
    """Step from t towards t_stop until a guard crosses zero, t_stop is reached, the
    structure must be resolved or max_steps are done. y and f are updated in place;
    after CROSSING they hold the end of the step and y_old, K describe the step.
    counters = [steps, rejected, nfev]. Returns (status, t, t_old, h, next_out)."""
    size = y.size
    n = md[0].size
    nf = st[0].size
    k = st[5].shape[1]
    W = (np.empty(n), np.empty(k), np.empty(nf), np.empty(md[15].size), np.empty(nf), np.empty(k))
    ms = np.empty(nf)
    g1 = np.empty(nf)
    ynew = np.empty(size)
    ytmp = np.empty(size)
    ytmp2 = np.empty(size)
    nstage = RK_B.size
    steps = 0
    _guards(t, y, md, st, g0, W, ms)
    while steps < max_steps:
        h = min(h, max_step)
        at_stop = t + h >= t_stop * (1.0 - 1e-13)
        if at_stop:
            h = t_stop - t
        # one Dormand–Prince step
        for q in range(size):
            K[0, q] = f[q]
        for sidx in range(1, nstage):
            for q in range(size):
                acc = 0.0
                for r in range(sidx):
                    acc += RK_A[sidx, r] * K[r, q]
                ytmp[q] = y[q] + h * acc
            _rhs(t + RK_C[sidx] * h, ytmp, md, st, ytmp2, W)
            for q in range(size):
                K[sidx, q] = ytmp2[q]
        for q in range(size):
            acc = 0.0
            for r in range(nstage):
                acc += RK_B[r] * K[r, q]
            ynew[q] = y[q] + h * acc
        t1 = t_stop if at_stop else t + h
        _rhs(t1, ynew, md, st, ytmp2, W)
        for q in range(size):
            K[nstage, q] = ytmp2[q]
        counters[2] += nstage
        err = 0.0
        for q in range(size):
            acc = 0.0
            for r in range(nstage + 1):
                acc += RK_E[r] * K[r, q]
            sc = atol + rtol * max(abs(y[q]), abs(ynew[q]))
            v = h * acc / sc
            err += v * v
        err = math.sqrt(err / size) if size else 0.0
        if not math.isfinite(err) or err > 1.0:
            counters[1] += 1
            if not math.isfinite(err):
                h *= rk.MIN_FACTOR
            else:
                h *= min(rk.MAX_FACTOR, max(rk.MIN_FACTOR, rk.SAFETY * err**rk.ERROR_EXPONENT))
            if h < 1e-14 * max(1.0, abs(t)):
                return UNDERFLOW, t, t, h, next_out
            continue
        counters[0] += 1
        steps += 1
        fac = (
            rk.MAX_FACTOR
            if err == 0.0
            else min(rk.MAX_FACTOR, max(rk.MIN_FACTOR, rk.SAFETY * err**rk.ERROR_EXPONENT))
        )
        h_next = h * fac
        resolve = _guards(t1, ynew, md, st, g1, W, ms)
        crossing = False
        for i in range(nf):
            if g0[i] > 0.0 and g1[i] <= 0.0:
                crossing = True
        for q in range(size):
            y_old[q] = y[q]
            y[q] = ynew[q]
            f[q] = K[nstage, q]
        t_old = t
        if crossing:
            return CROSSING, t1, t_old, h_next, next_out
        # output rows on the grid inside (t_old, t1]
        hh = t1 - t_old
        while next_out < grid.size and grid[next_out] <= t1 * (1 + 1e-15) + 1e-300:
            tg = grid[next_out]
            if tg >= t1:
                _row(tg, y, md, st, out[next_out], W, ms)
            else:
                x = (tg - t_old) / hh
                for q in range(size):
                    acc = 0.0
                    for r in range(nstage + 1):
                        acc += K[r, q] * (
                            RK_P[r, 0] * x
                            + RK_P[r, 1] * x * x
                            + RK_P[r, 2] * x**3
                            + RK_P[r, 3] * x**4
                        )
                    ytmp[q] = y_old[q] + hh * acc
                _row(tg, ytmp, md, st, out[next_out], W, ms)
            next_out += 1
        t = t1
        h = h_next
        for i in range(nf):
            g0[i] = g1[i]
        if at_stop:
            return AT_STOP, t, t_old, h, next_out
        if resolve:
            return RESOLVE, t, t_old, h, next_out
    return BATCH, t, t, h, next_out


def warm_up() -> None:
    """Compile (or load from the cache) the kernel on a tiny scheme."""
    from vsdyn.simulate import simulate

    simulate("case3", t_end=0.01, engine="fast")


@njit(cache=True)
def _scratch(md: Any, st: Any) -> Any:
    n = md[0].size
    nf = st[0].size
    k = st[5].shape[1]
    return (
        np.empty(n),
        np.empty(k),
        np.empty(nf),
        np.empty(md[15].size),
        np.empty(nf),
        np.empty(k),
    )


@njit(cache=True, nogil=True)
def guards(t: float, y: FloatArray, md: Any, st: Any) -> FloatArray:
    """The guards of (21)–(22) at (t, y), as ``_Run.guards`` of the plain path."""
    nf = st[0].size
    g = np.zeros(nf)
    _guards(t, y, md, st, g, _scratch(md, st), np.empty(nf))
    return g


@njit(cache=True, nogil=True)
def locate(
    t0: float, t1: float, y0: FloatArray, K: FloatArray, md: Any, st: Any, i: int, xtol: float
) -> float:
    """Earliest time in [t0, t1] where guard i falls to <= 0 on the step's dense output:
    bracketing regula falsi (Illinois); returns the right end, where the guard is <= 0."""
    nf = st[0].size
    W = _scratch(md, st)
    ms = np.empty(nf)
    g = np.zeros(nf)
    yt = np.empty(y0.size)
    h = t1 - t0
    nstage = RK_B.size

    def value(t: float) -> float:
        x = (t - t0) / h
        for q in range(y0.size):
            acc = 0.0
            for r in range(nstage + 1):
                acc += K[r, q] * (
                    RK_P[r, 0] * x + RK_P[r, 1] * x * x + RK_P[r, 2] * x**3 + RK_P[r, 3] * x**4
                )
            yt[q] = y0[q] + h * acc
        _guards(t, yt, md, st, g, W, ms)
        return float(g[i])

    a, b = t0, t1
    ga, gb = value(a), value(b)
    side = 0
    for _ in range(200):
        if b - a <= xtol:
            break
        c = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        c = min(max(c, a + 0.01 * (b - a)), b - 0.01 * (b - a))
        gc = value(c)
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
