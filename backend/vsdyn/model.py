"""A valid scheme compiled for the kernel: the SRM, the packed buffers of every device
law (:mod:`vsdyn.layout`), and the factorised structures, one per vector λ."""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse

from vsdyn import signals
from vsdyn.devices import Damper, SpeedCurveLoad, TorqueConverter, TorqueLoad, eddy, friction, lossy
from vsdyn.devices import elastic as elastic_law
from vsdyn.layout import (
    F_AREA,
    F_CAP,
    F_DAMP,
    F_DMD,
    F_ELC,
    F_FRC,
    F_GAP,
    F_J,
    F_SF,
    F_STIFF,
    H_E,
    H_N,
    H_NCOLS,
    H_NCV,
    H_NDM,
    H_NERR,
    H_NF,
    H_NTC,
    H_NTL,
    I_CVL,
    I_CVM,
    I_CVO,
    I_CVS,
    I_DMM,
    I_ELI,
    I_ELP,
    I_FRI,
    I_FRP,
    I_FRS,
    I_KNS,
    I_LGA,
    I_LGS,
    I_OWC,
    I_SK,
    I_SL,
    I_SO,
    I_TCL,
    I_TCO,
    I_TCP,
    I_TCT,
    I_TLM,
    I_TLS,
    MODEL_HEADER,
    S_ACT,
    S_BW,
    S_C,
    S_CB,
    S_DEP,
    S_DNS,
    S_GC,
    S_GI,
    S_GP,
    S_HC,
    S_HLD,
    S_INV,
    S_INVF,
    S_K,
    S_LAM,
    S_ND,
    S_NI,
    S_POS,
    S_RD,
    S_S,
    STRUCT_HEADER,
    W_B,
    W_F,
    W_KIN,
    W_LEN,
    W_LGB,
    W_LGD,
    W_LGQ,
    W_M,
    W_MB,
    W_MD,
    W_MF,
    W_ML,
    W_MS,
    W_REL,
    W_SPL,
    Buffers,
    FloatArray,
    IntArray,
)
from vsdyn.scheme import Scheme
from vsdyn.structure import SMALL_SIZE, SRM, Factor, build_srm, columns, factorize


@dataclass
class Structure:
    """One structural state: λ per friction device (0 locked, 1 slipping), slip directions
    s (±1), its factor of (17) and its packed buffers (sf, si)."""

    lam: tuple[int, ...]
    s: tuple[int, ...]
    factor: Factor
    sf: FloatArray
    si: IntArray


