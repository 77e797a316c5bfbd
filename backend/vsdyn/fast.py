"""Compiled kernel (numba) of the hot loop: Dormand–Prince steps, the right-hand side (19)
with the banded solve of (17), output rows on the grid and the guards of (21)–(22).

It implements the same equations as :mod:`vsdyn.equations` on flat arrays; the Python
driver in :mod:`vsdyn.simulate` calls it between structure changes and handles the events
(rare) with the plain code. ``tests/core/test_fast.py`` checks that both paths agree.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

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
#
# The kernel takes the model as two flat buffers, mf (float64) and mi (int64), and a
# structure likewise as sf and si: a tuple of many arrays would cost a reference count
# update per array at every call of a compiled function. mi and si start with a header
# of sizes and offsets, at the slots below (compile-time constants in the kernel).

(
    H_N,  # masses
    H_E,  # elastic links
    H_NF,  # friction devices
    H_NTL,  # torque loads
    H_NCV,  # curve loads
    H_NDM,  # dampers to ground
    H_NTC,  # torque converters
    H_NCOLS,  # SRM devices (output columns of moments)
    H_GROUPS,  # 1 if any friction devices act in parallel
    F_J,  # offsets in mf: inertias
    F_ELC,  # elastic columns' coefficients
    F_STIFF,
    F_DAMP,
    F_DMD,  # damper coefficients
    F_FRC,  # friction columns' coefficients
    F_CAP,
    F_SF,  # static factor
    F_FAC,  # group factor
    F_AREA,
    I_SK,  # offsets in mi: signal kind, offset in mf, length
    I_SO,
    I_SL,
    I_TLM,  # torque loads: mass, signal
    I_TLS,
    I_CVM,  # curve loads: mass, table offset in mf, table length, scale signal
    I_CVO,
    I_CVL,
    I_CVS,
    I_ELP,  # elastic columns: pointers, mass indices
    I_ELI,
    I_DMM,  # dampers: mass
    I_TCP,  # converters: pump, turbine, table offset in mf, table length
    I_TCT,
    I_TCO,
    I_TCL,
    I_FRP,  # friction columns: pointers, mass indices
    I_FRI,
    I_FRS,  # friction: engagement signal, one-way clutch, group representative
    I_OWC,
    I_REP,
    _MODEL_HEADER,
) = range(41)

(
    S_K,  # active constraints (size of the band system)
    S_BW,  # band width
    S_LAM,  # offsets in si: lambda, G pointers, G row indices, active columns, position
    S_GP,
    S_GI,
    S_ACT,
    S_POS,
    S_S,  # offsets in sf: slip direction, G coefficients, band factor (row-major)
    S_GC,
    S_CB,
    W_F,  # offsets in the float workspace w
    W_M,
    W_MF,
    W_REL,
    W_KIN,
    W_B,
    W_MS,
    W_CNT,
    W_LEN,
    _STRUCT_HEADER,
) = range(20)


class _Buffers:
    """Segments of a float and an int buffer; the int buffer starts with a header."""

    def __init__(self, header: int) -> None:
        self.head = [0] * header
        self.f: list[FloatArray] = []
        self.i: list[IntArray] = []
        self.nf = 0
        self.ni = header

    def floats(self, slot: int, values: Any) -> int:
        a = np.asarray(values, dtype=np.float64).ravel()
        off = self.nf
        if slot >= 0:
            self.head[slot] = off
        self.f.append(a)
        self.nf += a.size
        return off

    def ints(self, slot: int, values: Any) -> int:
        a = np.asarray(values, dtype=np.int64).ravel()
        off = self.ni
        self.head[slot] = off
        self.i.append(a)
        self.ni += a.size
        return off

    def arrays(self) -> tuple[FloatArray, IntArray]:
        f = np.concatenate(self.f + [np.zeros(1)])
        i = np.concatenate([np.array(self.head, dtype=np.int64)] + self.i)
        return f, i


def _csr(m: Model, cols: IntArray | list[int]) -> tuple[IntArray, IntArray, FloatArray]:
    """SRM columns as sparse (pointers, row indices, coefficients)."""
    if len(cols) == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
    G = scipy.sparse.csc_array(m.A_sparse[:, [int(c) for c in cols]])
    G.sort_indices()
    return (G.indptr.astype(np.int64), G.indices.astype(np.int64), G.data.astype(np.float64))


def _signal(b: _Buffers, p: FloatArray) -> tuple[int, int, int]:
    """Store a packed signal's parameters in the float buffer: (kind, offset, length)."""
    kind = int(p[0])
    if kind == signals.TABLE:
        n = int(p[1])
        return kind, b.floats(-1, p[2 : 2 + 2 * n]), n
    return kind, b.floats(-1, p[1:]), len(p) - 1


