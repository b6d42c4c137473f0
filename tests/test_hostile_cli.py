"""Hostile and careless command lines: output folders, network addresses, sizes, tuning.

Every CLI failure here must be exit status 2 and one line on stderr naming the problem and
the fix, without a traceback (the "compiling the kernels" note of a fresh install is not an
error line and is ignored).  Runs are tiny (omni 1 s at 5 ms, in-process) except the two
that start a one-worker Dask LocalCluster to list its sockets.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
import tracemalloc
from pathlib import Path

import psutil
import pytest

from mmdyn import io
from mmdyn.cli import main
from mmdyn.exceptions import (
    AddressError,
    FolderBusyError,
    ForeignFilesError,
    OutputLinkError,
    OutputPathError,
    ResourceLimitError,
    SweepError,
)
from mmdyn.sweep import InProcessExecutor, SweepSpec, run_sweep, tune
from mmdyn.sweep.execute import scheduler_address

OMNI = ["--quick", "--t-final", "1", "--band-after", "0.5"]
LOOPBACK = {"127.0.0.1", "::1"}


def _error_line(capsys, command: str) -> str:
    """The single error line of a failed command (asserts there is exactly one, no traceback)."""
    out = capsys.readouterr()
    lines = [ln for ln in out.err.splitlines() if ln.strip() and not ln.startswith("mmdyn: compiling")]
    assert "Traceback" not in out.err and "Traceback" not in out.out
    assert len(lines) == 1, out.err
    assert lines[0].startswith(f"mmdyn {command}: error: ")
    return lines[0]


def _fails(capsys, argv, *words) -> str:
    assert main(argv) == 2
    line = _error_line(capsys, argv[0])
    for w in words:
        assert w in line, (w, line)
    return line


def _unwritable() -> Path:
    """A folder path nobody (not even root) can create."""
    if os.geteuid() != 0:
        return Path("/proc/mmdyn-out")
    return Path("/sys/mmdyn-out")


# ----------------------------------------------------------------------------- --out paths
@pytest.mark.parametrize("command", ["sweep omni", "tune omni", "reproduce omni --quick", "validate diff --samples 1"])
def test_out_is_a_file(tmp_path, capsys, command):
    f = tmp_path / "afile"
    f.write_text("mine")
    argv = command.split() + ["--out", str(f)]
    _fails(capsys, argv, str(f), "is a file", "--out")
    assert f.read_text() == "mine"


@pytest.mark.parametrize("command", ["sweep omni", "tune omni", "reproduce omni --quick", "validate diff --samples 1"])
def test_out_under_a_file(tmp_path, capsys, command):
    f = tmp_path / "afile"
    f.write_text("mine")
    _fails(capsys, command.split() + ["--out", str(f / "sub" / "dir")], str(f), "is a file", "--out")


@pytest.mark.parametrize("command", ["sweep omni --in-process", "reproduce omni --quick"])
def test_out_not_writable(tmp_path, capsys, command):
    target = _unwritable()
    _fails(capsys, command.split() + ["--out", str(target)], str(target), "--out")
    assert not target.exists()


def test_bench_json_is_checked_before_the_benchmark(tmp_path, capsys, monkeypatch):
    import mmdyn.perf.bench as bench

    def no_bench(*a, **k):  # the path must be refused before any benchmark runs
        raise AssertionError("the benchmark ran before --json was checked")

    monkeypatch.setattr(bench, "run_bench", no_bench)
    f = tmp_path / "afile"
    f.write_text("mine")
    _fails(capsys, ["bench", "omni", "--json", str(f / "x.json")], str(f), "is a file", "--json")
    _fails(capsys, ["bench", "omni", "--json", str(tmp_path)], "is a folder", "--json")
    _fails(capsys, ["bench", "omni", "--json", str(_unwritable() / "x.json")], "--json")


def test_os_error_is_one_line_naming_the_path(capsys, monkeypatch):
    import mmdyn.cli as cli

    def denied(args):
        raise PermissionError(13, "Permission denied", "/data/results/report.md")

    monkeypatch.setattr(cli, "cmd_robots", denied)
    line = _fails(capsys, ["robots"], "/data/results/report.md", "Permission denied", "permissions")

    def full(args):
        raise OSError(28, "No space left on device", "/data/x.npz")

    monkeypatch.setattr(cli, "cmd_robots", full)
    line = _fails(capsys, ["robots"], "/data/x.npz", "No space left on device")
    assert "disk space" in line


# ----------------------------------------------------------------------------- manifest, --force
def test_foreign_folder_refused_then_forced(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "results.csv").write_text("my own data\n")
    (out / "notes.txt").write_text("keep me\n")
    argv = ["sweep", "omni", *OMNI, "--in-process", "--no-progress", "--no-plots", "--out", str(out)]
    line = _fails(capsys, argv, str(out), "--force", "mmdyn did not write")
    assert "results.csv" in line or "notes.txt" in line
    assert (out / "results.csv").read_text() == "my own data\n"  # nothing overwritten
    assert not (out / io.MANIFEST).exists() and not (out / "sweep.json").exists()
    (out / "results.csv").unlink()  # --force writes next to foreign files, replacing same-named ones only
    assert main([*argv, "--force"]) == 0
    capsys.readouterr()
    assert (out / "notes.txt").read_text() == "keep me\n"
    files = set(json.loads((out / io.MANIFEST).read_text())["files"])
    assert {"results.csv", "sweep.json", "summary.md", "summary.json"} <= files and "notes.txt" not in files


def test_reproduce_refuses_a_foreign_folder_before_running(tmp_path, capsys):
    out = tmp_path / "r"
    out.mkdir()
    (out / "report.md").write_text("my report")
    _fails(capsys, ["reproduce", "omni", "--quick", "--out", str(out)], str(out), "--force")
    assert (out / "report.md").read_text() == "my report"
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]  # not even a lock file left there


def test_own_folder_is_reopened_and_new_foreign_files_are_seen(tmp_path):
    with io.OutputFolder(tmp_path / "o") as f:
        io.write_text(tmp_path / "o" / "a.txt", "a")
        io.write_json(tmp_path / "o" / "sub" / "b.json", {"b": 1})
        assert f.files == {"a.txt", "sub/b.json"}
    with io.OutputFolder(tmp_path / "o"):  # only mmdyn's files: fine
        io.write_text(tmp_path / "o" / "a.txt", "a2")
    (tmp_path / "o" / "sub" / "user.txt").write_text("u")
    with pytest.raises(ForeignFilesError, match=r"sub/user.txt.*--force"):
        io.OutputFolder(tmp_path / "o").open()
    with io.OutputFolder(tmp_path / "o", force=True):
        pass
    assert (tmp_path / "o" / "sub" / "user.txt").read_text() == "u"


def _crash_while_writing(out: Path, *rels: str) -> list[Path]:
    """Kill (``os._exit``) a process in the middle of writing ``rels`` into the output
    folder ``out`` (each temporary file written, none renamed); returns the temporary files
    it left, as the manifest recorded them."""
    code = textwrap.dedent(f"""
        import os
        from pathlib import Path
        from mmdyn import io
        out = Path({str(out)!r})
        io.OutputFolder(out).open()
        writes = [io.atomic_path(out / rel) for rel in {list(rels)!r}]  # (kept: not closed by the GC)
        for w in writes:
            w.__enter__().write_text("torn")
        os._exit(3)
    """)
    assert subprocess.run([sys.executable, "-c", code], env=dict(os.environ)).returncode == 3
    recorded = json.loads((out / io.MANIFEST).read_text())["temporary"]
    left = [out / t for t in recorded if (out / t).exists()]
    assert len(left) == len(rels), (recorded, left)
    return left


def test_recorded_temp_files_left_by_a_crash_are_removed_only_under_the_lock(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "results.csv", "x\n")
    stale = _crash_while_writing(out, "results.csv", "sub/fig.png")
    assert all(io._TMP_NAME.match(p.name) and p.read_text() == "torn" for p in stale)
    assert (out / "results.csv").read_text() == "x\n" and not (out / "sub" / "fig.png").exists()  # never torn
    with io.FolderLock(out):  # another writer holds the folder: nothing is touched
        with pytest.raises(FolderBusyError):
            io.OutputFolder(out).open()
        assert all(p.exists() for p in stale)
    with io.OutputFolder(out) as f:
        assert not any(p.exists() for p in stale)
        assert sorted(f.removed) == sorted(stale)
        assert "sub/fig.png" not in f.files  # it never appeared
    assert (out / "results.csv").read_text() == "x\n"


def test_a_user_file_named_like_a_temp_file_is_never_deleted(tmp_path, capsys):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "sub" / "fig.png", "png")
    theirs = [out / ".results.csv.k2_9zq1a.tmp", out / "sub" / ".fig.png.abcdefgh.tmp"]  # mkstemp's very pattern
    for t in theirs:
        t.write_text("user")
    with pytest.raises(ForeignFilesError, match=r"\.results\.csv\.k2_9zq1a\.tmp.*--force"):
        io.OutputFolder(out).open()
    _fails(capsys, ["reproduce", "omni", "--quick", "--out", str(out)], str(out), "k2_9zq1a", "--force")
    with io.OutputFolder(out, force=True) as f:
        assert f.removed == []
    assert all(t.read_text() == "user" for t in theirs)
    assert not {".results.csv.k2_9zq1a.tmp", "sub/.fig.png.abcdefgh.tmp"} & set(
        json.loads((out / io.MANIFEST).read_text())["files"]
    )


def test_a_manifest_cannot_get_other_files_deleted(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        pass
    (tmp_path / ".x.abcdefgh.tmp").write_text("outside")
    (out / "notes.txt").write_text("mine")
    (out / "sub").mkdir()
    (out / "sub" / "data").write_text("mine")
    manifest = {"files": ["notes.txt", "sub/data"], "temporary": ["notes.txt", "sub/data", "../.x.abcdefgh.tmp"]}
    (out / io.MANIFEST).write_text(json.dumps(manifest))  # a prepared manifest "recording" other files
    with io.OutputFolder(out) as f:
        assert f.removed == []
    assert (out / "notes.txt").read_text() == "mine" and (out / "sub" / "data").read_text() == "mine"
    assert (tmp_path / ".x.abcdefgh.tmp").read_text() == "outside"


def test_a_recorded_temp_file_replaced_by_a_link_is_refused_not_followed(tmp_path, capsys):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        pass
    (stale,) = _crash_while_writing(out, "report.md")
    mine = tmp_path / "mine.txt"
    mine.write_text("precious")
    stale.unlink()
    stale.symlink_to(mine)
    for force in (False, True):
        with pytest.raises(OutputLinkError, match=rf"{stale.name} -> {mine}.*remove the link"):
            io.OutputFolder(out, force=force).open()
    _fails(capsys, ["reproduce", "omni", "--quick", "--out", str(out)], stale.name, "symbolic link")
    assert stale.is_symlink() and mine.read_text() == "precious"


def test_not_a_temp_name_is_foreign_not_deleted(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        pass
    for name in (".notes.tmp", ".x.ABCDEFGH.tmp", "y.abcdefgh.tmp"):  # not mkstemp's .NAME.xxxxxxxx.tmp
        (out / name).write_text("user")
    with pytest.raises(ForeignFilesError):
        io.OutputFolder(out).open()
    assert all((out / n).exists() for n in (".notes.tmp", ".x.ABCDEFGH.tmp", "y.abcdefgh.tmp"))


# ----------------------------------------------------------------------------- the lock file, links
@pytest.mark.parametrize("kind", ["file", "folder", "dangling"])
def test_a_lock_file_that_is_a_link_is_refused_never_followed(tmp_path, capsys, kind):
    out = tmp_path / "o"
    out.mkdir()
    target = tmp_path / "target"
    if kind == "file":
        target.write_text("precious\n")
    elif kind == "folder":
        target.mkdir()
    (out / io.LOCK).symlink_to(target)
    lock = out / io.LOCK
    with pytest.raises(OutputLinkError, match=rf"{lock} is a symbolic link \(to {target}\).*remove"):
        io.FolderLock(out).acquire()
    _fails(capsys, ["reproduce", "omni", "--quick", "--out", str(out)], str(lock), "symbolic link", "--out")
    _fails(capsys, ["sweep", "omni", *OMNI, "--in-process", "--out", str(out)], str(lock), "symbolic link")
    assert lock.is_symlink() and sorted(p.name for p in out.iterdir()) == [io.LOCK]  # nothing written
    if kind == "file":
        assert target.read_text() == "precious\n"  # was: truncated, the pid written into it
    elif kind == "folder":
        assert list(target.iterdir()) == []
    else:
        assert not target.exists()  # was: created (with the pid) where the link pointed


@pytest.mark.parametrize("kind", ["hard link", "fifo", "user data", "folder"])
def test_a_lock_file_that_is_not_an_mmdyn_lock_is_refused_not_truncated(tmp_path, kind):
    out = tmp_path / "o"
    out.mkdir()
    lock = out / io.LOCK
    mine = tmp_path / "mine.txt"
    mine.write_text("precious\n")
    if kind == "hard link":
        os.link(mine, lock)
    elif kind == "fifo":
        os.mkfifo(lock)
    elif kind == "user data":
        lock.write_text("my notes, not a pid\n")
    else:
        lock.mkdir()
    words = {
        "hard link": "has 2 hard links",
        "fifo": "is not a regular file",
        "user data": "holds other data than a process id",
        "folder": "is a folder",
    }[kind]
    with pytest.raises(OutputLinkError, match=rf"{lock} {words}.*not an mmdyn lock file.*remove"):
        io.OutputFolder(out).open()
    assert mine.read_text() == "precious\n"
    if kind == "user data":
        assert lock.read_text() == "my notes, not a pid\n"
    if kind == "folder":
        lock.rmdir()
    else:
        lock.unlink()
    lock.write_text("12345\n")  # a lock an mmdyn process left: taken over
    with io.OutputFolder(out):
        assert lock.read_text() == f"{os.getpid()}\n"


def _foreign(tmp_path: Path) -> Path:
    theirs = tmp_path / "foreign"
    theirs.mkdir()
    (theirs / "summary.json").write_text("theirs")
    return theirs


@pytest.mark.parametrize("kind", ["subfolder", "file", "inside", "dangling", "manifest"])
def test_links_in_an_output_folder_are_refused(tmp_path, capsys, kind):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "sub" / "a.txt", "a")
    theirs = _foreign(tmp_path)
    name, target = {
        "subfolder": ("omni", Path("..") / "foreign"),  # `out/omni -> ../foreign`: was not scanned
        "file": ("report.md", theirs / "summary.json"),
        "inside": ("alias", Path("sub")),
        "dangling": ("gone", tmp_path / "nowhere"),
        "manifest": (io.MANIFEST, theirs / "summary.json"),
    }[kind]
    if kind == "manifest":
        (out / io.MANIFEST).unlink()
    (out / name).symlink_to(target)
    with pytest.raises(OutputLinkError, match=rf"holds a symbolic link, {name} -> {target}.*remove the link"):
        io.OutputFolder(out).open()
    _fails(capsys, ["reproduce", "omni", "--quick", "--out", str(out)], f"{name} -> {target}", "symbolic link")
    _fails(capsys, ["sweep", "omni", *OMNI, "--in-process", "--no-plots", "--out", str(out)], f"{name} -> ")
    assert (theirs / "summary.json").read_text() == "theirs" and sorted(p.name for p in theirs.iterdir()) == [
        "summary.json"
    ]
    assert not (tmp_path / "nowhere").exists()


def test_force_never_writes_through_a_link(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "run" / "a.json", "{}")
    theirs = _foreign(tmp_path)
    (out / "other").symlink_to(theirs)  # a link mmdyn did not write: --force leaves it alone ...
    (out / "l.json").symlink_to(theirs / "summary.json")
    with io.OutputFolder(out, force=True) as f:
        for rel in ("other/summary.json", "other/new/x.json", "l.json"):  # ... and never writes through it
            with pytest.raises(OutputLinkError, match=r"cannot write .* is a symbolic link .* remove the link"):
                io.write_text(out / rel, "mmdyn")
        assert f.files == {"run/a.json"}
    assert sorted(p.name for p in theirs.iterdir()) == ["summary.json"] and (theirs / "summary.json").read_text() == (
        "theirs"
    )
    (out / "run").rename(out / "run.old")
    (out / "run").symlink_to(theirs)  # a folder of the manifest replaced by a link: refused at once, --force too
    with pytest.raises(OutputLinkError, match=r"holds a symbolic link, run -> "):
        io.OutputFolder(out, force=True).open()


def test_the_results_table_is_never_appended_through_a_link(tmp_path):
    mine = tmp_path / "mine.csv"
    mine.write_text("precious\n")
    (tmp_path / "results.csv").symlink_to(mine)
    with pytest.raises(OutputLinkError, match=r"results.csv is a symbolic link"):
        io.open_append(tmp_path / "results.csv")
    assert mine.read_text() == "precious\n"


@pytest.mark.parametrize("command", ["reproduce omni --quick", "sweep omni --in-process", "validate diff --samples 1"])
def test_out_is_a_dangling_link(tmp_path, capsys, command):
    out = tmp_path / "o"
    out.symlink_to(tmp_path / "nowhere")
    _fails(capsys, [*command.split(), "--out", str(out)], f"{out}: is a link to {tmp_path / 'nowhere'}",
           "which does not exist")  # fmt: skip
    _fails(capsys, [*command.split(), "--out", str(out / "sub")], f"{out} is a link to", "which does not exist")
    assert not (tmp_path / "nowhere").exists()  # (reproduce resolved the link and made its target)
    (tmp_path / "afile").write_text("x")
    out.unlink()
    out.symlink_to(tmp_path / "afile")
    _fails(capsys, [*command.split(), "--out", str(out)], "is a link to", "which is a file, not a folder")


def test_second_writer_fails_fast_naming_the_first(tmp_path, capsys):
    out = tmp_path / "busy"
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            from mmdyn import io
            with io.OutputFolder({str(out)!r}):
                print("locked", flush=True)
                time.sleep(60)
        """)], stdout=subprocess.PIPE, text=True, env=dict(os.environ))  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "locked"
        for argv in (
            ["reproduce", "omni", "--quick"],
            ["validate", "diff", "--samples", "1"],
            ["sweep", "omni", *OMNI, "--in-process"],
            ["tune", "omni", *OMNI, "--in-process"],
        ):
            _fails(capsys, [*argv, "--out", str(out)], str(out), f"pid {holder.pid}", "another mmdyn process")
    finally:
        holder.kill()
        holder.wait()
    assert sorted(p.name for p in out.iterdir()) == [io.MANIFEST, io.LOCK]  # nothing written by the refused runs


