"""Typed model of the study document ``vsdyn.study/1`` (see docs/study-api.md): a scheme, the
parameters with their values, the design that combines them, and the figures per run."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, Literal, TypeAlias

from pydantic import Field, ValidationError

from vsdyn.params import Id, Model, Num
from vsdyn.scheme import Scheme, SchemeError, format_loc, matched_signal_errors

FORMAT = "vsdyn.study/1"


class StudyError(SchemeError):
    """A bad study: the message starts with the place (``parameters[0].ref``) and names
    the reference, figure or rule broken."""


class Range(Model):
    start: Num
    stop: Num
    num: int = Field(ge=1, le=1_000_000, strict=True, description="Points, both ends included")


class Parameter(Model):
    ref: str = Field(min_length=1, max_length=500, description="'<id>.<field>[.<key-or-index>...]'")
    values: list[Num] | None = Field(None, min_length=1, max_length=1_000_000)
    range: Range | None = None
    low: Num | None = None
    high: Num | None = None


class RandomSpec(Model):
    samples: int = Field(ge=1, le=1_000_000, strict=True)
    seed: int = Field(0, ge=0, le=2**63 - 1, strict=True)


class RandomDesign(Model):
    random: RandomSpec


Design: TypeAlias = Literal["grid", "zip"] | RandomDesign


class ShiftDuration(Model):
    kind: Literal["shift_duration"]
    release: Id = Field(description="Friction device that unlocks first")
    apply: Id = Field(description="Friction device that locks after it")
    name: str | None = Field(None, min_length=1, max_length=200)


class DeviceFigure(Model):
    kind: Literal[
        "peak_torque", "rms_torque", "friction_work", "peak_specific_power", "peak_temperature"
    ]
    device: Id
    name: str | None = Field(None, min_length=1, max_length=200)


class MassFigure(Model):
    kind: Literal["peak_jerk", "final_speed"]
    mass: Id
    name: str | None = Field(None, min_length=1, max_length=200)


class EnergyFigure(Model):
    kind: Literal["energy_residual"]
    name: str | None = Field(None, min_length=1, max_length=200)


Figure = Annotated[
    ShiftDuration | DeviceFigure | MassFigure | EnergyFigure, Field(discriminator="kind")
]


class Study(Model):
    format: Literal["vsdyn.study/1"] = "vsdyn.study/1"
    name: str = Field("Untitled study", max_length=200)
    scheme: Scheme
    parameters: list[Parameter] = Field(min_length=1, max_length=32)
    design: Design = "grid"
    figures: list[Figure] = Field(min_length=1, max_length=64)

    def to_dict(self) -> dict[str, Any]:
        return self.model_dump(mode="json", exclude_none=True)


def figure_name(fig: ShiftDuration | DeviceFigure | MassFigure | EnergyFigure) -> str:
    """The column name of a figure: its ``name`` or ``<kind>.<id>``."""
    if fig.name:
        return fig.name
    if isinstance(fig, ShiftDuration):
        return f"shift_duration.{fig.release}.{fig.apply}"
    if isinstance(fig, DeviceFigure):
        return f"{fig.kind}.{fig.device}"
    if isinstance(fig, MassFigure):
        return f"{fig.kind}.{fig.mass}"
    return fig.kind


def load_study(source: str | Path | dict[str, Any] | Study) -> Study:
    """A study from a path, JSON text or a dict; raises :class:`StudyError` naming the field."""
    if isinstance(source, Study):
        return source
    data: Any = source
    if not isinstance(source, dict):
        text = str(source)
        try:
            raw = text if text.lstrip().startswith("{") else Path(text).read_text("utf-8")
        except OSError as exc:
            raise StudyError(f"{text}: cannot read ({exc.strerror})") from exc
        try:
            data = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise StudyError(
                f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from exc
    if not isinstance(data, dict):
        raise StudyError("(study): a study is a JSON object")
    if data.get("format", FORMAT) != FORMAT:
        raise StudyError(f"format: expected '{FORMAT}', got {data['format']!r}")
    try:
        return Study.model_validate(data)
    except ValidationError as exc:
        errs = matched_signal_errors(exc.errors())
        e = errs[0]
        loc = tuple(p for p in e["loc"] if p not in _TAGS)
        more = f" (and {len(errs) - 1} more)" if len(errs) > 1 else ""
        raise StudyError(f"{format_loc(loc)}: {e['msg']}{more}") from exc


# discriminator tags pydantic puts into error locations
_TAGS = {
    "shift_duration",
    "peak_torque",
    "rms_torque",
    "friction_work",
    "peak_specific_power",
    "peak_temperature",
    "peak_jerk",
    "final_speed",
    "energy_residual",
    "RandomDesign",
    "literal['grid','zip']",
}
