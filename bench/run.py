"""`make bench`: wall time, simulated seconds per wall second, steps, right-hand sides and
events of the MZKT-7922 shift, a chain of three clutches and a scaled chain of N masses.

Each case runs once to compile (numba caches the kernel on disk), then REPEAT times warm;
"wall ms" is the fastest warm run of the whole `vsdyn.simulate` call (validation,
compilation of the scheme, integration, results), "loop ms" the solver loop alone
(integration, events, output). One process, one core.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from typing import Any

import vsdyn

REPEAT = int(os.environ.get("VSDYN_BENCH_REPEAT", "5"))


def three_clutches() -> dict[str, Any]:
    masses = [
        {"id": f"J{i}", "inertia": j, "omega0": 0.0}
        for i, j in enumerate([1.0, 0.5, 0.5, 2.0], start=1)
    ]
    devices = [
        {"id": f"C{i}", "kind": "clutch", "links": [f"J{i}", f"J{i + 1}"], "capacity": cap}
        for i, cap in zip((1, 2, 3), (60.0, 45.0, 35.0), strict=True)
    ] + [{"id": "D", "kind": "damper", "links": ["J4"], "damping": 2.0}]
    loads = [
        {
            "id": "M",
            "kind": "torque",
            "mass": "J1",
            "torque": {"sine": {"amplitude": 120.0, "frequency": 2.0}},
        }
    ]
    return {
        "format": "vsdyn.scheme/1",
        "name": "three clutches",
        "masses": masses,
        "devices": devices,
        "loads": loads,
        "simulation": {"t_end": 3.0, "output_interval": 0.003},
    }


def chain(n: int) -> dict[str, Any]:
    """N masses; links alternate clutch (locked unless overloaded) and spring-damper."""
    masses = [{"id": f"J{i}", "inertia": 1.0, "omega0": 0.0} for i in range(n)]
    devices: list[dict[str, Any]] = []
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
    devices.append({"id": "D", "kind": "damper", "links": [f"J{n - 1}"], "damping": 10.0})
    loads = [
        {
            "id": "M",
            "kind": "torque",
            "mass": "J0",
            "torque": {"sine": {"amplitude": 150.0, "frequency": 1.0}},
        }
    ]
    return {
        "format": "vsdyn.scheme/1",
        "name": f"chain {n}",
        "masses": masses,
        "devices": devices,
        "loads": loads,
        "simulation": {"t_end": 1.0, "output_interval": 0.01},
    }


def measure(scheme: Any, **options: Any) -> dict[str, Any]:
    s = vsdyn.load_scheme(scheme)
    r = vsdyn.simulate(s, **options)  # compile / warm
    times, loops = [], []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        r = vsdyn.simulate(s, **options)
        times.append(time.perf_counter() - t0)
        loops.append(r.summary["wall_time"])
    best = min(times)
    return {
        "wall_ms": best * 1e3,
        "median_ms": statistics.median(times) * 1e3,
        "loop_ms": min(loops) * 1e3,
        "speed": s.simulation.t_end / best,
        "steps": r.summary["steps"],
        "rhs": r.summary["rhs_evaluations"],
        "events": len(r.events),
        "t_end": s.simulation.t_end,
    }


def main() -> int:
    print(
        f"VSDyn {vsdyn.__version__} on {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}; best of {REPEAT} warm runs"
    )
    rows: list[tuple[str, dict[str, Any]]] = []
    rows.append(("mzkt7922 1->2 shift (3 s)", measure("mzkt7922")))
    plain = measure("mzkt7922", engine="plain")
    rows.append(("mzkt7922, plain numpy path", plain))
    rows.append(("three clutches, sine moment (3 s)", measure(three_clutches())))
    for n in (10, 100, 1000):
        rows.append((f"chain N = {n} (1 s)", measure(chain(n))))
    head = (
        f"{'case':36s} {'wall ms':>9s} {'median':>8s} {'loop ms':>8s} {'sim-s/s':>9s} "
        f"{'steps':>7s} {'rhs':>7s} {'events':>6s}"
    )
    print(head)
    print("-" * len(head))
    for name, m in rows:
        print(
            f"{name:36s} {m['wall_ms']:9.2f} {m['median_ms']:8.2f} {m['loop_ms']:8.2f} "
            f"{m['speed']:9.1f} {m['steps']:7d} {m['rhs']:7d} {m['events']:6d}"
        )
    fast = rows[0][1]
    print(
        f"\nmzkt7922: {fast['speed']:.0f}x real time; the compiled path is "
        f"{plain['wall_ms'] / fast['wall_ms']:.0f}x faster than the plain numpy path"
    )
    base = rows[3][1]
    for name, m in rows[3:]:
        n = int(name.split("=")[1].split()[0])
        per_mass = m["loop_ms"] / m["t_end"] / n
        print(
            f"  {name}: solver loop {m['loop_ms'] / m['t_end']:.2f} ms per simulated second"
            f" = {per_mass * 1e3:.1f} us per mass ({m['loop_ms'] / base['loop_ms']:.1f}x N = 10);"
            f" whole call {m['wall_ms']:.1f} ms"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
