"""Regularity and structure checks, run before any solving (METHOD §1, §3).

Each rule yields a :class:`Diagnostic` that names the path, the device and the rule.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
from pydantic import BaseModel

from vsdyn.devices import (
    GROUP_OF,
    LINK_COUNT,
    Brake,
    Clutch,
    Differential,
    TorqueConverter,
    TorqueLoad,
)
from vsdyn.devices.friction import trigger_terms
from vsdyn.devices.lossy import LOSS_SUFFIX
from vsdyn.params import bounds
from vsdyn.scheme import Scheme, SchemeError, load_scheme
from vsdyn.signals import SINE_STEP_FRACTION
from vsdyn.structure import (
    SRM,
    InitialState,
    build_srm,
    dependent_columns,
    immobilised_masses,
    initial_state,
)


@dataclass(frozen=True)
class Diagnostic:
    path: str
    device: str | None
    message: str
    severity: Literal["error", "warning"] = "error"

    def to_dict(self) -> dict[str, Any]:
        return {
            "path": self.path,
            "device": self.device,
            "message": self.message,
            "severity": self.severity,
        }

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


# most output points of a run (the API's limit, VSDYN_MAX_OUTPUT_POINTS, is usually lower)
MAX_OUTPUT_POINTS = 10_000_001
# most steps of a run
MAX_STEPS = 20_000_000


class SchemeInvalid(SchemeError):
    """The scheme breaks a rule; ``diagnostics`` lists every error."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = diagnostics
        first = diagnostics[0]
        more = f" (and {len(diagnostics) - 1} more)" if len(diagnostics) > 1 else ""
        super().__init__(f"{first}{more}")


def _finite(x: float) -> bool:
    return math.isfinite(x)


_RULE: dict[str, tuple[str, Callable[[float, float], bool]]] = {
    "exclusiveMinimum": ("> {v:g}", lambda x, v: x > v),
    "minimum": (">= {v:g}", lambda x, v: x >= v),
    "maximum": ("<= {v:g}", lambda x, v: x <= v),
    "exclusiveMaximum": ("< {v:g}", lambda x, v: x < v),
    "x-not": ("!= {v:g}", lambda x, v: x != v),
}


Declared = tuple[list[tuple[str, dict[str, float]]], list[str]]
_DECLARED: dict[type[BaseModel], Declared] = {}


def _may_hold_model(tp: Any) -> bool:
    if isinstance(tp, type):
        return issubclass(tp, BaseModel)
    return any(_may_hold_model(a) for a in get_args(tp))


def _declared(cls: type[BaseModel]) -> Declared:
    """(field, its bounds) of the bounded fields of a model class, and the fields that may
    hold a model (a signal); read once per class."""
    out = _DECLARED.get(cls)
    if out is None:
        fields = cls.model_fields.items()
        bounded = [(name, bounds(fld)) for name, fld in fields if bounds(fld)]
        nested = [name for name, fld in fields if _may_hold_model(fld.annotation)]
        out = _DECLARED[cls] = (bounded, nested)
    return out


def _bounds(
    path: str, dev: str | None, obj: BaseModel, skip: tuple[str, ...] = ()
) -> Iterator[Diagnostic]:
    """The bounds each field declares (:func:`vsdyn.params.param`), on obj and the signal
    models it holds."""
    bounded, nested = _declared(type(obj))
    for name in nested:
        x = getattr(obj, name)
        if isinstance(x, BaseModel):
            yield from _bounds(f"{path}.{name}", dev, x)
    for name, rules in bounded:
        x = getattr(obj, name)
        if name in skip or not isinstance(x, int | float) or isinstance(x, bool):
            continue
        broken = [_RULE[k][0].format(v=v) for k, v in rules.items() if not _RULE[k][1](float(x), v)]
        if broken:
            yield Diagnostic(
                f"{path}.{name}", dev, f"{name} must be {' and '.join(broken)} (got {x:g})"
            )


def _signal(
    path: str, dev: str | None, sig: Any, t_end: float | None = None, whole: bool = False
) -> Iterator[Diagnostic]:
    """Table order, a sine's window, and (given t_end) a sine too fast to finish in
    MAX_STEPS: every step is at most SINE_STEP_FRACTION of its period while it runs (over
    the ``whole`` run for a triggered profile, whose start is not known before)."""
    table = getattr(sig, "table", None)
    if table is not None and any(b[0] < a[0] for a, b in zip(table, table[1:], strict=False)):
        yield Diagnostic(path, dev, "table times must not decrease")
    sine = getattr(sig, "sine", None)
    if sine is not None and sine.stop is not None and not sine.stop > sine.start:
        yield Diagnostic(
            f"{path}.sine.stop",
            dev,
            f"stop must be > start = {sine.start:g} (got {sine.stop:g})",
        )
    elif sine is not None and t_end is not None and sine.amplitude != 0 and sine.frequency > 0:
        stop = t_end if sine.stop is None or whole else min(sine.stop, t_end)
        span = stop - (0.0 if whole else max(sine.start, 0.0))
        steps = span * sine.frequency / SINE_STEP_FRACTION
        if steps > MAX_STEPS:
            yield Diagnostic(
                f"{path}.sine.frequency",
                dev,
                f"a sine of {sine.frequency:g} Hz for {span:g} s takes "
                f"at least {steps:.3g} steps ({1 / SINE_STEP_FRACTION:g} a period), more than "
                f"{MAX_STEPS}: make the frequency lower or the time shorter",
            )


