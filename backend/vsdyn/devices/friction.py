"""Friction devices of variable structure: clutch (two links), brake (one link, to the
ground), one-way clutch, bearing friction (to the ground). Each adds only its law; the
lock/slip machine that uses the guards below lives once, in :mod:`vsdyn.switching`.

* The friction law (20), M_F(t, |Δω|, T): a base moment C (``capacity``, or MSL's
  ``cgeo * fn_max``) times the actuation e(t) (``engagement`` or MSL's ``f_normalized``,
  values below 0 mean 0) times μ(|Δω|) (``mu_pos``, piecewise linear, held at the ends;
  1 with ``capacity``, MSL's 0.5 with ``fn_max`` when not given) times μ_T(T) (a table over
  the device's temperature, 1 without). Static (lock, breakaway):
  C e μ(0) μ_T(T) * static_factor * peak.
* Slipping (λ = 1): M_F * s on the first link, s the sign of the slip speed. A law with
  no static moment (μ(0) = 0) is continuous through zero slip: it takes the slip's own
  sign and never sticks. A one-way clutch slips with no moment.
* Heat (optional, ``heat_capacity``): C_th dT/dt = M_F Δω - G (T - T_ambient), a state per
  device (``temperature.<id>``).
* Locked (λ = 0): a rigid constraint whose moment comes from (17). A locked set may be
  statically indeterminate (two brakes joined by a shaft, a one-way clutch beside a
  friction clutch): its moments are split by least squares weighted by the static
  capacities, min sum M_k^2 / C_k (for parallel devices the split in proportion to
  capacity). Where that puts a friction device past its static capacity while another
  split respects every capacity (a loop of a brake on each of two masses and a clutch
  between them), the split is the one within the limits nearest to it (the same objective,
  see :func:`_feasible_split`): the set holds while any split holds.
* Guards, positive while the state holds: s * slip (22) when slipping; static capacity
  - |M| (21) when locked; -M for a locked one-way clutch (it may only push); each with a
  band of CAPACITY_TOL (OWC_TOL for a one-way clutch, whose split share is rounded more),
  so that one locked at its limit is not released by rounding. A
  device whose slip the locked set holds at zero: the moment it would carry if locked.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any, ClassVar, Literal, TypeAlias

import numpy as np
from numba import njit

from vsdyn.devices import lossy
from vsdyn.devices.loads import signal
from vsdyn.layout import (
    F_CAP,
    F_FRC,
    F_HC,
    F_HG,
    F_MUN,
    F_RLG,
    F_RLK,
    F_SF,
    F_TA,
    F_TRC,
    F_TRS,
    F_TRT,
    F_TRV,
    H_N,
    H_NBL,
    H_NCV,
    H_NF,
    H_NG,
    H_NLG,
    H_NRL,
    H_NT,
    H_NTC,
    H_NTR,
    I_FLG,
    I_FRI,
    I_FRP,
    I_FRS,
    I_KNS,
    I_MTL,
    I_MTO,
    I_MUL,
    I_MUN,
    I_MUO,
    I_OWC,
    I_RLF,
    I_RLM,
    I_THF,
    I_THS,
    I_TRF,
    I_TRI,
    I_TRP,
    S_ACT,
    S_C,
    S_DEP,
    S_HC,
    S_HLD,
    S_INV,
    S_INVF,
    S_K,
    S_LAM,
    S_LGP,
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
    Buffers,
    FloatArray,
    IntArray,
)
from vsdyn.params import DeviceBase, Model, Num, Signal, ThermalMass, param
from vsdyn.signals import interp, interp_on, margin, segment

# a locked moment may exceed the static capacity by this fraction before it slips
CAPACITY_TOL = 1e-12
# weight of a one-way clutch in the split of a statically indeterminate set, relative to
# the friction devices' capacities: it carries what it can, the clutches the rest
OWC_WEIGHT = 1e6
# ... so its moment in the split is rounded to about eps * OWC_WEIGHT of the moments there:
# a locked one may pull by that band (where it locks, its share is zero)
OWC_TOL = CAPACITY_TOL + 16.0 * 2.220446049250313e-16 * OWC_WEIGHT
# where the least-squares split of a statically indeterminate set puts a device past its
# capacity, a split within every limit is searched for: over the faces of the active limits
# up to this many dependent devices, by Goldfarb and Idnani's dual method beyond
FEASIBLE_ND = 3
# a slip rate within rounding of the masses' rates (relative to the largest of them, or 1)
RATE_EPS = 64.0 * 2.220446049250313e-16


Table = list[tuple[Num, Num]]
# MSL's default friction coefficient of Clutch and Brake (mu_pos = [0, 0.5])
MSL_MU = 0.5


def table_value(tab: Table | None, x: float, default: float = 1.0) -> float:
    """A [x, value] table at x, piecewise linear and held at the ends (the kernel's)."""
    if not tab:
        return default
    xs, vs = zip(*tab, strict=True)
    return float(np.interp(x, xs, vs))


def _table_rules(name: str, tab: Table | None, what: str) -> Iterator[tuple[str, str]]:
    if tab is None:
        return
    if len(tab) < 1:
        yield name, f"{name} needs at least one row [x, value]"
    elif any(b[0] <= a[0] for a, b in zip(tab, tab[1:], strict=False)):
        yield name, f"{name}: the first column ({what}) must increase"
    elif min(v for _, v in tab) < 0:
        yield name, f"{name}: values must be >= 0 (a negative friction would drive)"


class _Law(DeviceBase):
    """A friction-family device: what the kernel's friction law reads of it, with the
    defaults of a device without actuation, mu table, heat or rules of its own."""

    GROUP: ClassVar[str] = "friction"

    def base_moment(self) -> float:
        return 1.0

    def actuation(self) -> Signal:
        return 1.0

    def mu_table(self) -> Table | None:
        return None

    def static_multiplier(self) -> float:
        return 1.0

    def thermal(self) -> bool:
        return False

    def rules(self) -> Iterator[tuple[str, str]]:
        return iter(())


class _Thermal(_Law, ThermalMass):
    mu_temperature: Table | None = param(
        "Factor on the friction coefficient over temperature: rows [T (K), factor]",
        default=None,
    )

    def thermal(self) -> bool:
        return self.heat_capacity is not None

    def thermal_rules(self) -> Iterator[tuple[str, str]]:
        # the initial temperature too: a friction device without heat keeps none
        yield from self.heat_rules(
            {
                "temperature0": self.temperature0 is not None,
                "mu_temperature": self.mu_temperature is not None,
            }
        )
        yield from _table_rules("mu_temperature", self.mu_temperature, "temperature")


class Trigger(Model):
    """A condition on the state that starts the device's engagement profile (a shift
    schedule): the profile runs from the instant the watched series crosses the value."""

    series: str = param(
        "Watched series: omega.<mass>, slip.<friction device> (its slip speed), "
        "torque.<elastic device> (M_Y) or temperature.<device>"
    )
    above: Num | None = param("Fires when the series rises above this value", default=None)
    below: Num | None = param("Fires when the series falls below this value", default=None)
    ratio_to: str | None = param(
        "Compare series / ratio_to instead (e.g. a speed ratio; ratio_to must stay > 0)",
        default=None,
    )

    @property
    def value(self) -> float:
        return float(self.above if self.above is not None else (self.below or 0.0))

    @property
    def sense(self) -> float:
        return 1.0 if self.above is not None else -1.0


class _Friction(_Thermal):
    capacity: Num | None = param(
        "Kinetic friction moment at engagement 1 (per unit mu if mu_pos is given); or give fn_max",
        "N·m",
        ge=0.0,
        default=None,
    )
    engagement: Signal = param("Engagement 0..1 over time (values below 0 mean 0)", default=1.0)
    static_factor: Num = param("Static / kinetic capacity", ge=1.0, default=1.0)
    friction_area: Num | None = param(
        "Friction area; enables specific friction power and work", "m²", gt=0.0, default=None
    )
    fn_max: Num | None = param(
        "Maximum normal force (MSL): moment cgeo mu fn_max f_normalized; instead of capacity",
        "N",
        ge=0.0,
        default=None,
    )
    cgeo: Num = param(
        "Geometry constant (MSL): friction surfaces x mean radius, with fn_max",
        "m",
        ge=0.0,
        default=1.0,
    )
    f_normalized: Signal | None = param(
        "Normalised normal force 0..1 over time (MSL's name for engagement)", default=None
    )
    mu_pos: Table | None = param(
        "Friction coefficient over slip speed: rows [|Δω| (rad/s), mu] "
        "(default 1 with capacity, 0.5 with fn_max as in MSL)",
        default=None,
    )
    peak: Num = param("Static mu0 = peak * mu(0) (MSL)", ge=1.0, default=1.0)
    trigger: Trigger | None = param(
        "Start the engagement profile when a condition on the state holds (held at its "
        "value at 0 until then); a located event",
        default=None,
    )

    def base_moment(self) -> float:
        """C: capacity, or cgeo * fn_max."""
        if self.capacity is not None:
            return float(self.capacity)
        return float(self.cgeo * (self.fn_max or 0.0))

    def actuation(self) -> Signal:
        return self.f_normalized if self.f_normalized is not None else self.engagement

    def mu_table(self) -> Table | None:
        if self.mu_pos is None and self.capacity is None:
            return [(0.0, MSL_MU)]
        return self.mu_pos

    def static_multiplier(self) -> float:
        """Static capacity / (C e) at the start temperature's factor 1: factor * peak * mu(0)."""
        return self.static_factor * self.peak * table_value(self.mu_table(), 0.0)

    def rules(self) -> Iterator[tuple[str, str]]:
        """Rules between fields (validate reports them with the device's path)."""
        if (self.capacity is None) == (self.fn_max is None):
            yield "capacity", "give either capacity or fn_max (with cgeo), not both or none"
        # (values, not presence: a saved scheme holds every default)
        if self.capacity is not None and self.cgeo != 1.0:
            yield "cgeo", "cgeo applies with fn_max only"
        if self.f_normalized is not None and self.engagement != 1.0:
            yield "f_normalized", "give engagement or f_normalized (the same signal), not both"
        if self.peak != 1.0 and self.static_factor != 1.0:
            yield "peak", "give static_factor or peak (the same factor), not both"
        yield from _table_rules("mu_pos", self.mu_pos, "slip speed")
        yield from self.thermal_rules()
        if self.trigger is not None and (self.trigger.above is None) == (
            self.trigger.below is None
        ):
            yield "trigger", "a trigger needs either above or below (one value)"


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


class BearingFriction(_Law):
    """MSL BearingFriction: a moment tau(|ω|) against the rotation of its mass (to the
    ground), sticking at zero speed up to peak * tau(0)."""

    kind: Literal["bearing_friction"]
    tau_pos: Table = param(
        "Friction moment over speed: rows [|ω| (rad/s), tau (N·m)], piecewise linear, "
        "held at the ends",
        min_length=1,
    )
    peak: Num = param("Static moment = peak * tau(0)", ge=1.0, default=1.0)
    LINKS: ClassVar[tuple[str, ...]] = ("a",)

    def coefficients(self) -> list[float]:
        return [1.0]

    def mu_table(self) -> Table | None:
        return self.tau_pos

    def static_multiplier(self) -> float:
        return self.peak * table_value(self.tau_pos, 0.0)

    def rules(self) -> Iterator[tuple[str, str]]:
        yield from _table_rules("tau_pos", self.tau_pos, "speed")


GRAVITY = 9.80665  # m/s², standard gravity


class RoadLoad(_Law):
    """The road loads of a vehicle reduced to the rotation of its wheel mass (to the
    ground): rolling resistance f m g r, which holds a standing vehicle like a brake,
    the grade m g r sin(grade) and the air drag rho/2 cd_a r^3 w|w|. The vehicle's own
    inertia m r^2 belongs to the mass."""

    kind: Literal["road_load"]
    vehicle_mass: Num = param("Vehicle mass m", "kg", gt=0.0)
    wheel_radius: Num = param("Rolling radius r of the driven wheels", "m", gt=0.0)
    rolling_resistance: Num = param("Rolling resistance coefficient f", ge=0.0, default=0.0)
    grade: Num = param("Road grade angle (positive uphill for w > 0)", "rad", default=0.0)
    cd_a: Num = param("Drag area c_d A", "m²", ge=0.0, default=0.0)
    air_density: Num = param("Air density rho", "kg/m³", gt=0.0, default=1.2)
    LINKS: ClassVar[tuple[str, ...]] = ("a",)

    def coefficients(self) -> list[float]:
        return [1.0]

    def base_moment(self) -> float:
        return self.rolling_resistance * self.vehicle_mass * GRAVITY * self.wheel_radius

    def grade_moment(self) -> float:
        return -self.vehicle_mass * GRAVITY * self.wheel_radius * math.sin(self.grade)

    def drag(self) -> float:
        """k of the air drag moment -k w|w|."""
        return 0.5 * self.air_density * self.cd_a * self.wheel_radius**3


class OneWayClutch(_Law):
    """Free while omega_a > omega_b; locks when omega_a reaches omega_b, carries M <= 0."""

    kind: Literal["one_way_clutch"]
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]

    def base_moment(self) -> float:
        return 0.0


