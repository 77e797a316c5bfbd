"""`make bench`: vsdyn.simulate against hand-written scipy solve_ivp models.

For each case: the warm whole-call time of ``vsdyn.simulate`` at its default tolerances
on a 1 ms output grid (validation, compilation of the scheme, integration, results;
the scheme is loaded once beforehand), its error on the grid against a converged
reference (the hand model at rtol = atol = 1e-12), then the hand-written model of
``bench/reference_models.py`` at the loosest tolerance (rtol = atol, RK45 or DOP853,
with or without a step bound of an eighth of the forcing period (h_max), whichever is
faster) whose error is no larger than vsdyn's and whose events are the reference's, its
warm time, the ratio
vsdyn / hand and the simulated seconds per wall second of both.

Error: the largest deviation of a speed on the grid, relative to that series' peak
(series whose peak is below 1e-3 of the largest speed are measured against 1e-3 of it,
so the still far end of a chain does not count as infinitely wrong).
Times are the best of REPEAT warm runs (numba caches vsdyn's kernel on disk): the machine
is shared, and the best run is the one least disturbed by the others; one process, one core.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import reference_models as ref  # noqa: E402

import vsdyn  # noqa: E402

REPEAT = int(os.environ.get("VSDYN_BENCH_REPEAT", "7"))
DT = 1e-3
LADDER = [10.0**-k for k in range(2, 12)]
METHODS = ("RK45", "DOP853")


@dataclass
class Case:
    name: str
    model: ref.HybridModel
    scheme: Any
    max_step: float = math.inf  # the hand model's bound on the step (a sine's period / 8)


def cases() -> list[Case]:
    brake = ref.BrakedMass()
    return [
        Case("two-mass clutch engagement (1 s)", ref.two_mass_clutch(), ref.two_mass_scheme()),
        Case(
            "MSL CoupledClutches (1.5 s)",
            ref.coupled_clutches(),
            "coupled_clutches",
            max_step=0.025,
        ),
        Case("locked brake, 15 sin(2 pi t) (3 s)", brake, ref.braked_mass_scheme(brake), 0.125),
        Case("MZKT-7922 1->2 shift (3 s)", ref.mzkt7922(), "mzkt7922"),
        Case("elastic chain N = 1000 (1 s)", ref.ElasticChain(1000), None),
        Case("elastic chain N = 3000 (1 s)", ref.ElasticChain(3000), None),
    ]


CPU: dict[int, float] = {}  # id of the last timed result -> its best process CPU time


def timed(fn: Callable[[], Any], repeat: int = REPEAT) -> tuple[float, Any]:
    """Best wall time of ``repeat`` warm calls (the best CPU time goes to CPU)."""
    fn()  # warm: compilation, caches
    times, cpu, out = [], [], None
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU[id(out)] = min(cpu)
    return min(times), out


def error(omega: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> float:
    top = max(float(np.max(np.abs(v))) for v in reference.values())
    return max(
        float(np.max(np.abs(omega[k] - v))) / max(float(np.max(np.abs(v))), 1e-3 * top)
        for k, v in reference.items()
    )


def measure(case: Case) -> dict[str, Any]:
    model = case.model
    grid = ref.output_grid(model.t_end, DT)
    scheme = case.scheme
    if scheme is None:
        assert isinstance(model, ref.ElasticChain)
        scheme = ref.chain_scheme(model, DT)
    s = vsdyn.load_scheme(scheme)
    reference = ref.run(model, grid, rtol=1e-12, atol=1e-12, max_step=case.max_step)

    t_vs, r = timed(lambda: vsdyn.simulate(s, output_interval=DT))
    cpu_vs = CPU[id(r)]
    if r.time.size != grid.size:
        raise RuntimeError(f"{case.name}: vsdyn's grid has {r.time.size} points, not {grid.size}")
    err_vs = error({k: r.series[f"omega.{k}"] for k in model.masses}, reference.omega)

    want = [(d, k) for _, d, k in reference.events]
    best: tuple[float, str, float, float, float, ref.HandResult] | None = None
    for method in METHODS:
        for max_step in sorted({math.inf, case.max_step}):
            for tol in LADDER:  # loose to tight: the first as accurate as vsdyn, same events
                run = partial(
                    ref.run, model, grid, method=method, rtol=tol, atol=tol, max_step=max_step
                )
                h = run()
                err_h = error(h.omega, reference.omega)
                if err_h <= err_vs and [(d, k) for _, d, k in h.events] == want:
                    t_h, h = timed(run)
                    if best is None or t_h < best[0]:
                        best = (t_h, method, max_step, tol, err_h, h)
                    break
    if best is None:
        raise RuntimeError(f"{case.name}: no hand tolerance reaches vsdyn's error {err_vs:.1e}")
    t_h, method, max_step, tol, err_h, h = best
    return {
        "vsdyn_ms": t_vs * 1e3,
        "vsdyn_cpu_ms": cpu_vs * 1e3,
        "hand_cpu_ms": CPU[id(h)] * 1e3,
        "vsdyn_err": err_vs,
        "vsdyn_events": len(r.events),
        "vsdyn_steps": r.summary.get("steps", -1),
        "hand_ms": t_h * 1e3,
        "hand_method": method,
        "hand_tol": tol,
        "hand_max_step": max_step,
        "hand_err": err_h,
        "hand_events": len(h.events),
        "ref_events": len(reference.events),
        "t_end": model.t_end,
    }


STUDY_RUNS = 40
STUDY_TARGET = 150.0  # MZKT-7922 shifts per second per core (issue 10)


def study_case() -> dict[str, float]:
    """MZKT-7922 1 -> 2 shifts per second on one core: a study of STUDY_RUNS variants of F2's
    capacity through the fast batch path (validated and compiled once, re-packed per
    variant, every figure extracted), in this process; against a loop of plain
    ``vsdyn.simulate`` calls on the same variants (each validated and compiled anew)."""
    from vsdyn.studies import Batch, load_study, plan

    doc = {
        "format": "vsdyn.study/1",
        "name": "bench",
        "scheme": vsdyn.load_scheme("mzkt7922").to_dict(),
        "parameters": [
            {"ref": "F2.capacity", "range": {"start": 2500, "stop": 4500, "num": STUDY_RUNS}}
        ],
        "figures": [
            {"kind": "shift_duration", "release": "F1", "apply": "F2"},
            {"kind": "peak_torque", "device": "E3"},
            {"kind": "peak_jerk", "mass": "J11"},
            {"kind": "friction_work", "device": "F2"},
            {"kind": "energy_residual"},
        ],
    }
    p = plan(load_study(doc))
    batch = Batch(p.payload)
    variants = p.variants()
    schemes = [batch.scheme(v) for v in variants]
    repeat = max(1, REPEAT // 2)
    CPU.clear()
    t_batch, _ = timed(lambda: [batch.run(v) for v in variants], repeat)
    cpu_batch = min(CPU.values()) if CPU else t_batch
    CPU.clear()
    t_plain, _ = timed(lambda: [vsdyn.simulate(s.to_dict()) for s in schemes], repeat)
    cpu_plain = min(CPU.values()) if CPU else t_plain
    CPU.clear()
    n = len(variants)
    return {
        "batch_wall": n / t_batch,
        "batch_cpu": n / cpu_batch,
        "plain_wall": n / t_plain,
        "plain_cpu": n / cpu_plain,
    }


def print_study() -> None:
    r = study_case()
    print(
        f"\nStudy (fast batch path), MZKT-7922 1 -> 2 shift, {STUDY_RUNS} variants of F2.capacity, "
        f"one core: {r['batch_wall']:.0f} shifts/s wall, {r['batch_cpu']:.0f} per CPU-second "
        f"(target {STUDY_TARGET:.0f}); plain vsdyn.simulate per variant: {r['plain_wall']:.0f} "
        f"wall, {r['plain_cpu']:.0f} per CPU-second ({r['batch_cpu'] / r['plain_cpu']:.2f}x)."
    )


def main() -> int:
    if "--study" in sys.argv:
        print_study()
        return 0
    wall0 = time.perf_counter()
    print(
        f"VSDyn {vsdyn.__version__} on {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}; "
        f"best of {REPEAT} warm runs, output grid {DT * 1e3:g} ms"
    )
    print(
        "vsdyn: default tolerances; hand: scipy solve_ivp model of bench/reference_models.py "
        "at the loosest rtol = atol as accurate as vsdyn"
    )
    rows = [(c.name, measure(c)) for c in cases()]
    head = (
        f"{'case':36s} {'vsdyn ms':>9s} {'err':>8s} {'hand ms':>9s} {'method':>7s} "
        f"{'tol':>6s} {'h_max':>6s} {'err':>8s} {'ratio':>6s} {'vsdyn sim-s/s':>13s} "
        f"{'hand sim-s/s':>12s} "
        f"{'events v/h/ref':>14s}"
    )
    print(head)
    print("-" * len(head))
    for name, m in rows:
        ev = f"{m['vsdyn_events']}/{m['hand_events']}/{m['ref_events']}"
        print(
            f"{name:36s} {m['vsdyn_ms']:9.2f} {m['vsdyn_err']:8.1e} {m['hand_ms']:9.2f} "
            f"{m['hand_method']:>7s} {m['hand_tol']:6.0e} {m['hand_max_step']:6.3g} "
            f"{m['hand_err']:8.1e} "
            f"{m['vsdyn_ms'] / m['hand_ms']:6.2f} {m['t_end'] / m['vsdyn_ms'] * 1e3:13.1f} "
            f"{m['t_end'] / m['hand_ms'] * 1e3:12.1f} {ev:>14s}"
        )
    c1, c3 = rows[-2][1], rows[-1][1]
    print(
        f"\nratio = vsdyn / hand (below 1: vsdyn faster). Chain 3000 / 1000: vsdyn "
        f"{c3['vsdyn_ms'] / c1['vsdyn_ms']:.2f}x wall, "
        f"{c3['vsdyn_cpu_ms'] / c1['vsdyn_cpu_ms']:.2f}x CPU; hand "
        f"{c3['hand_ms'] / c1['hand_ms']:.2f}x wall, {c3['hand_cpu_ms'] / c1['hand_cpu_ms']:.2f}x "
        f"CPU (linear: 3.0x).\nAn event count that differs from the reference's means a missed "
        f"or spurious switch."
    )
    print_study()
    print(f"Bench took {time.perf_counter() - wall0:.0f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
