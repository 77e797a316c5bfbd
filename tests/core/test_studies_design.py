"""The variants of a study (vsdyn.studies.design): grid, zip, seeded Latin hypercube."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from tests.core.conftest import scheme, torque
from vsdyn.studies import StudyError, load_study
from vsdyn.studies.design import count, variants

BASE = scheme([{"id": "J1", "inertia": 1.0, "omega0": 0.0}], [], [torque("T", "J1", 1.0)])


def doc(parameters: list[dict[str, Any]], design: Any = "grid") -> Any:
    return load_study(
        {
            "scheme": BASE,
            "parameters": parameters,
            "design": design,
            "figures": [{"kind": "final_speed", "mass": "J1"}],
        }
    )


def test_grid_of_a_list_and_an_inclusive_range() -> None:
    s = doc(
        [
            {"ref": "T.torque", "values": [1.0, 2.0]},
            {"ref": "J1.inertia", "range": {"start": 1, "stop": 2, "num": 3}},
        ]
    )
    assert count(s) == 6
    assert variants(s) == [
        [1.0, 1.0], [1.0, 1.5], [1.0, 2.0], [2.0, 1.0], [2.0, 1.5], [2.0, 2.0]
    ]  # fmt: skip


def test_zip_pairs_the_values_and_needs_equal_lengths() -> None:
    p = [{"ref": "T.torque", "values": [1.0, 2.0]}, {"ref": "J1.inertia", "values": [3.0, 4.0]}]
    assert variants(doc(p, "zip")) == [[1.0, 3.0], [2.0, 4.0]]
    p[1]["values"] = [3.0]
    with pytest.raises(
        StudyError, match=r"design: zip needs parameters of equal lengths \(got 2, 1\)"
    ):
        count(doc(p, "zip"))


def test_random_is_a_seeded_latin_hypercube_in_the_box() -> None:
    p = [{"ref": "T.torque", "low": -1.0, "high": 1.0}, {"ref": "J1.inertia", "low": 2, "high": 5}]
    n = 50
    a = np.array(variants(doc(p, {"random": {"samples": n, "seed": 7}})))
    b = np.array(variants(doc(p, {"random": {"samples": n, "seed": 7}})))
    c = np.array(variants(doc(p, {"random": {"samples": n, "seed": 8}})))
    assert a.shape == (n, 2)
    np.testing.assert_array_equal(a, b)  # reproducible
    assert not np.array_equal(a, c)
    # a Latin hypercube: each of the n equal slices of each side holds exactly one point
    for k, (lo, hi) in enumerate([(-1.0, 1.0), (2.0, 5.0)]):
        assert np.all((a[:, k] >= lo) & (a[:, k] < hi))
        strata = np.floor((a[:, k] - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))


@pytest.mark.parametrize(
    ("parameter", "design", "message"),
    [
        (
            {"ref": "T.torque", "values": [1.0]},
            {"random": {"samples": 3}},
            "needs 'low' and 'high'",
        ),
        ({"ref": "T.torque", "low": 0, "high": 1}, "grid", "need the random design"),
        (
            {"ref": "T.torque", "low": 1, "high": 1},
            {"random": {"samples": 3}},
            "low must be < high",
        ),
        (
            {"ref": "T.torque", "values": [1.0], "range": {"start": 0, "stop": 1, "num": 2}},
            "grid",
            "exactly one of",
        ),
    ],
)
def test_wrong_values_name_the_parameter(parameter: Any, design: Any, message: str) -> None:
    with pytest.raises(StudyError, match=r"parameters\[0\]: .*" + message):
        count(doc([parameter], design))


def test_a_wrong_shape_names_the_field() -> None:
    with pytest.raises(StudyError, match=r"parameters\[0\]\.range\.num"):
        doc([{"ref": "T.torque", "range": {"start": 0, "stop": 1, "num": 0}}])
    with pytest.raises(StudyError, match="format: expected 'vsdyn.study/1'"):
        load_study({"format": "vsdyn.study/2"})
    # a bad signal in the study's scheme: the field of the signal's own kind
    scheme = copy.deepcopy(BASE)
    scheme["loads"][0]["torque"] = {"sine": {"amplitude": "x"}}
    with pytest.raises(StudyError) as exc:
        load_study({"scheme": scheme, "parameters": [], "figures": []})
    assert str(exc.value).startswith(
        "scheme.loads[0].torque.sine.amplitude: Input should be a valid number"
    )
