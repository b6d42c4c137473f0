"""Hostile and careless robot descriptions (issue 12, description side).

A ``.xacro`` from outside mmdyn is a program: it is expanded under restricted rules in a
bounded child process unless ``trusted=True``.  A parameter file is data.  Every
description must be physically valid.  Each test checks that the error names the problem.
"""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

import mmdyn
from mmdyn.description import build_geometry, describe, render_xacro, urdf_dir
from mmdyn.description.sandbox import MAX_SEQ, restricted_eval, safe_load_yaml

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'


def _xacro(folder: Path, body: str, name: str = "robot.urdf.xacro") -> Path:
    path = folder / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="x" {XACRO_NS}>\n{body}\n</robot>\n')
    return path


def _expr(folder: Path, expression: str) -> Path:
    return _xacro(folder, f'<link name="${{{expression}}}"/>')


def _refused(path: Path, *patterns: str, **kwargs) -> str:
    with pytest.raises(mmdyn.UntrustedXacroError) as err:
        render_xacro(path, **kwargs)
    msg = str(err.value)
    assert str(path) in msg and "trusted=True" in msg and "--trust-xacro" in msg
    for pattern in patterns:
        assert re.search(pattern, msg), (pattern, msg)
    return msg


# ----------------------------------------------------------------------------- xacro: code
@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("python.__import__('os').system('touch PWNED')", r"'python' namespace"),
        ("python.open('/etc/passwd').read()", r"'python' namespace"),
        ("__import__('os').getcwd()", r"names starting with '_' \('__import__'\)"),
        ("().__class__.__mro__[1].__subclasses__()", r"'__class__'"),
        ("sorted.__globals__", r"'__globals__'"),
        ("xacro.dotify.__init__", r"'__init__'"),
        ("(lambda: 1)()", r"Lambda expressions"),
        ("[c for c in 'ab']", r"ListComp expressions"),
        ("'a'.format(1)", r"'\.format\(\)' of a str"),
        ("math.factorial(10**6)", r"calling 'math.factorial' is not allowed"),
    ],
)
def test_xacro_cannot_reach_python(tmp_path, expression, pattern):
    _refused(_expr(tmp_path, expression), pattern, r"untrusted xacro refused")
    assert not (tmp_path / "PWNED").exists()


def test_restricted_evaluator_does_what_xacro_files_need():
    symbols = {"P": {"a": {"b": 2.5}}, "n": 3, "pi": np.pi}
    assert restricted_eval("-P['a']['b'] * 2 + n**2", symbols) == 4.0
    assert restricted_eval("dict(x=1, y=n)['y'] if n > 2 and not False else 0", symbols) == 3
    assert restricted_eval("atan2(1.0, 1.0)", {"atan2": __import__("math").atan2}) == pytest.approx(np.pi / 4)
    assert restricted_eval("' '.join(['a', str(n)])", symbols) == "a 3"
    assert restricted_eval("'ab'[::-1]", symbols) == "ba"


def test_builtin_xacros_render_identically_trusted_and_restricted():
    # ours are trusted (in-process xacro); the restricted evaluator must give the same bytes
    for name in ("diff", "omni"):
        path = urdf_dir() / f"{name}.urdf.xacro"
        assert render_xacro(path) == render_xacro(path, trusted=False)


def test_power_bomb_is_refused_before_it_runs(tmp_path):
    _refused(_expr(tmp_path, "9**9**9"), r"9 \*\* 387420489 is an integer of more than 4096 bits")


def test_repetition_bomb_is_refused_before_it_runs(tmp_path):
    _refused(_expr(tmp_path, "'x'*10**8"), rf"repeating a str .* more than the {MAX_SEQ} items")
    _refused(_expr(tmp_path, "len(list(range(10**9)))"), r"range\(1000000000,\) has 1000000000 items")


def test_exponential_macro_hits_the_cpu_bound(tmp_path):
    body = """
      <xacro:macro name="m" params="n">
        <xacro:if value="${n > 0}"><xacro:m n="${n-1}"/><xacro:m n="${n-1}"/></xacro:if>
        <link name="l"/>
      </xacro:macro>
      <xacro:m n="40"/>"""
    _refused(_xacro(tmp_path, body), r"xacro expansion exceeded 1 s / 1024 MB", max_seconds=1)