@dataclass
class Model:
    scheme: Scheme
    srm: SRM
    J: FloatArray
    fric: list[int]  # SRM columns of friction devices (they come first)
    fric_kind: list[str]
    rigid: IntArray
    elastic: IntArray
    stiffness: FloatArray
    torque0: FloatArray
    area: FloatArray
    tc_ids: list[str]
    breakpoints: list[float]
    time_scales: tuple[tuple[float, float, float], ...]  # (start, stop, largest step)
    mf: FloatArray
    mi: IntArray
    A: Any  # the SRM for factorising: dense when small (scipy.sparse costs more there)
    # devices with a temperature: friction devices, then eddy current brakes
    thermal_ids: list[str] = field(default_factory=list)
    eddy_ids: list[str] = field(default_factory=list)  # eddy current brakes
    temperature0: FloatArray = field(default_factory=lambda: np.zeros(0))
    half_gap: FloatArray = field(default_factory=lambda: np.zeros(0))  # elastic; -1: no gap
    backlash: list[int] = field(default_factory=list)  # elastic devices with a gap
    triggers: list[int] = field(default_factory=list)  # friction devices with a trigger
    actuation: list[FloatArray] = field(default_factory=list)  # packed engagement signals
    lossy: list[int] = field(default_factory=list)  # SRM columns of the lossy gears
    _fric_T: Any = None
    _columns: Any = None  # the elastic and friction columns packed (reused by a batch)
    _factors: dict[tuple[int, ...], Factor] = field(default_factory=dict)
    _packed: dict[tuple[tuple[int, ...], tuple[int, ...]], Structure] = field(default_factory=dict)
    _used: set[tuple[int, ...]] = field(default_factory=set)

    @property
    def n(self) -> int:
        return len(self.J)

    @property
    def n_elastic(self) -> int:
        return len(self.elastic)

    @property
    def n_fric(self) -> int:
        return len(self.fric)

    @property
    def n_guards(self) -> int:
        """Guards: one per friction device, then per backlash device, per trigger, per
        lossy gear (its driving side)."""
        return self.n_fric + len(self.backlash) + len(self.triggers) + len(self.lossy)

    @property
    def n_err(self) -> int:
        """States in the error norm: speeds, elastic moments, temperatures."""
        return self.n + self.n_elastic + len(self.thermal_ids)

    @property
    def size(self) -> int:
        return self.n_err + self.n_fric + 3

    @property
    def structures(self) -> int:
        """Structural states (vectors λ) this model has run in."""
        return len(self._used)

    def device_name(self, i: int) -> str:
        return self.srm.devices[self.fric[i]]

    def slip(self, y: FloatArray) -> FloatArray:
        """Slip speed Δω = Σ A_jk ω_j of each friction device."""
        if self._fric_T is None:
            ft = self.A[:, : self.n_fric].T
            self._fric_T = (
                np.ascontiguousarray(ft)
                if isinstance(ft, np.ndarray)
                else (scipy.sparse.csr_array(ft))
            )
        return np.asarray(self._fric_T @ y[: self.n], dtype=np.float64)

    def structure(self, lam: tuple[int, ...], s: tuple[int, ...]) -> Structure:
        """The factorised equations (17) for states lam, packed; cached."""
        key = (lam, s)
        self._used.add(lam)
        st = self._packed.get(key)
        if st is None:
            f = self._factors.get(lam)
            if f is None:
                locked = [c for i, c in enumerate(self.fric) if lam[i] == 0]
                cols = np.array(list(self.rigid) + locked, dtype=np.int64)
                f = self._factors[lam] = factorize(self.A, self.J, cols)
            sf, si = _pack_structure(self, f, lam, s)
            st = self._packed[key] = Structure(lam, s, f, sf, si)
        return st


# The factorised structures of small schemes, shared by every model of the same SRM and
# inertias in this process (they depend on nothing else): a scheme run again, or a slider
# or study varying anything but a ratio or an inertia, factorises each structure once.
STRUCTURE_CACHE_SCHEMES = 64
_STRUCTURES: OrderedDict[bytes, tuple[dict[Any, Factor], dict[Any, Structure]]] = OrderedDict()


def _structures_of(srm: SRM, J: FloatArray) -> tuple[dict[Any, Factor], dict[Any, Structure]]:
    # the kinds too: a packed structure knows its one-way clutches (S_HLD)
    head = repr((srm.A.shape, tuple(srm.groups), tuple(srm.kinds))).encode()
    key = b"|".join((head, srm.A.tobytes(), J.tobytes()))
    hit = _STRUCTURES.get(key)
    if hit is None:
        hit = _STRUCTURES[key] = ({}, {})
        while len(_STRUCTURES) > STRUCTURE_CACHE_SCHEMES:
            _STRUCTURES.popitem(last=False)
    else:
        _STRUCTURES.move_to_end(key)
    return hit


def _names(srm: SRM, tc_ids: list[str], th_ids: list[str], eb_ids: list[str]) -> list[str]:
    fric = [d for d, g in zip(srm.devices, srm.groups, strict=True) if g == "friction"]
    roads = [d for d, k in zip(srm.devices, srm.kinds, strict=True) if k == "road_load"]
    return (
        [f"omega.{m}" for m in srm.masses]
        + [f"torque.{d}" for d in srm.devices]
        + [f"torque.{d}" for d in tc_ids]
        + [f"torque.{d}.turbine" for d in tc_ids]
        + [f"lambda.{d}" for d in fric]
        + [f"power.{d}" for d in fric]
        + [f"work.{d}" for d in fric]
        + [f"temperature.{d}" for d in th_ids]
        + [f"torque.{d}.total" for d in roads]
        + [f"torque.{d}" for d in eb_ids]
    )


def series_names(model: Model) -> list[str]:
    """Result series in their order (SCHEME-FORMAT "Results"); the kernel's row layout."""
    return _names(model.srm, model.tc_ids, model.thermal_ids, model.eddy_ids)