# ----------------------------------------------------------------------------- network
@pytest.mark.parametrize(
    "address",
    ["http://10.0.0.5:8787", "https://dask.example.org/status", "10.0.0.5", "tcp://", "localhost:99999", "ftp://h:1"],
)
def test_scheduler_bad_forms(tmp_path, capsys, address):
    out = tmp_path / "x"
    line = _fails(
        capsys,
        ["sweep", "omni", "--scheduler", address, "--out", str(out)],
        "--scheduler",
        "tcp://HOST:PORT",
        "HOST:PORT",
    )
    assert address in line
    assert not out.exists()  # refused before any work
    with pytest.raises(AddressError):
        scheduler_address(address)


def test_scheduler_good_forms():
    assert scheduler_address("10.0.0.5:8786") == "tcp://10.0.0.5:8786"
    assert scheduler_address("tls://h.example:8786") == "tls://h.example:8786"
    assert scheduler_address("tcp://[::1]:8786") == "tcp://[::1]:8786"


def _listening(procs) -> list[tuple[int, str, int]]:
    out = []
    for p in procs:
        try:
            for c in p.net_connections(kind="inet"):
                if c.status == psutil.CONN_LISTEN:
                    out.append((p.pid, c.laddr.ip, c.laddr.port))
        except psutil.Error:
            pass
    return out


