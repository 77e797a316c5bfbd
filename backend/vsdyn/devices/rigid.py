"""Rigid devices of constant structure: shaft, gear pair, differential (METHOD §2).

They carry an internal moment found from the algebraic system (17); their only law is
their SRM column, i.e. the kinematic constraint sum_j A_jk omega_j = 0 (6).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import ClassVar, Literal

from vsdyn.params import DeviceBase, Num, param, ratio_rules


class Shaft(DeviceBase):
    """A rigid shaft: omega_a = omega_b."""

    kind: Literal["shaft"]
    GROUP: ClassVar[str] = "rigid"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -1.0]


class Gear(DeviceBase):
    """A gear pair: omega_a = u omega_b."""

    kind: Literal["gear"]
    ratio: Num = param("Ratio u: omega_a = u omega_b", ne=0.0)
    GROUP: ClassVar[str] = "rigid"
    LINKS: ClassVar[tuple[str, ...]] = ("a", "b")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio]

    def rules(self) -> Iterator[tuple[str, str]]:
        """Rules between fields (validate reports them with the device's path)."""
        yield from ratio_rules(self.ratio, carrier=False)


class Differential(DeviceBase):
    """A differential or planetary set (Willis): omega_1 - u omega_2 - (1-u) omega_3 = 0."""

    kind: Literal["differential"]
    ratio: Num = param(
        "Internal ratio u: omega_1 - u omega_2 - (1-u) omega_3 = 0 (link 3 = carrier)",
        ne=0.0,
    )
    GROUP: ClassVar[str] = "rigid"
    LINKS: ClassVar[tuple[str, ...]] = ("1", "2", "carrier")

    def coefficients(self) -> list[float]:
        return [1.0, -self.ratio, -(1.0 - self.ratio)]

    def rules(self) -> Iterator[tuple[str, str]]:
        """Rules between fields (validate reports them with the device's path)."""
        yield from ratio_rules(self.ratio, carrier=True)