def names_of(scheme: Scheme) -> list[str]:
    """The series of a valid scheme, from its SRM alone."""
    tcs = [d.id for d in scheme.devices if isinstance(d, TorqueConverter)]
    ebs = [d for d in scheme.devices if isinstance(d, eddy.EddyCurrentBrake)]
    srm = build_srm(scheme)
    dev: dict[str, Any] = {d.id: d for d in lossy.expand(scheme.devices)}
    th = [k for k, g in zip(srm.devices, srm.groups, strict=True) if g == "friction"]
    heated = [k for k in th if dev[k].thermal()] + [d.id for d in ebs if d.thermal()]
    return _names(srm, tcs, heated, [d.id for d in ebs])


# --- packing --------------------------------------------------------------------------------


def _csc(A: Any, cols: list[int] | IntArray) -> tuple[IntArray, IntArray, FloatArray]:
    """SRM columns as sparse (pointers, row indices, coefficients)."""
    if len(cols) == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
    return columns(A[:, [int(c) for c in cols]])


def _signal(b: Buffers, p: FloatArray) -> tuple[int, int, int]:
    """A packed signal's parameters into the float buffer: (kind, offset, table length)."""
    kind = int(p[0])
    if kind == signals.TABLE:
        n = int(p[1])
        return kind, b.floats(-1, p[2 : 2 + 2 * n]), n
    return kind, b.floats(-1, p[1:]), 0


def _tables(b: Buffers, tabs: list[list[list[float]]]) -> tuple[list[int], list[int]]:
    """Tables (abscissae, then values of the same length) into the float buffer."""
    off: list[int] = []
    lens: list[int] = []
    for group in tabs:
        off.append(b.nf)
        lens.append(len(group[0]))
        for arr in group:
            b.floats(-1, arr)
    return off, lens


