"""The compiled model (model.py): structures shared between models of the same SRM and
inertias, and only those."""

from __future__ import annotations

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn import model


def _geared(ratio: float, j2: float) -> dict:  # type: ignore[type-arg]
    # M = 10 on J1 = 1, gear omega1 = u omega2 to J2: (J1 + J2 / u^2) omega1' = M
    return scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": 0.0}, {"id": "J2", "inertia": j2}],
        [{"id": "G", "kind": "gear", "links": ["J1", "J2"], "ratio": ratio}],
        [torque("M", "J1", 10.0)],
        t_end=1.0,
    )


@pytest.mark.parametrize("order", [(2.0, 4.0), (3.0, 4.0), (2.0, 9.0), (2.0, 4.0)])
def test_a_shared_structure_never_serves_another_ratio_or_inertia(
    order: tuple[float, float],
) -> None:
    # runs one after the other in this process: each must see its own factor of (16)
    for u, j2 in [(2.0, 4.0), (3.0, 4.0), (2.0, 9.0), order]:
        r = vsdyn.simulate(_geared(u, j2))
        assert r.final("omega.J1") == pytest.approx(10.0 / (1.0 + j2 / u**2), rel=1e-12)
        assert r.final("omega.J2") == pytest.approx(10.0 / (1.0 + j2 / u**2) / u, rel=1e-12)


def test_structures_are_counted_per_run_and_factorised_once() -> None:
    # a clutch that slips, then locks: two structural states, in every run
    s = scheme(
        [{"id": "J1", "inertia": 0.5, "omega0": 100.0}, {"id": "J2", "inertia": 2.0}],
        [{"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 150.0}],
        t_end=1.0,
    )
    model._STRUCTURES.clear()
    first = vsdyn.simulate(s)
    second = vsdyn.simulate(s)
    assert first.summary["structures"] == second.summary["structures"] == 2
    assert len(model._STRUCTURES) == 1  # one SRM and inertias: one shared entry
    factors, _ = next(iter(model._STRUCTURES.values()))
    assert len(factors) == 2
    assert first.series["omega.J1"].tolist() == second.series["omega.J1"].tolist()


@pytest.mark.parametrize(("n", "dense"), [(20, True), (60, False)])
def test_internal_moments_of_a_rigid_chain_by_either_solve_of_17(n: int, dense: bool) -> None:
    # masses J_i = i joined by shafts S_i (i -> i+1), 100 N·m on the first, -40 on the last:
    # one common acceleration a = 60 / sum J, and shaft k carries 100 - a sum_{i<=k} J_i.
    # A small set solves (17) as one dense product, a large one by its band factor.
    ids = [f"J{i}" for i in range(1, n + 1)]
    s = scheme(
        [{"id": j, "inertia": float(i + 1)} for i, j in enumerate(ids)],
        [
            {"id": f"S{i}", "kind": "shaft", "links": [a, b]}
            for i, (a, b) in enumerate(zip(ids, ids[1:], strict=False), 1)
        ],
        [torque("M1", ids[0], 100.0), torque("MN", ids[-1], -40.0)],
        output_interval=0.5,
    )
    m = model.compile_model(vsdyn.load_scheme(s))
    st = m.structure((), ())
    assert bool(st.si[model.S_DNS]) is dense
    r = vsdyn.simulate(m)
    a = 60.0 / (n * (n + 1) / 2)
    np.testing.assert_allclose(r[f"omega.{ids[n // 2]}"], a * r.time, rtol=1e-12, atol=1e-14)
    for k in range(1, n):
        expected = 100.0 - a * k * (k + 1) / 2
        np.testing.assert_allclose(r[f"torque.S{k}"], expected, rtol=1e-11, atol=1e-11 * 100)
