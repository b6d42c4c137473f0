"""Real-browser tests: the robot is actually drawn, in headless Chromium.

One headless Chromium (Debian's ``chromium``; ``$MMDYN_CHROMIUM`` overrides) is driven
over the DevTools protocol (its WebSocket, with tornado's client, a dependency of meshcat):
open a page, wait until the meshcat viewer has the whole scene, take a screenshot; then
hide the robot's node in the same page and take another.  The robot counts as drawn when

* at least ``MIN_ROBOT_PIXELS`` pixels differ between the two screenshots (channel
  difference > ``PIXEL_TOL``), and at least ``MIN_INSIDE`` of them lie in the box where the
  robot must be: its visual objects' bounding boxes projected with the scene's camera
  (three.js perspective camera, the scene's field of view), grown by ``MARGIN`` pixels;
* for the diff robot, at least ``MIN_ORANGE`` pixels have the colour of its orange link
  (``link1``) in the first screenshot and almost none (< ``MAX_ORANGE_EMPTY``) in the second.

The empty scene (robot hidden) goes through the same detector and must come out empty:
that is the negative check proving the detector fails when the robot is not drawn.
Without a browser the tests skip, saying so.
"""

from __future__ import annotations

import asyncio
import base64
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pytest

from mmdyn.viz import MeshcatObserver, RecordingWindow, RobotScene, resample, save_replay, show, start_configuration
from mmdyn.viz.replay import focus_points

meshcat = pytest.importorskip("meshcat", reason="meshcat is not installed (pip install meshcat==0.3.2)")
pytest.importorskip("tornado", reason="tornado (a dependency of meshcat) is not installed")
PIL = pytest.importorskip("PIL.Image", reason="Pillow (a dependency of meshcat) is not installed")

SIZE = (640, 480)
PIXEL_TOL = 24  # a pixel "changed" if a channel differs by more than this (0-255)
MIN_ROBOT_PIXELS = 1500  # measured at 640x480: diff 4 200-17 200 (replay end, view), TIAGo 21 700; empty 0
MIN_INSIDE = 0.9  # fraction of the changed pixels inside the robot's projected box; measured 1.0
MARGIN = 12  # px added around the projected box
MIN_ORANGE = 200  # measured: 680-3 400 pixels of diff's link1
MAX_ORANGE_EMPTY = 50  # measured: 0 with the robot hidden
MIN_TRACE = 20  # yellow pixels of the 1-px end-effector trace; measured 53-68 (0 before it starts)

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--no-default-browser-check",
    "--disable-extensions",
    "--hide-scrollbars",
    "--mute-audio",
]


def find_chromium() -> str | None:
    env = os.environ.get("MMDYN_CHROMIUM")
    if env:
        return env
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return "/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None


