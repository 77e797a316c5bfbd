"""Shared by every test folder."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session", autouse=True)
def compiled_kernel() -> None:
    """Compile the numba kernel once, in this process, before any test: its disk cache then
    serves the subprocesses (CLI, server, workers). On a fresh clone the cache is cold and a
    compile takes 1–2 min on a busy machine, which a subprocess's time limit (a hang guard)
    would otherwise have to absorb — a CLI test timed out that way once. A run with lock
    and unlock events calls every compiled entry point (the same as the service's warm-up)."""
    import vsdyn
    from vsdyn.examples import load_example

    vsdyn.simulate(load_example("case3"))
