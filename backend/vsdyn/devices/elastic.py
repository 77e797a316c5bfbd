"""Elastic devices: the spring-damper (elastic shaft, gear or differential with its damper)
and the free damper to the ground.

Spring-damper: elastic moment M_Y is a state, dM_Y/dt = c * (relative speed) (18); the
moment on the first link is M_Y + d * (relative speed). Damper: -d omega_a on its mass.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from numba import njit

from vsdyn.layout import (
    F_DAMP,
    F_DMD,
    F_ELC,
    H_E,
    H_N,
    H_NDM,
    I_DMM,
    I_ELI,
    I_ELP,
    FloatArray,
    IntArray,
)
from vsdyn.params import DeviceBase, Num, param


class SpringDamper(DeviceBase):
    kind: Literal["spring_damper"]
    stiffness: Num = param("Torsional stiffness c", "N·m/rad", gt=0.0)
    damping: Num = param("Damping d", "N·m·s/rad", ge=0.0, default=0.0)
    ratio: Num = param("Ratio u: relative speed omega_a - u omega_b", ne=0.0, default=1.0)
    torque0: Num = param("Initial elastic moment", "N·m", default=0.0)
    GROUP: ClassVar[str] = "elastic"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio]


class Damper(DeviceBase):
    kind: Literal["damper"]
    damping: Num = param("Damping d: moment -d omega_a to the ground", "N·m·s/rad", ge=0.0)
    GROUP: ClassVar[str] = "other"
    LINKS: ClassVar[tuple[str, ...]] = ("a",)


@njit(cache=True, inline="always")
def add_moments(
    y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int, orel: int
) -> float:
    """Elastic moments (18) and dampers into M_(j) at w[oF:]; relative speeds to w[orel:].
    Returns the dissipated power."""
    n = mi[H_N]
    p_diss = 0.0
    oelp, oeli, oelc, odamp = mi[I_ELP], mi[I_ELI], mi[F_ELC], mi[F_DAMP]
    for q in range(mi[H_E]):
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
    return p_diss
