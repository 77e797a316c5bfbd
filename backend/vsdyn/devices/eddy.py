"""Eddy current brake (MSL ``Rotational.Sources.EddyCurrentTorque``): a moment to the ground
over the speed by Kloss' equation, M = -2 e(t) tau_nominal x / (1 + x^2) on its mass with
x = omega / (w_nominal (1 + alpha20 (T - T_ref))). The disc's resistance grows with its
temperature T and moves the speed of the largest moment. With a heat capacity C, T is a
state: C dT/dt = P - G (T - T_ambient), P = -M omega the loss; without one, T is fixed.

No SRM column: like the damper, it acts on its mass directly, and its loss is damping loss
in the energy balance.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar, Literal

from numba import njit

from vsdyn.devices.loads import signal
from vsdyn.layout import F_EBP, H_NEB, I_EBM, I_EBS, I_EBT, Buffers, FloatArray, IntArray
from vsdyn.params import AMBIENT, DeviceBase, Num, Signal, ThermalMass, param

# per brake in mf: tau_nominal, w_nominal, alpha20, T_ref, C, G, T_ambient, T (fixed or start)
STRIDE = 8


class EddyCurrentBrake(DeviceBase, ThermalMass):
    """Without a heat capacity the disc keeps ``temperature0`` (default the ambient)."""

    kind: Literal["eddy_current_brake"]
    tau_nominal: Num = param("Largest braking moment (Kloss' equation)", "N·m", gt=0.0)
    w_nominal: Num = param(
        "Speed of the largest moment at the reference temperature", "rad/s", gt=0.0
    )
    excitation: Signal = param(
        "Factor on tau_nominal over time (MSL's tau_nominal input; values below 0 mean 0)",
        default=1.0,
    )
    alpha20: Num = param(
        "Temperature coefficient of the disc's resistance (copper 3.92e-3)",
        "1/K",
        ge=0.0,
        default=0.0,
    )
    t_ref: Num = param("Reference temperature of w_nominal", "K", gt=0.0, default=AMBIENT)
    GROUP: ClassVar[str] = "other"
    LINKS: ClassVar[tuple[str, ...]] = ("a",)

    def rules(self) -> Iterator[tuple[str, str]]:
        yield from self.heat_rules({})
        # the disc only heats above the lower of its start and the ambient: there the
        # resistance factor 1 + alpha20 (T - T_ref) must stay positive
        low = min(self.t_start(), self.ambient_temperature) if self.thermal() else self.t_start()
        if 1.0 + self.alpha20 * (low - self.t_ref) <= 0.0:
            yield (
                "alpha20",
                f"1 + alpha20 (T - t_ref) must stay > 0 for every temperature the disc takes "
                f"(from {low:g} K): at alpha20 = {self.alpha20:g} 1/K that needs "
                f"T > {self.t_ref - 1.0 / self.alpha20:g} K",
            )


def pack(
    b: Buffers, brakes: list[Any], index: dict[str, int], signals: list[int], first_state: int
) -> list[int]:
    """The brakes into the model buffers; their signals are model signals ``signals``; the
    temperatures are states first_state, first_state + 1, ... Returns the brakes with one."""
    state: list[int] = []
    heated: list[int] = []
    for k, d in enumerate(brakes):
        if d.thermal():
            state.append(first_state + len(heated))
            heated.append(k)
        else:
            state.append(-1)
    b.ints(I_EBM, [index[d.links[0]] for d in brakes])
    b.ints(I_EBS, signals)
    b.ints(I_EBT, state)
    rows = []
    for d in brakes:
        rows += [d.tau_nominal, d.w_nominal, d.alpha20, d.t_ref, d.heat_capacity or 0.0]
        rows += [d.thermal_conductance, d.ambient_temperature, d.t_start()]
    b.floats(F_EBP, rows)
    b.head[H_NEB] = len(brakes)
    return heated


@njit(cache=True, error_model="numpy", inline="always")
def moment(q: int, t: float, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """The moment of brake q on its mass (Kloss' equation, with the disc's temperature)."""
    o = mi[F_EBP] + STRIDE * q
    s = mi[mi[I_EBT] + q]
    temp = y[s] if s >= 0 else mf[o + 7]
    e = signal(mi[mi[I_EBS] + q], t, mf, mi)
    if e <= 0.0:
        return 0.0
    w = y[mi[mi[I_EBM] + q]]
    if w == 0.0:
        return 0.0
    x = abs(w) / (mf[o + 1] * (1.0 + mf[o + 2] * (temp - mf[o + 3])))
    # 2 x / (1 + x^2), written so that neither a large nor a tiny x overflows
    k = 2.0 * x / (1.0 + x * x) if x <= 1.0 else 2.0 / (x + 1.0 / x)
    m: float = -e * mf[o] * k if w > 0.0 else e * mf[o] * k
    return m


@njit(cache=True, error_model="numpy", inline="always")
def add_moments(
    t: float, y: FloatArray, mf: FloatArray, mi: IntArray, w: FloatArray, oF: int
) -> float:
    """The brakes' moments into M_(j) at w[oF:]; returns their loss power (>= 0)."""
    p = 0.0
    oebm = mi[I_EBM]
    for q in range(mi[H_NEB]):
        j = mi[oebm + q]
        m = moment(q, t, y, mf, mi)
        w[oF + j] += m
        p -= m * y[j]
    return p


@njit(cache=True, error_model="numpy", inline="always")
def add_heat(t: float, y: FloatArray, mf: FloatArray, mi: IntArray, dy: FloatArray) -> None:
    """C dT/dt = P - G (T - T_ambient) of each brake with a heat capacity."""
    oebm, oebt = mi[I_EBM], mi[I_EBT]
    for q in range(mi[H_NEB]):
        s = mi[oebt + q]
        if s >= 0:
            o = mi[F_EBP] + STRIDE * q
            p = -moment(q, t, y, mf, mi) * y[mi[oebm + q]]
            dy[s] = (p - mf[o + 5] * (y[s] - mf[o + 6])) / mf[o + 4]


@njit(cache=True, error_model="numpy", inline="always")
def braking(q: int, t: float, y: FloatArray, mf: FloatArray, mi: IntArray) -> float:
    """The reported moment of brake q, in a device's sign: positive brakes omega > 0."""
    return -moment(q, t, y, mf, mi)
