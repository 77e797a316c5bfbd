"""Gear with losses (MSL ``LossyGear``): mesh efficiency and bearing friction, rolling or
stuck at zero speed — a device of variable structure in its own right.

Kinematics ω_a = u ω_b (a rigid SRM column, like :class:`vsdyn.devices.rigid.Gear`). The
moment on link a is τ_a, on link b -u (τ_a - L): the loss moment L acts on link a against
the ground (the gear's support). It is an SRM column of its own, ``<id>.loss`` (group
friction, slip speed ω_a), so that the lock/slip machine of (21)–(22) runs it:

* rolling (λ = 1, ω_a ≠ 0, direction s = sign ω_a): L = α τ_a + s β with α = 1 - η_mf1,
  β = τ_bf1 while link a drives and α = 1 - 1/η_mf2, β = τ_bf2 while link b drives (MSL's
  four quadrants). With μ the moment of the ideal gear column, τ_a = κ (μ + s β) where
  κ = 1/(1 - α) = 1/η_mf1 or η_mf2: the gear's column on link a carries κ μ — (17) turns
  non-symmetric, G^T J⁻¹ (G + Σ (κ - 1) e_a e_c^T) μ = r, solved on the symmetric factor
  with a correction of rank K (the rolling lossy gears, Woodbury). Link a drives while
  s (τ_a - s τ_bf_a) >= 0 (MSL's tau_eta); its sign is a guard, and L is continuous there.
* stuck (λ = 0): ω_a = 0 is one more constraint, L its moment from (17); it holds while
  L_min(μ) <= L <= L_max(μ), the loss at zero speed for either direction (MSL's
  tauLossMax_p, tauLossMin_m: the tables at |ω_a| = 0); past them it rolls that way.

Loss power L ω_a >= 0 is the loss device's friction power (``power.<id>.loss``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any, ClassVar, Literal

import numpy as np
from numba import njit

from vsdyn.layout import (
    H_NBL,
    H_NF,
    H_NG,
    H_NLG,
    H_NTR,
    I_FLG,
    I_LGA,
    I_LGC,
    I_LGD,
    I_LGF,
    I_LGK,
    I_LGL,
    I_LGO,
    I_LGS,
    S_C,
    S_INV,
    S_K,
    S_LAM,
    S_LGP,
    S_LGW,
    S_LGZ,
    S_ND,
    S_NI,
    S_POS,
    S_S,
    W_LGB,
    W_LGD,
    W_LGQ,
    W_M,
    W_MB,
    W_ML,
    W_MS,
    Buffers,
    FloatArray,
    IntArray,
)
from vsdyn.params import DeviceBase, Num, param, ratio_rules
from vsdyn.signals import interp

LossRow = tuple[Num, Num, Num, Num, Num]
# kinks of a stuck gear's limits in the moments, each a guard of the stepper's (a knot):
# for its weight in a split and for its own guard, the sign of its moment and the quadrants
# of L_max and L_min (stuck_bounds)
KINKS = 6
# η this close to 1 on both sides: the bearing friction cannot be split between the sides
ETA_EPS = 1e-15
LOSS_SUFFIX = ".loss"


class _Lossy(DeviceBase):
    """Ratio, mesh efficiencies and bearing friction of a gear mesh (MSL LossyGear)."""

    PLANETARY: ClassVar[bool] = False  # a planetary set: the carrier's share 1 - u too
    ratio: Num = param("Ratio u: omega_a = u omega_b", ne=0.0)
    eta_mf1: Num = param("Mesh efficiency while link a drives", gt=0.0, le=1.0, default=1.0)
    eta_mf2: Num = param("Mesh efficiency while link b drives", gt=0.0, le=1.0, default=1.0)
    tau_bf1: Num = param(
        "Bearing friction on link a's side while a drives (|tau_bf_a eta_mf1 + tau_bf_b / u|)",
        "N·m",
        ge=0.0,
        default=0.0,
    )
    tau_bf2: Num = param(
        "Bearing friction on link a's side while b drives (|tau_bf_a / eta_mf2 + tau_bf_b / u|)",
        "N·m",
        ge=0.0,
        default=0.0,
    )
    loss_table: list[LossRow] | None = param(
        "MSL lossTable instead of the constants: rows [|omega_a| (rad/s), eta_mf1, eta_mf2, "
        "tau_bf1 (N·m), tau_bf2 (N·m)], piecewise linear, held at the ends",
        default=None,
    )
    GROUP: ClassVar[str] = "rigid"

    def rows(self) -> list[tuple[float, float, float, float, float]]:
        """The loss table (one row for constants)."""
        if self.loss_table is not None:
            return [tuple(float(v) for v in r) for r in self.loss_table]  # type: ignore[misc]
        return [(0.0, self.eta_mf1, self.eta_mf2, self.tau_bf1, self.tau_bf2)]

    def rules(self) -> Iterator[tuple[str, str]]:
        yield from ratio_rules(self.ratio, carrier=self.PLANETARY)
        tab = self.loss_table
        if tab is not None:
            if len(tab) == 0:
                yield "loss_table", "loss_table needs at least one row"
            if any(b[0] <= a[0] for a, b in zip(tab, tab[1:], strict=False)):
                yield "loss_table", "loss_table: the first column (|omega_a|) must increase"
            if any(r[0] < 0 for r in tab):
                yield "loss_table", "loss_table: |omega_a| must be >= 0"
            if any(not (0.0 < r[1] <= 1.0 and 0.0 < r[2] <= 1.0) for r in tab):
                yield "loss_table", "loss_table: efficiencies must be > 0 and <= 1"
            if any(r[3] < 0 or r[4] < 0 for r in tab):
                yield "loss_table", "loss_table: bearing friction must be >= 0"
        for r in self.rows():
            if abs(r[1] - 1.0) <= ETA_EPS and abs(r[2] - 1.0) <= ETA_EPS and r[3] != r[4]:
                yield (
                    "loss_table" if tab is not None else "tau_bf2",
                    "with eta_mf1 = eta_mf2 = 1 the bearing friction cannot depend on the "
                    "driving side: tau_bf1 must equal tau_bf2",
                )
                break

    def support(self) -> str | None:
        """The mass the mesh turns relative to (None: the ground)."""
        return None

    def loss(self) -> GearLoss:
        links = [self.links[0]] + ([s] if (s := self.support()) is not None else [])
        return GearLoss(kind="gear_loss", id=self.id + LOSS_SUFFIX, links=links)


class LossyGear(_Lossy):
    """MSL LossyGear between two masses (its support is the ground)."""

    kind: Literal["lossy_gear"]
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio]


class LossyDifferential(_Lossy):
    """A planetary set (Willis, as :class:`vsdyn.devices.rigid.Differential`) whose mesh has
    losses: MSL's LossyGear between links 1 and 2 on the carrier as its support, so
    ω_1 - ω_c = u (ω_2 - ω_c) and the efficiency acts on the power of the relative motion."""

    kind: Literal["lossy_differential"]
    PLANETARY: ClassVar[bool] = True
    ratio: Num = param(
        "Internal ratio u: omega_1 - u omega_2 - (1-u) omega_3 = 0 (link 3 = carrier)",
        ne=0.0,
    )
    LINKS: ClassVar[tuple[str, ...]] = ("1", "2", "carrier")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio, -(1.0 - self.ratio)]

    def support(self) -> str | None:
        return self.links[2]

    def rules(self) -> Iterator[tuple[str, str]]:
        if self.ratio == 1.0:
            yield "ratio", "ratio 1 leaves the carrier (link 3) out of the constraint"
        yield from super().rules()


class GearLoss(DeviceBase):
    """The loss element of a lossy gear (not a scheme device: it comes with the gear)."""

    kind: Literal["gear_loss"]
    id: str  # <gear id>.loss (not a scheme id: it holds a dot)
    GROUP: ClassVar[str] = "friction"
    LINKS: ClassVar[tuple[str, ...]] = ("a",)  # and the support (a carrier), if any

    def coefficients(self) -> list[float]:
        return [1.0, -1.0][: len(self.links)]

    def base_moment(self) -> float:
        return 1.0

    def actuation(self) -> float:
        return 1.0

    def mu_table(self) -> None:
        return None

    def static_multiplier(self) -> float:
        return 1.0

    def thermal(self) -> bool:
        return False


def expand(devices: list[Any]) -> list[Any]:
    """The scheme's devices with each lossy gear's loss element after it (SRM columns)."""
    out: list[Any] = []
    for d in devices:
        out.append(d)
        if isinstance(d, _Lossy):
            out.append(d.loss())
    return out


def pack(
    b: Buffers, gears: Sequence[_Lossy], fric_ids: list[str], cols: list[str], index: dict[str, int]
) -> list[int]:
    """The lossy gears into the model buffers: their loss device (friction index), mass a,
    SRM column, driving side (run state, +1: link a drives) and loss table. Returns, per
    friction device, its lossy gear (-1: none)."""
    fidx = {k: i for i, k in enumerate(fric_ids)}
    col = {k: c for c, k in enumerate(cols)}
    off: list[int] = []
    lens: list[int] = []
    for g in gears:
        rows = np.array(g.rows(), dtype=float)
        off.append(b.nf)
        lens.append(len(rows))
        for c in range(5):
            b.floats(-1, rows[:, c])
    b.ints(I_LGF, [fidx[g.id + LOSS_SUFFIX] for g in gears])
    b.ints(I_LGA, [index[g.links[0]] for g in gears])
    b.ints(I_LGS, [index[x] if (x := g.support()) is not None else -1 for g in gears])
    b.ints(I_LGC, [col[g.id] for g in gears])
    b.ints(I_LGD, [1] * len(gears))
    b.ints(I_LGO, off)
    b.ints(I_LGL, lens)
    b.ints(I_LGK, [0] * (KINKS * len(gears)))
    b.head[H_NLG] = len(gears)
    b.head[H_NG] += len(gears)  # guards: ..., then the lossy gears' driving sides
    of = [-1] * len(fric_ids)
    for q, g in enumerate(gears):
        of[fidx[g.id + LOSS_SUFFIX]] = q
    b.ints(I_FLG, of)
    return of


def pack_structure(
    b: Buffers,
    gears: int,
    basis: IntArray,
    cols: IntArray,
    a_mass: IntArray,
    s_mass: IntArray,
    G: Any,
    J: FloatArray,
    solve: Any,
) -> None:
    """Per structure: the position of each lossy gear's column in the basis, and the
    Woodbury terms Z0 = a⁻¹ G^T J⁻¹ (e_a - e_support) (one row per gear), W = V^T Z0."""
    pos = np.full(gears, -1, dtype=np.int64)
    where = {int(c): p for p, c in enumerate(basis)}
    k = int(basis.size)
    Z = np.zeros((gears, k))
    for q in range(gears):
        pos[q] = where.get(int(cols[q]), -1)
        if k and pos[q] >= 0:
            u0 = np.zeros(k)
            for j, sign in ((int(a_mass[q]), 1.0), (int(s_mass[q]), -1.0)):
                if j >= 0:
                    row = G[[j], :].toarray() if hasattr(G, "toarray") else G[j, :]
                    u0 += sign * np.asarray(row, dtype=float).ravel() / J[j]
            Z[q] = solve(u0)
    W = np.zeros((gears, gears))
    for a in range(gears):
        for c in range(gears):
            if pos[a] >= 0:
                W[a, c] = Z[c, pos[a]]
    b.ints(S_LGP, pos)
    b.floats(S_LGZ, Z)
    b.floats(S_LGW, W)


# --- kernel laws -----------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def _rel(q: int, y: FloatArray, mi: IntArray) -> float:
    """ω_a relative to the support of lossy gear q."""
    sp = mi[mi[I_LGS] + q]
    return float(y[mi[mi[I_LGA] + q]] - (y[sp] if sp >= 0 else 0.0))


@njit(cache=True, error_model="numpy", inline="always")
def losses(q: int, wa: float, mf: FloatArray, mi: IntArray) -> tuple[float, float, float, float]:
    """(η_mf1, η_mf2, τ_bf1, τ_bf2) of lossy gear q at |ω_a| = wa."""
    o, n = mi[mi[I_LGO] + q], mi[mi[I_LGL] + q]
    if n == 1:
        return mf[o + 1], mf[o + 2], mf[o + 3], mf[o + 4]
    x = abs(wa)
    return (
        interp(x, mf, o, o + n, n),
        interp(x, mf, o, o + 2 * n, n),
        abs(interp(x, mf, o, o + 3 * n, n)),
        abs(interp(x, mf, o, o + 4 * n, n)),
    )


@njit(cache=True, error_model="numpy", inline="always")
def bearing_a(e1: float, e2: float, b1: float, b2: float) -> float:
    """τ_bf_a, the bearing friction on link a's side: from τ_bf1 = η_mf1 τ_bf_a + τ_bf_b/u,
    τ_bf2 = τ_bf_a/η_mf2 + τ_bf_b/u (half of it when both efficiencies are 1, as MSL)."""
    if abs(e1 - 1.0) <= ETA_EPS and abs(e2 - 1.0) <= ETA_EPS:
        return b1 / 2.0
    return (b1 - b2) / (e1 - 1.0 / e2)


@njit(cache=True, error_model="numpy", inline="always")
def stuck_bounds(q: int, mu: float, mf: FloatArray, mi: IntArray) -> tuple[float, float]:
    """(L_min, L_max): the loss moment a stuck gear carries at ideal-gear moment μ before it
    rolls backward or forward. L_max is the root of L = q_p(μ + L), q_p MSL's loss at
    ω_a = 0+ (quadrant 1 while τ_a - τ_bf_a > 0, else 2); L_min likewise at 0-."""
    e1, e2, b1, b2 = losses(q, 0.0, mf, mi)
    ta = bearing_a(e1, e2, b1, b2)
    hi = ((1.0 - e1) * mu + b1) / e1  # quadrant 1
    if not mu + hi - ta > 0.0:
        hi = (e2 - 1.0) * mu + e2 * b2  # quadrant 2
    lo = (e2 - 1.0) * mu - e2 * b2  # quadrant 4 (tau_eta = tau_a + tau_bf_a > 0)
    if not mu + lo + ta > 0.0:
        lo = ((1.0 - e1) * mu - b1) / e1  # quadrant 3
    return lo, hi


@njit(cache=True, error_model="numpy", inline="always")
def before_solve(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    oF: int,
) -> bool:
    """Rolling gears: κ - 1 to w[W_LGD:], the bearing term κ s β to w[W_LGB:] and into M_(j)
    on link a. Returns whether any κ differs from 1 (the solve needs the correction)."""
    olgf, olga, olgd, odd, obb = mi[I_LGF], mi[I_LGA], mi[I_LGD], si[W_LGD], si[W_LGB]
    olam, os_ = si[S_LAM], si[S_S]
    any_k = False
    for q in range(mi[H_NLG]):
        i = mi[olgf + q]
        if si[olam + i] == 0:
            w[odd + q] = 0.0
            w[obb + q] = 0.0
            continue
        a, sp = mi[olga + q], mi[mi[I_LGS] + q]
        e1, e2, b1, b2 = losses(q, _rel(q, y, mi), mf, mi)
        s = sf[os_ + i]
        if mi[olgd + q] > 0:
            kappa, beta = 1.0 / e1, s * b1
        else:
            kappa, beta = e2, s * b2
        w[odd + q] = kappa - 1.0
        w[obb + q] = kappa * beta
        w[oF + a] -= kappa * beta
        if sp >= 0:
            w[oF + sp] += kappa * beta
        if kappa != 1.0:
            any_k = True
    return any_k


@njit(cache=True, error_model="numpy", inline="always")
def correct(mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray) -> None:
    """Woodbury on the symmetric solution x at w[W_M:]: μ = x - Z0 D y, (I + W D) y = V^T x,
    D = diag(κ - 1) (K small: Gaussian elimination with partial pivoting)."""
    K, k = mi[H_NLG], si[S_K]
    oM, odd, oq, opos, oz, ow = si[W_M], si[W_LGD], si[W_LGQ], si[S_LGP], si[S_LGZ], si[S_LGW]
    ob = oq + K * K
    for a in range(K):
        p = si[opos + a]
        w[ob + a] = w[oM + p] if p >= 0 else 0.0
        for c in range(K):
            w[oq + a * K + c] = (1.0 if a == c else 0.0) + sf[ow + a * K + c] * w[odd + c]
    for c in range(K):
        piv = c
        for r in range(c + 1, K):
            if abs(w[oq + r * K + c]) > abs(w[oq + piv * K + c]):
                piv = r
        if piv != c:
            for j in range(K):
                tmp = w[oq + c * K + j]
                w[oq + c * K + j] = w[oq + piv * K + j]
                w[oq + piv * K + j] = tmp
            tmp = w[ob + c]
            w[ob + c] = w[ob + piv]
            w[ob + piv] = tmp
        d = w[oq + c * K + c]
        for r in range(c + 1, K):
            f = w[oq + r * K + c] / d
            if f != 0.0:
                for j in range(c, K):
                    w[oq + r * K + j] -= f * w[oq + c * K + j]
                w[ob + r] -= f * w[ob + c]
    for c in range(K - 1, -1, -1):
        acc = w[ob + c]
        for j in range(c + 1, K):
            acc -= w[oq + c * K + j] * w[ob + j]
        w[ob + c] = acc / w[oq + c * K + c]
    for q in range(K):
        f = w[odd + q] * w[ob + q]
        if f != 0.0:
            for c in range(k):
                w[oM + c] -= sf[oz + q * k + c] * f


@njit(cache=True, error_model="numpy", inline="always")
def after_solve(mi: IntArray, si: IntArray, w: FloatArray, oF: int, oMf: int) -> None:
    """Rolling gears: the part (κ - 1) μ of τ_a on link a into M_(j), and the loss moment
    L = (κ - 1) μ + κ s β to the loss device's friction moment."""
    olgf, olga, odd, obb, opos, oM = mi[I_LGF], mi[I_LGA], si[W_LGD], si[W_LGB], si[S_LGP], si[W_M]
    olam = si[S_LAM]
    for q in range(mi[H_NLG]):
        i = mi[olgf + q]
        if si[olam + i] == 0:
            continue
        p = si[opos + q]
        mu = w[oM + p] if p >= 0 else 0.0
        extra = w[odd + q] * mu
        w[oF + mi[olga + q]] -= extra
        sp = mi[mi[I_LGS] + q]
        if sp >= 0:
            w[oF + sp] += extra
        w[oMf + i] = extra + w[obb + q]


