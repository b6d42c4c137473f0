"""The meshcat server process and a client window that never waits forever.

* :class:`MeshcatServer` starts meshcat's ZMQ/WebSocket bridge in a child process whose
  web server binds **127.0.0.1** unless asked otherwise (``host=``, or the environment
  variable ``MMDYN_MESHCAT_HOST``), and which exits with its parent.  A host this machine
  cannot listen on is refused first (:func:`check_host`) with one
  :class:`~mmdyn.exceptions.AddressError`, instead of the server trying port after port.
* :class:`ServerWindow` is the client side used by ``meshcat.Visualizer(window=...)``:
  meshcat's own ``ViewerWindow`` waits without limit for the server's reply to every
  command; this one gives up after ``timeout`` seconds with a :class:`ServerTimeout`, and
  can pipeline commands without waiting at all (``asynchronous``).  Commands never wait
  for a browser: the server answers at once and forwards them to the browsers that are
  connected, if any.
"""

from __future__ import annotations

import atexit
import os
import selectors
import socket
import subprocess
import sys
import tempfile
import time
import webbrowser
from pathlib import Path
from typing import Any

from ..exceptions import AddressError, MmdynError
from .deps import require_meshcat

__all__ = ["MeshcatServer", "ServerWindow", "ServerTimeout", "DEFAULT_HOST", "open_browser", "check_host"]

#: The address the web server binds when nobody asks for another.
DEFAULT_HOST = "127.0.0.1"
_SCRIPT = Path(__file__).with_name("_meshcat_server.py")


def check_host(host: str) -> str:
    """Raise :class:`~mmdyn.exceptions.AddressError` unless this machine can listen on
    ``host`` (a name or address: a free port is bound there and released); returns it."""
    fix = (
        "give an address of this machine: 127.0.0.1 (the default, this machine only), 0.0.0.0 (every "
        "interface) or one of its network addresses"
    )
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError) as exc:
        raise AddressError(f"--host {host!r}: not a known host name or address ({exc}); {fix}") from None
    err: OSError | None = None
    for family, kind, proto, _, addr in infos:
        try:
            with socket.socket(family, kind, proto) as s:
                s.bind(addr)
            return host
        except OSError as exc:
            err = exc
    raise AddressError(f"--host {host!r}: cannot listen there ({err.strerror if err else 'no address'}); {fix}")


class ServerTimeout(MmdynError, TimeoutError):
    """The meshcat server did not answer in time (it is gone, or not at that address)."""


class MeshcatServer:
    """A meshcat server in a child process (killed by :meth:`shutdown` or at exit).

    Attributes: ``zmq_url`` (commands, always on 127.0.0.1), ``web_url`` (the page to open
    in a browser), ``host`` (the address the web server binds), ``process``.
    """

    zmq_url: str | None = None
    web_url: str | None = None

    def __init__(self, host: str | None = None, *, timeout: float = 30.0) -> None:
        require_meshcat()
        self.host = check_host(host or os.environ.get("MMDYN_MESHCAT_HOST") or DEFAULT_HOST)
        self._log = tempfile.TemporaryFile()
        cmd = [sys.executable, "-u", str(_SCRIPT), "--host", self.host, "--parent-pid", str(os.getpid())]
        self.process = subprocess.Popen(
            cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self._log, start_new_session=True
        )
        atexit.register(self.shutdown)
        try:
            lines = self._read_lines(2, timeout)
            self.zmq_url = _value(lines[0], "zmq_url")
            self.web_url = _value(lines[1], "web_url")
        except BaseException:
            self.shutdown()
            raise

    @property
    def pid(self) -> int:
        """The server process's id."""
        return self.process.pid

    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.poll() is None

    def _read_lines(self, n: int, timeout: float) -> list[str]:
        deadline = time.monotonic() + timeout
        buf = b""
        sel = selectors.DefaultSelector()
        sel.register(self.process.stdout, selectors.EVENT_READ)
        try:
            while buf.count(b"\n") < n:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise MmdynError(
                        f"the meshcat server did not start within {timeout:g} s: {self._log_text().strip()[-2000:]}"
                    )
                if not sel.select(timeout=min(left, 0.5)):
                    if self.process.poll() is not None:
                        break
                    continue
                chunk = os.read(self.process.stdout.fileno(), 4096)
                if not chunk:
                    break
                buf += chunk
        finally:
            sel.close()
        lines = buf.decode("utf-8", "replace").splitlines()
        if len(lines) < n:
            raise MmdynError(
                f"the meshcat server exited (status {self.process.poll()}): {self._log_text().strip()[-2000:]}"
            )
        return lines[:n]

    def _log_text(self) -> str:
        try:
            self._log.seek(0)
            return self._log.read().decode("utf-8", "replace")
        except (ValueError, OSError):
            return ""

    def shutdown(self) -> None:
        """Stop the server process (idempotent)."""
        atexit.unregister(self.shutdown)
        proc = self.process
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=3)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=3)
        if proc.stdout is not None:
            proc.stdout.close()
        self._log.close()

    def __repr__(self) -> str:
        state = "running" if self.alive() else "stopped"
        return f"MeshcatServer({self.web_url!r}, pid={self.process.pid}, {state})"


