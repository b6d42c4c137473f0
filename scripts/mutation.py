#!/usr/bin/env python3
"""Mutation check: do the tests catch the bugs we would make?  (On demand; CI runs a sample as a gate.)

    python scripts/mutation.py                 # every mutant, one at a time
    python scripts/mutation.py --list          # the mutants and the tests each runs
    python scripts/mutation.py --only rk4-weight --only cache-key-eta
    python scripts/mutation.py --jobs 2        # mutants in parallel (each in its own copy)
    python scripts/mutation.py --only sdot-sign --tests tests/test_control.py   # other tests
    python scripts/mutation.py --sample 5 --seed 3    # a random sample of 5 (the same 5 for a seed)
    python scripts/mutation.py --sample 3 --gate      # exit 1 if one is missed (what .ci/run does)

Each mutant is a source-text replacement (file, old, new: ``old`` must occur exactly once)
applied to a scratch copy of the repository (``src``, ``tests``, ``urdf``, ``pyproject.toml``,
``README.md``, with the compiled-kernel cache, in a temporary folder), then the test files
that cover it run with ``pytest -x -q``.  A mutant is *caught* when they fail (or time
out), *missed* when they pass.  The score is caught / total.  A mutant of a compiled
kernel recompiles the kernels in its copy (~10-25 s).

The mutants are plausible physics and plumbing bugs: sign flips, swapped gains, loosened
tolerances, dropped terms, the validation comparing a matrix with itself, H left out of the
printed model, a wrong RK4 weight, a shifted zero-order-hold sample, cache keys that ignore
an input, safety nets switched off, a shifted metrics window; and (issue 28) branches only the
test zoo's robots run (continuous arm joints, two arms of different depths) and options off
their defaults (gains in each other's slots, the temp-file name pattern, the sandbox's prefix,
underscore and exponent rules, the MPC box on a negative torque, a coarse feed-forward memo).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPY = ("src", "tests", "urdf", "pyproject.toml", "README.md")


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  #: relative to src/mmdyn
    edits: tuple[tuple[str, str], ...]  #: (old, new) replacements, each old occurring once
    tests: tuple[str, ...]  #: test files (relative to tests/)
    what: str


def M(name, file, edits, tests, what):
    if isinstance(edits[0], str):
        edits = (edits,)
    return Mutant(name, file, tuple(tuple(e) for e in edits), tuple(tests), what)


V = ("test_negative_controls.py", "test_validation.py")  # the fast new tests first (-x stops there)
CL = ("test_formulas_distinct_gains.py", "test_closed_form.py", "test_control.py")
SIM = ("test_integrator_exact.py", "test_simulation.py")
NETS = ("test_safety_nets.py", "test_simulation.py")
ZOO = ("test_zoo.py",)
OFF = ("test_options_off_default.py",)

MUTANTS: tuple[Mutant, ...] = (
    # --- validation: the cross-checks themselves
    M(
        "val-rtol-1e6",
        "validation/compare.py",
        ("RTOL = 1e-9  #:", "RTOL = 1e-3  #:"),
        V,
        "the appendix comparison tolerance loosened by 10⁶",
    ),
    M(
        "val-mujoco-self",
        "validation/engines.py",
        ("M_mj, h_mj = mj.terms(q, qdot_w)", "M_mj, h_mj = M_pin, h_pin"),
        V,
        "the MuJoCo cross-check compares Pinocchio with itself",
    ),
    M(
        "val-factor-C31",
        "papers/omni/model.py",
        ("2 * lmx * m1 + 2 * lmx * m2", "3 * lmx * m1 + 2 * lmx * m2"),
        V,
        "one factor changed inside the already-mismatching printed C_31",
    ),
    M(
        "val-drop-H-26",
        "papers/omni/model.py",
        ("Mq, Cq, Hm = M(p, q), C(p, q, eta_m), H(p)", "Mq, Cq, Hm = M(p, q), C(p, q, eta_m), 0 * H(p)"),
        V,
        "H dropped from the printed coupled model (26)",
    ),
    M(
        "val-drop-H-23",
        "papers/omni/model.py",
        ("            Mq[:3, :3] += H(p)\n            return PaperReduced", "            return PaperReduced"),
        V,
        "H dropped from the printed body-frame model (23) as a plant",
    ),
    M(
        "val-sign-M16",
        "papers/omni/model.py",
        ("out[0, 5] = out[5, 0] = m5 * pc5x * s(q2 + q3)", "out[0, 5] = out[5, 0] = -m5 * pc5x * s(q2 + q3)"),
        V,
        "a sign error in a printed M entry",
    ),
    M(
        "val-compare-forgets-H",
        "validation/compare.py",
        ("Dm[:3, :3] -= Hm", "Dm[:3, :3] -= 0 * Hm"),
        V,
        "the comparison of M forgets to take H out of mmdyn's D̄",
    ),
    M(
        "val-world-bias-Tdot",
        "conventions.py",
        ("return T.T @ (M_body @ Tdot @ qdot_world + h_body)", "return T.T @ h_body"),
        V,
        "the world-frame bias conversion drops M Ṫ q̇",
    ),
    M(
        "val-ref-ep-sign",
        "validation/reference.py",
        ("    out[1] += w * p[0]\n", "    out[1] -= w * p[0]\n"),
        V,
        "a sign flip in the independent Euler–Poincaré reference",
    ),
    # --- the reduction: drift terms shared by plant and controller model
    M(
        "sdot-sign",
        "fast/reduced.py",
        ("d = eta[it] * (-sb * eta[ix] + cb * eta[iy])", "d = -eta[it] * (-sb * eta[ix] + cb * eta[iy])"),
        ("test_closed_form.py",),
        "Ṡη's sign flipped (compiled; plant and controller share it)",
    ),
    M(
        "sdot-y-term",
        "fast/reduced.py",
        ("d = eta[it] * (-cb * eta[ix] - sb * eta[iy])", "d = eta[it] * (cb * eta[ix] - sb * eta[iy])"),
        ("test_closed_form.py",),
        "a sign inside Ṡη's y row",
    ),
    M(
        "h-sign",
        "fast/reduced.py",
        ("            hj += val * hfull[r]", "            hj -= val * hfull[r]"),
        ("test_closed_form.py",),
        "the projected bias C̄η + Ḡ with the wrong sign (shared)",
    ),
    M(
        "generic-sdot-sign",
        "reduction/reduced.py",
        ("h = S.T @ pin.rnea(model, data, q, v, Sdot_eta)", "h = S.T @ pin.rnea(model, data, q, v, -Sdot_eta)"),
        ("test_safety_nets.py", "test_reduction.py"),
        "Ṡη's sign in the generic (numpy) reduction",
    ),
    # --- caches
    M(
        "cache-key-eta",
        "fast/reduced.py",
        (
            (
                "key = (q.tobytes(), eta.tobytes())\n        if key == st.key:",
                "key = (q.tobytes(),)\n        if key == st.key:",
            ),
            (
                "key = (q.tobytes(), eta.tobytes())\n        if (st.vetted is not st.key or key != st.key) "
                "and not self._checked_evaluate(st, q, eta, key):\n            return None\n        g =",
                "key = (q.tobytes(),)\n        if (st.vetted is not st.key or key != st.key) and not "
                "self._checked_evaluate(st, q, eta, key):\n            return None\n        g =",
            ),
            (
                "key = (q.tobytes(), eta.tobytes())\n        if (st.vetted is not st.key or key != st.key) "
                "and not self._checked_evaluate(st, q, eta, key):\n            return None\n        M, hfull",
                "key = (q.tobytes(),)\n        if (st.vetted is not st.key or key != st.key) and not "
                "self._checked_evaluate(st, q, eta, key):\n            return None\n        M, hfull",
            ),
        ),
        ("test_safety_nets.py",),
        "the compiled model's memo key ignores η",
    ),
    M(
        "cache-key-q",
        "fast/reduced.py",
        (
            (
                "key = (q.tobytes(), eta.tobytes())\n        if key == st.key:",
                "key = (eta.tobytes(),)\n        if key == st.key:",
            ),
            (
                "key = (q.tobytes(), eta.tobytes())\n        if (st.vetted is not st.key or key != st.key) "
                "and not self._checked_evaluate(st, q, eta, key):\n            return None\n        g =",
                "key = (eta.tobytes(),)\n        if (st.vetted is not st.key or key != st.key) and not "
                "self._checked_evaluate(st, q, eta, key):\n            return None\n        g =",
            ),
            (
                "key = (q.tobytes(), eta.tobytes())\n        if (st.vetted is not st.key or key != st.key) "
                "and not self._checked_evaluate(st, q, eta, key):\n            return None\n        M, hfull",
                "key = (eta.tobytes(),)\n        if (st.vetted is not st.key or key != st.key) and not "
                "self._checked_evaluate(st, q, eta, key):\n            return None\n        M, hfull",
            ),
        ),
        ("test_safety_nets.py",),
        "the compiled model's memo key ignores q",
    ),
    M(
        "step-memo-eta",
        "fast/step.py",
        (
            "if memo.key == (q.tobytes(), self._s[self.nx :].tobytes()):",
            "if memo.key is not None and memo.key[0] == q.tobytes():",
        ),
        ("test_safety_nets.py",),
        "the fast step reuses the controller's evaluation whatever η",
    ),
    # --- integrators and the zero-order hold
    M(
        "rk4-weight",
        "simulation/integrators.py",
        ("(k1 + 2.0 * k2 + 2.0 * k3 + k4)", "(k1 + 2.0000001 * k2 + 2.0 * k3 + k4)"),
        SIM,
        "an RK4 weight 1e-7 off",
    ),
    M(
        "rk4-stage",
        "simulation/integrators.py",
        ("k3 = f(s + 0.5 * dt * k2)", "k3 = f(s + 0.5 * dt * k1)"),
        SIM,
        "RK4's third stage from the wrong slope",
    ),
    M(
        "fast-rk4-weight",
        "fast/step.py",
        (
            "(K[0, j] + 2.0 * K[1, j] + 2.0 * K[2, j] + K[3, j])",
            "(K[0, j] + 2.0 * K[1, j] + 2.0000001 * K[2, j] + K[3, j])",
        ),
        SIM,
        "an RK4 weight 1e-7 off in the compiled step",
    ),
    M(
        "zoh-timing",
        "simulation/runner.py",
        ("tau, cmd = control(t, qm, em)", "tau, cmd = control(t + dt, qm, em)"),
        SIM,
        "the hold samples the controller at the step's end time",
    ),
    M(
        "compiled-ref-timing",
        "fast/loop.py",
        ("    r = ref[k]\n", "    r = ref[min(k + 1, ref.shape[0] - 1)]\n"),
        ("test_closed_form.py",),
        "the compiled loop reads the reference one step late",
    ),
    # --- control laws and gains
    M(
        "diff-swap-k1-k2",
        "fast/laws.py",
        (("+ pf[2] * erx", "+ pf[3] * erx"), ("u2 = pf[3] * reta[0]", "u2 = pf[2] * reta[0]")),
        CL,
        "the diff law with k1 and k2 swapped",
    ),
    M(
        "diff-swap-kp1-kp2",
        "fast/laws.py",
        (
            ("out[0] = retad[0] + pf[0] *", "out[0] = retad[0] + pf[1] *"),
            ("out[1] = retad[1] + pf[1] *", "out[1] = retad[1] + pf[0] *"),
        ),
        CL,
        "the diff law with k_p1 and k_p2 swapped",
    ),
    M(
        "diff-swap-k4-k5",
        "fast/laws.py",
        ("+ pf[5 + j] * (rq[k] - phi)", "+ pf[5 + na - 1 - j] * (rq[k] - phi)"),  # arm_kp reversed: k4 ↔ k5
        CL,
        "the diff arm gains k4 and k5 swapped",
    ),
    M(
        "stability-k1-k2",
        "papers/diff/control.py",
        ("b = np.where(den > 0, 3 * k1 * vd / den", "b = np.where(den > 0, 3 * k2 * vd / den"),
        CL,
        "(31)'s bound with k2 for k1",
    ),
    M(
        "omni-gain-order",
        "fast/laws.py",
        ("kp, kd = pf[i], pf[n + i]", "kp, kd = pf[n - 1 - i], pf[n + i]"),
        CL,
        "the omni law applies the k_p gains in reverse coordinate order",
    ),
    M(
        "omni-A-swap",
        "papers/omni/control.py",
        ("[-np.diag(gains.kp), -np.diag(gains.kd)]", "[-np.diag(gains.kd), -np.diag(gains.kp)]"),
        CL,
        "A of (34) with K_p and K_d swapped",
    ),
    M(
        "omni-body-sign",
        "fast/laws.py",
        ("out[0] = c * v0 + s * v1 + w * (-s * xd0 + c * xd1)", "out[0] = c * v0 + s * v1 - w * (-s * xd0 + c * xd1)"),
        CL,
        "a sign in the omni law's body-frame conversion",
    ),
    # --- safety nets
    M(
        "closure-gap-off",
        "simulation/monitor.py",
        ("if gap > self.closure_tol:", "if gap > 1e3 * self.closure_tol:"),
        NETS,
        "the closure-gap check 1000× too loose",
    ),
    M(
        "speed-check-off",
        "fast/checks.py",
        ("if abs(s[i]) > mon[0]:", "if abs(s[i]) > 1e3 * mon[0]:"),
        NETS,
        "the compiled |η| bound 1000× too loose",
    ),
    M(
        "drift-check-off",
        "fast/checks.py",
        ("if abs(acc) > mon[1]:", "if abs(acc) > 1e3 * mon[1]:"),
        NETS,
        "the compiled loop-closure drift check 1000× too loose",
    ),
    # --- the public calls' boundary (robot.reduced / robot.eta_dot)
    M(
        "memo-unvetted",
        "fast/reduced.py",
        (
            "if (st.vetted is not st.key or key != st.key) and not self._checked_evaluate(st, q, eta, key):\n"
            "            return None\n        g =",
            "if key != st.key and not self._checked_evaluate(st, q, eta, key):\n            return None\n        g =",
        ),
        ("test_fast_boundary_reduced.py",),
        "robot.reduced reuses a memoised state that an unchecked call evaluated",
    ),
    M(
        "state-check-off",
        "fast/reduced.py",
        ("if check and not _inputs_ok(q, eta, _sizes(ints)):", "if False and not _inputs_ok(q, eta, _sizes(ints)):"),
        ("test_fast_boundary.py", "test_fast_boundary_reduced.py"),
        "a new state's checks in the velocity kernel switched off",
    ),
    M(
        "overflow-bound-off",
        "fast/reduced.py",
        ("bad += not abs(h[j]) < SAFE", "bad += 0"),
        ("test_fast_boundary_reduced.py",),
        "robot.reduced vouches for C̄η without bounding h₀",
    ),
    # --- metrics
    M(
        "band-window-omni",
        "papers/omni/case.py",
        ("late = result.t >= scn.t_conv\n    band", "late = result.t > scn.t_conv\n    band"),
        ("test_safety_nets.py", "test_reproduce.py"),
        "the omni band window drops its first sample",
    ),
    M(
        "band-window-diff",
        "papers/diff/case.py",
        ("late = result.t >= scn.t_conv\n    defined", "late = result.t >= 0.0\n    defined"),
        ("test_safety_nets.py", "test_reproduce.py"),
        "the diff bands taken over the whole run",
    ),
    M(
        "torque-window",
        "cases/metrics.py",
        ("late = result.t >= after", "late = result.t >= 0.0"),
        ("test_safety_nets.py", "test_reproduce.py"),
        "the late torque peak taken over the whole run",
    ),
    # --- computed torque on a non-compiled model
    M(
        "ct-drop-G",
        "control/base.py",
        ("rhs = red.D @ a + red.h", "rhs = red.D @ a + red.Ceta"),
        CL,
        "computed torque (numpy path, e.g. the paper models) forgets Ḡ",
    ),
    # --- branches only the zoo's robots run (tests/zoo.py) and options off their defaults
    M(
        "law-continuous-holonomic",
        "fast/laws.py",
        ("xi, xid = math.atan2(q[j + 1], q[j]), eta[i]", "xi, xid = math.atan2(q[j], q[j + 1]), eta[i]"),
        ZOO,
        "the compiled holonomic law reads a continuous arm joint's angle with cos and sin swapped",
    ),
    M(
        "law-continuous-lf",
        "fast/laws.py",
        ("phi = math.atan2(q[iq + 1], q[iq]) if pi[nc + k] != 0 else q[iq]", "phi = q[iq]"),
        ZOO,
        "the compiled leader-follower law takes a continuous arm joint's cos θ for its angle",
    ),
    M(
        "ee-depth-order",
        "description/end_effector.py",
        ("key=lambda h: (-frame_depth(model, h[0]), h[1])", "key=lambda h: h[1]"),
        ZOO,
        "the end-effector guess takes the first name, not the deepest frame, of two matches",
    ),
    M(
        "gain-slot-base-kp",
        "control/generic.py",
        (
            'check_gains(base_kp, 2, "leader-follower base gains [k_p1, k_p2]")',
            'check_gains(np.atleast_1d(base_kp)[::-1], 2, "leader-follower base gains [k_p1, k_p2]")',
        ),
        OFF,
        "ArmLeaderFollower writes k_p1 into k_p2's slot and back (equal by default)",
    ),
    M(
        "gain-slot-arm-kd",
        "control/generic.py",
        (
            'check_gains(arm_kd, n_arm, "leader-follower arm rate gains")',
            'check_gains(arm_kp, n_arm, "leader-follower arm rate gains")',
        ),
        OFF,
        "ArmLeaderFollower's arm rate gains take the position gains' values",
    ),
    M(
        "tmp-name-pattern",
        "io.py",
        (
            r'_TMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")',
            r'_TMP_NAME = re.compile(r"^\..+\.[A-Za-z0-9_-]{7,9}\.tmp$")',
        ),
        OFF,
        "a stale temporary file's name pattern loosened: a user's file of a near name is deleted",
    ),
    M(
        "sandbox-underscore",
        "description/sandbox.py",
        ('if name.startswith("_") or name == "python":', 'if name.startswith("__") or name == "python":'),
        OFF,
        "the sandbox refuses dunder names only: a single '_' name or attribute gets through",
    ),
    M(
        "sandbox-exponent",
        "description/sandbox.py",
        ("if b * math.log2(abs(a)) > MAX_INT_BITS:", "if b > MAX_INT_BITS:"),
        OFF,
        "the sandbox caps the exponent, not the result's size (3 ** 4000 gets through)",
    ),
    M(
        "sandbox-stub-prefix",
        "description/sandbox.py",
        ('return path == STUB_ROOT or path.startswith(STUB_ROOT + "/")', "return path.startswith(STUB_ROOT)"),
        OFF,
        "the stub package root matched as a string prefix (/pkg-evil is inside /pkg)",
    ),
    M(
        "sandbox-allowed-prefix",
        "description/sandbox.py",
        (
            "if os.path.commonpath([real, root]) == root:\n                rel = os.path.relpath(real, root)",
            "if real.startswith(root):\n                rel = real[len(root) + 1 :]",
        ),
        OFF,
        "the child's allowed roots matched as a string prefix (a sibling folder is inside)",
    ),
    M(
        "package-prefix",
        "description/packages.py",
        ("if real.is_relative_to(root):", "if str(real).startswith(str(root)):"),
        OFF,
        "the package index matches its roots as a string prefix (a sibling folder is inside)",
    ),
    M(
        "mpc-box-sign",
        "ocp/solver.py",
        ("bad = np.flatnonzero(np.abs(tau_g) > lim)", "bad = np.flatnonzero(tau_g > lim)"),
        OFF,
        "the MPC box check misses a negative gravity torque beyond the limit",
    ),
    M(
        "mpc-memo-coarse",
        "ocp/mpc.py",
        ("key = round(float(t), 9)", "key = round(float(t), 2)"),
        OFF,
        "the feed-forward memo keyed on a coarse time: nodes between its points get a neighbour's torque",
    ),
)


def _scratch() -> Path:
    tmp = Path(tempfile.mkdtemp(prefix="mmdyn-mutant-"))
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, tmp / name, ignore=shutil.ignore_patterns(".pytest_cache", "*.egg-info"))
        elif src.exists():
            shutil.copy2(src, tmp / name)
    return tmp


def check(m: Mutant) -> None:
    """Raise if a mutant's ``old`` texts do not occur exactly once (the source moved on)."""
    text = (ROOT / "src" / "mmdyn" / m.file).read_text(encoding="utf-8")
    for old, _ in m.edits:
        n = text.count(old)
        if n != 1:
            raise SystemExit(f"mutant {m.name}: {old!r} occurs {n} times in src/mmdyn/{m.file} (must be once)")
        text = text.replace(old, "\0", 1)