class WheelContact(_Law):
    """Wheel-road contact (the paper's third kind of variable-structure device): friction
    between a wheel mass and the vehicle reduced to rotation at the wheel (J = m r^2), of
    capacity mu N r. mu is a table over the slip ratio |Δω| / max(|ω_vehicle|,
    reference_speed); the contact holds up to peak * mu(0) N r and slips beyond it, so
    wheel spin at launch and sliding under braking are located events."""

    kind: Literal["wheel_contact"]
    normal_load: Num = param("Normal load N on the wheel(s)", "N", gt=0.0)
    wheel_radius: Num = param("Rolling radius r", "m", gt=0.0)
    mu_slip: Table = param(
        "Friction coefficient over the slip ratio: rows [|s|, mu], piecewise linear, held at "
        "the ends (s = Δω / ω_vehicle)",
        min_length=1,
    )
    peak: Num = param("Static coefficient = peak * mu(0)", ge=1.0, default=1.0)
    reference_speed: Num = param(
        "Floor of the vehicle speed in the slip ratio (near standstill)",
        "rad/s",
        gt=0.0,
        default=1.0,
    )
    LINKS: ClassVar[tuple[str, ...]] = ("wheel", "vehicle")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]

    def base_moment(self) -> float:
        return self.normal_load * self.wheel_radius

    def mu_table(self) -> Table | None:
        return self.mu_slip

    def static_multiplier(self) -> float:
        return self.peak * table_value(self.mu_slip, 0.0)

    def rules(self) -> Iterator[tuple[str, str]]:
        yield from _table_rules("mu_slip", self.mu_slip, "slip ratio")


