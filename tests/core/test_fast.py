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