def test_memory_bomb_within_the_caps_hits_the_memory_bound(tmp_path):
    body = """
      <xacro:macro name="m" params="n">
        <xacro:if value="${n > 0}"><xacro:m n="${n-1}"/><xacro:m n="${n-1}"/></xacro:if>
        <link name="${'x'*1000000}"/>
      </xacro:macro>
      <xacro:m n="12"/>"""
    _refused(_xacro(tmp_path, body), r"xacro expansion exceeded \d+ s / 300 MB", max_mb=300)


# ----------------------------------------------------------------------------- xacro: env, files
@pytest.mark.parametrize(
    "ext, pattern",
    [
        ("env HOME", r"\$\(env HOME\) reads the environment"),
        ("optenv HOME nothing", r"\$\(optenv HOME nothing\) reads the environment"),
        ("eval __import__('os').getcwd()", r"runs Python"),
        ("cwd", r"\$\(cwd\) reads the working directory"),
    ],
)
def test_xacro_cannot_read_the_environment(tmp_path, ext, pattern):
    path = _xacro(tmp_path, f'<link name="$({ext})"/>')
    _refused(path, pattern, r"only use \$\(arg NAME\) and \$\(dirname\)")


def test_arg_still_works_untrusted(tmp_path):
    path = _xacro(tmp_path, '<xacro:arg name="n" default="a"/><link name="$(arg n)_${1+1}"/>')
    assert '<link name="b_2"/>' in render_xacro(path, {"n": "b"})


def test_trusted_opt_in_runs_the_file_as_it_is(tmp_path, monkeypatch):
    monkeypatch.setenv("MMDYN_H1_SECRET", "from_env")
    path = _xacro(tmp_path, '<link name="$(env MMDYN_H1_SECRET)"/>')
    _refused(path, r"reads the environment")
    assert '<link name="from_env"/>' in render_xacro(path, trusted=True)
    with pytest.raises(mmdyn.BaseDetectionError):  # expanded (no wheels: that is another matter)
        mmdyn.load(path, trusted=True)
    with pytest.raises(mmdyn.UntrustedXacroError):
        mmdyn.load(path)


def test_cli_trust_xacro_flag(tmp_path, capsys):
    from mmdyn.cli import main

    path = _xacro(tmp_path, '<link name="$(env HOME)"/>')
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "reads the environment" in err and "--trust-xacro" in err
    assert main(["info", str(path), "--trust-xacro"]) == 2
    assert "cannot find the wheel joints" in capsys.readouterr().err


def test_load_yaml_outside_the_folder_tree_is_refused(tmp_path):
    outside = tmp_path / "secret.yaml"
    outside.write_text("key: 1\n")
    inner = tmp_path / "robot"
    inner.mkdir()
    (inner / "mine.yaml").write_text("key: 2\n")
    assert '<link name="2"/>' in render_xacro(_expr(inner, "xacro.load_yaml('mine.yaml')['key']"))
    for spec in (str(outside), "../secret.yaml", "/etc/passwd"):
        _refused(_expr(inner, f"xacro.load_yaml('{spec}')"), r"xacro.load_yaml of .* is outside the folder tree")


def test_include_outside_the_folder_tree_is_refused(tmp_path):
    (tmp_path / "other.xacro").write_text(f'<robot {XACRO_NS}><link name="other"/></robot>')
    inner = tmp_path / "robot"
    inner.mkdir()
    (inner / "ok.xacro").write_text(f'<robot {XACRO_NS}><link name="ok"/></robot>')
    (inner / "link.xacro").symlink_to(tmp_path / "other.xacro")
    assert '<link name="ok"/>' in render_xacro(_xacro(inner, '<xacro:include filename="ok.xacro"/>'))
    for spec in ("../other.xacro", str(tmp_path / "other.xacro"), "link.xacro", "/etc/*"):
        path = _xacro(inner, f'<xacro:include filename="{spec}"/>')
        _refused(path, r"xacro:include of .* is outside the folder tree")


