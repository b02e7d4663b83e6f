"""Fixtures of the page's tests: a result to replay, a viser server, headless Chromium.

The browser is the Debian ``chromium`` package (``.ci/install-browser`` installs it), driven by
Playwright pointed at that binary: nothing is downloaded at run time. Every server and browser
started here is stopped at teardown; every wait has a bound.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest
from uitools import Served, synthetic_result

#: Seconds a page test may take (a software-rendered page on two shared cores is slow); the
#: platform's 240 s alarm (tests/platform/conftest.py) is replaced by this one here.
TEST_BOUND = 600

CHROMIUM = os.environ.get("ARMCONTROL_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
#: Software WebGL (SwiftShader) in a headless browser without a GPU.
CHROMIUM_ARGS = ["--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--no-sandbox"]  # fmt: skip


@pytest.fixture
def test_bound() -> int:
    return TEST_BOUND


@pytest.fixture
def make_result():
    """:func:`uitools.synthetic_result`, for the tests."""
    return synthetic_result


@pytest.fixture
def viser_server():
    """A viser server on 127.0.0.1 and a free port, stopped at teardown."""
    from armcontrol.platform.ui.server import start_server

    server = start_server("127.0.0.1", 0)
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture
def browser():
    """Headless Chromium (the Debian package) through Playwright; closed at teardown."""
    if not Path(CHROMIUM).exists():
        pytest.fail(f"headless Chromium not found at {CHROMIUM}: run .ci/install-browser")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, timeout=120_000)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def serve():
    """``serve(argv, ready) -> Served``; every child is stopped at teardown."""
    started: list[Served] = []

    def start(args: list[str], ready: str, **kw) -> Served:
        s = Served([sys.executable, "-m", "armcontrol", *args], ready, **kw)
        started.append(s)
        return s

    try:
        yield start
    finally:
        for s in started:
            s.stop()
