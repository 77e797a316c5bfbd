"""The CLI as a user meets it: real subprocesses, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.core.conftest import scheme
from vsdyn.examples import example_names


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vsdyn", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize("name", example_names())
def test_simulate_each_example_writes_results(name: str, tmp_path: Path) -> None:
    out = tmp_path / f"{name}.csv"
    p = run("simulate", name, "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert f"results written to {out}" in p.stdout
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and any(h.startswith("omega.") for h in header)


def test_simulate_json_output_and_events(tmp_path: Path) -> None:
    out = tmp_path / "c3.json"
    p = run("simulate", "case3", "-o", str(out))
    assert p.returncode == 0
    assert "F2 unlock" in p.stdout and "F1 lock" in p.stdout
    data = json.loads(out.read_text())
    assert [e["device"] for e in data["events"]] == ["F2", "F1"]


def test_srm_prints_tables_and_json() -> None:
    p = run("srm", "case3")
    assert p.returncode == 0
    assert "F1 (friction)" in p.stdout and "a_ik" in p.stdout
    data = json.loads(run("srm", "case3", "--json").stdout)
    assert data["devices"] == ["F1", "F2", "D", "E"]
    # a negative precision was an internal error (ValueError), exit code 1
    p = run("srm", "case3", "--digits", "-3")
    assert p.returncode == 2 and "--digits: must be 1 to 17 (got -3)" in p.stderr
    assert "1.5" in run("srm", "case1", "--digits", "17").stdout  # a_ik = 1/J1 + 1/J2


def test_examples_list_and_write(tmp_path: Path) -> None:
    p = run("examples")
    assert "case3" in p.stdout and "oscillator" in p.stdout
    out = tmp_path / "x.json"
    assert run("examples", "oscillator", "-o", str(out)).returncode == 0
    assert json.loads(out.read_text())["format"] == "vsdyn.scheme/1"
    p = run("simulate", str(out), "-o", str(tmp_path / "x.csv"))
    assert p.returncode == 0


def _write(tmp_path: Path, data: object) -> str:
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    return str(path)


@pytest.mark.parametrize("command", ["simulate", "validate", "srm"])
def test_irregular_scheme_exit_2_one_line(command: str, tmp_path: Path) -> None:
    s = scheme(
        [{"id": "J1", "inertia": 1.0}, {"id": "J2", "inertia": 0.0}],
        [{"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 5.0}],
    )
    p = run(command, _write(tmp_path, s))
    assert p.returncode == 2
    first = [ln for ln in p.stderr.splitlines() + p.stdout.splitlines() if "J2" in ln][0]
    assert "masses[1].inertia" in first and "F1" in first
    assert "Traceback" not in p.stderr


@pytest.mark.parametrize(
    ("content", "words"),
    [("{not json", "not valid JSON"), ('{"masses": []}', "simulation"), ("[1, 2]", "JSON object")],
)
def test_bad_files_exit_2(content: str, words: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text(content)
    p = run("simulate", str(path))
    assert p.returncode == 2 and words in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_unknown_scheme_and_bad_output_suffix(tmp_path: Path) -> None:
    p = run("simulate", "nosuchthing")
    assert p.returncode == 2 and "no shipped example" in p.stderr
    p = run("simulate", "case1", "-o", str(tmp_path / "out.txt"))
    assert p.returncode == 2 and ".csv or .json" in p.stderr
    assert run("bogus").returncode == 2


def test_validate_clean_scheme_exit_0() -> None:
    p = run("validate", "case3")
    assert p.returncode == 0 and "valid" in p.stdout


def test_gears_prints_the_table() -> None:
    p = run("gears", "mzkt7922", "--input", "J4", "--output", "J9")
    assert p.returncode == 0
    assert "F1+F4" in p.stdout and "6.2308" in p.stdout and "locks output" in p.stdout
    p = run("gears", "mzkt7922", "--input", "J4", "--output", "J42")
    assert p.returncode == 2 and "J42" in p.stderr


def test_overrides_must_be_finite_numbers() -> None:
    # --t-end inf was an internal error (no output grid), exit code 1
    for value in ("inf", "nan", "1e400"):
        p = run("simulate", "case1", "--t-end", value)
        assert p.returncode == 2 and "--t-end: must be a finite number" in p.stderr, value


def test_simulate_mzkt_by_name(tmp_path: Path) -> None:
    p = run("simulate", "mzkt7922", "-o", str(tmp_path / "m.csv"))
    assert p.returncode == 0 and "F1 unlock" in p.stdout and "F2 lock" in p.stdout


def test_schema_command_prints_the_json_schema() -> None:
    p = run("schema")
    assert p.returncode == 0
    schema = json.loads(p.stdout)
    assert schema["title"] == "vsdyn.scheme/1" and "devices" in schema["properties"]


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"devices": [{"id": "J1", "kind": "shaft", "links": ["J1", "J2"]}]}, "duplicate id 'J1'"),
        ({"devices": [{"id": "S", "kind": "shaft", "links": ["J1"]}]}, "shaft S needs 2 links"),
        (
            {
                "devices": [
                    {"id": "S1", "kind": "shaft", "links": ["J1", "J2"]},
                    {"id": "S2", "kind": "shaft", "links": ["J1", "J2"]},
                ]
            },
            "rigid devices S1, S2 are redundant",
        ),
        ({"simulation": {"t_end": -1.0}}, "simulation.t_end: t_end must be > 0"),
        # t_end / max_step divided by zero (ZeroDivisionError, exit 1)
        ({"simulation": {"t_end": 1.0, "max_step": 0.0}}, "simulation.max_step: max_step must"),
    ],
)
def test_validation_rules_through_the_cli(
    change: dict[str, object], words: str, tmp_path: Path
) -> None:
    s = scheme([{"id": "J1", "inertia": 1.0}, {"id": "J2", "inertia": 1.0}]) | change
    p = run("validate", _write(tmp_path, s))
    assert p.returncode == 2 and words in p.stdout
    p = run("simulate", _write(tmp_path, s))
    assert p.returncode == 2 and words in p.stderr and "Traceback" not in p.stderr


def test_simulate_reports_triggers_and_clutch_temperatures(tmp_path: Path) -> None:
    out = tmp_path / "heat.json"
    p = run("simulate", "clutch_heat", "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert "F1 trigger" in p.stdout and "F1 lock" in p.stdout
    data = json.loads(out.read_text())
    peak = data["summary"]["friction"]["F1"]["peak_temperature"]
    assert peak == max(data["series"]["temperature.F1"])
    assert f"peak temperature {peak:.6g} K" in p.stdout
    assert data["summary"]["friction"]["BF"]["peak_temperature"] is None


def test_a_trigger_on_an_unknown_series_is_exit_code_2(tmp_path: Path) -> None:
    data = json.loads(
        (Path(__file__).parents[2] / "backend/vsdyn/examples/clutch_heat.json").read_text()
    )
    data["devices"][0]["trigger"] = {"series": "omega.NOPE", "above": 1.0}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    p = run("simulate", str(path))
    assert p.returncode == 2
    assert "devices[0].trigger.series" in p.stderr and "omega.NOPE" in p.stderr
    assert "Traceback" not in p.stderr
