"""The ``vsdyn`` command line: simulate, sweep, validate, srm, examples.

Bad input prints one line on stderr and exits with code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vsdyn import examples
from vsdyn.kinematics import gear_table
from vsdyn.result import Result, StepInfo
from vsdyn.scheme import Scheme, SchemeError, json_schema, load_scheme
from vsdyn.simulate import SimulationError, simulate
from vsdyn.validate import SchemeInvalid, srm, validate

EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 1


class _Progress:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self) -> None:
        self.enabled = sys.stderr.isatty()
        self.last = 0.0

    def __call__(self, info: StepInfo) -> bool:
        now = time.monotonic()
        if self.enabled and now - self.last > 0.1:
            self.last = now
            frac = min(1.0, info.t / info.t_end)
            bar = "#" * int(30 * frac)
            sys.stderr.write(f"\r[{bar:<30}] t = {info.t:.4g} / {info.t_end:g} s")
            sys.stderr.flush()
        return True

    def close(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\r" + " " * 60 + "\r")


def _number(arg: str) -> float:
    """A finite number (a scheme holds no NaN or infinity)."""
    try:
        x = float(arg)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number: '{arg}'") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be a finite number (got {arg})")
    return x


def _digits(arg: str) -> int:
    """--digits: significant digits of the tables, 1 to 17 (a float has no more)."""
    try:
        n = int(arg)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: '{arg}'") from None
    if not 1 <= n <= 17:
        raise argparse.ArgumentTypeError(f"must be 1 to 17 (got {n})")
    return n


def _scheme(arg: str) -> Scheme:
    return load_scheme(arg)


def _summary_lines(result: Result) -> list[str]:
    s = result.summary
    e = s["energy"]
    lines = [
        f"{result.status}: t = {s['t_reached']:.6g} s, {s['steps']} steps, "
        f"{s['rhs_evaluations']} right-hand sides, {len(result.events)} events, "
        f"{s['wall_time'] * 1000:.1f} ms",
    ]
    for ev in result.events:
        lines.append(f"  t = {ev.time:.6f} s  {ev.device} {ev.event}")
    lines.append(
        f"  energy: external work {e['work_external']:.6g} J, relative residual "
        f"{e['relative_residual']:.2e}"
    )
    for dev, f in s["friction"].items():
        unit = "J/m²" if f["per_area"] else "J"
        peak = f.get("peak_temperature")
        heat = f", peak temperature {peak:.6g} K" if peak is not None else ""
        lines.append(
            f"  {dev}: friction work {f['work']:.6g} J, specific {f['peak_specific_work']:.6g} "
            f"{unit}{heat}"
        )
    return lines


def cmd_simulate(args: argparse.Namespace) -> int:
    scheme = _scheme(args.scheme)
    options: dict[str, Any] = {
        k: getattr(args, k)
        for k in ("t_end", "output_interval", "rtol", "atol", "max_step")
        if getattr(args, k) is not None
    }
    out = Path(args.output) if args.output else Path(f"{args.scheme_stem}.csv")
    if out.suffix.lower() not in (".csv", ".json"):
        raise SchemeError(f"-o {out}: the output file must end in .csv or .json")
    progress = _Progress()
    try:
        result = simulate(scheme, step_callback=progress, **options)
    finally:
        progress.close()
    for w in result.summary.get("warnings", []):
        print(f"warning: {w}", file=sys.stderr)
    if out.suffix.lower() == ".json":
        result.to_json(out)
    else:
        result.to_csv(out)
    print("\n".join(_summary_lines(result)))
    print(f"results written to {out}")
    return 0


class _StudyProgress:
    """The study's progress bar on stderr: variants done of the total."""

    def __init__(self) -> None:
        self.enabled = sys.stderr.isatty()
        self.last = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if self.enabled and (now - self.last > 0.1 or done == total):
            self.last = now
            bar = "#" * int(30 * done / max(1, total))
            sys.stderr.write(f"\r[{bar:<30}] {done} / {total} runs")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\n")


def cmd_sweep(args: argparse.Namespace) -> int:
    from vsdyn.studies import load_study, plan, run_plan
    from vsdyn.studies.execute import SchedulerError

    out = Path(args.output) if args.output else Path(f"{args.scheme_stem}-results.csv")
    if out.suffix.lower() not in (".csv", ".json"):
        raise SchemeError(f"-o {out}: the output file must end in .csv or .json")
    if args.workers is not None and args.workers < 0:
        raise SchemeError(f"--workers {args.workers}: must be >= 0")
    p = plan(load_study(args.scheme))
    progress = _StudyProgress()
    t0 = time.monotonic()
    try:
        table = run_plan(p, workers=args.workers, scheduler=args.scheduler, progress=progress)
    except SchedulerError as exc:
        raise SchemeError(f"--scheduler: {exc}") from None
    finally:
        progress.close()
    if out.suffix.lower() == ".json":
        table.to_json(out)
    else:
        table.to_csv(out)
    wall = time.monotonic() - t0
    for f in table.failed[:10]:
        print(f"failed: variant {f['index']}: {f['error']}", file=sys.stderr)
    print(f"{p.total} runs ({len(table.failed)} failed) in {wall:.2f} s; results written to {out}")
    return EXIT_RUN_FAILED if table.failed else 0


