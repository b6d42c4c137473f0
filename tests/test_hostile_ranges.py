"""Every numeric option has a stated range, checked before any work (issue 22, item 6).

Each case is a value just outside the range (and its far-out or non-finite neighbours): the
command fails with one line naming the option, the value and the range, exit status 2.
"""

from __future__ import annotations

import pytest

from mmdyn.apps.track.track import MAX_GAIN
from mmdyn.cli import main
from mmdyn.description.passive import MAX_LOCK_POSITION
from mmdyn.reduction.passive import MAX_SUSPENSION_COEFFICIENT
from mmdyn.reduction.wheels import MAX_WHEEL_RADIUS


def _one_line(capsys, argv: list[str], *words: str) -> str:
    assert main(argv) == 2
    out = capsys.readouterr()
    lines = [ln for ln in out.err.splitlines() if ln.strip() and ln.startswith(f"mmdyn {argv[0]}: error: ")]
    assert "Traceback" not in out.err and len(lines) == 1, out.err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.mark.parametrize("deg", ["1e308", "-1e308", "720.5", "360", "180", "-180", "0"])
def test_roller_angle_outside_one_turn_or_along_the_axle(capsys, deg):
    _one_line(capsys, ["info", "omni", "--base", "swedish", f"--roller-angle-deg={deg}"], "(-360°, 360°)")


def test_roller_angle_inside_is_accepted(capsys):
    assert main(["info", "omni", "--base", "swedish", "--roller-angle-deg", "179"]) == 0
    assert main(["info", "omni", "--base", "swedish", "--roller-angle-deg", "-270"]) == 0  # the line of 90°


@pytest.mark.parametrize("radius", ["1e308", str(MAX_WHEEL_RADIUS * 1.001), "0", "-0.1", "nan", "inf"])
def test_wheel_radius_range(capsys, radius):
    _one_line(capsys, ["info", "diff", "--wheel-radius", radius], "wheel radius", "(0, 10] m")


@pytest.mark.parametrize("value", ["1e308", str(MAX_LOCK_POSITION * 1.5), "-1001", "nan"])
def test_lock_position_range(capsys, value):
    _one_line(capsys, ["info", "diff", "--lock-joint", f"phi1_joint={value}"], "phi1_joint", "[-1000, 1000]")


def test_lock_position_inside_is_accepted(capsys):
    assert main(["info", "diff", "--lock-joint", "phi1_joint=-999"]) == 0


@pytest.mark.parametrize(
    "wheels",
    [
        ["wheel_left_joint", "wheel_left_joint"],
        ["wheel_right_joint", "wheel_left_joint", "wheel_right_joint"],
        ["wheel_right_joint", "wheel_right_joint", "wheel_left_joint", "wheel_left_joint"],
    ],
)
def test_a_wheel_named_twice(capsys, wheels):
    line = _one_line(capsys, ["info", "diff", "--wheel-joints", *wheels], "named more than once", "--wheel-joints")
    assert "driven twice" not in line


@pytest.mark.parametrize("repeat", ["0", "-3", "1001", "1000000000"])
def test_bench_repeat_range(capsys, repeat):
    _one_line(capsys, ["bench", "--repeat", repeat], "--repeat", "[1, 1000]")


@pytest.mark.parametrize("gain", ["kp1=1e308", f"kp1={MAX_GAIN * 2:g}", "k3=inf", "arm_kp=0"])
def test_gain_range(capsys, tmp_path, gain):
    _one_line(
        capsys, ["track", "diff", "--quick", "--gain", gain, "--out", str(tmp_path / "t")], "--gain", "(0, 1e+06]"
    )
    assert not (tmp_path / "t").exists()


@pytest.mark.parametrize("value", [MAX_SUSPENSION_COEFFICIENT * 10, 1e308, -1.0, float("nan")])
def test_suspension_coefficients_range(value):
    from mmdyn.exceptions import MmdynError
    from mmdyn.reduction.passive import _check_parameter

    with pytest.raises(MmdynError, match=r"give a number in \[0, 1e\+09\]"):
        _check_parameter(value, "suspension_left_joint", "suspension_stiffness")
    assert _check_parameter(MAX_SUSPENSION_COEFFICIENT, "suspension_left_joint", "suspension_stiffness") == 1e9