def _tables(b: _Buffers, tabs: list[list[FloatArray]]) -> tuple[list[int], list[int]]:
    """Store tables (abscissae then values, same length) in the float buffer."""
    off: list[int] = []
    lens: list[int] = []
    for group in tabs:
        off.append(b.nf)
        lens.append(len(group[0]))
        for arr in group:
            b.floats(-1, arr)
    return off, lens


def pack_model(m: Model) -> tuple[FloatArray, IntArray]:
    """The model as (mf, mi) for the kernel."""
    b = _Buffers(_MODEL_HEADER)
    sigs = [_signal(b, p) for p in (*m.torque_sig, *m.curve_scale, *m.eng)]
    ntl, ncv, nf = len(m.torque_sig), len(m.curve_scale), len(m.eng)
    cv_off, cv_len = _tables(
        b, [[s, q] for s, q in zip(m.curve_speed, m.curve_torque, strict=True)]
    )
    tc_off, tc_len = _tables(
        b, [[i, la, k] for i, la, k in zip(m.tc_i, m.tc_lam, m.tc_K, strict=True)]
    )
    el_ptr, el_idx, el_coef = _csr(m, m.elastic)
    fr_ptr, fr_idx, fr_coef = _csr(m, m.fric)
    b.floats(F_J, m.J)
    b.floats(F_ELC, el_coef)
    b.floats(F_STIFF, m.stiffness)
    b.floats(F_DAMP, m.damping)
    b.floats(F_DMD, m.damper_d)
    b.floats(F_FRC, fr_coef)
    b.floats(F_CAP, m.cap)
    b.floats(F_SF, m.static_factor)
    b.floats(F_FAC, m.factor)
    b.floats(F_AREA, m.area)
    b.ints(I_SK, [s[0] for s in sigs])
    b.ints(I_SO, [s[1] for s in sigs])
    b.ints(I_SL, [s[2] for s in sigs])
    b.ints(I_TLM, m.torque_mass)
    b.ints(I_TLS, np.arange(ntl))
    b.ints(I_CVM, m.curve_mass)
    b.ints(I_CVO, cv_off)
    b.ints(I_CVL, cv_len)
    b.ints(I_CVS, ntl + np.arange(ncv))
    b.ints(I_ELP, el_ptr)
    b.ints(I_ELI, el_idx)
    b.ints(I_DMM, m.damper_mass)
    b.ints(I_TCP, m.tc_pump)
    b.ints(I_TCT, m.tc_turbine)
    b.ints(I_TCO, tc_off)
    b.ints(I_TCL, tc_len)
    b.ints(I_FRP, fr_ptr)
    b.ints(I_FRI, fr_idx)
    b.ints(I_FRS, ntl + ncv + np.arange(nf))
    b.ints(I_OWC, [k == "one_way_clutch" for k in m.fric_kind])
    b.ints(I_REP, m.rep)
    h = b.head
    h[H_N] = len(m.J)
    h[H_E] = len(m.stiffness)
    h[H_NF] = m.n_fric
    h[H_NTL] = len(m.torque_mass)
    h[H_NCV] = len(m.curve_mass)
    h[H_NDM] = len(m.damper_mass)
    h[H_NTC] = len(m.tc_pump)
    h[H_NCOLS] = len(m.srm.devices)
    h[H_GROUPS] = 1 if m.has_groups else 0
    return b.arrays()


