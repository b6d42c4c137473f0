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
    from mmdyn.reproduce import figures
    from mmdyn.reproduce.mpc import run_mpc
    from mmdyn.reproduce.track import track
    from mmdyn.sweep import InProcessExecutor, tune

    out = tmp_path_factory.mktemp("more")
    captured = {}
    mp = pytest.MonkeyPatch()
    for module in (figures, plots):
        original = module._save

        def capture(fig, path, original=original):
            captured[path.relative_to(out).with_suffix("").as_posix()] = fig
            return original(fig, path)

        mp.setattr(module, "_save", capture)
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