def _spy(monkeypatch, module, seen):
    """Wrap ``module.evaluate`` to list every listening socket of this process tree while it runs."""
    real = module.evaluate

    def evaluate(*a, **k):
        me = psutil.Process()
        seen.extend(_listening([me, *me.children(recursive=True)]))
        return real(*a, **k)

    monkeypatch.setattr(module, "evaluate", evaluate)


def test_sweep_and_tune_cluster_listen_on_loopback_only(tmp_path, monkeypatch):
    import importlib

    sweep_mod = importlib.import_module("mmdyn.sweep.sweep")
    tune_mod = importlib.import_module("mmdyn.sweep.tune")  # (mmdyn.sweep.tune is also the function)

    seen: list = []
    _spy(monkeypatch, sweep_mod, seen)
    spec = SweepSpec("omni", grid={"kp": [1.5]}, quick=True, t_final=1.0, band_after=0.5)
    res = run_sweep(spec, tmp_path / "s", workers=1, progress=False, plots=False)
    assert res.counts["ok"] == 1 and res.executor.startswith("embedded LocalCluster: 1 worker")
    n_sweep = len(seen)
    assert n_sweep >= 3, seen  # scheduler, nanny, worker at least: the check can fail
    assert {ip for _, ip, _ in seen} <= LOOPBACK, seen
    _spy(monkeypatch, tune_mod, seen)
    tune("omni", tmp_path / "t", quick=True, t_final=1.0, band_after=0.5, popsize=1, maxiter=0, verify=False,
         workers=1, progress=False, plots=False)  # fmt: skip
    assert len(seen) > n_sweep and {ip for _, ip, _ in seen} <= LOOPBACK, seen


