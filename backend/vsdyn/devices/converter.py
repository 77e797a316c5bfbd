"""Hydrodynamic torque converter, massless between its pump and turbine masses (METHOD §7).

Driving (|omega_t| <= |omega_p|): M_P = lambda(i) omega_p |omega_p|, M_T = K(i) M_P with
i = omega_t / omega_p; the stator takes the difference to the ground. Overrun (engine
braking): the turbine drives the pump as a fluid coupling, lambda(omega_p/omega_t)
omega_t |omega_t| on both, so tables with lambda(1) = 0 are continuous there. At rest 0.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from numba import njit

from vsdyn.layout import H_NCV, H_NTC, I_KNS, I_TCL, I_TCO, I_TCP, I_TCT, FloatArray, IntArray
from vsdyn.params import DeviceBase, Num, param
from vsdyn.signals import interp_on, margin, segment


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
def moments(wp: float, wt: float, buf: FloatArray, o: int, n: int, seg: int) -> tuple[float, float]:
    """(pump load M_P, turbine moment M_T); tables i, lambda, K at buf[o:o+3n]; held on
    piece ``seg`` (0..n driving, n+1.. overrun; -1: none)."""
    if abs(wt) <= abs(wp) if seg < 0 else seg <= n:
        if wp == 0.0:
            return 0.0, 0.0
        i = wt / wp
        mp = interp_on(i, buf, o, o + n, n, seg) * wp * abs(wp)
        return mp, interp_on(i, buf, o, o + 2 * n, n, seg) * mp
    if wt == 0.0:
        return 0.0, 0.0
    m = interp_on(wp / wt, buf, o, o + n, n, seg - n - 1 if seg >= 0 else -1) * wt * abs(wt)
    return -m, -m


@njit(cache=True, error_model="numpy", inline="always")
def add_moments(y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int) -> float:
    """Converter moments into M_(j) at w[oF:]; returns the power lost in the converter."""
    p_conv = 0.0
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    oks = mi[I_KNS] + mi[H_NCV]
    for q in range(mi[H_NTC]):
        jp, jt = mi[otcp + q], mi[otct + q]
        wp, wt = y[jp], y[jt]
        mp, mt = moments(wp, wt, mf, mi[otco + q], mi[otcl + q], mi[oks + q])
        w[oF + jp] -= mp
        w[oF + jt] += mt
        p_conv += mp * wp - mt * wt
    return p_conv


@njit(cache=True, error_model="numpy", inline="always")
def hold_pieces(y: FloatArray, mf: FloatArray, mi: IntArray, on: bool) -> None:
    """Hold each converter on the branch and the piece of its speed ratio (``on``), or
    release it."""
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    oks = mi[I_KNS] + mi[H_NCV]
    for q in range(mi[H_NTC]):
        wp, wt = y[mi[otcp + q]], y[mi[otct + q]]
        o, n = mi[otco + q], mi[otcl + q]
        seg = -1
        if on and abs(wt) <= abs(wp):
            seg = segment(wt / wp, mf, o, n) if wp != 0.0 else -1
        elif on:
            seg = n + 1 + segment(wp / wt, mf, o, n)
        mi[oks + q] = seg


@njit(cache=True, error_model="numpy", inline="always")
def knot_guards(y: FloatArray, mf: FloatArray, mi: IntArray, g: FloatArray, o: int) -> None:
    """Guards to g[o:]: how far each held converter's ratio is inside its piece and branch
    (the switch to overrun at |omega_t| = |omega_p| is a kink too)."""
    otcp, otct, otco, otcl = mi[I_TCP], mi[I_TCT], mi[I_TCO], mi[I_TCL]
    oks = mi[I_KNS] + mi[H_NCV]
    for q in range(mi[H_NTC]):
        wp, wt = y[mi[otcp + q]], y[mi[otct + q]]
        tab, n, seg = mi[otco + q], mi[otcl + q], mi[oks + q]
        v = 1.0
        if 0 <= seg <= n and wp != 0.0:
            v = margin(wt / wp, mf, tab, n, seg, 1.0)
        elif seg > n and wt != 0.0:
            v = margin(wp / wt, mf, tab, n, seg - n - 1, 1.0)
        g[o + q] = v
