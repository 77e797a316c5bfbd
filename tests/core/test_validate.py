"""Every validation rule, through the package API (the CLI is tested in test_cli.py)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn.examples import example_data, example_names


def two_masses(**dev: Any) -> dict[str, Any]:
    d = {"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 100.0} | dev
    return scheme(
        [{"id": "J1", "inertia": 1.0}, {"id": "J2", "inertia": 2.0}],
        [d],
        [torque("T1", "J1", 10.0)],
    )


def errors(s: dict[str, Any]) -> list[vsdyn.Diagnostic]:
    return [d for d in vsdyn.validate(s) if d.severity == "error"]


@pytest.mark.parametrize("name", example_names())
def test_examples_are_valid(name: str) -> None:
    assert errors(example_data(name)) == []


def test_massless_clutch_end_is_irregular_and_names_the_clutch() -> None:
    s = two_masses()
    s["masses"][1]["inertia"] = 0.0
    (d,) = errors(s)
    assert d.path == "masses[1].inertia" and d.device == "J2"
    assert "J > 0" in d.message and "F1" in d.message and "clutch" in d.message


@pytest.mark.parametrize(
    ("change", "path", "words"),
    [
        ({"links": ["J1"]}, "devices[0].links", "needs 2 links"),
        ({"links": ["J1", "J9"]}, "devices[0].links[1]", "unknown mass 'J9'"),
        ({"links": ["J1", "J1"]}, "devices[0].links", "twice"),
        ({"capacity": -1.0}, "devices[0].capacity", ">= 0"),
        ({"static_factor": 0.5}, "devices[0].static_factor", ">= 1"),
        ({"friction_area": 0.0}, "devices[0].friction_area", "> 0"),
        ({"engagement": {"table": [[1, 0], [0, 1]]}}, "devices[0].engagement", "not decrease"),
    ],
)
def test_device_rules(change: dict[str, Any], path: str, words: str) -> None:
    errs = errors(two_masses(**change))
    assert errs, change
    assert errs[0].path == path and errs[0].device == "F1" and words in errs[0].message


@pytest.mark.parametrize(
    "change",
    [
        {"capacity": float("nan")},
        {"engagement": float("inf")},
        {"capacity": "1"},
        {"capacity": True},
    ],
)
def test_non_finite_or_non_numeric_numbers_are_refused_by_the_model(
    change: dict[str, Any],
) -> None:
    # strict, finite numbers: no NaN or Infinity (not JSON), no "1" or true for a number
    with pytest.raises(vsdyn.SchemeError, match=r"devices\[0\]\.(capacity|engagement)"):
        vsdyn.load_scheme(two_masses(**change))


def test_duplicate_and_unknown_ids() -> None:
    s = two_masses()
    s["loads"].append(torque("F1", "J1", 1.0))
    s["loads"].append(torque("T3", "J7", 1.0))
    msgs = {d.path: d.message for d in errors(s)}
    assert "duplicate id 'F1'" in msgs["loads[1].id"]
    assert "unknown mass 'J7'" in msgs["loads[2].mass"]


@pytest.mark.parametrize(
    ("sim", "path"),
    [
        ({"t_end": 0.0}, "simulation.t_end"),
        ({"t_end": 1.0, "rtol": 2.0}, "simulation.rtol"),
        ({"t_end": 1.0, "output_interval": 5.0}, "simulation.output_interval"),
        ({"t_end": 1.0, "atol": -1.0}, "simulation.atol"),
    ],
)
def test_simulation_rules(sim: dict[str, Any], path: str) -> None:
    s = two_masses()
    s["simulation"] = sim
    assert errors(s)[0].path == path


@pytest.mark.parametrize(
    ("kind", "ratio", "words"),
    [
        # omega_a = 1e9 omega_b: B's share of the allowed speed is 1e-9, under the rank
        # test's 1e-8; it was called contradictory ("only to stand still")
        ("gear", 1e9, "got 1e+09"),
        ("gear", -2e-7, "got -2e-07"),
        ("differential", 3e6, "ratio must lie"),
        ("differential", 1.0 + 1e-7, "1 - ratio (the carrier's share)"),
        ("lossy_gear", 2e6, "got 2e+06"),
        ("lossy_differential", 1.0 - 1e-7, "1 - ratio (the carrier's share)"),
        ("spring_damper", 1e-9, "got 1e-09"),
    ],
)
def test_a_ratio_out_of_range_is_refused_at_its_field(kind: str, ratio: float, words: str) -> None:
    planetary = kind.endswith("differential")
    links = ["A", "B", "C"] if planetary else ["A", "B"]
    dev = {"id": "G", "kind": kind, "links": links, "ratio": ratio}
    if kind == "spring_damper":
        dev["stiffness"] = 100.0
    s = scheme([{"id": m, "inertia": 1.0} for m in "ABC"], [dev])
    (d,) = errors(s)
    assert d.path == "devices[0].ratio" and d.device == "G" and words in d.message
    s["devices"][0]["ratio"] = 1.0 - 1e-6 if planetary else 1e6  # the largest allowed
    assert errors(s) == []


def test_a_sine_too_fast_to_finish_is_refused_at_its_frequency() -> None:
    # a step is at most 1/8 of a sine's period while it runs: 3e7 Hz for 1 s takes 2.4e8
    # steps, more than the 2e7 a run may take; for 0.05 s (start 0.9, stop 0.95) 1.2e7 do
    s = scheme(
        [{"id": "J1", "inertia": 1.0}],
        [],
        [torque("T", "J1", {"sine": {"amplitude": 1.0, "frequency": 3e7}})],
    )
    (d,) = errors(s)
    assert d.path == "loads[0].torque.sine.frequency" and "2.4e+08 steps" in d.message
    s["loads"][0]["torque"]["sine"] |= {"start": 0.9, "stop": 0.95}
    assert errors(s) == []
    # a triggered engagement's sine bounds the steps of the whole run (from t = 0)
    s = two_masses(
        engagement={"sine": {"amplitude": 0.5, "offset": 0.5, "frequency": 3e7, "stop": 0.05}},
        trigger={"series": "omega.J1", "above": 5.0},
    )
    (d,) = errors(s)
    assert d.path == "devices[0].engagement.sine.frequency" and "2.4e+08 steps" in d.message


def test_spring_and_ratio_rules() -> None:
    s = scheme(
        [{"id": "A", "inertia": 1.0}, {"id": "B", "inertia": 1.0}, {"id": "C", "inertia": 1.0}],
        [
            {"id": "E", "kind": "spring_damper", "links": ["A", "B"], "stiffness": 0.0},
            {"id": "G", "kind": "gear", "links": ["B", "C"], "ratio": 0.0},
            {"id": "D", "kind": "differential", "links": ["A", "B", "C"], "ratio": 1.0},
        ],
    )
    paths = {(d.path, d.device) for d in errors(s)}
    assert {
        ("devices[0].stiffness", "E"),
        ("devices[1].ratio", "G"),
        ("devices[2].ratio", "D"),
    } <= paths


def test_two_shafts_between_the_same_masses_are_redundant() -> None:
    s = scheme(
        [{"id": "A", "inertia": 1.0}, {"id": "B", "inertia": 1.0}],
        [
            {"id": "S1", "kind": "shaft", "links": ["A", "B"]},
            {"id": "S2", "kind": "shaft", "links": ["B", "A"]},
        ],
    )
    (d,) = errors(s)
    assert "redundant" in d.message and "S1" in d.message and "S2" in d.message


def test_gear_loop_with_inconsistent_ratios_is_contradictory() -> None:
    # w_A = 2 w_B, w_B = 3 w_C, w_A = 5 w_C: only w = 0 satisfies all three
    s = scheme(
        [{"id": "A", "inertia": 1.0}, {"id": "B", "inertia": 1.0}, {"id": "C", "inertia": 1.0}],
        [
            {"id": "G1", "kind": "gear", "links": ["A", "B"], "ratio": 2.0},
            {"id": "G2", "kind": "gear", "links": ["B", "C"], "ratio": 3.0},
            {"id": "G3", "kind": "gear", "links": ["A", "C"], "ratio": 5.0},
        ],
    )
    (d,) = errors(s)
    assert "contradictory" in d.message and all(g in d.message for g in ("G1", "G2", "G3"))
    # a consistent loop (ratio 6) is redundant instead
    s["devices"][2]["ratio"] = 6.0
    (d,) = errors(s)
    assert "redundant" in d.message


def test_initial_speeds_are_projected_with_a_warning() -> None:
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 100.0}, {"id": "B", "inertia": 3.0, "omega0": 0.0}],
        [{"id": "S", "kind": "shaft", "links": ["A", "B"]}],
    )
    (w,) = vsdyn.validate(s)
    assert w.severity == "warning" and w.device == "S"
    assert "A=25" in w.message and "B=25" in w.message  # momentum 100 over J = 4
    r = vsdyn.simulate(s)
    assert r["omega.B"][0] == pytest.approx(25.0)
    assert r.summary["warnings"] == [w.message]


def test_mass_without_omega0_follows_its_rigid_neighbour() -> None:
    s = scheme(
        [{"id": "A", "inertia": 1.0, "omega0": 100.0}, {"id": "B", "inertia": 3.0}],
        [{"id": "S", "kind": "shaft", "links": ["A", "B"]}],
    )
    assert vsdyn.validate(s) == []
    r = vsdyn.simulate(s)
    assert r["omega.B"][0] == pytest.approx(100.0, rel=1e-8)


def test_simulate_refuses_an_invalid_scheme_naming_the_device() -> None:
    s = two_masses(links=["J1", "J1"])
    with pytest.raises(vsdyn.SchemeInvalid, match=r"devices\[0\].links: clutch F1") as exc:
        vsdyn.simulate(s)
    assert exc.value.diagnostics[0].device == "F1"


def test_wrong_shape_names_the_field() -> None:
    s = two_masses()
    s2 = copy.deepcopy(s)
    s2["devices"][0]["capacity"] = "lots"
    with pytest.raises(vsdyn.SchemeError, match=r"^devices\[0\]\.capacity"):
        vsdyn.load_scheme(s2)
    s2 = copy.deepcopy(s)
    s2["devices"][0]["kind"] = "flux"
    with pytest.raises(vsdyn.SchemeError, match=r"^devices\[0\]"):
        vsdyn.load_scheme(s2)
    s2 = copy.deepcopy(s)
    s2["devices"][0]["capcity"] = 3
    with pytest.raises(vsdyn.SchemeError, match=r"devices\[0\]\.capcity"):
        vsdyn.load_scheme(s2)


def test_given_speed_is_kept_when_a_brake_is_engaged_on_a_follower() -> None:
    # J1 = 100 given, J2 follows through the shaft, so the engaged brake on J2 slips from
    # the start: w' = (50 - 10)/(J1 + J2) = 40/2.5 = 16
    s = scheme(
        [{"id": "J1", "inertia": 0.5, "omega0": 100.0}, {"id": "J2", "inertia": 2.0}],
        [
            {"id": "S", "kind": "shaft", "links": ["J1", "J2"]},
            {"id": "B", "kind": "brake", "links": ["J2"], "capacity": 10.0},
        ],
        [torque("T", "J1", 50.0)],
        rtol=1e-10,
        atol=1e-10,
    )
    assert vsdyn.validate(s) == []
    r = vsdyn.simulate(s)
    assert r["omega.J1"][0] == 100.0 and r["omega.J2"][0] == pytest.approx(100.0)
    assert r["omega.J1"][-1] == pytest.approx(100.0 + 16.0, rel=1e-9)
    assert r.events == [] and r["lambda.B"][0] == 1.0


def test_a_mass_without_omega0_behind_a_clutch_is_at_rest_as_the_format_says() -> None:
    # only rigid devices make a mass follow: behind a clutch it takes the default 0
    s = scheme(
        [{"id": "J1", "inertia": 0.5, "omega0": 100.0}, {"id": "J2", "inertia": 2.0}],
        [{"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 150.0}],
    )
    r = vsdyn.simulate(s)
    assert r["omega.J2"][0] == 0.0 and r["lambda.F1"][0] == 1.0


def test_a_clutch_beside_a_shaft_can_never_slip() -> None:
    s = scheme(
        [{"id": "J1", "inertia": 1.0}, {"id": "J2", "inertia": 1.0}],
        [
            {"id": "S", "kind": "shaft", "links": ["J1", "J2"]},
            {"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 5.0},
        ],
    )
    (d,) = errors(s)
    assert d.device == "F1" and "can never slip" in d.message and "S" in d.message


@pytest.mark.parametrize(
    ("sim", "path", "words"),
    [
        ({"t_end": 5e-324}, "simulation.t_end", "too small"),
        ({"t_end": 1.0, "output_interval": 1e-13}, "simulation.output_interval", "output points"),
        # at least t_end / max_step = 2.5e7 steps, more than the 2e7 a run may take
        ({"t_end": 1.0, "max_step": 4e-8}, "simulation.max_step", "2.5e+07 steps"),
    ],
)
def test_output_grids_that_cannot_be_made(sim: dict[str, Any], path: str, words: str) -> None:
    s = two_masses()
    s["simulation"] = sim
    (d,) = errors(s)
    assert d.path == path and words in d.message


def test_non_finite_accelerations_are_a_clear_error() -> None:
    s = scheme([{"id": "J1", "inertia": 1e-310, "omega0": 0.0}], [], [torque("T", "J1", 1.0)])
    with pytest.raises(vsdyn.SimulationError, match="J1"):
        vsdyn.simulate(s)