def test_meshcat_server_listens_on_loopback_only():
    pytest.importorskip("meshcat")
    from mmdyn.viz.server import MeshcatServer

    server = MeshcatServer()
    try:
        deadline = time.monotonic() + 20
        socks = []
        while len({port for *_, port in socks}) < 2 and time.monotonic() < deadline:  # zmq + web
            time.sleep(0.2)
            socks = _listening([psutil.Process(server.pid), *psutil.Process(server.pid).children(recursive=True)])
        assert len(socks) >= 2, socks
        assert {ip for _, ip, _ in socks} <= LOOPBACK, socks
    finally:
        server.shutdown()


@pytest.mark.parametrize("host", ["10.255.255.1", "no-such-host.invalid"])
def test_view_host_that_cannot_be_bound(capsys, host):
    line = _fails(capsys, ["view", "omni", "--host", host, "--seconds", "0"], host, "127.0.0.1", "0.0.0.0")
    assert "in use" not in line  # not the server's port-after-port failures


# ----------------------------------------------------------------------------- sizes
def test_huge_grid_refused_before_allocating(tmp_path, capsys):
    tracemalloc.start()
    try:
        _fails(
            capsys,
            ["sweep", "omni", "--grid", "kp=1:4:100000000", "--out", str(tmp_path / "x")],
            "100,000,000 runs",
            "--max-runs",
        )
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50e6, peak  # a grid of 1e8 floats would be ≥ 800 MB
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("argv,count", [
    (["--random", "kp=1:2", "--samples", "1000000000"], "1,000,000,000 runs"),
    (["--grid", "kp=1:2:1000", "--grid", "kd=1:2:1000"], "1,000,000 runs"),
    (["--grid", "kp=1,2", "--perturb", "0.1", "--perturb-samples", "60000"], "120,002 runs"),
    (["--grid", "kp=1:2:20", "--max-runs", "10"], "20 runs"),
])  # fmt: skip
def test_space_over_the_cap(tmp_path, capsys, argv, count):
    _fails(capsys, ["sweep", "omni", *argv, "--out", str(tmp_path / "x")], count, "--max-runs")