def _trigger(path: str, dev: str, tr: Any, scheme: Scheme) -> Iterator[Diagnostic]:
    """The watched series of a shift trigger must be the scheme's."""
    groups = {d.id: GROUP_OF.get(d.kind, "") for d in scheme.devices}
    fric = [k for k, g in groups.items() if g == "friction"]
    elastic = [k for k, g in groups.items() if g == "elastic"]
    thermal = [d.id for d in scheme.devices if getattr(d, "heat_capacity", None) is not None]
    masses = [m.id for m in scheme.masses]
    for field, name in (("series", tr.series), ("ratio_to", tr.ratio_to)):
        if name is not None and trigger_terms(name, masses, fric, elastic, thermal) is None:
            yield Diagnostic(
                f"{path}.{field}",
                dev,
                f"{field} '{name}' is no series a trigger can watch: omega.<mass>, "
                "slip.<friction device>, torque.<elastic device>, temperature.<device with "
                "heat_capacity>",
            )


def _increasing(values: list[float]) -> bool:
    return all(b > a for a, b in zip(values, values[1:], strict=False))


def _parameters(scheme: Scheme, only: set[str] | None = None) -> Iterator[Diagnostic]:
    for i, d in enumerate(scheme.devices):
        if only is not None and d.id not in only:
            continue
        p = f"devices[{i}]"
        yield from _bounds(p, d.id, d)
        if isinstance(d, Differential) and d.ratio == 1.0:
            yield Diagnostic(
                f"{p}.ratio", d.id, "ratio 1 leaves the carrier (link 3) out of the constraint"
            )
        for name, message in getattr(d, "rules", lambda: ())():  # the device's own rules
            yield Diagnostic(f"{p}.{name}", d.id, message)
        if isinstance(d, Clutch | Brake):
            if d.trigger is not None:
                yield from _trigger(f"{p}.trigger", d.id, d.trigger, scheme)
            # a triggered profile's sine bounds the steps of the whole run
            t_end, whole = scheme.simulation.t_end, d.trigger is not None
            yield from _signal(f"{p}.engagement", d.id, d.engagement, t_end, whole)
            if d.f_normalized is not None:
                yield from _signal(f"{p}.f_normalized", d.id, d.f_normalized, t_end, whole)
        if isinstance(d, TorqueConverter):
            tc = d
            n = len(tc.speed_ratio)
            if n < 2 or len(tc.pump_coefficient) != n or len(tc.torque_ratio) != n:
                yield Diagnostic(
                    f"{p}.speed_ratio",
                    d.id,
                    "speed_ratio, pump_coefficient and torque_ratio need equal lengths >= 2",
                )
            elif not _increasing(tc.speed_ratio):
                yield Diagnostic(f"{p}.speed_ratio", d.id, "speed_ratio must increase")
            elif min(tc.pump_coefficient) < 0:
                yield Diagnostic(f"{p}.pump_coefficient", d.id, "pump_coefficient must be >= 0")
            else:
                lam1 = float(np.interp(1.0, tc.speed_ratio, tc.pump_coefficient))
                if tc.speed_ratio[0] > 0 or tc.speed_ratio[-1] < 1 or lam1 != 0:
                    yield Diagnostic(
                        f"{p}.speed_ratio",
                        d.id,
                        "the tables should cover speed ratios 0 to 1 with pump_coefficient 0 at "
                        f"i = 1 (got {lam1:g}), so that the turbine can overrun the pump smoothly",
                        "warning",
                    )
    for i, ld in enumerate(scheme.loads):
        if only is not None and ld.id not in only:
            continue
        p = f"loads[{i}]"
        yield from _bounds(p, ld.id, ld)
        if isinstance(ld, TorqueLoad):
            yield from _signal(f"{p}.torque", ld.id, ld.torque, scheme.simulation.t_end)
        else:
            n = len(ld.speed)
            if n < 1 or len(ld.torque) != n:
                yield Diagnostic(f"{p}.speed", ld.id, "speed and torque need equal lengths >= 1")
            elif not _increasing(ld.speed):
                yield Diagnostic(f"{p}.speed", ld.id, "speed must increase")
            yield from _signal(f"{p}.scale", ld.id, ld.scale, scheme.simulation.t_end)
    s = scheme.simulation
    yield from _bounds("simulation", None, s)
    points = s.output_points()
    if points is None and s.t_end > 0 and s.output_interval is None:
        yield Diagnostic("simulation.t_end", None, f"t_end {s.t_end} is too small to be divided")
    elif points is not None and points > MAX_OUTPUT_POINTS:
        yield Diagnostic(
            "simulation.output_interval",
            None,
            f"t_end / output_interval gives {points} output points, more than "
            f"{MAX_OUTPUT_POINTS}: make output_interval larger",
        )
    if s.max_step is not None and s.max_step > 0 and s.t_end / s.max_step > MAX_STEPS:
        yield Diagnostic(
            "simulation.max_step",
            None,
            f"t_end / max_step needs {s.t_end / s.max_step:.3g} steps, more than {MAX_STEPS}: "
            "make max_step larger",
        )
    if s.output_interval is not None and s.output_interval > s.t_end > 0:
        yield Diagnostic(
            "simulation.output_interval", None, "output_interval must not exceed t_end"
        )


