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
        ("eval __import__('os').getcwd()", r"runs Python"),
        ("cwd", r"\$\(cwd\) reads the working directory"),
        ("anon x", r"\$\(anon x\) is not supported"),
    ],
)
def test_xacro_cannot_read_the_environment(tmp_path, ext, pattern):
    path = _xacro(tmp_path, f'<link name="$({ext})"/>')
    _refused(path, pattern, r"only use \$\(arg NAME\), \$\(dirname\), \$\(find PKG\)")


def test_env_and_optenv_see_only_what_xacro_env_gives(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME_SECRET_X", "leaked")
    path = _xacro(tmp_path, '<link name="$(env HOME_SECRET_X)"/>')
    with pytest.raises(mmdyn.XacroSubstitutionError, match=r"'HOME_SECRET_X'.*--xacro-env HOME_SECRET_X=VALUE"):
        render_xacro(path)
    assert '<link name="given"/>' in render_xacro(path, xacro_env={"HOME_SECRET_X": "given"})
    opt = _xacro(tmp_path, '<link name="$(optenv HOME_SECRET_X nothing)"/>')
    assert '<link name="nothing"/>' in render_xacro(opt)  # the default, never the environment


def test_arg_still_works_untrusted(tmp_path):
    path = _xacro(tmp_path, '<xacro:arg name="n" default="a"/><link name="$(arg n)_${1+1}"/>')
    assert '<link name="b_2"/>' in render_xacro(path, {"n": "b"})


def test_trusted_opt_in_runs_the_file_as_it_is(tmp_path, monkeypatch):
    monkeypatch.setenv("MMDYN_H1_SECRET", "from_env")
    path = _xacro(tmp_path, '<link name="$(env MMDYN_H1_SECRET)"/>')
    with pytest.raises(mmdyn.XacroSubstitutionError, match=r"reads the environment variable 'MMDYN_H1_SECRET'"):
        render_xacro(path)  # sandboxed: never the environment
    assert '<link name="from_env"/>' in render_xacro(path, trusted=True)
    with pytest.raises(mmdyn.BaseDetectionError):  # expanded (no wheels: that is another matter)
        mmdyn.load(path, trusted=True)
    with pytest.raises(mmdyn.XacroSubstitutionError):
        mmdyn.load(path)


def test_cli_trust_xacro_flag(tmp_path, capsys):
    from mmdyn.cli import main

    path = _xacro(tmp_path, '<link name="$(env HOME)"/>')
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "reads the environment variable 'HOME'" in err
    assert "--xacro-env HOME=VALUE" in err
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


# ----------------------------------------------------------------------------- one truth about the model
# urdfdom (which builds the Pinocchio model) drops an <inertial> it cannot parse and ignores XML
# namespaces; mmdyn's parse must refuse what urdfdom would read differently, and the model Pinocchio
# built is compared with mmdyn's parse after the build.
WHEEL1_AXIS = '<axis xyz="0 0 1"/>\n    <limit effort="3.0" velocity="100.0"/>'


@pytest.mark.parametrize("value", [" 1.308 ", "1.308 ", "1_308", "１.308", "0x10", "1,3"])
def test_mass_that_urdfdom_cannot_parse_is_refused_naming_the_attribute(tmp_path, omni_urdf, value):
    path = _with(tmp_path, omni_urdf, CHASSIS_MASS, f'<mass value="{value}"/>')
    with pytest.raises(mmdyn.DescriptionError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert f"link 'chassis': <inertial><mass value={value!r}>: not a plain number" in msg
    assert "write a plain decimal number such as 1.308" in msg and len(msg.splitlines()) == 1


@pytest.mark.parametrize(
    "old, new, where",
    [
        (CHASSIS_INERTIA, CHASSIS_INERTIA.replace('ixx="0.0127"', 'ixx="0.0127 "'), "<inertia ixx='0.0127 '>"),
        (CHASSIS_INERTIA, CHASSIS_INERTIA.replace('izz="0.011528125"', 'izz="0.011_528"'), "<inertia izz='0.011_528'>"),
        ('xyz="0 0 0"/>\n      ' + CHASSIS_MASS, 'xyz="0 0 ０"/>\n      ' + CHASSIS_MASS, "xyz='0 0 ０' is not 3"),
        (
            WHEEL1_AXIS,
            WHEEL1_AXIS.replace('effort="3.0"', 'effort="3_0"'),
            "joint 'wheel1_joint': <limit effort='3_0'>",
        ),
        (WHEEL1_AXIS, WHEEL1_AXIS.replace('velocity="100.0"', 'velocity=" 100"'), "<limit velocity=' 100'>"),
        (WHEEL1_AXIS, WHEEL1_AXIS.replace('xyz="0 0 1"', 'xyz="0 0 １"'), "joint 'wheel1_joint': <axis xyz='0 0 １'"),
    ],
)
def test_any_number_urdfdom_cannot_parse_is_refused(tmp_path, omni_urdf, old, new, where):
    with pytest.raises(mmdyn.DescriptionError, match="not a plain number") as err:
        mmdyn.load(_with(tmp_path, omni_urdf, old, new))
    assert where in str(err.value)


def test_inertial_that_urdfdom_would_drop_is_refused(tmp_path, omni_urdf):
    cases = [
        (CHASSIS_MASS, "", "has no <mass value=...>"),
        (CHASSIS_MASS, "<mass/>", "has no <mass value=...>"),
        (CHASSIS_INERTIA, "", "has no <inertia>"),
        (CHASSIS_INERTIA, CHASSIS_INERTIA.replace(' ixy="0"', ""), "<inertia> lacks ixy"),
    ]
    for old, new, pattern in cases:
        with pytest.raises(mmdyn.DescriptionError, match=rf"link 'chassis': <inertial> {re.escape(pattern)}.*drop"):
            mmdyn.load(_with(tmp_path, omni_urdf, old, new))


@pytest.mark.parametrize(
    "old, new, element",
    [
        ("<inertial>\n      <origin", '<inertial xmlns="urn:x">\n      <origin', "inertial"),
        ('<link name="chassis">', '<link name="chassis" xmlns="urn:x">', "link"),
        (CHASSIS_MASS, '<mass xmlns="urn:x" value="-5"/>', "mass"),
        (CHASSIS_MASS, '<x:mass xmlns:x="urn:x" value="-5"/>', "mass"),
        (
            '<joint name="wheel1_joint" type="continuous">',
            '<joint xmlns="urn:x" name="wheel1_joint" type="continuous">',
            "joint",
        ),
    ],
)
def test_urdf_elements_in_an_xml_namespace_are_refused(tmp_path, omni_urdf, old, new, element):
    with pytest.raises(mmdyn.DescriptionError) as err:
        mmdyn.load(_with(tmp_path, omni_urdf, old, new))
    msg = str(err.value)
    assert f"<{element}> is in the XML namespace 'urn:x'" in msg and "urdfdom" in msg and "remove the xmlns" in msg


def test_a_default_namespace_on_the_robot_is_refused(tmp_path, omni_urdf):
    path = _with(tmp_path, omni_urdf, '<robot name="omni"', '<robot xmlns="urn:x" name="omni"')
    with pytest.raises(mmdyn.DescriptionError, match=r"<robot> is in the XML namespace 'urn:x'"):
        mmdyn.load(path)


def _lenient_parse(monkeypatch):
    """mmdyn's parse as it was (Python's float(), namespaces skipped): the model check must catch it."""
    import mmdyn.description.urdf as urdf_module

    class Lenient:
        @staticmethod
        def fullmatch(text):
            try:
                float(text)
            except ValueError:
                return None
            return True

    monkeypatch.setattr(urdf_module, "_PLAIN_NUMBER", Lenient)
    monkeypatch.setattr(urdf_module, "_check_namespaces", lambda root, source: None)


@pytest.mark.parametrize("value", [" 1.308 ", "1_308", "１.308"])
def test_model_check_catches_a_mass_urdfdom_dropped(tmp_path, omni_urdf, monkeypatch, value):
    _lenient_parse(monkeypatch)
    path = _with(tmp_path, omni_urdf, CHASSIS_MASS, f'<mass value="{value}"/>')
    with pytest.raises(mmdyn.ModelMismatchError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert err.value.element == "link 'chassis'" and err.value.quantity == "mass"  # lumped into base_link's body
    mass = f"{float(value):.12g}"  # what Python's float() makes of it (1_308: 1308)
    assert (
        f"link 'chassis' has mass {mass} kg in the file as mmdyn reads it but 0 kg in the model Pinocchio built" in msg
    )
    assert (
        f"(urdfdom: Inertial: mass [{value}] is not a float; Could not parse inertial element for Link [chassis]" in msg
    )
    assert "write plain numbers" in msg and len(msg.splitlines()) == 1


@pytest.mark.parametrize(
    "old, new, quantity, file_value, model_value",
    [
        ("<inertial>\n      <origin", '<inertial xmlns="urn:x">\n      <origin', "mass", 0.0, 11.8316),
        # urdfdom keeps the mass it read before the bad entry and drops the tensor
        (CHASSIS_INERTIA, CHASSIS_INERTIA.replace('ixx="0.0127"', 'ixx="0.0127 "'), "rotational inertia", None, None),
        ('xyz="0 0 0"/>\n      ' + CHASSIS_MASS, 'xyz="0 0 ０"/>\n      ' + CHASSIS_MASS, "mass", 11.8316, 0.0),
    ],
)
def test_model_check_catches_what_only_one_reader_saw(
    tmp_path, omni_urdf, monkeypatch, old, new, quantity, file_value, model_value
):
    _lenient_parse(monkeypatch)
    with pytest.raises(mmdyn.ModelMismatchError) as err:
        mmdyn.load(_with(tmp_path, omni_urdf, old, new))
    assert err.value.quantity.startswith(quantity) and "chassis" in err.value.element
    if file_value is not None:
        assert err.value.file_value == pytest.approx(file_value) and err.value.model_value == pytest.approx(model_value)


def test_model_check_compares_inertia_axes_limits_and_tree():
    from dataclasses import replace

    from mmdyn.description.consistency import check_model
    from mmdyn.description.urdf import JointLimit, LinkInertial

    robot = mmdyn.load("omni")
    desc, model = robot.description, robot.model
    check_model(desc, model)  # agrees
    link1 = desc.links["link1"]
    cases = [
        (
            {"links": {**desc.links, "link1": LinkInertial(link1.mass * (1 + 1e-6), link1.com, link1.inertia)}},
            "link 'link1'",
            "mass",
        ),
        (
            {"links": {**desc.links, "link1": LinkInertial(link1.mass, link1.com + 0.01, link1.inertia)}},
            "link 'link1'",
            "first moment",
        ),
        (
            {"links": {**desc.links, "link1": LinkInertial(link1.mass, link1.com, link1.inertia * 1.01)}},
            "link 'link1'",
            "rotational inertia",
        ),
        (
            {"joint_axes": {**desc.joint_axes, "q1_joint": np.array([0.0, 1.0, 0.0])}},
            "joint 'q1_joint'",
            "the unit axis",
        ),
        (
            {"joint_limits": {**desc.joint_limits, "q1_joint": JointLimit(effort=12345.0)}},
            "joint 'q1_joint'",
            "the effort limit",
        ),
        (
            {"joint_limits": {**desc.joint_limits, "q1_joint": JointLimit(velocity=0.5)}},
            "joint 'q1_joint'",
            "the velocity limit",
        ),
        (
            {"joint_limits": {**desc.joint_limits, "q1_joint": JointLimit(lower=-0.123)}},
            "joint 'q1_joint'",
            "the lower position limit",
        ),
        ({"joint_parents": {**desc.joint_parents, "q2_joint": "link1"}}, "joint 'q2_joint'", "the parent joint"),
        ({"link_names": (*desc.link_names, "ghost")}, "link 'ghost'", "the links"),
        ({"joint_order": (*desc.joint_order, "ghost_joint")}, "joint 'ghost_joint'", "the movable joints"),
    ]
    for change, element, quantity in cases:
        with pytest.raises(mmdyn.ModelMismatchError) as err:
            check_model(replace(desc, **change), model)
        assert err.value.element == element and err.value.quantity.startswith(quantity), (change, str(err.value))
        assert "in the file as mmdyn reads it but" in str(err.value)


def test_model_check_refuses_a_non_physical_body_and_keeps_waivers():
    from dataclasses import replace

    import pinocchio as pin

    from mmdyn.description.consistency import check_model
    from mmdyn.description.urdf import LinkInertial

    robot = mmdyn.load("diff")  # link1/link2 waived (Table 1): their bodies are accepted
    check_model(robot.description, robot.model)
    omni = mmdyn.load("omni")
    model = omni.model.copy()
    j = model.getJointId("q1_joint")
    params = np.asarray(model.inertias[j].toDynamicParameters()).copy()
    params[4] = -abs(params[4]) - 1.0  # Ixx < 0
    model.inertias[j] = pin.Inertia.FromDynamicParameters(params)
    # the description made to agree with the broken model, so only the physical check can object
    y = model.frames[model.getFrameId("link1")].placement.actInv(model.inertias[j])
    desc = replace(
        omni.description, links={**omni.description.links, "link1": LinkInertial(y.mass, y.lever, y.inertia)}
    )
    with pytest.raises(mmdyn.NonPhysicalDescriptionError, match="link1.*pseudo-inertia whose smallest eigenvalue"):
        check_model(desc, model)


@pytest.mark.parametrize("axis", ["0 0 0", "0.0 -0 0e3", "nan 0 1"])
def test_zero_or_non_finite_joint_axis_is_refused(tmp_path, omni_urdf, axis):
    path = _with(tmp_path, omni_urdf, WHEEL1_AXIS, WHEEL1_AXIS.replace('xyz="0 0 1"', f'xyz="{axis}"'))
    with pytest.raises(mmdyn.DescriptionError) as err:
        mmdyn.load(path)
    assert f"joint 'wheel1_joint': <axis xyz={axis!r}>: a joint axis must be a finite non-zero vector" in str(err.value)


def test_non_unit_axis_is_normalised_as_pinocchio_does(tmp_path, omni_urdf):
    path = _with(tmp_path, omni_urdf, WHEEL1_AXIS, WHEEL1_AXIS.replace('xyz="0 0 1"', 'xyz="0 0 2.5"'))
    robot = mmdyn.load(path)  # the model check compares the normalised axis with Pinocchio's
    assert robot.description.joint_axes["wheel1_joint"].tolist() == [0.0, 0.0, 1.0]
    ref = mmdyn.load("omni")
    q, eta = ref.neutral(), np.full(ref.n_eta, 0.3)
    tau = np.ones(ref.nu)
    assert np.allclose(robot.eta_dot(q, eta, tau), ref.eta_dot(q, eta, tau), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("value", ["0", "abc", "nan", "-0.0", "inf", "1_0"])
def test_bad_mechanical_reduction_names_the_transmission(tmp_path, omni_urdf, value):
    old = '<actuator name="wheel1_joint_motor">\n      <mechanicalReduction>1</mechanicalReduction>'
    path = _with(tmp_path, omni_urdf, old, old.replace(">1<", f">{value}<"))
    with pytest.raises(mmdyn.DescriptionError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert f"transmission 'wheel1_joint_transmission': <mechanicalReduction>{value}</mechanicalReduction>" in msg
    assert len(msg.splitlines()) == 1
    ok = _with(tmp_path, omni_urdf, old, old.replace(">1<", ">\n  2.5\n  <"), name="ok.urdf")  # element text: spaces ok
    assert mmdyn.load(ok).description.actuators[0].reduction == 2.5


def _chain(n: int, fixed: bool = True, star: bool = False) -> str:
    inertial = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'
    links = "".join(f'<link name="l{i}">{inertial}</link>' for i in range(n + 1))
    kind = "fixed" if fixed else "revolute"
    extra = "" if fixed else '<axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/>'
    joints = "".join(
        f'<joint name="j{i}" type="{kind}"><parent link="l{0 if star else i}"/><child link="l{i + 1}"/>{extra}</joint>'
        for i in range(n)
    )
    return f'<robot name="chain">{links}{joints}</robot>'


def test_descriptions_over_the_size_limits_are_refused_before_pinocchio(tmp_path, monkeypatch):
    import pinocchio as pin

    from mmdyn.description import urdf as urdf_module

    big = tmp_path / "chain.urdf"
    big.write_text(_chain(100_000))
    built = []  # refused before Pinocchio: its model builder is never called (not a timing)
    real_build = pin.buildModelFromXML
    monkeypatch.setattr(pin, "buildModelFromXML", lambda *a, **k: built.append(1) or real_build(*a, **k))
    with pytest.raises(mmdyn.DescriptionTooLargeError, match=r"100001 links, more than mmdyn's limit of 2000"):
        mmdyn.load(big)
    assert built == []
    deep = tmp_path / "deep.urdf"
    deep.write_text(_chain(1500))  # within the link count, too deep
    with pytest.raises(mmdyn.DescriptionTooLargeError, match=r"1501 links deep \(link 'l1500'\), more than .* 500"):
        mmdyn.load(deep)
    wide = tmp_path / "wide.urdf"
    wide.write_text(_chain(250, fixed=False, star=True))  # shallow, but 250 movable joints
    with pytest.raises(mmdyn.DescriptionTooLargeError, match=r"250 movable \(non-fixed\) joints, more than .* 200"):
        mmdyn.load(wide)
    ok = tmp_path / "ok.urdf"
    ok.write_text(_chain(urdf_module.MAX_DEPTH - 1))  # at the limit: parsed and built
    with pytest.raises(mmdyn.BaseDetectionError):  # (no wheels: another matter)
        mmdyn.load(ok)
    assert built, "the patched builder is the one mmdyn calls"
    r = subprocess.run([sys.executable, "-m", "mmdyn", "info", str(big)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("mmdyn info: error: ") and len(r.stderr.splitlines()) == 1


@pytest.mark.parametrize(
    "robot, shown", [(123, "int 123"), (None, "NoneType None"), (b"diff", "bytes b'diff'"), (1.5, "float 1.5")]
)
def test_robot_that_is_not_a_name_or_path_is_named(robot, shown):
    with pytest.raises(mmdyn.RobotArgumentError) as err:
        mmdyn.load(robot)
    assert f"robot must be a built-in name or a path to a .urdf/.xacro file, got {shown}" in str(err.value)
    assert isinstance(err.value, mmdyn.MmdynError) and isinstance(err.value, TypeError)


def test_empty_robot_name_is_named(capsys):
    from mmdyn.cli import main

    for empty in ("", "  "):
        with pytest.raises(mmdyn.RobotArgumentError, match="empty robot name"):
            mmdyn.load(empty)
    assert main(["info", ""]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mmdyn info: error: empty robot name") and "is a folder" not in err