def run(m: Mutant, tests: tuple[str, ...] | None, timeout: float, python: str) -> dict:
    tmp = _scratch()
    t0 = time.perf_counter()
    try:
        path = tmp / "src" / "mmdyn" / m.file
        text = path.read_text(encoding="utf-8")
        for old, new in m.edits:
            text = text.replace(old, new, 1)
        path.write_text(text, encoding="utf-8")
        files = [str(Path("tests") / t) if not t.startswith("tests") else t for t in (tests or m.tests)]
        env = {**os.environ, "PYTHONPATH": str(tmp / "src"), "MPLBACKEND": "Agg", "PYTHONDONTWRITEBYTECODE": "1"}
        cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *files]
        try:
            p = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=timeout)
            status = "missed" if p.returncode == 0 else "caught"
            tail = [ln for ln in p.stdout.splitlines() if ln.startswith(("FAILED", "ERROR"))][:1]
            if p.returncode not in (0, 1):
                tail = tail or p.stdout.strip().splitlines()[-1:]
            note = tail[0] if tail else (p.stdout.strip().splitlines() or [""])[-1]
        except subprocess.TimeoutExpired:
            status, note = "caught", f"timeout after {timeout:g} s"
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"name": m.name, "status": status, "seconds": time.perf_counter() - t0, "note": note, "what": m.what}


