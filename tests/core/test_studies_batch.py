"""The fast batch path (vsdyn.studies.batch): every run of a sweep equals a single
``vsdyn.simulate`` of the same variant; references and values are checked."""

from __future__ import annotations

import copy
import threading
import time
from typing import Any

import numpy as np
import pytest

import vsdyn
from tests.core.conftest import scheme, torque
from vsdyn.studies import Batch, figures, load_study, plan

MZKT = vsdyn.load_scheme("mzkt7922").to_dict()
FIGS = [
    {"kind": "shift_duration", "release": "F1", "apply": "F2"},
    {"kind": "peak_torque", "device": "E3"},
    {"kind": "rms_torque", "device": "E3"},
    {"kind": "peak_jerk", "mass": "J11"},
    {"kind": "friction_work", "device": "F2"},
    {"kind": "peak_specific_power", "device": "F2"},
    {"kind": "final_speed", "mass": "J11"},
    {"kind": "energy_residual"},
]


def study(parameters: list[dict[str, Any]], **kw: Any) -> dict[str, Any]:
    return {
        "format": "vsdyn.study/1",
        "name": "t",
        "scheme": kw.pop("scheme", MZKT),
        "parameters": parameters,
        "figures": kw.pop("figures", FIGS),
        **kw,
    }


def by_id(data: dict[str, Any], ident: str) -> dict[str, Any]:
    items = data["masses"] + data["devices"] + data["loads"]
    found: dict[str, Any] = next(x for x in items if x["id"] == ident)
    return found


def test_every_run_equals_a_single_simulate_of_the_variant() -> None:
    # J7.inertia (a member of the planetary box) changes the factorised structures of (17),
    # the others only packed values
    doc = study(
        [
            {"ref": "F2.capacity", "values": [2500.0, 4000.0]},
            {"ref": "F2.engagement.table.2.0", "values": [1.6, 1.8]},
            {"ref": "J7.inertia", "values": [0.25, 0.35]},
        ]
    )
    table = vsdyn.sweep(doc, workers=1)
    assert table.failed == []
    assert len(table.rows) == 8
    p = plan(load_study(doc))
    batch = Batch(p.payload)
    fig_models = load_study(doc).figures
    for i, row in enumerate(table.rows):
        cap, t_knot, inertia = row[:3]
        # the variant written by hand into the scheme's JSON, run on its own
        variant = copy.deepcopy(MZKT)
        by_id(variant, "F2")["capacity"] = cap
        by_id(variant, "F2")["engagement"]["table"][2][0] = t_knot
        by_id(variant, "J7")["inertia"] = inertia
        single = vsdyn.simulate(variant)
        assert row[3:] == [figures.value(f, single) for f in fig_models], i
        fast = batch.result(row[:3])
        assert fast.events == single.events
        for name, series in single.series.items():
            np.testing.assert_array_equal(fast.series[name], series, err_msg=f"{i} {name}")
    # the grid's first parameter varies slowest
    assert [r[:3] for r in table.rows[:2]] == [[2500.0, 1.6, 0.25], [2500.0, 1.6, 0.35]]
    # the figures move the way the physics says: a larger capacity shortens the shift
    dur = table.column("shift_duration.F1.F2")
    assert dur[4] < dur[0]


def test_a_structural_parameter_equals_simulate_too() -> None:
    # a gear ratio changes the SRM: the variant is validated and factorised anew
    s = scheme(
        [{"id": "J1", "inertia": 1.0, "omega0": 0.0}, {"id": "J2", "inertia": 4.0}],
        [{"id": "G", "kind": "gear", "links": ["J1", "J2"], "ratio": 2.0}],
        [torque("T1", "J1", 10.0)],
    )
    table = vsdyn.sweep(
        s,
        parameters=[{"ref": "G.ratio", "values": [2.0, 3.0]}],
        figures=[{"kind": "final_speed", "mass": "J1"}],
    )
    # w1 = u w2; J1 + J2 / u^2 reduced to J1: w1(1) = 10 / (1 + 4 / u^2)
    np.testing.assert_allclose(
        table.column("final_speed.J1"), [10 / (1 + 4 / 4), 10 / (1 + 4 / 9)], rtol=1e-9
    )


@pytest.mark.parametrize(
    ("ref", "message"),
    [
        ("F9.capacity", "no mass, device or load 'F9'"),
        ("F2.grip", "brake|clutch F2 has no field 'grip'"),
        ("F2.engagement.table.7.0", "index 7 is out of range"),
        ("F2.engagement", "not a number"),
        ("F2.links.0", "'links' is not a numeric parameter"),
        ("F2", "expected '<id>.<field>"),
        ("simulation.t_end.x", "is a number, not a path"),
    ],
)
def test_a_bad_reference_is_refused_naming_it(ref: str, message: str) -> None:
    with pytest.raises(vsdyn.StudyError, match=r"parameters\[0\]\.ref: '") as err:
        vsdyn.sweep(study([{"ref": ref, "values": [1.0]}]))
    assert ref in str(err.value)
    assert any(m in str(err.value) for m in message.split("|"))


