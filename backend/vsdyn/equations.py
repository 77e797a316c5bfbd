"""Equations of one structural state: moments M_(j), internal moments (17), motion (19).

A :class:`Model` is the scheme compiled to arrays. A :class:`Structure` is one vector
of clutch states λ (0 locked, 1 slipping) with slip directions; its factorisation of
the matrix a (16) is computed once and reused until λ changes (the paper's "SIMQB").

State vector y = [ω (masses) | M_Y (elastic devices) | W_F (friction work per friction
device) | W_ext, W_diss, W_conv (work of external moments, damping losses, converter loss)].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NoReturn

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph
from numpy.typing import NDArray

from vsdyn import signals
from vsdyn.scheme import Scheme, SpeedCurveLoad, TorqueConverter, TorqueLoad
from vsdyn.structure import SRM, build_srm, dependent_columns

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

INF = float("inf")
# a structure with at most SMALL_K locked devices and n * k <= SMALL_SIZE is factorised densely
SMALL_K = 64
SMALL_SIZE = 40_000


class SimulationError(RuntimeError):
    """A run cannot go on; the message names the devices and the time."""


@dataclass
class Factor:
    """The factorised matrix a (16) of one set of locked devices ("SIMQB").

    The columns are ordered by reverse Cuthill–McKee so that a is banded; ``cb`` is its
    lower band Cholesky factor (scipy's layout), ``g_*`` the sparse columns of G = A_active.
    A chain of N masses then costs O(N) per right-hand side, not O(N^2).
    """

    active: IntArray  # SRM columns that act as rigid constraints, in solve order
    G: Any  # n x k: scipy.sparse.csc_array, or a dense array for a small structure
    cb: FloatArray  # (bw + 1) x k
    g_ptr: IntArray
    g_idx: IntArray
    g_coef: FloatArray
    _dense: Any = None
    _inv: FloatArray | None = None

    @property
    def Gd(self) -> Any:
        """G for products in numpy: dense while small (faster there), else sparse."""
        if self._dense is None:
            self._dense = (
                self.G.toarray() if self.G.shape[0] * self.G.shape[1] <= 40_000 else self.G
            )
        return self._dense

    def solve(self, rhs: FloatArray) -> FloatArray:
        k = self.active.size
        if k == 0:
            return np.zeros(0)
        if k <= SMALL_K:  # a^-1 from the factor, once: a product is cheaper than a call
            if self._inv is None:
                self._inv = scipy.linalg.cho_solve_banded((self.cb, True), np.eye(k))
            small: FloatArray = self._inv @ rhs
            return small
        out: FloatArray = scipy.linalg.cho_solve_banded((self.cb, True), rhs)
        return out


@dataclass
class Structure:
    """One structural state: λ per friction device and the slip direction s (±1)."""

    lam: tuple[int, ...]
    s: tuple[int, ...]
    factor: Factor

    @property
    def active(self) -> IntArray:
        return self.factor.active


@dataclass
class Model:
    scheme: Scheme
    srm: SRM
    J: FloatArray
    A: FloatArray
    fric: list[int]  # SRM columns of friction devices (they come first)
    fric_kind: list[str]
    cap: FloatArray
    static_factor: FloatArray
    area: FloatArray  # friction area, nan where not given
    eng: list[FloatArray]  # packed engagement signals
    rigid: IntArray
    elastic: IntArray
    stiffness: FloatArray
    damping: FloatArray
    torque0: FloatArray
    damper_mass: IntArray
    damper_d: FloatArray
    torque_mass: IntArray
    torque_sig: list[FloatArray]
    curve_mass: IntArray
    curve_speed: list[FloatArray]
    curve_torque: list[FloatArray]
    curve_scale: list[FloatArray]
    tc_ids: list[str]
    tc_pump: IntArray
    tc_turbine: IntArray
    tc_i: list[FloatArray]
    tc_lam: list[FloatArray]
    tc_K: list[FloatArray]
    breakpoints: list[float]
    # parallel friction devices (proportional SRM columns, e.g. two brakes on one mass) act
    # as one: rep[i] is the group's first device, column_i = factor[i] * column_rep
    rep: list[int] = field(default_factory=list)
    factor: FloatArray = field(default_factory=lambda: np.zeros(0))
    _members: list[list[int]] = field(default_factory=list)
    _cols: dict[tuple[int, ...], Any] = field(default_factory=dict)
    _sparse: dict[str, Any] = field(default_factory=dict)
    _cache: dict[tuple[int, ...], Factor] = field(default_factory=dict)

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
    def size(self) -> int:
        return self.n + self.n_elastic + self.n_fric + 3

    def ids(self, cols: IntArray | list[int]) -> list[str]:
        return [self.srm.devices[int(c)] for c in cols]

    # --- structure ----------------------------------------------------------------

    def structure(self, lam: tuple[int, ...], s: tuple[int, ...]) -> Structure:
        """The factorised equations (17) for clutch states lam; cached per lam."""
        if lam not in self._cache:
            locked = [c for i, c in enumerate(self.fric) if lam[i] == 0 and self.rep[i] == i]
            self._cache[lam] = self._factor(np.array(locked + list(self.rigid), dtype=np.int64))
        return Structure(lam=lam, s=s, factor=self._cache[lam])

    def _factor(self, cols: IntArray) -> Factor:
        if 0 < cols.size <= SMALL_K and self.n * cols.size <= SMALL_SIZE:
            return self._factor_small(cols)
        G = scipy.sparse.csc_array(self.A_sparse[:, cols])
        if cols.size:
            a = (G.T @ scipy.sparse.diags_array(1.0 / self.J) @ G).tocsr()  # a_ik (16)
            order = scipy.sparse.csgraph.reverse_cuthill_mckee(a, symmetric_mode=True)
            cols, G = cols[order], G[:, order]
            a = a[order][:, order].tocoo()
            low = a.row >= a.col
            cb = self._band_cholesky(cols, a.row[low], a.col[low], a.data[low])
        else:
            cb = np.zeros((1, 0))
        G = scipy.sparse.csc_array(G)
        G.sort_indices()
        return Factor(
            active=cols,
            G=G,
            cb=cb,
            g_ptr=G.indptr.astype(np.int64),
            g_idx=G.indices.astype(np.int64),
            g_coef=G.data.astype(np.float64),
        )

    def _factor_small(self, cols: IntArray) -> Factor:
        """As _factor for a few locked devices: dense algebra, no reordering."""
        G = self.A[:, cols]
        a = G.T @ (G / self.J[:, None])  # a_ik (16)
        k = cols.size
        ii, jj = np.nonzero(np.tril(a))
        cb = self._band_cholesky(cols, ii, jj, a[ii, jj])
        cj, rj = np.nonzero(G.T)  # column-major: pointers, rows, coefficients
        ptr = np.searchsorted(cj, np.arange(k + 1)).astype(np.int64)
        return Factor(
            active=cols,
            G=G,
            cb=cb,
            g_ptr=ptr,
            g_idx=rj.astype(np.int64),
            g_coef=G.T[cj, rj].astype(np.float64),
            _dense=G,
        )

    def _band_cholesky(
        self, cols: IntArray, rows: IntArray, cs: IntArray, values: FloatArray
    ) -> FloatArray:
        """Lower band Cholesky factor of a from its lower-triangle entries (row, col, value);
        a tiny pivot means the locked devices are dependent: an error naming them."""
        bw = int(np.max(rows - cs, initial=0))
        ab = np.zeros((bw + 1, cols.size))
        ab[rows - cs, cs] = values
        try:
            cb: FloatArray = scipy.linalg.cholesky_banded(ab, lower=True)
            ok = bool(np.all(np.isfinite(cb))) and _well_conditioned(cb[0])
        except np.linalg.LinAlgError:
            ok = False
        if not ok:
            self._tie_up(cols)
        return cb

    def _tie_up(self, cols: IntArray) -> NoReturn:
        groups = dependent_columns(self.A[:, cols])
        names = sorted({self.srm.devices[int(cols[c])] for g in groups for c in g})
        raise SimulationError(
            "locked devices "
            + ", ".join(names or self.ids(cols))
            + " over-constrain the scheme (their constraints are linearly dependent,"
            " a tie-up): the internal moments (17) are not determined"
        )

    # --- moments ------------------------------------------------------------------

    def static_capacity(self, t: float) -> FloatArray:
        """Static friction capacity of each friction device now (inf for one-way clutches)."""
        out = np.empty(self.n_fric)
        for i, kind in enumerate(self.fric_kind):
            if kind == "one_way_clutch":
                out[i] = INF
            else:
                out[i] = self.cap[i] * max(signals.value(self.eng[i], t), 0.0)
        return out * self.static_factor

    def kinetic_capacity(self, t: float) -> FloatArray:
        out = np.zeros(self.n_fric)
        for i, kind in enumerate(self.fric_kind):
            if kind != "one_way_clutch":
                out[i] = self.cap[i] * max(signals.value(self.eng[i], t), 0.0)
        return out

    def moments(
        self, t: float, y: FloatArray, st: Structure
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(F, M_active, M_friction, rel_elastic, powers) at (t, y).

        F is M_(j) of (19) including slipping friction; powers = [P_ext, P_diss, P_conv].
        """
        n, e = self.n, self.n_elastic
        omega = y[:n]
        MY = y[n : n + e]
        F = np.zeros(n)
        p_ext = 0.0
        for j, sig in zip(self.torque_mass, self.torque_sig, strict=True):
            m = signals.value(sig, t)
            F[j] += m
            p_ext += m * omega[j]
        for j, sp, tq, sc in zip(
            self.curve_mass, self.curve_speed, self.curve_torque, self.curve_scale, strict=True
        ):
            m = signals.value(sc, t) * float(np.interp(omega[j], sp, tq))
            F[j] += m
            p_ext += m * omega[j]
        # elastic moments (18): M = M_Y + d * relative speed, on the first link
        A_el = self.A_el
        rel = A_el.T @ omega
        Mel = MY + self.damping * rel
        F -= A_el @ Mel
        p_diss = float(np.sum(self.damping * rel * rel))
        if self.damper_mass.size:
            md = self.damper_d * omega[self.damper_mass]
            np.subtract.at(F, self.damper_mass, md)
            p_diss += float(np.sum(md * omega[self.damper_mass]))
        p_conv = 0.0
        for k in range(len(self.tc_ids)):
            mp, mt = converter_moments(
                omega[self.tc_pump[k]],
                omega[self.tc_turbine[k]],
                self.tc_i[k],
                self.tc_lam[k],
                self.tc_K[k],
            )
            F[self.tc_pump[k]] -= mp
            F[self.tc_turbine[k]] += mt
            p_conv += mp * omega[self.tc_pump[k]] - mt * omega[self.tc_turbine[k]]
        # slipping friction (20): M_F = capacity * engagement * s on the first link
        Mf = np.zeros(self.n_fric)
        if self.n_fric:
            kin = self.kinetic_capacity(t)
            slipping = np.array(st.lam) == 1
            Mf[slipping] = kin[slipping] * np.array(st.s)[slipping]
            F -= self.A_fric @ Mf
        # internal moments (17): a M = G^T J^-1 F with the cached factor of a
        M = st.factor.solve(st.factor.Gd.T @ (F / self.J))
        return F, M, Mf, rel, np.array([p_ext, p_diss, p_conv])

    def rhs(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        """dy/dt: (19), (18), friction work, energy accumulators."""
        n, e = self.n, self.n_elastic
        F, M, Mf, rel, powers = self.moments(t, y, st)
        dy = np.empty(self.size)
        dy[:n] = (F - st.factor.Gd @ M) / self.J  # (19)
        dy[n : n + e] = self.stiffness * rel
        if self.n_fric:
            slip = self.A_fric.T @ y[:n]
            dy[n + e : n + e + self.n_fric] = Mf * slip
        dy[-3:] = powers
        return dy

    def slip(self, y: FloatArray) -> FloatArray:
        """Slip speed Δω = Σ A_jk ω_j of each friction device."""
        out: FloatArray = self.A_fric.T @ y[: self.n]
        return out

    def _columns(self, cols: IntArray | list[int]) -> Any:
        """Columns of A for products: dense while small, else sparse (cached)."""
        key = tuple(int(c) for c in cols)
        if key not in self._cols:
            if self.n * len(key) <= 40_000:
                self._cols[key] = self.A[:, list(key)]
            else:
                self._cols[key] = self.A_sparse[:, list(key)]
        return self._cols[key]

    @property
    def A_sparse(self) -> Any:
        """The SRM as a sparse matrix (CSC), for large schemes."""
        if "sparse" not in self._sparse:
            self._sparse["sparse"] = scipy.sparse.csc_array(self.A)
        return self._sparse["sparse"]

    @property
    def A_el(self) -> Any:
        if "el" not in self._sparse:
            self._sparse["el"] = self._columns(self.elastic)
        return self._sparse["el"]

    @property
    def A_fric(self) -> Any:
        if "fric" not in self._sparse:
            self._sparse["fric"] = self._columns(self.fric)
        return self._sparse["fric"]

    @property
    def has_groups(self) -> bool:
        return any(r != i for i, r in enumerate(self.rep))

    def group(self, i: int) -> list[int]:
        """The friction devices acting in parallel with device i (itself included)."""
        if len(self._members) != self.n_fric:
            self._members = [[] for _ in range(self.n_fric)]
            for k, r in enumerate(self.rep):
                self._members[r].append(k)
        return self._members[self.rep[i]]

    def device_moments(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        """Moment on the first link of every SRM column: internal (17), friction (20), M_Y.

        A locked group of parallel devices carries one internal moment; it is shared in
        proportion to the members' static capacities (the split is statically indeterminate).
        """
        _, M, Mf, _, _ = self.moments(t, y, st)
        out = np.zeros(len(self.srm.devices))
        out[: self.n_fric] = Mf
        out[st.active] = M
        if self.n_fric and self.has_groups:
            ms = self.static_capacity(t)
            for r in {self.rep[i] for i in range(self.n_fric) if st.lam[i] == 0}:
                members = self.group(r)
                if len(members) == 1:
                    continue
                total = out[self.fric[r]]
                cap = np.array([ms[k] for k in members])
                w = cap / cap.sum() if cap.sum() > 0 else np.full(len(members), 1 / len(members))
                for k, wk in zip(members, w, strict=True):
                    out[self.fric[k]] = total * wk / self.factor[k]
        n = self.n
        out[self.elastic] = y[n : n + self.n_elastic]
        return out


def _well_conditioned(diag: FloatArray) -> bool:
    """Pivots of a Cholesky factor (its diagonal): a tiny one means dependent constraints."""
    d = np.abs(diag)
    return bool(d.size == 0 or d.min() > 1e-7 * d.max())


def converter_moments(
    wp: float, wt: float, i_tab: FloatArray, lam_tab: FloatArray, K_tab: FloatArray
) -> tuple[float, float]:
    """(pump load M_P, turbine moment M_T) of a torque converter (METHOD §7).

    Driving (|ω_t| ≤ |ω_p|): M_P = λ(i) ω_p |ω_p|, M_T = K(i) M_P, i = ω_t / ω_p; the
    stator takes the difference to the ground. Overrun (|ω_t| > |ω_p|, engine braking):
    the turbine drives the pump as a fluid coupling, moment λ(ω_p/ω_t) ω_t |ω_t| on both,
    so a table with λ(1) = 0 is continuous at the coupling point. At rest both are 0.
    """
    if abs(wt) <= abs(wp):
        if wp == 0.0:
            return 0.0, 0.0
        i = wt / wp
        mp = float(np.interp(i, i_tab, lam_tab)) * wp * abs(wp)
        return mp, float(np.interp(i, i_tab, K_tab)) * mp
    m = float(np.interp(wp / wt, i_tab, lam_tab)) * wt * abs(wt)
    return -m, -m


def _parallel_groups(G: FloatArray, kinds: list[str]) -> tuple[list[int], FloatArray]:
    """Group friction columns that are proportional (the same constraint): a column is
    keyed by its support and its coefficients divided by the first one."""
    rep = list(range(G.shape[1]))
    factor = np.ones(G.shape[1])
    seen: dict[tuple[Any, ...], int] = {}
    Gs = scipy.sparse.csc_array(G)
    for i in range(G.shape[1]):
        if kinds[i] == "one_way_clutch":
            continue
        lo, hi = Gs.indptr[i], Gs.indptr[i + 1]
        idx, val = Gs.indices[lo:hi], Gs.data[lo:hi]
        if val.size == 0:
            continue
        key = (tuple(int(x) for x in idx), tuple(round(float(v / val[0]), 12) for v in val))
        if key in seen:
            r = seen[key]
            rep[i] = r
            factor[i] = float(val[0] / G[idx[0], r])
        else:
            seen[key] = i
    return rep, factor


def compile_model(scheme: Scheme) -> Model:
    """Arrays of a valid scheme (call :func:`vsdyn.validate.require_valid` first)."""
    srm = build_srm(scheme)
    index = {m: j for j, m in enumerate(srm.masses)}
    dev = {d.id: d for d in scheme.devices}
    cols = list(range(len(srm.devices)))
    fric = [c for c in cols if srm.groups[c] == "friction"]
    rigid = [c for c in cols if srm.groups[c] == "rigid"]
    elastic = [c for c in cols if srm.groups[c] == "elastic"]
    fd = [dev[srm.devices[c]] for c in fric]
    ed = [dev[srm.devices[c]] for c in elastic]
    dampers = [d for d in scheme.devices if d.kind == "damper"]
    tcs = [d for d in scheme.devices if isinstance(d, TorqueConverter)]
    tl = [ld for ld in scheme.loads if isinstance(ld, TorqueLoad)]
    cl = [ld for ld in scheme.loads if isinstance(ld, SpeedCurveLoad)]

    def arr(xs: list[float]) -> FloatArray:
        return np.array(xs, dtype=float)

    eng = [signals.pack(getattr(d, "engagement", 1.0)) for d in fd]
    bps: set[float] = set()
    for p in eng + [signals.pack(ld.torque) for ld in tl] + [signals.pack(ld.scale) for ld in cl]:
        bps.update(signals.breakpoints(p))
    rep, factor = _parallel_groups(srm.A[:, fric], [d.kind for d in fd])
    return Model(
        rep=rep,
        factor=factor,
        scheme=scheme,
        srm=srm,
        J=srm.inertia.copy(),
        A=srm.A,
        fric=fric,
        fric_kind=[d.kind for d in fd],
        cap=arr([getattr(d, "capacity", 0.0) for d in fd]),
        static_factor=arr([getattr(d, "static_factor", 1.0) for d in fd]),
        area=arr([getattr(d, "friction_area", None) or np.nan for d in fd]),
        eng=eng,
        rigid=np.array(rigid, dtype=np.int64),
        elastic=np.array(elastic, dtype=np.int64),
        stiffness=arr([d.stiffness for d in ed]),  # type: ignore[union-attr]
        damping=arr([d.damping for d in ed]),  # type: ignore[union-attr]
        torque0=arr([d.torque0 for d in ed]),  # type: ignore[union-attr]
        damper_mass=np.array([index[d.links[0]] for d in dampers], dtype=np.int64),
        damper_d=arr([d.damping for d in dampers]),
        torque_mass=np.array([index[ld.mass] for ld in tl], dtype=np.int64),
        torque_sig=[signals.pack(ld.torque) for ld in tl],
        curve_mass=np.array([index[ld.mass] for ld in cl], dtype=np.int64),
        curve_speed=[arr(ld.speed) for ld in cl],
        curve_torque=[arr(ld.torque) for ld in cl],
        curve_scale=[signals.pack(ld.scale) for ld in cl],
        tc_ids=[d.id for d in tcs],
        tc_pump=np.array([index[d.links[0]] for d in tcs], dtype=np.int64),
        tc_turbine=np.array([index[d.links[1]] for d in tcs], dtype=np.int64),
        tc_i=[arr(d.speed_ratio) for d in tcs],
        tc_lam=[arr(d.pump_coefficient) for d in tcs],
        tc_K=[arr(d.torque_ratio) for d in tcs],
        breakpoints=sorted(bps),
    )
