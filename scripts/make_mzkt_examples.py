"""Writes the three MZKT-7922 example schemes (backend/vsdyn/examples/mzkt7922*.json).

Run from the repository root: python scripts/make_mzkt_examples.py. The parameters and their
reasoning are in the descriptions written into the schemes.
"""
import json
u1, u2, u3 = -24/30, 78/30, -64/26
W4 = 231.0
ratio1 = 1.8 * (1 - u3)
w9 = W4 / ratio1
tc = {"speed_ratio": [0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0],
      "pump_coefficient": [0.080, 0.081, 0.080, 0.077, 0.073, 0.066, 0.060, 0.048, 0.028, 0.0],
      "torque_ratio": [2.6, 2.25, 1.9, 1.55, 1.38, 1.2, 1.1, 1.0, 1.0, 1.0]}
desc = ("The machine unit of the MZKT-7922 heavy wheeled tractor (the paper's Fig. 15-18): engine J1 "
 "-E1/K1- torque-converter pump J2 = torque converter TC + lock-up clutch FB = turbine J3 -E2/K2- gearbox input J4, "
 "the planetary box J4...J9 with differentials D1 (J4, J5, J7; u1 = -z1/z4 = -0.8), D2 (J4, J6, J7; u2 = z3/z4 = 2.6), "
 "D3 (J7, J8, J9; u3 = -z8/z6 = -2.4615) and shift elements F1 (brake J5), F2 (clutch J5-J6), F3 (brake J6), "
 "F4 (brake J8), F5 (clutch J7-J9), reducer P (J9-J10, reduced ratio 1), drive E3/K3 to the vehicle mass J11. "
 "Scenario: full throttle in first gear (F1 + F4, ratio 6.231) with the lock-up clutch engaged, the engine near its governed speed (231 rad/s) and the shafts preloaded with their running moments (torque0), so the run starts close to a steady state; at t = 1.2 s the 1 -> 2 shift "
 "of Fig. 18: F1 is released (engagement 1 -> 0 over 0.25 s) while F2 engages (0 -> 1 over 0.5 s), F4 stays locked; "
 "second gear F2 + F4 has ratio 3.462. Watch F1 unlock, F2 slip and lock, the engine speed pulled down and the "
 "drive-shaft moment torque.E3 oscillate and settle. "
 "Parameters (the paper's ref. [6] with the vehicle data is not available to us; these are plausible values for a "
 "40 t wheeled tractor, with their reasoning): engine full-load curve of a ~430 kW V8 diesel (2500 N·m peak at "
 "120 rad/s, governor cut-off at 235 rad/s), engine and flywheel J1 = 3.0 kg·m²; converter pump J2 = 1.0 and "
 "turbine J3 = 0.6 kg·m² with stall pump coefficient 0.08 N·m·s² (1800 N·m at 150 rad/s) and stall torque ratio 2.6; "
 "planetary members 0.08-0.25 kg·m², reducer and propeller shafts J10 = 2.0 kg·m²; vehicle 40 t on wheels of 0.72 m radius behind a final drive of 9, "
 "reduced to the reducer output J11 = 40000 * 0.72^2 / 9^2 = 256 kg·m²; rolling resistance f = 0.02 as the brake ROLL "
 "to the ground with constant capacity 40000 * 9.81 * 0.02 * 0.72 / 9 = 628 N·m (it holds a standing vehicle instead "
 "of driving it backwards); a 5 % grade, 40000 * 9.81 * 0.05 * 0.72 / 9 = 1570 N·m; air drag 0.5 * 1.2 * 6.4 m² v² "
 "reduced to J11 as the speed curve AIR. Shaft stiffnesses 25000 (E1), 15000 (E2) and 30000 N·m/rad (E3, the drive "
 "line with tyres, about 3 Hz against the vehicle), damping 20, 15 and 300 N·m·s/rad. Shift-element capacities are "
 "sized at about 1.5 times the largest moment each carries in its gears; friction areas from plate packs of "
 "0.15-0.3 m².")
def fr(id_, kind, links, cap, eng, area, x, y):
    return {"id": id_, "kind": kind, "links": links, "capacity": cap, "engagement": eng,
            "static_factor": 1.15, "friction_area": area, "x": x, "y": y}
