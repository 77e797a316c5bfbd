"""The typed scheme model: load, save, JSON Schema, optional fields."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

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


# --- sliders: an optional editor field of vsdyn.scheme/1 ----------------------------------


def _with_sliders(*sliders: dict[str, object]) -> dict[str, object]:
    d = example_data("mzkt7922")
    d["sliders"] = list(sliders)
    return d


def test_sliders_round_trip_and_do_not_change_the_run(tmp_path: Path) -> None:
    sliders = [
        {"ref": "F2.capacity", "min": 1000.0, "max": 6000.0},
        {"ref": "F2.engagement.table.2.0", "min": 1.3, "max": 2.0, "step": 0.01},
        {"ref": "ENG.torque.3", "min": 2000.0, "max": 2900.0},
    ]
    s = vsdyn.load_scheme(_with_sliders(*sliders))
    assert s.to_dict()["sliders"] == sliders
    s.save(tmp_path / "s.json")
    assert vsdyn.load_scheme(tmp_path / "s.json") == s
    # a scheme without sliders writes none (old files are unchanged)
    assert "sliders" not in vsdyn.load_scheme("mzkt7922").to_dict()
    assert "sliders" in vsdyn.json_schema()["properties"]


@pytest.mark.parametrize(
    ("slider", "where", "message"),
    [
        ({"ref": "F9.capacity", "min": 1, "max": 2}, "sliders", "no mass, device or load"),
        ({"ref": "F2.x", "min": 1, "max": 2}, "sliders", "layout, not a parameter"),
        ({"ref": "F2.engagement.table.7.0", "min": 1, "max": 2}, "sliders", "does not exist"),
        ({"ref": "F2.links.0", "min": 1, "max": 2}, "sliders", "is not a number"),
        ({"ref": "F2.capacity", "min": 3, "max": 2}, "sliders[0]", "must be less than max"),
        ({"ref": "F2.capacity", "min": 1, "max": 2, "step": 0}, "sliders[0]", "must be > 0"),
        ({"ref": "F2", "min": 1, "max": 2}, "sliders[0].ref", "pattern"),
        ({"ref": "F2.capacity", "min": 1, "max": 2, "size": 3}, "sliders[0].size", "not permitted"),
    ],
)
def test_bad_sliders_name_the_field_and_the_rule(
    slider: dict[str, object], where: str, message: str
) -> None:
    with pytest.raises(vsdyn.SchemeError) as err:
        vsdyn.load_scheme(_with_sliders(slider))
    assert str(err.value).startswith(f"{where}: ")
    assert message in str(err.value)


def test_two_sliders_of_one_parameter_are_refused() -> None:
    one = {"ref": "F2.capacity", "min": 1.0, "max": 2.0}
    with pytest.raises(vsdyn.SchemeError, match=r"sliders\[1\].ref 'F2.capacity': a second"):
        vsdyn.load_scheme(_with_sliders(one, one))


@pytest.mark.parametrize(
    "signal, message",
    [
        ({"sine": {"amplitude": "x"}}, "loads[0].torque.sine.amplitude: Input should be a valid"),
        ({"sine": {"stop": 2.0, "stp": 1}}, "loads[0].torque.sine.stp: Extra inputs are not"),
        ({"table": [[0, "a"]]}, "loads[0].torque.table[0][1]: Input should be a valid number"),
    ],
)
def test_a_bad_signal_names_the_field_of_its_kind(signal: Any, message: str) -> None:
    s = {
        "format": "vsdyn.scheme/1",
        "name": "t",
        "masses": [{"id": "J1", "inertia": 1.0}],
        "loads": [{"id": "T", "kind": "torque", "mass": "J1", "torque": signal}],
        "simulation": {"t_end": 1.0},
    }
    with pytest.raises(vsdyn.SchemeError) as exc:
        vsdyn.load_scheme(s)
    assert str(exc.value).startswith(message) and "more" not in str(exc.value)