def compile_model(scheme: Scheme, srm: SRM | None = None, reuse: Model | None = None) -> Model:
    """The kernel's model of a valid scheme (validate it first; its SRM if built).
    ``reuse``: a model of the same topology (a study's base) whose packed columns and
    factorised structures are shared when the SRM (and for the factors the inertias) are
    equal, so a batch of variants factorises each structure once."""
    srm = srm or build_srm(scheme)
    same = (
        reuse is not None
        and reuse.srm.masses == srm.masses
        and reuse.srm.devices == srm.devices
        and reuse.srm.kinds == srm.kinds
        and np.array_equal(reuse.srm.A, srm.A)
    )
    index = {m: j for j, m in enumerate(srm.masses)}
    dev = {d.id: d for d in lossy.expand(scheme.devices)}
    cols = range(len(srm.devices))
    fric = [c for c in cols if srm.groups[c] == "friction"]
    rigid = [c for c in cols if srm.groups[c] == "rigid"]
    elastic = [c for c in cols if srm.groups[c] == "elastic"]
    fd: list[Any] = [dev[srm.devices[c]] for c in fric]
    ed: list[Any] = [dev[srm.devices[c]] for c in elastic]
    dampers = [d for d in scheme.devices if isinstance(d, Damper)]
    tcs = [d for d in scheme.devices if isinstance(d, TorqueConverter)]
    ebs = [d for d in scheme.devices if isinstance(d, eddy.EddyCurrentBrake)]
    tl = [ld for ld in scheme.loads if isinstance(ld, TorqueLoad)]
    cl = [ld for ld in scheme.loads if isinstance(ld, SpeedCurveLoad)]
    if same and reuse is not None:
        A = reuse.A
    else:
        A = srm.A if srm.A.size <= SMALL_SIZE else srm.sparse()
    t_end = float(scheme.simulation.t_end)

    load_sigs = [signals.pack(ld.torque) for ld in tl] + [signals.pack(ld.scale) for ld in cl]
    eng = [signals.pack(d.actuation()) for d in fd]
    exc = [signals.pack(d.excitation) for d in ebs]
    bps: set[float] = set()
    for p in load_sigs + exc:
        bps.update(signals.breakpoints(p, t_end))
    for d, p in zip(fd, eng, strict=True):
        if getattr(d, "trigger", None) is None:  # a triggered one's come when it fires
            bps.update(signals.breakpoints(p, t_end, engagement=True))
    # the step bounds of the sines, each while it runs ([start, stop), both breakpoints); a
    # triggered engagement's runs from its trigger: its bound holds all the time
    triggered = [False] * len(load_sigs) + [getattr(d, "trigger", None) is not None for d in fd]
    triggered += [False] * len(exc)
    scales: list[tuple[float, float, float]] = []
    for p, trig in zip(load_sigs + eng + exc, triggered, strict=True):
        sc = signals.time_scale(p)
        if math.isfinite(sc):
            scales.append((-math.inf, math.inf, sc) if trig else (*signals.window(p), sc))

    b = Buffers(MODEL_HEADER)
    sigs = [_signal(b, p) for p in load_sigs + eng + exc]
    cv_off, cv_len = _tables(b, [[ld.speed, ld.torque] for ld in cl])
    tc_off, tc_len = _tables(b, [[d.speed_ratio, d.pump_coefficient, d.torque_ratio] for d in tcs])
    if same and reuse is not None and reuse._columns is not None:
        columns = reuse._columns
    else:
        columns = (_csc(A, elastic), _csc(A, fric))
    (el_ptr, el_idx, el_coef), (fr_ptr, fr_idx, fr_coef) = columns
    J = srm.inertia.copy()
    area = np.array([getattr(d, "friction_area", None) or np.nan for d in fd], dtype=float)
    stiffness = np.array([d.stiffness for d in ed], dtype=float)
    b.floats(F_J, J)
    b.floats(F_ELC, el_coef)
    b.floats(F_STIFF, stiffness)
    b.floats(F_DAMP, [d.damping for d in ed])
    b.floats(F_DMD, [d.damping for d in dampers])
    b.floats(F_FRC, fr_coef)
    b.floats(F_CAP, [d.base_moment() for d in fd])
    b.floats(F_SF, [d.static_multiplier() for d in fd])
    b.floats(F_AREA, area)
    b.ints(I_SK, [s[0] for s in sigs])
    b.ints(I_SO, [s[1] for s in sigs])
    b.ints(I_SL, [s[2] for s in sigs])
    b.ints(I_TLM, [index[ld.mass] for ld in tl])
    b.ints(I_TLS, np.arange(len(tl)))
    b.ints(I_CVM, [index[ld.mass] for ld in cl])
    b.ints(I_CVO, cv_off)
    b.ints(I_CVL, cv_len)
    b.ints(I_CVS, len(tl) + np.arange(len(cl)))
    b.ints(I_ELP, el_ptr)
    b.ints(I_ELI, el_idx)
    b.ints(I_DMM, [index[d.links[0]] for d in dampers])
    b.ints(I_TCP, [index[d.links[0]] for d in tcs])
    b.ints(I_TCT, [index[d.links[1]] for d in tcs])
    b.ints(I_TCO, tc_off)
    b.ints(I_TCL, tc_len)
    b.ints(I_FRP, fr_ptr)
    b.ints(I_FRI, fr_idx)
    b.ints(I_FRS, len(tl) + len(cl) + np.arange(len(fd)))
    b.ints(I_OWC, [d.kind == "one_way_clutch" for d in fd])
    thermal = friction.pack(b, fd, len(J) + len(elastic))
    first_eb = len(tl) + len(cl) + len(fd)  # their signals follow the engagements
    eb_signals = list(range(first_eb, first_eb + len(ebs)))
    eb_heated = eddy.pack(b, ebs, index, eb_signals, len(J) + len(elastic) + len(thermal))
    friction.pack_roads(b, fd, index)
    friction.pack_wheels(b, fd, index)
    backlash = elastic_law.pack(b, ed, len(fric))
    heated_ids = [fd[i].id for i in thermal] + [ebs[k].id for k in eb_heated]
    triggers = friction.pack_triggers(b, fd, _trigger_terms(srm, fric, elastic, heated_ids))
    gears = [d for d in scheme.devices if isinstance(d, lossy.LossyGear | lossy.LossyDifferential)]
    lossy.pack(b, gears, [fd_.id for fd_ in fd], srm.devices, index)
    b.ints(I_KNS, [-1] * (len(cl) + len(tcs) + len(fd)))  # tables' held pieces (the stepper's)
    h = b.head
    h[H_N] = len(J)
    h[H_E] = len(elastic)
    h[H_NF] = len(fric)
    h[H_NTL] = len(tl)
    h[H_NCV] = len(cl)
    h[H_NDM] = len(dampers)
    h[H_NTC] = len(tcs)
    h[H_NCOLS] = len(srm.devices)
    h[H_NERR] = len(J) + len(elastic) + len(heated_ids)
    mf, mi = b.arrays()
    shared: dict[str, Any] = {"_columns": columns}
    if same and reuse is not None:  # the factors of (17) depend on the SRM and inertias only
        shared["_fric_T"] = reuse._fric_T
        if np.array_equal(reuse.J, J):
            shared.update(_factors=reuse._factors, _packed=reuse._packed)
    if "_factors" not in shared and srm.A.size <= SMALL_SIZE:
        factors, packed = _structures_of(srm, J)
        shared.update(_factors=factors, _packed=packed)
    return Model(
        scheme=scheme,
        srm=srm,
        J=J,
        fric=fric,
        fric_kind=[d.kind for d in fd],
        rigid=np.array(rigid, dtype=np.int64),
        elastic=np.array(elastic, dtype=np.int64),
        stiffness=stiffness,
        torque0=np.array([d.torque0 for d in ed], dtype=float),
        area=area,
        tc_ids=[d.id for d in tcs],
        breakpoints=sorted(bps),
        time_scales=tuple(scales),
        mf=mf,
        mi=mi,
        A=A,
        thermal_ids=heated_ids,
        eddy_ids=[d.id for d in ebs],
        temperature0=np.array(
            [fd[i].t_start() for i in thermal] + [ebs[k].t_start() for k in eb_heated], dtype=float
        ),
        half_gap=np.array([mf[mi[F_GAP] + q] for q in range(len(ed))], dtype=float),
        backlash=backlash,
        triggers=triggers,
        lossy=[srm.devices.index(g.id) for g in gears],
        actuation=eng,
        **shared,
    )


