"""mmdyn.viz without a browser: start poses, replay files, servers, the streaming observer."""

from __future__ import annotations

import base64
import json
import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.cli import main
from mmdyn.viz import (
    MeshcatObserver,
    MeshcatServer,
    MissingDependencyError,
    RecordingWindow,
    RobotScene,
    ServerTimeout,
    ServerWindow,
    replay_html,
    require_meshcat,
    resample,
    save_replay,
    start_configuration,
)

meshcat = pytest.importorskip("meshcat", reason="meshcat is not installed (pip install meshcat==0.3.2)")


# ---------------------------------------------------------------------------- helpers
def decode_commands(html: str) -> list[dict]:
    """The meshcat commands embedded in a replay page, unpacked."""
    import umsgpack

    m = re.search(r"var commands = (\[.*?\]);", html, re.S)
    assert m, "no embedded commands"
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(m.group(1))]


def line_points(cmd: dict) -> np.ndarray:
    """The (N, 3) points of a set_object command for a meshcat Line."""
    obj = cmd["object"]
    assert obj["object"]["type"] == "Line"
    arr = obj["geometries"][0]["data"]["attributes"]["position"]["array"]
    return np.frombuffer(arr.data, dtype=np.float32).reshape(-1, 3)


def server_objects(window) -> dict[str, dict]:
    """path -> set_object command of the scene a meshcat server holds (its static HTML)."""
    import umsgpack

    html = window.get_scene()
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]*)"\)', html)
    cmds = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
    return {c["path"]: c for c in cmds if c["type"] == "set_object"}