def test_xml_entities_are_inert_and_billion_laughs_is_stopped(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    xxe = tmp_path / "xxe.urdf"
    xxe.write_text(
        f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY s SYSTEM "file://{secret}">]>'
        '<robot name="&s;"><link name="a"/></robot>'
    )
    with pytest.raises(mmdyn.DescriptionError, match="not well-formed XML") as err:
        mmdyn.load(xxe)
    assert "TOPSECRET" not in str(err.value)
    lol = '<!ENTITY l0 "lol">' + "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    laughs = tmp_path / "laughs.urdf"
    laughs.write_text(f'<?xml version="1.0"?><!DOCTYPE r [{lol}]><robot name="&l9;"><link name="a"/></robot>')
    with pytest.raises(mmdyn.DescriptionError, match="not well-formed XML.*amplification"):
        mmdyn.load(laughs)
    laughs_x = tmp_path / "laughs.urdf.xacro"
    laughs_x.write_text(f'<?xml version="1.0"?><!DOCTYPE r [{lol}]><robot name="&l9;" {XACRO_NS}/>')
    with pytest.raises(mmdyn.DescriptionError, match="amplification"):
        render_xacro(laughs_x)


# ----------------------------------------------------------------------------- parameter YAML
def test_parameter_yaml_cannot_run_code_after_xacro_registered_its_tags(tmp_path):
    import xacro

    yaml_file = tmp_path / "units.yaml"
    yaml_file.write_text("a: !degrees 180\n")
    xacro.load_yaml(str(yaml_file))  # what xacro does: evaluating tags on yaml.SafeLoader
    try:
        mmdyn.load("diff")
        assert yaml.safe_load("a: !degrees 1+1")["a"] == pytest.approx(np.pi / 90)  # the hole
        marker = tmp_path / "PWNED"
        for text, tag in (
            ("chassis: !degrees 1+1\n", "'!degrees'"),
            (f"chassis: !!python/object/apply:os.system ['touch {marker}']\n", "python/object"),
        ):
            bad = tmp_path / "bad.yaml"
            bad.write_text(text)
            with pytest.raises(mmdyn.ParameterError, match=f"uses the YAML tag .*{re.escape(tag)}.* is data"):
                mmdyn.load("diff", params=bad)
        assert not marker.exists()
    finally:
        yaml.SafeLoader.yaml_constructors = dict(yaml.constructor.SafeConstructor.yaml_constructors)
        del yaml.SafeLoader.yaml_constructors


def test_mmdyn_xacro_rendering_leaves_yaml_safeloader_as_it_was():
    before = "!degrees" in yaml.SafeLoader.yaml_constructors
    render_xacro(urdf_dir() / "diff.urdf.xacro")  # calls xacro.load_yaml
    assert ("!degrees" in yaml.SafeLoader.yaml_constructors) == before


def test_parameter_yaml_alias_bomb_is_refused(tmp_path):
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    with pytest.raises(mmdyn.ParameterError, match=r"bomb.yaml: the YAML expands .* more than 100000 values"):
        mmdyn.load("diff", params=bomb)
    assert safe_load_yaml("x: [1, 2]\ny: 2020-01-01\n")["x"] == [1, 2]


# ----------------------------------------------------------------------------- physical validity
@pytest.fixture(scope="module")
def omni_urdf() -> str:
    return mmdyn.load("omni").description.urdf


def _with(tmp_path: Path, urdf: str, old: str, new: str, name: str = "mine.urdf") -> Path:
    assert old in urdf
    path = tmp_path / name
    path.write_text(urdf.replace(old, new, 1))
    return path


CHASSIS_MASS = '<mass value="11.8316"/>'
CHASSIS_INERTIA = '<inertia ixx="0.0127" ixy="0" ixz="0" iyy="0.0127" iyz="0" izz="0.011528125"/>'