def test_values_are_checked_against_the_declared_bounds() -> None:
    with pytest.raises(vsdyn.StudyError, match=r"parameters\[1\]: 'J1.inertia' must be > 0"):
        vsdyn.sweep(
            study(
                [
                    {"ref": "F2.capacity", "values": [3000.0]},
                    {"ref": "J1.inertia", "values": [3.0, 0.0]},
                ]
            )
        )
    with pytest.raises(vsdyn.StudyError, match=r"'F2.static_factor' must be >= 1 \(got 0.5\)"):
        vsdyn.sweep(
            study([{"ref": "F2.static_factor", "range": {"start": 0.5, "stop": 2, "num": 3}}])
        )


def test_a_variant_that_breaks_a_rule_of_several_fields_fails_alone() -> None:
    # F2's engagement is [[0, 0], [1.2, 0], [1.7, 1]]: a 3rd knot at 1.1 s comes before the 2nd
    t = vsdyn.sweep(
        study(
            [{"ref": "F2.engagement.table.2.0", "values": [1.1, 1.8]}],
            figures=[{"kind": "shift_duration", "release": "F1", "apply": "F2"}],
        )
    )
    assert [f["index"] for f in t.failed] == [0]
    assert "table times must not decrease" in t.failed[0]["error"]
    assert t.rows[0][1] is None and t.rows[1][1] is not None


def test_figure_input_is_checked_before_any_run() -> None:
    cases = [
        ({"kind": "peak_torque", "device": "E9"}, r"figures\[0\]\.device: no device 'E9'"),
        ({"kind": "final_speed", "mass": "F1"}, r"figures\[0\]\.mass: no mass 'F1'"),
        ({"kind": "shift_duration", "release": "E3", "apply": "F2"}, r"release: 'E3' is a spr"),
        ({"kind": "shift_duration", "release": "F2", "apply": "F2"}, r"apply: 'F2' is also the"),
        ({"kind": "peak_specific_power", "device": "ROLL"}, "ROLL: the device has no friction_a"),
        ({"kind": "friction_work", "device": "E1"}, "needs a clutch or brake"),
    ]
    for fig, message in cases:
        with pytest.raises(vsdyn.StudyError, match=message):
            vsdyn.sweep(study([{"ref": "F2.capacity", "values": [1.0]}], figures=[fig]))
    with pytest.raises(vsdyn.StudyError, match="already used"):
        vsdyn.sweep(
            study(
                [{"ref": "F2.capacity", "values": [1.0]}],
                figures=[{"kind": "energy_residual", "name": "F2.capacity"}],
            )
        )


def test_local_worker_processes_give_the_same_table() -> None:
    doc = study([{"ref": "F2.capacity", "range": {"start": 2500, "stop": 4000, "num": 4}}])
    here = vsdyn.sweep(doc, workers=1)
    there = vsdyn.sweep(doc, workers=2)
    assert there.rows == here.rows
    assert there.failed == here.failed == []


def test_cancel_stops_the_study_and_keeps_what_was_done() -> None:
    stop = threading.Event()
    seen: list[int] = []

    def progress(done: int, total: int) -> None:
        seen.append(done)
        stop.set()

    s = scheme([{"id": "J1", "inertia": 1.0, "omega0": 1.0}], [], [torque("T", "J1", 1.0)])
    t = vsdyn.sweep(
        s,
        parameters=[{"ref": "T.torque", "range": {"start": 0, "stop": 1, "num": 100}}],
        figures=[{"kind": "final_speed", "mass": "J1"}],
        workers=1,
        progress=progress,
        cancel=stop,
    )
    assert seen == [seen[0]] and 0 < seen[0] < 100
    done = [r for r in t.rows if r[1] is not None]
    assert len(done) == seen[0]
    # dw/dt = T / J: w(1) = 1 + T
    assert all(r[1] == pytest.approx(1 + r[0], rel=1e-12) for r in done)


def test_a_run_past_the_wall_time_limit_fails_alone() -> None:
    t = vsdyn.sweep(
        study([{"ref": "F2.capacity", "values": [3000.0]}]), workers=1, max_wall_time=1e-9
    )
    assert [f["index"] for f in t.failed] == [0]
    assert "the wall-time limit of 1e-09 s per run was reached" in t.failed[0]["error"]


def test_compiling_before_the_first_step_is_not_counted_against_the_wall_time(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a worker's first run compiles the kernel (numba, ~100 s with a cold cache) inside
    # simulate, before it steps: stand-in, a 0.6 s pause there, against a limit of 0.5 s
    import vsdyn.studies.batch as batch_module

    real = batch_module.simulate

    def slow_start(*args: Any, **kwargs: Any) -> vsdyn.Result:
        time.sleep(0.6)
        return real(*args, **kwargs)

    monkeypatch.setattr(batch_module, "simulate", slow_start)
    t = vsdyn.sweep(
        study([{"ref": "F2.capacity", "values": [3000.0]}]), workers=1, max_wall_time=0.5
    )
    assert t.failed == [] and t.rows[0][1] is not None