def listening_address(port: int) -> set[str]:
    """Local addresses (hex, as in /proc/net/tcp*) of the sockets listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            addr, hexport = f[1].split(":")
            if f[3] == "0A" and int(hexport, 16) == port:
                found.add(addr)
    return found


def web_port(url: str) -> int:
    return int(url.rsplit(":", 1)[1].split("/")[0])


def diff_trajectory(robot, n=61, duration=2.0):
    q0 = start_configuration(robot)
    phi1, phi2 = robot.coordinates(q0)[3:5]
    ts = np.linspace(0.0, duration, n)
    qs = np.array(
        [robot.configuration(3.5, 3.0 + 0.2 * t, np.pi / 2 + 0.3 * t, joints=[phi1 - 0.2 * t, phi2]) for t in ts]
    )
    return ts, qs


# ---------------------------------------------------------------------------- start poses
def test_start_configuration_omni(omni):
    q = start_configuration(omni)
    assert omni.coordinates(q)[:6] == pytest.approx([0, 0, 0, np.pi / 2, np.pi, 0])
    assert pin.isNormalized(omni.model, q)


def test_start_configuration_diff_is_the_circle_start(diff):
    q = start_configuration(diff)
    c = diff.coordinates(q)
    assert c[:3] == pytest.approx([3.5, 3.0, np.pi / 2])
    assert c[4] == pytest.approx(-c[3])  # ψ_ef = φ1 + φ2 = 0
    p = diff.description.params
    R, h, L1 = p["wheels"]["radius"], p["chassis"]["height"], p["arm"]["link1"]["length"]
    assert c[3] == pytest.approx(np.arcsin((0.35 - R - h / 2) / L1))
    ee = diff.frame_placement(q, "end_effector").translation
    assert ee[2] == pytest.approx(0.35, abs=1e-12)  # z_ef = 0.35 m


def test_start_configuration_other_robots_neutral(tiago):
    np.testing.assert_array_equal(start_configuration(tiago), tiago.neutral())


# ---------------------------------------------------------------------------- replay
@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    robot = mmdyn.load("diff")
    ts, qs = diff_trajectory(robot)
    paths = {
        "base_desired": np.column_stack([qs[:, 0], qs[:, 1], 0 * ts]),
        "ee_desired": np.array([robot.frame_placement(q, "end_effector").translation for q in qs]),
        "flat": np.column_stack([qs[:, 0] + 0.1, qs[:, 1]]),
    }  # (N, 2): z = 0
    path = save_replay(robot, ts, qs, tmp_path_factory.mktemp("replay") / "case" / "replay.html", paths=paths, fps=20)
    return robot, ts, qs, paths, path


def test_replay_is_self_contained(replay):
    *_, path = replay
    html = path.read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in html
    # no external resources: no script/img/link/iframe src or href, no url(), no fetch of http(s)
    assert not re.search(r"""<(script|img|iframe|link|source|video|audio)[^>]*\s(src|href)\s*=""", html, re.I)
    assert not re.search(r"""url\(\s*['"]?(https?:)?//""", html, re.I)
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", html))
    assert urls <= {"http://www.w3.org/1999/xhtml"}, urls  # a DOM namespace name, not a download
    assert "ws://" not in html.replace("`ws://${location.host}`", "")  # only meshcat's unused default
    assert "viewer.connect(" not in html  # a replay does not open a WebSocket


def test_replay_has_robot_animation_lines_and_traces(replay):
    robot, ts, qs, paths, path = replay
    cmds = decode_commands(path.read_text(encoding="utf-8"))
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    # the robot's visual objects, from the URDF
    geom = RobotScene(robot, meshcat.Visualizer(window=RecordingWindow())).geometry
    for g in geom.geometryObjects:
        assert f"/meshcat/mmdyn/robot/visuals/{g.name}" in objects
    # the paths as lines, with their points
    for name, pts in paths.items():
        got = line_points(objects[f"/meshcat/mmdyn/paths/{name}"])
        want = np.column_stack([pts, np.zeros(len(pts))]) if pts.shape[1] == 2 else pts
        np.testing.assert_allclose(got, want, atol=1e-6)
    # the traces, in chunks, shown as the animation plays
    ee_chunks = [p for p in objects if p.startswith("/meshcat/mmdyn/traces/ee_actual/")]
    assert len(ee_chunks) >= 2
    ee = np.vstack([line_points(objects[p]) for p in sorted(ee_chunks, key=lambda s: int(s.rsplit("/", 1)[1]))])
    ee_end = robot.frame_placement(qs[-1], "end_effector").translation
    np.testing.assert_allclose(ee[-1], ee_end, atol=1e-6)
    # one animation, keyed at fps, every visual object, over the whole run
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert {c["fps"] for c in clips.values()} == {20}
    robot_clip = clips[f"/meshcat/mmdyn/robot/visuals/{geom.geometryObjects[0].name}"]
    tracks = {t["name"]: t for t in robot_clip["tracks"]}
    assert set(tracks) == {".position", ".quaternion"}
    assert len(tracks[".position"]["keys"]) == int(round((ts[-1] - ts[0]) * 20)) + 1
    vis_tracks = [t for p, c in clips.items() if "/traces/" in p for t in c["tracks"]]
    assert vis_tracks and all(t["name"] == ".visible" for t in vis_tracks)
    assert all(t["keys"][0]["value"] is False and t["keys"][-1]["value"] is True for t in vis_tracks)
    assert anim["options"]["play"] is True


def _legend(html: str) -> list[tuple[str, str]]:
    """(label, colour) of the replay page's legend, in order."""
    (block,) = re.findall(r'<ul id="mmdyn-legend">(.*?)</ul>', html, re.S)
    return re.findall(r'<li><span class="swatch" style="background:(#[0-9a-f]{6})"></span>([^<]*)</li>', block)


def test_replay_has_a_legend_of_its_line_colours(replay):
    robot, ts, qs, paths, path = replay
    html = path.read_text(encoding="utf-8")
    legend = [(label, colour) for colour, label in _legend(html)]
    assert legend[:2] == [("base, desired", "#00c853"), ("end effector, desired", "#ff1744")]
    assert legend[-2:] == [("end effector, actual", "#ffd600"), ("base, actual", "#ffffff")]
    assert [lab for lab, _ in legend] == [
        "base, desired",
        "end effector, desired",
        "flat",
        "end effector, actual",
        "base, actual",
    ]
    # each legend colour is the colour of the line it names, as drawn in the scene
    cmds = decode_commands(html)
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    drawn = {n: f"/meshcat/mmdyn/paths/{n}" for n in paths}
    drawn.update({n: f"/meshcat/mmdyn/traces/{n}/0" for n in ("ee_actual", "base_actual")})
    for (label, colour), name in zip(legend, [*paths, "ee_actual", "base_actual"]):
        obj = objects[drawn[name]]["object"]
        mat = next(m for m in obj["materials"]) if "materials" in obj else obj["material"]
        assert f"#{mat['color']:06x}" == colour, (label, name)
    # no case given: the caption names the robot
    assert "mmdyn replay: diff (robot diff)" in html


def test_replay_caption_names_the_case(diff, tmp_path):
    ts, qs = diff_trajectory(diff, n=5)
    page = save_replay(diff, ts, qs, tmp_path / "r.html", title="diff-lemniscate: diff paper, lemniscate (34)")
    html = page.read_text(encoding="utf-8")
    assert "<title>mmdyn replay: diff-lemniscate: diff paper, lemniscate (34)</title>" in html
    assert '<div id="mmdyn-caption">mmdyn replay: diff-lemniscate: diff paper, lemniscate (34) (robot diff)' in html
    # without reference paths the legend has the two actual traces only
    assert [lab for _, lab in _legend(html)] == ["end effector, actual", "base, actual"]


def test_recorded_page_holds_what_meshcats_static_html_holds(diff):
    """The same commands sent to a real meshcat server and to a RecordingWindow: the
    recorder's page embeds exactly the commands of the server's ``static_html()``."""
    from meshcat.animation import Animation

    server = MeshcatServer()
    try:
        live = ServerWindow(server.zmq_url, web_url=server.web_url)
        rec = RecordingWindow()

        class Tee:
            web_url = server.web_url

            def send(self, command):
                live.send(command)
                rec.send(command)

        vis = meshcat.Visualizer(window=Tee())
        ts, qs = diff_trajectory(diff, n=5)
        scene = RobotScene(diff, vis)
        scene.draw_paths({"base_desired": qs[:, :2]})
        scene.frame(scene.robot_points(qs[0]))
        scene.display(qs[0])
        vis["mmdyn/paths/base_desired"].delete()
        scene.draw_paths({"ee_desired": np.ones((3, 3))})
        anim = Animation(default_framerate=10)
        for k, q in enumerate(qs):
            with anim.at_frame(vis, k) as frame:
                for node, T in scene.placements(q):
                    frame[node].set_transform(T)
        vis.set_animation(anim, play=False)
        html = live.get_scene()
        blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]*)"\)', html)
        assert sorted(base64.b64decode(b) for b in blobs) == sorted(rec.commands())
        live.close()
    finally:
        server.shutdown()