FrictionDevice: TypeAlias = (
    Clutch | Brake | BearingFriction | RoadLoad | WheelContact | OneWayClutch
)


def trigger_terms(
    name: str, masses: list[str], fric: list[str], elastic: list[str], thermal: list[str]
) -> list[tuple[int, float]] | None:
    """A watched series as (index in the state vector, coefficient) terms; None if the
    name is none of the trigger's series. Slip terms are (-1 - mass, coefficient) pairs
    resolved by the caller from the SRM column."""
    kind, _, ident = name.partition(".")
    n, e = len(masses), len(elastic)
    if kind == "omega" and ident in masses:
        return [(masses.index(ident), 1.0)]
    if kind == "torque" and ident in elastic:
        return [(n + elastic.index(ident), 1.0)]
    if kind == "temperature" and ident in thermal:
        return [(n + e + thermal.index(ident), 1.0)]
    if kind == "slip" and ident in fric:
        return [(-1 - fric.index(ident), 1.0)]
    return None


def pack_triggers(
    b: Buffers,
    fd: list[FrictionDevice],
    terms: Any,
) -> list[int]:
    """The shift triggers into the model buffers: for each, the watched linear sum of the
    state (``terms(name)`` gives its (index, coefficient) pairs), its threshold and sense.
    Returns the friction devices that have one."""
    trig = [i for i, d in enumerate(fd) if getattr(d, "trigger", None) is not None]
    ptr, idx, coef, val, sense = [0], [], [], [], []
    for i in trig:
        tr: Any = fd[i].trigger  # type: ignore[union-attr]
        pairs = list(terms(tr.series))
        if tr.ratio_to is not None:  # series / ratio_to > v  <=>  series - v ratio_to > 0
            pairs += [(k, -tr.value * c) for k, c in terms(tr.ratio_to)]
            val.append(0.0)
        else:
            val.append(tr.value)
        for k, c in pairs:
            idx.append(k)
            coef.append(c)
        ptr.append(len(idx))
        sense.append(tr.sense)
    start = np.zeros(len(fd))
    start[trig] = np.inf  # armed: the profile waits at its value at 0
    b.ints(I_TRF, trig)
    b.ints(I_TRP, ptr)
    b.ints(I_TRI, idx)
    b.floats(F_TRC, coef)
    b.floats(F_TRV, val)
    b.floats(F_TRS, sense)
    b.floats(F_TRT, start)
    b.head[H_NTR] = len(trig)
    b.head[H_NG] += len(trig)
    return trig


def pack_roads(b: Buffers, fd: list[FrictionDevice], index: dict[str, int]) -> None:
    """The grade and air drag moments of the road loads into the model buffers."""
    roads: list[Any] = [d for d in fd if isinstance(d, RoadLoad)]
    b.ints(I_RLM, [index[d.links[0]] for d in roads])
    b.ints(I_RLF, [i for i, d in enumerate(fd) if isinstance(d, RoadLoad)])
    b.floats(F_RLG, [d.grade_moment() for d in roads])
    b.floats(F_RLK, [d.drag() for d in roads])
    b.head[H_NRL] = len(roads)


@njit(cache=True, error_model="numpy", inline="always")
def add_roads(y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int) -> float:
    """Grade and air drag of the road loads into M_(j) at w[oF:]; returns their power."""
    p = 0.0
    orlm, orlg, orlk = mi[I_RLM], mi[F_RLG], mi[F_RLK]
    for q in range(mi[H_NRL]):
        j = mi[orlm + q]
        v = y[j]
        m = mf[orlg + q] - mf[orlk + q] * v * abs(v)
        w[oF + j] += m
        p += m * v
    return p


@njit(cache=True, error_model="numpy", inline="always")
def road_total(q: int, y: FloatArray, mf: FloatArray, mi: IntArray, m_roll: float) -> float:
    """The whole moment of road load q in its device's sign (positive brakes w > 0): the
    rolling resistance's moment m_roll less the grade and drag moments on the mass."""
    v: float = y[mi[mi[I_RLM] + q]]
    m: float = mf[mi[F_RLG] + q] - mf[mi[F_RLK] + q] * v * abs(v)
    return m_roll - m


