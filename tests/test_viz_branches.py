"""mmdyn.viz's less travelled branches, without a browser and (mostly) without a server.

Scenes are drawn into a :class:`~mmdyn.viz.recorder.RecordingWindow` (what would reach a
browser is read back from its commands); servers are stand-in scripts or fakes, and the
only sockets are ZeroMQ connections to 127.0.0.1 (nobody listening) and bind attempts
of :func:`~mmdyn.viz.server.check_host`.
"""

from __future__ import annotations

import importlib
import io
import os
import runpy
import signal
import subprocess
import sys
import textwrap
import time
import types
import warnings
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.cli import main
from mmdyn.exceptions import AddressError, DimensionError, InvalidStateError, MmdynError, UnsupportedOperationError

meshcat = pytest.importorskip("meshcat", reason="meshcat is not installed (pip install meshcat==0.3.2)")
PIL = pytest.importorskip("PIL.Image")

import umsgpack  # noqa: E402

from mmdyn.description.packages import PackageIndex  # noqa: E402
from mmdyn.viz.assets import MeshAssets, MeshRefusedError, clean_dae, clean_image, clean_obj, clean_stl  # noqa: E402
from mmdyn.viz.recorder import RecordingWindow  # noqa: E402
from mmdyn.viz.scene import RobotScene, Trace  # noqa: E402
from mmdyn.viz.server import ServerTimeout, ServerWindow  # noqa: E402

# the modules (``mmdyn.viz.view`` is also the name of a function the package exports)
assets, live, observer, poses, replay, scene, server, view, viz_cli = (
    importlib.import_module(f"mmdyn.viz.{m}")
    for m in ("assets", "live", "observer", "poses", "replay", "scene", "server", "view", "cli")
)

COLLADA = "http://www.collada.org/2005/11/COLLADASchema"
URL = "http://127.0.0.1:7000/static/"


# ---------------------------------------------------------------------------- helpers
def unpacked(window: RecordingWindow) -> list[dict]:
    return [umsgpack.unpackb(c) for c in window.commands()]


def objects(window: RecordingWindow) -> dict[str, dict]:
    return {c["path"]: c for c in unpacked(window) if c["type"] == "set_object"}


def transforms(window: RecordingWindow) -> dict[str, np.ndarray]:
    """path -> 4×4 transform recorded (meshcat sends the matrix column-major)."""
    return {
        c["path"]: np.asarray(c["matrix"], dtype=float).reshape(4, 4).T
        for c in unpacked(window)
        if c["type"] == "set_transform"
    }


