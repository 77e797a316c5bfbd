"""Signals of time (vsdyn.signals): a sine's start and stop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn import signals
from vsdyn.params import SineSignal


def _sine(**spec: float) -> np.ndarray:
    return signals.pack(SineSignal.model_validate({"sine": spec}))


def test_a_sine_runs_from_its_start_to_its_stop_and_is_its_offset_outside() -> None:
    p = _sine(amplitude=2.0, frequency=1.0, phase=0.5, offset=0.25, start=1.0, stop=2.5)
    assert signals.value(p, 0.0) == 0.25
    assert signals.value(p, math.nextafter(1.0, 0.0)) == 0.25
    # the phase is the phase at the start (as Modelica's Sine with its startTime)
    assert signals.value(p, 1.0) == pytest.approx(0.25 + 2.0 * math.sin(0.5), abs=1e-15)
    assert signals.value(p, 1.7) == pytest.approx(0.25 + 2.0 * math.sin(2 * math.pi * 0.7 + 0.5))
    assert signals.value(p, math.nextafter(2.5, 0.0)) == pytest.approx(
        0.25 + 2.0 * math.sin(2 * math.pi * 1.5 + 0.5)
    )
    assert signals.value(p, 2.5) == 0.25 and signals.value(p, 9.0) == 0.25
    # without them: c + A sin(2 pi f t + phase) for every t, as before they existed
    q = _sine(amplitude=2.0, frequency=1.0, phase=0.5, offset=0.25)
    for t in (0.0, 0.3, 7.9):
        assert signals.value(q, t) == 0.25 + 2.0 * math.sin(2 * math.pi * t + 0.5)


def test_a_sines_start_and_stop_are_breakpoints_and_its_zeros_between_them() -> None:
    p = _sine(amplitude=1.0, frequency=1.0, start=0.25, stop=1.6)
    assert signals.breakpoints(p, 3.0) == [0.25, 1.6]
    # as an engagement also its zeros (the capacity's kinks): 0.25 + k / 2 before the stop
    assert signals.breakpoints(p, 3.0, engagement=True) == pytest.approx([0.25, 0.75, 1.25, 1.6])
    assert signals.breakpoints(_sine(amplitude=1.0, frequency=1.0), 3.0) == []


def test_a_mass_driven_by_a_sine_from_its_start_to_its_stop() -> None:
    # J ω' = A sin(2 pi f (t - 0.5)) on [0.5, 1.25): ω = A / (2 pi f J) (1 - cos 2 pi f (t - 0.5)),
    # and from 1.25 s on the value at the stop, A / (2 pi f J) (cos(1.5 pi) = 0)
    A, f, J = 4.0, 1.0, 2.0
    sine = {"sine": {"amplitude": A, "frequency": f, "start": 0.5, "stop": 1.25}}
    s = scheme(
        [{"id": "J1", "inertia": J, "omega0": 0.0}], [], [torque("T", "J1", sine)], t_end=2.0
    )
    r = vsdyn.simulate(s)
    t = r.time
    k = A / (2 * math.pi * f * J)
    inside = np.clip(t, 0.5, 1.25) - 0.5
    exact = k * (1.0 - np.cos(2 * math.pi * f * inside))
    np.testing.assert_allclose(r["omega.J1"], exact, atol=1e-9 * k)
    assert r["omega.J1"][-1] == pytest.approx(k, rel=1e-9)


def test_a_sine_that_stops_before_it_starts_is_refused_naming_the_field() -> None:
    sine = {"sine": {"amplitude": 1.0, "start": 1.0, "stop": 1.0}}
    s = scheme([{"id": "J1", "inertia": 1.0}], [], [torque("T", "J1", sine)])
    (d,) = [d for d in vsdyn.validate(s) if d.severity == "error"]
    assert d.path == "loads[0].torque.sine.stop" and d.device == "T"
    assert "stop must be > start = 1" in d.message


def test_a_sine_bounds_the_step_only_while_it_runs() -> None:
    # a 200 Hz sine bounds the step to 1/8 of its period (0.625 ms) while it runs, 0.1 s
    # here: ~160 steps. After its stop the run of 2 s is free of it (with the bound all the
    # time it would take >= 3200). J ω' = A sin(2 pi f t): ω = A / (2 pi f J) (1 - cos 2 pi f t)
    A, f, J = 3.0, 200.0, 0.5
    sine = {"sine": {"amplitude": A, "frequency": f, "stop": 0.1}}
    s = scheme(
        [{"id": "J1", "inertia": J, "omega0": 0.0}], [], [torque("T", "J1", sine)], t_end=2.0
    )
    r = vsdyn.simulate(s)
    assert 160 <= r.summary["steps"] < 400
    k = A / (2 * math.pi * f * J)
    t = np.minimum(r.time, 0.1)
    np.testing.assert_allclose(
        r["omega.J1"], k * (1.0 - np.cos(2 * math.pi * f * t)), atol=1e-9 * k
    )
