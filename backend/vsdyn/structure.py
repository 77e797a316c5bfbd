"""Structure of a scheme: the structure-distribution matrix (SRM), the constants a_ik,
and the linear algebra of rigid constraints (rank, redundancy, projections).

Columns are in the paper's order (METHOD §2): friction devices (clutches, brakes,
one-way clutches), then constant-structure rigid devices, then elastic devices.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vsdyn.devices import GROUP_OF as _GROUP_OF
from vsdyn.devices import expand
from vsdyn.scheme import Scheme
from vsdyn.signals import pack, value

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# relative tolerance of rank decisions on (scaled) constraint matrices
RANK_TOL = 1e-9

# kinds with an SRM column, by group (dampers, converters act on masses directly)
GROUP_OF = {k: g for k, g in _GROUP_OF.items() if g != "other"}


def coefficients(device: Any) -> list[float]:
    """SRM coefficients of a device's links (METHOD §2 table), from the device module."""
    out: list[float] = device.coefficients()
    return out


@dataclass
class SRM:
    """The structure-distribution matrix A (rows masses, columns devices) and a_ik (16)."""

    masses: list[str]
    devices: list[str]
    kinds: list[str]
    groups: list[str]
    A: FloatArray
    inertia: FloatArray
    # A's nonzero entries (rows, columns, values), duplicates summed: a large scheme's
    # sparse A is built from them, not by scanning the dense N x N array
    entries: tuple[IntArray, IntArray, FloatArray] | None = None

    def sparse(self) -> Any:
        """A as a scipy CSC array, in time linear in the number of links."""
        import scipy.sparse

        if self.entries is None:
            return scipy.sparse.csc_array(self.A)
        r, c, v = self.entries
        return scipy.sparse.csc_array((v, (r, c)), shape=self.A.shape)

    @property
    def a_devices(self) -> list[str]:
        return [d for d, g in zip(self.devices, self.groups, strict=True) if g != "elastic"]

    @property
    def a(self) -> FloatArray:
        """a_ik = sum_j A_ji A_jk / J_j over friction and rigid columns (16)."""
        cols = [i for i, g in enumerate(self.groups) if g != "elastic"]
        G = self.A[:, cols]
        result: FloatArray = G.T @ (G / self.inertia[:, None])
        return result

    def column(self, device: str) -> FloatArray:
        col: FloatArray = self.A[:, self.devices.index(device)]
        return col

    def to_dict(self) -> dict[str, Any]:
        return {
            "masses": self.masses,
            "devices": self.devices,
            "kinds": self.kinds,
            "groups": self.groups,
            "A": self.A.tolist(),
            "a_devices": self.a_devices,
            "a": self.a.tolist(),
        }

    def table(self, digits: int = 4) -> str:
        """The SRM and a_ik as aligned text tables, as in the paper."""
        return (
            _table(self.masses, self.devices, self.A, digits, "mass")
            + "\n\n"
            + _table(self.a_devices, self.a_devices, self.a, digits, "a_ik")
        )


def _fmt(x: float, digits: int) -> str:
    if x == 0.0:
        return ""
    return f"{x:.{digits}g}"