def _trigger_terms(srm: SRM, fric: list[int], elastic: list[int], heated: list[str]) -> Any:
    """A trigger's series name -> (state index, coefficient) pairs (a slip from its SRM
    column); ``heated``: the devices with a temperature, in the order of their states."""
    names = ([srm.devices[c] for c in fric], [srm.devices[c] for c in elastic], heated)

    def terms(name: str) -> list[tuple[int, float]]:
        out: list[tuple[int, float]] = []
        for k, c in friction.trigger_terms(name, srm.masses, *names) or []:
            if k < 0:
                col = fric[-1 - k]
                out += [(int(j), c * float(srm.A[j, col])) for j in np.flatnonzero(srm.A[:, col])]
            else:
                out.append((k, c))
        return out

    return terms


def _held(m: Model, f: Factor, lam: tuple[int, ...]) -> tuple[IntArray, FloatArray]:
    """Slipping or free friction devices whose column the locked set implies (G_d = G_B c,
    on at least one friction row of the basis): their slip stays zero whatever the motion,
    so the slip is no guard. They lock, or stay as they are, by the moment they would carry
    if they locked (:func:`vsdyn.devices.friction.held_moment`, ``held_margin``). Returns
    the index of each (-1: not held) and their c, k per held device."""
    nfr, k = m.n_fric, int(f.basis.size)
    held = np.full(nfr, -1, dtype=np.int64)
    cand = [i for i in range(nfr) if lam[i] == 1]
    if k == 0 or not cand:
        return held, np.zeros(0)
    G = np.asarray(f.G.toarray() if hasattr(f.G, "toarray") else f.G, dtype=np.float64)
    cols = m.A[:, [m.fric[i] for i in cand]]
    a = np.asarray(cols.toarray() if hasattr(cols, "toarray") else cols, dtype=np.float64)
    c_all = np.asarray(np.linalg.lstsq(G, a, rcond=None)[0], dtype=np.float64)
    friction_row = np.asarray(f.basis) < nfr
    cs: list[FloatArray] = []
    for q, i in enumerate(cand):
        c = c_all[:, q]
        c[np.abs(c) < 1e-12 * max(1.0, float(np.abs(c).max(initial=0.0)))] = 0.0
        implied = np.linalg.norm(G @ c - a[:, q]) <= 1e-9 * np.linalg.norm(a[:, q])
        if implied and np.any(c[friction_row]):
            held[i] = len(cs)
            cs.append(c)
    return held, (np.concatenate(cs) if cs else np.zeros(0))


