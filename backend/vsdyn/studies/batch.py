"""The fast batch path: a study's scheme is validated and compiled once; a variant only sets
its parameter values, checks them, re-packs the compiled model (sharing the factorised
structures while the SRM and inertias stay the same) and runs.

:func:`plan` checks a whole study before any run (references, value bounds, figures, the
scheme); :class:`Batch` runs variants of it. Both need only plain JSON, so that a worker
process or a Dask worker can build its own :class:`Batch` from the payload.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from pydantic import TypeAdapter

from vsdyn.model import Model, compile_model
from vsdyn.result import Result, StepInfo
from vsdyn.scheme import Scheme, SchemeError, load_scheme
from vsdyn.simulate import SchemeInvalid, SimulationError, series_names, simulate
from vsdyn.studies import design, figures, refs
from vsdyn.studies.study import Figure, Study, StudyError, figure_name
from vsdyn.validate import require_valid, validate, value_errors

_FIGURES: TypeAdapter[list[figures.AnyFigure]] = TypeAdapter(list[Figure])


@dataclass
class Plan:
    """A checked study: its references, columns and the payload for the workers."""

    study: Study
    refs: list[refs.Ref]
    columns: list[str]
    total: int
    payload: dict[str, Any]

    def variants(self) -> list[list[float]]:
        return design.variants(self.study)


def plan(study: Study, max_runs: int | None = None, validated: bool = False) -> Plan:
    """Check a study before any run; raise :class:`StudyError` (or :class:`SchemeInvalid`
    for the scheme itself) naming the place. ``validated``: the scheme was validated."""
    scheme = study.scheme
    if not validated:
        require_valid(scheme)
    resolved: list[refs.Ref] = []
    seen: set[str] = set()
    for i, p in enumerate(study.parameters):
        if p.ref in seen:
            raise StudyError(f"parameters[{i}].ref: '{p.ref}' appears twice")
        seen.add(p.ref)
        try:
            resolved.append(refs.resolve(scheme, p.ref))
        except refs.RefError as exc:
            raise StudyError(f"parameters[{i}].ref: {exc}") from None
    total = design.count(study)
    if max_runs is not None and total > max_runs:
        raise StudyError(
            f"design: {total} variants exceed the limit of {max_runs} (VSDYN_MAX_STUDY_RUNS)"
        )
    for i, (p, ref) in enumerate(zip(study.parameters, resolved, strict=True)):
        box = [p.low, p.high] if p.low is not None else []
        rng = [p.range.start, p.range.stop] if p.range is not None else []
        for v in (p.values or []) + rng + box:
            msg = refs.bound_error(ref, float(v)) if v is not None else None
            if msg:
                raise StudyError(f"parameters[{i}]: {msg}")
    names = series_names(scheme, validated=True)
    set_fields = {".".join(p.ref.split(".")[:2]) for p in study.parameters}
    columns = [p.ref for p in study.parameters]
    for i, fig in enumerate(study.figures):
        figures.check(i, fig, scheme, names, set_fields)
        name = figure_name(fig)
        if name in columns:
            raise StudyError(f"figures[{i}].name: the column '{name}' is already used")
        columns.append(name)
    payload = {
        "scheme": scheme.to_dict(),
        "refs": [p.ref for p in study.parameters],
        "figures": [f.model_dump(mode="json", exclude_none=True) for f in study.figures],
    }
    return Plan(study, resolved, columns, total, payload)


class Batch:
    """Runs variants of one study in this process; built from a :class:`Plan`'s payload."""

    def __init__(self, payload: dict[str, Any], max_wall_time: float | None = None) -> None:
        base = load_scheme(payload["scheme"])
        self.warnings = [d.message for d in require_valid(base)]
        self.data = base.to_dict()
        self.refs = [refs.resolve(base, r) for r in payload["refs"]]
        self.structural = any(r.structural for r in self.refs)
        self.owners = {r.owner for r in self.refs if r.owner is not None}
        self.figures = _FIGURES.validate_python(payload["figures"])
        self.base = compile_model(base)
        self.max_wall_time = max_wall_time

    def scheme(self, values: list[float]) -> Scheme:
        """The variant's scheme, with every value rule checked (the structure too when a
        parameter changes the SRM); raises :class:`SchemeInvalid` naming the field."""
        s = load_scheme(refs.apply(self.data, self.refs, values))
        for ref, v in zip(self.refs, values, strict=True):
            msg = refs.bound_error(ref, float(v))
            if msg:
                raise SchemeError(msg)
        errors = (
            [d for d in validate(s) if d.severity == "error"]
            if self.structural
            else value_errors(s, self.owners)
        )
        if errors:
            raise SchemeInvalid(errors)
        return s

    def result(self, values: list[float], stop: Any = None) -> Result:
        """The full result of a variant (equal to ``vsdyn.simulate`` of its scheme);
        ``stop.is_set()`` (a threading.Event, a vsdyn.Cancel) stops it."""
        model: Model = compile_model(self.scheme(values), reuse=self.base)
        limit = self.max_wall_time
        # the clock starts at the first report of the stepper: a worker's first run also
        # compiles (numba, ~100 s with a cold cache), and that is not the run's time
        deadline: list[float] = []

        def callback(info: StepInfo) -> bool:
            if stop is not None and stop.is_set():
                return False
            if limit is None:
                return True
            now = time.monotonic()
            if not deadline:
                deadline.append(now + limit)
            return now < deadline[0]

        # nothing to poll: no callback, so the recorder copies no rows for it
        r = simulate(model, step_callback=None if stop is None and limit is None else callback)
        if r.status == "stopped":
            why = (
                "cancelled"
                if stop is not None and stop.is_set()
                else f"the wall-time limit of {self.max_wall_time:g} s per run was reached"
            )
            raise SimulationError(f"stopped at t = {r.summary['t_reached']:.6g} s: {why}")
        return r

    def run(self, values: list[float], stop: Any = None) -> list[float | None]:
        """The figures of a variant."""
        r = self.result(values, stop)
        return [figures.value(f, r) for f in self.figures]


def run_point(
    batch: Batch, values: list[float], stop: Any = None
) -> tuple[list[float | None] | None, str | None]:
    """(figures, None) or (None, the error) for one variant: a failed variant never stops
    the study."""
    try:
        return batch.run(values, stop), None
    except (SchemeError, SimulationError, StudyError) as exc:
        return None, str(exc)
    except (ArithmeticError, ValueError) as exc:
        return None, f"{type(exc).__name__}: {exc}"