def line_points(cmd: dict) -> np.ndarray:
    arr = cmd["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    return np.frombuffer(arr.data, dtype=np.float32).reshape(-1, 3)


class NoEE:
    """A robot seen without an end-effector frame (delegates everything else)."""

    ee_frame = None

    def __init__(self, robot) -> None:
        self._robot = robot

    def __getattr__(self, name):
        return getattr(self._robot, name)


class AckWindow(RecordingWindow):
    """A recording window with the pipelining interface of ServerWindow (acks on demand)."""

    web_url = URL

    def __init__(self, pending: int = 0, fail: bool = False) -> None:
        super().__init__()
        self.timeout = 15.0
        self.asynchronous = False
        self.pending = pending
        self.pending_since = time.monotonic()
        self.drained = 0
        self.fail = fail

    def send(self, command) -> None:
        if self.fail:
            raise ServerTimeout("no answer (test)")
        super().send(command)

    def collect(self) -> int:
        return self.pending

    def drain(self) -> None:
        self.drained += 1
        self.pending = 0

    def _timeout(self, what: str) -> ServerTimeout:
        return ServerTimeout(what)


class FakeLive:
    """Stands in for LiveViewer: a recording visualizer, a server that may have exited."""

    def __init__(self, window: RecordingWindow | None = None, alive: bool = True, **kw) -> None:
        self.window = window if window is not None else AckWindow()
        self.visualizer = meshcat.Visualizer(window=self.window)
        self.url = URL
        self._alive = alive
        self.opened = 0
        self.closed = 0
        self.kw = kw

    def alive(self) -> bool:
        return self._alive

    def open(self) -> bool:
        self.opened += 1
        return False

    def close(self) -> None:
        self.closed += 1


@pytest.fixture
def no_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


# ---------------------------------------------------------------------------- _meshcat_server
@pytest.fixture
def fake_bridge(monkeypatch):
    """Fake tornado and meshcat bridge modules for the server script (no sockets)."""
    rec = {"listen": [], "callbacks": [], "stopped": 0, "ran": 0}

    class App:
        def listen(self, port, address=None, **kw):
            rec["listen"].append((port, address))

    class ZMQWebSocketBridge:
        def __init__(self, host="127.0.0.1"):
            rec["bridge_host"] = host
            self.app = self.make_app()
            self.app.listen(7001)  # meshcat's own call: no address (every interface)
            self.zmq_url, self.fileserver_port = "tcp://127.0.0.1:6001", 7001

        def make_app(self):
            return App()

        def run(self):
            rec["ran"] += 1
            for cb in rec["callbacks"]:
                cb()

    class PeriodicCallback:
        def __init__(self, cb, ms):
            self.cb, self.ms = cb, ms

        def start(self):
            rec["callbacks"].append(self.cb)
            rec["period_ms"] = self.ms

    class Loop:
        def stop(self):
            rec["stopped"] += 1

    ioloop = types.ModuleType("tornado.ioloop")
    ioloop.PeriodicCallback = PeriodicCallback
    ioloop.IOLoop = types.SimpleNamespace(current=lambda: Loop())
    tornado = types.ModuleType("tornado")
    tornado.ioloop = ioloop
    zmqserver = types.ModuleType("meshcat.servers.zmqserver")
    zmqserver.ZMQWebSocketBridge = ZMQWebSocketBridge
    monkeypatch.setitem(sys.modules, "tornado", tornado)
    monkeypatch.setitem(sys.modules, "tornado.ioloop", ioloop)
    monkeypatch.setitem(sys.modules, "meshcat.servers.zmqserver", zmqserver)
    return rec


def test_server_script_url_host():
    import socket

    from mmdyn.viz._meshcat_server import _url_host

    assert _url_host("127.0.0.1") == "127.0.0.1"
    assert _url_host("::1") == "[::1]"  # an IPv6 address in a URL needs brackets
    assert _url_host("0.0.0.0") == _url_host("") == socket.gethostname()  # every interface: the host's name


def test_server_script_binds_the_web_port_to_its_host_and_follows_its_parent(fake_bridge, monkeypatch):
    from mmdyn.viz import _meshcat_server

    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)  # the script redirects stdout: restored after
    _meshcat_server.main(["--host", "::1", "--parent-pid", str(os.getppid())])
    assert out.getvalue().splitlines() == ["zmq_url=tcp://127.0.0.1:6001", "web_url=http://[::1]:7001/static/"]
    assert fake_bridge["bridge_host"] == "127.0.0.1"  # commands stay local
    assert fake_bridge["listen"] == [(7001, "::1")]  # listen(port) with no address bound to --host
    assert fake_bridge["period_ms"] == 500 and fake_bridge["ran"] == 1
    assert fake_bridge["stopped"] == 0  # the parent is still there
    # a parent that is gone (not this process's parent): the loop is stopped
    _meshcat_server.main(["--parent-pid", str(os.getppid() + 12345)])
    assert fake_bridge["stopped"] == 1


def test_server_script_as_main_without_a_parent(fake_bridge, monkeypatch):
    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    monkeypatch.setattr(sys, "argv", ["_meshcat_server.py"])
    runpy.run_path(str(server._SCRIPT), run_name="__main__")
    assert "web_url=http://127.0.0.1:7001/static/" in out.getvalue()
    assert fake_bridge["listen"] == [(7001, "127.0.0.1")] and fake_bridge["ran"] == 1
    assert "period_ms" not in fake_bridge  # no --parent-pid: no watch


# ---------------------------------------------------------------------------- check_host, browser
def test_check_host_refusals(monkeypatch):
    with pytest.raises(AddressError, match=r"not a known host name or address .*give an address of this machine"):
        server.check_host("x" * 64)  # an over-long label: refused by the IDNA codec, no lookup
    with pytest.raises(AddressError, match=r"--host '192\.0\.2\.1': cannot listen there \(.+\)"):
        server.check_host("192.0.2.1")  # TEST-NET-1: not an address of this machine
    monkeypatch.setattr(server.socket, "getaddrinfo", lambda *a, **k: [])
    with pytest.raises(AddressError, match=r"cannot listen there \(no address\)"):
        server.check_host("localhost")


def test_open_browser_without_a_display_prints_the_url(no_display, monkeypatch, capsys):
    monkeypatch.setattr(server.sys, "platform", "linux")
    monkeypatch.setattr(server.webbrowser, "open", lambda *a, **k: pytest.fail("no browser without a display"))
    assert server.open_browser(URL) is False
    assert f"no display here; open {URL} in a browser" in capsys.readouterr().err


def test_open_browser_with_a_display(monkeypatch, capsys):
    monkeypatch.setenv("DISPLAY", ":0")
    calls = []
    monkeypatch.setattr(server.webbrowser, "open", lambda url, new=0: calls.append((url, new)) or True)
    assert server.open_browser(URL) is True
    assert calls == [(URL, 2)]  # a new tab

    def broken(url, new=0):
        raise server.webbrowser.Error("no runnable browser")

    monkeypatch.setattr(server.webbrowser, "open", broken)
    assert server.open_browser(URL) is False
    assert f"cannot start a browser; open {URL} yourself" in capsys.readouterr().err