# (17) as one dense product R M_(j) when R (k x n) has at most this many entries: for a
# gearbox it is 4x faster than the two band substitutions, whose steps wait on each other
DENSE_SIZE = 2048
DENSE_COND = 1e8  # ... and a's condition number at most this (R's rounding grows with it)


def _dense_operator(f: Factor, J: FloatArray) -> FloatArray | None:
    """R = a^-1 G^T J^-1 of a small, well-conditioned set (mu = R M_(j) solves (17)), or
    None."""
    k = int(f.basis.size)
    if k == 0 or k * J.size > DENSE_SIZE or not isinstance(f.G, np.ndarray):
        return None
    GJ = f.G / J[:, None]
    if np.linalg.cond(f.G.T @ GJ) > DENSE_COND:
        return None
    R: FloatArray = np.ascontiguousarray(f.solve(GJ.T), dtype=np.float64)
    return R


def _pack_structure(
    m: Model, f: Factor, lam: tuple[int, ...], s: tuple[int, ...]
) -> tuple[FloatArray, IntArray]:
    """A structure as (sf, si); si's header also lays out the kernel's workspace."""
    nfr = m.n_fric
    pos = np.full(nfr, -1, dtype=np.int64)
    for c, col in enumerate(f.basis):
        if col < nfr:
            pos[int(col)] = c
    for d, col in enumerate(f.dependent):
        pos[int(col)] = -2 - d
    inv_f = [int(f.basis[r]) if f.basis[r] < nfr else -1 for r in f.involved]
    cb = np.ascontiguousarray(f.cb, dtype=np.float64)
    k, nd, ni = int(f.basis.size), int(f.dependent.size), int(f.involved.size)
    b = Buffers(STRUCT_HEADER)
    b.ints(S_LAM, lam)
    b.ints(S_GP, f.g_ptr)
    b.ints(S_GI, f.g_idx)
    b.ints(S_ACT, f.basis)
    b.ints(S_POS, pos)
    b.ints(S_DEP, f.dependent)
    b.ints(S_INV, f.involved)
    b.ints(S_INVF, inv_f)
    b.floats(S_S, s)
    b.floats(S_GC, f.g_coef)
    b.floats(S_CB, cb)
    b.floats(S_C, f.C)
    held, hc = _held(m, f, lam)
    b.ints(S_HLD, held)
    b.floats(S_HC, hc)
    R = _dense_operator(f, m.J)
    b.floats(S_RD, R if R is not None else np.zeros(0))
    nlg = len(m.lossy)
    a_mass = np.array([int(m.mi[int(m.mi[I_LGA]) + q]) for q in range(nlg)], dtype=np.int64)
    s_mass = np.array([int(m.mi[int(m.mi[I_LGS]) + q]) for q in range(nlg)], dtype=np.int64)
    lossy.pack_structure(
        b, nlg, f.basis, np.array(m.lossy, dtype=np.int64), a_mass, s_mass, f.G, m.J, f.solve
    )
    n, e = m.n, m.n_elastic
    h = b.head
    h[S_K] = k
    h[S_BW] = cb.shape[0] - 1 if k else 0
    h[S_DNS] = int(R is not None)
    h[S_ND] = nd
    h[S_NI] = ni
    sizes = [
        (W_F, n),
        (W_M, k),
        (W_MF, nfr),
        (W_REL, e),
        (W_KIN, nfr),
        (W_B, k),
        (W_MS, nfr),
        (W_ML, nfr),
        (W_MB, k),
        (W_MD, nd),
        (W_SPL, ni * ni + ni),
        (W_LGD, nlg),
        (W_LGB, nlg),
        (W_LGQ, nlg * nlg + nlg),
    ]
    off = 0
    for slot, size in sizes:
        h[slot] = off
        off += size
    h[W_LEN] = off + 1
    return b.arrays()