def _value(line: str, key: str) -> str:
    prefix = key + "="
    if not line.startswith(prefix):
        raise MmdynError(f"unexpected output from the meshcat server: {line!r}")
    return line[len(prefix) :].strip()


class ServerWindow:
    """Client of a meshcat server over ZeroMQ, with a timeout on every exchange.

    Implements what ``meshcat.Visualizer`` needs from a window (``send``, ``web_url``,
    ``open``, ``get_scene``, ``close``).  The socket is a DEALER talking to the server's
    REP socket, so commands can be *pipelined*: with ``asynchronous = True``, :meth:`send`
    only queues the command and returns; the server's acknowledgements are collected later
    by :meth:`collect` (non-blocking) or before the next synchronous exchange.  A
    synchronous exchange waits at most ``timeout`` seconds, then raises
    :class:`ServerTimeout` and replaces the socket (late answers are dropped with it).
    """

    def __init__(self, zmq_url: str, *, web_url: str | None = None, timeout: float = 15.0) -> None:
        mc = require_meshcat()
        import zmq

        self._zmq = zmq
        self._pack = mc.umsgpack.packb
        self.zmq_url = zmq_url
        self.timeout = float(timeout)
        self.asynchronous = False
        self.context = zmq.Context.instance()
        self.socket = None
        self.n_sent = 0  # scene commands sent (each is forwarded to every connected browser)
        self.pending = 0  # commands sent and not yet acknowledged
        self.pending_since = 0.0  # time.monotonic() of the oldest unacknowledged command
        self._connect()
        if web_url is None:
            web_url = self._request([b"url"]).decode("utf-8")
        self.web_url = web_url

    def _connect(self) -> None:
        zmq = self._zmq
        if self.socket is not None:
            self.socket.close(linger=0)
        sock = self.context.socket(zmq.DEALER)
        sock.setsockopt(zmq.LINGER, 0)
        sock.connect(self.zmq_url)
        self.socket = sock
        self.pending = 0

    def _timeout(self, what: str) -> ServerTimeout:
        self._connect()
        return ServerTimeout(
            f"no answer from the meshcat server at {self.zmq_url} within {self.timeout:g} s ({what}; "
            f"is it running? start one with `meshcat-server`, or let mmdyn start it: zmq_url=None)"
        )

    def _send(self, frames: list[bytes]) -> None:
        zmq = self._zmq
        try:
            self.socket.send_multipart([b"", *frames], flags=zmq.NOBLOCK)
        except zmq.Again:
            raise self._timeout("its queue is full") from None
        if self.pending == 0:
            self.pending_since = time.monotonic()
        self.pending += 1

    def _recv(self, timeout: float | None) -> bytes | None:
        """One acknowledgement (None if none arrives within ``timeout`` s; 0: do not wait)."""
        zmq = self._zmq
        ms = 0 if not timeout else max(1, int(timeout * 1000))
        if not self.socket.poll(ms, zmq.POLLIN):
            return None
        frames = self.socket.recv_multipart(flags=zmq.NOBLOCK)
        self.pending -= 1
        if self.pending:
            self.pending_since = time.monotonic()
        return frames[-1]

    def collect(self) -> int:
        """Take the acknowledgements that have arrived, without waiting; returns how many
        commands are still unacknowledged."""
        while self.pending and self._recv(0) is not None:
            pass
        return self.pending

    def drain(self) -> None:
        """Wait (at most ``timeout`` s per command) until every command is acknowledged."""
        while self.pending:
            if self._recv(self.timeout) is None:
                raise self._timeout("acknowledging earlier commands")

    def _request(self, frames: list[bytes]) -> bytes:
        self.drain()
        self._send(frames)
        reply = self._recv(self.timeout)
        if reply is None:
            raise self._timeout(frames[0].decode("utf-8", "replace"))
        return reply

    def send(self, command: Any) -> None:
        """Send one meshcat command to the server (waiting for its answer unless asynchronous)."""
        data = command.lower()
        frames = [data["type"].encode("utf-8"), data["path"].encode("utf-8"), self._pack(data)]
        self.n_sent += 1
        if self.asynchronous:
            self._send(frames)
        else:
            self._request(frames)

    def get_scene(self) -> str:
        """The server's static HTML of its current scene (``Visualizer.static_html()``)."""
        return self._request([b"get_scene"]).decode("utf-8")

    def open(self) -> ServerWindow:
        """Open the viewer page in a web browser."""
        open_browser(self.web_url)
        return self

    def close(self) -> None:
        """Close the connection to the server (the server keeps running)."""
        if self.socket is not None:
            self.socket.close(linger=0)
            self.socket = None


def open_browser(url: str) -> bool:
    """Open ``url`` in a graphical browser if this machine has a display; else say so.

    On Linux without ``DISPLAY``/``WAYLAND_DISPLAY`` nothing is started (Python's
    ``webbrowser`` would run a text browser in this terminal); the URL is printed instead.
    """
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print(f"mmdyn: no display here; open {url} in a browser", file=sys.stderr)
        return False
    try:
        return bool(webbrowser.open(url, new=2))
    except webbrowser.Error:
        print(f"mmdyn: cannot start a browser; open {url} yourself", file=sys.stderr)
        return False
