"""The page as a child process of the platform (``armcontrol platform … --ui``).

The page runs in a process of its own, attached to the platform's control socket, so that
nothing it does (serving browsers, encoding scene updates, polling) runs in the interpreter of
the servo loop::

    page = start_page(sock.url, config=config_path)   # after the control socket has started
    print(f"page {page.url}")
    ...
    page.stop()                                        # at shutdown
"""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
from urllib.parse import urlparse


class PageProcess:
    """A running ``armcontrol ui --attach`` child: its :attr:`url`; :meth:`stop` ends it."""

    def __init__(self, argv: list[str], timeout: float):
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True)  # fmt: skip
        self.url: str | None = None
        self.lines: list[str] = []
        self._ready = threading.Event()
        self._reader = threading.Thread(target=self._read, name="ui-page-output", daemon=True)
        self._reader.start()
        if not self._ready.wait(timeout) or self.url is None:
            self.stop()
            raise RuntimeError("the page did not start: " + " / ".join(self.lines[-5:]))

    def _read(self) -> None:
        assert self.proc.stdout is not None  # started with stdout=PIPE
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())
            if self.url is None and line.startswith("attached to") and " at http" in line:
                self.url = line.rsplit(" at ", 1)[1].strip()
                self._ready.set()
        self._ready.set()  # ended: whoever waits stops waiting

    def stop(self, timeout: float = 5.0) -> int | None:
        """SIGTERM, then SIGKILL after ``timeout`` seconds; the exit status."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout)
        self._reader.join(timeout=2.0)
        return self.proc.returncode


def start_page(socket_url: str, *, host: str = "127.0.0.1", port: int = 8080,
               config: str | None = None, timeout: float = 120.0,
               extra: list[str] | None = None) -> PageProcess:  # fmt: skip
    """Start the page attached to the control socket at ``socket_url`` (``http://h:p``).

    The token is *not* passed: the page is read-only until the token printed at the
    platform's start is typed into it.
    """
    u = urlparse(socket_url)
    argv = [sys.executable, "-m", "armcontrol", "ui", "--attach", f"{u.hostname}:{u.port}",
            "--host", host, "--port", str(port)]  # fmt: skip
    if config:
        argv += ["--config", str(config)]
    argv += list(extra or [])
    return PageProcess(argv, timeout)


__all__ = ["PageProcess", "start_page"]