def test_cap_in_the_api_and_raised_by_max_runs():
    with pytest.raises(ResourceLimitError, match="12 runs.*cap of 10"):
        SweepSpec("omni", grid={"kp": [1.0, 2.0, 3.0], "kd": [1.0, 2.0, 3.0, 4.0]}, max_runs=10)
    with pytest.raises(ResourceLimitError, match="200,000 runs"):
        SweepSpec("omni", random={"kp": (1.0, 2.0)}, samples=200_000)
    assert len(SweepSpec("omni", grid={"kp": [1.0, 2.0, 3.0]}, max_runs=3).points()) == 3


# ----------------------------------------------------------------------------- honest tuning
def test_tune_infeasible_in_bounds_is_not_tuned(tmp_path, capsys):
    out = tmp_path / "t"
    argv = [
        "tune",
        "omni",
        *OMNI,
        "--bounds",
        "kp=50:100",
        "--bounds",
        "kd=50:100",
        "--popsize",
        "2",
        "--maxiter",
        "0",
        "--no-verify",
        "--no-plots",
        "--in-process",
        "--no-progress",
        "--out",
        str(out),
    ]
    assert main(argv) == 1
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err and "infeasible" in cap.err and "over the limit 3 N·m" in cap.err
    payload = json.loads((out / "result.json").read_text())
    assert payload["outcome"] == "infeasible" and payload["best"] is None
    # the paper's gains (outside the bounds) are feasible: the old code called them "tuned"
    assert payload["paper"]["feasible"] is True
    closest = payload["closest_infeasible"]
    assert all(50 <= closest["gains"][k] <= 100 for k in ("kp", "kd")) and closest["feasible"] is False
    assert closest["peak_over_limit"] > 1 and "over the limit 3 N·m by" in closest["why"]
    md = (out / "tune.md").read_text()
    assert "**Outcome: infeasible.**" in md and closest["why"] in md and "| tuned |" not in md
    assert f"kp = {closest['gains']['kp']:.4g}" in md