def pack_structure(m: Model, st: Structure) -> tuple[FloatArray, IntArray]:
    """A structure as (sf, si) for the kernel; si's header also lays out the workspace."""
    f = st.factor
    pos = np.full(m.n_fric, -1, dtype=np.int64)
    for c, col in enumerate(f.active):
        if col < m.n_fric:
            pos[int(col)] = c
    cb = np.ascontiguousarray(f.cb, dtype=np.float64)
    k = int(f.active.size)
    b = _Buffers(_STRUCT_HEADER)
    b.ints(S_LAM, st.lam)
    b.ints(S_GP, f.g_ptr)
    b.ints(S_GI, f.g_idx)
    b.ints(S_ACT, f.active)
    b.ints(S_POS, pos)
    b.floats(S_S, st.s)
    b.floats(S_GC, f.g_coef)
    b.floats(S_CB, cb)
    n, e, nf = m.n, m.n_elastic, m.n_fric
    h = b.head
    h[S_K] = k
    h[S_BW] = cb.shape[0] - 1 if k else 0
    h[W_F] = 0
    h[W_M] = n
    h[W_MF] = n + k
    h[W_REL] = n + k + nf
    h[W_KIN] = n + k + nf + e
    h[W_B] = n + k + 2 * nf + e
    h[W_MS] = n + 2 * k + 2 * nf + e
    h[W_CNT] = n + 2 * k + 3 * nf + e
    h[W_LEN] = n + 2 * k + 4 * nf + e
    return b.arrays()


# --- kernel ------------------------------------------------------------------------------

_F = TypeVar("_F", bound=Callable[..., Any])


def _no_refcount(f: _F) -> _F:
    """njit without the runtime's reference counting, for the kernel's inner functions:
    they allocate nothing and only use the arrays they are given, which the caller holds.
    With it every array argument, and every array handed to an inlined helper with a
    loop, costs an atomic incref and decref per call: most of a right-hand side's time."""
    jit: Any = njit
    out: _F = jit(cache=True, _nrt=False)(f)
    return out


@njit(cache=True, inline="always")
def _interp2(x: float, buf: FloatArray, ox: int, of: int, n: int) -> float:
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


@njit(cache=True, inline="always")
def _interp(x: float, buf: FloatArray, o: int, n: int) -> float:
    """Piecewise linear in buf[o:o+n] -> buf[o+n:o+2n], held at the ends (as np.interp)."""
    return _interp2(x, buf, o, o + n, n)


@njit(cache=True, inline="always")
def _sig(k: int, t: float, mf: FloatArray, mi: IntArray) -> float:
    o = mi[mi[I_SO] + k]
    c = mi[mi[I_SK] + k]
    if c == 0:
        return float(mf[o])
    if c == 1:
        return _interp(t, mf, o, mi[mi[I_SL] + k])
    if c == 2:
        return float(mf[o + 2] if t >= mf[o] else mf[o + 1])
    return float(mf[o + 3] + mf[o] * math.sin(2.0 * math.pi * mf[o + 1] * t + mf[o + 2]))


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
def _capacity(mf: FloatArray, mi: IntArray, t: float, w: FloatArray, okin: int) -> None:
    """Kinetic capacities at t to w[okin:okin+nf]."""
    ocap, ofrs, oowc = mi[F_CAP], mi[I_FRS], mi[I_OWC]
    for i in range(mi[H_NF]):
        if mi[oowc + i] == 1:
            w[okin + i] = 0.0
        else:
            e = _sig(mi[ofrs + i], t, mf, mi)
            w[okin + i] = mf[ocap + i] * (e if e > 0.0 else 0.0)