# ---------------------------------------------------------------------------- MeshcatServer
@pytest.fixture
def fake_server(tmp_path, monkeypatch):
    """Point MeshcatServer at a stand-in script; returns a function writing its body."""

    def write(body: str) -> Path:
        script = tmp_path / "fake_server.py"
        script.write_text("import os, sys, time, signal, subprocess\n" + textwrap.dedent(body))
        monkeypatch.setattr(server, "_SCRIPT", script)
        return script

    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    return write


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_server_with_unexpected_output_is_stopped(fake_server, tmp_path):
    fake_server("""
        open(os.environ["FAKE_PID_FILE"], "w").write(str(os.getpid()))
        print("hello"); print("world", flush=True); time.sleep(30)
    """)
    with pytest.raises(MmdynError, match=r"unexpected output from the meshcat server: 'hello'"):
        server.MeshcatServer(timeout=10)
    assert _gone(int((tmp_path / "pid").read_text()))  # shut down before raising


def test_server_that_exits_early_shows_its_log(fake_server):
    fake_server("""
        print("zmq_url=tcp://127.0.0.1:1", flush=True)
        sys.stderr.write("boom: no bridge\\n"); sys.exit(3)
    """)
    with pytest.raises(MmdynError, match=r"the meshcat server exited \(status (3|None)\): boom: no bridge"):
        server.MeshcatServer(timeout=10)


def test_server_that_never_starts_times_out(fake_server, tmp_path):
    fake_server("""
        open(os.environ["FAKE_PID_FILE"], "w").write(str(os.getpid()))
        sys.stderr.write("still importing\\n"); sys.stderr.flush(); time.sleep(30)
    """)
    with pytest.raises(MmdynError, match=r"did not start within 0\.3 s: still importing"):
        server.MeshcatServer(timeout=0.3)
    assert _gone(int((tmp_path / "pid").read_text()))


def test_server_gone_while_its_output_stays_open(fake_server, tmp_path):
    # the script exits at once, but a child of it keeps the pipe open: no EOF, the exit is seen by poll()
    fake_server("""
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(20)"])
        open(os.environ["FAKE_PID_FILE"], "w").write(str(child.pid))
        print("zmq_url=tcp://127.0.0.1:1", flush=True)
    """)
    try:
        with pytest.raises(MmdynError, match=r"the meshcat server exited \(status 0\)"):
            server.MeshcatServer(timeout=10)
    finally:
        pid_file = tmp_path / "pid"
        if pid_file.exists():
            pid = int(pid_file.read_text())
            if not _gone(pid):
                os.kill(pid, signal.SIGKILL)


def test_server_that_ignores_terminate_is_killed(fake_server, monkeypatch):
    fake_server("""
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        print("zmq_url=tcp://127.0.0.1:1"); print("web_url=http://127.0.0.1:2/static/", flush=True)
        time.sleep(30)
    """)
    srv = server.MeshcatServer(host="127.0.0.1", timeout=10)
    try:
        assert (srv.zmq_url, srv.web_url) == ("tcp://127.0.0.1:1", "http://127.0.0.1:2/static/")
        assert repr(srv) == f"MeshcatServer('http://127.0.0.1:2/static/', pid={srv.pid}, running)"
        real_wait, waits = srv.process.wait, []

        def wait(timeout=None):
            waits.append(timeout)
            if len(waits) == 1:
                raise subprocess.TimeoutExpired("fake_server", timeout)  # (without waiting the 3 s)
            return real_wait(timeout)

        monkeypatch.setattr(srv.process, "wait", wait)
        srv.shutdown()
    finally:
        if srv.process.poll() is None:
            srv.process.kill()
            srv.process.wait()
    assert waits == [3, 3] and srv.process.returncode == -signal.SIGKILL
    assert repr(srv).endswith("stopped)")
    assert srv._log_text() == ""  # the log is closed with the server


# ---------------------------------------------------------------------------- ServerWindow
def _window(timeout=0.2) -> ServerWindow:
    return ServerWindow("tcp://127.0.0.1:9", web_url=URL, timeout=timeout)  # nobody there; web_url given


def test_pipelined_commands_time_out_while_draining():
    w = _window()
    try:
        w.asynchronous = True
        vis = meshcat.Visualizer(window=w)
        vis["mmdyn"].set_transform(np.eye(4))
        vis["mmdyn/x"].delete()
        assert w.n_sent == 2 and w.collect() == 2  # queued, nothing acknowledged
        with pytest.raises(ServerTimeout, match=r"within 0\.2 s \(acknowledging earlier commands;"):
            w.drain()
        assert w.pending == 0  # a new socket: late answers are dropped with the old one
    finally:
        w.close()
    w.close()  # idempotent
    assert w.socket is None