@njit(cache=True, error_model="numpy", inline="always")
def side_guards(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    si: IntArray,
    sf: FloatArray,
    w: FloatArray,
    g: FloatArray,
) -> None:
    """Guards of the driving side, positive while it holds: d s (τ_a - s τ_bf_a) for a
    rolling gear (d = +1 while link a drives), 1 for a stuck one. τ_a = μ + L."""
    o = mi[H_NF] + mi[H_NBL] + mi[H_NTR]
    olgf, olgd, opos, oM = mi[I_LGF], mi[I_LGD], si[S_LGP], si[W_M]
    olam, os_ = si[S_LAM], si[S_S]
    for q in range(mi[H_NLG]):
        i = mi[olgf + q]
        if si[olam + i] == 0:
            g[o + q] = 1.0
            continue
        e1, e2, b1, b2 = losses(q, _rel(q, y, mi), mf, mi)
        s = sf[os_ + i]
        p = si[opos + q]
        mu = w[oM + p] if p >= 0 else 0.0
        kappa = 1.0 / e1 if mi[olgd + q] > 0 else e2
        tau_a = kappa * (mu + s * (b1 if mi[olgd + q] > 0 else b2))
        g[o + q] = mi[olgd + q] * s * (tau_a - s * bearing_a(e1, e2, b1, b2))


