"""VSDyn: variable-structure dynamics of machine units by the method of internal moments.

The public surface is small::

    scheme = vsdyn.load_scheme("case3")          # a path, a dict, JSON text or an example name
    diagnostics = vsdyn.validate(scheme)         # list[Diagnostic], nothing raised
    table = vsdyn.srm(scheme)                    # the structure-distribution matrix and a_ik
    result = vsdyn.simulate(scheme, rtol=1e-8)   # Result: time, series, events, summary
    table = vsdyn.sweep("study.json")            # a design study (docs/study-api.md)
"""

from vsdyn.kinematics import GearTable, gear_table
from vsdyn.result import Event, Result, StepInfo, Summary
from vsdyn.scheme import Scheme, SchemeError, json_schema, load_scheme
from vsdyn.simulate import Cancel, SchemeInvalid, SimulationError, series_names, simulate
from vsdyn.structure import SRM
from vsdyn.studies import Study, StudyError, StudyTable, sweep
from vsdyn.validate import Diagnostic, srm, validate

__all__ = [
    "SRM",
    "Cancel",
    "Summary",
    "Diagnostic",
    "Event",
    "GearTable",
    "Result",
    "Scheme",
    "SchemeError",
    "SchemeInvalid",
    "SimulationError",
    "StepInfo",
    "Study",
    "StudyError",
    "StudyTable",
    "gear_table",
    "json_schema",
    "load_scheme",
    "series_names",
    "simulate",
    "srm",
    "sweep",
    "validate",
]
__version__ = "0.1.0"
