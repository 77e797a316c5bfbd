"""The gear table from rigid kinematics, against METHOD §6 (MZKT-7922)."""

from __future__ import annotations

import pytest

from vsdyn import SchemeError
from vsdyn.kinematics import gear_table

# METHOD §6: input J4 / output J9, two elements locked
GEARS = {
    ("F1", "F4"): 6.231,
    ("F2", "F4"): 3.462,
    ("F1", "F5"): 1.800,
    ("F2", "F5"): 1.000,
    ("F3", "F4"): -5.538,
    ("F3", "F5"): -1.600,
}
LOCKS = {
    ("F1", "F2"): "locks input",
    ("F1", "F3"): "locks input",
    ("F2", "F3"): "locks input",
    ("F4", "F5"): "locks output",
}


def test_mzkt_gear_table_reproduces_method() -> None:
    t = gear_table("mzkt7922", "J4", "J9")
    assert t.dof == 3 and t.shift_elements == ["F1", "F2", "F3", "F4", "F5"]
    rows = {tuple(r.elements): r for r in t.rows}
    assert set(rows) == set(GEARS) | set(LOCKS)
    for combo, ratio in GEARS.items():
        assert rows[combo].outcome == "gear"
        assert rows[combo].ratio == pytest.approx(ratio, abs=6e-4)
    for combo, outcome in LOCKS.items():
        assert rows[combo].outcome == outcome and rows[combo].ratio is None


def test_case3_two_speed_box() -> None:
    # D (J1, J2, J3) u = -2: F2 holds J2 -> J1/J3 = 1 - u = 3; F1 locks J1 = J2 -> 1
    t = gear_table("case3", "J1", "J3")
    assert t.dof == 2
    rows = {tuple(r.elements): r for r in t.rows}
    assert rows[("F1",)].ratio == pytest.approx(1.0)
    assert rows[("F2",)].ratio == pytest.approx(3.0)


def test_gear_table_errors_name_the_mass() -> None:
    with pytest.raises(SchemeError, match="J99"):
        gear_table("mzkt7922", "J99", "J9")
    with pytest.raises(SchemeError, match="J11: not joined"):
        gear_table("mzkt7922", "J4", "J11")
    # input = output gave a table of ratio 1 in every gear
    with pytest.raises(SchemeError, match="output J4: the same mass as the input"):
        gear_table("mzkt7922", "J4", "J4")


def test_gear_table_refuses_too_many_combinations() -> None:
    # 20 differentials in a chain and a brake on each of the 41 masses: C(41, 20) tries
    masses = [{"id": f"M{i}", "inertia": 1.0} for i in range(41)]
    devices: list[dict[str, object]] = [
        {
            "id": f"D{i}",
            "kind": "differential",
            "links": [f"M{2 * i}", f"M{2 * i + 1}", f"M{2 * i + 2}"],
            "ratio": -2.0,
        }
        for i in range(20)
    ] + [{"id": f"B{i}", "kind": "brake", "links": [f"M{i}"], "capacity": 1.0} for i in range(41)]
    s = {"masses": masses, "devices": devices, "simulation": {"t_end": 1.0}}
    with pytest.raises(SchemeError, match="combinations"):
        gear_table(s, "M0", "M40")