@njit(cache=True, error_model="numpy", inline="always")
def gear_of(i: int, mi: IntArray) -> int:
    """The lossy gear whose loss device is friction device i (-1: none)."""
    for q in range(mi[H_NLG]):
        if mi[mi[I_LGF] + q] == i:
            return q
    return -1


@njit(cache=True, error_model="numpy", inline="always")
def stuck_capacity(q: int, mu: float, sign: float, mf: FloatArray, mi: IntArray) -> float:
    """The loss moment a stuck gear q holds in the direction of ``sign`` (>= 0)."""
    lo, hi = stuck_bounds(q, mu, mf, mi)
    cap = hi if sign >= 0.0 else -lo
    return cap if cap > 0.0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def stuck_weights(
    mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray
) -> None:
    """Static capacities of the stuck gears' loss devices (the split's weights) to w[W_MS:],
    in the direction of the moment that their set carries."""
    olgf, olp, oM, oms, olam = mi[I_LGF], si[S_LGP], si[W_M], si[W_MS], si[S_LAM]
    for q in range(mi[H_NLG]):
        i = mi[olgf + q]
        if si[olam + i] != 0:
            continue
        gp = si[olp + q]
        mu = w[oM + gp] if gp >= 0 else 0.0
        w[oms + i] = stuck_capacity(q, mu, _set_moment(i, sf, si, w), mf, mi)


