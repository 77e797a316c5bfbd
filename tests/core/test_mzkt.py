"""The MZKT-7922 machine unit: SRM coefficient by coefficient (METHOD §6) and the shift."""

from __future__ import annotations

import numpy as np
import pytest

import vsdyn

COLS = ["FB", "F1", "F2", "F3", "F4", "F5", "D1", "D2", "D3", "P"]
# METHOD §6 table (the paper rounds u3 to -2.46: 2.46 and -3.46 are compared to 0.01)
TABLE = {
    "J2": {"FB": 1},
    "J3": {"FB": -1},
    "J5": {"F1": 1, "F2": 1, "D1": 0.8},
    "J6": {"F2": -1, "F3": 1, "D2": -2.6},
    "J7": {"F5": 1, "D1": -1.8, "D2": 1.6, "D3": 1},
    "J8": {"F4": 1, "D3": 2.46},
    "J9": {"F5": -1, "D3": -3.46, "P": 1},
    "J4": {"D1": 1, "D2": 1},
    "J10": {"P": -1},
}
ELASTIC = {"E1": {"J1": 1, "J2": -1}, "E2": {"J3": 1, "J4": -1}, "E3": {"J10": 1, "J11": -1}}


def test_mzkt_srm_every_coefficient() -> None:
    t = vsdyn.srm("mzkt7922")
    for mass, row in TABLE.items():
        for col in COLS:
            got = t.A[t.masses.index(mass), t.devices.index(col)]
            want = row.get(col, 0.0)
            tol = 0.01 if col == "D3" and mass in ("J8", "J9") else 1e-12
            assert got == pytest.approx(want, abs=tol), (mass, col)
    for col, entries in ELASTIC.items():
        for mass in t.masses:
            assert t.A[t.masses.index(mass), t.devices.index(col)] == entries.get(mass, 0.0)
    # the paper's column order: clutches and brakes, rigid, elastic
    groups = t.groups
    assert groups == sorted(groups, key=["friction", "rigid", "elastic"].index)


def test_mzkt_shift_one_to_two() -> None:
    r = vsdyn.simulate("mzkt7922")
    ev = [(e.device, e.event) for e in r.events]
    assert ("F1", "unlock") in ev and ("F2", "lock") in ev
    t_f1 = next(e.time for e in r.events if e.device == "F1")
    t_f2 = next(e.time for e in r.events if e.device == "F2")
    assert 1.2 < t_f1 < t_f2 < 1.8
    # before: first gear J4/J9 = 6.231; after: second gear 3.462 (kinematics of METHOD §6)
    before, after = r.time < 1.2, r.time > t_f2 + 1e-3
    np.testing.assert_allclose(
        (r["omega.J4"] / r["omega.J9"])[before][1:], 1.8 * (1 + 64 / 26), rtol=1e-9
    )
    np.testing.assert_allclose((r["omega.J4"] / r["omega.J9"])[after], 1 + 64 / 26, rtol=1e-9)
    assert r.summary["friction"]["F2"]["peak_power"] > 0
