"""Parameter references ``"<id>.<field>[.<key-or-index>...]"``: resolved against a scheme
once, then used to set a variant's values into the scheme's JSON."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

from vsdyn.params import bounds
from vsdyn.scheme import Scheme
from vsdyn.validate import _RULE  # the rules of declared bounds, as validation words them

# fields that are not physical parameters
NOT_PARAMETERS = {"id", "kind", "links", "mass", "label", "x", "y", "format", "name"}
# fields whose change alters the SRM: a variant then gets the full validation
STRUCTURAL = {"ratio"}


class RefError(ValueError):
    """A reference that names no numeric leaf of the scheme."""


@dataclass(frozen=True)
class Ref:
    text: str
    owner: str | None  # the mass, device or load id (None for simulation)
    path: tuple[str | int, ...]  # into the scheme's JSON: ("devices", 3, "capacity")
    bounds: dict[str, float]  # declared on the field (vsdyn.params.param)
    structural: bool


def _index(scheme: Scheme) -> dict[str, tuple[str, int]]:
    out: dict[str, tuple[str, int]] = {}
    for group in ("loads", "devices", "masses"):  # masses win a (invalid) duplicate id
        for i, item in enumerate(getattr(scheme, group)):
            out[item.id] = (group, i)
    return out


def resolve(scheme: Scheme, text: str) -> Ref:
    """The leaf that ``text`` names, or :class:`RefError` saying why not."""
    parts = text.split(".")
    if len(parts) < 2 or not all(parts):
        raise RefError(f"'{text}': expected '<id>.<field>[.<key-or-index>...]'")
    head, keys = parts[0], parts[1:]
    obj: Any
    if head == "simulation":
        path: list[str | int] = ["simulation"]
        obj = scheme.simulation
    else:
        where = _index(scheme).get(head)
        if where is None:
            raise RefError(f"'{text}': no mass, device or load '{head}'")
        path = [where[0], where[1]]
        obj = getattr(scheme, where[0])[where[1]]
    field_bounds: dict[str, float] = {}
    for depth, key in enumerate(keys):
        last = depth == len(keys) - 1
        if isinstance(obj, BaseModel):
            fields = type(obj).model_fields
            if key not in fields:
                known = ", ".join(f for f in fields if f not in NOT_PARAMETERS)
                raise RefError(f"'{text}': {_what(obj)} has no field '{key}' (fields: {known})")
            if key in NOT_PARAMETERS:
                raise RefError(f"'{text}': '{key}' is not a numeric parameter")
            field_bounds = bounds(fields[key])
            path.append(key)
            obj = getattr(obj, key)
            if obj is None and last:  # a field left unset (omega0, friction_area): settable
                break
        elif isinstance(obj, list | tuple):
            try:
                i = int(key)
            except ValueError:
                raise RefError(f"'{text}': '{key}' must be an index into a list") from None
            if not 0 <= i < len(obj):
                raise RefError(f"'{text}': index {i} is out of range (length {len(obj)})")
            path.append(i)
            obj = obj[i]
        else:
            raise RefError(f"'{text}': '{'.'.join(parts[: depth + 1])}' is a number, not a path")
    if obj is not None and (isinstance(obj, bool) or not isinstance(obj, int | float)):
        kind = "an object" if isinstance(obj, BaseModel) else type(obj).__name__
        raise RefError(f"'{text}': is {kind}, not a number; name a number inside it")
    structural = any(isinstance(p, str) and p in STRUCTURAL for p in path)
    return Ref(text, None if head == "simulation" else head, tuple(path), field_bounds, structural)


def _what(obj: BaseModel) -> str:
    ident = getattr(obj, "id", None)
    kind = getattr(obj, "kind", None)
    if ident is not None:
        return f"{kind or 'mass'} {ident}"
    return type(obj).__name__.lower()


def bound_error(ref: Ref, value: float) -> str | None:
    """Why ``value`` breaks the bounds declared on the field, or None."""
    broken = [_RULE[k][0].format(v=v) for k, v in ref.bounds.items() if not _RULE[k][1](value, v)]
    if not broken:
        return None
    return f"'{ref.text}' must be {' and '.join(broken)} (got {value:g})"


def apply(data: dict[str, Any], refs: list[Ref], values: list[float]) -> dict[str, Any]:
    """A copy of the scheme JSON ``data`` with each reference's leaf set to its value."""
    out = dict(data)
    copied = {id(out)}  # containers on the references' paths are copied, the rest shared
    for ref, value in zip(refs, values, strict=True):
        node: Any = out
        for key in ref.path[:-1]:
            child = node[key]
            if id(child) not in copied:
                child = copy.copy(child)
                copied.add(id(child))
                node[key] = child
            node = child
        node[ref.path[-1]] = float(value)
    return out
