"""The figures ``mmdyn reproduce`` writes, checked as a reader would look at them.

One quick reproduction of the omni run, the diff circle and both robustness cases renders
every figure kind; each figure (captured before it is written) and its PNG are checked:

* written at ≥ 100 dpi, its pixel size = figure size × dpi, legend text ≥ 8 pt;
* every legend entry has a visible artist: non-empty finite data, visible, alpha > 0, and
  no two entries of an axes draw the same curve (within 0.5 %) in the same style; two that
  coincide must differ in style and the legend must say so ("on top of");
* paper figures carry the paper's figure number in the title and the file name, the
  others say that they are not a paper figure; every axis label names a unit;
* torque legends use the axis' symbols (τ4..τ6, τ_d, ...);
* metrics.json and every run's JSON store paths relative to the result folder.
"""

from __future__ import annotations

import contextlib
import io as _io
import json
import re
import shutil

import numpy as np
import pytest

from mmdyn.cases import figures
from mmdyn.papers.omni import figures as omni_figures
from mmdyn.reproduce import CASE_TITLES, CASES, reproduce

CASES_RUN = ["omni", "diff-circle", "robustness-omni", "robustness-diff"]
#: PNG stem → the paper figure it reproduces (None: not a paper figure).
PAPER_FIGURE = {
    "omni/fig3_position_errors": "Fig. 3", "omni/fig4_controls": "Fig. 4", "omni/fig5_end_effector": "Fig. 5",
    "omni/lyapunov": None, "omni/runs_compared": None,
    **{f"diff-circle/fig{n}_{k}": f"Fig. {n}" for n, k in zip(range(5, 12), (
        "workspace", "trajectory_space", "trajectory_plane", "errors_q", "errors_eta", "torques", "stability"))},
    "diff-circle/runs_compared": None,
    "robustness-omni/errors_by_variant": None, "robustness-omni/torques_all": None,
    "robustness-diff/errors_by_variant": None, "robustness-diff/torques_all": None,
}  # fmt: skip
UNIT = re.compile(r"\((?:[^()]*\b)?(m|rad|s|N·m|1/s|m/s|rad/s|m²|mixed)[^()]*\)|\(m\)|\(s\)")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """(out folder, {"case/stem": Figure}, stderr text) of a quick reproduction."""
    out = tmp_path_factory.mktemp("figs") / "reproduction"
    captured = {}
    original = figures.save

    def capture(fig, path):
        captured[f"{path.parent.name}/{path.stem}"] = fig
        return original(fig, path)

    err = _io.StringIO()
    figures.save = capture
    try:
        with contextlib.redirect_stderr(err):
            reproduce(CASES_RUN, out=out, quick=True, progress=True)
    finally:
        figures.save = original
    return out, captured, err.getvalue()


def _legend_artists(ax):
    handles, labels = ax.get_legend_handles_labels()
    return list(zip(handles, labels))


def _data(artist) -> np.ndarray:
    """The points an artist draws, (N, 2 or 3)."""
    if hasattr(artist, "get_data_3d"):
        return np.column_stack(artist.get_data_3d())
    if hasattr(artist, "get_xydata"):
        return np.asarray(artist.get_xydata(), dtype=float)
    if hasattr(artist, "get_offsets"):  # scatter
        off = np.asarray(artist.get_offsets(), dtype=float)
        if hasattr(artist, "_offsets3d"):
            off = np.column_stack([np.asarray(c, dtype=float) for c in artist._offsets3d])
        return off
    if hasattr(artist, "get_paths"):  # fill_between
        paths = artist.get_paths()
        return np.vstack([p.vertices for p in paths]) if paths else np.empty((0, 2))
    raise AssertionError(f"no data accessor for {type(artist).__name__}")


def _style(artist):
    get = lambda name, default=None: getattr(artist, f"get_{name}", lambda: default)()  # noqa: E731
    return (str(get("linestyle")), float(get("linewidth", 0) or 0), str(get("marker")))