def test_tune_infeasible_for_stability_says_which_condition(tmp_path):
    res = tune("diff-circle", tmp_path, params=["k2"], bounds={"k2": (200.0, 2000.0)}, t_final=0.2, band_after=0.1,
               quick=True, popsize=2, maxiter=0, verify=False, progress=False, plots=False,
               executor=InProcessExecutor())  # fmt: skip
    assert res.outcome == "infeasible" and res.best is None
    assert res.closest is not None and 200 <= res.closest["k2"] <= 2000
    assert "stability condition (30) violated" in res.why
    assert json.loads((tmp_path / "result.json").read_text())["infeasible_reason"] == res.why


def test_tuned_gains_are_within_the_bounds(tmp_path):
    res = tune("omni", tmp_path, params=["kp", "kd"], bounds={"kp": (2.0, 4.0), "kd": (3.0, 6.0)}, quick=True,
               t_final=1.0, band_after=0.5, popsize=2, maxiter=0, verify=False, progress=False, plots=False,
               executor=InProcessExecutor())  # fmt: skip
    assert res.outcome == "tuned" and 2.0 <= res.best["kp"] <= 4.0 and 3.0 <= res.best["kd"] <= 6.0
    assert not (2.0 <= res.paper["kp"] <= 4.0)  # the paper's gains were evaluated, and are not the answer


def test_check_output_dir_api(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputPathError, match="is a file"):
        io.check_output_dir(tmp_path / "f")
    with pytest.raises(OutputPathError, match="is a file, so no folder"):
        io.check_output_dir(tmp_path / "f" / "g")
    assert io.check_output_dir(tmp_path / "new" / "deep") == tmp_path / "new" / "deep"
    assert not (tmp_path / "new").exists()  # checking creates nothing
    with pytest.raises(SweepError):  # unrelated: the old class still guards the other sweep options
        SweepSpec("omni", perturb=1.5)


def test_force_does_not_walk_or_touch_foreign_subfolders(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "run" / "a.json", "{}")
    (ours,) = _crash_while_writing(out, "run/a.json")
    (out / "home" / "deep").mkdir(parents=True)
    theirs = out / "home" / "deep" / ".draft.abcdefgh.tmp"  # looks like ours, but mmdyn never wrote it
    theirs.write_text("user")
    (out / "home" / "link").symlink_to(tmp_path)  # a link in a foreign subfolder: not walked, left alone
    with io.OutputFolder(out, force=True) as f:
        assert f.removed == [ours]
    assert theirs.read_text() == "user" and not ours.exists() and (out / "home" / "link").is_symlink()