def sample(mutants: tuple[Mutant, ...], n: int, seed: int) -> tuple[Mutant, ...]:
    """``n`` of ``mutants`` drawn without replacement by ``random.Random(seed)`` (all of them if
    ``n`` is at least their number), in their listed order."""
    import random

    if n >= len(mutants):
        return mutants
    chosen = set(random.Random(seed).sample(range(len(mutants)), n))
    return tuple(m for i, m in enumerate(mutants) if i in chosen)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--only", action="append", metavar="NAME", help="run only this mutant (repeatable)")
    ap.add_argument("--tests", action="append", metavar="FILE", help="run these test files instead of each mutant's")
    ap.add_argument("--jobs", type=int, default=1, help="mutants run in parallel (default 1)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per mutant before it counts as caught")
    ap.add_argument("--sample", type=int, metavar="N", help="run a random sample of N of the (selected) mutants")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0; the same seed, the same sample)")
    ap.add_argument("--gate", action="store_true", help="exit 1 when a mutant is missed (CI's gate)")
    args = ap.parse_args(argv)
    mutants = MUTANTS
    if args.only:
        unknown = set(args.only) - {m.name for m in MUTANTS}
        if unknown:
            ap.error(f"unknown mutant(s) {sorted(unknown)}; --list shows them")
        mutants = tuple(m for m in MUTANTS if m.name in args.only)
    if args.sample is not None:
        if args.sample < 1:
            ap.error(f"--sample must be a positive number of mutants, got {args.sample}")
        mutants = sample(mutants, args.sample, args.seed)
    for m in mutants:
        check(m)
    if args.list:
        for m in mutants:
            print(f"{m.name:22s} src/mmdyn/{m.file:28s} {', '.join(m.tests)}\n{'':22s} {m.what}")
        print(f"{len(mutants)} mutants")
        return 0
    tests = tuple(args.tests) if args.tests else None
    results = []
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for r in pool.map(lambda m: run(m, tests, args.timeout, sys.executable), mutants):
            results.append(r)
            print(f"{r['status']:6s} {r['name']:22s} {r['seconds']:6.1f} s  {r['note'][:90]}", flush=True)
    caught = sum(r["status"] == "caught" for r in results)
    print(f"\nmutation score: {caught}/{len(results)} caught ({100 * caught / max(1, len(results)):.0f} %)")
    missed = [r["name"] for r in results if r["status"] == "missed"]
    if missed:
        print("missed: " + ", ".join(missed))
        if args.gate:
            print("mutation.py --gate: the tests let a bug through; add a test that catches it", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