class Chromium:
    """Headless Chromium driven over the DevTools protocol (one page)."""

    def __init__(self, exe: str, workdir: Path, size=SIZE, timeout: float = 60.0):
        from tornado.websocket import websocket_connect

        self.size = size
        profile = workdir / "profile"
        shutil.rmtree(profile, ignore_errors=True)
        profile.mkdir(parents=True)
        self.log_path = workdir / "chromium.log"
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            [
                exe,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={profile}",
                "--remote-debugging-port=0",
                f"--window-size={size[0]},{size[1]}",
                "about:blank",
            ],
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=self._log,
            start_new_session=True,
        )
        self.loop = None
        self.ws = None
        try:
            deadline = time.monotonic() + timeout
            port_file = profile / "DevToolsActivePort"
            while not (port_file.exists() and port_file.read_text().strip()):
                self._check(deadline, "to start")
                time.sleep(0.05)
            port = int(port_file.read_text().split()[0])
            while True:
                try:
                    with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                        pages = [t for t in json.load(r) if t.get("type") == "page"]
                    if pages:
                        break
                except OSError:
                    pass
                self._check(deadline, "to open a page")
                time.sleep(0.05)
            self.loop = asyncio.new_event_loop()

            async def connect(url):
                return await websocket_connect(url, max_message_size=1 << 28)

            self.ws = self.loop.run_until_complete(asyncio.wait_for(connect(pages[0]["webSocketDebuggerUrl"]), 30))
            self._id = 0
            self.call(
                "Emulation.setDeviceMetricsOverride", width=size[0], height=size[1], deviceScaleFactor=1, mobile=False
            )
        except BaseException:
            self.close()
            raise

    def _check(self, deadline: float, what: str) -> None:
        if self.proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"Chromium failed {what}: {self.log_path.read_text(errors='replace')[-2000:]}")

    def call(self, method: str, timeout: float = 60.0, **params):
        return self.loop.run_until_complete(asyncio.wait_for(self._call(method, params), timeout))

    async def _call(self, method, params):
        self._id += 1
        mid = self._id
        await self.ws.write_message(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            msg = await self.ws.read_message()
            if msg is None:
                raise RuntimeError("the DevTools connection closed")
            data = json.loads(msg)
            if data.get("id") == mid:
                if "error" in data:
                    raise RuntimeError(f"{method}: {data['error']}")
                return data["result"]

    def evaluate(self, expression: str):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails'].get('exception', r['exceptionDetails'])}")
        return r["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 30.0, what: str | None = None):
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout:g} s waiting for {what or expression}")
            time.sleep(0.05)

    def goto(self, url: str, timeout: float = 60.0) -> None:
        self.call("Page.navigate", url=url)
        self.wait_for(
            "document.readyState === 'complete' && typeof viewer !== 'undefined'",
            timeout,
            what=f"the meshcat viewer of {url}",
        )

    def screenshot(self):
        # two animation frames first, so that the latest scene change is rendered
        self.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))")
        data = self.call("Page.captureScreenshot", format="png")["data"]
        return PIL.open(io.BytesIO(base64.b64decode(data))).convert("RGB")

    def set_robot_visible(self, visible: bool) -> None:
        self.evaluate(
            'viewer.scene_tree.find(["meshcat", "mmdyn", "robot"]).object.visible = '
            f"{'true' if visible else 'false'}; viewer.set_dirty(); true"
        )

    def close(self) -> None:
        if self.ws is not None:
            self.ws.close()
            self.ws = None
        if self.loop is not None:
            self.loop.close()
            self.loop = None
        if self.proc.poll() is None:
            with _suppress_lookup():
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                with _suppress_lookup():
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        deadline = time.monotonic() + 10  # the renderer and GPU processes exit after the browser
        while True:
            try:
                os.killpg(self.proc.pid, 0)
            except ProcessLookupError:
                break
            if time.monotonic() > deadline:
                with _suppress_lookup():
                    os.killpg(self.proc.pid, signal.SIGKILL)
            time.sleep(0.05)
        self._log.close()


class _suppress_lookup:
    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        return kind is ProcessLookupError


# ---------------------------------------------------------------------------- detection
def project(points, centre, eye, size=SIZE, fov_deg: float = 40.0) -> np.ndarray:
    """Pixel coordinates of world ``points`` seen by the scene's camera: at ``centre + eye``,
    looking at ``centre``, world z up (three.js ``PerspectiveCamera(fov, w/h)``)."""
    w, h = size
    d = np.asarray(points, dtype=float) - centre - eye
    f = -eye / np.linalg.norm(eye)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    depth = d @ f
    t = np.tan(np.radians(fov_deg) / 2)
    xn = (d @ r) / depth / (t * w / h)
    yn = (d @ u) / depth / t
    return np.column_stack([(xn + 1) / 2 * w, (1 - yn) / 2 * h])


def robot_box(scene: RobotScene, q, size=SIZE) -> tuple[int, int, int, int]:
    uv = project(scene.robot_points(q), scene.centre, scene.eye, size, scene.fov)
    x0, y0 = np.floor(uv.min(axis=0)) - MARGIN
    x1, y1 = np.ceil(uv.max(axis=0)) + MARGIN
    return int(max(x0, 0)), int(max(y0, 0)), int(min(x1, size[0])), int(min(y1, size[1]))