def pack_wheels(b: Buffers, fd: list[FrictionDevice], index: dict[str, int]) -> None:
    """The slip-ratio normalisation of the wheel contacts' mu tables."""
    wheel = [isinstance(d, WheelContact) for d in fd]
    b.ints(I_MUN, [index[d.links[1]] if w else -1 for d, w in zip(fd, wheel, strict=True)])
    b.floats(F_MUN, [getattr(d, "reference_speed", 1.0) for d in fd])


def pack(b: Buffers, fd: list[FrictionDevice], n_err: int) -> list[int]:
    """The friction laws' tables and thermal data into the model buffers; returns the
    indices (in the friction devices) of those with a temperature state. Temperatures
    are states n_err, n_err + 1, ... (after the speeds and elastic moments)."""
    thermal = [i for i, d in enumerate(fd) if d.thermal()]
    mu_o: list[int] = []
    mu_l: list[int] = []
    mt_o: list[int] = []
    mt_l: list[int] = []
    for d in fd:
        for tab, o, ln in (
            (d.mu_table(), mu_o, mu_l),
            (getattr(d, "mu_temperature", None), mt_o, mt_l),
        ):
            if tab:
                xs, vs = zip(*tab, strict=True)
                o.append(b.floats(-1, xs))
                b.floats(-1, vs)
                ln.append(len(tab))
            else:
                o.append(0)
                ln.append(0)
    state = np.full(len(fd), -1, dtype=np.int64)
    for q, i in enumerate(thermal):
        state[i] = n_err + q
    th: list[Any] = [fd[i] for i in thermal]
    b.ints(I_MUO, mu_o)
    b.ints(I_MUL, mu_l)
    b.ints(I_MTO, mt_o)
    b.ints(I_MTL, mt_l)
    b.ints(I_THS, state)
    b.ints(I_THF, thermal)
    b.floats(F_HC, [d.heat_capacity for d in th])
    b.floats(F_HG, [d.thermal_conductance for d in th])
    b.floats(F_TA, [d.ambient_temperature for d in th])
    b.head[H_NT] = len(thermal)
    return thermal


