"""The fast path has a boundary: every kernel lives in ``mmdyn/fast/``, nothing outside it
imports a ``_private`` name from it, and it does not import the layers above it."""

from __future__ import annotations

import ast
from pathlib import Path

import mmdyn

SRC = Path(mmdyn.__file__).parent
#: what mmdyn.fast may import from mmdyn (layers before it, and its own modules)
ALLOWED = {"mmdyn._lazy", "mmdyn.exceptions", "mmdyn.conventions", "mmdyn.optional", "mmdyn.description",
           "mmdyn.dynamics", "mmdyn.fast"}  # fmt: skip


def _module(path: Path, src: Path) -> str:
    parts = list(path.relative_to(src.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, src: Path):
    """(absolute module, imported names) of every ``import``/``from … import`` in ``path``."""
    tree = ast.parse(path.read_text("utf-8"))
    module = _module(path, src)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            yield base, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


def _kernels(path: Path) -> list[str]:
    """Functions of ``path`` decorated with ``@kernel``/``@njit``/``@numba.*`` (compiled)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.FunctionDef):
            for dec in node.decorator_list:
                target = dec.func if isinstance(dec, ast.Call) else dec
                name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
                if name in {"kernel", "njit", "jit", "vectorize", "guvectorize", "cfunc"}:
                    found.append(node.name)
    return found


def violations(src: Path = SRC) -> list[str]:
    """Every breach of the boundary under package folder ``src``, as readable lines."""
    out = []
    fast = src / "fast"
    for path in sorted(src.rglob("*.py")):
        inside = fast in path.parents
        imports = list(_imports(path, src))
        for module, names in imports:
            if not inside and (module == "mmdyn.fast" or module.startswith("mmdyn.fast.")):
                bad = [n for n in names if n.startswith("_")]
                out += [f"{path.relative_to(src)} imports private {n} from {module}" for n in bad]
            if inside and module.startswith("mmdyn") and not any(
                    module == a or module.startswith(a + ".") for a in ALLOWED):  # fmt: skip
                out.append(f"{path.relative_to(src)} (in mmdyn.fast) imports {module}, a layer above it")
            if inside and module.split(".")[0] in {"numba"} and path.name != "kernel.py":
                out.append(f"{path.relative_to(src)} imports numba directly; use mmdyn.fast.kernel")
        if not inside:
            out += [f"{path.relative_to(src)} defines the kernel {k} outside mmdyn/fast" for k in _kernels(path)]
            if any(m.split(".")[0] == "numba" for m, _ in imports):
                out.append(f"{path.relative_to(src)} imports numba outside mmdyn/fast")
    return out


def test_the_fast_path_has_a_boundary():
    assert violations() == []


def test_the_boundary_check_sees_a_breach(tmp_path):
    """The check is not vacuous: a copy of the package with each kind of breach is caught."""
    import shutil

    pkg = tmp_path / "mmdyn"
    shutil.copytree(SRC, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    (pkg / "control" / "leak.py").write_text(
        "from ..fast.reduced import _project\n\nfrom ..fast import kernel\n\n\n@kernel\ndef law(x):\n    return x\n"
    )
    (pkg / "fast" / "up.py").write_text("from ..reduction import maps\n")
    found = violations(pkg)
    assert "control/leak.py imports private _project from mmdyn.fast.reduced" in found
    assert "control/leak.py defines the kernel law outside mmdyn/fast" in found
    assert "fast/up.py (in mmdyn.fast) imports mmdyn.reduction, a layer above it" in found
    assert len(found) == 3


def test_the_one_call_input_check_refuses_what_the_full_checks_refuse():
    """robot.eta_dot's compiled boundary check (Compiled.checked_eta_dot) answers only for
    inputs the full checks accept — else None, and the full checks raise — and then gives
    the full path's numbers exactly."""
    import numpy as np
    import pinocchio as pin
    import pytest

    from mmdyn.exceptions import DimensionError, InvalidStateError

    robot = mmdyn.load("omni")
    fast = robot.compiled
    rng = np.random.default_rng(3)
    q, eta = robot.random_state(rng, velocity_scale=0.1)
    tau = rng.standard_normal(robot.nu)
    want = robot.dynamics.fast.eta_dot(q.copy(), eta.copy(), tau.copy())
    got = fast.checked_eta_dot(q, eta, tau)
    assert got is not None and np.array_equal(got, want)
    assert fast.inputs_ok(q, eta)
    bad_q = q.copy()
    bad_q[2:4] *= 1 + 2e-9  # the base's cos/sin pair off the unit circle, beyond Pinocchio's 1e-9
    assert not pin.isNormalized(robot.model, bad_q, 1e-9)
    near = q.copy()
    near[2:4] *= 1 + 5e-10
    assert pin.isNormalized(robot.model, near, 1e-9) and fast.checked_eta_dot(near, eta, tau) is not None
    nan_eta = eta.copy()
    nan_eta[1] = np.nan
    wide = np.zeros(2 * robot.nq)
    wide[::2] = robot.random_state(rng, velocity_scale=0.1)[0]  # a new state, strided: refused when evaluated
    refused = [(bad_q, eta, tau, InvalidStateError), (q, nan_eta, tau, InvalidStateError),
               (q, eta[:-1], tau, DimensionError), (q, eta, np.append(tau, 0.0), DimensionError),
               (q, eta.astype(np.float32), tau, None), (list(q), eta, tau, None), (wide[::2], eta, tau, None),
               (q[None, :], eta, tau, DimensionError)]  # fmt: skip
    for qq, ee, tt, error in refused:
        assert fast.checked_eta_dot(qq, ee, tt) is None
        if error is None:  # converted by the full path: the same numbers
            converted = robot.eta_dot(np.array(qq), np.array(ee, float), tt)
            np.testing.assert_array_equal(robot.eta_dot(qq, ee, tt), converted)
        else:
            with pytest.raises(error):
                robot.eta_dot(qq, ee, tt)
    assert not fast.inputs_ok(bad_q, eta) and not fast.inputs_ok(q, nan_eta)


def test_the_eta_dot_entry_point_takes_read_only_and_unaligned_vectors_and_sees_no_refused_type():
    """checked_eta_dot calls its kernel through the entry point resolved at the first call
    (no type dispatch): read-only or unaligned contiguous float64 vectors give the same η̇;
    a 2-D or float32 vector is refused before the kernel (which would not check its type), a τ
    of the wrong size by the kernel before it solves; a strided τ, or a strided vector with
    the checked memo's bytes, is read by its strides; a new strided state is refused when it
    is evaluated."""
    import numpy as np

    robot = mmdyn.load("diff")
    fast = robot.compiled
    rng = np.random.default_rng(11)
    q, eta = robot.random_state(rng, velocity_scale=0.3)
    tau = rng.standard_normal(robot.nu)
    want = fast.eta_dot(q.copy(), eta.copy(), tau.copy())
    frozen = tau.copy()
    frozen.flags.writeable = False
    odd = np.frombuffer(bytearray(8 * q.size + 1), offset=1, count=q.size)
    odd[:] = q
    assert not odd.flags.aligned and odd.strides == (8,)
    for qq, tt in ((odd, tau), (q, frozen), (q, tau)):
        got = fast.checked_eta_dot(qq, eta, tt)
        assert got is not None and np.array_equal(got, want)
    kernel, seen = fast._solve_entry, []
    fast._solve_entry = lambda *args, seen=seen, kernel=kernel: seen.append(args) or kernel(*args)
    try:
        for qq, ee, tt in ((q[:, None], eta, tau), (q, eta, tau[None, :]), (q, eta.astype(np.float32), tau)):
            assert fast.checked_eta_dot(qq, ee, tt) is None and not seen
        for qq, ee, tt in ((q, eta, np.append(tau, 0.0)), (q, eta, tau[:-1])):
            assert fast.checked_eta_dot(qq, ee, tt) is None  # the memo's q and η: the kernel refuses τ
        assert len(seen) == 2
        for qq, ee, tt in ((np.repeat(q, 2)[::2], eta, tau), (q, eta, np.repeat(tau, 2)[::2])):
            got = fast.checked_eta_dot(qq, ee, tt)  # the checked memo's bytes, a strided τ: read by strides
            assert got is not None and np.array_equal(got, want)
        assert len(seen) == 4
        fast.evaluate(q + 1.0, eta)  # a new state, strided: refused before the solve (by the velocity kernel)
        assert fast.checked_eta_dot(np.repeat(q, 2)[::2], eta, tau) is None and len(seen) == 4
    finally:
        fast._solve_entry = kernel
    assert np.array_equal(robot.eta_dot(q, eta, tau), want)


def test_a_non_finite_torque_always_makes_the_compiled_check_refuse():
    """The solve's kernel does not test τ's values: a NaN or inf in any entry makes η̇
    non-finite (P₀τ is dense: NaN·0 = inf·0 = NaN), so the kernel refuses and the full checks
    name τ — for every entry, on every built-in kind of base."""
    import numpy as np
    import pytest

    from mmdyn.exceptions import InvalidStateError

    for name in ("diff", "omni", "tiago"):
        robot = mmdyn.load(name)
        fast = robot.compiled
        q, eta = robot.random_state(np.random.default_rng(4), velocity_scale=0.1)
        tau = np.zeros(robot.nu)
        assert fast.checked_eta_dot(q, eta, tau) is not None
        for k in range(robot.nu):
            for value in (np.nan, np.inf, -np.inf):
                bad = tau.copy()
                bad[k] = value
                assert fast.checked_eta_dot(q, eta, bad) is None, (name, k, value)
                with pytest.raises(InvalidStateError, match="tau"):
                    robot.eta_dot(q, eta, bad)


def test_one_kernel_serves_the_checked_and_the_unchecked_evaluation():
    """The velocity and solve kernels take a ``check`` flag (one machine code for the public
    calls and the compiled evaluations they wrap): unchecked, a non-finite state goes through;
    checked, it is refused; a τ of the wrong size is refused either way (the unchecked solve
    raises naming the sizes) before the solve indexes it."""
    import numpy as np
    import pytest

    from mmdyn.exceptions import MmdynError
    from mmdyn.fast.reduced import _solve, _velocities_into

    robot = mmdyn.load("omni")
    fast = robot.compiled
    q, eta = robot.random_state(np.random.default_rng(9), velocity_scale=0.1)
    v, a = np.empty(robot.model.nv), np.empty(robot.model.nv)
    bad = q.copy()
    bad[0] = np.nan
    for qq, want in ((q, 0), (bad, 1)):
        assert _velocities_into(eta, qq, fast._ints, fast.layout.fl, v, a, True) == want
        assert _velocities_into(eta, qq, fast._ints, fast.layout.fl, v, a, False) == 0
    M, hfull, _, _ = fast.evaluate(q, eta)
    lay, out = fast.layout, np.empty(robot.n_eta)
    for check in (False, True):
        assert _solve(M, hfull, np.zeros(robot.nu), q, fast._ints, lay.fl, lay.work, out, check) == 0
        assert _solve(M, hfull, np.zeros(robot.nu + 1), q, fast._ints, lay.fl, lay.work, out, check) == 1
        assert _solve(M, hfull, np.full(robot.nu, np.nan), q, fast._ints, lay.fl, lay.work, out, check) == 2 * check
    with pytest.raises(MmdynError, match=f"τ of {robot.nu + 1} entries"):
        fast.eta_dot(q, eta, np.zeros(robot.nu + 1))
