"""The SRM and a_ik (16), constraint algebra, and locked sets that over-constrain."""

from __future__ import annotations

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn.structure import dependent_columns, immobilised_masses, project_speeds


def test_case3_srm_follows_the_coefficient_table() -> None:
    t = vsdyn.srm("case3")
    assert t.devices == ["F1", "F2", "D", "E"]  # clutches, rigid, elastic (paper's order)
    assert t.groups == ["friction", "friction", "rigid", "elastic"]
    u = -2.0
    expected = np.array(
        [
            [1, 0, 1, 0],  # J1: F1 link a, D link 1
            [-1, 1, -u, 0],  # J2: F1 link b, brake F2, D link 2
            [0, 0, -(1 - u), 1],  # J3: D carrier, E link a
            [0, 0, 0, -1],  # J4: E link b
        ],
        dtype=float,
    )
    np.testing.assert_array_equal(t.A, expected)
    J = np.array([0.4, 0.08, 0.3, 6.0])
    a = np.array(
        [
            [sum(expected[j, i] * expected[j, k] / J[j] for j in range(4)) for k in range(3)]
            for i in range(3)
        ]
    )
    np.testing.assert_allclose(t.a, a, rtol=1e-15)
    d = t.to_dict()
    assert d["a_devices"] == ["F1", "F2", "D"] and len(d["A"]) == 4
    # the sparse A of large schemes is built from the links, not from the dense array
    np.testing.assert_array_equal(t.sparse().toarray(), expected)


def test_srm_table_text_has_labels() -> None:
    text = vsdyn.srm("case1").table()
    assert "mass" in text and "J1" in text and "a_ik" in text


def test_dependent_columns_name_the_redundant_group() -> None:
    G = np.array([[1.0, 1.0, 0.0], [-1.0, -1.0, 1.0], [0.0, 0.0, -1.0]])
    assert dependent_columns(G) == [[0, 1]]
    assert immobilised_masses(np.array([[1.0], [0.0]])) == [0]


def test_projection_preserves_momentum_and_satisfies_constraint() -> None:
    J = np.array([1.0, 3.0, 2.0])
    G = np.array([[1.0], [-1.0], [0.0]])
    w = project_speeds(np.array([10.0, 2.0, 5.0]), J, G)
    assert w[0] == pytest.approx(w[1]) and w[0] == pytest.approx((10 + 6) / 4)
    assert w[2] == 5.0


def test_three_locked_devices_on_two_masses_are_statically_indeterminate() -> None:
    # brakes on A and on B and a clutch A-B, all engaged, at rest, 1 N·m on A: the speeds
    # are unique (0), the split is not; least squares weighted by capacity (10 : 10 : 10):
    # minimise (BA^2 + BB^2 + C^2)/10 with BA + C = 1 (mass A: J dw = T - BA - C) and
    # BB = C (mass B: J dw = -BB + C): C = BB = 1/3, BA = 2/3. Nothing slips, no error.
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 0.0}, {"id": "B", "inertia": 1.0, "omega0": 0.0}],
        [
            {"id": "BA", "kind": "brake", "links": ["A"], "capacity": 10.0},
            {"id": "BB", "kind": "brake", "links": ["B"], "capacity": 10.0},
            {"id": "C", "kind": "clutch", "links": ["A", "B"], "capacity": 10.0},
        ],
        [torque("T", "A", 1.0)],
    )
    r = vsdyn.simulate(s)
    assert r.events == []
    np.testing.assert_allclose(r["omega.A"], 0.0, atol=1e-12)
    np.testing.assert_allclose(r["torque.BA"], 2.0 / 3.0, rtol=1e-12)
    np.testing.assert_allclose(r["torque.C"], 1.0 / 3.0, rtol=1e-12)
    np.testing.assert_allclose(r["torque.BB"], 1.0 / 3.0, rtol=1e-12)