def test_a_full_queue_is_a_timeout(monkeypatch):
    import zmq

    w = _window()
    try:

        class Full:
            def send_multipart(self, frames, flags=0):
                raise zmq.Again()

            def close(self, linger=None):
                pass

        w.socket = Full()
        w.asynchronous = True
        with pytest.raises(ServerTimeout, match=r"\(its queue is full;"):
            meshcat.Visualizer(window=w)["x"].delete()
        assert not isinstance(w.socket, Full)  # reconnected
        opened = []
        monkeypatch.setattr(server, "open_browser", opened.append)
        assert w.open() is w and opened == [URL]
    finally:
        w.close()


# ---------------------------------------------------------------------------- LiveViewer
def test_live_viewer_stops_its_server_when_the_client_fails(monkeypatch):
    stopped = []

    class Srv:
        zmq_url, web_url = "tcp://127.0.0.1:9", URL

        def __init__(self, host):
            self.host = host

        def shutdown(self):
            stopped.append(self.host)

    def refuse(*a, **k):
        raise ServerTimeout("no answer (test)")

    monkeypatch.setattr(live, "MeshcatServer", Srv)
    monkeypatch.setattr(live, "ServerWindow", refuse)
    with pytest.raises(ServerTimeout, match="no answer"):
        live.LiveViewer(host="127.0.0.1")
    assert stopped == ["127.0.0.1"]
    with pytest.raises(ServerTimeout, match="no answer"):  # a user's server: left alone
        live.LiveViewer(zmq_url="tcp://127.0.0.1:9")
    assert stopped == ["127.0.0.1"]


def test_live_viewer_on_an_external_server_opens_and_closes(monkeypatch):
    windows, opened = [], []

    def window(zmq_url, web_url=None, timeout=15.0):
        w = AckWindow()
        w.args = (zmq_url, web_url, timeout)
        w.closed = 0
        w.close = lambda: setattr(w, "closed", w.closed + 1)
        windows.append(w)
        return w

    monkeypatch.setattr(live, "ServerWindow", window)
    monkeypatch.setattr(live, "open_browser", lambda url: opened.append(url) or True)
    with live.LiveViewer(zmq_url="tcp://127.0.0.1:9", open=True, timeout=2.0) as lv:
        assert lv.server is None and lv.alive()
        assert windows[0].args == ("tcp://127.0.0.1:9", None, 2.0)
        assert opened == [URL]
        assert repr(lv) == f"LiveViewer({URL!r}, external server)"
        assert lv.visualizer.window is windows[0]
    assert windows[0].closed == 1
    lv.server = object()  # (a server of its own is named so)
    assert repr(lv).endswith("own server)")


# ---------------------------------------------------------------------------- view
def test_show_draws_the_robot_and_opens(diff, monkeypatch):
    made = []
    monkeypatch.setattr(view, "LiveViewer", lambda **kw: made.append(FakeLive(**kw)) or made[-1])
    q = diff.neutral()
    lv, sc = view.show(diff, q, open=True, host="127.0.0.1")
    assert lv is made[0] and lv.kw == {"host": "127.0.0.1", "zmq_url": None} and lv.opened == 1
    objs = objects(lv.window)
    assert "/meshcat/mmdyn/robot/visuals/chassis_0" in objs
    T = transforms(lv.window)["/meshcat/mmdyn/robot/visuals/chassis_0"]
    np.testing.assert_allclose(T, dict(sc.placements(q))["mmdyn/robot/visuals/chassis_0"], atol=1e-6)


def test_show_closes_the_viewer_if_drawing_fails(diff, monkeypatch):
    made = []
    monkeypatch.setattr(view, "LiveViewer", lambda **kw: made.append(FakeLive(**kw)) or made[-1])

    def broken(robot, vis):
        raise ServerTimeout("no answer (test)")

    monkeypatch.setattr(view, "RobotScene", broken)
    with pytest.raises(ServerTimeout):
        view.show(diff)
    assert made[0].closed == 1 and made[0].opened == 0


def test_view_keeps_the_viewer_until_close_views(diff, monkeypatch, capsys):
    made = []
    monkeypatch.setattr(view, "LiveViewer", lambda **kw: made.append(FakeLive(**kw)) or made[-1])
    monkeypatch.setattr(view, "_VIEWS", [])
    assert view.view(diff) == URL
    assert f"mmdyn: {diff.name} in meshcat at {URL}" in capsys.readouterr().err
    assert view._VIEWS == made and made[0].closed == 0
    view.close_views()
    assert view._VIEWS == [] and made[0].closed == 1


