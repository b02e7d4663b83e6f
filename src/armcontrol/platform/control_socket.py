"""The control socket: status, commands, gains and recent signals over HTTP + JSON.

Bound to 127.0.0.1 by default; a non-loopback address is refused unless ``allow_remote`` is
set. Every request that can move the arm or change a gain (a command marked ``moves``, the
start of a ``--wait`` run) must carry the token printed at start, in the header
``Authorization: Bearer <token>`` (or ``X-Armcontrol-Token``); status and the other read-only
requests need none, and neither does the e-stop: stopping is every client's right.

==========================  ======  ======================================================
path                        method  answer
==========================  ======  ======================================================
``/status``                 GET     every object's status and the platform's
``/objects``                GET     every object with its class and its commands (arguments,
                                    their kinds and defaults, whether a token is needed)
``/gains?object=NAME``      GET     the controller table of a manipulator
``/signals?object=NAME``    GET     the servo rows logged since ``since`` (default: the last
``&since=K&max=M``                  ``max``, 200): ``{"fields", "first", "next", "rows"}``,
``&fields=q,torque``                rows as lists in the order of ``fields``; poll with
``&stride=S&format=b64``            ``since = next``. ``fields``: only those signals (``t``
                                    first); ``stride``: only rows whose index is a multiple
                                    of S; ``format=b64``: the rows as base64 float64 bytes
                                    (:mod:`~armcontrol.platform.signal_rows`)
``/stream?object=NAME``     GET     server-sent events: a ``rows`` event (the /signals
``&rate=R`` and the above           payload of the rows since the last one) ``rate`` times a
                                    second (default 20), from the newest row on (or
                                    ``since``); a comment every 2 s when there is nothing new
``/events?since=N``         GET     the events after event number N
``/command``                POST    ``{"object", "command", "args"}``: the command's result,
                                    or an error naming what was refused and why
``/estop``                  POST    e-stop every manipulator (no token)
``/start``                  POST    let a ``--wait`` run start (token)
==========================  ======  ======================================================

Errors answer with a JSON ``{"error": "..."}`` and status 400 (bad request, refused command),
401 (no or a wrong token), 404 (unknown path or object). The browser front end (issue 14)
is a client of exactly these requests.

**Cost.** The socket serves from threads of the platform's process, under the interpreter lock
the servo loop also needs, so every answer is made cheaply and in pieces: rows are copied out
of the ring with one numpy index, encoded by :mod:`~armcontrol.platform.signal_rows` (one
``tolist``/``json.dumps`` per few rows, or base64 of the bytes), the other answers with one
``json.dumps`` of data that is already JSON-ready (a slower walk only when a value is not).
``benchmarks/bench_ui.py`` measures what a page costs the loop.
"""

from __future__ import annotations

import hmac
import ipaddress
import json
import math
import secrets
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlparse

import numpy as np

from . import signal_rows
from .objects import CommandError

