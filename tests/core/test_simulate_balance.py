"""Conservation: energy balance of every example, power balance of rigid devices, convergence."""

from __future__ import annotations

import numpy as np
import pytest

import vsdyn
from vsdyn.examples import example_names, load_example
from vsdyn.structure import build_srm


@pytest.mark.parametrize("name", example_names())
def test_energy_balance_of_every_example(name: str) -> None:
    # work of external moments = change of kinetic + elastic energy + friction, damping,
    # converter and locking losses (all accumulated as states of the same run)
    r = vsdyn.simulate(name, rtol=1e-10, atol=1e-10)
    e = r.summary["energy"]
    assert abs(e["relative_residual"]) < 1e-7, e
    assert e["friction_loss"] >= 0 and e["damping_loss"] >= 0 and e["locking_loss"] >= -1e-9


@pytest.mark.parametrize("name", example_names())
def test_power_balance_of_every_rigid_device(name: str) -> None:
    # sum_j A_jk w_j M_k = 0 for rigid and locked devices: no power is made or lost in them
    scheme = load_example(name)
    r = vsdyn.simulate(scheme, rtol=1e-10, atol=1e-10)
    srm = build_srm(scheme)
    omega = np.array([r[f"omega.{m}"] for m in srm.masses])
    for k, dev in enumerate(srm.devices):
        if srm.groups[k] == "elastic":
            continue
        power = (srm.A[:, k] @ omega) * r[f"torque.{dev}"]
        if srm.groups[k] == "friction":
            power = power[r[f"lambda.{dev}"] == 0]
        scale = np.max(np.abs(r[f"torque.{dev}"])) * np.max(np.abs(omega)) + 1e-30
        assert np.all(np.abs(power) <= 1e-7 * scale), dev


def test_event_times_and_final_speeds_converge_with_rtol() -> None:
    runs = [vsdyn.simulate("case3", rtol=tol, atol=tol) for tol in (1e-5, 1e-7, 1e-9, 1e-11)]
    times = np.array([[e.time for e in r.events] for r in runs])
    finals = np.array([r["omega.J4"][-1] for r in runs])
    d_t = np.abs(np.diff(times, axis=0)).max(axis=1)
    d_w = np.abs(np.diff(finals))
    assert d_t[-1] < 1e-7 and d_w[-1] < 1e-7
    # each tightening of the tolerance by 100 shrinks the differences
    assert d_t[2] < d_t[0] and d_w[2] < d_w[0]


def test_case3_switches_brake_then_clutch() -> None:
    r = vsdyn.simulate("case3")
    assert [(e.device, e.event) for e in r.events] == [("F2", "unlock"), ("F1", "lock")]
    t_unlock, t_lock = (e.time for e in r.events)
    assert 1.0 < t_unlock < t_lock < 1.15
    before = r.time < 0.9
    # first gear: F2 holds the ring, w1 = (1 - u) w3 = 3 w3
    np.testing.assert_allclose(r["omega.J1"][before], 3 * r["omega.J3"][before], rtol=1e-9)
    after = r.time > t_lock + 0.01
    np.testing.assert_allclose(r["omega.J1"][after], r["omega.J3"][after], rtol=1e-9)