# ---------------------------------------------------------------------------- mmdyn view (in-process)
@pytest.fixture
def fake_show(monkeypatch):
    calls = []

    def show(robot, q=None, *, open=False, host=None, zmq_url=None):
        lv = FakeLive(alive=calls_alive[0])
        calls.append({"robot": robot.name, "open": open, "host": host, "live": lv})
        return lv, None

    calls_alive = [True]
    monkeypatch.setattr(view, "show", show)
    return calls, calls_alive


def test_view_command_refuses_negative_seconds(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["view", "omni", "--seconds", "-1"])
    assert exc.value.code == 2
    assert "--seconds must be a non-negative number, got '-1'" in capsys.readouterr().err


def test_view_command_checks_the_host_before_starting(fake_show, capsys):
    calls, _ = fake_show
    assert main(["view", "omni", "--host", "x" * 64, "--seconds", "0"]) == 2
    assert "mmdyn view: error: --host 'xxxx" in capsys.readouterr().err
    assert calls == []  # nothing started
    assert main(["view", "omni", "--host", "127.0.0.1", "--seconds", "0", "--open"]) == 0
    assert calls[0]["host"] == "127.0.0.1" and calls[0]["open"] is True and calls[0]["live"].closed == 1
    assert capsys.readouterr().out.strip() == URL


def test_view_command_serves_until_ctrl_c(fake_show, monkeypatch, capsys):
    calls, _ = fake_show

    def interrupted(seconds):
        raise KeyboardInterrupt

    monkeypatch.setattr(viz_cli, "time", types.SimpleNamespace(monotonic=time.monotonic, sleep=interrupted))
    assert main(["view", "omni"]) == 0
    err = capsys.readouterr().err
    assert "serving; press Ctrl-C to stop" in err and "mmdyn view: stopped" in err
    assert calls[0]["live"].closed == 1


def test_view_command_notices_the_server_exiting(fake_show, capsys):
    calls, alive = fake_show
    alive[0] = False
    assert main(["view", "omni", "--seconds", "30"]) == 2
    assert "mmdyn view: error: the meshcat server exited" in capsys.readouterr().err
    assert calls[0]["live"].closed == 1


# ---------------------------------------------------------------------------- observer
@pytest.fixture
def fake_live(monkeypatch):
    holder = {}

    def make(zmq_url=None):
        holder["live"] = lv = FakeLive(window=holder.pop("window", None), alive=holder.pop("alive", True))
        return lv

    monkeypatch.setattr(observer, "LiveViewer", make)
    return holder


def test_observer_opens_draws_q0_and_closes_with_its_context(diff, fake_live, capsys):
    q0 = diff.neutral()
    with observer.MeshcatObserver(diff, open=True) as obs:
        lv = fake_live["live"]
        assert lv.opened == 1 and f"meshcat viewer at {URL}" in capsys.readouterr().err
        assert repr(obs) == f"MeshcatObserver({URL!r}, rate_hz=30)"
        obs.start(None, {"q0": q0})  # robot None: the one given to the constructor
        assert obs.robot is diff and obs.failure is None and obs._framed
        T = transforms(lv.window)
        pts = obs.scene.robot_points(q0)
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        centre[2] = np.clip(centre[2], 0.0, 1.0)
        np.testing.assert_allclose(T["/meshcat/mmdyn"][:3, 3], -centre, atol=1e-12)  # framed on the robot at q0
        np.testing.assert_allclose(
            T["/meshcat/mmdyn/robot/visuals/chassis_0"],
            dict(obs.scene.placements(q0))["mmdyn/robot/visuals/chassis_0"],
            atol=1e-6,
        )
    assert lv.closed == 1


def test_observer_on_an_exited_server_warns_and_ignores_updates(diff, fake_live):
    fake_live["alive"] = False
    obs = observer.MeshcatObserver(diff)
    with pytest.warns(mmdyn.MmdynWarning, match=r"meshcat streaming stopped \(the meshcat server started"):
        obs.start(diff, {})
    assert isinstance(obs.failure, MmdynError) and obs.scene is None
    obs.update(0.0, diff.neutral(), None, None)
    assert obs.stats["updates"] == 0


def test_observer_connection_error_at_start_is_a_failure(diff, fake_live):
    fake_live["window"] = AckWindow(fail=True)
    obs = observer.MeshcatObserver(diff)
    with pytest.warns(mmdyn.MmdynWarning, match=r"meshcat streaming stopped \(no answer \(test\)\)"):
        obs.start(diff, {})
    assert isinstance(obs.failure, ServerTimeout)
    assert obs.live.window.timeout == obs.send_timeout  # the setup timeout is restored


