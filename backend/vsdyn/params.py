"""Declarations shared by the scheme model and the device modules: the pydantic base,
numbers with units and bounds, and the signal models.

A parameter is declared once, with :func:`param`: its description, unit and bounds go
into the JSON Schema (``x-unit``, ``minimum``/``exclusiveMinimum``/``maximum``, ``x-not``),
and :mod:`vsdyn.validate` checks the bounds from the same declaration, so that a rule
broken is reported with the device and the field instead of a pydantic type error.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated, Any, TypeAlias

from pydantic import BaseModel, ConfigDict, Field
from pydantic.fields import FieldInfo

ID_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"

# numbers are strict (no "1" or true for a number) and finite (no NaN, no Infinity)
Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]


class Model(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


# the largest ratio of the speeds one device may relate. From about 1e8 (along a path of
# devices) the slower speed is below the rank test's tolerance in the SRM's null space, and
# the validation called the device contradictory (letting that mass only stand still); no
# gear of a machine comes near 1e6
RATIO_RANGE = 1e6


def ratio_rules(ratio: float, carrier: bool) -> Iterator[tuple[str, str]]:
    """The range of a ratio u (0 has its own rule); with ``carrier`` (a planetary set) also
    of the carrier's share 1 - u (1 has its own rule)."""
    if ratio != 0.0 and not 1.0 / RATIO_RANGE <= abs(ratio) <= RATIO_RANGE:
        yield (
            "ratio",
            f"ratio must lie between {1 / RATIO_RANGE:g} and {RATIO_RANGE:g} in magnitude "
            f"(got {ratio:g}): no machine has such a gear, and from about 1e8 on the "
            "slower speed cannot be told from rest",
        )
    share = 1.0 - ratio
    if carrier and share != 0.0 and abs(share) < 1.0 / RATIO_RANGE:
        yield (
            "ratio",
            f"1 - ratio (the carrier's share) must be at least {1 / RATIO_RANGE:g} in "
            f"magnitude (got {share:g}): the carrier's speed could not be told from rest",
        )


def param(
    description: str,
    unit: str | None = None,
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    ne: float | None = None,
    **kw: Any,
) -> Any:
    """A parameter: description, unit and bounds in one place (checked by validate)."""
    extra: dict[str, Any] = {}
    if unit:
        extra["x-unit"] = unit
    if gt is not None:
        extra["exclusiveMinimum"] = gt
    if ge is not None:
        extra["minimum"] = ge
    if le is not None:
        extra["maximum"] = le
    if lt is not None:
        extra["exclusiveMaximum"] = lt
    if ne is not None:
        extra["x-not"] = ne
    return Field(description=description, json_schema_extra=extra or None, **kw)


def bounds(field: FieldInfo) -> dict[str, float]:
    """The bounds declared by :func:`param` on a field (empty if none)."""
    extra = field.json_schema_extra
    if not isinstance(extra, dict):
        return {}
    keys = ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum", "x-not")
    return {k: float(v) for k, v in extra.items() if k in keys and isinstance(v, int | float)}


# --- signals of time -------------------------------------------------------------------


class TableSignal(Model):
    table: list[tuple[Num, Num]] = param(
        "Points [t, value], piecewise linear in time, held constant outside", min_length=1
    )


class StepSpec(Model):
    time: Num = param("Switching time", "s")
    before: Num = param("Value before the step", default=0.0)
    after: Num = param("Value from the step on", default=1.0)


class StepSignal(Model):
    step: StepSpec


class SineSpec(Model):
    amplitude: Num = param("Amplitude A", default=1.0)
    frequency: Num = param("Frequency f", "Hz", ge=0.0, default=1.0)
    phase: Num = param("Phase", "rad", default=0.0)
    offset: Num = param("Offset c: value = c + A sin(2 pi f (t - start) + phase)", default=0.0)
    start: Num = param(
        "Start: the offset alone before it (the phase is the phase here)", "s", default=0.0
    )
    stop: Num | None = param("Stop: the offset alone from it on (none: never)", "s", default=None)


class SineSignal(Model):
    sine: SineSpec


Signal: TypeAlias = Num | TableSignal | StepSignal | SineSignal

Id = Annotated[str, Field(pattern=ID_PATTERN, description="Unique id")]


class Placed(Model):
    """Editor fields of every item: a label and a position on the canvas."""

    label: str | None = None
    x: Num | None = None
    y: Num | None = None


class DeviceBase(Placed):
    id: Id
    links: list[str] = param("Mass ids in the order that fixes the signs (METHOD §2)")


AMBIENT = 293.15  # K, the default ambient temperature


class ThermalMass(Model):
    """The optional heat model of a device that turns work into heat (a clutch's plates, a
    brake disc): C dT/dt = P - G (T - T_ambient), T a state of the run when C is given."""

    heat_capacity: Num | None = param(
        "Heat capacity of its thermal mass; enables the temperature temperature.<id>",
        "J/K",
        gt=0.0,
        default=None,
    )
    thermal_conductance: Num = param(
        "Thermal conductance to the ambient: heat flow G (T - T_ambient)",
        "W/K",
        ge=0.0,
        default=0.0,
    )
    ambient_temperature: Num = param("Ambient temperature", "K", ge=0.0, default=AMBIENT)
    temperature0: Num | None = param(
        "Initial temperature (default: the ambient)", "K", ge=0.0, default=None
    )

    def thermal(self) -> bool:
        return self.heat_capacity is not None

    def t_start(self) -> float:
        return self.ambient_temperature if self.temperature0 is None else self.temperature0

    def heat_rules(self, more: dict[str, bool]) -> Iterator[tuple[str, str]]:
        """Heat fields given without a heat capacity (``more``: the device's own)."""
        if self.heat_capacity is None:  # (values, not presence: saved files hold defaults)
            given = {
                "thermal_conductance": self.thermal_conductance != 0.0,
                "ambient_temperature": self.ambient_temperature != AMBIENT,
                **more,
            }
            for f in (f for f, g in given.items() if g):
                yield f, f"{f} needs heat_capacity (the device has no thermal mass)"
