r"""The compiled fast path: every numba kernel of mmdyn, behind a few entry points.

It sits just above :mod:`mmdyn.dynamics` (description → dynamics → **fast** → reduction →
robot → …) and learns a model's structure from plain data — the Pinocchio model, the
velocity map's ``S(q) = S₀ R_b(θ)`` form as arrays, the actuator map, gain arrays — never by
importing the layers above.  Each entry point decides once, and returns None when the
compiled path does not apply (the caller then takes its plain numpy path):

* :func:`compile` ``(model, form, B) -> Compiled | None`` — the reduced dynamics
  (:mod:`.reduced`); a robot keeps the result as ``robot.compiled``, :func:`compiled_of`
  reads it from any model;
* :func:`step_for` ``(robot, plant, dt) -> FastZOHStep | None`` — the RK4 + zero-order-hold
  step (:mod:`.step`);
* :func:`closed_loop` ``(step, law) -> ClosedLoop | None`` — the whole closed loop with a
  compiled control law (:mod:`.loop`, the laws in :mod:`.laws`);
* :func:`node_for` ``(robot, dt) -> FastNode | None`` — an optimal-control node: the RK4 +
  zero-order-hold step, its Jacobians and a packed least-squares cost, for crocoddyl's
  ``calc``/``calcDiff`` (:mod:`.node`);
* :class:`CompiledDerivatives` ``(compiled, theta_index)`` — the reduced derivatives
  ∂f/∂(q, η, τ) (:mod:`.derivatives`; ``mmdyn.reduction.ReducedDerivatives`` decides when);
* :func:`omni_paper_twin` ``(symbols) -> OmniPaperTwin | None`` — the omni paper's printed
  appendix M, C, G compiled (:mod:`.omni_paper`, a twin of ``mmdyn.papers.omni``, tested
  equal), for the printed model as a plant.

:mod:`.layout` is the packed layout the kernels exchange (:class:`Head`, :class:`Row`,
:class:`Layout`); :mod:`.checks` the compiled divergence checks; :mod:`.cache` keeps numba's
on-disk cache in step with the sources.  Outside this package nobody imports a ``_private``
name from it, and only this package defines kernels (``tests/test_fast_boundary.py``).
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # what the lazy table below gives, for type checkers
    from .cache import KERNEL_MODULES, compiled_on_disk, ensure_fresh, refresh
    from .checks import NO_CHECKS, all_finite, problem
    from .derivatives import CompiledDerivatives
    from .kernel import HAVE_NUMBA, kernel, on_first_compile
    from .laws import LAWS, apply_law, holonomic_law, leader_follower_law
    from .layout import Head, Layout, Row, tree_indices
    from .loop import ClosedLoop, closed_loop
    from .node import FastNode, NodeBuffers, node_for, pack_cost
    from .omni_paper import OMNI_PAPER_SYMBOLS, OmniPaperTwin, omni_paper_twin
    from .reduced import Compiled, compile
    from .step import FastZOHStep, as_step, compiled_of, same_structure, step_for

lazy_exports(__name__, {
    ".cache": ("KERNEL_MODULES", "compiled_on_disk", "ensure_fresh", "refresh"),
    ".checks": ("NO_CHECKS", "all_finite", "problem"),
    ".derivatives": ("CompiledDerivatives",),
    ".kernel": ("HAVE_NUMBA", "kernel", "on_first_compile"),
    ".laws": ("LAWS", "apply_law", "holonomic_law", "leader_follower_law"),
    ".layout": ("Head", "Layout", "Row", "tree_indices"),
    ".loop": ("ClosedLoop", "closed_loop"),
    ".node": ("FastNode", "NodeBuffers", "node_for", "pack_cost"),
    ".omni_paper": ("OMNI_PAPER_SYMBOLS", "OmniPaperTwin", "omni_paper_twin"),
    ".reduced": ("Compiled", "compile"),
    ".step": ("FastZOHStep", "as_step", "compiled_of", "same_structure", "step_for"),
})  # fmt: skip

__all__ = [
    "HAVE_NUMBA", "KERNEL_MODULES", "LAWS", "NO_CHECKS", "all_finite", "ClosedLoop", "Compiled", "CompiledDerivatives",
    "FastZOHStep", "Head", "Layout", "Row", "apply_law", "as_step", "closed_loop", "compile", "compiled_of",
    "compiled_on_disk", "ensure_fresh", "holonomic_law", "kernel", "leader_follower_law", "problem", "refresh",
    "same_structure", "step_for", "tree_indices", "on_first_compile", "INTERFACE",
    "OMNI_PAPER_SYMBOLS", "OmniPaperTwin", "omni_paper_twin", "FastNode", "NodeBuffers", "node_for", "pack_cost",
]  # fmt: skip

#: The backend interface: the only names of this package that modules outside it use, and
#: only from ``mmdyn.fast`` itself, never from its modules (``tests/test_house.py``).  The
#: decisions "compiled or plain" are its entry points, each taken once where the object is
#: made: :func:`compile` per robot (``robot.compiled``; :func:`compiled_of` reads it),
#: :func:`step_for` / :func:`as_step` per simulation step, :func:`closed_loop` per closed
#: loop, :class:`CompiledDerivatives` per derivative evaluator; None or a plain object means
#: the caller's numpy path.  A law is written once as a reference (:mod:`mmdyn.control.laws`)
#: and once here, compiled (``holonomic_law``, ``leader_follower_law``).
INTERFACE = (
    # decisions, one per robot / step / loop
    "compile", "compiled_of", "step_for", "as_step", "closed_loop", "node_for",
    # what they return
    "Compiled", "FastZOHStep", "ClosedLoop", "CompiledDerivatives", "FastNode",
    # the packed least-squares cost of a FastNode
    "pack_cost",
    # the compiled twins of the reference laws
    "holonomic_law", "leader_follower_law",
    # checks shared with the plain path
    "all_finite", "problem",
    # the first-use compile note and numba's on-disk cache
    "on_first_compile", "compiled_on_disk",
    # the omni paper's printed appendix model, compiled (its plant in the reproduction)
    "omni_paper_twin", "OMNI_PAPER_SYMBOLS",
)  # fmt: skip