def test_observer_waits_for_acks_and_drains_at_close(diff, fake_live):
    obs = observer.MeshcatObserver(diff)
    obs.start(diff, {})
    w = obs.live.window
    q = diff.neutral()
    q1 = q.copy()
    q1[0] = 0.7
    w.pending = 1  # the previous draw is not acknowledged yet
    obs.update(0.0, q1, None, None)
    assert obs.stats["draws"] == 0 and w.drained == 0  # skipped, no waiting
    obs.close()  # the final draw waits for the acknowledgement, then draws and drains
    assert obs.stats["draws"] == 1 and w.drained == 2
    T = transforms(w)["/meshcat/mmdyn/robot/visuals/chassis_0"]
    np.testing.assert_allclose(T, dict(obs.scene.placements(q1))["mmdyn/robot/visuals/chassis_0"], atol=1e-6)


def test_observer_of_a_robot_without_end_effector_draws_the_base_trace_only(diff, fake_live):
    robot = NoEE(diff)
    obs = observer.MeshcatObserver(robot)
    obs.start(robot, {})
    assert obs.scene.ee_frame is None and obs._ee is None
    q = diff.neutral()
    for k in range(3):
        qk = q.copy()
        qk[0] = 0.1 * k
        obs.update(0.05 * k, qk, None, None)
    obs.close()
    objs = objects(obs.live.window)
    assert not any("ee_actual" in p for p in objs)
    xs = line_points(objs["/meshcat/mmdyn/traces/base_actual/0"])[:, 0]
    np.testing.assert_allclose(np.unique(xs), [0.0, 0.1, 0.2], atol=1e-6)  # every sample, in order
    assert np.all(np.diff(xs) >= 0) and xs[-1] == pytest.approx(0.2)


def test_observer_after_a_refused_start_draws_the_robot_without_traces(diff, fake_live):
    obs = observer.MeshcatObserver(diff)
    with pytest.raises(DimensionError, match=r"path 'bad': expected an \(N, 3\) array"):
        obs.start(diff, {"paths": {"bad": np.zeros((3, 4))}})
    q = diff.neutral()
    obs.update(0.0, q, None, None)
    obs.close()
    objs = objects(obs.live.window)
    assert obs.stats["draws"] >= 1 and "/meshcat/mmdyn/robot/visuals/chassis_0" in objs
    assert not any("/traces/" in p for p in objs)


# ---------------------------------------------------------------------------- scene, traces
@pytest.fixture
def rec_scene(diff):
    w = RecordingWindow()
    return RobotScene(diff, meshcat.Visualizer(window=w)), w


def test_trace_chunks_and_flushes(rec_scene):
    sc, w = rec_scene
    tr = Trace(sc, "ee_actual", chunk=3)
    pts = [np.array([k, 0.0, 0.0]) for k in range(5)]
    tr.extend(pts)
    objs = objects(w)
    np.testing.assert_array_equal(line_points(objs["/meshcat/mmdyn/traces/ee_actual/0"])[:, 0], [0, 1, 2])
    np.testing.assert_array_equal(line_points(objs["/meshcat/mmdyn/traces/ee_actual/1"])[:, 0], [2, 3, 4])
    n = w.n_commands
    tr.flush()  # nothing new since the last full chunk
    assert w.n_commands == n
    tr.extend([np.array([5.0, 0.0, 0.0])])
    tr.flush()
    np.testing.assert_array_equal(line_points(objects(w)["/meshcat/mmdyn/traces/ee_actual/2"])[:, 0], [4, 5])
    lone = Trace(sc, "base_actual")
    lone.extend([np.zeros(3)])
    lone.flush()  # one point is no line
    assert not any("base_actual" in p for p in objects(w)) and lone.n_points == 1


def test_short_paths_are_kept_but_not_drawn_and_nan_points_frame_the_origin(rec_scene):
    sc, w = rec_scene
    drawn = sc.draw_paths({"one": [[1.0, 2.0, 0.0]], "two": [[0, 0], [1, 1]]})
    assert set(drawn) == {"one", "two"} and drawn["two"].shape == (2, 3)
    objs = objects(w)
    assert "/meshcat/mmdyn/paths/two" in objs and "/meshcat/mmdyn/paths/one" not in objs
    sc.frame(np.full((4, 3), np.nan))
    np.testing.assert_array_equal(sc.centre, np.zeros(3))
    np.testing.assert_allclose(transforms(w)["/meshcat/mmdyn"], np.eye(4), atol=0)


def test_scene_of_a_robot_without_end_effector(diff):
    sc = RobotScene(NoEE(diff), meshcat.Visualizer(window=RecordingWindow()))
    q = diff.neutral()
    assert sc.ee_frame is None and sc.ee_position(q) is None
    with_ee = RobotScene(diff, meshcat.Visualizer(window=RecordingWindow()))
    assert len(with_ee.robot_points(q)) == len(sc.robot_points(q)) + 1  # the end effector's point


