"""The figures of ``mmdyn tune``, ``mmdyn mpc`` and ``mmdyn track``, checked as
``tests/test_figures.py`` checks the reproduce figures (its helpers are reused):

* written at ≥ 100 dpi, its pixel size = figure size × dpi, legend text ≥ 8 pt;
* every legend entry has a visible artist with data, coinciding curves are told apart
  (:func:`tests.test_figures.check_legends`), at least two entries per figure;
* a title (the figure's, or its only axes'); a title that cites a paper figure says "cf."
  (these are comparisons, not reproductions of a paper figure);
* every axes has a y label, and every axis label names a unit (or says "count"/"ratio").

Each command runs once with its quickest settings (module-scoped fixture, ≈ 20 s in all).
"""

from __future__ import annotations

import re

import pytest

from .test_figures import UNIT, check_legends

#: the figures' file stems, per command folder → figure names (folder/stem).
MPC_CASES = ("mpc-omni", "mpc-diff-circle", "mpc-diff-lemniscate")
EXPECTED = {
    *(f"mpc/{c}/{s}" for c in MPC_CASES for s in ("errors", "torques", "solve_time")),
    "mpc/mpc-omni/compare_q3",
    *(f"mpc/{c}/compare_position" for c in MPC_CASES[1:]),
    *(f"track-{r}/{s}" for r in ("omni", "diff") for s in ("errors", "torques", "path")),
    "tune/tune",
}
DIMENSIONLESS = re.compile(r"\((?:count|ratio)\b[^()]*\)")


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """(out folder, {"folder/stem": Figure}) of quick mpc, track and tune runs."""
    import mmdyn
    import mmdyn.sweep.plots as plots
    from mmdyn.apps.mpc.mpc import run_mpc
    from mmdyn.apps.track.track import track
    from mmdyn.cases import figures
    from mmdyn.sweep import InProcessExecutor, tune

    out = tmp_path_factory.mktemp("more")
    captured = {}
    mp = pytest.MonkeyPatch()
    for module, name in ((figures, "save"), (plots, "_save")):
        original = getattr(module, name)

        def capture(fig, path, original=original):
            captured[path.relative_to(out).with_suffix("").as_posix()] = fig
            return original(fig, path)

        mp.setattr(module, name, capture)
    try:
        run_mpc(out=out / "mpc", quick=True)
        for robot in ("omni", "diff"):
            track(mmdyn.load(robot), path="circle", t_final=0.5, dt=0.01, out=out / f"track-{robot}")
        tune("omni", out / "tune", executor=InProcessExecutor(), params=["kp", "kd"], limit=1.2, quick=True,
             t_final=1.0, band_after=0.5, popsize=3, maxiter=2, seed=1, progress=False)  # fmt: skip
    finally:
        mp.undo()
    return out, captured


def test_every_figure_was_rendered(rendered):
    out, captured = rendered
    assert set(captured) == EXPECTED
    assert {p.relative_to(out).with_suffix("").as_posix() for p in out.rglob("*.png")} == EXPECTED


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_figure_size_dpi_legends_titles_units(rendered, name):
    from PIL import Image

    out, captured = rendered
    fig = captured[name]
    with Image.open(out / f"{name}.png") as im:
        dpi = im.info["dpi"][0]
        size = im.size
    assert dpi >= 100, f"{name}: {dpi} dpi"
    w, h = fig.get_size_inches()
    assert size == pytest.approx((w * dpi, h * dpi), abs=2), (name, size)
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            assert min(t.get_fontsize() for t in leg.get_texts()) >= 8, name
    assert check_legends(fig, name) >= 2, f"{name}: a figure with curves needs a legend"
    title = fig._suptitle.get_text() if fig._suptitle else ""
    if not title and len([ax for ax in fig.axes if ax.get_legend_handles_labels()[0]]) == 1:
        title = fig.axes[0].get_title()  # one plot (tune.png: the scatter and its colour bar)
    assert title.strip(), f"{name}: no title"
    for m in re.finditer(r"Fig\. \d+", title):
        assert "cf. " in title[: m.start()], (name, title, "cites a paper figure without 'cf.'")
    for ax in fig.axes:
        labels = [ax.get_ylabel()] + ([ax.get_xlabel()] if ax.get_xlabel() else [])
        for lab in labels:
            if lab:
                assert UNIT.search(lab) or DIMENSIONLESS.search(lab), f"{name}: axis label {lab!r} names no unit"
        assert ax.get_ylabel(), f"{name}: an axes without a y label"