def test_replay_is_written_atomically(diff, tmp_path, monkeypatch):
    ts, qs = diff_trajectory(diff, n=11)
    target = tmp_path / "replay.html"
    target.write_text("old")
    # a failure while building the page leaves the old file and no temporary file
    with pytest.raises(mmdyn.DimensionError):
        save_replay(diff, ts, qs[:, :5], target)
    # a failure while writing, too (mmdyn.io writes through the temporary file's descriptor)
    real = os.write

    def half_then_fail(fd, data):
        real(fd, bytes(data[: len(data) // 2]))
        raise OSError("disk full")

    monkeypatch.setattr(os, "write", half_then_fail)
    with pytest.raises(OSError, match=rf"cannot write {target} \(disk full\)"):  # (an OutputWriteError)
        save_replay(diff, ts, qs, target)
    monkeypatch.undo()
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]
    # success replaces it whole
    assert save_replay(diff, ts, qs, target) == target
    assert target.read_text(encoding="utf-8").rstrip().endswith("</html>")
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]


def test_resample_on_the_manifold(diff):
    ts = np.array([0.0, 0.5, 1.0, 1.05])
    qs = np.array([diff.configuration(0, 0, th, joints=[0.1 * k, 0]) for k, th in enumerate([0, 3.0, -3.0, -2.9])])
    ft, fq = resample(diff, ts, qs, fps=10)
    np.testing.assert_allclose(ft, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.05], atol=1e-12)
    assert all(pin.isNormalized(diff.model, q) for q in fq)
    np.testing.assert_allclose(fq[-1], qs[-1], atol=1e-12)
    # heading 3.0 -> -3.0 goes the short way, through π, not through 0
    th = np.arctan2(fq[5:11, 3], fq[5:11, 2])
    assert np.all(np.abs(th) > 2.9)
    for bad in ({"fps": 0}, {"fps": float("nan")}):
        with pytest.raises(mmdyn.MmdynError, match="fps"):
            resample(diff, ts, qs, **bad)
    with pytest.raises(mmdyn.MmdynError, match="non-decreasing"):
        resample(diff, ts[::-1], qs, 10)
    with pytest.raises(mmdyn.DimensionError):
        resample(diff, ts[:3], qs, 10)
    one_t, one_q = resample(diff, ts[:1], qs[:1], 10)
    assert one_t.shape == (1,) and one_q.shape == (1, diff.nq)


