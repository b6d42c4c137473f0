"""The omni appendix's compiled twin (``mmdyn.fast.omni_paper``) is the printed module
(``mmdyn.papers.omni``): M, C, G within 1e-12 relative — bit-identical on a libm platform —
at many seeded random states and parameter sets, and so are the reduced terms and η̇ of
``PaperOmniModel(compiled=True)``, which the reproduction runs as its plant.  The check is
not vacuous: one changed entry of the twin's source is caught."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterator

import numpy as np
import pytest

import mmdyn
from mmdyn.fast import HAVE_NUMBA, omni_paper_twin
from mmdyn.papers import paper_model
from mmdyn.papers.omni import PaperOmniModel
from mmdyn.papers.omni import model as omni
from mmdyn.validation.sampling import random_omni_params

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="the twin is compiled (numba)")

RTOL = 1e-12
Terms = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _states(seed: int, n: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``n`` seeded (q, q̇) with angles and rates from small to large (several turns, 10 rad/s)."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            rng.uniform(-np.pi, np.pi, 6) * rng.choice([1e-3, 1.0, 4.0]),
            rng.standard_normal(6) * rng.choice([1e-3, 1.0, 10.0]),
        )


def _worst(terms: Terms, p: omni.OmniParams, seed: int, n: int = 300) -> float:
    """The largest relative difference of ``terms``' (M, C, G) from the printed M, C, G
    (entry by entry; a printed zero must be an exact zero)."""
    worst = 0.0
    for q, qd in _states(seed, n):
        for got, want in zip(terms(q, qd), (omni.M(p, q), omni.C(p, q, qd), omni.G(p, q)), strict=True):
            diff = np.abs(got - want)
            rel = np.divide(diff, np.abs(want), out=np.where(diff > 0, np.inf, 0.0), where=want != 0)
            worst = max(worst, float(rel.max()))
    return worst


def _param_sets() -> list[omni.OmniParams]:
    """The robot's own parameters and four random sets (``mmdyn validate``'s sampler)."""
    rng = np.random.default_rng(25)
    robots = [mmdyn.load("omni")] + [mmdyn.load("omni", params=random_omni_params(rng)) for _ in range(4)]
    return [omni.OmniParams.from_params(r.description.params) for r in robots]


@pytest.fixture(scope="module")
def param_sets() -> list[omni.OmniParams]:
    return _param_sets()


def test_the_twin_is_the_printed_appendix(param_sets):
    for k, p in enumerate(param_sets):
        twin = omni_paper_twin(omni.symbols(p))
        assert twin is not None
        assert _worst(twin.terms, p, seed=k) <= RTOL, k


def _mutated(old: str, new: str) -> Terms:
    """The twin's kernel as plain Python, with ``old`` (occurring once) replaced by ``new``."""
    from mmdyn.fast import omni_paper as module

    src = inspect.getsource(module._mcg.py_func)
    assert src.count(old) == 1, old
    src = src.replace(old, new).replace("@kernel\n", "", 1)
    namespace = {"np": np, "c": np.cos, "s": np.sin}
    exec(compile(src, "<mutated twin>", "exec"), namespace)
    fn, prm = namespace["_mcg"], module.OmniPaperTwin(omni.symbols(PARAMS)).prm
    return lambda q, qd: fn(prm, q, qd)


PARAMS = omni.OmniParams.from_params(mmdyn.load("omni").description.params)


@pytest.mark.parametrize(
    "old, new",
    [
        ("Co[5, 4] = l4 * m5 * pc5x * s(q3) * dq2", "Co[5, 4] = l4 * m5 * pc5x * s(q3) * dq1"),  # C_65: a rate
        ("+ l4 * m5 * pc5x * c(2 * q2 + q3)\n", "+ l4 * m5 * pc5x * c(2 * q2 + q3) * (1 + 1e-9)\n"),  # M_33's last term
        ("Go[5] = -g * m5 * pc5x * c(q2 + q3)", "Go[5] = -g * m5 * pc5x * c(q2 - q3)"),  # G_6: a sign
        (
            "- l1 * m5 * pc5x * s(q1 + q2 + q3) / 2 - l1 * l4",
            "- l1 * m5 * pc5x * s(q1 + q2 + q3) / 3 - l1 * l4",
        ),  # C_43
    ],
)
def test_a_changed_entry_of_the_twin_is_caught(old, new):
    """The comparison fails for the twin's kernel (run as plain Python) with one entry changed."""
    assert _worst(_mutated(old, new), PARAMS, seed=0, n=100) > RTOL


def test_the_unchanged_kernel_run_as_plain_python_passes_the_same_comparison():
    """The control for the test above: the same plain-Python route, nothing changed."""
    assert _worst(_mutated("Mo[5, 5] = m5", "Mo[5, 5] = m5"), PARAMS, seed=0, n=50) <= RTOL


@pytest.mark.parametrize("frame", ["world", "body"])
def test_the_compiled_paper_model_gives_the_printed_reduced_terms(frame):
    robot = mmdyn.load("omni", **({"base_velocity": "body"} if frame == "body" else {}))
    printed, fast = PaperOmniModel(robot), PaperOmniModel(robot, compiled=True)
    assert fast.compiled and not printed.compiled
    rng = np.random.default_rng(7)
    for _ in range(300):
        q, eta = robot.random_state(rng, velocity_scale=float(rng.choice([0.01, 1.0, 10.0])))
        tau = rng.standard_normal(robot.nu)
        a, b = printed.reduced(q, eta), fast.reduced(q, eta)
        for name in ("D", "Ceta", "G", "P"):
            want = getattr(a, name)
            np.testing.assert_allclose(getattr(b, name), want, rtol=RTOL, atol=RTOL * np.abs(want).max(), err_msg=name)
        want = printed.eta_dot(q, eta, tau)
        np.testing.assert_allclose(fast.eta_dot(q, eta, tau), want, rtol=RTOL, atol=RTOL * np.abs(want).max())


def test_the_reproduction_runs_the_twin_and_the_default_stays_printed(omni, tmp_path):
    from mmdyn import cases
    from mmdyn.cases.runs import Context

    assert not paper_model(omni).compiled
    assert paper_model(omni, compiled=True).compiled
    ctx = Context(out=tmp_path)
    pm, why = ctx.paper_model(omni, cases.get("omni").printed_model)
    assert why is None and pm.compiled