def _links(scheme: Scheme) -> Iterator[Diagnostic]:
    """Ids, link counts, link targets, regularity (every end on a mass with J > 0)."""
    seen: dict[str, str] = {}
    items = (
        [(f"masses[{i}]", m.id) for i, m in enumerate(scheme.masses)]
        + [(f"devices[{i}]", d.id) for i, d in enumerate(scheme.devices)]
        + [(f"loads[{i}]", ld.id) for i, ld in enumerate(scheme.loads)]
    )
    for path, ident in items:
        if ident in seen:
            yield Diagnostic(
                f"{path}.id", ident, f"duplicate id '{ident}' (already used by {seen[ident]})"
            )
        else:
            seen[ident] = path
    masses = {m.id: m for m in scheme.masses}
    attached: dict[str, list[str]] = {m: [] for m in masses}
    for i, d in enumerate(scheme.devices):
        want = LINK_COUNT[d.kind]
        if len(d.links) != want:
            yield Diagnostic(
                f"devices[{i}].links",
                d.id,
                f"{d.kind} {d.id} needs {want} link{'s' if want > 1 else ''}, got {len(d.links)}",
            )
        for li, link in enumerate(d.links):
            if link not in masses:
                other = " (it is a device or load, not a mass)" if link in seen else ""
                yield Diagnostic(
                    f"devices[{i}].links[{li}]",
                    d.id,
                    f"{d.kind} {d.id} links to unknown mass '{link}'{other}",
                )
            else:
                attached[link].append(d.id)
        dup = {x for x in d.links if d.links.count(x) > 1}
        if dup:
            yield Diagnostic(
                f"devices[{i}].links",
                d.id,
                f"{d.kind} {d.id} links mass {', '.join(sorted(dup))} twice; "
                "each link must be a different mass",
            )
    for i, ld in enumerate(scheme.loads):
        if ld.mass not in masses:
            yield Diagnostic(
                f"loads[{i}].mass", ld.id, f"load {ld.id} acts on unknown mass '{ld.mass}'"
            )
    for i, m in enumerate(scheme.masses):
        if not m.inertia > 0:
            devs = attached[m.id]
            on = f"; it carries {', '.join(devs)}" if devs else ""
            yield Diagnostic(
                f"masses[{i}].inertia",
                m.id,
                f"mass {m.id} has inertia {m.inertia}: every device end must sit on a mass with "
                f"J > 0 (a regular scheme, paper Fig. 1) — a clutch or rigid device must join "
                f"masses, not a massless end{on}",
            )


