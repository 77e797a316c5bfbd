"""The typed scheme model: load, save, JSON Schema, optional fields."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import vsdyn
from vsdyn.examples import example_data, example_names


@pytest.mark.parametrize("name", example_names())
def test_examples_round_trip_through_the_model(name: str, tmp_path: Path) -> None:
    s = vsdyn.load_scheme(name)
    s.save(tmp_path / "s.json")
    again = vsdyn.load_scheme(tmp_path / "s.json")
    assert again == s
    assert json.loads((tmp_path / "s.json").read_text())["format"] == "vsdyn.scheme/1"
    assert again.to_dict()["masses"] == example_data(name)["masses"]


def test_json_text_and_dict_are_accepted() -> None:
    d = example_data("case1")
    assert vsdyn.load_scheme(json.dumps(d)) == vsdyn.load_scheme(d)


def test_json_schema_lists_every_device_kind_and_unit() -> None:
    schema = vsdyn.json_schema()
    text = json.dumps(schema, ensure_ascii=False)
    for kind in (
        "shaft",
        "gear",
        "differential",
        "clutch",
        "brake",
        "one_way_clutch",
        "spring_damper",
        "damper",
        "torque_converter",
        "speed_curve",
    ):
        assert f'"{kind}"' in text
    assert "kg·m²" in text and "N·m" in text


def test_wrong_format_tag_is_refused() -> None:
    d = example_data("case1") | {"format": "vsdyn.scheme/2"}
    with pytest.raises(vsdyn.SchemeError, match="^format: expected 'vsdyn.scheme/1'"):
        vsdyn.load_scheme(d)