# --- kernel laws -----------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def _table(x: float, mf: FloatArray, o: int, n: int) -> float:
    """A friction table [x, factor] at x; 1 when the device has none (n = 0)."""
    return interp(x, mf, o, o + n, n) if n > 0 else 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _mu_t(i: int, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """Factor of device i's temperature on its friction coefficient."""
    n = mi[mi[I_MTL] + i]
    q = mi[mi[I_THS] + i]
    if n == 0 or q < 0:
        return 1.0
    return _table(y[q], mf, mi[mi[I_MTO] + i], n)


@njit(cache=True, error_model="numpy", inline="always")
def capacities(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, si: IntArray
) -> None:
    """C e(t) mu_T(T) to w[W_KIN:] (times mu(|Δω|) it is the kinetic moment), the static
    capacities C e mu_T * static_factor * peak * mu(0) to w[W_MS:] (inf: one-way)."""
    okin, oms = si[W_KIN], si[W_MS]
    ocap, ofrs, oowc, osf, oflg = mi[F_CAP], mi[I_FRS], mi[I_OWC], mi[F_SF], mi[I_FLG]
    triggered, heated = mi[H_NTR] > 0, mi[H_NT] > 0
    for i in range(mi[H_NF]):
        if mi[oowc + i] == 1:
            w[okin + i] = 0.0
            w[oms + i] = math.inf
        elif mi[oflg + i] >= 0:  # a lossy gear's loss: its law is in lossy (it can stick)
            w[okin + i] = 0.0
            w[oms + i] = 1.0
        else:
            tt = t
            if triggered:  # a triggered profile runs from its trigger time
                t0 = mf[mi[F_TRT] + i]
                tt = t - t0 if t > t0 else 0.0
            e = signal(mi[ofrs + i], tt, mf, mi)
            kin = mf[ocap + i] * (e if e > 0.0 else 0.0)
            if heated:
                kin *= _mu_t(i, y, mf, mi)
            w[okin + i] = kin
            w[oms + i] = kin * mf[osf + i]


@njit(cache=True, error_model="numpy", inline="always")
def slip(i: int, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """Slip speed of friction device i: sum_j A_ji omega_j."""
    s = 0.0
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
        s += mf[ofrc + p] * y[mi[ofri + p]]
    return s


@njit(cache=True, error_model="numpy", inline="always")
def _mu_argument(i: int, v: float, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """What device i's mu table is over at slip speed |v| (v signed past zero slip): v, or
    a wheel's slip ratio."""
    x = v
    ref = mi[mi[I_MUN] + i]
    if ref >= 0:  # a wheel: mu over the slip ratio
        x /= max(abs(y[ref]), mf[mi[F_MUN] + i])
    return x


@njit(cache=True, error_model="numpy", inline="always")
def hold_pieces(y: FloatArray, mf: FloatArray, mi: IntArray, si: IntArray, on: bool) -> None:
    """Hold each slipping device's mu table on the piece of its slip (``on``), or release
    it."""
    olam, omuo, omul = si[S_LAM], mi[I_MUO], mi[I_MUL]
    oks = mi[I_KNS] + mi[H_NCV] + mi[H_NTC]
    for i in range(mi[H_NF]):
        nmu = mi[omul + i]
        seg = -1
        if on and si[olam + i] == 1 and nmu > 1:
            x = _mu_argument(i, abs(slip(i, y, mf, mi)), y, mf, mi)
            seg = segment(x, mf, mi[omuo + i], nmu)
        mi[oks + i] = seg


@njit(cache=True, error_model="numpy", inline="always")
def knot_guards(
    y: FloatArray, mf: FloatArray, mi: IntArray, si: IntArray, g: FloatArray, o: int
) -> None:
    """Guards to g[o:]: how far each held mu table's slip is inside its piece."""
    omuo, omul = mi[I_MUO], mi[I_MUL]
    oks = mi[I_KNS] + mi[H_NCV] + mi[H_NTC]
    for i in range(mi[H_NF]):
        seg = mi[oks + i]
        v = 1.0
        if seg >= 0:
            x = _mu_argument(i, abs(slip(i, y, mf, mi)), y, mf, mi)
            v = margin(x, mf, mi[omuo + i], mi[omul + i], seg, math.inf)
        g[o + i] = v


@njit(cache=True, error_model="numpy", inline="always")
def add_slipping(
    y: FloatArray,
    mf: FloatArray,
    mi: IntArray,
    sf: FloatArray,
    si: IntArray,
    w: FloatArray,
    oF: int,
) -> None:
    """Friction moments of slipping devices (20) to w[W_MF:] and into M_(j) at w[oF:]."""
    olam, os_, okin, oms, oMf = si[S_LAM], si[S_S], si[W_KIN], si[W_MS], si[W_MF]
    ofrp, ofri, ofrc = mi[I_FRP], mi[I_FRI], mi[F_FRC]
    omuo, omul = mi[I_MUO], mi[I_MUL]
    oks = mi[I_KNS] + mi[H_NCV] + mi[H_NTC]
    for i in range(mi[H_NF]):
        if si[olam + i] == 1:
            m = w[okin + i]
            nmu = mi[omul + i]
            if m != 0.0 and (nmu > 0 or w[oms + i] <= 0.0):
                v = slip(i, y, mf, mi)
                if nmu > 0:
                    seg = mi[oks + i]
                    # held on a piece, a law that can stick extends its line past zero slip
                    # (smooth up to the located lock) instead of folding back with |v|
                    xv = v * sf[os_ + i] if seg >= 0 and w[oms + i] > 0.0 else abs(v)
                    x = _mu_argument(i, xv, y, mf, mi)
                    m *= interp_on(x, mf, mi[omuo + i], mi[omuo + i] + nmu, nmu, seg)
                if w[oms + i] > 0.0:
                    m *= sf[os_ + i]
                else:  # no static moment: continuous through zero slip, never sticks
                    m = m if v > 0.0 else (-m if v < 0.0 else 0.0)
            else:  # constant mu (1): today's law, M_F = C e s
                m *= sf[os_ + i]
            w[oMf + i] = m
            if m != 0.0:
                for p in range(mi[ofrp + i], mi[ofrp + i + 1]):
                    w[oF + mi[ofri + p]] -= mf[ofrc + p] * m
        else:
            w[oMf + i] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def trigger_guards(y: FloatArray, mf: FloatArray, mi: IntArray, g: FloatArray) -> None:
    """Guards of the armed shift triggers, positive until the condition holds:
    v - x (fires above v) or x - v (below), x the watched sum; fired ones stay at 1."""
    o = mi[H_NF] + mi[H_NBL]
    otrf, otrp, otri, otrc, otrv, otrs, otrt = (
        mi[I_TRF],
        mi[I_TRP],
        mi[I_TRI],
        mi[F_TRC],
        mi[F_TRV],
        mi[F_TRS],
        mi[F_TRT],
    )
    for k in range(mi[H_NTR]):
        if mf[otrt + mi[otrf + k]] != math.inf:
            g[o + k] = 1.0
            continue
        x = 0.0
        for p in range(mi[otrp + k], mi[otrp + k + 1]):
            x += mf[otrc + p] * y[mi[otri + p]]
        g[o + k] = mf[otrs + k] * (mf[otrv + k] - x)


@njit(cache=True, error_model="numpy", inline="always")
def add_heat(
    y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oMf: int, dy: FloatArray
) -> None:
    """Temperatures: C_th dT/dt = M_F Δω - G (T - T_ambient)."""
    othf, oths, ohc, ohg, ota = mi[I_THF], mi[I_THS], mi[F_HC], mi[F_HG], mi[F_TA]
    for q in range(mi[H_NT]):
        i = mi[othf + q]
        k = mi[oths + i]
        p = w[oMf + i] * slip(i, y, mf, mi) - mf[ohg + q] * (y[k] - mf[ota + q])
        dy[k] = p / mf[ohc + q]


@njit(cache=True, error_model="numpy", inline="always")
def _weight(i: int, mi: IntArray, w: FloatArray, oms: int, big: float) -> float:
    return big if mi[mi[I_OWC] + i] == 1 else w[oms + i]


@njit(cache=True, error_model="numpy")
def leaves_zero(
    i: int, f: FloatArray, mf: FloatArray, mi: IntArray, sf: FloatArray, si: IntArray
) -> bool:
    """Whether device i slips (or runs free, not held) and its guard s·Δω rises at the rates
    f = dy/dt: at a step's start with the guard at zero (released at zero slip, on either
    side of it by rounding) the slip leaves zero in its direction. A rate within rounding
    of the masses' rates (a locked set's accelerations are zero to ~1e-15) is none: no
    shorter step would see such a slip."""
    if si[si[S_LAM] + i] != 1 or si[si[S_HLD] + i] >= 0:
        return False
    scale = 1.0
    for q in range(mi[H_N]):
        scale = max(scale, abs(f[q]))
    return bool(sf[si[S_S] + i] * slip(i, f, mf, mi) > RATE_EPS * scale)


@njit(cache=True, error_model="numpy")
def slip_guard(i: int, mi: IntArray, si: IntArray, w: FloatArray) -> bool:
    """Whether device i's guard is its slip s·Δω: it slips (or runs free), engaged, its slip
    not held at zero by the locked set (see :func:`guards`)."""
    return bool(si[si[S_LAM] + i] == 1 and si[si[S_HLD] + i] < 0 and w[si[W_MS] + i] > 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def _basis_weights(mi: IntArray, si: IntArray, w: FloatArray) -> tuple[float, float, float]:
    """The largest static capacity on the basis's friction rows, a one-way clutch's weight
    and the floor of the weights there (as in :func:`split`)."""
    oact, oms, nf = si[S_ACT], si[W_MS], mi[H_NF]
    top = 0.0
    for c in range(si[S_K]):
        f = si[oact + c]
        if f < nf and mi[mi[I_OWC] + f] == 0:
            top = max(top, w[oms + f])
    return top, OWC_WEIGHT * (1.0 + top), 1e-12 * top if top > 0.0 else 1.0


@njit(cache=True, error_model="numpy")
def held_moment(h: int, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray) -> float:
    """The moment a free one-way clutch would carry if it locked, its column dependent on
    the locked set (G_W = G_B c: its slip is zero whatever the motion, so the slip is no
    guard). Locked beside them it would be a dependent device of weight OWC_WEIGHT, whose
    split share (see :func:`split`) has the sign of c^T lam, lam = M_B / C_static on the
    friction rows of the basis; it locks where that falls to <= 0, as it is released where
    its locked moment rises past 0. Scaled by the largest capacity there, to a moment."""
    k, nf = si[S_K], mi[H_NF]
    oact, oms, oMB = si[S_ACT], si[W_MS], si[W_MB]
    oc = si[S_HC] + h * k
    top, big, floor = _basis_weights(mi, si, w)
    acc = 0.0
    for c in range(k):
        f = si[oact + c]
        if f < nf and sf[oc + c] != 0.0:
            acc += sf[oc + c] * w[oMB + c] / max(_weight(f, mi, w, oms, big), floor)
    return acc * max(top, 1.0)


@njit(cache=True, error_model="numpy")
def held_margin(i: int, h: int, mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray) -> float:
    """How far the moment that slipping friction device i, its slip held at zero by the
    locked set (G_i = G_B c), would carry if it locked is above its static capacity C_i:
    positive while it cannot hold, <= 0 where it locks (a locked one is released above
    C_i (1 + CAPACITY_TOL): no chatter). Its moment if locked is its share of the split
    (see :func:`split`) of what the basis and it carry now, mu' = M_B + c M_i:
    min sum M_f^2 / C_f + M_i^2 / C_i over the basis's friction rows f gives
    M_i = C_i c^T lam / (1 + C_i sum c_f^2 / C_f), lam = mu'_f / C_f."""
    k, nf = si[S_K], mi[H_NF]
    oact, oms, oMB = si[S_ACT], si[W_MS], si[W_MB]
    oc = si[S_HC] + h * k
    top, big, floor = _basis_weights(mi, si, w)
    mi_now = w[si[W_MF] + i]
    num = 0.0
    den = 0.0
    for c in range(k):
        f = si[oact + c]
        cc = sf[oc + c]
        if f < nf and cc != 0.0:
            wf = max(_weight(f, mi, w, oms, big), floor)
            num += cc * (w[oMB + c] + cc * mi_now) / wf
            den += cc * cc / wf
    # its weight floored as the split floors it: a capacity just risen from zero takes a
    # larger share than its own (the floor's top over every locked device: no smaller)
    cap = w[oms + i]
    top_all = cap
    for f in range(nf):
        if si[si[S_LAM] + f] == 0 and mi[mi[I_OWC] + f] == 0:
            top_all = max(top_all, w[oms + f])
    cw = max(cap, 1e-12 * top_all)
    return float(abs(cw * num / (1.0 + cw * den)) - cap)


@njit(cache=True, error_model="numpy")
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
    if mi[H_NLG]:
        lossy.stuck_weights(mf, mi, sf, si, w)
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
        if mi[H_NLG] == 0:
            _feasible_split(mi, sf, si, w, big, floor)
    opos, olam = si[S_POS], si[S_LAM]
    for i in range(mi[H_NF]):
        if si[olam + i] == 1:
            w[oML + i] = w[oMf + i]
        else:
            p = si[opos + i]
            w[oML + i] = w[oMB + p] if p >= 0 else w[oMD + (-2 - p)]


@njit(cache=True, error_model="numpy")
def _feasible_split(
    mi: IntArray, sf: FloatArray, si: IntArray, w: FloatArray, big: float, floor: float
) -> None:
    """The least-squares split (by :func:`split`, in w) of a statically indeterminate set,
    replaced by the split within every limit that is nearest to it where it puts a friction
    device past its static capacity C (beyond CAPACITY_TOL) and such a split exists.

    Over the dependent moments x = M_D (the basis's M_B = mu - C x): min sum M^2 / c over
    the split's rows, as :func:`split`, subject to |M| <= C of each friction device and
    M <= 0 of each one-way clutch. The objective is strictly convex, so its minimum is the
    stationary point, on the face of some <= nd active limits, that keeps every limit and
    whose multipliers are >= 0 (KKT): the faces are tried in turn, fewest limits first, to
    the first such point (nd <= FEASIBLE_ND; beyond, :func:`_qp_dual`). With no such
    split the least-squares split stays, and its devices past their limits are released.
    Only a friction device past its capacity starts the search: a one-way clutch that would
    pull is released, as before."""
    nd, ni = si[S_ND], si[S_NI]
    oM, oMB, oMD, oms, oC = si[W_M], si[W_MB], si[W_MD], si[W_MS], si[S_C]
    odep, oinv, oinvf, owc = si[S_DEP], si[S_INV], si[S_INVF], mi[I_OWC]
    # the limits are kept a few ulps of the moments inside the capacities, so that a device
    # at its limit in the split has a guard of at least that, above the split's rounding;
    # the search starts where the least-squares split is past one (no allocation before)
    scale = 0.0
    for d in range(nd):
        if mi[owc + si[odep + d]] == 0:
            scale = max(scale, w[oms + si[odep + d]])
    for a in range(ni):
        fa = si[oinvf + a]
        if fa >= 0:
            scale = max(scale, abs(w[oM + si[oinv + a]]))
            if mi[owc + fa] == 0:
                scale = max(scale, w[oms + fa])
    inset = 64.0 * 2.220446049250313e-16 * scale
    past = False
    for d in range(nd):
        f = si[odep + d]
        if mi[owc + f] == 0 and abs(w[oMD + d]) > w[oms + f] - inset:
            past = True
    for a in range(ni):
        fa = si[oinvf + a]
        if fa >= 0 and mi[owc + fa] == 0:
            past = past or abs(w[oMB + si[oinv + a]]) > w[oms + fa] - inset
    if not past:
        return
    mc = 2 * (nd + ni)
    G = np.zeros((mc, nd))
    h = np.zeros(mc)
    nc = 0
    for d in range(nd):
        f = si[odep + d]
        if mi[owc + f] == 1:
            G[nc, d] = 1.0
            nc += 1
        else:
            cap = w[oms + f]
            G[nc, d] = 1.0
            G[nc + 1, d] = -1.0
            h[nc] = cap
            h[nc + 1] = cap
            nc += 2
    for a in range(ni):
        fa = si[oinvf + a]
        if fa < 0:
            continue
        mu = w[oM + si[oinv + a]]
        if mi[owc + fa] == 1:  # mu - C_a x <= 0
            for d in range(nd):
                G[nc, d] = -sf[oC + a * nd + d]
            h[nc] = -mu
            nc += 1
        else:
            cap = w[oms + fa]
            for d in range(nd):
                G[nc, d] = -sf[oC + a * nd + d]
                G[nc + 1, d] = sf[oC + a * nd + d]
            h[nc] = cap - mu
            h[nc + 1] = cap + mu
            nc += 2
    for c in range(nc):
        h[c] -= inset
    # 1/2 x^T H x - q^T x, the split's objective over x (its constant dropped)
    H = np.zeros((nd, nd))
    q = np.zeros(nd)
    for d in range(nd):
        H[d, d] = 2.0 / max(_weight(si[odep + d], mi, w, oms, big), floor)
    for a in range(ni):
        fa = si[oinvf + a]
        if fa < 0:
            continue
        wa = max(_weight(fa, mi, w, oms, big), floor)
        mu = w[oM + si[oinv + a]]
        for d1 in range(nd):
            c1 = sf[oC + a * nd + d1]
            q[d1] += 2.0 * c1 * mu / wa
            for d2 in range(nd):
                H[d1, d2] += 2.0 * c1 * sf[oC + a * nd + d2] / wa
    slack = 0.5 * inset  # a split within it keeps its guards above zero
    xbest = _qp(H, q, G, h, nc, slack)
    if xbest.size == 0:
        # just past the last split within the limits (where the set breaks away): one
        # within limits wider by 1e-12 of the moments, so that the guards pass zero there
        # continuously, and a row at that instant shows no jump of the moments
        for c in range(nc):
            h[c] += 1e-12 * scale
        xbest = _qp(H, q, G, h, nc, slack)
    if xbest.size == 0:
        return
    for d in range(nd):
        w[oMD + d] = xbest[d]
    for a in range(ni):
        c = si[oinv + a]
        acc = 0.0
        for d in range(nd):
            acc += sf[oC + a * nd + d] * xbest[d]
        w[oMB + c] = w[oM + c] - acc


@njit(cache=True, error_model="numpy", inline="always")
def _worst_limit(
    G: FloatArray, h: FloatArray, nc: int, x: FloatArray, nd: int, slack: float
) -> int:
    """The limit of G x <= h (the first nc rows; x's first nd entries) that x passes most,
    by more than slack, or -1."""
    p = -1
    worst = slack
    for c in range(nc):
        v = -h[c]
        for d in range(nd):
            v += G[c, d] * x[d]
        if v > worst:
            worst, p = v, c
    return p


@njit(cache=True, error_model="numpy")
def _qp(
    H: FloatArray, q: FloatArray, G: FloatArray, h: FloatArray, nc: int, slack: float
) -> FloatArray:
    """The split's QP (see :func:`_qp_faces`) by the faces or by the dual method."""
    if q.size <= FEASIBLE_ND:
        return _qp_faces(H, q, G, h, nc, slack)
    return _qp_dual(H, q, G, h, nc, slack)


@njit(cache=True, error_model="numpy")
def _qp_faces(
    H: FloatArray, q: FloatArray, G: FloatArray, h: FloatArray, nc: int, slack: float
) -> FloatArray:
    """min 1/2 x^T H x - q^T x subject to G x <= h (the first nc rows), H positive definite,
    the unconstrained minimum outside: the stationary points of the faces of 1 ... nd
    active limits in turn, to the first that keeps every limit (within slack) and whose
    multipliers are >= 0. Empty where none keeps them (no x within the limits)."""
    nd = q.size
    best = np.inf
    xbest = np.zeros(nd)
    pick = np.zeros(nd, dtype=np.int64)
    n = nd + nd
    K = np.zeros((n, n))
    r = np.zeros(n)
    done = False
    for size in range(1, min(nd, nc) + 1):
        if done:
            break
        for j in range(size):
            pick[j] = j
        while True:
            x = _face_stationary(H, q, G, h, pick, size, K, r)
            if x.size:
                if _worst_limit(G, h, nc, x, nd, slack) < 0:
                    val = 0.0
                    for d1 in range(nd):
                        val -= q[d1] * x[d1]
                        for d2 in range(nd):
                            val += 0.5 * x[d1] * H[d1, d2] * x[d2]
                    if val < best:
                        best = val
                        xbest[:] = x[:nd]
                    # its multipliers >= 0 too (H x + G_A^T nu = q): the minimum itself
                    kkt = True
                    for j in range(size):
                        kkt = kkt and x[nd + j] >= 0.0
                    if kkt:
                        done = True
                        break
            # the next combination of `size` of the nc limits
            j = size - 1
            while j >= 0 and pick[j] == nc - size + j:
                j -= 1
            if j < 0:
                break
            pick[j] += 1
            for i in range(j + 1, size):
                pick[i] = pick[i - 1] + 1
    return xbest if best < np.inf else np.zeros(0)


@njit(cache=True, error_model="numpy")
def _qp_dual(
    H: FloatArray, q: FloatArray, G: FloatArray, h: FloatArray, nc: int, slack: float
) -> FloatArray:
    """:func:`_qp_faces`' problem by the dual active-set method of Goldfarb and Idnani
    (1983), for more dependent devices than the faces can be tried for: from the
    unconstrained minimum, add the most violated limit, stepping along the primal and dual
    directions and dropping a limit whose multiplier reaches zero on the way. Empty where
    the limits contradict each other (or after too many steps)."""
    nd = q.size
    Hi = np.linalg.inv(H)
    x = Hi @ q
    act = np.zeros(nd, dtype=np.int64)  # active limits
    u = np.zeros(nd + 1)  # their multipliers, then the one of the limit being added
    na = 0
    for _ in range(16 * (nc + nd) + 16):
        p = _worst_limit(G, h, nc, x, nd, slack)
        if p < 0:
            return x
        u[na] = 0.0
        for _inner in range(4 * nd + 8):
            # in the form n^T x >= b of the paper: n = -G_p, b = -h_p
            npv = -G[p]
            Hn = Hi @ npv
            r = np.zeros(na)
            z = Hn.copy()
            if na:
                N = np.empty((nd, na))
                for j in range(na):
                    N[:, j] = -G[act[j]]
                HN = Hi @ N
                r = np.linalg.solve(N.T @ HN, N.T @ Hn)
                z = Hn - HN @ r
            t1 = np.inf
            drop = -1
            for j in range(na):
                if r[j] > 0.0 and u[j] / r[j] < t1:
                    t1, drop = u[j] / r[j], j
            zn = z @ npv
            s_p = npv @ x + h[p]  # n^T x - b, < 0 while violated
            t2 = -s_p / zn if na < nd and zn > 1e-14 * (npv @ Hn) else np.inf
            t = min(t1, t2)
            if t == np.inf:
                return np.zeros(0)  # no x keeps every limit
            if t2 < np.inf:
                x = x + t * z
            for j in range(na):
                u[j] -= t * r[j]
            u[na] += t
            if t == t2:  # the limit is active now
                act[na] = p
                na += 1
                break
            # a multiplier reached zero first: that limit leaves, then again
            for j in range(drop, na):
                act[j] = act[j + 1] if j + 1 < na else act[j]
                u[j] = u[j + 1]
            na -= 1
        else:
            return np.zeros(0)
    return np.zeros(0)


@njit(cache=True, error_model="numpy")
def _face_stationary(
    H: FloatArray,
    q: FloatArray,
    G: FloatArray,
    h: FloatArray,
    pick: IntArray,
    size: int,
    K: FloatArray,
    r: FloatArray,
) -> FloatArray:
    """The stationary point x of 1/2 x^T H x - q^T x on G_A x = h_A, A = pick[:size], and
    its multipliers nu (H x + G_A^T nu = q), as one array (x, nu): its KKT system by
    Gaussian elimination with partial pivoting; empty where the limits' rows are
    dependent. The system is scaled first (x = D u, D = diag(H)^-1/2, each limit's row to
    a largest entry of 1): a capacity just risen from zero has a weight 1e12 times below
    the others, and unscaled its pivots looked like dependent rows."""
    nd = q.size
    n = nd + size
    d = np.empty(nd)
    for i in range(nd):
        d[i] = 1.0 / math.sqrt(H[i, i]) if H[i, i] > 0.0 else 1.0
    e = np.empty(size)
    for i in range(n):
        r[i] = 0.0
        for j in range(n):
            K[i, j] = 0.0
    for i in range(nd):
        r[i] = q[i] * d[i]
        for j in range(nd):
            K[i, j] = H[i, j] * d[i] * d[j]
    for s in range(size):
        c = pick[s]
        big = 0.0
        for j in range(nd):
            big = max(big, abs(G[c, j] * d[j]))
        if big == 0.0:
            return np.zeros(0)
        e[s] = 1.0 / big
        r[nd + s] = h[c] * e[s]
        for j in range(nd):
            K[nd + s, j] = G[c, j] * d[j] * e[s]
            K[j, nd + s] = K[nd + s, j]
    top = 0.0
    for i in range(n):
        for j in range(n):
            top = max(top, abs(K[i, j]))
    for col in range(n):
        p = col
        for i in range(col + 1, n):
            if abs(K[i, col]) > abs(K[p, col]):
                p = i
        if abs(K[p, col]) <= 1e-13 * top:
            return np.zeros(0)
        if p != col:
            for j in range(n):
                K[col, j], K[p, j] = K[p, j], K[col, j]
            r[col], r[p] = r[p], r[col]
        for i in range(col + 1, n):
            fac = K[i, col] / K[col, col]
            if fac != 0.0:
                for j in range(col, n):
                    K[i, j] -= fac * K[col, j]
                r[i] -= fac * r[col]
    x = np.zeros(n)
    for i in range(n - 1, -1, -1):
        v = r[i]
        for j in range(i + 1, n):
            v -= K[i, j] * x[j]
        x[i] = v / K[i, i]
    for i in range(nd):
        x[i] *= d[i]
    for s in range(size):
        x[nd + s] *= e[s]
    return x


@njit(cache=True, error_model="numpy", inline="always")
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


# a slipping device held at zero slip locks once its capacity is above this fraction of the
# largest capacity on the locked set (the split's limits sit 64 ulps of its moments inside)
LOCK_FLOOR = 1024.0 * 2.220446049250313e-16


@njit(cache=True, error_model="numpy", inline="always")
def any_locked(mi: IntArray, si: IntArray) -> bool:
    olam = si[S_LAM]
    for i in range(mi[H_NF]):
        if si[olam + i] == 0:
            return True
    return False


@njit(cache=True, error_model="numpy")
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
    top = 0.0
    if any_locked(mi, si):
        split(mf, mi, sf, si, w)
        top = _basis_weights(mi, si, w)[0]
    resolve = False
    ohld = si[S_HLD]
    for i in range(nf):
        if si[olam + i] == 1:
            if si[ohld + i] >= 0 and mi[mi[I_FLG] + i] >= 0:  # a lossy gear rolling at the
                g[i] = 1.0  # speed the locked set holds: it rolls so until the set lets go
            elif si[ohld + i] >= 0 and mi[mi[I_OWC] + i] == 1:  # free, its slip held at zero:
                g[i] = held_moment(si[ohld + i], mi, sf, si, w)  # its moment if it locked
            elif si[ohld + i] >= 0 and w[oms + i] > 0.0:  # slipping so, engaged:
                # it locks at once where the split seeks one within every limit (no lossy
                # gear): the locked set holds with its kinetic moment s C_k <= C_static, so
                # that split fits it locked. Once its capacity is above the split's rounding
                # (a capacity rising from zero: its limit in the split is kept a few ulps of
                # the set's moments inside it). With lossy gears, its least-squares share
                if mi[H_NLG]:
                    g[i] = held_margin(i, si[ohld + i], mi, sf, si, w)
                else:
                    g[i] = LOCK_FLOOR * top - w[oms + i]
            elif w[oms + i] > 0.0:
                g[i] = sf[os_ + i] * slip(i, y, mf, mi)
                if g[i] <= 0.0:
                    resolve = True
            else:
                g[i] = 1.0  # open: no moment either way, its slip may cross zero freely
        else:
            m = w[oML + i]
            if mi[mi[I_OWC] + i] == 1:  # it may push, and pull by rounding (as (21) allows)
                g[i] = -m + OWC_TOL * (abs(m) + top + 1.0)
            elif mi[mi[I_FLG] + i] >= 0:  # a stuck lossy gear: L_min(mu) <= L <= L_max(mu)
                q = mi[mi[I_FLG] + i]
                mu = w[si[W_MB] + si[si[S_LGP] + q]]
                cap = lossy.stuck_capacity(q, mu, m, mf, mi)
                g[i] = cap - abs(m) + CAPACITY_TOL * (abs(mu) + abs(m) + cap)
            else:
                cap = w[oms + i]
                v = abs(m) - cap * (1.0 + CAPACITY_TOL)
                if cap <= 0.0 and v < 1.0:
                    v = 1.0
                g[i] = -v
            if g[i] < 0.0:
                resolve = True
    return resolve
