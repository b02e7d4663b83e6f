"""Fixtures of the platform tests: robot servers killed at teardown, and a bound on every test.

No test here may hang: each wait in the code under test has its own timeout, and this file
adds an alarm that fails any test still running after ``TEST_BOUND`` seconds.
"""

from __future__ import annotations

import signal

import pytest

from armcontrol.platform.robot_server import RobotProcess, start_robot_server

#: Seconds a platform test may take, compiling included (SIGALRM fails it after that).
TEST_BOUND = 240


class TestTooLong(Exception):
    """A platform test ran past TEST_BOUND."""


@pytest.fixture
def test_bound() -> int:
    """The alarm of this folder's tests, in seconds (a subfolder's conftest may override it)."""
    return TEST_BOUND


@pytest.fixture(autouse=True)
def _bounded(test_bound):
    def fail(*_):
        raise TestTooLong(f"the test ran for more than {test_bound} s")

    previous = signal.signal(signal.SIGALRM, fail)
    signal.alarm(test_bound)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture
def start_server():
    """``start_server(**options) -> RobotProcess``; every server started is killed at teardown."""
    started: list[RobotProcess] = []

    def start(**options) -> RobotProcess:
        options.setdefault("startup_timeout", 180.0)
        server = start_robot_server(**options)
        started.append(server)
        return server

    try:
        yield start
    finally:
        for server in started:
            server.terminate(timeout=3.0)  # SIGKILL if it has not ended by then