def changed_mask(img, reference) -> np.ndarray:
    a = np.asarray(img, dtype=int)
    b = np.asarray(reference, dtype=int)
    return np.abs(a - b).max(axis=2) > PIXEL_TOL


def orange_pixels(img) -> int:
    """Pixels with the hue of diff's link1 (rgb 0.9, 0.45, 0.1), lit or shaded."""
    a = np.asarray(img, dtype=int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    return int(np.sum((r > 120) & (r - g > 50) & (g - b > 30) & (b < 110)))


def yellow_pixels(img) -> int:
    """Pixels of the actual end-effector trace (0xFFD600)."""
    a = np.asarray(img, dtype=int)
    return int(np.sum((a[..., 0] > 200) & (a[..., 1] > 170) & (a[..., 2] < 90)))


def robot_detection(img, reference, box) -> dict:
    """How much of ``img`` differs from ``reference``, and how much of it inside ``box``."""
    mask = changed_mask(img, reference)
    x0, y0, x1, y1 = box
    inside = int(mask[y0:y1, x0:x1].sum())
    total = int(mask.sum())
    return {"changed": total, "inside": inside, "fraction_inside": inside / total if total else 0.0, "box": box}


def robot_drawn(det: dict) -> bool:
    return det["inside"] >= MIN_ROBOT_PIXELS and det["fraction_inside"] >= MIN_INSIDE


def check_robot_then_empty(browser: Chromium, scene: RobotScene, q, artifacts: Path, name: str, *, orange: bool):
    """Screenshots: robot shown, hidden, shown again, hidden again.  Asserts that the robot
    is detected where it should be both times it is shown, and that the second empty
    screenshot (a separate rendering) is detected as empty.  Returns the counts."""
    box = robot_box(scene, q)
    with_robot = browser.screenshot()
    browser.set_robot_visible(False)
    empty = browser.screenshot()
    browser.set_robot_visible(True)
    again = browser.screenshot()
    browser.set_robot_visible(False)
    empty_again = browser.screenshot()
    browser.set_robot_visible(True)
    with_robot.save(artifacts / f"{name}.png")
    empty.save(artifacts / f"{name}_empty.png")
    det = robot_detection(with_robot, empty, box)
    det_again = robot_detection(again, empty, box)
    det_empty = robot_detection(empty_again, empty, box)  # the empty scene through the detector
    counts = {"robot": det, "robot_again": det_again, "empty": det_empty}
    print(f"{name}: {counts}")
    assert robot_drawn(det), f"{name}: the robot is not drawn where it should be: {det} (see {artifacts})"
    assert robot_drawn(det_again), f"{name}: shown again, the robot is not drawn: {det_again}"
    assert not robot_drawn(det_empty), f"{name}: an empty scene passes for a robot: {det_empty}"
    assert det_empty["changed"] < MIN_ROBOT_PIXELS / 10, det_empty
    if orange:
        o_robot, o_empty = orange_pixels(with_robot), orange_pixels(empty_again)
        counts["orange"] = (o_robot, o_empty)
        print(f"{name}: orange pixels robot={o_robot} empty={o_empty}")
        assert o_robot >= MIN_ORANGE, f"{name}: link1's orange not found ({o_robot} px)"
        assert o_empty < MAX_ORANGE_EMPTY, f"{name}: orange pixels without the robot ({o_empty})"
    return counts, with_robot, empty


# ---------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    exe = find_chromium()
    if exe is None:
        pytest.skip(
            "no Chromium found ($MMDYN_CHROMIUM, chromium, chromium-browser, google-chrome, /usr/bin/chromium): "
            "the real-browser tests need it; install it with `apt-get install -y chromium` (.ci/run does)"
        )
    b = Chromium(exe, tmp_path_factory.mktemp("chromium"))
    yield b
    b.close()


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory):
    return tmp_path_factory.mktemp("screenshots")