@pytest.mark.parametrize(
    "mass, condition, detail",
    [
        ("nan", "finiteness", "mass = nan kg is not a finite number"),
        ("inf", "finiteness", "mass = inf kg is not a finite number"),
        ("-11.8", "mass", "mass = -11.8 kg is negative"),
    ],
)
def test_bad_mass_is_refused_naming_the_link(tmp_path, omni_urdf, mass, condition, detail):
    path = _with(tmp_path, omni_urdf, CHASSIS_MASS, f'<mass value="{mass}"/>')
    with pytest.raises(mmdyn.NonPhysicalInertiaError) as err:
        mmdyn.load(path)
    assert err.value.link == "chassis" and err.value.condition == condition
    assert detail in str(err.value) and "mine.urdf" in str(err.value)


def test_non_finite_inertia_or_com_is_refused(tmp_path, omni_urdf):
    path = _with(tmp_path, omni_urdf, CHASSIS_INERTIA, CHASSIS_INERTIA.replace('izz="0.011528125"', 'izz="inf"'))
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match=r"link 'chassis' is not physical: finiteness .*not finite"):
        mmdyn.load(path)
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match="NaN and infinity cannot be simulated"):
        mmdyn.load(path, allow_nonphysical={"chassis": "not even with a reason"})
    path = _with(
        tmp_path,
        omni_urdf,
        '<origin rpy="0 0 0" xyz="0 0 0"/>\n      ' + CHASSIS_MASS,
        '<origin rpy="0 0 0" xyz="0 nan 0"/>\n      ' + CHASSIS_MASS,
    )
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match=r"'chassis'.*centre of mass = \[0.0, nan, 0.0\]"):
        mmdyn.load(path)
    path = _with(tmp_path, omni_urdf, 'xyz="0 0 0"/>\n      ' + CHASSIS_MASS, 'xyz="0 zero 0"/>\n      ' + CHASSIS_MASS)
    with pytest.raises(
        mmdyn.DescriptionError, match=r"link 'chassis': <inertial><origin> xyz='0 zero 0' is not 3 numbers"
    ):
        mmdyn.load(path)


def test_non_positive_definite_inertia_is_refused_and_can_be_allowed_per_link(tmp_path, omni_urdf):
    path = _with(tmp_path, omni_urdf, CHASSIS_INERTIA, CHASSIS_INERTIA.replace('ixy="0"', 'ixy="0.02"'))
    with pytest.raises(mmdyn.NonPhysicalInertiaError) as err:
        mmdyn.load(path)
    assert err.value.link == "chassis" and err.value.condition == "positive definiteness"
    assert "the smallest is negative" in str(err.value) and "allow_nonphysical={'chassis'" in str(err.value)
    robot = mmdyn.load(path, allow_nonphysical={"chassis": "testing a broken file"})
    assert [(v.link, v.condition) for v in robot.description.waived] == [("chassis", "positive definiteness")]
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match="'chassis'"):  # scoped: another link does not help
        mmdyn.load(path, allow_nonphysical={"link1": "testing"})
    with pytest.raises(mmdyn.ParameterError, match="allow_nonphysical names 'chasis', which are not links"):
        mmdyn.load(path, allow_nonphysical={"chasis": "typo"})
    with pytest.raises(mmdyn.ParameterError, match=r"allow_nonphysical\['chassis'\] needs a reason"):
        mmdyn.load(path, allow_nonphysical={"chassis": ""})


