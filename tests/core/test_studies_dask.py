"""A study on a real dask.distributed cluster (a scheduler and two worker processes on the
loopback interface, started here) gives the same table as the local run."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import FrameType

import distributed  # installed by make (the 'cluster' extra): a missing install fails here
import pytest

import vsdyn

TIMEOUT = 240  # s: the whole test, cluster start included, can never hang


@pytest.fixture
def deadline() -> Iterator[None]:
    def fail(signum: int, frame: FrameType | None) -> None:
        raise TimeoutError(f"the Dask test took longer than {TIMEOUT} s")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(TIMEOUT)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_dask_cluster_gives_the_local_table(deadline: None, tmp_path: Path) -> None:
    study = {
        "format": "vsdyn.study/1",
        "name": "F2 capacity and ramp",
        "scheme": vsdyn.load_scheme("mzkt7922").to_dict(),
        "parameters": [
            {"ref": "F2.capacity", "low": 2500.0, "high": 4500.0},
            {"ref": "F2.engagement.table.2.0", "low": 1.5, "high": 1.9},
        ],
        "design": {"random": {"samples": 12, "seed": 3}},
        "figures": [
            {"kind": "shift_duration", "release": "F1", "apply": "F2"},
            {"kind": "peak_torque", "device": "E3"},
            {"kind": "friction_work", "device": "F2"},
            {"kind": "energy_residual"},
        ],
    }
    local = vsdyn.sweep(study, workers=1)
    path = tmp_path / "study.json"
    path.write_text(json.dumps(study))
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        memory_limit="1GiB",
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        with distributed.Client(cluster.scheduler_address, timeout="10s") as client:
            client.wait_for_workers(2, timeout=120)
        done: list[int] = []
        remote = vsdyn.sweep(
            study, scheduler=cluster.scheduler_address, progress=lambda d, t: done.append(d)
        )
        # the command line with --scheduler, against the same cluster
        out = tmp_path / "remote.csv"
        p = subprocess.run(
            [sys.executable, "-m", "vsdyn", "sweep", str(path), "-o", str(out),
             "--scheduler", cluster.scheduler_address],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert p.returncode == 0, p.stderr
        with distributed.Client(cluster.scheduler_address, timeout="10s") as client:
            workers = client.scheduler_info(n_workers=-1)["workers"]
            assert len(workers) == 2
            # both workers ran a share of the chunks
            ran = client.run(
                lambda: len(__import__("vsdyn.studies.execute").studies.execute._BATCHES)
            )
            assert sorted(ran.values()) == [1, 1]
    assert local.failed == remote.failed == []
    assert remote.rows == local.rows  # the same numbers, bit for bit
    assert done[-1] == 12
    assert out.read_bytes() == local.csv_text().encode()
