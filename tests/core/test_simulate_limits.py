"""A run that cannot finish in MAX_STEPS stops early, and says which mode is too fast."""

from __future__ import annotations

import importlib
import math
import re

import pytest

import vsdyn
from tests.core.conftest import scheme, torque

SIM = importlib.import_module("vsdyn.simulate")


def _oscillator(j1: float, j2: float, c: float, t_end: float, **sim: float) -> dict:  # type: ignore[type-arg]
    return scheme(
        [{"id": "J1", "inertia": j1, "omega0": 10.0}, {"id": "J2", "inertia": j2, "omega0": 0.0}],
        [{"id": "E", "kind": "spring_damper", "links": ["J1", "J2"], "stiffness": c}],
        t_end=t_end,
        **sim,
    )


def _number(pattern: str, text: str) -> float:
    found = re.search(pattern, text)
    assert found, text
    return float(found.group(1))


def test_a_tiny_inertia_on_a_shaft_stops_at_the_first_check_and_names_its_mode(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # J1 = 1e-12 kg m^2 on c = 1000 N m/rad: w_n = sqrt(c (J1 + J2) / (J1 J2)) = 3.16e7 rad/s,
    # fully excited (J1 starts at 10 rad/s). A step must follow it: about 7e7 steps to 1 s,
    # more than twice MAX_STEPS. Before, the run went on for a minute to MAX_STEPS
    monkeypatch.setattr(SIM, "STEP_CHECK", 20_000)
    j1, j2, c = 1e-12, 2.0, 1000.0
    with pytest.raises(vsdyn.SimulationError) as exc:
        vsdyn.simulate(_oscillator(j1, j2, c, 1.0))
    msg = str(exc.value)
    assert _number(r"after (\d+) steps", msg) < 2 * 20_000
    assert _number(r"needs about ([0-9.e+]+) steps", msg) > 2 * SIM.MAX_STEPS
    wn = math.sqrt(c * (j1 + j2) / (j1 * j2))
    assert _number(r"natural frequency of ([0-9.e+]+) rad/s", msg) == pytest.approx(wn, rel=1e-2)
    assert "mass J1 (inertia 1e-12" in msg and "elastic device E" in msg


def test_the_projection_of_the_steps_needed_is_the_count_a_full_run_takes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # 100 periods of an oscillator at rtol 1e-12: the steps come at an even rate, so the
    # projection from the first 500 is the count the whole run takes. With a limit of 40 %
    # of it the run stops at the first check; with 75 % it is not stopped early (it would
    # need less than twice the limit) but at the limit; with the count itself it finishes
    wn = math.sqrt(2500.0 * 2.0)
    s = _oscillator(1.0, 1.0, 2500.0, 100 * 2 * math.pi / wn, rtol=1e-12, atol=1e-12)
    steps = vsdyn.simulate(s).summary["steps"]
    assert steps > 2000
    monkeypatch.setattr(SIM, "STEP_CHECK", 500)
    monkeypatch.setattr(SIM, "MAX_STEPS", int(0.4 * steps))
    with pytest.raises(vsdyn.SimulationError) as exc:
        vsdyn.simulate(s)
    msg = str(exc.value)
    assert _number(r"after (\d+) steps", msg) < 1000
    assert _number(r"needs about ([0-9.e+]+) steps", msg) == pytest.approx(steps, rel=0.1)
    assert "natural frequency of 70.7 rad/s" in msg  # sqrt(c (J1 + J2) / (J1 J2))
    monkeypatch.setattr(SIM, "MAX_STEPS", int(0.75 * steps))
    with pytest.raises(vsdyn.SimulationError, match=rf"more than {int(0.75 * steps)} steps"):
        vsdyn.simulate(s)
    monkeypatch.setattr(SIM, "MAX_STEPS", steps + 1)
    assert vsdyn.simulate(s).status == "finished"


def test_a_step_size_underflow_from_a_mode_too_fast_for_any_step_names_it() -> None:
    # J1 = 1e-300: w_n = sqrt(1000 (1e-300 + 2) / 2e-300) = 3.16e151 rad/s, no step is short
    # enough
    with pytest.raises(vsdyn.SimulationError) as exc:
        vsdyn.simulate(_oscillator(1e-300, 2.0, 1000.0, 1.0))
    msg = str(exc.value)
    assert msg.startswith("step size underflow at t = 0 s")
    assert _number(r"natural frequency of ([0-9.e+]+) rad/s", msg) == pytest.approx(
        math.sqrt(1e303), rel=1e-2
    )
    assert "mass J1 (inertia 1e-300" in msg


def test_a_sine_too_fast_for_the_run_is_named_not_the_modes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a moment of 1 N m at 1e6 Hz: each step is at most 1/8 of its period, 8e6 steps to 1 s
    # (under the 2e7 that validation allows), here past twice a limit of 1e6; the scheme's
    # own mode (70.7 rad/s) is slow
    monkeypatch.setattr(SIM, "STEP_CHECK", 20_000)
    monkeypatch.setattr(SIM, "MAX_STEPS", 1_000_000)
    s = _oscillator(1.0, 1.0, 2500.0, 1.0)
    s["loads"] = [torque("M", "J1", {"sine": {"amplitude": 1.0, "frequency": 1e6}})]
    with pytest.raises(vsdyn.SimulationError) as exc:
        vsdyn.simulate(s)
    msg = str(exc.value)
    assert _number(r"needs about ([0-9.e+]+) steps", msg) == pytest.approx(8e6, rel=0.05)
    assert "a sine of 1e+06 Hz bounds every step" in msg and "mode" not in msg


def test_a_large_scheme_names_its_fastest_mode_too(monkeypatch: pytest.MonkeyPatch) -> None:
    # a chain of 450 masses (899 states: ARPACK, not a dense Jacobian) on shafts of 1000
    # N m/rad, one of 1e-12 kg m^2 in the middle at 10 rad/s: its mode between its two shafts
    # is sqrt(2 c / J) = 4.47e7 rad/s (the other masses, of 1 kg m^2, barely move)
    monkeypatch.setattr(SIM, "STEP_CHECK", 2000)
    n, k = 450, 200
    s = scheme(
        [
            {"id": f"J{i}", "inertia": 1e-12 if i == k else 1.0, "omega0": 10.0 if i == k else 0.0}
            for i in range(n)
        ],
        [
            {
                "id": f"E{i}",
                "kind": "spring_damper",
                "links": [f"J{i}", f"J{i + 1}"],
                "stiffness": 1e3,
            }
            for i in range(n - 1)
        ],
    )
    with pytest.raises(vsdyn.SimulationError) as exc:
        vsdyn.simulate(s)
    msg = str(exc.value)
    wn = math.sqrt(2 * 1e3 / 1e-12)
    assert _number(r"natural frequency of ([0-9.e+]+) rad/s", msg) == pytest.approx(wn, rel=1e-2)
    assert f"mass J{k} (inertia 1e-12" in msg
    assert re.search(rf"elastic device E({k - 1}|{k}) ", msg), msg