@njit(cache=True, error_model="numpy", inline="always")
def _set_moment(i: int, sf: FloatArray, si: IntArray, w: FloatArray) -> float:
    """The moment (17) of stuck loss device i, or of the basis row its dependency leans on
    most (its sign is the direction of the split's weight)."""
    oM, p = si[W_M], si[si[S_POS] + i]
    if p >= 0:
        return float(w[oM + p])
    nd, ni, oC, oinv = si[S_ND], si[S_NI], si[S_C], si[S_INV]
    d = -2 - p
    sign, big = 0.0, 0.0
    for a in range(ni):
        c = sf[oC + a * nd + d]
        if abs(c) > big:
            big = abs(c)
            sign = c * w[oM + si[oinv + a]]
    return sign


@njit(cache=True, error_model="numpy", inline="always")
def _kink(mi: IntArray, slot: int, v: float) -> float:
    """A kink's guard: v on the side it was first seen on since the stepper held it."""
    if mi[slot] == 0 and v != 0.0:
        mi[slot] = 1 if v > 0.0 else -1
    return mi[slot] * v if mi[slot] != 0 else 1.0


@njit(cache=True, error_model="numpy")
def hold_kinks(mi: IntArray) -> None:
    """Forget the kinks' sides: each is taken again where it is next evaluated (from the
    start of a step, or a kink crossed)."""
    ok = mi[I_LGK]
    for k in range(KINKS * mi[H_NLG]):
        mi[ok + k] = 0


