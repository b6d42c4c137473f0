"""The xacro sandbox holds by mechanism, not by pattern (issue 22, item 2).

Every class of attack found against the restricted xacro renderer, each with at least
three variants: (1) reading outside the robot's allowed roots (a xacro saved in ``~`` or
``~/Downloads``, a link out of the package, a sibling folder sharing the prefix, a
dot-file); (2) a YAML error quoting the file; (3) the evaluator's caps bypassed through
builtins (``%`` widths, functions as values, deep nesting, ``xacro.arg``); (4) the child's
audit hook and resource limits, tested as if the evaluator were bypassed; (5) the parent's
bounded reading of the child.  A fake home folder (``HOME`` under ``tmp_path``) stands in
for the real one.  The invariant test and the property-based tests of the evaluator are at
the end.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import mmdyn
from mmdyn.description import render_xacro, sandbox, urdf, urdf_dir
from mmdyn.description.sandbox import MAX_DEPTH, MAX_INT_BITS, MAX_SEQ, RestrictedError, restricted_eval

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
SECRET = "ghp_9f3c2a71TOPSECRETtoken"


def _xacro(folder: Path, body: str, name: str = "robot.urdf.xacro") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="x" {XACRO_NS}>\n{body}\n</robot>\n')
    return path


def _expr(folder: Path, expression: str, name: str = "robot.urdf.xacro") -> Path:
    return _xacro(folder, f'<link name="${{{expression}}}"/>', name)


def _refused(path: Path, *patterns: str, **kwargs) -> str:
    with pytest.raises(mmdyn.UntrustedXacroError) as err:
        render_xacro(path, **kwargs)
    msg = str(err.value)
    assert str(path) in msg and "trusted=True" in msg and "--trust-xacro" in msg, msg
    for pattern in patterns:
        assert re.search(pattern, msg), (pattern, msg)
    assert SECRET not in msg
    return msg


@pytest.fixture
def home(tmp_path, monkeypatch):
    """A fake home folder with the secrets an attacker wants (``~/.ssh``, ``~/.git-credentials``,
    ``~/.env``, a plain ``~/notes.yaml``), set as ``HOME``."""
    home = tmp_path / "home"
    (home / ".ssh").mkdir(parents=True)
    (home / ".ssh" / "id_ed25519").write_text(f"key: {SECRET}\n")
    (home / ".git-credentials").write_text(f"token: {SECRET}\n")
    (home / ".env").write_text(f"GITHUB_TOKEN: {SECRET}\n")
    (home / "notes.yaml").write_text(f"token: {SECRET}\n")
    monkeypatch.setenv("HOME", str(home))
    return home


# ----------------------------------------------------------------------------- 1. allowed roots
@pytest.mark.parametrize(
    "spec",
    [".ssh/id_ed25519", "~/.ssh/id_ed25519", "notes.yaml", ".env"],
    ids=["ssh-key", "ssh-key-absolute", "plain-file-beside", "dot-env"],
)
def test_a_xacro_straight_in_home_reads_nothing_beside_it(home, spec):
    spec = spec.replace("~", str(home))
    path = _expr(home, f"xacro.load_yaml('{spec}')['key']")
    _refused(path, r"xacro.load_yaml of .* is outside the folder tree", r"move the robot into a folder of its own")


@pytest.mark.parametrize(
    "body",
    [
        "<link name=\"${xacro.load_yaml('../.git-credentials')['token']}\"/>",
        "<link name=\"${xacro.load_yaml('../.ssh/id_ed25519')['key']}\"/>",
        '<xacro:include filename="../.env"/>',
        '<xacro:include filename="../*"/>',
    ],
    ids=["git-credentials", "ssh-key", "include-env", "include-glob"],
)
def test_a_xacro_in_downloads_cannot_climb_to_home(home, body):
    path = _xacro(home / "Downloads", body)
    _refused(path, r"(xacro.load_yaml|xacro:include) of .* is outside the folder tree")


def test_a_link_inside_the_package_pointing_home_is_followed_and_refused(home):
    pkg = home / "ws" / "src" / "bot"
    (pkg / "config").mkdir(parents=True)
    (pkg / "package.xml").write_text("<package><name>bot</name></package>")
    (pkg / "config" / "secrets.yaml").symlink_to(home / ".env")
    (pkg / "config" / "notes.yaml").symlink_to(home / "notes.yaml")
    (pkg / "urdf.xacro").symlink_to(home / ".env")
    (pkg / "config" / "ok.yaml").write_text("name: fine\n")
    # the own root is the package (package.xml above the xacro): its config/ is readable
    ok = _expr(pkg / "urdf", "xacro.load_yaml('../config/ok.yaml')['name']")
    assert '<link name="fine"/>' in render_xacro(ok)
    for spec, expr in [
        ("../config/secrets.yaml", "xacro.load_yaml('{}')['GITHUB_TOKEN']"),
        ("../config/notes.yaml", "xacro.load_yaml('{}')['token']"),
    ]:
        msg = _refused(_expr(pkg / "urdf", expr.format(spec)), r"is outside the folder tree", r"it leads to")
        assert str(home) in msg
    _refused(_xacro(pkg / "urdf", '<xacro:include filename="../urdf.xacro"/>'), r"xacro:include of .* leads to")


def test_a_sibling_folder_sharing_the_prefix_is_outside(tmp_path):
    robot, evil = tmp_path / "x" / "robot", tmp_path / "x" / "robot-evil"
    evil.mkdir(parents=True)
    (evil / "p.yaml").write_text(f"v: {SECRET}\n")
    (tmp_path / "x" / "robot.yaml").write_text(f"v: {SECRET}\n")
    for spec in ("../robot-evil/p.yaml", str(evil / "p.yaml"), "../robot.yaml"):
        _refused(_expr(robot, f"xacro.load_yaml('{spec}')['v']"), r"is outside the folder tree")
    allowed = sandbox.Allowed([str(robot)])
    assert allowed.root_of(str(robot / "a.yaml")) == str(robot.resolve())
    assert allowed.root_of(str(evil / "p.yaml")) is None and allowed.root_of(str(robot) + "-evil") is None


def test_dot_files_inside_the_package_are_refused(tmp_path):
    robot = tmp_path / "robot"
    (robot / ".git").mkdir(parents=True)
    (robot / ".git" / "config.yaml").write_text(f"v: {SECRET}\n")
    (robot / ".env").write_text(f"v: {SECRET}\n")
    (robot / "sub").mkdir()
    (robot / "sub" / ".hidden.yaml").write_text(f"v: {SECRET}\n")
    for spec in (".env", ".git/config.yaml", "sub/.hidden.yaml"):
        _refused(_expr(robot, f"xacro.load_yaml('{spec}')['v']"), r"is a dot-file or lies in a dot-folder")


def test_package_dirs_are_roots_and_a_home_package_dir_is_not(home, tmp_path):
    shared = tmp_path / "share"
    (shared / "arms" / "config").mkdir(parents=True)
    (shared / "arms" / "config" / "arm.yaml").write_text("reach: 7\n")
    robot = _expr(tmp_path / "robot", f"xacro.load_yaml('{shared}/arms/config/arm.yaml')['reach']")
    _refused(robot, r"is outside the folder tree")
    assert '<link name="7"/>' in render_xacro(robot, package_dirs=[shared])
    leak = _expr(tmp_path / "robot2", f"xacro.load_yaml('{home}/notes.yaml')['token']")
    _refused(leak, r"is outside the folder tree", package_dirs=[home])  # ~ is never a root


def test_cli_info_of_a_home_xacro_is_one_line(home, capsys):
    from mmdyn.cli import main

    path = _expr(home, "xacro.load_yaml('.ssh/id_ed25519')['key']")
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("mmdyn info: error: ")
    assert "move the robot into a folder of its own" in err and SECRET not in err


# ----------------------------------------------------------------------------- 2. YAML errors
@pytest.mark.parametrize(
    "text, where",
    [
        (f"user: me\npassword: {SECRET}: x\n", "line 2, column 37"),
        (f'token: "{SECRET}\n', "line 2"),
        (f"token: !{SECRET} 1\n", "line 1"),
        (f"{SECRET}\tx: [\n", "line 1"),
        (f"k: {SECRET}\n- x\n", "line 2"),
    ],
    ids=["mapping-in-value", "open-quote", "tag", "tab", "block-end"],
)
def test_a_yaml_error_names_line_and_column_never_the_content(tmp_path, text, where):
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / "creds.yaml").write_text(text)
    with pytest.raises(mmdyn.DescriptionError) as err:
        render_xacro(_expr(robot, "xacro.load_yaml('creds.yaml')"))
    msg = str(err.value)
    assert "creds.yaml" in msg and where in msg and "not valid YAML" in msg, msg
    assert re.search(r"at line \d+, column \d+", msg), msg
    assert SECRET not in msg and SECRET[:8] not in msg
    bad = tmp_path / "params.yaml"  # the same for a parameter file of a built-in robot
    bad.write_text(text)
    with pytest.raises(mmdyn.ParameterError) as err:
        mmdyn.load("diff", params=bad)
    assert SECRET[:8] not in str(err.value) and "params.yaml" in str(err.value)


def test_a_file_that_is_not_utf8_is_named_not_quoted(tmp_path):
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / "bin.yaml").write_bytes(SECRET.encode() + b"\xff\xfe")
    with pytest.raises(mmdyn.DescriptionError, match=r"bin.yaml.*not UTF-8 text \(at byte 26\)") as err:
        render_xacro(_expr(robot, "xacro.load_yaml('bin.yaml')"))
    assert SECRET not in str(err.value)


# ----------------------------------------------------------------------------- 3. the evaluator
@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("'%(a)999999999s' % dict(a=1)", r"width or precision of 999999999"),
        ("'%999999d' % 1 + '%999999d' % 1", r"more than the 1000000 characters"),
        ("'%.999999999f' % 1.0", r"width or precision of 999999999"),
        ("'%*d' % (10**9, 1)", r"'\*' width or precision"),
        ("('%999s' * 2000) % tuple(range(2000))", r"would make more than the 1000000 characters"),
        ("'%(a)s' * 10000 % dict(a='x' * 1000)", r"would make more than the 1000000 characters"),
        ("b'%999999999s' % (b'',)", r"bytes literals"),
    ],
)
def test_percent_formats_are_capped(expression, pattern):
    with pytest.raises(RestrictedError, match=pattern):
        restricted_eval(expression, {})
    assert restricted_eval("'%5s|%-4d|%.2f' % ('x', 7, 3.14159)", {}) == "    x|7   |3.14"


@pytest.mark.parametrize(
    "expression",
    [
        "list(map(factorial, [10**6]))",
        "sorted([10**6], key=factorial)",
        "min([10**6], key=factorial)",
        "max([3, 4], key=comb)",
        "list(map(range, [10**8]))",
        "[factorial][0](10**6)",
        "(factorial if True else 0)(10**6)",
        "dict(f=factorial)['f'](10**6)",
        "sorted([1], key=len)",
    ],
)
def test_a_function_is_never_a_value(expression):
    with pytest.raises(RestrictedError, match=r"is a function: an untrusted xacro may only call it"):
        restricted_eval(expression, {})


@pytest.mark.parametrize(
    "expression",
    ["'x'.rjust(10**9)", "'x'.ljust(10**9)", "'x'.center(10**9)", "'1'.zfill(10**9)", "'\\t'.expandtabs(10**9)"],
)
def test_padding_methods_are_not_reachable(expression):
    with pytest.raises(RestrictedError, match=r"calling '\.\w+\(\)' of a str is not allowed"):
        restricted_eval(expression, {})


@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("f'{1:>999999999}'", r"JoinedStr expressions"),
        ("format(1, '>999999999')", r"name 'format' is not defined"),
        ("'{:>999999999}'.format(1)", r"'\.format\(\)' of a str"),
    ],
)
def test_format_specs_are_not_reachable(expression, pattern):
    with pytest.raises((RestrictedError, NameError), match=pattern):
        restricted_eval(expression, {})


@pytest.mark.parametrize(
    "expression",
    [
        "-" * 100_000 + "1",
        "~" * 5_000 + "1",
        "not " * 5_000 + "1",
        "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5),
        "2" + "**2" * 10_000,
        "1" + "+1" * 100_000,
        "len(" * (MAX_DEPTH + 5) + "'x'" + ")" * (MAX_DEPTH + 5),
    ],
    ids=["unary-minus", "invert", "not", "lists", "power-chain", "sum-chain", "calls"],
)
def test_deep_nesting_is_refused_with_a_clear_message(expression):
    start = time.perf_counter()
    with pytest.raises(RestrictedError, match=rf"nests more than {MAX_DEPTH} levels deep"):
        restricted_eval(expression, {})
    assert time.perf_counter() - start < 2
    assert restricted_eval("-" * 50 + "1", {}) == 1  # within the bound: fine


@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("[[0] * 1000] * 1000", r"weighing 1002"),
        ("[[[0] * 100] * 100] * 100", r"repeating a list"),
        ("str([[0] * 999] * 999)", r"a value of \d+ items or characters is more than"),
        ("sum([[1]] * 10, [])", r"sum\(\) of a list is not allowed"),
        ("round(1, -10**8)", r"more than 1000 digits"),
        ("int('9' * 4000)", rf"more than the {MAX_INT_BITS} allowed"),
        ("lcm(2**4000 - 1, 2**3999 - 1, 2**3998 - 1)", rf"more than the {MAX_INT_BITS} allowed"),
        ("'ab'.replace('', 'x' * 600000)", r"str.replace would make"),
    ],
)
def test_sizes_are_capped_through_nesting_and_builtins(expression, pattern):
    with pytest.raises(RestrictedError, match=pattern):
        restricted_eval(expression, {})


def test_an_undefined_xacro_argument_says_how_to_pass_it(tmp_path):
    for body in ("<link name=\"${xacro.arg('nope')}\"/>", '<link name="$(arg nope)"/>'):
        path = _xacro(tmp_path / "robot", body)
        with pytest.raises(mmdyn.DescriptionError) as err:
            render_xacro(path)
        msg = str(err.value)
        assert "xacro argument 'nope' is not defined; pass it with render_xacro(path, mappings=" in msg, msg
        assert "<xacro:arg name='nope' default=" in msg
        assert '<link name="nope"/>' in render_xacro(path, {"nope": "nope"})


def test_namespaces_are_not_values(tmp_path):
    for expression in ("dict(math)['factorial'](10**6)", "len(xacro)", "str(math)"):
        _refused(_expr(tmp_path / "robot", expression), r"is a namespace|is a function")


# ----------------------------------------------------------------------------- 4. the mechanism
_PROBE = textwrap.dedent(
    """
    import importlib.util, json, os, sys
    spec = importlib.util.spec_from_file_location("sandbox", sys.argv[1])
    sandbox = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sandbox)
    import socket, subprocess, resource  # loaded before the lock-down, as a bypass would find them
    root, outside = sys.argv[2], sys.argv[3]
    sandbox.lock_down(sandbox.Allowed([root]))
    results = {}
    def attempt(name, f):
        try:
            f()
            results[name] = "allowed"
        except Exception as exc:
            results[name] = type(exc).__name__ + ": " + str(exc)
    attempt("read-inside", lambda: open(os.path.join(root, "ok.txt")).read())
    attempt("list-inside", lambda: os.listdir(root))
    attempt("read-outside", lambda: open(outside).read())
    attempt("read-dotfile", lambda: open(os.path.join(root, ".env")).read())
    attempt("read-link-out", lambda: open(os.path.join(root, "link.txt")).read())
    attempt("list-outside", lambda: os.listdir(os.path.dirname(outside)))
    attempt("scandir-outside", lambda: list(os.scandir("/")))
    attempt("write-inside", lambda: open(os.path.join(root, "new.txt"), "w"))
    attempt("append-inside", lambda: open(os.path.join(root, "ok.txt"), "a"))
    attempt("os-open-write", lambda: os.open(os.path.join(root, "x"), os.O_WRONLY | os.O_CREAT))
    attempt("remove", lambda: os.remove(os.path.join(root, "ok.txt")))
    attempt("system", lambda: os.system("true"))
    attempt("popen", lambda: subprocess.Popen(["true"]))
    attempt("fork", lambda: os.fork())
    attempt("execv", lambda: os.execv("/bin/true", ["true"]))
    attempt("socket", lambda: socket.socket())
    attempt("import-new", lambda: __import__("ctypes"))
    attempt("import-email", lambda: __import__("email.mime.text"))
    attempt("exec", lambda: exec(compile("1", "<x>", "exec")))
    attempt("putenv", lambda: os.putenv("X", "1"))
    attempt("chdir", lambda: os.chdir("/"))
    seen = []
    attempt("addaudithook", lambda: sys.addaudithook(lambda event, args: seen.append(event)))
    open(os.path.join(root, "ok.txt")).close()
    results["addaudithook"] = "SandboxRefusal: not added" if not seen else "added"
    attempt("setrlimit", lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, 1 << 20)))
    results["fsize"] = resource.getrlimit(resource.RLIMIT_FSIZE)
    results["nofile"] = resource.getrlimit(resource.RLIMIT_NOFILE)
    sys.stdout.write(json.dumps(results))
    """
)


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    """What a process locked down by :func:`sandbox.lock_down` may still do, tried as code
    that has escaped the evaluator would (full Python, modules already loaded)."""
    tmp = tmp_path_factory.mktemp("probe")
    root, out = tmp / "robot", tmp / "outside"
    root.mkdir()
    out.mkdir()
    (root / "ok.txt").write_text("fine")
    (root / ".env").write_text(SECRET)
    (out / "secret.txt").write_text(SECRET)
    (root / "link.txt").symlink_to(out / "secret.txt")
    r = subprocess.run(
        [sys.executable, "-I", "-c", _PROBE, sandbox.__file__, str(root), str(out / "secret.txt")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    results = json.loads(r.stdout)
    results["_files"] = sorted(p.name for p in root.iterdir())
    return results


def test_the_lock_down_allows_reading_the_robot_only(probe):
    assert probe["read-inside"] == "allowed" and probe["list-inside"] == "allowed"
    for name in ("read-outside", "read-dotfile", "read-link-out", "list-outside", "scandir-outside"):
        assert probe[name].startswith("SandboxRefusal: the expansion tried to"), (name, probe[name])
    assert "dot-file" in probe["read-dotfile"] and "it leads to" in probe["read-link-out"]
    assert SECRET not in json.dumps(probe)


@pytest.mark.parametrize("name", ["write-inside", "append-inside", "os-open-write", "remove"])
def test_the_lock_down_refuses_writing(probe, name):
    assert probe[name].startswith("SandboxRefusal"), probe[name]
    assert probe["_files"] == [".env", "link.txt", "ok.txt"]  # nothing written, nothing removed
    assert probe["fsize"] == [0, 0]


@pytest.mark.parametrize("name", ["system", "popen", "fork", "execv", "socket"])
def test_the_lock_down_refuses_processes_and_sockets(probe, name):
    assert probe[name].startswith("SandboxRefusal: the expansion tried to use "), probe[name]


@pytest.mark.parametrize("name", ["import-new", "import-email", "exec", "putenv", "chdir", "addaudithook", "setrlimit"])
def test_the_lock_down_refuses_imports_code_and_changes(probe, name):
    assert probe[name].startswith("SandboxRefusal"), probe[name]
    assert probe["nofile"] == [16, 16]


@pytest.fixture
def pattern_bypass(tmp_path, monkeypatch):
    """The child's script with the pattern checks of include/load_yaml switched off: what
    stops a file outside the roots then is the audit hook alone."""
    text = Path(sandbox.__file__).read_text()
    old = "        if not allowed.allows(filename):\n            raise RestrictedError("
    assert old in text
    copy = tmp_path / "sandbox_without_patterns.py"
    copy.write_text(text.replace(old, "        if False:\n            raise RestrictedError("))
    monkeypatch.setattr(sandbox, "__file__", str(copy))
    return copy


@pytest.mark.parametrize(
    "body",
    [
        "<link name=\"${xacro.load_yaml('../secret.yaml')['v']}\"/>",
        '<xacro:include filename="../secret.xacro"/>',
        "<link name=\"${xacro.load_yaml('.env')['v']}\"/>",
        '<xacro:include filename="../*.xacro"/>',
    ],
    ids=["yaml-outside", "include-outside", "dot-file", "glob-outside"],
)
def test_the_audit_hook_alone_stops_what_the_patterns_would(tmp_path, pattern_bypass, body):
    (tmp_path / "secret.yaml").write_text(f"v: {SECRET}\n")
    (tmp_path / "secret.xacro").write_text(f'<robot {XACRO_NS}><link name="{SECRET}"/></robot>')
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / ".env").write_text(f"v: {SECRET}\n")
    msg = _refused(_xacro(robot, body), r"untrusted xacro refused: the expansion tried to (read|list) ")
    assert "which the sandbox refuses" in msg


# ----------------------------------------------------------------------------- 5. the parent's bounds
def test_the_parent_keeps_a_bounded_stderr_of_a_flooding_child():
    flood = "import sys\nwhile True: sys.stderr.buffer.write(b'x' * 65536)"
    start = time.perf_counter()
    run = urdf._run_bounded([sys.executable, "-c", flood], b"", max_stdout=1000, max_stderr=4096, wall=2)
    assert run.timed_out and len(run.stderr) == 4096 and time.perf_counter() - start < 20


def test_the_parent_kills_a_child_past_its_stdout_bound():
    flood = "import sys\nwhile True: sys.stdout.buffer.write(b'x' * 65536)"
    start = time.perf_counter()
    run = urdf._run_bounded([sys.executable, "-c", flood], b"", max_stdout=1 << 20, max_stderr=4096, wall=60)
    assert run.overflow and not run.timed_out and len(run.stdout) <= 1 << 20
    assert time.perf_counter() - start < 20


def test_a_urdf_past_the_parents_bound_is_reported(tmp_path, monkeypatch):
    monkeypatch.setattr(sandbox, "MAX_URDF_CHARS", 0)  # the parent's bound becomes 8 MiB
    body = "".join(f"<link name=\"l{i}_${{'x' * 900000}}\"/>" for i in range(12))
    _refused(_xacro(tmp_path / "robot", body), r"xacro expansion wrote more than 8388608 bytes", r"was stopped")


@pytest.mark.parametrize("function", ["message", "warning", "error"])
def test_xacro_messages_do_not_flood_the_parent(tmp_path, function):
    import resource

    body = '<link name="a"/>' + f"<x>${{xacro.{function}('x' * 1000000)}}</x>\n" * 600
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    text = render_xacro(_xacro(tmp_path / "robot", body))  # 600 × 1 MB printed (was buffered whole)
    assert '<link name="a"/>' in text
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000  # KiB


# ----------------------------------------------------------------------------- 6. the invariant
def test_the_audit_invariant_is_on_in_the_suite_and_lists_what_was_read():
    assert os.environ.get(urdf.AUDIT_ENV) == "1"  # tests/conftest.py: every expansion is checked
    path = urdf_dir() / "diff.urdf.xacro"
    seen: list[dict] = []
    real = urdf._audit

    def spy(p, answer, index, top):
        seen.append(answer)
        real(p, answer, index, top)

    mp = pytest.MonkeyPatch()
    mp.setattr(urdf, "_audit", spy)
    try:
        render_xacro(path, trusted=False)
    finally:
        mp.undo()
    names = {Path(p).name for p in seen[0]["opened"]}
    assert names == {"diff.urdf.xacro", "common.xacro", "diff.yaml"}


def test_the_audit_refuses_an_answer_that_read_outside(tmp_path):
    from mmdyn.description.packages import PackageIndex

    robot = tmp_path / "robot"
    path = _expr(robot, "1")
    index = PackageIndex.build(path)
    top = os.path.realpath(path)
    urdf._audit(path, {"opened": [top, str(robot / "a.yaml")], "opened_complete": True}, index, top)
    for bad in ([str(tmp_path / "secret.yaml")], [str(robot / ".env")], [str(robot) + "-evil/a.yaml"]):
        with pytest.raises(mmdyn.UntrustedXacroError, match="sandbox audit: the expansion read"):
            urdf._audit(path, {"opened": [top, *bad], "opened_complete": True}, index, top)
    with pytest.raises(mmdyn.UntrustedXacroError, match="no complete list"):
        urdf._audit(path, {"opened": [top], "opened_complete": False}, index, top)


# ----------------------------------------------------------------------------- 6b. property-based
hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

#: Every fuzz test: fixed examples (derandomize) so that CI runs the same cases in < 1 min.
FUZZ = settings(
    max_examples=600,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    database=None,
)
#: What restricted_eval may raise (its docstring): nothing else may escape.
DOCUMENTED = (RestrictedError, SyntaxError, NameError, TypeError, ValueError, ArithmeticError, LookupError)
SYMBOLS = {"n": 7, "x": 2.5, "s": "ab", "L": [1, 2, 3], "D": {"a": 1, "b": [2]}, "big": 2**4000}

_atoms = st.one_of(
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(["10**6", "10**8", "10**9", "2**4095", "9**9", "1e308", "0.5", "-1", "0", "True", "None"]),
    st.sampled_from(["'x'", "'ab'", "'%s'", "'%999999s'", "'%(a)99999s'", "'%.99999f'", "''"]),
    st.sampled_from(["n", "x", "s", "L", "D", "big", "[]", "()", "[1, 2]", "dict(a=1)"]),
)
_functions = st.sampled_from(
    ["len", "str", "list", "tuple", "sorted", "min", "max", "sum", "range", "round", "abs", "int", "float",
     "bool", "map", "zip", "enumerate", "reversed", "all", "any", "dict", "sqrt", "factorial", "comb", "gcd",
     "lcm", "isqrt", "pow", "ldexp", "floor", "log", "exp", "fsum", "hypot"]
)  # fmt: skip
_binops = st.sampled_from(["+", "-", "*", "/", "//", "%", "**", "<<", ">>", "&", "|", "^", "==", "<", "in", "and"])


def _expressions() -> st.SearchStrategy[str]:
    return st.recursive(
        _atoms,
        lambda inner: st.one_of(
            st.tuples(inner, _binops, inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
            st.tuples(st.sampled_from(["-", "~", "not "]), inner).map(lambda t: f"{t[0]}({t[1]})"),
            st.tuples(_functions, st.lists(inner, max_size=3)).map(lambda t: f"{t[0]}({', '.join(t[1])})"),
            st.tuples(st.sampled_from(["map", "sorted", "min", "max"]), _functions, inner).map(
                lambda t: f"{t[0]}({t[1]}, {t[2]})" if t[0] == "map" else f"{t[0]}({t[2]}, key={t[1]})"
            ),
            st.tuples(inner, inner).map(lambda t: f"[{t[0]}, {t[1]}]"),
            st.tuples(inner, inner).map(lambda t: f"{t[0]}[{t[1]}]"),
            st.tuples(inner, st.sampled_from(["upper", "split", "join", "replace", "count", "strip"]), inner).map(
                lambda t: f"{t[0]}.{t[1]}({t[2]})" if t[1] != "replace" else f"{t[0]}.replace({t[2]}, {t[2]})"
            ),
            st.tuples(inner, inner, inner).map(lambda t: f"({t[0]} if {t[1]} else {t[2]})"),
        ),
        max_leaves=12,
    )


def _within_caps(value: object) -> bool:
    if isinstance(value, int) and not isinstance(value, bool):
        return value.bit_length() <= MAX_INT_BITS
    if isinstance(value, (str, list, tuple, dict, range)):
        return sandbox._weight(value) <= MAX_SEQ
    return True


def _check(expression: str) -> None:
    start = time.perf_counter()
    try:
        value = restricted_eval(expression, dict(SYMBOLS))
    except DOCUMENTED:
        value = None
    elapsed = time.perf_counter() - start
    assert elapsed < 1.0, (expression, elapsed)
    assert _within_caps(value), expression
    assert not callable(value), expression


@FUZZ
@given(_expressions())
def test_fuzz_generated_expressions_stay_within_the_caps(expression):
    _check(expression)


@FUZZ
@given(
    st.lists(st.sampled_from(["*", "**", "<<", "+", "%"]), min_size=1, max_size=6),
    st.lists(st.sampled_from(["2", "10", "'ab'", "[0]", "[[0]*9]", "'%99999s'", "(1,)", "big", "4096", "999"]),
             min_size=7, max_size=7),
)  # fmt: skip
def test_fuzz_chains_of_growing_operators_stay_within_the_caps(ops, operands):
    expression = operands[0] + "".join(f" {op} {operand}" for op, operand in zip(ops, operands[1:]))
    _check(expression)


@FUZZ
@given(st.text(alphabet="()[]-~+*%,'x1n ", max_size=300))
def test_fuzz_arbitrary_text_is_refused_or_evaluated_never_a_crash(text):
    _check(text)


@FUZZ
@given(st.integers(0, 10**10), st.integers(0, 10**10), st.sampled_from("sdifxeEgr%c"), st.sampled_from(["", "-", "0"]))
def test_fuzz_percent_widths_and_precisions_are_capped(width, precision, kind, flag):
    _check(f"'%{flag}{width}.{precision}{kind}' % (1,)")
    _check(f"'%(a){flag}{width}{kind}' % dict(a=2.5)")


def test_fuzz_examples_are_math_that_real_files_use():
    # the grammar's harmless corner: what a real xacro computes is still computed
    assert restricted_eval("round(sqrt(2) * 100) / 100 + len(L) + max(L, default=0)", dict(SYMBOLS, sqrt=math.sqrt))


@FUZZ
@given(
    st.sampled_from(["list(map({f}, {c}))", "sorted({c}, key={f})", "min({c}, key={f})", "max({c}, key={f})"]),
    st.sampled_from(["factorial", "comb", "perm", "prod", "range", "list", "str", "sorted", "len", "sum", "abs"]),
    st.sampled_from(["[10**6]", "[10**8]", "[10**5, 10**6]", "[2**4000]", "range(3)", "['x' * 999999]", "[[1]]"]),
)
def test_fuzz_callables_as_arguments_never_run_what_is_refused(template, function, container):
    _check(template.format(f=function, c=container))