def test_local_box_of_odd_geometries():
    import coal

    box = scene._local_box(types.SimpleNamespace(geometry=coal.Box(1.0, 2.0, 3.0)))
    assert box.shape == (8, 3)
    np.testing.assert_allclose(box.max(axis=0), [0.5, 1.0, 1.5])
    np.testing.assert_array_equal(scene._local_box(types.SimpleNamespace(geometry=None)), np.zeros((1, 3)))
    np.testing.assert_array_equal(  # a 200 m box (a ground plane, say) does not set the view
        scene._local_box(types.SimpleNamespace(geometry=coal.Box(200.0, 1.0, 1.0))), np.zeros((1, 3))
    )


# ---------------------------------------------------------------------------- recorder, replay, poses
def test_recording_delete_of_the_root_and_unsupported_commands(rec_scene):
    sc, w = rec_scene
    assert w.commands()
    w.send(types.SimpleNamespace(lower=lambda: {"type": "delete", "path": ""}))  # the root of everything
    assert w.commands() == []  # the whole scene forgotten
    with pytest.raises(UnsupportedOperationError, match=r"cannot do 'capture_image' \(that needs a browser\)"):
        w.send(types.SimpleNamespace(lower=lambda: {"type": "capture_image", "path": "/meshcat"}))


def test_static_page_without_a_legend(rec_scene):
    _, w = rec_scene
    page = w.static_html(title="t <1>", embedded=["pkg/a.stl (mesh, 84 bytes)"])
    assert '<ul id="mmdyn-legend">' not in page and 'id="mmdyn-caption"' not in page
    assert "<title>t &lt;1&gt;</title>" in page
    assert "Files of the robot in this page: 1</summary><ul><li>pkg/a.stl (mesh, 84 bytes)</li>" in page
    assert '<ul id="mmdyn-legend"><li>' in w.static_html(legend=[("base", "#00c853")])


def test_replay_refuses_non_finite_samples(diff):
    q = diff.neutral()
    with pytest.raises(InvalidStateError, match="times and qs must be finite"):
        replay.resample(diff, [0.0, np.nan], [q, q], 10)
    bad = q.copy()
    bad[0] = np.inf
    with pytest.raises(InvalidStateError, match="times and qs must be finite"):
        replay.resample(diff, [0.0, 0.1], [q, bad], 10)


def test_replay_of_one_sample_has_no_traces(diff):
    page = replay.replay_html(diff, [0.0], [diff.neutral()], fps=10)
    cmds = [umsgpack.unpackb(__import__("base64").b64decode(c)) for c in _commands_b64(page)]
    assert not any("/traces/" in c["path"] for c in cmds)
    assert "end effector, actual" not in page and "base, actual" not in page


def _commands_b64(page: str) -> list[str]:
    import json
    import re

    return json.loads(re.search(r"var commands = (\[.*?\]);", page, re.S).group(1))


def test_replay_of_a_robot_without_end_effector(diff):
    q0 = diff.neutral()
    q1 = q0.copy()
    q1[0] = 1.0
    page = replay.replay_html(NoEE(diff), [0.0, 1.0], [q0, q1], fps=4)
    paths = {umsgpack.unpackb(__import__("base64").b64decode(c))["path"] for c in _commands_b64(page)}
    assert any(p.startswith("/meshcat/mmdyn/traces/base_actual/") for p in paths)
    assert not any("ee_actual" in p for p in paths)
    assert "base, actual" in page and "end effector, actual" not in page


def test_diff_start_pose_out_of_reach_names_the_parameters():
    params = {
        "robot": "diff",
        "wheels": {"radius": 0.1},
        "chassis": {"height": 0.2},
        "arm": {"link1": {"length": 0.05}, "link2": {"length": 0.3}},
    }
    fake = types.SimpleNamespace(description=types.SimpleNamespace(params=params))
    with pytest.raises(MmdynError, match=r"z_ef = 0\.35 m is out of reach .*L1 = 0\.05.*sin φ1 = 3"):
        poses.start_configuration(fake)


# ---------------------------------------------------------------------------- assets
def test_read_refuses_unreadable_and_oversized_files(tmp_path, monkeypatch):
    with pytest.raises(MeshRefusedError, match=r"the mesh: cannot read .*missing\.stl \(No such file or directory\)"):
        assets._read(tmp_path / "missing.stl", "the mesh")
    big = tmp_path / "big.stl"
    big.write_bytes(bytes(100))
    monkeypatch.setattr(assets, "MAX_MESH_BYTES", 10)
    with pytest.raises(MeshRefusedError, match=r"big\.stl has 100 bytes, more than the 10 a scene takes"):
        assets._read(big, "the mesh")