def check_legends(fig, name: str) -> int:
    """Every legend entry of ``fig`` is drawn and told apart; returns the number of entries."""
    n = 0
    for ax in fig.axes:
        entries = _legend_artists(ax)
        for artist, label in entries:
            n += 1
            assert artist.get_visible(), (name, label, "invisible")
            alpha = artist.get_alpha()
            assert alpha is None or alpha > 0, (name, label, "alpha 0")
            pts = _data(artist)
            assert len(pts) and np.isfinite(pts).any(), (name, label, "no data")
        lines = [(a, lab) for a, lab in entries if hasattr(a, "get_xydata") or hasattr(a, "get_data_3d")]
        for i, (a, la) in enumerate(lines):
            for b, lb in lines[:i]:
                pa, pb = _data(a), _data(b)
                if pa.shape != pb.shape or not np.allclose(pa[:, 0], pb[:, 0]):
                    continue
                scale = np.maximum(np.abs(pa[:, 1:]), np.abs(pb[:, 1:]))
                if np.all(np.abs(pa[:, 1:] - pb[:, 1:]) <= 0.005 * np.where(scale > 0, scale, 1.0)):
                    assert _style(a) != _style(b), (name, la, lb, "same curve, same style: one is hidden")
                    assert "on top of" in la, (name, la, "coincides with", lb, "but the legend does not say so")
    return n


def test_every_figure_kind_was_rendered(written):
    out, captured, _ = written
    assert set(captured) == set(PAPER_FIGURE)
    assert {p.relative_to(out).with_suffix("").as_posix() for p in out.rglob("*.png")} == set(PAPER_FIGURE)


@pytest.mark.parametrize("name", sorted(PAPER_FIGURE))
def test_figure_size_dpi_legends_titles_units(written, name):
    from PIL import Image

    out, captured, _ = written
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
    if PAPER_FIGURE[name]:
        assert re.search(rf"\b{PAPER_FIGURE[name]}\)", title), (name, title)
        assert name.split("/")[1].startswith("fig" + PAPER_FIGURE[name].split()[1] + "_"), name
    else:
        assert "no paper figure" in title or "no figure there" in title, (name, title)
    for ax in fig.axes:
        labels = [ax.get_ylabel()] + ([ax.get_xlabel()] if ax.get_xlabel() else [])
        if hasattr(ax, "get_zlabel"):
            labels.append(ax.get_zlabel())
        for lab in labels:
            if lab:
                assert UNIT.search(lab), f"{name}: axis label {lab!r} names no unit"
        assert ax.get_ylabel(), f"{name}: an axes without a y label"


def test_torque_legends_use_the_axis_symbols(written):
    _, captured, _ = written
    for name, symbols in (("omni/fig4_controls", ["τ4", "τ5", "τ6", "τ1", "τ2", "τ3"]),
                          ("diff-circle/fig10_torques", ["τ_d", "τ_i", "τ_1", "τ_2"])):  # fmt: skip
        fig = captured[name]
        labels = [lab for ax in fig.axes for _, lab in _legend_artists(ax) if lab.startswith("τ")]
        assert [lab.split()[0] for lab in labels] == symbols, (name, labels)
        for ax in fig.axes:  # the axis names the same symbols its legend does
            for _, lab in _legend_artists(ax):
                if lab.startswith("τ"):
                    assert lab.split()[0] in ax.get_ylabel(), (name, lab, ax.get_ylabel())
    assert figures.torque_symbols(["wheel_left", "wheel_right", "a"]) == ["τ_i", "τ_d", "τ_1"]


def test_omni_fig3_log_panel_starts_at_a_floor_from_the_data(written):
    _, captured, _ = written
    ax = captured["omni/fig3_position_errors"].axes[2]
    lo, hi = ax.get_ylim()
    assert 1e-6 <= lo <= 1e-4, lo  # not the 1e-16 clip of the zero error at t = 0; the 1e-3 band in view
    # the floor: one decade below the 1st percentile of the data after t = 0, at most a decade under the band
    t = np.linspace(0, 1, 101)
    e = np.column_stack([t * 0.5, np.r_[0.0, np.full(100, 3e-3)]])
    assert figures.log_floor(t, e) == 1e-3
    assert figures.log_floor(t, e, at_most=1e-3) == 1e-4