scheme = {
 "format": "vsdyn.scheme/1",
 "name": "MZKT-7922 machine unit: 1 -> 2 shift (paper Fig. 15-18)",
 "description": desc,
 "masses": [
  {"id": "J1", "inertia": 3.0, "omega0": W4, "label": "engine", "x": 0, "y": 0},
  {"id": "J2", "inertia": 1.0, "omega0": W4, "label": "converter pump", "x": 150, "y": 0},
  {"id": "J3", "inertia": 0.6, "omega0": W4, "label": "turbine", "x": 300, "y": 0},
  {"id": "J4", "inertia": 0.08, "omega0": W4, "label": "gearbox input", "x": 450, "y": 0},
  {"id": "J5", "inertia": 0.10, "omega0": 0.0, "label": "D1 sun 2 / F1 drum", "x": 600, "y": -200},
  {"id": "J6", "inertia": 0.12, "label": "D2 ring / F3 drum", "x": 750, "y": -200},
  {"id": "J7", "inertia": 0.25, "label": "carrier D1, D2 / D3 sun", "x": 700, "y": 0},
  {"id": "J8", "inertia": 0.15, "omega0": 0.0, "label": "D3 ring / F4 drum", "x": 850, "y": 200},
  {"id": "J9", "inertia": 0.20, "label": "D3 carrier (output)", "x": 950, "y": 0},
  {"id": "J10", "inertia": 2.0, "omega0": w9, "label": "reducer output", "x": 1100, "y": 0},
  {"id": "J11", "inertia": 256.0, "omega0": w9, "label": "vehicle (reduced)", "x": 1300, "y": 0}
 ],
 "devices": [
  fr("FB", "clutch", ["J2", "J3"], 5000.0, 1.0, 0.12, 225, -120),
  fr("F1", "brake", ["J5"], 9000.0, {"table": [[0, 1], [1.2, 1], [1.45, 0]]}, 0.3, 600, -320),
  fr("F2", "clutch", ["J5", "J6"], 3000.0, {"table": [[0, 0], [1.2, 0], [1.7, 1]]}, 0.25, 675, -260),
  fr("F3", "brake", ["J6"], 9000.0, 0.0, 0.3, 750, -320),
  fr("F4", "brake", ["J8"], 20000.0, 1.0, 0.3, 850, 320),
  fr("F5", "clutch", ["J7", "J9"], 6000.0, 0.0, 0.25, 825, 80),
  {"id": "D1", "kind": "differential", "links": ["J4", "J5", "J7"], "ratio": u1, "x": 525, "y": -100},
  {"id": "D2", "kind": "differential", "links": ["J4", "J6", "J7"], "ratio": u2, "x": 600, "y": 100},
  {"id": "D3", "kind": "differential", "links": ["J7", "J8", "J9"], "ratio": u3, "x": 825, "y": 0},
  {"id": "P", "kind": "gear", "links": ["J9", "J10"], "ratio": 1.0, "x": 1025, "y": 0},
  {"id": "E1", "kind": "spring_damper", "links": ["J1", "J2"], "stiffness": 25000.0, "damping": 20.0, "torque0": 344.0, "x": 75, "y": 0},
  {"id": "E2", "kind": "spring_damper", "links": ["J3", "J4"], "stiffness": 15000.0, "damping": 15.0, "torque0": 344.0, "x": 375, "y": 0},
  {"id": "E3", "kind": "spring_damper", "links": ["J10", "J11"], "stiffness": 30000.0, "damping": 300.0, "torque0": 2143.0, "x": 1200, "y": 0},
  {"id": "TC", "kind": "torque_converter", "links": ["J2", "J3"], **tc, "x": 225, "y": 120},
  {"id": "ROLL", "kind": "brake", "links": ["J11"], "capacity": 628.0, "engagement": 1.0, "x": 1300, "y": 200}
 ],
 "loads": [
  {"id": "ENG", "kind": "speed_curve", "mass": "J1", "speed": [0, 80, 120, 160, 200, 220, 235],
   "torque": [1500, 2200, 2500, 2450, 2150, 1950, 0], "scale": 1.0, "x": 0, "y": -200},
  {"id": "GRADE", "kind": "torque", "mass": "J11", "torque": -1570.0, "x": 1300, "y": -200},
  {"id": "AIR", "kind": "speed_curve", "mass": "J11", "speed": [0, 25, 50, 75, 100],
   "torque": [0.0, -1.229, -4.915, -11.06, -19.66], "x": 1450, "y": -200}
 ],
 "simulation": {"t_end": 3.0, "output_interval": 0.002}
}
json.dump(scheme, open("backend/vsdyn/examples/mzkt7922.json", "w"), indent=1)