@njit(cache=True, inline="always")
def _static(mf: FloatArray, mi: IntArray, w: FloatArray, okin: int, oms: int) -> None:
    """Static capacities to w[oms:] from the kinetic ones at w[okin:]."""
    osf, oowc = mi[F_SF], mi[I_OWC]
    for i in range(mi[H_NF]):
        w[oms + i] = np.inf if mi[oowc + i] == 1 else w[okin + i] * mf[osf + i]


@njit(cache=True, inline="always")
def _band_solve(sf: FloatArray, ocb: int, k: int, bw: int, w: FloatArray, ob: int, ox: int) -> None:
    """Solve L L^T x = b, L lower band Cholesky factor in scipy's layout L[i, j] =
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


@_no_refcount
def _moments(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
) -> tuple[float, float, float]:
    """F = M_(j) with slipping friction, M internal moments (17), Mf friction moments and
    the kinetic capacities, in the workspace w."""
    n = mi[H_N]
    oJ = mi[F_J]
    oF, oM, oMf, orel, okin, ob = si[W_F], si[W_M], si[W_MF], si[W_REL], si[W_KIN], si[W_B]
    for j in range(n):
        w[oF + j] = 0.0
    p_ext = 0.0
    otlm, otls = mi[I_TLM], mi[I_TLS]
    for q in range(mi[H_NTL]):
        j = mi[otlm + q]
        v = _sig(mi[otls + q], t, mf, mi)
        w[oF + j] += v
        p_ext += v * y[j]
    ocvm, ocvo, ocvl, ocvs = mi[I_CVM], mi[I_CVO], mi[I_CVL], mi[I_CVS]
    for q in range(mi[H_NCV]):
        j = mi[ocvm + q]
        v = _sig(mi[ocvs + q], t, mf, mi) * _interp(y[j], mf, mi[ocvo + q], mi[ocvl + q])
        w[oF + j] += v
        p_ext += v * y[j]
    p_diss = 0.0
    oelp, oeli, oelc, odamp = mi[I_ELP], mi[I_ELI], mi[F_ELC], mi[F_DAMP]
    for q in range(mi[H_E]):  # elastic moments (18) on the first link
        p0, p1 = mi[oelp + q], mi[oelp + q + 1]
        r = 0.0
        for p in range(p0, p1):
            r += mf[oelc + p] * y[mi[oeli + p]]
        w[orel + q] = r
        d = mf[odamp + q]
        mel = y[n + q] + d * r
        for p in range(p0, p1):
            w[oF + mi[oeli + p]] -= mf[oelc + p] * mel
        p_diss += d * r * r
    odmm, odmd = mi[I_DMM], mi[F_DMD]
    for q in range(mi[H_NDM]):
        j = mi[odmm + q]
        v = mf[odmd + q] * y[j]
        w[oF + j] -= v
        p_diss += v * y[j]
    p_conv = 0.0
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    for q in range(mi[H_NTC]):
        jp, jt = mi[otcp + q], mi[otct + q]
        wp, wt = y[jp], y[jt]
        mp, mt = _converter(wp, wt, mf, mi[otco + q], mi[otcl + q])
        w[oF + jp] -= mp
        w[oF + jt] += mt
        p_conv += mp * wp - mt * wt
    nf = mi[H_NF]
    if nf:
        _capacity(mf, mi, t, w, okin)
    olam, os_, ofrp, ofri, ofrc = si[S_LAM], si[S_S], mi[I_FRP], mi[I_FRI], mi[F_FRC]
    for i in range(nf):  # slipping friction (20)
        if si[olam + i] == 1:
            mfr = w[okin + i] * sf[os_ + i]
            w[oMf + i] = mfr
            if mfr != 0.0:
                for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
                    w[oF + mi[ofri + p]] -= mf[ofrc + p] * mfr
        else:
            w[oMf + i] = 0.0
    k = si[S_K]
    ogp, ogi, ogc = si[S_GP], si[S_GI], si[S_GC]
    for c in range(k):  # internal moments (17): a M = G^T J^-1 F
        acc = 0.0
        for p in range(si[ogp + c], si[ogp + c + 1]):
            j = si[ogi + p]
            acc += sf[ogc + p] * w[oF + j] / mf[oJ + j]
        w[ob + c] = acc
    if k:
        _band_solve(sf, si[S_CB], k, si[S_BW], w, ob, oM)
    return p_ext, p_diss, p_conv


@_no_refcount
def _rhs(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    dy: FloatArray,
) -> None:
    n, e, nf = mi[H_N], mi[H_E], mi[H_NF]
    p_ext, p_diss, p_conv = _moments(t, y, mf, mi, sf, si, w)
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
        dy[n + q] = mf[ostiff + q] * w[orel + q]
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    for i in range(nf):
        sl = 0.0
        for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
            sl += mf[ofrc + p] * y[mi[ofri + p]]
        dy[n + e + i] = w[oMf + i] * sl
    dy[-3] = p_ext
    dy[-2] = p_diss
    dy[-1] = p_conv


@_no_refcount
def _guards(
    t: float,
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
) -> bool:
    """Guards of (21)–(22), positive while the structure holds; returns whether a slipping,
    engaged device has no slip (its friction direction is undefined: resolve now)."""
    if mi[H_NF] == 0:
        return False
    if _any_locked(mi, si):
        _moments(t, y, mf, mi, sf, si, w)
    else:
        _capacity(mf, mi, t, w, si[W_KIN])
    return _guard_values(y, mf, mi, sf, si, w, g)


@njit(cache=True, inline="always")
def _any_locked(mi: IntArray, si: IntArray) -> bool:
    olam = si[S_LAM]
    for i in range(mi[H_NF]):
        if si[olam + i] == 0:
            return True
    return False


@_no_refcount
def _guard_values(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    g: FloatArray,
) -> bool:
    """_guards with the kinetic capacities (and, if any device is locked, the moments) at
    (t, y) in the workspace."""
    nf = mi[H_NF]
    olam, os_, opos = si[S_LAM], si[S_S], si[S_POS]
    okin, oms, oM = si[W_KIN], si[W_MS], si[W_M]
    _static(mf, mi, w, okin, oms)
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    resolve = False
    for i in range(nf):
        if si[olam + i] == 1:
            sl = 0.0
            for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
                sl += mf[ofrc + p] * y[mi[ofri + p]]
            g[i] = sf[os_ + i] * sl
            if w[oms + i] > 0.0 and g[i] <= 0.0:
                resolve = True
    orep, oowc = mi[I_REP], mi[I_OWC]
    for i in range(nf):
        w[okin + i] = 0.0
    for q in range(nf):  # summed static capacity of each parallel group
        w[okin + mi[orep + q]] += w[oms + q]
    for i in range(nf):
        if si[olam + i] == 0 and mi[orep + i] == i:
            total = w[oM + si[opos + i]]
            if mi[oowc + i] == 1:
                g[i] = -total
            else:
                cap = w[okin + i]
                v = abs(total) - cap * (1.0 + 1e-12)
                if cap <= 0.0 and v < 1.0:
                    v = 1.0
                g[i] = -v
    for i in range(nf):
        if si[olam + i] == 0 and mi[orep + i] != i:
            g[i] = g[mi[orep + i]]
    for i in range(nf):
        # a locked device already past its limit without a crossing (it started at the
        # limit, e.g. a one-way clutch locked with no moment): resolve now
        if si[olam + i] == 0 and g[i] < 0.0:
            resolve = True
    return resolve


@_no_refcount
def _row(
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
    """Output row r at (t, y)."""
    n, e, nf, ntc, ncols = mi[H_N], mi[H_E], mi[H_NF], mi[H_NTC], mi[H_NCOLS]
    _moments(t, y, mf, mi, sf, si, w)
    oM, oMf, okin, oms, ocnt = si[W_M], si[W_MF], si[W_KIN], si[W_MS], si[W_CNT]
    olam, oact = si[S_LAM], si[S_ACT]
    for j in range(n):
        out[r, j] = y[j]
    base = n
    for c in range(ncols):
        out[r, base + c] = 0.0
    for i in range(nf):
        out[r, base + i] = w[oMf + i]
    for c in range(si[S_K]):
        out[r, base + si[oact + c]] = w[oM + c]
    if nf and mi[H_GROUPS] == 1:
        _static(mf, mi, w, okin, oms)
        orep, ofac, opos = mi[I_REP], mi[F_FAC], si[S_POS]
        for i in range(nf):
            w[okin + i] = 0.0
            w[ocnt + i] = 0.0
        for q in range(nf):
            rq = mi[orep + q]
            w[okin + rq] += w[oms + q]
            w[ocnt + rq] += 1.0
        for i in range(nf):  # a locked group's moment is shared by static capacity
            ri = mi[orep + i]
            if si[olam + i] == 0 and w[ocnt + ri] > 1.0:
                kr = w[okin + ri]
                wt = w[oms + i] / kr if kr > 0.0 else 1.0 / w[ocnt + ri]
                out[r, base + i] = w[oM + si[opos + ri]] * wt / mf[ofac + i]
    for q in range(e):
        out[r, base + nf + (ncols - nf - e) + q] = y[n + q]
    base += ncols
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    for q in range(ntc):
        wp, wt = y[mi[otcp + q]], y[mi[otct + q]]
        mp, mt = _converter(wp, wt, mf, mi[otco + q], mi[otcl + q])
        out[r, base + q] = mp
        out[r, base + ntc + q] = mt
    base += 2 * ntc
    ofrp, ofri, ofrc, oarea = mi[I_FRP], mi[I_FRI], mi[F_FRC], mi[F_AREA]
    for i in range(nf):
        lam = si[olam + i]
        out[r, base + i] = float(lam)
        sl = 0.0
        for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
            sl += mf[ofrc + p] * y[mi[ofri + p]]
        pw = out[r, n + i] * sl if lam == 1 else 0.0
        wk = y[n + e + i]
        area = mf[oarea + i]
        if math.isfinite(area):
            pw /= area
            wk /= area
        out[r, base + nf + i] = pw
        out[r, base + 2 * nf + i] = wk


@njit(cache=True, inline="always")
def _dense(
    K: FloatArray, y0: FloatArray, h: float, x: float, bx: FloatArray, out: FloatArray
) -> None:
    """The step's dense output at the fraction x of the step; bx: scratch per stage."""
    for r in range(bx.size):
        bx[r] = RK_P[r, 0] * x + RK_P[r, 1] * x * x + RK_P[r, 2] * x**3 + RK_P[r, 3] * x**4
    for q in range(out.size):
        out[q] = 0.0
    for r in range(bx.size):
        b = bx[r]
        for q in range(out.size):
            out[q] += K[r, q] * b
    for q in range(out.size):
        out[q] = y0[q] + h * out[q]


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
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    grid: FloatArray,
    next_out: int,
    out: FloatArray,
    max_steps: int,
    K: FloatArray,
    y_old: FloatArray,
    g0: FloatArray,
    counters: IntArray,
) -> tuple[int, float, float, float, int]:
    """Step from t towards t_stop until a guard crosses zero, t_stop is reached, the
    structure must be resolved or max_steps are done. y and f are updated in place;
    after CROSSING they hold the end of the step and y_old, K describe the step.
    counters = [steps, rejected, nfev]. Returns (status, t, t_old, h, next_out)."""
    size = y.size
    nf = mi[H_NF]
    w = np.empty(si[W_LEN])
    g1 = np.empty(nf)
    ynew = np.empty(size)
    ytmp = np.empty(size)
    ytmp2 = np.empty(size)
    bx = np.empty(RK_P.shape[0])
    nstage = RK_B.size
    steps = 0
    _guards(t, y, mf, mi, sf, si, w, g0)
    while steps < max_steps:
        h = min(h, max_step)
        at_stop = t + h >= t_stop * (1.0 - 1e-13)
        if at_stop:
            h = t_stop - t
        # one Dormand–Prince step
        for q in range(size):
            K[0, q] = f[q]
        # the sums over the stages run in the stage order, vectorised over the state
        for sidx in range(1, nstage):
            for q in range(size):
                ytmp[q] = 0.0
            for r in range(sidx):
                a = RK_A[sidx, r]
                for q in range(size):
                    ytmp[q] += a * K[r, q]
            for q in range(size):
                ytmp[q] = y[q] + h * ytmp[q]
            _rhs(t + RK_C[sidx] * h, ytmp, mf, mi, sf, si, w, ytmp2)
            for q in range(size):
                K[sidx, q] = ytmp2[q]
        for q in range(size):
            ynew[q] = 0.0
        for r in range(nstage):
            a = RK_B[r]
            for q in range(size):
                ynew[q] += a * K[r, q]
        for q in range(size):
            ynew[q] = y[q] + h * ynew[q]
        t1 = t_stop if at_stop else t + h
        _rhs(t1, ynew, mf, mi, sf, si, w, ytmp2)
        for q in range(size):
            K[nstage, q] = ytmp2[q]
        counters[2] += nstage
        for q in range(size):
            ytmp[q] = 0.0
        for r in range(nstage + 1):
            a = RK_E[r]
            for q in range(size):
                ytmp[q] += a * K[r, q]
        err = 0.0
        for q in range(size):
            sc = atol + rtol * max(abs(y[q]), abs(ynew[q]))
            v = h * ytmp[q] / sc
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
        # the workspace holds the moments of the last stage, at (t1, ynew)
        resolve = _guard_values(ynew, mf, mi, sf, si, w, g1) if nf else False
        crossing = False
        for i in range(nf):
            # a guard falls to zero, or leaves zero downwards (a structure that starts at
            # its limit, e.g. a one-way clutch locked with no moment when a moment comes)
            if (g0[i] > 0.0 and g1[i] <= 0.0) or (g0[i] >= 0.0 and g1[i] < 0.0):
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
                _row(tg, y, mf, mi, sf, si, w, out, next_out)
            else:
                _dense(K, y_old, hh, (tg - t_old) / hh, bx, ytmp)
                _row(tg, ytmp, mf, mi, sf, si, w, out, next_out)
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


@njit(cache=True, nogil=True)
def guards(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> FloatArray:
    """The guards of (21)–(22) at (t, y), as ``_Run.guards`` of the plain path."""
    g = np.zeros(mi[H_NF])
    _guards(t, y, mf, mi, sf, si, np.empty(si[W_LEN]), g)
    return g


@njit(cache=True, nogil=True)
def locate(
    t0: float,
    t1: float,
    y0: FloatArray,
    K: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    i: int,
    xtol: float,
) -> float:
    """Earliest time in [t0, t1] where guard i falls to <= 0 on the step's dense output:
    bracketing regula falsi (Illinois); returns the right end, where the guard is <= 0."""
    w = np.empty(si[W_LEN])
    g = np.zeros(mi[H_NF])
    yt = np.empty(y0.size)
    bx = np.empty(RK_P.shape[0])
    h = t1 - t0

    def value(t: float) -> float:
        _dense(K, y0, h, (t - t0) / h, bx, yt)
        _guards(t, yt, mf, mi, sf, si, w, g)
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
