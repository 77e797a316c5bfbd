"""Typed model of the scheme interchange format ``vsdyn.scheme/1``.

The model checks the *shape* of a scheme (types, required fields, known kinds).
Physical rules (positive inertia, link counts, redundant constraints, ...) are
checked by :mod:`vsdyn.validate`, which names the device and the rule broken.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, ConfigDict, Field, ValidationError

FORMAT = "vsdyn.scheme/1"
ID_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


def _f(description: str, unit: str | None = None, **kw: Any) -> Any:
    extra: dict[str, Any] = {}
    if unit:
        extra["x-unit"] = unit
    return Field(description=description, json_schema_extra=extra or None, **kw)


# --- signals -------------------------------------------------------------------


class TableSignal(_Model):
    table: list[tuple[float, float]] = _f(
        "Points [t, value], piecewise linear in time, held constant outside", min_length=1
    )


class StepSpec(_Model):
    time: float = _f("Switching time", "s")
    before: float = _f("Value before the step", default=0.0)
    after: float = _f("Value from the step on", default=1.0)


class StepSignal(_Model):
    step: StepSpec


class SineSpec(_Model):
    amplitude: float = _f("Amplitude A", default=1.0)
    frequency: float = _f("Frequency f", "Hz", default=1.0)
    phase: float = _f("Phase", "rad", default=0.0)
    offset: float = _f("Offset c: value = c + A sin(2 pi f t + phase)", default=0.0)


class SineSignal(_Model):
    sine: SineSpec


Signal: TypeAlias = float | TableSignal | StepSignal | SineSignal


# --- masses ----------------------------------------------------------------------

Id = Annotated[str, Field(pattern=ID_PATTERN, description="Unique id")]


class Mass(_Model):
    id: Id
    inertia: float = _f("Moment of inertia J (> 0)", "kg·m²")
    omega0: float | None = _f(
        "Initial angular speed; leave it out to let the mass follow its rigid neighbours",
        "rad/s",
        default=None,
    )
    label: str | None = None
    x: float | None = None
    y: float | None = None


# --- devices ---------------------------------------------------------------------


class _Device(_Model):
    id: Id
    links: list[str] = _f("Mass ids in the order that fixes the signs (METHOD §2)")
    label: str | None = None
    x: float | None = None
    y: float | None = None


class Shaft(_Device):
    kind: Literal["shaft"]


class Gear(_Device):
    kind: Literal["gear"]
    ratio: float = _f("Ratio u: omega_a = u omega_b")


class Differential(_Device):
    kind: Literal["differential"]
    ratio: float = _f(
        "Internal ratio u: omega_1 - u omega_2 - (1-u) omega_3 = 0 (link 3 = carrier)"
    )


class _Friction(_Device):
    capacity: float = _f("Kinetic friction moment at engagement 1 (>= 0)", "N·m")
    engagement: Signal = _f("Engagement 0..1 over time (values below 0 mean 0)", default=1.0)
    static_factor: float = _f("Static / kinetic capacity (>= 1)", default=1.0)
    friction_area: float | None = _f(
        "Friction area; enables specific friction power and work", "m²", default=None
    )


class Clutch(_Friction):
    kind: Literal["clutch"]


class Brake(_Friction):
    kind: Literal["brake"]


class OneWayClutch(_Device):
    kind: Literal["one_way_clutch"]


class SpringDamper(_Device):
    kind: Literal["spring_damper"]
    stiffness: float = _f("Torsional stiffness c (> 0)", "N·m/rad")
    damping: float = _f("Damping d (>= 0)", "N·m·s/rad", default=0.0)
    ratio: float = _f("Ratio u: relative speed omega_a - u omega_b", default=1.0)
    torque0: float = _f("Initial elastic moment", "N·m", default=0.0)


class Damper(_Device):
    kind: Literal["damper"]
    damping: float = _f("Damping d (>= 0): moment -d omega_a to the ground", "N·m·s/rad")


class TorqueConverter(_Device):
    kind: Literal["torque_converter"]
    speed_ratio: list[float] = _f("Speed ratios i = omega_turbine/omega_pump, increasing")
    pump_coefficient: list[float] = _f(
        "Pump coefficient lambda(i): pump load lambda omega_p |omega_p|", "N·m·s²"
    )
    torque_ratio: list[float] = _f("Torque ratio K(i): turbine moment / pump moment")


Device = Annotated[
    Shaft
    | Gear
    | Differential
    | Clutch
    | Brake
    | OneWayClutch
    | SpringDamper
    | Damper
    | TorqueConverter,
    Field(discriminator="kind"),
]

RIGID_KINDS = ("shaft", "gear", "differential")
FRICTION_KINDS = ("clutch", "brake", "one_way_clutch")
ELASTIC_KINDS = ("spring_damper",)
LINK_COUNT = {
    "shaft": 2,
    "gear": 2,
    "differential": 3,
    "clutch": 2,
    "brake": 1,
    "one_way_clutch": 2,
    "spring_damper": 2,
    "damper": 1,
    "torque_converter": 2,
}


# --- loads -----------------------------------------------------------------------


class TorqueLoad(_Model):
    id: Id
    kind: Literal["torque"]
    mass: str = _f("Mass the moment acts on")
    torque: Signal = _f("External moment M_B over time", "N·m")
    label: str | None = None
    x: float | None = None
    y: float | None = None


class SpeedCurveLoad(_Model):
    id: Id
    kind: Literal["speed_curve"]
    mass: str = _f("Mass the moment acts on")
    speed: list[float] = _f("Speeds, increasing", "rad/s")
    torque: list[float] = _f("Moments at those speeds (piecewise linear, held at the ends)", "N·m")
    scale: Signal = _f("Scale over time (e.g. throttle)", default=1.0)
    label: str | None = None
    x: float | None = None
    y: float | None = None


Load = Annotated[TorqueLoad | SpeedCurveLoad, Field(discriminator="kind")]


# --- simulation and scheme ---------------------------------------------------------


class Simulation(_Model):
    t_end: float = _f("End time (> 0)", "s")
    output_interval: float | None = _f("Output grid step (default t_end/1000)", "s", default=None)
    rtol: float | None = _f("Relative tolerance (default 1e-6)", default=None)
    atol: float | None = _f("Absolute tolerance (default 1e-6)", default=None)
    max_step: float | None = _f("Largest step", "s", default=None)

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
        if q > 1e15:
            return int(q)
        n = int(math.floor(q + 1e-9)) + 1
        return n + 1 if self.t_end - (n - 1) * dt > 1e-9 * dt else n


class Scheme(_Model):
    format: Literal["vsdyn.scheme/1"] = "vsdyn.scheme/1"
    name: str = "Untitled"
    description: str | None = None
    masses: list[Mass] = Field(default_factory=list)
    devices: list[Device] = Field(default_factory=list)
    loads: list[Load] = Field(default_factory=list)
    simulation: Simulation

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


def validation_messages(err: ValidationError) -> list[tuple[str, str]]:
    """(path, message) for each error of a pydantic validation of a scheme."""
    seen: set[tuple[str, str]] = set()
    out: list[tuple[str, str]] = []
    for e in err.errors():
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
                from vsdyn.examples import example_names, example_path

                if text in example_names():
                    path = example_path(text)
                else:
                    raise SchemeError(
                        f"{text}: no such file, and no shipped example of that name "
                        f"(examples: {', '.join(example_names())})"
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