def test_coinciding_curves_get_their_own_style_and_a_note(tmp_path):
    t = np.linspace(0, 5, 500)
    V = np.exp(-t)
    runs = {"exact": (t, V), "printed model": (t, V * 1.001), "other": (t, 2 * V)}
    same = figures.coinciding(runs)
    assert list(same) == ["printed model"] and same["printed model"][0] == "exact"
    assert same["printed model"][1] == pytest.approx(0.001, rel=1e-6)
    captured = {}
    original = figures.save
    figures.save = lambda fig, path: captured.setdefault("fig", fig) and original(fig, path)
    try:
        omni_figures.lyapunov_plot(tmp_path / "v.png", runs)
        figures.error_norms(tmp_path / "n.png", {k: (tt, y, y) for k, (tt, y) in runs.items()})
    finally:
        figures.save = original
    fig = captured["fig"]
    labels = [lab for _, lab in _legend_artists(fig.axes[0])]
    assert labels[1] == "[2] printed model — on top of [1] (≤ 0.1 % apart)", labels
    assert check_legends(fig, "lyapunov") == 3


def test_result_files_store_relative_paths(written, tmp_path):
    out, _, _ = written
    text = (out / "metrics.json").read_text()
    assert str(out) not in text and str(tmp_path.anchor + "tmp") not in text
    metrics = json.loads(text)
    moved = tmp_path / "moved"
    shutil.copytree(out, moved)
    for case in metrics["cases"].values():
        for p in case["figures"].values():
            assert (moved / p).is_file(), p
        assert (moved / case["extra"]["replay"]).is_file()
        for run in case["runs"].values():
            for p in run["files"]:
                assert not p.startswith("/") and (moved / p).is_file(), p
    for j in out.rglob("*.json"):
        assert str(out) not in j.read_text(), j


def test_progress_says_which_case_of_how_many(written):
    _, _, err = written
    n = len(CASES_RUN)
    for k, case in enumerate(CASES_RUN, 1):
        assert f"case {k} of {n}: {case} done in" in err, err[-2000:]
    assert f"case 2 of {n} {CASES_RUN[1]}:nominal" in err  # the run's progress bar says it too


def test_report_links_the_numbered_figures(written):
    out, _, _ = written
    report = (out / "report.md").read_text()
    for n in range(5, 12):
        m = re.search(rf"\*\*Diff paper, Fig\. {n} — [^*]+\*\*\n\n!\[[^]]+\]\((diff-circle/fig{n}_\w+\.png)\)", report)
        assert m and (out / m.group(1)).is_file(), n
    assert "**Omni paper, Fig. 3 — position errors" in report and "](omni/fig3_position_errors.png)" in report


def test_case_titles_list_every_case():
    assert list(CASE_TITLES) == list(CASES)


def test_replays_name_their_case(written):
    out, _, _ = written
    for case in CASES_RUN:
        page = (out / case / "replay.html").read_text(encoding="utf-8")
        assert f"<title>mmdyn replay: {case}: " in page, case
        assert f"mmdyn replay: {case}: {CASE_TITLES[case]}" in page.replace("&#x27;", "'"), case


def test_reproduce_command_logs_a_line_per_case_also_without_a_terminal(monkeypatch, tmp_path):
    """Bars need a terminal; the "case k of n" lines do not (a CI log gets them too)."""
    import mmdyn.reproduce as rp
    from mmdyn.cli import main

    seen = {}

    def fake(cases, **kw):
        seen.update(kw)
        return tmp_path / "report.md"

    monkeypatch.setattr(rp, "reproduce", fake)
    monkeypatch.setattr("sys.stderr.isatty", lambda: False, raising=False)
    assert main(["reproduce", "omni", "--quick", "--out", str(tmp_path)]) == 0
    assert seen["log"] is True and seen["progress"] is False
    assert main(["reproduce", "omni", "--quick", "--no-progress", "--out", str(tmp_path)]) == 0
    assert seen["log"] is False