def test_ascii_stl_with_an_incomplete_triangle_is_refused():
    text = b"solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n endloop\nendsolid\n"
    with pytest.raises(MeshRefusedError, match="not an STL mesh"):
        clean_stl(text, "m")
    good = clean_stl(text.replace(b" endloop", b" vertex 0 1 0\n endloop"), "m")
    assert len(good) == 84 + 50


def test_obj_lines_with_bad_numbers_are_dropped():
    data = b"v 0 0 0\n\n   \nv 1 x 2\nv 1 2\nv 1 2 inf\nvt 0.5\nvn 0 0 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    assert (
        clean_obj(data, "m").decode()
        == "v 0.0 0.0 0.0\nvt 0.5\nvn 0.0 0.0 1.0\nv 1.0 0.0 0.0\nv 0.0 1.0 0.0\nf 1 2 3\n"
    )


def test_images_are_reencoded_jpeg_as_jpeg_and_big_ones_refused(tmp_path, monkeypatch):
    jpg = tmp_path / "t.jpg"
    PIL.new("RGB", (8, 4), (10, 200, 30)).save(jpg, format="JPEG")
    data, mime = clean_image(jpg, "tex")
    assert mime == "image/jpeg" and data[:2] == b"\xff\xd8"
    with PIL.open(io.BytesIO(data)) as img:
        assert img.size == (8, 4) and img.format == "JPEG"
    png = tmp_path / "t.png"
    PIL.new("RGBA", (4, 4), (1, 2, 3, 4)).save(png)
    assert clean_image(png, "tex")[1] == "image/png"
    monkeypatch.setattr(assets, "MAX_TEXTURE_PIXELS", 16)
    with pytest.raises(MeshRefusedError, match=r"texture .*t\.jpg is 8×4 pixels, more than the 16 .*scale it down"):
        clean_image(jpg, "tex")


def _dae(images: str) -> bytes:
    return f'<COLLADA xmlns="{COLLADA}" version="1.5.0"><library_images>{images}</library_images></COLLADA>'.encode()


def test_dae_refusals_and_collada_1_5_texture_refs(tmp_path):
    own = tmp_path / "robot"
    own.mkdir()
    index = PackageIndex(own=Path(os.path.realpath(own)))
    dae = own / "m.dae"
    with pytest.raises(MeshRefusedError, match=r"m: the file is not a COLLADA mesh \(not well-formed XML"):
        clean_dae(b"<COLLADA", dae, index, "m")
    with pytest.raises(MeshRefusedError, match=r"not a COLLADA mesh \(root element 'svg'\)"):
        clean_dae(b"<svg/>", dae, index, "m")
    PIL.new("RGB", (2, 2), (5, 6, 7)).save(own / "tex.png")
    images = (
        '<image id="a"><init_from><ref>tex.png</ref></init_from></image>'  # COLLADA 1.5: the path in <ref>
        '<image id="b"><init_from>  </init_from></image>'  # empty: skipped
    )
    text, resources, textures = clean_dae(_dae(images), dae, index, "m")
    assert list(resources) == ["texture_0.png"] and resources["texture_0.png"].startswith("data:image/png;base64,")
    assert "<ref>texture_0.png</ref>" in text and "tex.png" not in text.replace("texture_0.png", "")
    assert [p.name for p, _ in textures] == ["tex.png"]


def test_mesh_files_without_coal_and_formats_drawn_from_vertices(diff, tmp_path, monkeypatch):
    import coal

    box = types.SimpleNamespace(meshPath="BOX", geometry=coal.Box(1.0, 1.0, 1.0))
    assert assets._mesh_file(box) == ""  # a primitive: no file
    monkeypatch.setitem(sys.modules, "coal", None)  # Pinocchio without coal
    assert assets._mesh_file(box) == "BOX"
    monkeypatch.undo()
    # a mesh format other than dae/stl/obj: drawn from Pinocchio's vertices, nothing of the file embedded
    own = tmp_path / "robot"
    own.mkdir()
    (own / "m.ply").write_text("ply\nsecret\n")
    ma = MeshAssets.__new__(MeshAssets)
    ma.index, ma.assets, ma._objects = PackageIndex(own=Path(os.path.realpath(own))), [], {}
    g = types.SimpleNamespace(name="decor_0")
    ma._prepare(g, str(own / "m.ply"))
    assert ma.assets == [] and ma.meshcat_object(g) is None
    # diff's visuals are primitives: no mesh object, nothing embedded
    from mmdyn.description import build_geometry

    geom = build_geometry(diff.description, diff.model, "visual")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mas = MeshAssets(diff.description, geom)
    assert mas.assets == [] and all(mas.meshcat_object(o) is None for o in geom.geometryObjects)
