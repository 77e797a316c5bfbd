"""Property-based run of schemathesis against the app's own OpenAPI document, in process.

Every operation gets a bounded number of generated requests (max_examples per phase); none may
answer 5xx, and the answers must conform to the documented status codes, content types and
response schemas.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.specs.openapi.checks import negative_data_rejection, positive_data_acceptance

import vsdyn
from vsdyn.api import Settings, create_app
from vsdyn.api.checks import shared_pool

_tmp = tempfile.TemporaryDirectory(prefix="vsdyn-schemathesis-")
app = create_app(
    Settings(
        db_path=Path(_tmp.name) / "vsdyn.sqlite3",
        warmup=False,
        max_wall_time=1.0,
        max_t_end=20.0,
        max_output_points=5001,
        study_workers=1,
        max_study_runs=20,
        allowed_hosts="testserver,localhost",
    )
)
schema = schemathesis.openapi.from_asgi("/openapi.json", app)
if not hasattr(vsdyn, "gear_table"):  # answered 501 until the core has it (tested elsewhere)
    schema = schema.exclude(path="/api/gears")


@pytest.fixture(scope="module", autouse=True)
def _started_check_workers() -> None:
    """The check workers started before the first generated request: the first start forks
    the forkserver, which imports vsdyn (seconds on a loaded machine), and a request that
    waited for it passed its 10 s read timeout once in CI (a warm-up, not the API's answer)."""
    shared_pool(max(1, app.state.settings.max_concurrent_checks)).warm()


@schema.parametrize()
@settings(
    max_examples=30,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    derandomize=True,
    database=None,
)
def test_api_conforms_and_never_fails(case: schemathesis.Case) -> None:
    # The scheme model is pydantic's lax mode (it takes `false` as 0.0 and "1" as 1.0), and a
    # schema-valid scheme may still be refused with 422 by a limit: so the two checks about
    # accepting exactly the documented data are left out; 5xx, status codes, content types
    # and response schemas are all checked.
    case.call_and_validate(excluded_checks=[negative_data_rejection, positive_data_acceptance])
