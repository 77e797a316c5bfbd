"""POST /api/validate, /api/srm, /api/gears: checks and structure, no time integration."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Body, Depends, HTTPException

import vsdyn
from vsdyn.api.deps import example_scheme, get_runner, get_settings, scheme_examples
from vsdyn.api.errors import SCHEME_ERRORS
from vsdyn.api.models import (
    DiagnosticModel,
    ErrorBody,
    GearsRequest,
    GearTableModel,
    SRMModel,
    ValidationReport,
)
from vsdyn.api.runner import Runner, check_limits
from vsdyn.api.settings import Settings
from vsdyn.api.strict import StrictRoute
from vsdyn.scheme import Scheme

router = APIRouter(tags=["analysis"], route_class=StrictRoute)
SettingsDep = Annotated[Settings, Depends(get_settings)]
RunnerDep = Annotated[Runner, Depends(get_runner)]

SchemeBody = Annotated[Scheme, Body(openapi_examples=scheme_examples())]
ERRORS: dict[int | str, dict[str, Any]] = {
    k: {**v, "model": ErrorBody} for k, v in SCHEME_ERRORS.items()
}


@router.post(
    "/api/validate",
    response_model=ValidationReport,
    summary="Check a scheme; an invalid scheme is a valid request (200 with diagnostics)",
    responses=ERRORS,
)
async def validate(scheme: SchemeBody, settings: SettingsDep, runner: RunnerDep) -> Any:
    check_limits(scheme, settings)
    diags = await runner.check("validation", "validate", scheme)
    return ValidationReport(
        valid=not any(d["severity"] == "error" for d in diags),
        diagnostics=[DiagnosticModel(**d) for d in diags],
    )


@router.post(
    "/api/srm",
    response_model=SRMModel,
    summary="The structure-distribution matrix A and a_ik, labelled, in the solver's order",
    responses=ERRORS,
)
async def srm(scheme: SchemeBody, settings: SettingsDep, runner: RunnerDep) -> Any:
    check_limits(scheme, settings)
    # raises SchemeInvalid (-> 422 with the diagnostics) for an invalid scheme
    return await runner.check("the SRM", "srm", scheme)


def _gears_example() -> tuple[str, dict[str, Any]]:
    from vsdyn import examples

    if "mzkt7922" in examples.example_names():
        scheme = examples.load_example("mzkt7922").to_dict()
        return "mzkt7922", {"scheme": scheme, "input": "J4", "output": "J9"}
    name, scheme = example_scheme()
    masses = [m["id"] for m in scheme.get("masses", [])]
    return name, {"scheme": scheme, "input": masses[0], "output": masses[-1]}


_gear_name, GEARS_EXAMPLE = _gears_example()


@router.post(
    "/api/gears",
    response_model=GearTableModel,
    summary="The gear table between an input and an output mass",
    responses={**ERRORS, 501: {"model": ErrorBody, "description": "Not available yet"}},
)
async def gears(
    body: Annotated[GearsRequest, Body(openapi_examples={_gear_name: {"value": GEARS_EXAMPLE}})],
    settings: SettingsDep,
    runner: RunnerDep,
) -> Any:
    check_limits(body.scheme, settings)
    if getattr(vsdyn, "gear_table", None) is None:
        raise HTTPException(501, "the gear table is not available in this version of vsdyn")
    # SchemeInvalid -> 422 with the diagnostics; a ValueError (e.g. an unknown input or
    # output mass) -> 422 with its message
    return await runner.check("the gear table", "gears", body.scheme, body.input, body.output)
