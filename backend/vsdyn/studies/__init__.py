"""Design studies (sweeps): a scheme, parameters with values, a design that combines them and
the figures to extract per run (docs/study-api.md). ``vsdyn.sweep`` runs one.

* :mod:`.study` — the document ``vsdyn.study/1`` (pydantic)
* :mod:`.refs` — parameter references into a scheme
* :mod:`.design` — the variants (grid, zip, seeded Latin hypercube)
* :mod:`.figures` — one number per run
* :mod:`.batch` — the fast batch path: validate and compile once, re-pack per variant
* :mod:`.execute` — in this process, local worker processes or a Dask cluster; the table
"""

from vsdyn.studies.batch import Batch, Plan, plan
from vsdyn.studies.execute import StudyTable, run_plan, sweep
from vsdyn.studies.study import Study, StudyError, figure_name, load_study

__all__ = [
    "Batch",
    "Plan",
    "Study",
    "StudyError",
    "StudyTable",
    "figure_name",
    "load_study",
    "plan",
    "run_plan",
    "sweep",
]