def test_rounding_size_violations_are_tolerated_and_larger_ones_are_not(tmp_path, omni_urdf):
    # TIAGo's antennas: 1 mg, principal moments (-3.5e-8, 3.5e-8, 9.1e-8) kg·m²
    tiny = '<mass value="1e-6"/>\n      <inertia ixx="3.5e-8" ixy="0" ixz="0" iyy="9.1e-8" iyz="0" izz="{}"/>'
    ok = _with(tmp_path, omni_urdf, CHASSIS_MASS + "\n      " + CHASSIS_INERTIA, tiny.format("-3.5e-8"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mmdyn.load(ok)
    bad = _with(tmp_path, omni_urdf, CHASSIS_MASS + "\n      " + CHASSIS_INERTIA, tiny.format("-1e-6"))
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match="'chassis'.*positive definiteness"):
        mmdyn.load(bad)


def test_tiago_loads_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = mmdyn.load("tiago")
    assert robot.nv == 51


def test_triangle_waiver_does_not_hide_a_negative_principal_moment():
    robot = mmdyn.load("diff")  # Table 1 waiver: still works, inertias as printed
    assert {(v.link, v.condition) for v in robot.description.waived} == {
        ("link1", "triangle inequality"),
        ("link2", "triangle inequality"),
    }
    assert np.allclose(np.diag(robot.description.links["link1"].inertia), [0.0003358, 0.016, 0.017], rtol=0, atol=0)
    with pytest.raises(mmdyn.NonPhysicalInertiaError) as err:
        mmdyn.load("diff", params={"arm": {"link1": {"ixy": 0.003}}})
    assert err.value.link == "link1" and err.value.condition == "positive definiteness"
    assert "waive_physicality entry covers the triangle inequality only" in str(err.value)


def test_triangle_warning_in_a_user_file_points_at_the_callers_line(tmp_path):
    path = tmp_path / "diff_copy.urdf"
    path.write_text(mmdyn.load("diff").description.urdf)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mmdyn.load(path)
    ours = [w for w in caught if issubclass(w.category, mmdyn.MmdynWarning)]
    assert ours and "link1: triangle inequality" in str(ours[0].message)
    assert ours[0].filename == __file__
    robot = mmdyn.load(path, allow_nonphysical={"link1": "Table 1", "link2": "Table 1"})
    assert len(robot.description.waived) == 2
    with pytest.raises(mmdyn.NonPhysicalDescriptionError, match=r"'link1'.*triangle inequality.*allow_nonphysical="):
        mmdyn.load(path, strict_inertia=True)


@pytest.mark.parametrize("radius", ["0", "-0.05", "nan"])
def test_zero_negative_or_nan_cylinder_radius_is_refused(tmp_path, omni_urdf, radius):
    wheel = omni_urdf.index('<link name="wheel1_link">')
    m = re.compile(r'radius="([^"]+)"').search(omni_urdf, wheel)
    text = omni_urdf[: m.start()] + f'radius="{radius}"' + omni_urdf[m.end() :]
    path = tmp_path / "wheels.urdf"
    path.write_text(text)
    with pytest.raises(mmdyn.DescriptionError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert "link 'wheel1_link'" in msg and f"radius='{radius}'" in msg and "must be a finite length > 0 m" in msg


# ----------------------------------------------------------------------------- files and meshes
def test_missing_file_says_file_not_found(tmp_path, capsys):
    for name in ("/no/such.urdf", str(tmp_path / "missing.xacro"), "robot.urdf"):
        with pytest.raises(mmdyn.DescriptionError, match=f"file not found: {re.escape(name)}"):
            mmdyn.load(name)
    with pytest.raises(mmdyn.UnknownRobotError, match="unknown robot 'dif'"):
        mmdyn.load("dif")
    with pytest.raises(mmdyn.DescriptionError, match="is a folder; give the path of a .urdf or .xacro file"):
        mmdyn.load(tmp_path)
    r = subprocess.run([sys.executable, "-m", "mmdyn", "info", "/no/such.urdf"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.strip() == (
        "mmdyn info: error: file not found: /no/such.urdf (robot file); check the path, or give a "
        "built-in robot name (`mmdyn robots` lists them)"
    )


def test_missing_package_mesh_names_the_mesh_and_the_fix(tmp_path):
    tiago = describe("tiago")
    copy = tmp_path / "tiago.urdf"
    copy.write_text(tiago.urdf)
    robot = mmdyn.load(copy)
    with pytest.raises(mmdyn.MeshNotFoundError) as err:
        build_geometry(robot.description, robot.model)
    msg = str(err.value)
    assert "package://example-robot-data/robots/tiago_description/meshes/" in msg and "of link 'base_link'" in msg
    assert "package_dirs=" in msg and "--package-dir" in msg and str(tmp_path) in msg
    fixed = mmdyn.load(copy, package_dirs=[tiago.package_dirs[0]])
    assert build_geometry(fixed.description, fixed.model).ngeoms > 0
