"""Example schemes shipped with VSDyn, loadable by name (``vsdyn examples``)."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

from vsdyn.scheme import Scheme, load_scheme


def _dir() -> Path:
    return Path(str(resources.files("vsdyn.examples")))


def example_names() -> list[str]:
    return sorted(p.stem for p in _dir().glob("*.json"))


def example_path(name: str) -> Path:
    path = _dir() / f"{name}.json"
    if not path.exists():
        raise KeyError(name)
    return path


def example_data(name: str) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(example_path(name).read_text(encoding="utf-8"))
    return data


def load_example(name: str) -> Scheme:
    return load_scheme(example_data(name))


def example_title(name: str) -> str:
    return str(example_data(name).get("name", name))


def example_description(name: str) -> str:
    return str(example_data(name).get("description", ""))
