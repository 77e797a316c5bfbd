"""The variants of a study: every parameter's values combined by the design (grid, zip, or a
seeded Latin hypercube in a box)."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.stats import qmc

from vsdyn.studies.study import Parameter, RandomDesign, Study, StudyError


def values_of(i: int, p: Parameter, random: bool) -> list[float]:
    """The values of parameter i (a list or a range); for a random design its box is
    checked instead and [] returned."""
    given = [x for x in ("values", "range", "low") if getattr(p, x) is not None]
    if p.high is not None and "low" not in given:
        given.append("low")
    where = f"parameters[{i}]"
    if len(given) != 1:
        raise StudyError(
            f"{where}: give exactly one of 'values', 'range' or 'low'/'high' "
            f"(got {', '.join(given) or 'none'})"
        )
    if random:
        if given[0] != "low" or p.low is None or p.high is None:
            raise StudyError(
                f"{where}: the random design needs 'low' and 'high' on every parameter"
            )
        if not p.low < p.high:
            raise StudyError(f"{where}: low must be < high (got {p.low:g}, {p.high:g})")
        return []
    if given[0] == "low":
        raise StudyError(f"{where}: 'low'/'high' need the random design; give 'values' or 'range'")
    if p.values is not None:
        return [float(v) for v in p.values]
    assert p.range is not None
    r = p.range
    return [float(v) for v in np.linspace(r.start, r.stop, r.num)]


def count(study: Study) -> int:
    """Number of variants, computed without building them."""
    d = study.design
    if isinstance(d, RandomDesign):
        for i, p in enumerate(study.parameters):
            values_of(i, p, True)
        return d.random.samples
    lengths = [len(values_of(i, p, False)) for i, p in enumerate(study.parameters)]
    if d == "zip":
        if len(set(lengths)) != 1:
            got = ", ".join(map(str, lengths))
            raise StudyError(f"design: zip needs parameters of equal lengths (got {got})")
        return lengths[0]
    return int(np.prod(lengths, dtype=object))


def variants(study: Study) -> list[list[float]]:
    """Every variant's values in index order (grid: the first parameter varies slowest)."""
    d = study.design
    if isinstance(d, RandomDesign):
        for i, p in enumerate(study.parameters):
            values_of(i, p, True)
        low = [float(p.low) for p in study.parameters]  # type: ignore[arg-type]
        high = [float(p.high) for p in study.parameters]  # type: ignore[arg-type]
        unit = qmc.LatinHypercube(d=len(low), rng=np.random.default_rng(d.random.seed))
        pts = qmc.scale(unit.random(d.random.samples), low, high)
        return [[float(x) for x in row] for row in pts]
    lists = [values_of(i, p, False) for i, p in enumerate(study.parameters)]
    if d == "zip":
        count(study)
        return [list(v) for v in zip(*lists, strict=True)]
    return [list(v) for v in itertools.product(*lists)]
