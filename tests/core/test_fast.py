"""The compiled kernel agrees with the plain reference path on every example."""

from __future__ import annotations

import numpy as np
import pytest

import vsdyn
from vsdyn.examples import example_names


@pytest.mark.parametrize("name", example_names())
def test_fast_and_plain_paths_agree(name: str) -> None:
    fast = vsdyn.simulate(name, rtol=1e-9, atol=1e-9, engine="fast")
    plain = vsdyn.simulate(name, rtol=1e-9, atol=1e-9, engine="plain")
    assert [(e.device, e.event) for e in fast.events] == [(e.device, e.event) for e in plain.events]
    for a, b in zip(fast.events, plain.events, strict=True):
        # both within the tolerance of the exact time: slip error ~ rtol |omega| over its rate
        assert a.time == pytest.approx(b.time, abs=1e-6)
    assert fast.series_names == plain.series_names
    for key in fast.series_names:
        scale = max(1.0, float(np.max(np.abs(plain[key]))))
        np.testing.assert_allclose(fast[key], plain[key], atol=1e-5 * scale, err_msg=key)


def test_unknown_engine_is_refused() -> None:
    with pytest.raises(ValueError, match="engine"):
        vsdyn.simulate("case1", engine="turbo")  # type: ignore[arg-type]


def test_large_structure_uses_the_sparse_banded_path_and_agrees() -> None:
    # 200 masses, 100 locked clutches: more than SMALL_K locked devices -> sparse RCM + band
    n = 200
    masses = [{"id": f"J{i}", "inertia": 1.0, "omega0": 0.0} for i in range(n)]
    devices: list[dict[str, object]] = []
    for i in range(n - 1):
        a, b = f"J{i}", f"J{i + 1}"
        if i % 2 == 0:
            devices.append(
                {
                    "id": f"C{i}",
                    "kind": "clutch",
                    "links": [a, b],
                    "capacity": 40.0 if i == 0 else 400.0,
                }
            )
        else:
            devices.append(
                {
                    "id": f"E{i}",
                    "kind": "spring_damper",
                    "links": [a, b],
                    "stiffness": 1.0e4,
                    "damping": 5.0,
                }
            )
    s = {
        "format": "vsdyn.scheme/1",
        "masses": masses,
        "devices": devices,
        "loads": [
            {
                "id": "M",
                "kind": "torque",
                "mass": "J0",
                "torque": {"sine": {"amplitude": 150.0, "frequency": 1.0}},
            }
        ],
        "simulation": {"t_end": 0.5, "output_interval": 0.01, "rtol": 1e-9, "atol": 1e-9},
    }
    fast = vsdyn.simulate(s, engine="fast")
    plain = vsdyn.simulate(s, engine="plain")
    assert [(e.device, e.event) for e in fast.events] == [(e.device, e.event) for e in plain.events]
    assert fast.events, "the first clutch slips under the sine moment"
    for key in ("omega.J0", "omega.J199", "torque.C0", "torque.C100", "torque.E101"):
        scale = max(1.0, float(np.max(np.abs(plain[key]))))
        np.testing.assert_allclose(fast[key], plain[key], atol=1e-5 * scale, err_msg=key)
    assert abs(fast.summary["energy"]["relative_residual"]) < 1e-7
