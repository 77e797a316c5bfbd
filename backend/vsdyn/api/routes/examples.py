"""GET /api/examples, GET /api/examples/{name}: the shipped schemes."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException
from fastapi.responses import JSONResponse

from vsdyn import examples
from vsdyn.api.deps import example_scheme
from vsdyn.api.models import ErrorBody, ExampleInfo
from vsdyn.scheme import Scheme

router = APIRouter(tags=["examples"])

_name, _scheme = example_scheme()


@router.get(
    "/api/examples",
    response_model=list[ExampleInfo],
    summary="The shipped example schemes",
)
def list_examples() -> list[ExampleInfo]:
    out = []
    for name in examples.example_names():
        out.append(
            ExampleInfo(
                name=name,
                title=examples.load_example(name).name,
                description=examples.example_description(name),
            )
        )
    return out


@router.get(
    "/api/examples/{name}",
    response_model=Scheme,
    summary="One shipped scheme (vsdyn.scheme/1 JSON)",
    responses={
        200: {"content": {"application/json": {"example": _scheme}}},
        404: {"model": ErrorBody, "description": "No example of that name"},
    },
)
def get_example(name: str) -> Any:
    if name not in examples.example_names():
        raise HTTPException(
            404,
            f"no example named {name!r} (examples: {', '.join(examples.example_names())})",
        )
    return JSONResponse(examples.load_example(name).to_dict())
