"""Typed model of the scheme interchange format ``vsdyn.scheme/1``.

The model checks the *shape* of a scheme (types, required fields, known kinds).
Physical rules (positive inertia, link counts, redundant constraints, ...) are
checked by :mod:`vsdyn.validate`, which names the device and the rule broken.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

from vsdyn.devices import (
    ELASTIC_KINDS,
    FRICTION_KINDS,
    LINK_COUNT,
    RIGID_KINDS,
    Device,
    Load,
)
from vsdyn.params import Id, Model, Num, Placed, Signal, param

FORMAT = "vsdyn.scheme/1"
EXAMPLES_DIR = Path(__file__).parent / "examples"

__all__ = [
    "ELASTIC_KINDS",
    "FORMAT",
    "FRICTION_KINDS",
    "LINK_COUNT",
    "RIGID_KINDS",
    "Device",
    "Load",
    "Mass",
    "Scheme",
    "SchemeError",
    "Signal",
    "Simulation",
    "Slider",
    "json_schema",
    "load_scheme",
]


class Mass(Placed):
    id: Id
    inertia: Num = param("Moment of inertia J", "kg·m²", gt=0.0)
    omega0: Num | None = param(
        "Initial angular speed; leave it out to let the mass follow its rigid neighbours",
        "rad/s",
        default=None,
    )


# --- simulation and scheme ---------------------------------------------------------


class Simulation(Model):
    t_end: Num = param("End time", "s", gt=0.0)
    output_interval: Num | None = param(
        "Output grid step (default t_end/1000)", "s", gt=0.0, default=None
    )
    rtol: Num | None = param("Relative tolerance (default 1e-9)", gt=0.0, lt=1.0, default=None)
    atol: Num | None = param("Absolute tolerance (default 1e-9)", gt=0.0, default=None)
    max_step: Num | None = param("Largest step", "s", gt=0.0, default=None)

    def interval(self) -> float:
        """The output interval (default t_end / 1000)."""
        return self.output_interval if self.output_interval is not None else self.t_end / 1000

    def output_points(self) -> int | None:
        """Points of the output grid (0, dt, 2 dt, ... and t_end last), or None when t_end
        and the interval are not usable positive numbers."""
        dt = self.interval()
        if not (math.isfinite(self.t_end) and self.t_end > 0 and math.isfinite(dt) and dt > 0):
            return None
        q = self.t_end / dt
        if not q <= 1e15:  # also inf, when dt underflows
            return 10**15
        n = int(math.floor(q + 1e-9)) + 1
        return n + 1 if self.t_end - (n - 1) * dt > 1e-9 * dt else n


# --- editor fields ------------------------------------------------------------------

# "<id>.<field>[.<key|index>...]": a number inside a mass, device or load
REF_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*(\.([A-Za-z_][A-Za-z0-9_]*|[0-9]+))+$"
# fields of an item that are the editor's layout, not parameters
LAYOUT_FIELDS = ("x", "y")


class Slider(Model):
    """A slider of the editor over one numeric parameter (the solver ignores it)."""

    ref: str = Field(
        pattern=REF_PATTERN,
        description=(
            "The parameter: '<id>.<field>' or a number inside a field, "
            "e.g. 'F2.capacity', 'F2.engagement.table.2.0', 'T1.torque.step.time'"
        ),
    )
    min: Num = param("Lowest value of the slider")
    max: Num = param("Highest value of the slider (> min)")
    step: Num | None = param(
        "Increment of the slider (default (max - min) / 100)", gt=0.0, default=None
    )

    @model_validator(mode="after")
    def _range(self) -> Slider:
        if not self.min < self.max:
            raise PydanticCustomError(
                "slider_range", f"min ({self.min:g}) must be less than max ({self.max:g})"
            )
        if self.step is not None and not self.step > 0:
            raise PydanticCustomError("slider_range", f"step ({self.step:g}) must be > 0")
        return self


def resolve_ref(items: dict[str, dict[str, Any]], ref: str) -> float:
    """The number that ``ref`` names in the items (id -> JSON data); ValueError says why not."""
    parts = ref.split(".")
    item_id, path = parts[0], parts[1:]
    if item_id not in items:
        raise ValueError(f"no mass, device or load has the id {item_id!r}")
    if path[0] in LAYOUT_FIELDS:
        raise ValueError(f"{path[0]!r} is the editor's layout, not a parameter")
    node: Any = items[item_id]
    for k, part in enumerate(path):
        where = ".".join([item_id, *path[: k + 1]])
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            raise ValueError(f"{where} does not exist")
    if isinstance(node, bool) or not isinstance(node, int | float):
        raise ValueError(f"{ref} is not a number")
    return float(node)


class Scheme(Model):
    format: Literal["vsdyn.scheme/1"] = "vsdyn.scheme/1"
    name: str = "Untitled"
    description: str | None = None
    masses: list[Mass] = Field(default_factory=list)
    devices: list[Device] = Field(default_factory=list)
    loads: list[Load] = Field(default_factory=list)
    simulation: Simulation
    sliders: list[Slider] | None = Field(
        default=None,
        description="The editor's sliders over parameters (optional; the solver ignores them)",
    )

    @field_validator("sliders", mode="after")
    @classmethod
    def _slider_refs(cls, sliders: list[Slider] | None, info: ValidationInfo) -> Any:
        data = info.data
        if not sliders or not all(k in data for k in ("masses", "devices", "loads")):
            return sliders  # an item failed its own validation: that error is reported
        items = {
            x.id: x.model_dump(mode="json")
            for x in (*data["masses"], *data["devices"], *data["loads"])
        }
        seen: set[str] = set()
        for i, s in enumerate(sliders):
            try:
                resolve_ref(items, s.ref)
            except ValueError as exc:
                raise PydanticCustomError(
                    "slider_ref", f"sliders[{i}].ref {s.ref!r}: {exc}"
                ) from None
            if s.ref in seen:
                raise PydanticCustomError(
                    "slider_ref", f"sliders[{i}].ref {s.ref!r}: a second slider of that parameter"
                )
            seen.add(s.ref)
        return sliders

    def to_dict(self) -> dict[str, Any]:
        """The scheme as JSON-ready data, without the fields left at None."""
        return self.model_dump(mode="json", exclude_none=True)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False)

    def save(self, path: str | Path) -> None:
        Path(path).write_text(self.to_json() + "\n", encoding="utf-8")


class SchemeError(ValueError):
    """Bad input: a message that names the field or device and the rule broken."""


def format_loc(loc: tuple[int | str, ...]) -> str:
    """('devices', 3, 'clutch', 'links', 1) -> 'devices[3].links[1]' (drops union tags)."""
    out = ""
    prev_int = False
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            prev_int = True
            continue
        # pydantic puts the discriminator tag or union member after an index: skip it
        if prev_int and (part in LINK_COUNT or part in ("torque", "speed_curve")):
            prev_int = False
            continue
        if part in ("float", "TableSignal", "StepSignal", "SineSignal"):
            continue
        prev_int = False
        out += ("." if out else "") + str(part)
    return out or "(scheme)"


_SIGNAL_KEYS = {"TableSignal": "table", "StepSignal": "step", "SineSignal": "sine"}


def matched_signal_errors(errors: list[Any]) -> list[Any]:
    """Pydantic's errors with, for a signal that fails every member of its union, only those
    of the member whose key it has: a {"sine": {...}} with a bad amplitude is reported at
    ...sine.amplitude, not as "not a number", "table missing", "sine not permitted"."""
    matched: dict[tuple[Any, ...], str] = {}
    for e in errors:
        loc = tuple(e["loc"])
        for k, part in enumerate(loc[:-2]):
            if part in _SIGNAL_KEYS and loc[k + 1] == _SIGNAL_KEYS[part]:
                matched[loc[:k]] = str(part)
    if not matched:
        return errors

    def other_member(loc: tuple[Any, ...]) -> bool:
        return any(
            loc[:k] in matched
            and (part in _SIGNAL_KEYS or part == "float")
            and part != matched[loc[:k]]
            for k, part in enumerate(loc)
        )

    return [e for e in errors if not other_member(tuple(e["loc"]))]


def validation_messages(err: ValidationError) -> list[tuple[str, str]]:
    """(path, message) for each error of a pydantic validation of a scheme."""
    seen: set[tuple[str, str]] = set()
    out: list[tuple[str, str]] = []
    for e in matched_signal_errors(err.errors()):
        item = (format_loc(tuple(e["loc"])), str(e["msg"]))
        if item not in seen:
            seen.add(item)
            out.append(item)
    return out


def load_scheme(source: str | Path | dict[str, Any] | Scheme) -> Scheme:
    """Read a scheme from a path, a JSON string, a dict, or the name of a shipped example.

    Raises :class:`SchemeError` with the path of the first offending field.
    """
    if isinstance(source, Scheme):
        return source
    data: Any
    if isinstance(source, dict):
        data = source
    else:
        text = str(source)
        if isinstance(source, str) and text.lstrip().startswith("{"):
            raw = text
        else:
            path = Path(text)
            if not path.exists():
                shipped = sorted(p.stem for p in EXAMPLES_DIR.glob("*.json"))
                if text in shipped:
                    path = EXAMPLES_DIR / f"{text}.json"
                else:
                    raise SchemeError(
                        f"{text}: no such file, and no shipped example of that name "
                        f"(examples: {', '.join(shipped)})"
                    )
            try:
                raw = path.read_text(encoding="utf-8")
            except OSError as exc:
                raise SchemeError(f"{text}: cannot read ({exc.strerror})") from exc
        try:
            data = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise SchemeError(
                f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from exc
    if not isinstance(data, dict):
        raise SchemeError("(scheme): a scheme is a JSON object")
    if "format" in data and data["format"] != FORMAT:
        raise SchemeError(f"format: expected '{FORMAT}', got {data['format']!r}")
    try:
        return Scheme.model_validate(data)
    except ValidationError as exc:
        msgs = validation_messages(exc)
        where, msg = msgs[0]
        more = f" (and {len(msgs) - 1} more)" if len(msgs) > 1 else ""
        raise SchemeError(f"{where}: {msg}{more}") from exc


def json_schema() -> dict[str, Any]:
    """JSON Schema of ``vsdyn.scheme/1`` as the model defines it."""
    schema = Scheme.model_json_schema()
    schema["$id"] = "https://vsdyn.invalid/schema/vsdyn.scheme-1.json"
    schema["title"] = "vsdyn.scheme/1"
    return schema
