"""Figures tested by their data: every labelled curve of the figures ``mmdyn track`` writes
(path.png, errors.png, torques.png) and of the main reproduce figures (omni Fig. 3 (a, b),
4, 5; the diff circle's trajectory-plane and torque figures) is compared with the quantity
its legend names, computed here from the logged run (``track.npz`` / ``nominal.npz``: t, q,
τ) — not from the arrays the code plotted:

* an end-effector path is the forward kinematics (Pinocchio, in this test) of the logged q,
  at the logged rows, in order (so path.png's old bug — the tracking errors drawn as the
  end-effector path — fails here: ``test_the_old_path_bug_fails_this_test``);
* a base path is the logged q's x, y; a tracking error |ξ_d − ξ| is the logged reference
  minus the minimal coordinates of the logged q; a torque curve is the logged τ of the
  actuator its label names, over its effort limit where the figure says so.

Figures are captured where every one is written (``Figure.savefig`` + ``mmdyn.io.write_bytes``),
whatever module draws them.  Tolerance: 1e-12 (m, rad, N·m: the same float arithmetic).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn

TOL = 1e-12


def _record(mp: pytest.MonkeyPatch) -> dict[str, object]:
    """{"folder/stem": Figure} of every PNG written from now on (``Figure.savefig`` into a
    buffer, then ``mmdyn.io.write_bytes`` to the file: the pair names the figure)."""
    import matplotlib.figure

    import mmdyn.io

    out: dict[str, object] = {}
    last: list[object] = []
    savefig, write_bytes = matplotlib.figure.Figure.savefig, mmdyn.io.write_bytes

    def rec_savefig(self, *a, **k):
        last[:] = [self]
        return savefig(self, *a, **k)

    def rec_write(path, data, *a, **k):
        if last and str(path).endswith(".png"):
            out[f"{Path(path).parent.name}/{Path(path).stem}"] = last.pop()
        return write_bytes(path, data, *a, **k)

    mp.setattr(matplotlib.figure.Figure, "savefig", rec_savefig)
    mp.setattr(mmdyn.io, "write_bytes", rec_write)
    return out


@pytest.fixture
def capture(monkeypatch):
    """{"folder/stem": Figure} of every PNG written while the test runs."""
    return _record(monkeypatch)


def _lines(ax) -> dict[str, np.ndarray]:
    """{legend label: the curve's data} of the labelled curves of ``ax`` (2-D or 3-D)."""
    out = {}
    for ln in ax.get_lines():
        label = ln.get_label()
        if label.startswith("_"):
            continue
        data = np.column_stack(ln.get_data_3d()) if hasattr(ln, "get_data_3d") else ln.get_xydata()
        out[label.split(" — on top of")[0]] = np.asarray(data, dtype=float)
    return out


def _ee_fk(robot: mmdyn.MobileManipulator, qs: np.ndarray) -> np.ndarray:
    """World positions (m) of ``robot.ee_frame`` at each configuration (Pinocchio, here)."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee_frame)
    out = np.empty((len(qs), 3))
    for k, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        out[k] = data.oMf[fid].translation
    return out


def _is_path_of(points: np.ndarray, truth: np.ndarray) -> None:
    """``points`` (the plotted curve) are rows of ``truth`` (the quantity, one row per logged
    sample) within :data:`TOL`, in increasing row order, from the first sample to (about) the last."""
    from scipy.spatial import cKDTree

    truth = truth[:, : points.shape[1]]
    dist, _ = cKDTree(truth).query(points)
    worst = float(dist.max())
    assert worst <= TOL, f"a plotted point is {worst:.3g} away from every sample of the quantity"
    near = cKDTree(truth).query_ball_point(points, r=TOL)
    rows, prev = [], -1
    for cand in near:  # the earliest matching sample after the previous one (a path may revisit a point)
        later = [r for r in sorted(cand) if r > prev]
        assert later, "the curve does not run through the samples in order"
        prev = later[0]
        rows.append(prev)
    assert rows[0] == 0, "the curve does not start at the first sample"
    assert rows[-1] >= len(truth) - 1 - int(np.ceil(len(truth) / len(points))), "the curve stops early"


def _at_times(curve: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The logged rows of the curve's time values (exactly logged times)."""
    rows = np.searchsorted(t, curve[:, 0])
    assert np.array_equal(t[rows], curve[:, 0]), "the curve's times are not the logged times"
    return rows


# ------------------------------------------------------------------------------------ mmdyn track
def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _check_track_figures(robot: mmdyn.MobileManipulator, figs: dict, folder: Path) -> None:
    z = np.load(folder / "track.npz")
    t, q, tau, xi_d = z["t"], z["q"], z["tau"], z["xi_d"]
    name = folder.name

    # path.png: base = the logged q's (x, y); end effector = FK of the logged q
    (ax,) = figs[f"{name}/path"].axes
    lines = _lines(ax)
    _is_path_of(lines["actual"], q[:, :2])
    _is_path_of(lines["desired"], xi_d[:, :2])
    np.testing.assert_array_equal(lines["start"], q[:1, :2])
    ee_actual = [k for k in lines if k.startswith("end effector") and k.endswith("actual")]
    ee_desired = [k for k in lines if k.startswith("end effector") and k.endswith("desired")]
    assert len(ee_actual) == len(ee_desired) == 1 and robot.ee_frame in ee_actual[0], sorted(lines)
    _is_path_of(lines[ee_actual[0]], _ee_fk(robot, q)[:, :2])
    desired_q = np.array([robot.configuration(*x[:3], x[3:]) for x in xi_d])
    _is_path_of(lines[ee_desired[0]], _ee_fk(robot, desired_q)[:, :2])
    assert set(lines) == {"actual", "desired", "start", *ee_actual, *ee_desired}  # no curve unchecked

    # errors.png: |ξ_d − ξ| per coordinate, ξ the minimal coordinates of the logged q
    xi = np.array([robot.coordinates(qk) for qk in q])
    e = xi_d - xi
    e[:, 2] = _wrap(e[:, 2])
    names = ["x", "y", "θ", *robot.independent_joints]
    checked = 0
    for ax in figs[f"{name}/errors"].axes:
        for label, curve in _lines(ax).items():
            k = names.index(label[3:-1]) if label.startswith("|e_") else names.index(label.split("|e| ")[1])
            rows = _at_times(curve, t)
            np.testing.assert_allclose(curve[:, 1], np.maximum(np.abs(e[rows, k]), 1e-12), rtol=0, atol=TOL)
            checked += 1
    assert checked == len(names)

    # torques.png: τ_i / effort limit_i of the actuator the label names
    (ax,) = figs[f"{name}/torques"].axes
    lines = _lines(ax)
    assert lines.pop("± effort limit")[:, 1].tolist() == [1.0, 1.0]
    limits = np.asarray(robot.effort_limits)
    for label, curve in lines.items():
        i = robot.actuator_names.index(label.split(" (")[0])
        rows = _at_times(curve, t)
        scale = limits[i] if np.isfinite(limits[i]) else np.abs(tau[:, i]).max()
        np.testing.assert_allclose(curve[:, 1], tau[rows, i] / scale, rtol=0, atol=TOL)
    assert len(lines) == robot.nu


@pytest.mark.parametrize("name, options", [("diff", {}), ("omni", {})])
def test_track_figures_plot_what_their_legends_name(capture, tmp_path, name, options):
    from mmdyn.apps.track.track import track

    robot = mmdyn.load(name, **options)
    track(robot, path="circle", t_final=0.5, dt=0.01, out=tmp_path / f"track-{name}")
    _check_track_figures(robot, capture, tmp_path / f"track-{name}")


def test_the_old_path_bug_fails_this_test(capture, tmp_path, monkeypatch):
    """path.png's old bug, put back: the end effector's curves drawn from the tracking errors
    |e| (columns x, y) instead of its world positions.  The check above must fail on it."""
    from mmdyn.apps.track import track as tr

    original = tr._figures

    def buggy(folder, t, e, names, tau, act, limits, xy, xy_d, title, ee=None, ee_d=None, *a, **k):
        if ee is not None:  # the old code: `tt, ee = _thin(t, np.abs(e))` shadowed the trace
            ee = np.abs(e)[:: max(1, len(e) // len(ee))][: len(ee), :2]
        return original(folder, t, e, names, tau, act, limits, xy, xy_d, title, ee, ee_d, *a, **k)

    monkeypatch.setattr(tr, "_figures", buggy)
    robot = mmdyn.load("diff")
    tr.track(robot, path="circle", t_final=0.5, dt=0.01, out=tmp_path / "track-diff")
    with pytest.raises(AssertionError, match="away from every sample"):
        _check_track_figures(robot, capture, tmp_path / "track-diff")


# ------------------------------------------------------------------------------------ reproduce
@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """(out folder, {case/stem: Figure}) of a quick reproduction of omni and diff-circle."""
    from mmdyn.reproduce import reproduce

    mp = pytest.MonkeyPatch()
    figs = _record(mp)
    out = tmp_path_factory.mktemp("figdata")
    try:
        reproduce(["omni", "diff-circle"], out=out, quick=True, progress=False)
    finally:
        mp.undo()
    return out, figs


def _nominal(out: Path, case: str):
    from mmdyn.simulation import SimulationResult

    return SimulationResult.load(out / case / "nominal.npz")


def _fig(figs: dict, case: str, prefix: str):
    (key,) = [k for k in figs if k.startswith(f"{case}/{prefix}")]
    return figs[key]


def test_omni_fig5_end_effector_is_the_forward_kinematics_of_the_logged_q(reproduced):
    out, figs = reproduced
    robot = mmdyn.load("omni")
    nom = _nominal(out, "omni")
    fig = _fig(figs, "omni", "fig5")
    ee = _ee_fk(robot, nom.q)
    a3, a2 = fig.axes[:2]
    _is_path_of(_lines(a3)["simulated"], ee)  # (a) 3-D
    lines = _lines(a2)
    _is_path_of(lines["end effector, simulated"], ee[:, :2])  # (b) from above
    _is_path_of(lines["base, simulated"], nom.q[:, :2])


def test_omni_fig4_torques_are_the_logged_tau(reproduced):
    out, figs = reproduced
    nom = _nominal(out, "omni")
    checked = 0
    for ax in _fig(figs, "omni", "fig4").axes:
        for label, curve in _lines(ax).items():
            if "(" not in label or "N·m" in label:
                continue  # the ±limit line
            i = list(nom.actuator_names).index(label.split("(")[1].rstrip(")"))
            rows = _at_times(curve, nom.t)
            np.testing.assert_array_equal(curve[:, 1], nom.tau[rows, i])
            checked += 1
    assert checked == len(nom.actuator_names)


def test_diff_plane_and_torque_figures_are_the_logged_run(reproduced):
    out, figs = reproduced
    robot = mmdyn.load("diff")
    nom = _nominal(out, "diff-circle")
    (plane,) = [v for k, v in figs.items() if k.startswith("diff-circle/") and k.endswith("_trajectory_plane")]
    (torques,) = [v for k, v in figs.items() if k.startswith("diff-circle/") and k.endswith("_torques")]
    ee = _ee_fk(robot, nom.q)
    (ax,) = plane.axes
    lines = _lines(ax)
    _is_path_of(lines["end effector, simulated"], ee[:, :2])
    _is_path_of(lines["base, simulated"], nom.q[:, :2])
    np.testing.assert_allclose(lines["start"], ee[:1, :2], rtol=0, atol=TOL)
    checked = 0
    for ax in torques.axes:
        for label, curve in _lines(ax).items():
            if "effort limit" in label:
                continue
            i = list(nom.actuator_names).index(label.split("(")[1].rstrip(")"))
            rows = _at_times(curve, nom.t)
            np.testing.assert_array_equal(curve[:, 1], nom.tau[rows, i])
            checked += 1
    assert checked == len(nom.actuator_names)


def test_omni_fig3_errors_are_the_reference_minus_the_logged_coordinates(reproduced):
    """Fig. 3 (a), (b): e = ξ_d − ξ per coordinate, ξ_d the case's reference at the logged
    times, ξ the minimal coordinates of the logged q (θ wrapped)."""
    from mmdyn.cases import scenario

    out, figs = reproduced
    robot = mmdyn.load("omni")
    nom = _nominal(out, "omni")
    xi_d = scenario("omni", robot, quick=True).reference(nom.t).q
    e = xi_d - np.array([robot.coordinates(q) for q in nom.q])
    e[:, 2] = _wrap(e[:, 2])
    column = {"$e_x$": 0, "$e_y$": 1, r"$e_\phi$": 2, "$e_{q1}$": 3, "$e_{q2}$": 4, "$e_{q3}$": 5}
    fig = _fig(figs, "omni", "fig3")
    checked = set()
    for ax in fig.axes[:2]:
        for label, curve in _lines(ax).items():
            rows = _at_times(curve, nom.t)
            np.testing.assert_allclose(curve[:, 1], e[rows, column[label]], rtol=0, atol=TOL)
            checked.add(label)
    assert checked == set(column)


@pytest.mark.parametrize("median_ms", [5.0, 5.02, 2.0])
def test_mpc_solve_time_figure_says_when_the_median_is_on_the_control_period(capture, tmp_path, median_ms):
    """solve_time.png: the median line is the logged median, and when it lies on the control
    period's line (within 0.5 %) its legend says so (a load-dependent coincidence that hid one
    line behind the other without a word)."""
    from mmdyn.apps.mpc.mpc import solve_time_plot

    t = np.arange(200) * 0.005
    solve = 1e-3 * median_ms * (1.0 + 0.2 * np.sin(np.arange(200)))  # median ≈ median_ms
    solve_time_plot(tmp_path / "solve_time.png", t, solve, [2] * 200, dt=0.005)
    ax = capture[f"{tmp_path.name}/solve_time"].axes[0]
    labels = [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    median = next(lab for lab in labels if lab.startswith("median"))
    med = 1e3 * float(np.median(solve))
    assert f"median {med:.1f} ms" in median
    line = next(ln for ln in ax.get_lines() if ln.get_label() == median)
    assert np.allclose(line.get_ydata(), med, rtol=0, atol=1e-12)
    assert ("on top of the control period" in median) == (abs(med - 5.0) <= 0.025), median
