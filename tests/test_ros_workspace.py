"""A ROS description package in, as shipped (issue 24, item 1): ``$(find)`` and
``package://`` from one package index, xacro arguments, ``$(optenv)``/``$(env)`` only from
``--xacro-env``, stub packages for optional accessories — in sandboxed and trusted
expansions alike.

The test workspace ``tests/data/ros_ws/src`` has what real ones have: an include across two
packages through ``$(find)``, a package whose folder name is not its name
(``arm_folder/package.xml`` names ``my_arm_pkg``), a ``package://`` mesh of it, xacro
arguments, ``$(optenv NAME default)``, an optional camera package included unconditionally,
and a ``COLCON_IGNORE``d package.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.cli import main
from mmdyn.description import build_geometry
from mmdyn.description.packages import PackageIndex
from mmdyn.exceptions import XacroSubstitutionError

WS = Path(__file__).parent / "data" / "ros_ws" / "src"
ROBOT = WS / "my_robot_description" / "urdf" / "robot.urdf.xacro"
STUB = ["fancy_camera_description"]


def _load(trusted: bool = False, **kw):
    kw.setdefault("package_dirs", [WS])
    kw.setdefault("stub_packages", STUB)
    return mmdyn.load(ROBOT, trusted=trusted, **kw)


@pytest.mark.parametrize("trusted", [False, True])
def test_find_and_arguments_resolve_the_same_trusted_or_sandboxed(trusted):
    robot = _load(trusted)
    assert robot.nq == 10 and robot.base_kind == "differential"
    assert set(robot.independent_joints) == {"arm_joint1", "arm_joint2"}  # the arm, through $(find my_arm_pkg)
    bare = _load(trusted, xacro_args={"with_arm": "false"})
    assert bare.independent_joints == ()  # the xacro argument took effect
    assert robot.wheels[0].radius == pytest.approx(0.08)  # $(optenv WS_WHEEL_RADIUS 0.08): the default
    wider = _load(trusted, xacro_env={"WS_WHEEL_RADIUS": "0.1"})
    assert wider.wheels[0].radius == pytest.approx(0.1)


def test_sandboxed_and_trusted_expansions_give_one_urdf():
    a, b = _load(False), _load(True)
    assert a.description.urdf == b.description.urdf
    for q, eta in [a.random_state(np.random.default_rng(s)) for s in range(2)]:
        np.testing.assert_array_equal(a.eta_dot(q, eta, np.ones(a.nu)), b.eta_dot(q, eta, np.ones(b.nu)))


def test_a_sandboxed_xacro_never_reads_the_environment(monkeypatch):
    monkeypatch.setenv("WS_WHEEL_RADIUS", "0.5")
    assert _load().wheels[0].radius == pytest.approx(0.08)  # --xacro-env or the default, never os.environ
    assert _load(trusted=True).wheels[0].radius == pytest.approx(0.5)  # a trusted one runs as the program it is
    assert _load(trusted=True, xacro_env={"WS_WHEEL_RADIUS": "0.07"}).wheels[0].radius == pytest.approx(0.07)


@pytest.mark.parametrize("trusted", [False, True])
def test_a_missing_package_names_it_the_include_and_the_fix(trusted):
    with pytest.raises(XacroSubstitutionError) as err:
        _load(trusted, package_dirs=[])
    msg = str(err.value)
    assert "'my_arm_pkg'" in msg and "robot.urdf.xacro" in msg and "--package-dir" in msg and "--stub-package" in msg
    with pytest.raises(XacroSubstitutionError, match="'fancy_camera_description'"):
        _load(trusted, stub_packages=None)  # the camera package, included unconditionally


@pytest.mark.parametrize("trusted", [False, True])
def test_env_without_a_value_names_the_variable(tmp_path, trusted):
    pkg = tmp_path / "ws" / "p"
    shutil.copytree(WS, tmp_path / "ws", dirs_exist_ok=True)
    pkg = tmp_path / "ws" / "my_robot_description" / "urdf" / "robot.urdf.xacro"
    pkg.write_text(pkg.read_text().replace("$(optenv WS_WHEEL_RADIUS 0.08)", "$(env WS_WHEEL_RADIUS)"))
    with pytest.raises(XacroSubstitutionError, match=r"\$\(env WS_WHEEL_RADIUS\).*--xacro-env WS_WHEEL_RADIUS=VALUE"):
        mmdyn.load(pkg, trusted=trusted, package_dirs=[tmp_path / "ws"], stub_packages=STUB)
    robot = mmdyn.load(
        pkg, trusted=trusted, package_dirs=[tmp_path / "ws"], stub_packages=STUB, xacro_env={"WS_WHEEL_RADIUS": "0.09"}
    )
    assert robot.wheels[0].radius == pytest.approx(0.09)


def test_a_stubs_macro_used_says_so():
    with pytest.raises(mmdyn.DescriptionError, match="stub package.*fancy_camera_description.*--xacro-arg"):
        _load(xacro_args={"with_camera": "true"})


def test_the_index_finds_packages_by_their_manifest_name():
    index = PackageIndex.build(ROBOT, [WS])
    assert index.own == WS / "my_robot_description"
    assert index.find("my_arm_pkg") == WS / "arm_folder"  # by <name>, not by folder
    assert index.find("ignored_pkg") is None  # COLCON_IGNORE


def test_package_meshes_resolve_from_the_same_index():
    """``package://my_arm_pkg/...`` lives in the folder arm_folder: Pinocchio's own search
    (dir/<name>/...) cannot find it; the index does."""
    robot = _load()
    geom = build_geometry(robot.description, robot.model, "visual")
    paths = [g.meshPath for g in geom.geometryObjects if g.meshPath.endswith(".stl")]
    assert paths == [str(WS / "arm_folder" / "meshes" / "link.stl")]


def test_ros_environment_folders_join_the_index(monkeypatch, tmp_path):
    prefix = tmp_path / "install" / "my_arm_pkg"
    share = prefix / "share"
    shutil.copytree(WS / "arm_folder", share / "my_arm_pkg")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    robot = mmdyn.load(ROBOT, package_dirs=[], stub_packages=STUB)  # my_arm_pkg from AMENT_PREFIX_PATH/share
    assert "arm_joint1" in robot.joint_names
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(WS))
    assert "arm_joint1" in mmdyn.load(ROBOT, stub_packages=STUB).joint_names


def test_the_command_line_takes_the_same_options(capsys):
    argv = ["info", str(ROBOT), "--package-dir", str(WS), "--stub-package", STUB[0]]
    assert main([*argv, "--xacro-arg", "with_arm:=false", "--xacro-env", "WS_WHEEL_RADIUS=0.1", "--json"]) == 0
    out = capsys.readouterr().out
    assert '"n_eta": 2' in out and "0.1" in out
    assert main(["info", str(ROBOT)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mmdyn info: error: ") and "'my_arm_pkg'" in err[0]
    with pytest.raises(SystemExit):
        main([*argv, "--xacro-arg", "with_arm=false"])  # the xacro command's NAME:=VALUE form


def test_xacro_options_are_checked():
    with pytest.raises(mmdyn.MmdynError, match="apply to a .xacro file"):
        mmdyn.load("tiago", xacro_args={"a": "b"})
    with pytest.raises(mmdyn.MmdynError, match="stub_packages must be a list"):
        _load(stub_packages="fancy_camera_description")
    with pytest.raises(mmdyn.MmdynError, match="give a name and a value"):
        _load(xacro_env={"X": object()})
