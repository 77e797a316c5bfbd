"""`vsdyn sweep` as a user meets it: a real subprocess, the CSV, exit codes, one-line errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from tests.core.conftest import scheme, torque


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vsdyn", *args], capture_output=True, text=True, timeout=300
    )


def study(tmp_path: Path, **kw: Any) -> Path:
    doc = {
        "format": "vsdyn.study/1",
        "name": "torque",
        "scheme": scheme(
            [{"id": "J1", "inertia": 2.0, "omega0": 1.0}], [], [torque("T", "J1", 1.0)]
        ),
        "parameters": [{"ref": "T.torque", "values": [0.0, 2.0, 4.0]}],
        "figures": [{"kind": "final_speed", "mass": "J1"}],
        **kw,
    }
    path = tmp_path / "study.json"
    path.write_text(json.dumps(doc))
    return path


def test_sweep_writes_the_table(tmp_path: Path) -> None:
    out = tmp_path / "results.csv"
    p = run("sweep", str(study(tmp_path)), "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert "3 runs (0 failed)" in p.stdout and str(out) in p.stdout
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["index", "T.torque", "final_speed.J1", "error"]
    # w(1) = w0 + T t / J = 1 + T / 2
    for i, row in enumerate(rows[1:]):
        assert int(row[0]) == i and row[3] == ""
        assert abs(float(row[2]) - (1 + float(row[1]) / 2)) < 1e-12


def test_sweep_json_output(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    assert run("sweep", str(study(tmp_path)), "-o", str(out)).returncode == 0
    data = json.loads(out.read_text())
    assert data["columns"] == ["T.torque", "final_speed.J1"] and len(data["rows"]) == 3


def test_bad_input_exits_2_with_one_line(tmp_path: Path) -> None:
    bad = study(tmp_path, parameters=[{"ref": "T.grip", "values": [1.0]}])
    p = run("sweep", str(bad), "-o", str(tmp_path / "r.csv"))
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0
    assert "parameters[0].ref: 'T.grip'" in p.stderr and "Traceback" not in p.stderr
    (tmp_path / "x.json").write_text("{nope")
    p = run("sweep", str(tmp_path / "x.json"))
    assert p.returncode == 2 and "not valid JSON" in p.stderr
    p = run("sweep", str(study(tmp_path)), "-o", str(tmp_path / "r.txt"))
    assert p.returncode == 2 and "must end in .csv or .json" in p.stderr


def test_unreachable_scheduler_exits_2(tmp_path: Path) -> None:
    p = run("sweep", str(study(tmp_path)), "-o", str(tmp_path / "r.csv"), "--scheduler",
            "tcp://127.0.0.1:9")  # fmt: skip
    assert p.returncode == 2
    assert "--scheduler: cannot reach the Dask scheduler tcp://127.0.0.1:9" in p.stderr


def test_a_failed_variant_exits_1_and_the_rest_is_written(tmp_path: Path) -> None:
    # output_interval 2 > t_end 1 breaks a rule of two fields: checked per variant
    path = study(tmp_path, parameters=[{"ref": "simulation.output_interval", "values": [0.5, 2.0]}])
    out = tmp_path / "r.csv"
    p = run("sweep", str(path), "-o", str(out))
    assert p.returncode == 1
    assert "variant 1" in p.stderr and "output_interval must not exceed t_end" in p.stderr
    rows = list(csv.reader(out.open()))
    assert (
        abs(float(rows[1][2]) - 1.5) < 1e-12
        and rows[2][2] == ""
        and "output_interval" in rows[2][3]
    )


def test_the_progress_bar_counts_runs_on_stderr(capsys: Any) -> None:
    from vsdyn.cli import _StudyProgress

    bar = _StudyProgress()
    bar.enabled = True  # stderr is a terminal for a user; not under pytest
    bar(5, 20)
    bar(20, 20)
    bar.close()
    err = capsys.readouterr().err
    assert "[" + "#" * 7 + " " * 23 + "] 5 / 20 runs" in err  # 30 * 5 / 20 = 7.5 -> 7
    assert "[" + "#" * 30 + "] 20 / 20 runs" in err and err.endswith("\n")