# --- launch: vehicle from rest through the torque converter, lock-up later ----------------
import copy
launch = copy.deepcopy(scheme)
launch["name"] = "MZKT-7922 launch: from rest through the torque converter, lock-up at 4 s"
launch["description"] = ("The MZKT-7922 machine unit of the example mzkt7922 on a level road: the vehicle stands, "
 "first gear (F1 + F4) is engaged and the engine idles at 80 rad/s; at 0.2 s the throttle opens (scale of the full-load "
 "curve 0.15 -> 1 over 0.3 s). The torque converter TC multiplies the moment at stall (K(0) = 2.6) and the vehicle "
 "starts off; the rolling resistance ROLL, a brake to the ground with constant capacity, holds the standing vehicle "
 "until the drive moment exceeds it and never drives it backwards. At 4 s the lock-up clutch FB engages (0 -> 1 over "
 "0.4 s), slips while the pump and turbine speeds meet, then locks and the converter is bridged. The converter loss is "
 "part of the energy balance (summary.energy.converter_loss).")
for m in launch["masses"]:
    m.pop("omega0", None)
for mid in ("J1",):
    next(m for m in launch["masses"] if m["id"] == mid)["omega0"] = 80.0
next(m for m in launch["masses"] if m["id"] == "J11")["omega0"] = 0.0
next(m for m in launch["masses"] if m["id"] == "J10")["omega0"] = 0.0
for mid in ("J2",):
    next(m for m in launch["masses"] if m["id"] == mid)["omega0"] = 80.0
for mid in ("J3", "J4"):
    next(m for m in launch["masses"] if m["id"] == mid)["omega0"] = 0.0
def d(s, i): return next(x for x in s["devices"] if x["id"] == i)
for x in launch["devices"]:
    if x["kind"] == "spring_damper":
        x["torque0"] = 0.0
d(launch, "FB")["engagement"] = {"table": [[0, 0], [4.0, 0], [4.4, 1]]}
d(launch, "F1")["engagement"] = 1.0
d(launch, "F2")["engagement"] = 0.0
launch["loads"] = [l for l in launch["loads"] if l["id"] != "GRADE"]
next(l for l in launch["loads"] if l["id"] == "ENG")["scale"] = {"table": [[0, 0.15], [0.2, 0.15], [0.5, 1.0]]}
launch["simulation"] = {"t_end": 6.0, "output_interval": 0.005}
json.dump(launch, open("backend/vsdyn/examples/mzkt7922_launch.json", "w"), indent=1)

# --- emergency braking in second gear ------------------------------------------------------
brake = copy.deepcopy(scheme)
brake["name"] = "MZKT-7922 emergency braking in gear"
brake["description"] = ("The MZKT-7922 machine unit of the example mzkt7922 driving in second gear (F2 + F4, lock-up FB "
 "engaged) at 6.2 m/s on a level road. At 0.2 s the throttle closes (0.3 s) and the wheel brake WB on the vehicle mass "
 "J11 is applied (0 -> 1 over 0.25 s, capacity 20000 N·m reduced to J11, about 0.6 g for 40 t); the engine stays "
 "connected and is dragged down through the drive line. The shift elements and the lock-up clutch see the decelerating "
 "engine's inertia moment; FB or the gearbox elements slip when it exceeds their capacity. The wheel brake and the rolling "
 "resistance ROLL are two brakes on the same mass: when the vehicle stops they lock together as one group and share the "
 "holding moment in proportion to their capacities (a statically indeterminate split).")
w11 = 6.2 / 0.08
w4b = w11 * (1 - u3)  # second gear, exactly
for m in brake["masses"]:
    m.pop("omega0", None)
for mid in ("J1", "J2", "J3", "J4"):
    next(m for m in brake["masses"] if m["id"] == mid)["omega0"] = w4b
for mid in ("J10", "J11"):
    next(m for m in brake["masses"] if m["id"] == mid)["omega0"] = w11
next(m for m in brake["masses"] if m["id"] == "J8")["omega0"] = 0.0  # F4 holds the D3 ring
for x in brake["devices"]:
    if x["kind"] == "spring_damper":
        x["torque0"] = 0.0
d(brake, "F1")["engagement"] = 0.0
d(brake, "F2")["engagement"] = 1.0
brake["devices"].append({"id": "WB", "kind": "brake", "links": ["J11"], "capacity": 20000.0,
    "engagement": {"table": [[0, 0], [0.2, 0], [0.45, 1]]}, "static_factor": 1.0, "x": 1400, "y": 200})
brake["loads"] = [l for l in brake["loads"] if l["id"] != "GRADE"]
next(l for l in brake["loads"] if l["id"] == "ENG")["scale"] = {"table": [[0, 0.4], [0.2, 0.4], [0.5, 0.0]]}
brake["simulation"] = {"t_end": 3.0, "output_interval": 0.002}
json.dump(brake, open("backend/vsdyn/examples/mzkt7922_braking.json", "w"), indent=1)