def _rigid_structure(scheme: Scheme, srm_: SRM) -> Iterator[Diagnostic]:
    """Redundant or contradictory constant-structure rigid devices (shaft, gear, differential)."""
    rigid = [k for k, g in enumerate(srm_.groups) if g == "rigid"]
    if not rigid:
        return
    G = srm_.A[:, rigid]
    path_of = {d.id: f"devices[{i}]" for i, d in enumerate(scheme.devices)}
    owner = {d.id: d.id for d in scheme.devices}
    for i, d in enumerate(scheme.devices):  # a lossy gear's loss element is the gear's
        if d.kind in ("lossy_gear", "lossy_differential"):
            path_of[d.id + LOSS_SUFFIX] = f"devices[{i}]"
            owner[d.id + LOSS_SUFFIX] = d.id
    for group in dependent_columns(G):
        names = [srm_.devices[rigid[c]] for c in group]
        yield Diagnostic(
            path_of[names[0]],
            names[0],
            f"rigid devices {', '.join(names)} are redundant: their constraints are linearly "
            "dependent (e.g. two shafts between the same masses, or a loop of gears) — remove one",
        )
    # an orthonormal basis of range(G): a column in it adds nothing to G's rank
    U, sv, _ = np.linalg.svd(G, full_matrices=False)
    Q = U[:, sv > sv.max(initial=0.0) * max(G.shape) * np.finfo(float).eps]
    for k, g in enumerate(srm_.groups):
        if g == "friction":
            col = srm_.A[:, [k]]
            norm = float(np.linalg.norm(col))
            rest = float(np.linalg.norm(col - Q @ (Q.T @ col)))
            if norm > 0 and rest <= 1e-9 * norm:
                on = sorted(
                    srm_.devices[rigid[c]]
                    for c in range(len(rigid))
                    if np.any((G[:, c] != 0) & (col[:, 0] != 0))
                )
                yield Diagnostic(
                    path_of[srm_.devices[k]],
                    owner[srm_.devices[k]],
                    f"{srm_.kinds[k]} {srm_.devices[k]} can never slip: the rigid devices "
                    f"{', '.join(on) or '(of its masses)'} already fix its slip speed to zero "
                    "(locked, it would over-constrain them)",
                )
    stuck = immobilised_masses(G)
    if stuck:
        cols = {srm_.devices[rigid[c]] for c in range(len(rigid)) for j in stuck if G[j, c] != 0}
        names = sorted(cols)
        yield Diagnostic(
            path_of[names[0]],
            names[0],
            f"rigid devices {', '.join(names)} are contradictory: they allow masses "
            f"{', '.join(srm_.masses[j] for j in stuck)} only to stand still "
            "(e.g. a gear loop with inconsistent ratios)",
        )


def _initial_speeds(scheme: Scheme, srm_: SRM, init: InitialState) -> Iterator[Diagnostic]:
    """Warn when given initial speeds violate a rigid or initially locked device."""
    new, _, broken = init
    if broken:
        given = [m.omega0 for m in scheme.masses]
        changed = [
            f"{srm_.masses[j]}={new[j]:.6g}"
            for j, w in enumerate(given)
            if w is not None and abs(new[j] - w) > 1e-9 * (1.0 + abs(w))
        ]
        yield Diagnostic(
            "masses",
            broken[0],
            f"initial speeds violate {', '.join(broken)}; projected momentum-preservingly onto "
            f"the constraints: {', '.join(changed)} rad/s",
            "warning",
        )


@dataclass(frozen=True)
class Checked:
    """A valid scheme's warnings, and what the checks built that the run reuses."""

    warnings: list[Diagnostic]
    srm: SRM
    initial: InitialState


def _check(s: Scheme) -> tuple[list[Diagnostic], SRM | None, InitialState | None]:
    diags = list(_links(s)) + list(_parameters(s))
    srm_: SRM | None = None
    init: InitialState | None = None
    if not any(d.severity == "error" for d in diags):
        srm_ = build_srm(s)
        diags += list(_rigid_structure(s, srm_))
        if not any(d.severity == "error" for d in diags):
            init = initial_state(s, srm_)
            diags += list(_initial_speeds(s, srm_, init))
    diags.sort(key=lambda d: d.severity != "error")
    return diags, srm_, init


def validate(scheme: Any) -> list[Diagnostic]:
    """Every diagnostic of a scheme: errors first, then warnings. Raises only for a wrong shape."""
    return _check(load_scheme(scheme))[0]


def check(scheme: Scheme) -> Checked:
    """Raise :class:`SchemeInvalid` if the scheme has errors; else its :class:`Checked`."""
    diags, srm_, init = _check(scheme)
    errors = [d for d in diags if d.severity == "error"]
    if errors:
        raise SchemeInvalid(errors)
    assert srm_ is not None and init is not None
    return Checked(diags, srm_, init)


def value_errors(scheme: Scheme, only: set[str] | None = None) -> list[Diagnostic]:
    """The errors of the rules on parameter values alone (bounds, table order, the output
    grid), for a variant of a scheme whose structure was validated (a study's batch);
    ``only``: the ids of the devices and loads whose values changed."""
    return [d for d in _parameters(scheme, only) if d.severity == "error"]


def require_valid(scheme: Scheme) -> list[Diagnostic]:
    """Raise :class:`SchemeInvalid` if the scheme has errors; return its warnings."""
    return check(scheme).warnings


def srm(scheme: Any) -> SRM:
    """The SRM of a scheme (path, dict, model or example name); raises if it is invalid."""
    s = load_scheme(scheme)
    require_valid(s)
    return build_srm(s)
