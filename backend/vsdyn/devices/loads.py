"""External moments M_B: a moment over time, a speed curve (an engine's full-load
characteristic) scaled over time, and the road load of a vehicle from its data."""

from __future__ import annotations

import math
from typing import Literal

from numba import njit

from vsdyn.layout import (
    F_RL,
    H_NCV,
    H_NRL,
    H_NTL,
    I_CVL,
    I_CVM,
    I_CVO,
    I_CVS,
    I_RLM,
    I_RLS,
    I_SK,
    I_SL,
    I_SO,
    I_TLM,
    I_TLS,
    FloatArray,
    IntArray,
)
from vsdyn.params import Id, Num, Placed, Signal, param
from vsdyn.signals import at, interp


class TorqueLoad(Placed):
    id: Id
    kind: Literal["torque"]
    mass: str = param("Mass the moment acts on")
    torque: Signal = param("External moment M_B over time", "N·m")


class SpeedCurveLoad(Placed):
    id: Id
    kind: Literal["speed_curve"]
    mass: str = param("Mass the moment acts on")
    speed: list[Num] = param("Speeds, increasing", "rad/s")
    torque: list[Num] = param("Moments at those speeds (piecewise linear, held at the ends)", "N·m")
    scale: Signal = param("Scale over time (e.g. throttle)", default=1.0)


class RoadLoad(Placed):
    """Rolling resistance, grade and aerodynamic drag of a vehicle, as a moment on the mass
    whose speed is the vehicle's (the wheels, or the vehicle reduced to rotation):
    v = omega r / ratio, F = m g (sin grade + f_r cos grade sat(v / v_roll)) + rho c_dA v|v| / 2,
    M_B = -F r / ratio. Rolling resistance is regularised below rolling_speed (so a vehicle
    can stand); to hold one on a grade use a brake."""

    id: Id
    kind: Literal["road_load"]
    mass: str = param("Mass whose speed is the vehicle's (wheels, or vehicle reduced to rotation)")
    vehicle_mass: Num = param("Vehicle mass m", "kg", gt=0)
    wheel_radius: Num = param("Rolling radius r of the wheels", "m", gt=0)
    ratio: Num = param("Speed of the mass per wheel speed (e.g. a final drive)", ne=0, default=1.0)
    rolling_resistance: Num = param("Rolling resistance coefficient f_r", ge=0, default=0.0)
    grade: Signal = param("Road grade angle over time (uphill > 0)", "rad", default=0.0)
    drag_area: Num = param("Drag coefficient times frontal area c_d·A", "m²", ge=0, default=0.0)
    air_density: Num = param("Air density rho", "kg/m³", gt=0, default=1.2)
    gravity: Num = param("Gravitational acceleration g", "m/s²", gt=0, default=9.81)
    rolling_speed: Num = param(
        "Vehicle speed below which rolling resistance fades linearly to 0",
        "m/s",
        gt=0,
        default=0.01,
    )

    def packed(self) -> list[float]:
        """Its numbers for the kernel, in the order road() reads them."""
        return [
            self.vehicle_mass,
            self.wheel_radius,
            self.ratio,
            self.rolling_resistance,
            self.drag_area,
            self.air_density,
            self.gravity,
            self.rolling_speed,
        ]


RL_STRIDE = 8  # numbers per road load in mf


@njit(cache=True, inline="always")
def road(omega: float, grade: float, mf: FloatArray, o: int) -> float:
    """The road load's moment on its mass at speed omega (RoadLoad)."""
    m, r, u, fr, cda, rho, g, v0 = (
        mf[o], mf[o + 1], mf[o + 2], mf[o + 3], mf[o + 4], mf[o + 5], mf[o + 6], mf[o + 7]
    )  # fmt: skip
    v = omega * r / u
    sat = min(1.0, max(-1.0, v / v0))
    f = m * g * (math.sin(grade) + fr * math.cos(grade) * sat) + 0.5 * rho * cda * v * abs(v)
    return float(-f * r / u)


@njit(cache=True, inline="always")
def signal(k: int, t: float, mf: FloatArray, mi: IntArray) -> float:
    """Signal number k of the model (loads first, then engagements) at t."""
    return at(mi[mi[I_SK] + k], mf, mi[mi[I_SO] + k], mi[mi[I_SL] + k], t)


@njit(cache=True, inline="always")
def add_moments(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int
) -> float:
    """External moments into M_(j) at w[oF:]; returns their power."""
    p_ext = 0.0
    otlm, otls = mi[I_TLM], mi[I_TLS]
    for q in range(mi[H_NTL]):
        j = mi[otlm + q]
        v = signal(mi[otls + q], t, mf, mi)
        w[oF + j] += v
        p_ext += v * y[j]
    ocvm, ocvo, ocvl, ocvs = mi[I_CVM], mi[I_CVO], mi[I_CVL], mi[I_CVS]
    for q in range(mi[H_NCV]):
        j = mi[ocvm + q]
        o, n = mi[ocvo + q], mi[ocvl + q]
        v = signal(mi[ocvs + q], t, mf, mi) * interp(y[j], mf, o, o + n, n)
        w[oF + j] += v
        p_ext += v * y[j]
    orlm, orls, orl = mi[I_RLM], mi[I_RLS], mi[F_RL]
    for q in range(mi[H_NRL]):
        j = mi[orlm + q]
        v = road(y[j], signal(mi[orls + q], t, mf, mi), mf, orl + RL_STRIDE * q)
        w[oF + j] += v
        p_ext += v * y[j]
    return p_ext