def _table(rows: list[str], cols: list[str], M: FloatArray, digits: int, corner: str) -> str:
    cells = [[corner, *cols]] + [
        [r, *(_fmt(float(M[i, k]), digits) for k in range(len(cols)))] for i, r in enumerate(rows)
    ]
    widths = [max(len(row[c]) for row in cells) for c in range(len(cells[0]))]
    lines = [" | ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in cells]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def build_srm(scheme: Scheme) -> SRM:
    """SRM of a scheme whose links are known to be valid (see :func:`vsdyn.validate`)."""
    masses = [m.id for m in scheme.masses]
    index = {m: j for j, m in enumerate(masses)}
    order = {"friction": 0, "rigid": 1, "elastic": 2}
    cols = sorted(
        (d for d in expand(scheme.devices) if d.kind in GROUP_OF),
        key=lambda d: order[GROUP_OF[d.kind]],
    )
    A = np.zeros((len(masses), len(cols)))
    rows: list[int] = []
    at: list[int] = []
    vals: list[float] = []
    for k, d in enumerate(cols):
        for link, coef in zip(d.links, coefficients(d), strict=True):
            A[index[link], k] += coef
            rows.append(index[link])
            at.append(k)
            vals.append(coef)
    inertia = np.array([m.inertia for m in scheme.masses], dtype=float)
    return SRM(
        masses=masses,
        devices=[d.id for d in cols],
        kinds=[d.kind for d in cols],
        groups=[GROUP_OF[d.kind] for d in cols],
        A=A,
        inertia=inertia,
        entries=(
            np.array(rows, dtype=np.int64),
            np.array(at, dtype=np.int64),
            np.array(vals, dtype=np.float64),
        ),
    )


# --- rigid constraints ---------------------------------------------------------------


def _null_space(M: FloatArray) -> FloatArray:
    """Orthonormal basis of the null space of M (columns)."""
    if M.shape[1] == 0:
        return np.zeros((0, 0))
    if M.shape[0] == 0:
        return np.eye(M.shape[1])
    _, s, vt = np.linalg.svd(M)
    tol = RANK_TOL * max(M.shape) * (s[0] if s.size else 0.0)
    rank = int(np.sum(s > tol))
    basis: FloatArray = vt[rank:].T
    return basis


def dependent_columns(G: FloatArray) -> list[list[int]]:
    """Groups of columns of G that are linearly dependent (redundant constraints).

    Each group is the support of one null-space vector of G (after a reduction that
    makes the supports small), so the groups name the devices that over-constrain.
    """
    scale = np.linalg.norm(G, axis=0)
    scale[scale == 0] = 1.0
    N = _null_space(G / scale)
    if N.size == 0:
        return []
    # reduced row echelon form of N^T: sparse null vectors
    R = N.T.copy()
    r = 0
    for c in range(R.shape[1]):
        if r >= R.shape[0]:
            break
        p = r + int(np.argmax(np.abs(R[r:, c])))
        if abs(R[p, c]) < 1e-9:
            continue
        R[[r, p]] = R[[p, r]]
        R[r] /= R[r, c]
        for i in range(R.shape[0]):
            if i != r:
                R[i] -= R[i, c] * R[r]
        r += 1
    groups = [sorted(int(i) for i in np.flatnonzero(np.abs(row) > 1e-8)) for row in R[:r]]
    return [g for g in groups if g]


def immobilised_masses(G: FloatArray) -> list[int]:
    """Masses whose speed the constraints G^T omega = 0 force to zero."""
    n = G.shape[0]
    if G.shape[1] == 0:
        return []
    N = _null_space(G.T)  # allowed speeds
    if N.size == 0:
        return list(range(n))
    return [j for j in range(n) if np.linalg.norm(N[j]) < 1e-8]


def project_speeds(omega: FloatArray, J: FloatArray, G: FloatArray) -> FloatArray:
    """Momentum-preserving projection onto G^T omega = 0 (METHOD §4):
    omega+ = omega - J^-1 G (G^T J^-1 G)^+ G^T omega."""
    if G.shape[1] == 0:
        return omega.copy()
    rhs = G.T @ omega
    if G.size > 40_000:  # large: a sparse LU of a, unless the columns are dependent
        import scipy.sparse
        import scipy.sparse.linalg

        Gs = scipy.sparse.csc_array(G)
        a = (Gs.T @ scipy.sparse.diags_array(1.0 / J) @ Gs).tocsc()
        try:
            lam = scipy.sparse.linalg.splu(a).solve(rhs)
            if np.all(np.isfinite(lam)):
                out_s: FloatArray = omega - (Gs @ lam) / J
                return out_s
        except RuntimeError:
            pass
    JiG = G / J[:, None]
    a_d = G.T @ JiG
    lam = np.linalg.lstsq(a_d, rhs, rcond=None)[0]
    out: FloatArray = omega - JiG @ lam
    return out


def kinetic_energy(omega: FloatArray, J: FloatArray) -> float:
    return float(0.5 * (J * omega * omega).sum())  # the method: np.sum's wrapper costs more


# weight of a mass whose initial speed is not given: it follows its rigid neighbours
FOLLOW_WEIGHT = 1e-10


def _follow(
    omega0: FloatArray, given: NDArray[np.bool_], J: FloatArray, G: FloatArray
) -> FloatArray:
    """Speeds of the masses without omega0 from the given ones through G^T omega = 0:
    the solution with the least kinetic energy sum J_u w_u^2 (0 where nothing fixes them).
    Exact for the given speeds; if they contradict G the residual shows it."""
    u = ~given
    omega = omega0.copy()
    if not u.any():
        return omega
    rhs = -(G[given].T @ omega0[given])
    scaled = G[u].T / np.sqrt(J[u])[None, :]
    v = np.linalg.lstsq(scaled, rhs, rcond=None)[0]
    omega[u] = v / np.sqrt(J[u])
    return omega


InitialState = tuple[FloatArray, list[int], list[str]]  # speeds, locked columns, broken

# the small least-squares solves of the initial speeds, by their exact inputs: a scheme run
# again, or a study's variants, solve the same ones
SOLVED_CACHE = 64
_SOLVED: OrderedDict[bytes, FloatArray] = OrderedDict()


def _solved(fn: Callable[..., FloatArray], G: FloatArray, *args: FloatArray) -> FloatArray:
    """fn(*args, G) (G the constraint columns), cached when G is small."""
    if G.size > SMALL_SIZE:
        return fn(*args, G)
    key = b"|".join(
        [fn.__name__.encode()]
        + [repr((a.shape, a.dtype.str)).encode() + a.tobytes() for a in (G, *args)]
    )
    hit = _SOLVED.get(key)
    if hit is None:
        hit = _SOLVED[key] = fn(*args, G)
        while len(_SOLVED) > SOLVED_CACHE:
            _SOLVED.popitem(last=False)
    else:
        _SOLVED.move_to_end(key)
    return hit.copy()


def initial_state(scheme: Scheme, srm_: SRM) -> InitialState:
    """Initial speeds, the friction devices that start locked, and the devices whose
    constraints the given speeds broke.

    1. Given speeds are projected onto the rigid constraints, keeping the momentum of each
       rigid fragment; a mass without ``omega0`` follows its rigid neighbours (0 if its
       fragment has no given speed, the format's default).
    2. A clutch or brake engaged at t = 0 starts locked if it has no slip then; a one-way
       clutch starts locked if ``ω_a <= ω_b``.
    3. The speeds are projected once more onto the rigid and locked constraints (this only
       moves them where a one-way clutch was driven backwards).
    """
    J = srm_.inertia
    given = np.array([m.omega0 is not None for m in scheme.masses], dtype=bool)
    omega0 = np.array([m.omega0 or 0.0 for m in scheme.masses], dtype=float)
    weight = np.where(given, J, J * FOLLOW_WEIGHT)
    rigid = [k for k, g in enumerate(srm_.groups) if g == "rigid"]
    G = srm_.A[:, rigid]
    omega = _solved(_follow, G, omega0, given, J) if rigid else omega0.copy()
    if rigid and np.abs(G.T @ omega).max(initial=0.0) > 1e-12 * (
        1.0 + float(np.abs(omega0).max(initial=0.0))
    ):  # the given speeds contradict the rigid devices: project them (with a warning)
        omega = _solved(project_speeds, G, omega0, weight)
    dev = {d.id: d for d in expand(scheme.devices)}
    scale = 1.0 + float(np.abs(omega).max(initial=0.0))
    locked = []
    for k, (d_id, g) in enumerate(zip(srm_.devices, srm_.groups, strict=True)):
        if g != "friction":
            continue
        d: Any = dev[d_id]
        slip = float(srm_.A[:, k] @ omega)
        if d.kind == "one_way_clutch":
            if slip <= 1e-9 * scale:
                locked.append(k)
        elif (  # the slip first: the engagement's signal costs more
            abs(slip) <= 1e-9 * scale
            and d.base_moment() * value(pack(d.actuation()), 0.0) * d.static_multiplier() > 0
        ):
            locked.append(k)
    cols = rigid + locked
    if len(cols) > len(rigid):
        omega = _solved(project_speeds, srm_.A[:, cols], omega, weight)
    moved = given & (np.abs(omega - omega0) > 1e-9 * (1.0 + np.abs(omega0)))
    broken = (
        [srm_.devices[k] for k in cols if np.any(moved & (srm_.A[:, k] != 0))]
        if moved.any()
        else []
    )
    return omega, locked, broken


# --- factorisation of (17) per structural state ("SIMQB") ----------------------------------

# a set of at most SMALL_K constraints on n * k <= SMALL_SIZE is factorised densely
SMALL_K = 64
SMALL_SIZE = 40_000
# a Cholesky pivot below this fraction of the largest marks dependent constraints
PIVOT_TOL = 1e-6  # (a pivot is the root of a Schur complement: rounding leaves ~1e-8)


@dataclass
class Factor:
    """The factorised matrix a (16) of one set of rigid and locked devices.

    ``basis`` are the SRM columns of an independent subset (rigid devices first), ordered
    by reverse Cuthill–McKee so that a is banded; ``cb`` is the lower band Cholesky factor
    of a on them (scipy's layout) and ``g_*`` their sparse columns. ``dependent`` are the
    locked columns that the basis already implies (a statically indeterminate set), with
    G_dependent = G_basis C; only the rows ``involved`` of C are kept (others are 0).
    """

    basis: IntArray
    cb: FloatArray
    g_ptr: IntArray
    g_idx: IntArray
    g_coef: FloatArray
    dependent: IntArray
    involved: IntArray  # positions in basis
    C: FloatArray  # len(involved) x len(dependent)
    G: Any = None  # the basis columns, dense for a small set, else sparse
    _inv: FloatArray | None = None

    @property
    def active(self) -> IntArray:
        out: IntArray = np.concatenate((self.basis, self.dependent))
        return out

    def solve(self, rhs: FloatArray) -> FloatArray:
        """a^-1 rhs on the basis."""
        import scipy.linalg

        k = self.basis.size
        if k == 0:
            return np.zeros(0)
        if k <= SMALL_K:
            if self._inv is None:
                self._inv = scipy.linalg.cho_solve_banded((self.cb, True), np.eye(k))
            small: FloatArray = self._inv @ rhs
            return small
        out: FloatArray = scipy.linalg.cho_solve_banded((self.cb, True), rhs)
        return out


def _band_cholesky(
    k: int, rows: IntArray, cs: IntArray, values: FloatArray, check: bool = True
) -> FloatArray | None:
    """Lower band Cholesky factor of a from its lower-triangle entries, or None if a pivot
    is tiny (dependent constraints)."""
    import scipy.linalg

    bw = int(np.max(rows - cs, initial=0))
    ab = np.zeros((bw + 1, k))
    ab[rows - cs, cs] = values
    try:
        cb: FloatArray = scipy.linalg.cholesky_banded(ab, lower=True)
    except np.linalg.LinAlgError:
        return None
    d = np.abs(cb[0])
    if not np.all(np.isfinite(cb)) or (check and d.size and d.min() <= PIVOT_TOL * d.max()):
        return None
    return cb


def _small_band_cholesky(a: FloatArray, check: bool) -> FloatArray | None:
    """:func:`_band_cholesky` of a small dense a (numpy's Cholesky, then the band layout:
    the factor keeps within a's band)."""
    k = a.shape[0]
    ii, jj = np.nonzero(np.tril(a))
    bw = int(np.max(ii - jj, initial=0))
    try:
        L = np.linalg.cholesky(a)
    except np.linalg.LinAlgError:
        return None
    cb = np.zeros((bw + 1, k))
    for r in range(bw + 1):
        cb[r, : k - r] = np.diagonal(L, -r)
    d = np.abs(cb[0])
    if not np.all(np.isfinite(cb)) or (check and d.size and d.min() <= PIVOT_TOL * d.max()):
        return None
    return cb


def _banded(
    A: Any, J: FloatArray, cols: IntArray, check: bool = True
) -> tuple[IntArray, Any, FloatArray | None]:
    """(cols in band order, their G, band factor of a or None if dependent)."""
    import scipy.sparse
    import scipy.sparse.csgraph

    n = J.size
    if cols.size <= SMALL_K and n * cols.size <= SMALL_SIZE:
        G = np.asarray(A[:, cols].toarray() if hasattr(A, "toarray") else A[:, cols])
        a = G.T @ (G / J[:, None])  # a_ik (16)
        return cols, G, _small_band_cholesky(a, check)
    Gs = scipy.sparse.csc_array(A[:, cols])
    a = (Gs.T @ scipy.sparse.diags_array(1.0 / J) @ Gs).tocsr()
    order = scipy.sparse.csgraph.reverse_cuthill_mckee(a, symmetric_mode=True)
    cols, Gs = cols[order], scipy.sparse.csc_array(Gs[:, order])
    a = a[order][:, order].tocoo()
    low = a.row >= a.col
    return cols, Gs, _band_cholesky(cols.size, a.row[low], a.col[low], a.data[low], check)


def _independent(G: FloatArray) -> NDArray[np.bool_]:
    """Columns of G independent of the columns before them (Gram–Schmidt, twice)."""
    keep = np.zeros(G.shape[1], dtype=bool)
    Q = np.zeros((G.shape[0], 0))
    for c in range(G.shape[1]):
        col = G[:, c] / max(float(np.linalg.norm(G[:, c])), 1e-300)
        v = col - Q @ (Q.T @ col)
        v -= Q @ (Q.T @ v)
        nv = float(np.linalg.norm(v))
        if nv > 1e-9:
            keep[c] = True
            Q = np.column_stack((Q, v / nv))
    return keep


def columns(G: Any) -> tuple[IntArray, IntArray, FloatArray]:
    """The columns of G (dense or sparse) as (pointers, row indices, coefficients)."""
    if isinstance(G, np.ndarray):
        cidx, ridx = np.nonzero(G.T)  # by column, then row
        ptr = np.zeros(G.shape[1] + 1, dtype=np.int64)
        np.cumsum(np.count_nonzero(G, axis=0), out=ptr[1:])
        return ptr, ridx.astype(np.int64), np.ascontiguousarray(G[ridx, cidx], dtype=np.float64)
    import scipy.sparse

    Gs = scipy.sparse.csc_array(G)
    Gs.sort_indices()
    return Gs.indptr.astype(np.int64), Gs.indices.astype(np.int64), Gs.data.astype(np.float64)


def factorize(A: Any, J: FloatArray, cols: IntArray) -> Factor:
    """Factor a (16) for the constraint columns ``cols`` of the SRM A (dense or sparse),
    rigid columns first. Dependent columns (a statically indeterminate locked set) are
    split off: found by a QR factorisation in the order given, so rigid ones stay."""
    cols = np.asarray(cols, dtype=np.int64)
    dependent = np.zeros(0, dtype=np.int64)
    C = np.zeros((0, 0))
    if cols.size == 0:
        return Factor(
            basis=cols,
            cb=np.zeros((1, 0)),
            g_ptr=np.zeros(1, dtype=np.int64),
            g_idx=np.zeros(0, dtype=np.int64),
            g_coef=np.zeros(0),
            dependent=dependent,
            involved=np.zeros(0, dtype=np.int64),
            C=C,
            G=np.zeros((J.size, 0)),
        )
    basis, G, cb = _banded(A, J, cols)
    if cb is None:  # dependent constraints: keep an independent basis, in the given order
        Gd = np.asarray(A[:, cols].toarray() if hasattr(A, "toarray") else A[:, cols])
        keep = _independent(Gd / np.sqrt(J)[:, None])
        indep, dependent = cols[keep], cols[~keep]
        basis, G, cb = _banded(A, J, indep, check=False)  # ill-conditioned, not dependent
        assert cb is not None, "an independent basis factorises"
        Gb = np.asarray(G.toarray() if hasattr(G, "toarray") else G)
        Cfull = np.linalg.lstsq(Gb, Gd[:, ~keep], rcond=None)[0]
        Cfull[np.abs(Cfull) < 1e-12 * max(1.0, float(np.abs(Cfull).max(initial=0.0)))] = 0.0
        involved = np.flatnonzero(np.any(Cfull != 0.0, axis=1)).astype(np.int64)
        C = np.ascontiguousarray(Cfull[involved])
    else:
        involved = np.zeros(0, dtype=np.int64)
    g_ptr, g_idx, g_coef = columns(G)
    return Factor(
        basis=np.asarray(basis, dtype=np.int64),
        cb=cb,
        g_ptr=g_ptr,
        g_idx=g_idx,
        g_coef=g_coef,
        dependent=dependent,
        involved=involved,
        C=C,
        G=G,
    )
