"""The logical equations (21)–(22) as transitions between structural states (METHOD §4).

Guards are evaluated by the kernel (:func:`vsdyn.equations.eval_guards`); this module only
decides: which devices lock or slip at an instant, and the momentum-preserving projection
of the speeds onto the new constraints. No chatter: a device that would need more than its
static capacity right after locking keeps slipping, in the direction of that moment.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from vsdyn.devices import elastic
from vsdyn.equations import eval_capacities, eval_guards, eval_moments, eval_rhs
from vsdyn.layout import F_DAMP, F_TRT, I_BLM, I_FLG, I_LGD, S_HLD, FloatArray
from vsdyn.model import Model, Structure
from vsdyn.result import Event
from vsdyn.signals import breakpoints
from vsdyn.structure import InitialState, initial_state, kinetic_energy

# a slip speed below this fraction of the speeds is none: an engaged device there locks
SLIP_TOL = 1e-12
# a locked device this close to its limit (relative to its capacity) is at it, and it is
# released if its margin falls over LIMIT_STEP (relative to the run's length) from there
LIMIT_TOL = 1e-9
LIMIT_STEP = 1e-8
# the states of at most this many devices at zero slip are searched when releasing one at a
# time ends in states that do not hold (3^6 = 729 trials at most)
SEARCH_MAX = 6
# ... and of at most this many lossy gears among more (each state of each is tried, the
# other devices solved as one complementarity problem with it: 3^3 = 27 problems at most)
COMPLEMENT_GEARS = 3
# a slip rate the wrong way by less than this (of the speeds' rates) is rounding, unless the
# device's own friction moves its slip by less: a capacity rising from zero at a breakpoint
RATE_TOL = 1e-9
RATE_SHARE = 1e-3


def _box_minimum(D: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """argmin of x^T D x / 2 - b^T x over lo <= x <= hi, D symmetric positive semidefinite
    (b in its range): the bounded least squares min |L x - d| with D = L^T L, L^T d = b."""
    w, Q = np.linalg.eigh(D)
    rank = w > 1e-12 * max(1.0, float(w.max(initial=0.0)))
    if not rank.any():
        return np.clip(np.zeros(b.size), lo, hi)
    L = np.sqrt(w[rank])[:, None] * Q[:, rank].T
    d = (Q[:, rank].T @ b) / np.sqrt(w[rank])
    x: FloatArray = scipy.optimize.lsq_linear(L, d, bounds=(lo, hi), method="bvls").x
    return x


class SimulationError(RuntimeError):
    """A run cannot go on; the message names the time and the devices."""


@dataclass
class Switching:
    m: Model
    events: list[Event] = field(default_factory=list)
    w_lock: float = 0.0  # kinetic energy removed by projections at locking
    new_breakpoints: list[float] = field(default_factory=list)  # of fired triggers
    _reach: FloatArray | None = None  # c_i^T J^-1 c_i of each friction device
    _owc: list[bool] | None = None  # which friction devices are one-way clutches

    def rate_tol(self, f: FloatArray, ms: FloatArray) -> FloatArray:
        """How far a slip rate may run against a device's slip direction by rounding: RATE_TOL
        of the speeds' rates, but below RATE_SHARE of what its own friction does to its slip
        (M_i c_i^T J^-1 c_i), or a device whose capacity has just risen from zero would never
        see its friction drive (an eps floor: smaller is not decidable)."""
        m = self.m
        if self._reach is None:
            a = m.srm.A[:, m.fric]
            a2 = a.multiply(a) if hasattr(a, "multiply") else a * a
            self._reach = np.asarray(a2.T @ (1.0 / m.J), dtype=np.float64).ravel()
        scale = 1.0 + float(np.max(np.abs(f[: m.n]), initial=0.0))
        own = RATE_SHARE * np.where(np.isfinite(ms), ms, np.inf) * self._reach
        return np.clip(own, 64 * np.finfo(float).eps * scale, RATE_TOL * scale)

    def capacities(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        out: FloatArray = eval_capacities(t, y, self.m.mf, self.m.mi, st.si)
        return out

    def guards(self, t: float, y: FloatArray, st: Structure) -> tuple[FloatArray, bool]:
        g, resolve = eval_guards(t, y, self.m.mf, self.m.mi, st.sf, st.si)
        return g, bool(resolve)

    def moments(self, t: float, y: FloatArray, st: Structure) -> FloatArray:
        out: FloatArray = eval_moments(t, y, self.m.mf, self.m.mi, st.sf, st.si)
        return out

    def project(self, y: FloatArray, st: Structure) -> tuple[FloatArray, float]:
        """Speeds projected onto the rigid and locked constraints (METHOD §4):
        omega+ = omega - J^-1 G a^-1 G^T omega; and the kinetic energy it removes."""
        m = self.m
        f = st.factor
        if f.basis.size == 0:
            return y, 0.0
        omega = y[: m.n]
        viol = np.asarray(f.G.T @ omega, dtype=np.float64)
        if not viol.any():
            return y, 0.0
        new = omega - np.asarray(f.G @ f.solve(viol), dtype=np.float64) / m.J
        loss = kinetic_energy(omega, m.J) - kinetic_energy(new, m.J)
        y = y.copy()
        y[: m.n] = new
        return y, loss

    def _relative(self, y: FloatArray, q: int) -> tuple[float, float, float, float]:
        """(M_Y, relative speed, d, half gap) of elastic device q."""
        m = self.m
        col = int(m.elastic[q])
        r = float(m.srm.A[:, col] @ y[: m.n])
        d = float(m.mf[int(m.mi[F_DAMP]) + q])
        return float(y[m.n + q]), r, d, float(m.half_gap[q])

    def contact(self, t: float, y: FloatArray, crossed: list[int]) -> None:
        """Backlash guards crossed at t: contact begins (on the side the gap is left) or
        ends (free flight), or the moment passes to another piece of its characteristic.
        The state lives in the model buffer that the kernel reads."""
        m = self.m
        o = int(m.mi[I_BLM])
        for k in crossed:
            q = m.backlash[k]
            old = int(m.mi[o + k])
            new = elastic.next_state(old, *self._relative(y, q))
            m.mi[o + k] = new
            if (old == elastic.FREE) != (new == elastic.FREE):
                name = m.srm.devices[int(m.elastic[q])]
                self._event(Event(t, name, "contact" if new else "free"))

    def fire(self, t: float, crossed: list[int]) -> None:
        """Shift triggers whose condition holds at t: their device's profile runs from t
        (its breakpoints, shifted, to ``new_breakpoints`` for the run)."""
        m = self.m
        o = int(m.mi[F_TRT])
        for k in crossed:
            i = m.triggers[k]
            m.mf[o + i] = t
            self._event(Event(t, m.device_name(i), "trigger"))
            rest = float(m.scheme.simulation.t_end) - t
            bps = breakpoints(m.actuation[i], rest, engagement=True)
            self.new_breakpoints += [t + b for b in bps]

    def set_contacts(self, y: FloatArray) -> None:
        """The backlash states at the start."""
        m = self.m
        o = int(m.mi[I_BLM])
        for k, q in enumerate(m.backlash):
            m.mi[o + k] = elastic.contact_state(*self._relative(y, q))

    def flip(self, crossed: list[int]) -> None:
        """Lossy gears whose driving side changed at a located crossing (the loss moment is
        continuous there; the side is run state in the model buffer)."""
        o = int(self.m.mi[I_LGD])
        for q in crossed:
            self.m.mi[o + q] = -self.m.mi[o + q]

    def _event(self, ev: Event) -> None:
        """Events of one instant in the order of their devices' names (a device's own in
        the order they came): the same at every tolerance, however many resolves there
        found them."""
        i = len(self.events)
        while i > 0:
            p = self.events[i - 1]
            if p.time != ev.time or p.device <= ev.device:
                break
            i -= 1
        self.events.insert(i, ev)

    def sides(self, t: float, y: FloatArray, st: Structure) -> None:
        """Each rolling lossy gear drives from the side its moment says (MSL's tau_eta);
        one side is consistent (the loss is monotone in τ_a), so a wrong one is flipped."""
        m = self.m
        if not m.lossy:
            return
        g, _ = self.guards(t, y, st)
        o = m.n_fric + len(m.backlash) + len(m.triggers)
        self.flip([q for q in range(len(m.lossy)) if g[o + q] < 0])

    def _direction(self, i: int, moment: float) -> int:
        return 1 if self.m.fric_kind[i] == "one_way_clutch" or moment >= 0 else -1

    def resolve(
        self,
        t: float,
        y: FloatArray,
        st: Structure,
        try_lock: set[int],
        no_lock: frozenset[int] = frozenset(),
    ) -> tuple[FloatArray, Structure]:
        """The consistent state at (t, y): lock the candidates (and every engaged device
        that has no slip), then release the locked device most over its static capacity,
        one at a time, until every locked one holds (21); project the speeds."""
        m = self.m
        quick = None if no_lock else self._plain(t, y, st, try_lock)
        if quick is not None:
            lam, s, y2, loss = quick
            return self._settle(t, y, st, y2, loss, lam, s)
        lam, s, y2, loss = self._states(t, y, st, try_lock, no_lock)
        # an engaged device that the impact of a locking brought to zero slip locks with it
        # (a freewheel stopped a gear train on which a brake slipped): the states again, with
        # it a candidate from the start
        ms = self.capacities(t, y, st)
        still = SLIP_TOL * (1.0 + float(np.abs(y[: m.n]).max(initial=0.0)))
        before, after = m.slip(y), m.slip(y2)
        stopped = {
            i
            for i in range(m.n_fric)
            if lam[i] == 1
            and m.fric_kind[i] != "one_way_clutch"
            and i not in no_lock | try_lock
            and ms[i] > 0
            and abs(before[i]) > still
            and abs(after[i]) <= still
        }
        if stopped:
            try_lock = try_lock | stopped
            lam, s, y2, loss = self._states(t, y, st, try_lock, no_lock)
        # the lossy gears' driving sides of the final states may differ from those the
        # release saw (each trial sets them): with them, a locked device may be past its
        # limit (a clutch in a loop of two lossy gears was locked 2 % over its capacity)
        for _ in range(2 if m.lossy else 0):
            self.sides(t, y2, m.structure(tuple(lam), tuple(s)))
            if not self._over(t, y2, lam, s):
                break
            lam, s, y2, loss = self._states(t, y, st, try_lock, no_lock)
        return self._settle(t, y, st, y2, loss, lam, s)

    def _settle(
        self,
        t: float,
        y: FloatArray,
        st: Structure,
        y2: FloatArray,
        loss: float,
        lam: list[int],
        s: list[int],
    ) -> tuple[FloatArray, Structure]:
        """The states found by :meth:`resolve` taken: the projection's loss, the sides of
        the lossy gears, the events."""
        m = self.m
        self.w_lock += loss
        new = m.structure(tuple(lam), tuple(s))
        self.sides(t, y2, new)
        for i in range(m.n_fric):
            if lam[i] != st.lam[i]:
                kind = "lock" if lam[i] == 0 else "unlock"
                self._event(Event(t, m.device_name(i), kind))  # type: ignore[arg-type]
        return y2, new

    def _plain(
        self, t: float, y: FloatArray, st: Structure, try_lock: set[int]
    ) -> tuple[list[int], list[int], FloatArray, float] | None:
        """What :meth:`_states` finds where nothing is to be decided, at the cost of one
        projection and one look at the guards: the candidates lock, every other engaged
        device slips clear of zero slip (before and after the projection, the way it
        slips), and every locked device holds clear of its limit (21). None where any of
        that fails, or with lossy gears or a locked one-way clutch: then the full logic
        decides (its first trial is this one; the result is the same)."""
        m = self.m
        if m.lossy:
            return None
        owc = self._owc
        if owc is None:
            owc = self._owc = [k == "one_way_clutch" for k in m.fric_kind]
        ms = self.capacities(t, y, st).tolist()
        before = m.slip(y).tolist()
        still = SLIP_TOL * (1.0 + float(np.abs(y[: m.n]).max(initial=0.0)))
        lam, s = list(st.lam), list(st.s)
        for i in range(m.n_fric):
            v = before[i]
            if i in try_lock:
                if owc[i] or (lam[i] == 1 and ms[i] <= 0):
                    return None
                lam[i] = 0
            elif lam[i] == 0:
                if owc[i]:
                    return None
            elif owc[i]:  # free: it must run its free way clear of zero
                if s[i] != 1 or v <= still:
                    return None
            elif abs(v) > still:  # (20): it slips the way it slips
                s[i] = 1 if v > 0 else -1
            elif ms[i] > 0:  # engaged at zero slip: it would lock
                return None
        new = m.structure(tuple(lam), tuple(s))
        y2, loss = self.project(y, new)
        g, _ = self.guards(t, y2, new)
        caps = self.capacities(t, y2, new).tolist()
        gl = g[: m.n_fric].tolist()
        after = m.slip(y2).tolist()
        for i in range(m.n_fric):
            v = after[i]
            if lam[i] == 0:
                c = caps[i]
                if gl[i] <= LIMIT_TOL * (c if math.isfinite(c) and c > 0 else 1.0):
                    return None  # over its limit, or at it (it may be leaving)
            elif owc[i]:
                if v <= still:
                    return None
            elif abs(v) > still:
                if (1 if v > 0 else -1) != s[i]:
                    return None  # the projection turned it
            elif ms[i] > 0 or caps[i] > 0:
                return None  # the projection stopped it
        return lam, s, y2, loss

    def _states(
        self,
        t: float,
        y: FloatArray,
        st: Structure,
        try_lock: set[int],
        no_lock: frozenset[int],
    ) -> tuple[list[int], list[int], FloatArray, float]:
        """The states (lam, s) that hold at (t, y) from st, the speeds projected onto them
        and the kinetic energy that removes (see :meth:`resolve`)."""
        m = self.m
        ms = self.capacities(t, y, st).tolist()  # plain floats: cheaper to index
        slip = m.slip(y).tolist()
        still = SLIP_TOL * (1.0 + float(np.abs(y[: m.n]).max(initial=0.0)))
        lam = list(st.lam)
        s = list(st.s)
        owc = [k == "one_way_clutch" for k in m.fric_kind]
        for i in range(m.n_fric):
            # a slipping device slips in the direction of its slip (20); an open one may have
            # reversed unseen, and engaging it must make it slip, not lock with a jump. A
            # one-way clutch is free one way only (s = +1): the other way it locks
            if lam[i] == 1 and i not in try_lock and abs(slip[i]) > still and not owc[i]:
                s[i] = 1 if slip[i] > 0 else -1
        for i in range(m.n_fric):
            if i in no_lock or lam[i] == 0 or ms[i] <= 0:
                continue
            if i in try_lock or s[i] * slip[i] <= 0 or abs(slip[i]) <= still:
                lam[i] = 0
        released: set[int] = set(no_lock)
        relocked: set[int] = set()
        for _ in range(m.n_fric + 1):
            y2, loss = self._release(t, y, lam, s, released)
            released_with = list(s)
            # a slipping device keeps or takes the direction of its slip (one in the rounding
            # band, at zero slip, keeps its own: the sign of ~1e-16 rad/s is no direction)
            slip = m.slip(y2)
            for i in range(m.n_fric):
                if lam[i] == 1 and i not in released and abs(slip[i]) > still and not owc[i]:
                    s[i] = 1 if slip[i] > 0 else -1
            # a released device that an impulse left slipping slips the way it slips (its
            # moment before the release gave its direction): the moments again with it
            moved = [
                i
                for i in released
                if lam[i] == 1 and not owc[i] and abs(slip[i]) > still and s[i] * slip[i] < 0
            ]
            for i in moved:
                s[i] = -s[i]
            # released together, a device may find that its friction holds it after all
            stuck = self._start_directions(t, y2, lam, s, slip, still) - relocked - no_lock
            # a device turned to slip the other way changes the moments of the locked set:
            # if one is then past its limit, (21) again (a brake whose slip passed zero and
            # reversed loaded the clutch beside it past its capacity; a clutch whose slip an
            # impact reversed left a freewheel locked and pulling)
            turned = any(s[i] != released_with[i] for i in range(m.n_fric))
            over = turned and self._over(t, y2, lam, s)
            if not stuck and not moved and not over:
                break
            for i in stuck:
                lam[i] = 0
                released.discard(i)
            relocked |= stuck
        else:  # pragma: no cover - each pass locks one more device again, at most once
            y2, loss = self._release(t, y, lam, s, released)
        zero = [i for i in range(m.n_fric) if abs(slip[i]) <= still and (ms[i] > 0 or owc[i])]
        zero.sort(key=m.device_name)  # the search's trials in an order of their own
        if any(lam[i] == 1 for i in zero) and (
            not self._slips_hold(t, y2, lam, s, zero)
            or self._held_would_lock(
                st2 := m.structure(tuple(lam), tuple(s)), self.guards(t, y2, st2)[0], no_lock
            )
        ):
            found = self._search(t, y2, lam, s, zero, no_lock)
            if found is None:
                found = self._complementary(t, y2, lam, s, zero, no_lock)
            if found is not None:
                lam, s, y2, more = found
                loss += more  # from y2 on: the release's projection was a loss too
        return lam, s, y2, loss

    def _over(self, t: float, y: FloatArray, lam: list[int], s: list[int]) -> bool:
        """Whether a locked device is past its limit (21) in the states (lam, s) at (t, y)."""
        st = self.m.structure(tuple(lam), tuple(s))
        self.sides(t, y, st)
        g, _ = self.guards(t, y, st)
        return any(lam[i] == 0 and g[i] < 0 for i in range(self.m.n_fric))

    def _consistent(
        self, t: float, y_in: FloatArray, lam: list[int], s: list[int], zero: list[int]
    ) -> tuple[bool, FloatArray, float]:
        """Whether states (lam, s) hold at t: every locked device within its limit (21),
        none at its limit and leaving it, and every device in ``zero`` (at zero slip) that
        slips does so the way its slip starts (22; a free one-way clutch: its free way).
        Also the speeds projected onto the locked set, and the energy that removes."""
        m = self.m
        st = m.structure(tuple(lam), tuple(s))
        y, loss = self.project(y_in, st)
        self.sides(t, y, st)
        g, _ = self.guards(t, y, st)
        if any(lam[i] == 0 and g[i] < 0 for i in range(m.n_fric)):
            return False, y, loss
        if m.lossy:  # a rolling lossy gear drives from one side: the one sides() set holds
            o = m.n_fric + len(m.backlash) + len(m.triggers)
            tol = LIMIT_TOL * (1.0 + float(np.abs(self.moments(t, y, st)).max(initial=0.0)))
            if any(g[o + q] < -tol for q in range(len(m.lossy))):
                return False, y, loss
        if self._leaving(t, y, st, g, self.capacities(t, y, st)):
            return False, y, loss
        return self._slips_hold(t, y, lam, s, zero), y, loss

    def _held_would_lock(
        self, st: Structure, g: FloatArray, no_lock: frozenset[int] = frozenset()
    ) -> bool:
        """Whether a slipping device whose slip the locked set holds at zero would fit if it
        locked (its guard, the margin of that moment over its limit, below zero), and may
        lock (not just released): then these states do not hold."""
        o = int(st.si[S_HLD])
        return any(
            st.lam[i] == 1 and st.si[o + i] >= 0 and g[i] < 0 and i not in no_lock
            for i in range(self.m.n_fric)
        )

    def _slips_hold(
        self, t: float, y: FloatArray, lam: list[int], s: list[int], zero: list[int]
    ) -> bool:
        """Whether every device in ``zero`` (at zero slip) that slips does so the way its
        slip starts (22; a free one-way clutch: its free way)."""
        m = self.m
        st = m.structure(tuple(lam), tuple(s))
        f = eval_rhs(t, y, m.mf, m.mi, st.sf, st.si)
        rate = m.slip(f)
        tol = self.rate_tol(f, self.capacities(t, y, st))
        return all(lam[i] == 0 or s[i] * rate[i] >= -tol[i] for i in zero)

    def _search(
        self,
        t: float,
        y_in: FloatArray,
        lam: list[int],
        s: list[int],
        zero: list[int],
        no_lock: frozenset[int],
    ) -> tuple[list[int], list[int], FloatArray, float] | None:
        """When releasing one device at a time ends in states that do not hold (devices at
        zero slip share what the locked set no longer carries, and a one-way clutch set
        free while a clutch keeps slipping may have to run its blocked way): the states of
        the devices at zero slip that hold, those with most locked first; None if none
        does, or if there are more than SEARCH_MAX of them."""
        m = self.m
        if len(zero) > SEARCH_MAX:
            return None
        options = []
        for i in zero:
            ways = [(1, 1)] if m.fric_kind[i] == "one_way_clutch" else [(1, 1), (1, -1)]
            options.append(ways if i in no_lock else [(0, s[i])] + ways)
        combos = sorted(itertools.product(*options), key=lambda c: sum(a for a, _ in c))
        for combo in combos:
            lam2, s2 = list(lam), list(s)
            for i, (a, b) in zip(zero, combo, strict=True):
                lam2[i], s2[i] = a, b
            ok, y, loss = self._consistent(t, y_in, lam2, s2, zero)
            if ok:
                return lam2, s2, y, loss
        return None

    def _complementary(
        self,
        t: float,
        y: FloatArray,
        lam: list[int],
        s: list[int],
        zero: list[int],
        no_lock: frozenset[int],
    ) -> tuple[list[int], list[int], FloatArray, float] | None:
        """The states of the devices at zero slip as one complementarity problem, where the
        search cannot (too many devices, or none of its trials holds); see :meth:`_box`.
        A lossy gear's loss among them is no box (its limits depend on its mesh moment):
        each of its states (stuck, rolling either way) is tried, the others solved with it.
        None if no states found so hold."""
        m = self.m
        flg = int(m.mi[I_FLG])
        geared = [i for i in zero if int(m.mi[flg + i]) >= 0]
        rest = [i for i in zero if i not in geared]
        if not rest or len(geared) > COMPLEMENT_GEARS:
            return None
        options = [([] if i in no_lock else [(0, s[i])]) + [(1, 1), (1, -1)] for i in geared]
        for combo in itertools.product(*options):
            lam_c, s_c = list(lam), list(s)
            for i, (a, b) in zip(geared, combo, strict=True):
                lam_c[i], s_c[i] = a, b
            found = self._box(t, y, lam_c, s_c, rest, zero, no_lock)
            if found is not None:
                return found
        return None

    def _box(
        self,
        t: float,
        y: FloatArray,
        lam: list[int],
        s: list[int],
        zero: list[int],
        every: list[int],
        no_lock: frozenset[int],
    ) -> tuple[list[int], list[int], FloatArray, float] | None:
        """The states of the friction devices ``zero`` at zero slip (22), the others as in
        (lam, s). Their slip rates are affine in their moments, r = b - D M (D = C^T P J^-1
        C: their columns C of the SRM, P the projection onto the other constraints,
        symmetric and positive semidefinite); (21)-(22) ask for each: |M| <= its static
        capacity and r = 0 (locked), or M at the limit and r the way it pushes (slipping; a
        one-way clutch: M <= 0, free where r > 0). That is the minimum of M^T D M / 2 -
        b^T M over the box of the limits (a bounded least-squares problem), whose rates are
        unique even where the split of the moments is not. A device that slips from a
        static limit above its kinetic moment slips at that moment; the others are solved
        again with it, until none more slips. The states found, if those of all of
        ``every`` (at zero slip) then hold (:meth:`_consistent`), else None."""
        m = self.m
        owc = np.array([m.fric_kind[i] == "one_way_clutch" for i in zero])
        lam_b, s_b = list(lam), list(s)
        for i in zero:  # every one slipping, the positive way: the moments where M = 0 ...
            lam_b[i], s_b[i] = 1, 1
        st = m.structure(tuple(lam_b), tuple(s_b))
        f = eval_rhs(t, y, m.mf, m.mi, st.sf, st.si)
        kinetic = self.moments(t, y, st)[zero]
        D = np.empty((len(zero), len(zero)))
        for q, j in enumerate(zero):  # ... and how each moment moves the slips
            col = m.srm.A[:, m.fric[j]]
            v = np.zeros_like(y)
            v[: m.n] = np.asarray(col.toarray() if hasattr(col, "toarray") else col).ravel()
            v[: m.n] /= m.J
            pv, _ = self.project(v, st)
            D[:, q] = m.slip(pv)[zero]
        D = 0.5 * (D + D.T)
        b = m.slip(f)[zero] + D @ kinetic
        static = self.capacities(t, y, st)[zero]
        if np.any(~owc & ~(static > 0.0)):  # an open device has no box (nor a guard)
            return None
        tol = self.rate_tol(f, self.capacities(t, y, st))[zero]
        lo = np.where(owc, -np.inf, -static)
        hi = np.where(owc, 0.0, static)
        way = np.zeros(len(zero), dtype=np.int64)  # fixed at the kinetic moment: +1, -1
        for _ in range(len(zero) + 1):
            fixed = way != 0
            M = np.where(fixed, way * np.abs(kinetic), 0.0)
            free = ~fixed
            if free.any():
                M[free] = _box_minimum(
                    D[np.ix_(free, free)],
                    b[free] - D[np.ix_(free, fixed)] @ M[fixed],
                    lo[free],
                    hi[free],
                )
            rate = b - D @ M
            slips = (np.abs(rate) > tol) & ~owc | owc & (rate > tol)
            new = slips & ~fixed & ~owc & (static > np.abs(kinetic))
            if not new.any():
                break
            way[new] = np.where(rate[new] > 0, 1, -1)
        lam2, s2 = list(lam), list(s)
        for q, i in enumerate(zero):
            if slips[q]:
                lam2[i], s2[i] = 1, 1 if owc[q] or rate[q] > 0 else -1
            elif i in no_lock:
                return None  # released now, its friction would hold it: not these states
            else:
                lam2[i] = 0
        ok, y2, loss = self._consistent(t, y, lam2, s2, every)
        return (lam2, s2, y2, loss) if ok else None

    def _release(
        self, t: float, y_in: FloatArray, lam: list[int], s: list[int], released: set[int]
    ) -> tuple[FloatArray, float]:
        """Release the locked device most over its static capacity, one at a time, until
        every locked one holds (21); the speeds projected onto what stays locked (from
        y_in, the speeds before any trial, with the impulses of released one-way clutches
        that would run their blocked way), and the kinetic energy that removes."""
        m = self.m
        base = y_in
        still = SLIP_TOL * (1.0 + float(np.abs(y_in[: m.n]).max(initial=0.0)))
        carried: set[int] = set()
        for _ in range(2 * m.n_fric + 2):
            new = m.structure(tuple(lam), tuple(s))
            y, loss = self.project(base, new)
            # a released one-way clutch that would run its blocked way carried the impulse of
            # the locking (it pushes through an impact, whatever it pulls after): the speeds
            # are projected with it locked, and it is free from there, at zero slip. All that
            # carried one so far together, from the speeds before the impact (one at a time,
            # the second undid the first: a freewheel stopped a gear train, the next one
            # pulled it on, and the first was left running its blocked way)
            # until none is left: one carried may leave another running its blocked way
            blocked = set(self._blocked(released, lam, y, still))
            while blocked - carried:
                carried |= blocked
                lam2 = list(lam)
                for i in carried:
                    lam2[i] = 0
                base, _ = self.project(y_in, m.structure(tuple(lam2), tuple(s)))
                y, _ = self.project(base, new)
                loss = kinetic_energy(y_in[: m.n], m.J) - kinetic_energy(y[: m.n], m.J)
                blocked = set(self._blocked(released, lam, y, still))
            self.sides(t, y, new)
            g, _ = self.guards(t, y, new)
            gl = g[: m.n_fric].tolist()
            over = [i for i in range(m.n_fric) if lam[i] == 0 and gl[i] < 0]
            caps = self.capacities(t, y, new)
            if not over:
                over = self._leaving(t, y, new, g, caps)
            if not over:
                return y, loss
            moments = self.moments(t, y, new)
            # the least margin: the largest moment relative to the capacity
            ratio = {
                i: (np.inf if not np.isfinite(caps[i]) or caps[i] <= 0 else -g[i] / caps[i])
                for i in over
            }
            worst = max(over, key=lambda i: ratio[i])
            lam[worst] = 1
            released.add(worst)
            s[worst] = self._direction(worst, float(moments[worst]))
        raise SimulationError(  # pragma: no cover - each pass releases one device
            f"no consistent clutch state found at t = {t:.9g} s for "
            + ", ".join(m.device_name(i) for i in range(m.n_fric) if lam[i] == 0)
        )

    def _blocked(
        self, released: set[int], lam: list[int], y: FloatArray, still: float
    ) -> list[int]:
        """The released one-way clutches whose slip at y runs their blocked way."""
        m = self.m
        owc = [i for i in released if lam[i] == 1 and m.fric_kind[i] == "one_way_clutch"]
        if not owc:
            return []
        slip = m.slip(y)
        return [i for i in owc if float(slip[i]) < -still]

    def _leaving(
        self, t: float, y: FloatArray, st: Structure, g: FloatArray, caps: FloatArray
    ) -> list[int]:
        """Locked devices exactly at their limit (a parallel set saturates in all its
        members at once, and releasing one leaves the others there) whose margin falls
        from t on: they go too. The stepper would see such a margin fall only at its first
        sample inside the next step, and miss it if it comes back before that."""
        m = self.m
        # a clutch's margin relative to its capacity; a one-way clutch's (-M) to 1 N·m
        scale = [c if np.isfinite(c) and c > 0 else 1.0 for c in caps.tolist()]
        edge = [i for i in range(m.n_fric) if st.lam[i] == 0 and g[i] <= LIMIT_TOL * scale[i]]
        dt = LIMIT_STEP * max(1.0, float(m.scheme.simulation.t_end))
        # a one-way clutch that carries nothing is at its limit too (its guard is -M plus
        # its rounding band): where its share of a split is zero and turns to pulling (a
        # clutch locked beside it as its capacity rises from zero) it leaves. Not while a
        # clutch slips at zero slip: the way its friction comes is not known yet
        owc = [
            i
            for i in range(m.n_fric)
            if st.lam[i] == 0 and m.fric_kind[i] == "one_way_clutch" and i not in edge
        ]
        if owc:
            slip = m.slip(y)
            still = SLIP_TOL * (1.0 + float(np.abs(y[: m.n]).max(initial=0.0)))
            later = self.capacities(t + dt, y, st)
            if not any(
                st.lam[i] == 1
                and m.fric_kind[i] != "one_way_clutch"
                and abs(slip[i]) <= still
                and (caps[i] > 0 or later[i] > 0)
                for i in range(m.n_fric)
            ):
                moments = self.moments(t, y, st)
                edge += [i for i in owc if -moments[i] <= LIMIT_TOL]
        if not edge:
            return []
        f = eval_rhs(t, y, m.mf, m.mi, st.sf, st.si)
        g2, _ = self.guards(t + dt, y + dt * f, st)
        return [i for i in edge if g2[i] < g[i] - LIMIT_TOL * scale[i]]

    def _start_directions(
        self, t: float, y: FloatArray, lam: list[int], s: list[int], slip: FloatArray, still: float
    ) -> set[int]:
        """Devices that slip at zero slip (released now, or engaged at none) slip the way
        their slip starts, against their friction (22): s * d(slip)/dt >= 0. Released
        together, devices share what the locked set no longer carries, and the sign of a
        moment before the release can be the wrong way round for one of them: then the
        friction would drive. Such a device is turned, the one most the wrong way first,
        each at most once. Returns those that cannot slip either way: their friction holds
        them, and they lock again."""
        m = self.m
        zero = [
            i
            for i in range(m.n_fric)
            if lam[i] == 1 and abs(slip[i]) <= still and m.fric_kind[i] != "one_way_clutch"
        ]
        if zero:
            ms = self.capacities(t, y, m.structure(tuple(lam), tuple(s)))
            zero = [i for i in zero if ms[i] > 0]
        turned: set[int] = set()
        for _ in range(len(zero)):
            st = m.structure(tuple(lam), tuple(s))
            f = eval_rhs(t, y, m.mf, m.mi, st.sf, st.si)
            rate = m.slip(f)
            tol = self.rate_tol(f, ms)
            wrong = [i for i in zero if s[i] * rate[i] < -tol[i]]
            fresh = [i for i in wrong if i not in turned]
            if not fresh:
                return set(wrong)
            i = min(fresh, key=lambda i: s[i] * rate[i])
            s[i] = -s[i]
            turned.add(i)
        return set()

    def apply(
        self, t: float, y: FloatArray, st: Structure, crossed: list[int]
    ) -> tuple[FloatArray, Structure]:
        """Guard crossings at t: a slipping device tries to lock (22), a locked one is
        released (21) in the direction of its moment; an open clutch's slip reverses."""
        m = self.m
        lam = list(st.lam)
        s = list(st.s)
        ms = self.capacities(t, y, st)
        try_lock: set[int] = set()
        release = [i for i in crossed if lam[i] == 0]
        for i in crossed:
            if lam[i] == 1:
                if ms[i] > 0:
                    try_lock.add(i)
                else:
                    s[i] = -s[i]
        if release:
            moments = self.moments(t, y, st)
            for i in release:
                lam[i] = 1
                s[i] = self._direction(i, float(moments[i]))
                self._event(Event(t, m.device_name(i), "unlock"))
            st = m.structure(tuple(lam), tuple(s))
            return self.resolve(t, y, st, try_lock, frozenset(release))
        st = m.structure(tuple(lam), tuple(s))
        return self.resolve(t, y, st, try_lock)

    def initial(self, init: InitialState | None = None) -> tuple[FloatArray, Structure]:
        """Speeds and state at t = 0 (see :func:`vsdyn.structure.initial_state`; ``init``
        if the checks computed it)."""
        m = self.m
        omega, locked_cols, _ = init or initial_state(m.scheme, m.srm)
        y = np.zeros(m.size)
        y[: m.n] = omega
        y[m.n : m.n + m.n_elastic] = m.torque0
        y[m.n + m.n_elastic : m.n_err] = m.temperature0
        m.mi[int(m.mi[I_LGD]) : int(m.mi[I_LGD]) + len(m.lossy)] = 1  # link a drives
        locked = set(locked_cols)
        lam = tuple(0 if c in locked else 1 for c in m.fric)
        slip = m.slip(y)
        s = tuple(
            1 if (m.fric_kind[i] == "one_way_clutch" or slip[i] >= 0) else -1
            for i in range(m.n_fric)
        )
        y, st = self.resolve(0.0, y, m.structure(lam, s), set())
        self.set_contacts(y)
        self.events.clear()  # the starting state is not an event, a trigger that holds is
        if m.triggers:  # armed (run state in the model buffer), then fired if they hold
            m.mf[int(m.mi[F_TRT]) + np.asarray(m.triggers, dtype=np.int64)] = np.inf
            g, _ = self.guards(0.0, y, st)
            o = m.n_fric + len(m.backlash)
            self.fire(0.0, [k for k in range(len(m.triggers)) if g[o + k] <= 0.0])
        self.w_lock = 0.0  # nor is its projection a loss of the run
        return y, st