def _recorded_scene(robot, q):
    """The scene view()/show() draw (same commands, same camera), recorded without a server."""
    scene = RobotScene(robot, meshcat.Visualizer(window=RecordingWindow()))
    scene.frame(scene.robot_points(q))
    scene.display(q)
    return scene


def _readline(stream, timeout: float) -> str:
    """A line from a subprocess's pipe, or "" after ``timeout`` s."""
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(stream, selectors.EVENT_READ)
    try:
        return stream.readline() if sel.select(timeout) else ""
    finally:
        sel.close()


def _trajectory(robot, n=121, duration=2.0):
    """The diff robot drives 0.6 m forward from its start pose while the arm swings."""
    q0 = start_configuration(robot)
    x0, y0 = q0[0], q0[1]
    th0 = np.arctan2(q0[3], q0[2])
    phi1, phi2 = robot.coordinates(q0)[3:5]
    ts = np.linspace(0.0, duration, n)
    qs = []
    for t in ts:
        s = t / duration
        qs.append(
            robot.configuration(
                x0 + 0.6 * s * np.cos(th0),
                y0 + 0.6 * s * np.sin(th0),
                th0 + 0.4 * s,
                joints=[phi1 - 0.5 * s, phi2 + 0.3 * s],
            )
        )
    return ts, np.array(qs)


# ---------------------------------------------------------------------------- tests
def test_replay_draws_robot_and_plays(browser, artifacts, diff, tmp_path):
    ts, qs = _trajectory(diff)
    ee = np.array([diff.frame_placement(q, "end_effector").translation for q in qs])
    base = np.column_stack([qs[:, 0], qs[:, 1], np.zeros(len(qs))])
    paths = {"base_desired": base + [0.0, 0.05, 0.0], "ee_desired": ee + [0.0, 0.0, 0.05]}
    html = save_replay(diff, ts, qs, tmp_path / "replay.html", paths=paths, fps=30, title="diff-circle: test")
    browser.goto(html.as_uri())
    browser.evaluate("viewer.animator.pause(); true")
    # the legend of the line colours is shown (then hidden: its yellow swatch is not the trace)
    legend = browser.evaluate(
        "(() => { const l = document.getElementById('mmdyn-legend'); const r = l.getBoundingClientRect();"
        " const out = {w: r.width, h: r.height, items: [...l.querySelectorAll('li')].map(li => li.textContent)};"
        " l.style.display = 'none'; return out; })()"
    )
    assert legend["w"] > 50 and legend["h"] > 40, legend
    assert legend["items"] == ["base, desired", "end effector, desired", "end effector, actual", "base, actual"]
    assert "diff-circle: test" in browser.evaluate("document.getElementById('mmdyn-caption').textContent")
    # the scene's camera exactly as save_replay frames it
    frames_t, frames = resample(diff, ts, qs, 30)
    scene = RobotScene(diff, meshcat.Visualizer(window=RecordingWindow()))
    scene.frame(focus_points(scene, frames, paths))

    browser.evaluate("viewer.animator.seek(0); viewer.set_dirty(); true")
    counts0, img0, empty0 = check_robot_then_empty(browser, scene, frames[0], artifacts, "replay_t0", orange=True)
    browser.evaluate(f"viewer.animator.seek({frames_t[-1]}); viewer.set_dirty(); true")
    counts1, img1, empty1 = check_robot_then_empty(browser, scene, frames[-1], artifacts, "replay_end", orange=True)
    # the robot moved: its pixels at the start are not where they are at the end
    m0, m1 = changed_mask(img0, empty0), changed_mask(img1, empty1)
    overlap = (m0 & m1).sum() / min(m0.sum(), m1.sum())
    assert overlap < 0.8, f"the robot did not move between t=0 and the end (overlap {overlap:.2f})"
    # and the location matters: the robot of t=0 is not where the robot of the end must be
    wrong_place = robot_detection(img0, empty0, robot_box(scene, frames[-1]))
    print(f"replay: t=0 image judged in the end's box: {wrong_place}")
    assert not robot_drawn(wrong_place), wrong_place
    # the actual end-effector trace grows: hidden at t=0, drawn at the end
    y0, y1 = yellow_pixels(empty0), yellow_pixels(empty1)
    print(f"replay: yellow trace pixels t0={y0} end={y1}, robot overlap {overlap:.2f}")
    assert y1 >= MIN_TRACE and y1 > 5 * (y0 + 1), (y0, y1)