def test_bad_paths_are_refused(diff, tmp_path):
    ts, qs = diff_trajectory(diff, n=5)
    with pytest.raises(mmdyn.DimensionError, match="ee_desired"):
        save_replay(diff, ts, qs, tmp_path / "r.html", paths={"ee_desired": np.zeros((4, 4))})
    with pytest.raises(mmdyn.DimensionError, match="finite"):
        save_replay(diff, ts, qs, tmp_path / "r.html", paths={"x": np.full((3, 3), np.nan)})
    assert not (tmp_path / "r.html").exists()


def test_tiago_replay_embeds_its_meshes(tiago):
    q = tiago.neutral()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        html = replay_html(tiago, [0.0, 0.1], [q, q], fps=10)
    cmds = decode_commands(html)
    meshes = [
        c
        for c in cmds
        if c["type"] == "set_object"
        and c["object"].get("geometries")
        and c["object"]["geometries"][0]["type"] == "_meshfile"
    ]
    assert len(meshes) >= 40  # TIAGo's STL files, inlined
    assert all(m["object"]["geometries"][0]["format"] == "stl" for m in meshes)


# ---------------------------------------------------------------------------- missing meshcat
def test_missing_meshcat_says_what_to_install(monkeypatch, diff, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "meshcat", None)  # `import meshcat` raises ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install meshcat==0\.3\.2"):
        require_meshcat()
    with pytest.raises(MissingDependencyError, match=r"pip install meshcat==0\.3\.2"):
        MeshcatObserver(diff)
    with pytest.raises(MissingDependencyError, match=r"pip install meshcat==0\.3\.2"):
        save_replay(diff, [0.0], [diff.neutral()], tmp_path / "r.html")
    assert not (tmp_path / "r.html").exists()
    assert issubclass(MissingDependencyError, mmdyn.MmdynError)
    assert main(["view", "diff", "--seconds", "0"]) == 2
    err = capsys.readouterr().err
    assert err == "mmdyn view: error: mmdyn view needs meshcat: pip install 'mmdyn[viz]'\n"  # checked up front