@njit(cache=True, error_model="numpy")
def knot_guards(
    mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray, g: FloatArray, o: int
) -> None:
    """Guards to g[o:] of the kinks of each stuck gear's limits, from the moments in w
    (stuck_weights, friction.guards): the split of a locked set that holds a stuck gear turns
    at them, and a margin there may dip below zero and back between the stepper's samples.
    The step is cut at each (1: a rolling gear's)."""
    olgf, olp, olam, ok = mi[I_LGF], si[S_LGP], si[S_LAM], mi[I_LGK]
    oM, oMB, oML = si[W_M], si[W_MB], si[W_ML]
    for q in range(mi[H_NLG]):
        i = mi[olgf + q]
        base = o + KINKS * q
        if si[olam + i] != 0:
            for k in range(KINKS):
                g[base + k] = 1.0
            continue
        e1, e2, b1, b2 = losses(q, 0.0, mf, mi)
        ta = bearing_a(e1, e2, b1, b2)
        gp = si[olp + q]
        for half in range(2):  # the split's weight (moments of (17)), the guard (after it)
            mu = (w[oM + gp] if half == 0 else w[oMB + gp]) if gp >= 0 else 0.0
            sign = _set_moment(i, sf, si, w) if half == 0 else w[oML + i]
            slot = ok + KINKS * q + 3 * half
            at = base + 3 * half
            g[at] = _kink(mi, slot, sign)
            g[at + 1] = _kink(mi, slot + 1, (mu + b1) / e1 - ta)  # mu + L_max - ta, quadrant 1
            g[at + 2] = _kink(mi, slot + 2, e2 * (mu - b2) + ta)  # mu + L_min + ta, quadrant 4