#: The most rows one /signals answer or one stream event carries.
MAX_ROWS = 5000


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only the local machine."""
    if host in ("localhost",):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


def encode_json(payload) -> bytes:
    """The JSON of ``payload``: one ``json.dumps`` when it is JSON-ready (NaN refused), else
    through :func:`_jsonable` (NaN and ±inf as null, numpy values as numbers)."""
    if isinstance(payload, dict) and any(
        isinstance(v, signal_rows.RawJSON) for v in payload.values()
    ):
        return signal_rows.dumps(payload)
    try:
        return json.dumps(payload, default=_default, allow_nan=False).encode()
    except ValueError:  # a NaN somewhere
        return json.dumps(_jsonable(payload), default=str).encode()


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class ControlSocket:
    """The HTTP control socket of one platform (an :class:`~armcontrol.platform.manager.
    ObjectManager`), served from a thread.

    Parameters
    ----------
    manager : ObjectManager
    host, port : where to listen (port 0: any free port; :attr:`url` says which).
    allow_remote : bool
        Allow a non-loopback ``host`` (commands still need the token).
    token : str, optional
        Default: a fresh random token (:attr:`token`).
    """

    def __init__(
        self,
        manager,
        host: str = "127.0.0.1",
        port: int = 0,
        *,
        allow_remote: bool = False,
        token: str | None = None,
    ):
        if not allow_remote and not is_loopback(host):
            raise ValueError(
                f"refusing to bind the control socket to {host!r}: it is not a loopback address "
                "(set allow_remote to accept commands from other machines)"
            )
        self.manager = manager
        self.token = token or secrets.token_urlsafe(16)
        from .manipulator import Manipulator

        self.priority = min([a.helper_priority for a in manager.of(Manipulator)] or [0])
        self.start_event = threading.Event()
        self.closing = threading.Event()  # ends the streams
        self.streams = 0
        #: CPU time [s] the request threads have spent (a stream's when it ends), and requests.
        self.cpu = 0.0
        self.requests = 0
        self._count_lock = threading.Lock()
        handler = _make_handler(self)
        self.server = ThreadingHTTPServer((host, int(port)), handler)
        self.server.daemon_threads = True
        bound_host, bound_port = self.server.server_address[:2]
        self.host, self.port = str(bound_host), int(bound_port)
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def start(self) -> ControlSocket:
        self._thread = threading.Thread(
            target=self.server.serve_forever,
            kwargs={"poll_interval": 0.1},
            name="control-socket",
            daemon=True,
        )
        self._thread.start()
        return self

    def close(self) -> None:
        self.closing.set()
        if self._thread is not None:  # shutdown() waits for serve_forever: only if it runs
            self.server.shutdown()
        self.server.server_close()
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    # --- the requests ---------------------------------------------------------------------------
    def authorised(self, headers) -> bool:
        given = headers.get("X-Armcontrol-Token") or ""
        auth = headers.get("Authorization") or ""
        if auth.startswith("Bearer "):
            given = auth[7:].strip()
        return bool(given) and hmac.compare_digest(given.encode(), self.token.encode())

    def objects(self) -> dict:
        return {
            name: {
                "class": o.class_name,
                "state": o.state.value,
                "commands": [c.describe() for c in o.commands.values()],
            }
            for name, o in list(self.manager.objects.items())
        }

    def _arm(self, name: str | None):
        from .manipulator import Manipulator

        arms = self.manager.of(Manipulator)
        if not arms:
            raise LookupError("the platform has no manipulator")
        if name is None:
            return arms[0]
        for a in arms:
            if a.name == name:
                return a
        raise LookupError(f"no manipulator {name!r}; manipulators: {[a.name for a in arms]}")

    def signals(
        self,
        name: str | None,
        since: int | None,
        limit: int,
        fields: list[str] | None = None,
        stride: int = 1,
        encoding: str = "json",
    ) -> dict:
        """The rows of arm ``name`` from ``since`` on (default: the last ``limit``), at most
        ``limit``; only ``fields`` (``t`` first), every ``stride``-th row, encoded as
        ``encoding`` (:mod:`~armcontrol.platform.signal_rows`)."""
        if encoding not in signal_rows.ENCODINGS:
            raise ValueError(f"format must be one of {', '.join(signal_rows.ENCODINGS)}")
        if stride < 1:
            raise ValueError(f"stride must be a whole number >= 1, got {stride}")
        arm = self._arm(name)
        loop = arm.loop
        if loop is None:
            return {"object": arm.name, "fields": [], "first": 0, "next": 0, "rows": []}
        ring = loop.log
        cols, out_fields = signal_rows.select(ring.fields, fields)
        if since is None:
            since = max(0, ring.count - limit * stride)
        first, rows = ring.read(int(since), limit=limit * stride)
        block = signal_rows.take(rows, first, cols, stride)
        return {
            "object": arm.name,
            "period": loop.T,
            "fields": out_fields,
            "first": first,
            "next": first + rows.shape[0],
            "stride": stride,
            **signal_rows.encode(block, encoding),
        }

    def events(self, since: int) -> dict:
        evs = [e for e in list(self.manager.events) if e["n"] > since]
        return {"events": evs, "next": self.manager.event_count}

    def command(self, body: dict, authorised: bool) -> tuple[int, dict]:
        if not isinstance(body, dict):
            return 400, {"error": "the body must be a JSON object {object, command, args}"}
        name, cmd = body.get("object"), body.get("command")
        args = body.get("args") or {}
        if name not in self.manager.objects:
            return 404, {"error": f"no object {name!r}; objects: {list(self.manager.objects)}"}
        obj = self.manager.objects[name]
        if cmd not in obj.commands:
            return 400, {
                "error": f"{name} has no command {cmd!r}; its commands: {list(obj.commands)}"
            }
        if obj.commands[cmd].moves and not authorised:
            return 401, {
                "error": f"{name}.{cmd} moves the arm or changes a gain: it needs the "
                "token printed at start (Authorization: Bearer <token>)"
            }
        if not isinstance(args, dict):
            return 400, {"error": "args must be a JSON object"}
        try:
            result = obj.call(cmd, args)
        except CommandError as exc:
            return 400, {"error": str(exc)}
        except Exception as exc:  # a command's own failure: say it, never kill the server
            return 400, {"error": f"{name}.{cmd} failed: {type(exc).__name__}: {exc}"}
        return 200, {"ok": True, "result": _jsonable(result)}

    def estop(self, reason: str) -> dict:
        from .manipulator import Manipulator

        arms = self.manager.of(Manipulator)
        for a in arms:
            a.estop(reason)
        self.manager.event("estop", f"e-stop from the control socket: {reason}", source="socket")
        return {"ok": True, "stopped": [a.name for a in arms]}


def _block_options(q: dict) -> dict:
    fields = [f for f in q.get("fields", "").split(",") if f] or None
    return {
        "fields": fields,
        "stride": int(q.get("stride", 1)),
        "encoding": q.get("format", "json"),
    }


def _make_handler(sock: ControlSocket):
    class Handler(BaseHTTPRequestHandler):
        server_version = "armcontrol-platform"

        def log_message(self, format, *args):  # quiet: the platform has its own events
            return

        def handle(self):
            from .loop import boost_thread

            boost_thread(sock.priority)
            t0 = time.thread_time()
            try:
                super().handle()
            finally:
                with sock._count_lock:
                    sock.cpu += time.thread_time() - t0
                    sock.requests += 1

        def _send(self, code: int, payload: dict) -> None:
            data = encode_json(payload)
            self.send_response(code)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(data)

        def _query(self):
            url = urlparse(self.path)
            return url.path, {k: v[-1] for k, v in parse_qs(url.query).items()}

        def do_GET(self):
            path, q = self._query()
            try:
                if path == "/status":
                    return self._send(200, sock.manager.status())
                if path == "/objects":
                    return self._send(200, sock.objects())
                if path == "/gains":
                    arm = sock._arm(q.get("object"))
                    return self._send(200, arm.call("gains"))
                if path == "/signals":
                    since = int(q["since"]) if "since" in q else None
                    limit = max(1, min(int(q.get("max", 200)), MAX_ROWS))
                    return self._send(200, sock.signals(q.get("object"), since, limit,
                                                        **_block_options(q)))  # fmt: skip
                if path == "/stream":
                    return self._stream(q)
                if path == "/events":
                    return self._send(200, sock.events(int(q.get("since", 0))))
            except LookupError as exc:
                return self._send(404, {"error": str(exc)})
            except ValueError as exc:
                return self._send(400, {"error": f"bad query: {exc}"})
            return self._send(404, {"error": f"no such path {path!r}"})

        def _stream(self, q: dict) -> None:
            """Server-sent events of the rows as they are logged (module docstring)."""
            name = q.get("object")
            opts = _block_options(q)
            rate = float(q.get("rate", 20.0))
            if not (math.isfinite(rate) and 0.1 <= rate <= 200.0):
                raise ValueError(f"rate must be 0.1 … 200 events a second, got {rate}")
            since = int(q["since"]) if "since" in q else None
            sock.signals(name, 0, 1, **opts)  # refuses a bad object or field before streaming
            self.send_response(200)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            sock.streams += 1
            try:
                quiet = time.monotonic()
                while not sock.closing.is_set():
                    arm = sock._arm(name)
                    if since is None and arm.loop is not None:
                        since = arm.loop.log.count  # from the newest row on
                    if since is not None and arm.loop is not None and arm.loop.log.count > since:
                        payload = sock.signals(name, since, MAX_ROWS, **opts)
                        since = payload["next"]
                        self.wfile.write(b"event: rows\ndata: " + encode_json(payload) + b"\n\n")
                        self.wfile.flush()
                        quiet = time.monotonic()
                    elif time.monotonic() - quiet > 2.0:
                        self.wfile.write(b": nothing new\n\n")
                        self.wfile.flush()
                        quiet = time.monotonic()
                    if sock.closing.wait(1.0 / rate):
                        break
            except (BrokenPipeError, ConnectionResetError, OSError):
                pass  # the client went away
            finally:
                sock.streams -= 1
            self.close_connection = True

        def do_POST(self):
            path, _ = self._query()
            length = int(self.headers.get("Content-Length") or 0)
            if length > 1 << 20:
                return self._send(400, {"error": "request too large"})
            raw = self.rfile.read(length) if length else b"{}"
            try:
                body = json.loads(raw or b"{}")
            except ValueError:
                return self._send(400, {"error": "the body is not JSON"})
            ok = sock.authorised(self.headers)
            if path == "/command":
                code, payload = sock.command(body, ok)
                return self._send(code, payload)
            if path == "/estop":
                reason = body.get("reason", "e-stop") if isinstance(body, dict) else "e-stop"
                return self._send(200, sock.estop(str(reason)))
            if path == "/start":
                if not ok:
                    return self._send(401, {"error": "starting needs the token"})
                sock.start_event.set()
                return self._send(200, {"ok": True})
            return self._send(404, {"error": f"no such path {path!r}"})

    return Handler


class Client:
    """A small client of the control socket (tests, scripts): ``Client(url, token)``."""

    def __init__(self, url: str, token: str | None = None, timeout: float = 5.0):
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout

    def _request(self, method: str, path: str, body=None, token: bool = True):
        import urllib.error
        import urllib.request

        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        if token and self.token:
            req.add_header("Authorization", f"Bearer {self.token}")
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as exc:
            return exc.code, json.loads(exc.read() or b"{}")

    def get(self, path: str):
        return self._request("GET", path)

    def command(self, obj: str, command: str, token: bool = True, **args):
        return self._request(
            "POST", "/command", {"object": obj, "command": command, "args": args}, token
        )

    def estop(self, reason: str = "e-stop"):
        return self._request("POST", "/estop", {"reason": reason}, token=False)

    def stream(self, path: str, timeout: float | None = None):
        """The server-sent events of ``path`` (``/stream?…``): yields (event, payload) as they
        come; ends when the server closes the stream. Raises HTTPError for a refused one."""
        import urllib.request

        req = urllib.request.Request(self.url + path, method="GET")
        with urllib.request.urlopen(req, timeout=timeout or self.timeout) as r:
            yield from server_sent_events(r)


def server_sent_events(stream, stop: threading.Event | None = None):
    """(event, JSON payload) of each server-sent event read from ``stream`` (lines of bytes),
    until it ends or ``stop`` is set."""
    event, data = "message", list[str]()
    for raw in stream:
        if stop is not None and stop.is_set():
            return
        line = raw.decode().rstrip("\r\n")
        if not line:
            if data:
                yield event, json.loads("\n".join(data))
            event, data = "message", []
        elif line.startswith("event:"):
            event = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].lstrip())


__all__ = ["Client", "ControlSocket", "encode_json", "is_loopback", "server_sent_events"]