def test_import_and_help_do_not_import_meshcat():
    code = (
        "import sys, mmdyn.viz, mmdyn.cli; mmdyn.cli.build_parser(); "
        "print(any(m == 'meshcat' or m.startswith('meshcat.') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


# ---------------------------------------------------------------------------- server
def test_server_binds_loopback_unless_asked(monkeypatch):
    if not Path("/proc/net/tcp").exists():
        pytest.skip("needs Linux's /proc/net/tcp to see which address a socket listens on")
    monkeypatch.delenv("MMDYN_MESHCAT_HOST", raising=False)
    server = MeshcatServer()
    try:
        assert server.web_url.startswith("http://127.0.0.1:")
        assert server.zmq_url.startswith("tcp://127.0.0.1:")
        assert listening_address(web_port(server.web_url)) == {"0100007F"}  # 127.0.0.1 only
    finally:
        server.shutdown()
    assert not server.alive()
    monkeypatch.setenv("MMDYN_MESHCAT_HOST", "0.0.0.0")
    server = MeshcatServer()
    try:
        assert listening_address(web_port(server.web_url)) == {"00000000"}  # asked for: every interface
        assert server.zmq_url.startswith("tcp://127.0.0.1:")  # commands stay local
    finally:
        server.shutdown()


def test_server_dies_with_its_parent(tmp_path):
    code = (
        "import sys, time; from mmdyn.viz import MeshcatServer; s = MeshcatServer(); "
        "print(s.pid, flush=True); time.sleep(60)"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        pid = int(parent.stdout.readline())
        os.kill(pid, 0)  # running
        parent.kill()  # no atexit, no cleanup: the server notices it is orphaned
        parent.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            os.kill(pid, signal.SIGKILL)
            pytest.fail("the meshcat server outlived its parent")
    finally:
        if parent.poll() is None:
            parent.kill()
        parent.stdout.close()


def test_window_times_out_instead_of_hanging():
    t0 = time.monotonic()
    with pytest.raises(ServerTimeout, match="no answer from the meshcat server"):
        ServerWindow("tcp://127.0.0.1:9", timeout=0.3)  # nobody there
    assert time.monotonic() - t0 < 3


def test_view_command_runs_and_stops(capsys):
    assert main(["view", "omni", "--seconds", "0.2"]) == 0
    out = capsys.readouterr().out.strip()
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/static/", out), out
    with pytest.raises(OSError):  # the server is gone
        import urllib.request

        urllib.request.urlopen(out, timeout=2)


# ---------------------------------------------------------------------------- observer
class _FakeSim:
    """A stand-in for a simulation loop: ``step_s`` of busy work per step."""

    def __init__(self, robot, step_s=2e-4):
        self.robot = robot
        self.step_s = step_s
        ts, qs = diff_trajectory(robot, n=400, duration=4.0)
        self.ts, self.qs = ts, qs

    def run(self, observer, steps=None):
        zeros_eta, zeros_tau = np.zeros(self.robot.n_eta), np.zeros(self.robot.nu)
        steps = steps or len(self.ts)
        observer.start(self.robot, {"paths": {"base_desired": self.qs[:, :2]}, "dt": 0.01})
        t0 = time.perf_counter()
        for k in range(steps):
            end = time.perf_counter() + self.step_s
            while time.perf_counter() < end:
                pass
            i = k % len(self.ts)
            observer.update(self.ts[i] + 4.0 * (k // len(self.ts)), self.qs[i], zeros_eta, zeros_tau)
        wall = time.perf_counter() - t0
        observer.close()
        return wall


class _Null:
    def start(self, robot, info):
        pass

    def update(self, t, q, eta, tau):
        pass

    def close(self):
        pass


@pytest.fixture
def observer(diff):
    obs = MeshcatObserver(diff, rate_hz=30.0)
    yield obs
    obs.shutdown()


def test_observer_streams_without_a_browser_and_is_throttled(observer, diff):
    sim = _FakeSim(diff, step_s=5e-4)
    wall = sim.run(observer, steps=1600)  # ≈ 0.8 s of wall time, 16 s of simulated time
    s = observer.stats
    assert s["updates"] == 1600
    assert s["draws"] <= 30 * wall + 2, s  # at most rate_hz draws per second (+ first and last)
    # at least: consecutive draws are at most max(1 / rate_hz, d / max_overhead) apart (d the
    # slowest draw), plus one update's step — a loaded machine's slow draws space them out
    gap = max(1 / 30.0, s["max_draw_s"] / observer.max_overhead) + 0.01
    assert s["draws"] >= max(2, int(wall / gap)), (s, wall, gap)
    # the budget: after a draw of d seconds the next waits d / max_overhead (5 %); the
    # final draw of close() comes on top
    assert s["draw_time_s"] <= observer.max_overhead * s["wall_time_s"] + 2 * s["max_draw_s"], s
    # its cost in wall time (slowdown, overhead fraction, µs per update) is measured by `mmdyn bench`
    # (mmdyn.perf.observer), not asserted: timings on a shared machine are not pass/fail criteria
    assert 0.0 < s["overhead_fraction"] < 1.0 and s["update_time_s"] >= s["draw_time_s"] > 0, s
    assert observer.failure is None
    # the scene the server now holds (what a browser connecting now receives)
    objects = server_objects(observer.live.window)
    assert "/meshcat/mmdyn/robot/visuals/chassis_0" in objects
    assert len(line_points(objects["/meshcat/mmdyn/paths/base_desired"])) == len(sim.qs)
    ee = line_points(objects["/meshcat/mmdyn/traces/ee_actual/0"])
    assert len(ee) >= 400  # a point per trace_dt (0.02 s) of simulated time: 16 s -> ~800 (chunks of 1000)
    np.testing.assert_allclose(ee[-1], diff.frame_placement(sim.qs[-1], "end_effector").translation, atol=1e-6)
    assert "/meshcat/mmdyn/traces/base_actual/0" in objects


def test_observer_does_not_block_on_a_frozen_server(observer, diff, recwarn):
    observer.send_timeout = 0.3
    sim = _FakeSim(diff, step_s=2e-4)
    pid = observer.live.server.pid
    observer.start(diff, {})
    observer.update(0.0, sim.qs[0], None, None)
    os.kill(pid, signal.SIGSTOP)  # the server stops answering (as if hung)
    try:
        t0 = time.perf_counter()
        for k in range(1, 3000):
            observer.update(k * 0.01, sim.qs[k % len(sim.qs)], None, None)
            if observer.failure is not None:
                break
            time.sleep(1e-4)
        observer.close()
        elapsed = time.perf_counter() - t0
    finally:
        os.kill(pid, signal.SIGCONT)
    assert isinstance(observer.failure, ServerTimeout)
    assert elapsed < 3.0, elapsed  # gave up after send_timeout, did not hang
    assert any("meshcat streaming stopped" in str(w.message) for w in recwarn)
    n = observer.stats["updates"]
    observer.update(99.0, sim.qs[0], None, None)  # after a failure: ignored, cheap
    assert observer.stats["updates"] == n


def test_observer_streams_to_an_existing_meshcat_server(diff):
    """zmq_url: a `meshcat-server` started by the user (meshcat's own, not mmdyn's)."""
    from meshcat.servers.zmqserver import start_zmq_server_as_subprocess

    proc, zmq_url, web_url = start_zmq_server_as_subprocess()
    try:
        obs = MeshcatObserver(diff, zmq_url=zmq_url)
        assert obs.url == web_url and obs.live.server is None
        sim = _FakeSim(diff, step_s=1e-4)
        sim.run(obs, steps=200)
        assert obs.failure is None and obs.stats["draws"] >= 2
        assert "/meshcat/mmdyn/paths/base_desired" in server_objects(obs.live.window)
        obs.shutdown()  # disconnects; the user's server is left alone
        assert proc.poll() is None
    finally:
        proc.kill()
        proc.wait()


def test_observer_validates_rate(diff):
    with pytest.raises(mmdyn.MmdynError, match="rate_hz"):
        MeshcatObserver(diff, rate_hz=0)
