"""Rigid kinematics of a gearbox: degrees of freedom and the gear table.

The box is the set of masses joined to the input by constant-structure rigid devices
(shafts, gears, differentials); its shift elements are the clutches and brakes whose links
all lie in the box. Locking a combination of shift elements adds their SRM columns to the
rigid constraints; if exactly one degree of freedom is left, the ratio input/output follows
from the null space of the constraints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any, Literal

import numpy as np

from vsdyn.scheme import Scheme, SchemeError, load_scheme
from vsdyn.structure import SRM, _null_space, build_srm
from vsdyn.validate import require_valid

# most combinations of shift elements a gear table tries
MAX_COMBINATIONS = 20_000
# a speed below this fraction of the largest one in a mode counts as standing still
ZERO_SPEED = 1e-9

Outcome = Literal[
    "gear", "locks input", "locks output", "locks input and output", "free", "redundant"
]


@dataclass
class Gear:
    elements: list[str]
    outcome: Outcome
    ratio: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"elements": self.elements, "outcome": self.outcome, "ratio": self.ratio}


@dataclass
class GearTable:
    input: str
    output: str
    masses: list[str]
    shift_elements: list[str]
    dof: int
    rows: list[Gear] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "input": self.input,
            "output": self.output,
            "masses": self.masses,
            "shift_elements": self.shift_elements,
            "dof": self.dof,
            "rows": [r.to_dict() for r in self.rows],
        }

    def text(self) -> str:
        lines = [
            f"box: masses {', '.join(self.masses)}; shift elements "
            f"{', '.join(self.shift_elements)}; {self.dof} degrees of freedom",
            f"{'elements':<14} {'ratio ' + self.input + '/' + self.output:>14}  outcome",
        ]
        for r in self.rows:
            ratio = f"{r.ratio:.4f}" if r.ratio is not None else ""
            lines.append(f"{'+'.join(r.elements):<14} {ratio:>14}  {r.outcome}")
        return "\n".join(lines)


def _box(srm: SRM, start: int) -> list[int]:
    """Masses reachable from ``start`` through rigid (constant-structure) columns."""
    rigid = [k for k, g in enumerate(srm.groups) if g == "rigid"]
    seen = {start}
    todo = [start]
    while todo:
        j = todo.pop()
        for k in rigid:
            if srm.A[j, k] != 0:
                for i in np.flatnonzero(srm.A[:, k]):
                    if int(i) not in seen:
                        seen.add(int(i))
                        todo.append(int(i))
    return sorted(seen)


def gear_table(scheme: Any, input: str, output: str) -> GearTable:
    """The gear table of the box between masses ``input`` and ``output``."""
    s: Scheme = load_scheme(scheme)
    require_valid(s)
    srm = build_srm(s)
    for role, mass in (("input", input), ("output", output)):
        if mass not in srm.masses:
            raise SchemeError(f"{role} {mass}: no such mass (masses: {', '.join(srm.masses)})")
    if input == output:
        raise SchemeError(
            f"output {output}: the same mass as the input; the box's ratio is input / output"
        )
    jin, jout = srm.masses.index(input), srm.masses.index(output)
    box = _box(srm, jin)
    if jout not in box:
        raise SchemeError(
            f"output {output}: not joined to {input} by shafts, gears or differentials"
        )
    inbox = set(box)
    rigid = [
        k
        for k, g in enumerate(srm.groups)
        if g == "rigid" and inbox >= set(int(i) for i in np.flatnonzero(srm.A[:, k]))
    ]
    shift = [
        k
        for k, g in enumerate(srm.groups)
        if g == "friction"
        and srm.kinds[k] not in ("one_way_clutch", "bearing_friction", "road_load")
        and inbox >= set(int(i) for i in np.flatnonzero(srm.A[:, k]))
    ]
    A = srm.A[box]
    G0 = A[:, rigid]
    dof = len(box) - int(np.linalg.matrix_rank(G0)) if rigid else len(box)
    table = GearTable(
        input, output, [srm.masses[j] for j in box], [srm.devices[k] for k in shift], dof
    )
    bi, bo = box.index(jin), box.index(jout)
    count = math.comb(len(shift), max(dof - 1, 0))
    if count > MAX_COMBINATIONS:
        raise SchemeError(
            f"input {input}: the box has {dof} degrees of freedom and {len(shift)} shift "
            f"elements, {count} combinations to try (more than {MAX_COMBINATIONS})"
        )
    for combo in combinations(shift, max(dof - 1, 0)):
        names = [srm.devices[k] for k in combo]
        G = np.hstack([G0, A[:, list(combo)]])
        if np.linalg.matrix_rank(G) < G.shape[1]:
            table.rows.append(Gear(names, "redundant"))
            continue
        N = _null_space(G.T)  # allowed speeds of the box
        if N.shape[1] > 1:
            table.rows.append(Gear(names, "free"))
            continue
        v = N[:, 0] if N.shape[1] else np.zeros(len(box))
        big = float(np.max(np.abs(v), initial=0.0))
        zin = abs(v[bi]) <= ZERO_SPEED * big or big == 0
        zout = abs(v[bo]) <= ZERO_SPEED * big or big == 0
        if zin and zout:
            table.rows.append(Gear(names, "locks input and output"))
        elif zin:
            table.rows.append(Gear(names, "locks input"))
        elif zout:
            table.rows.append(Gear(names, "locks output"))
        else:
            table.rows.append(Gear(names, "gear", float(v[bi] / v[bo])))
    return table