@pytest.mark.parametrize("robot", ["omni", "diff"])
def test_track_path_draws_the_end_effectors_world_paths(rendered, robot):
    """path.png: the curves it draws for the end effector are its actual and desired world
    positions (track.npz ``ee``, ``ee_d``: x, y in m) — not the tracking errors — on axes in
    metres with equal aspect; the base's curves are the base path."""
    import numpy as np

    out, captured = rendered
    fig = captured[f"track-{robot}/path"]
    (ax,) = fig.axes
    lines = {ln.get_label(): ln.get_xydata() for ln in ax.lines}
    data = np.load(out / f"track-{robot}" / "track.npz")
    actual = [k for k in lines if k != "actual" and k.endswith("actual")]  # "<frame>, actual" and the like
    desired = [k for k in lines if k != "desired" and k.endswith("desired")]
    assert len(actual) == len(desired) == 1, sorted(lines)
    np.testing.assert_array_equal(lines[actual[0]], data["ee"][:, :2])
    np.testing.assert_array_equal(lines[desired[0]], data["ee_d"][:, :2])
    np.testing.assert_array_equal(lines["actual"], data["xi"][:, :2])
    np.testing.assert_array_equal(lines["desired"], data["xi_d"][:, :2])
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)" and ax.get_aspect() == 1.0
    assert "end-effector" in fig._suptitle.get_text()


def test_track_figures_with_many_joints_show_the_worst_five_and_groups(tmp_path, monkeypatch):
    """More than 8 actuators / arm joints: torques.png draws the 5 worst by peak / limit on their
    own (labelled with it), errors.png the 5 worst by band / tolerance, and each draws the others
    as one curve per joint-name group (base, torso, arm, head, hand): the group's max at each time."""
    import numpy as np

    from mmdyn.apps.track import track as tr
    from mmdyn.cases import figures

    from .test_figures import check_legends

    captured = {}
    monkeypatch.setattr(figures, "save", lambda fig, path: captured.setdefault(path.stem, fig))
    joints = ["torso_lift_joint", "head_1_joint", "head_2_joint", *(f"arm_{k}_joint" for k in range(1, 8))]
    joints += ["gripper_left_finger_joint", "gripper_right_finger_joint"]
    act = ["wheel_left_joint", "wheel_right_joint", *joints]
    n = len(act)
    t = np.linspace(0.0, 2.0, 201)
    peaks = np.linspace(1.0, 3.0, n)[::-1].copy()
    peaks[[3, 8, 12, 0, 6]] = [50.0, 40.0, 30.0, 20.0, 10.0]  # the 5 worst, in this order
    limits = np.full(n, 10.0)
    tau = np.sin(t)[:, None] * peaks / np.sin(2.0) * np.sign(np.arange(n) % 2 - 0.5)
    e = np.exp(-t)[:, None] * np.r_[0.05, 0.05, 0.05, 0.02 * np.linspace(1.0, 2.0, len(joints))]
    e[:, 3 + np.array([5, 1, 9, 0, 3])] *= [9.0, 8.0, 7.0, 6.0, 5.0]  # the 5 worst arm errors
    names = ["x", "y", "θ", *joints]
    xy = np.c_[np.cos(t), np.sin(t)]
    tol = np.full(len(names), 0.01)
    tr._figures(tmp_path, t, e, names, tau, act, limits, xy, xy, "many", tol=tol)

    ax = captured["torques"].axes[0]
    lines = {ln.get_label(): ln.get_ydata() for ln in ax.lines if not ln.get_label().startswith("_")}
    ratio = np.abs(tau).max(axis=0) / limits
    worst = [3, 8, 12, 0, 6]
    for i in worst:
        np.testing.assert_allclose(lines[f"{act[i]} (peak / limit {ratio[i]:.2f})"], tau[:, i] / limits[i])
    groups = {}
    for i in set(range(n)) - set(worst):
        groups.setdefault(tr.joint_group(act[i]), []).append(i)
    assert set(groups) == {"base", "torso", "head", "arm", "hand"}
    for g, idx in groups.items():
        want = np.abs(tau[:, idx] / limits[idx]).max(axis=1)
        np.testing.assert_allclose(lines[f"{g}: max |τ| / limit over the other {len(idx)}"], want)
    assert len(lines) == 5 + len(groups) + 1  # + the effort limit
    check_legends(captured["torques"], "torques")

    arm_ax = captured["errors"].axes[1]
    lines = {ln.get_label().split(" — ")[0]: ln.get_ydata() for ln in arm_ax.lines}
    late = t >= 1.0
    band = np.abs(e[late, 3:]).max(axis=0) / 0.01
    arm_worst = [5, 1, 9, 0, 3]
    for i in arm_worst:
        np.testing.assert_allclose(lines[f"|e| {joints[i]} (band / tolerance {band[i]:.2g})"], np.abs(e[:, 3 + i]))
    rest = {}
    for i in set(range(len(joints))) - set(arm_worst):
        rest.setdefault(tr.joint_group(joints[i]), []).append(i)
    for g, idx in rest.items():
        want = np.abs(e[:, 3 + np.array(idx)]).max(axis=1)
        np.testing.assert_allclose(lines[f"{g}: max |e| over the other {len(idx)}"], want)
    assert len(lines) == 5 + len(rest)
    check_legends(captured["errors"], "errors")