def cmd_validate(args: argparse.Namespace) -> int:
    diags = validate(_scheme(args.scheme))
    if args.json:
        print(json.dumps([d.to_dict() for d in diags], indent=2))
    else:
        for d in diags:
            print(f"{d.severity}: {d}")
    errors = [d for d in diags if d.severity == "error"]
    if errors:
        if not args.json:
            print(f"{args.scheme}: {len(errors)} error(s)", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not args.json:
        print(f"{args.scheme}: valid")
    return 0


def cmd_srm(args: argparse.Namespace) -> int:
    table = srm(_scheme(args.scheme))
    if args.json:
        print(json.dumps(table.to_dict(), indent=2))
    else:
        groups = ", ".join(f"{d} ({g})" for d, g in zip(table.devices, table.groups, strict=True))
        print(f"SRM A_jk (rows masses, columns devices: {groups})")
        print(table.table(digits=args.digits))
    return 0


def cmd_gears(args: argparse.Namespace) -> int:
    table = gear_table(_scheme(args.scheme), args.input, args.output)
    print(json.dumps(table.to_dict(), indent=2) if args.json else table.text())
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    text = json.dumps(json_schema(), indent=2)
    if args.output:
        Path(args.output).write_text(text + "\n", encoding="utf-8")
        print(f"JSON Schema of vsdyn.scheme/1 written to {args.output}")
    else:
        print(text)
    return 0


def cmd_examples(args: argparse.Namespace) -> int:
    if args.name is None:
        for name in examples.example_names():
            print(f"{name:18s} {examples.example_title(name)}")
        return 0
    if args.name not in examples.example_names():
        raise SchemeError(
            f"no example '{args.name}' (examples: {', '.join(examples.example_names())})"
        )
    if args.output:
        Path(args.output).write_text(
            json.dumps(examples.example_data(args.name), indent=2) + "\n", encoding="utf-8"
        )
        print(f"example {args.name} written to {args.output}")
    else:
        print(examples.example_description(args.name))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="vsdyn",
        description="Variable-structure dynamics of machine units (method of internal moments). "
        "SCHEME is a vsdyn.scheme/1 JSON file or the name of a shipped example.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="run a scheme and write the results")
    s.add_argument("scheme", metavar="SCHEME")
    s.add_argument("-o", "--output", help="out.csv or out.json (default SCHEME.csv)")
    s.add_argument("--t-end", type=_number, dest="t_end")
    s.add_argument("--output-interval", type=_number, dest="output_interval")
    s.add_argument("--rtol", type=_number)
    s.add_argument("--atol", type=_number)
    s.add_argument("--max-step", type=_number, dest="max_step")
    s.set_defaults(func=cmd_simulate)
    w = sub.add_parser(
        "sweep", help="run a design study (vsdyn.study/1) and write its table of figures"
    )
    w.add_argument("scheme", metavar="STUDY", help="a vsdyn.study/1 JSON file")
    w.add_argument("-o", "--output", help="results.csv or results.json")
    w.add_argument(
        "--workers", type=int, help="local worker processes (0/1: this process; default: cores)"
    )
    w.add_argument("--scheduler", help="a Dask scheduler address, e.g. tcp://host:8786")
    w.set_defaults(func=cmd_sweep)
    v = sub.add_parser("validate", help="check a scheme; exit code 2 if it has errors")
    v.add_argument("scheme", metavar="SCHEME")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_validate)
    m = sub.add_parser("srm", help="print the structure-distribution matrix and a_ik")
    m.add_argument("scheme", metavar="SCHEME")
    m.add_argument("--json", action="store_true")
    m.add_argument("--digits", type=_digits, default=4, help="significant digits, 1 to 17")
    m.set_defaults(func=cmd_srm)
    g = sub.add_parser("gears", help="the gear table of a planetary box from its kinematics")
    g.add_argument("scheme", metavar="SCHEME")
    g.add_argument("--input", required=True, help="input mass of the box")
    g.add_argument("--output", required=True, help="output mass of the box")
    g.add_argument("--json", action="store_true")
    g.set_defaults(func=cmd_gears)
    j = sub.add_parser("schema", help="print the JSON Schema of vsdyn.scheme/1")
    j.add_argument("-o", "--output", help="write it to this file")
    j.set_defaults(func=cmd_schema)
    e = sub.add_parser("examples", help="list the shipped examples, or show / write one out")
    e.add_argument("name", nargs="?")
    e.add_argument("-o", "--output", help="write the example's JSON to this file")
    e.set_defaults(func=cmd_examples)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one line
        return int(exc.code or 0) if exc.code in (0, None) else EXIT_BAD_INPUT
    if hasattr(args, "scheme"):
        args.scheme_stem = Path(args.scheme).stem
    try:
        code: int = args.func(args)
        return code
    except SchemeInvalid as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SchemeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationError as exc:
        print(f"error: simulation failed: {exc}", file=sys.stderr)
        return EXIT_RUN_FAILED
    except OSError as exc:
        print(f"error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug of ours: still one line, never a traceback
        print(f"error: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_RUN_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
