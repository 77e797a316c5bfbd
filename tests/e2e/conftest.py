"""End-to-end fixtures: the real server (``python -m vsdyn.api`` serving frontend/dist) and the
Debian Chromium, headless. Nothing here skips: a missing browser or build is a test failure."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import expect

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "frontend" / "dist"
CHROMIUM = os.environ.get("VSDYN_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SHOTS = Path(os.environ.get("VSDYN_E2E_SHOTS", ROOT / "test-results" / "e2e"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict[str, Any]) -> dict[str, Any]:
    if not Path(CHROMIUM).is_file():
        pytest.fail(
            f"{CHROMIUM} is missing: install it with "
            "`apt-get update && apt-get install -y chromium` "
            "(scripts/e2e.sh does); the end-to-end tests never skip",
            pytrace=False,
        )
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args: dict[str, Any]) -> dict[str, Any]:
    return {**browser_context_args, "viewport": {"width": 1500, "height": 950}}


@pytest.fixture(scope="session", autouse=True)
def delete_output_dir() -> None:
    """pytest-playwright wipes its --output folder (test-results/) at start; our screenshots live
    there, one folder per test, so keep the folder and only clear our own screenshots once."""
    if SHOTS.exists():
        for png in SHOTS.glob("*/*.png"):
            png.unlink()


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """Start the API with the built frontend on a free port of 127.0.0.1; yield its URL."""
    if not (DIST / "index.html").is_file():
        pytest.fail(f"{DIST}/index.html is missing: run `npm run build` first", pytrace=False)
    if "VSDYN_E2E_BACKEND" not in os.environ:
        # the solver's kernels into numba's cache on disk first: after an edit of a kernel
        # file the server's processes (its runs' and each check worker's) compiled them each
        # on their own, for minutes on this machine, and the first tests timed out
        import vsdyn
        from vsdyn.examples import load_example

        vsdyn.simulate(load_example("case3"))
    port = _free_port()
    data = tmp_path_factory.mktemp("server")
    env = {
        **os.environ,
        "VSDYN_HOST": "127.0.0.1",
        "VSDYN_PORT": str(port),
        "VSDYN_STATIC_DIR": str(DIST),
        "VSDYN_DB_PATH": str(data / "vsdyn.sqlite3"),
        # VSDYN_E2E_BACKEND: test another checkout of the backend (e.g. a clean export of HEAD)
        "PYTHONPATH": os.pathsep.join(
            [
                os.environ.get("VSDYN_E2E_BACKEND", str(ROOT / "backend")),
                os.environ.get("PYTHONPATH", ""),
            ]
        ),
    }
    log = open(data / "server.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(
        [sys.executable, "-m", "vsdyn.api"],
        cwd=data,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,  # its worker processes go with it (killpg below)
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    try:
        while True:
            if proc.poll() is not None:
                pytest.fail(
                    f"the server exited ({proc.returncode}): {(data / 'server.log').read_text()}"
                )
            try:
                with urllib.request.urlopen(url + "/api/examples", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(
                    f"the server did not answer in 90 s: {(data / 'server.log').read_text()}"
                )
            time.sleep(0.3)
        # ready when a check has been answered: the check workers start in the background,
        # and a first validation that waited on them took longer than an expect() (5 s)
        req = urllib.request.Request(
            url + "/api/validate",
            data=urllib.request.urlopen(url + "/api/examples/case3", timeout=10).read(),
            headers={"Content-Type": "application/json"},
        )
        with urllib.request.urlopen(req, timeout=120) as r:
            assert r.status == 200
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        with contextlib.suppress(ProcessLookupError):  # workers a killed server left behind
            os.killpg(proc.pid, signal.SIGKILL)
        log.close()


@pytest.fixture
def shot(request: pytest.FixtureRequest, page: Any) -> Callable[[str], Path]:
    """shot("01-step") saves a full-page screenshot under test-results/e2e/<test>/."""
    folder = SHOTS / re.sub(r"[^\w.-]+", "_", request.node.name)
    folder.mkdir(parents=True, exist_ok=True)

    def take(name: str) -> Path:
        path = folder / f"{name}.png"
        page.screenshot(path=str(path), full_page=True)
        return path

    return take


# a condition the page reaches in well under a second here can take several on this shared
# 2-core VM when its neighbours are busy (runs of the same e2e file took 23 s and 80 s): the
# assertions wait up to 20 s for it instead of Playwright's 5 s; a condition never reached
# still fails
expect.set_options(timeout=20_000)


@pytest.fixture(autouse=True)
def _no_page_errors(request: pytest.FixtureRequest) -> Iterator[None]:
    """Every uncaught error in the page fails the test that caused it."""
    page = request.getfixturevalue("page") if "page" in request.fixturenames else None
    yield
    if page is not None:
        errors = getattr(page.context, "errors", [])
        assert errors == [], f"errors in the page: {errors}"