def test_view_command_serves_the_robot(browser, artifacts, diff):
    """`mmdyn view diff` in a subprocess: its URL shows the robot at the start pose."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "mmdyn", "view", "diff", "--seconds", "120"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        url = _readline(proc.stdout, 60).strip()
        assert url.startswith("http://127.0.0.1:"), (url, proc.poll())
        q = start_configuration(diff)
        scene = _recorded_scene(diff, q)
        n = len(scene.vis.window.commands())  # what the server holds and sends a new browser
        browser.goto(url)
        browser.wait_for(f"viewer.num_messages_received >= {n}", 30, what=f"the scene's {n} commands")
        check_robot_then_empty(browser, scene, q, artifacts, "view_diff", orange=True)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
    assert proc.returncode == 0, err
    assert "stopped" in err
    with pytest.raises(OSError):  # the server went with the command
        urllib.request.urlopen(url, timeout=2)


def test_live_stream_draws_robot_paths_and_trace(browser, artifacts, diff):
    ts, qs = _trajectory(diff, n=241, duration=2.0)
    ee = np.array([diff.frame_placement(q, "end_effector").translation for q in qs])
    paths = {
        "base_desired": np.column_stack([qs[:, 0], qs[:, 1] + 0.05, np.zeros(len(qs))]),
        "ee_desired": ee + [0.0, 0.0, 0.05],
    }
    obs = MeshcatObserver(diff, rate_hz=30.0)
    try:
        browser.goto(obs.url)
        browser.wait_for("viewer.connection && viewer.connection.readyState === 1", 20, what="the WebSocket")
        sent0 = obs.live.window.n_sent
        obs.start(diff, {"paths": paths, "dt": ts[1] - ts[0], "t_final": ts[-1]})
        t0 = time.perf_counter()
        for t, q in zip(ts, qs):  # at about real time: 2 s
            while time.perf_counter() - t0 < t:
                time.sleep(0.002)
            obs.update(t, q, np.zeros(diff.n_eta), np.zeros(diff.nu))
        obs.close()
        stats = obs.stats
        n = obs.live.window.n_sent - sent0
        browser.wait_for(f"viewer.num_messages_received >= {n}", 30, what=f"the {n} streamed commands")
        assert stats["draws"] >= 5, stats  # ≈ 20-30 Hz for 2 s (fewer on a loaded machine)
        counts, img, empty = check_robot_then_empty(browser, obs.scene, qs[-1], artifacts, "live_stream", orange=True)
        yellow = yellow_pixels(empty)
        print(f"live stream: {stats}, yellow trace pixels {yellow}")
        assert yellow >= MIN_TRACE, f"the actual end-effector trace is not drawn ({yellow} px)"
    finally:
        obs.shutdown()


def test_tiago_meshes_drawn(browser, artifacts, tiago):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        live, scene = show(tiago)
    try:
        n = live.window.get_scene().count('fetch("data:')  # the commands a new browser receives
        browser.goto(live.url)
        browser.wait_for(f"viewer.num_messages_received >= {n}", 60, what=f"TIAGo's {n} scene commands")
        check_robot_then_empty(browser, scene, tiago.neutral(), artifacts, "view_tiago", orange=False)
    finally:
        live.close()
