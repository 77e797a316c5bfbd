"""Declarations shared by the scheme model and the device modules: the pydantic base,
numbers with units and bounds, and the signal models.

A parameter is declared once, with :func:`param`: its description, unit and bounds go
into the JSON Schema (``x-unit``, ``minimum``/``exclusiveMinimum``/``maximum``, ``x-not``),
and :mod:`vsdyn.validate` checks the bounds from the same declaration, so that a rule
broken is reported with the device and the field instead of a pydantic type error.
"""

from __future__ import annotations

from typing import Annotated, Any, TypeAlias

from pydantic import BaseModel, ConfigDict, Field
from pydantic.fields import FieldInfo

ID_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"

# numbers are strict (no "1" or true for a number) and finite (no NaN, no Infinity)
Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]


class Model(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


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
