"""Hydrodynamic torque converter, massless between its pump and turbine masses (METHOD §7).

Driving (|omega_t| <= |omega_p|): M_P = lambda(i) omega_p |omega_p|, M_T = K(i) M_P with
i = omega_t / omega_p; the stator takes the difference to the ground. Overrun (engine
braking): the turbine drives the pump as a fluid coupling, lambda(omega_p/omega_t)
omega_t |omega_t| on both, so tables with lambda(1) = 0 are continuous there. At rest 0.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from numba import njit

from vsdyn.layout import H_NTC, I_TCL, I_TCO, I_TCP, I_TCT, FloatArray, IntArray
from vsdyn.params import DeviceBase, Num, param
from vsdyn.signals import interp


class TorqueConverter(DeviceBase):
    kind: Literal["torque_converter"]
    speed_ratio: list[Num] = param("Speed ratios i = omega_turbine/omega_pump, increasing")
    pump_coefficient: list[Num] = param(
        "Pump coefficient lambda(i): pump load lambda omega_p |omega_p|", "N·m·s²"
    )
    torque_ratio: list[Num] = param("Torque ratio K(i): turbine moment / pump moment")
    GROUP: ClassVar[str] = "other"
    LINKS: ClassVar[tuple[str, ...]] = ("pump", "turbine")


@njit(cache=True, error_model="numpy", inline="always")
def moments(wp: float, wt: float, buf: FloatArray, o: int, n: int) -> tuple[float, float]:
    """(pump load M_P, turbine moment M_T); tables i, lambda, K at buf[o:o+3n]."""
    if abs(wt) <= abs(wp):
        if wp == 0.0:
            return 0.0, 0.0
        i = wt / wp
        mp = interp(i, buf, o, o + n, n) * wp * abs(wp)
        return mp, interp(i, buf, o, o + 2 * n, n) * mp
    m = interp(wp / wt, buf, o, o + n, n) * wt * abs(wt)
    return -m, -m


@njit(cache=True, error_model="numpy", inline="always")
def add_moments(y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int) -> float:
    """Converter moments into M_(j) at w[oF:]; returns the power lost in the converter."""
    p_conv = 0.0
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    for q in range(mi[H_NTC]):
        jp, jt = mi[otcp + q], mi[otct + q]
        wp, wt = y[jp], y[jt]
        mp, mt = moments(wp, wt, mf, mi[otco + q], mi[otcl + q])
        w[oF + jp] -= mp
        w[oF + jt] += mt
        p_conv += mp * wp - mt * wt
    return p_conv
