"""robot.reduced's compiled boundary check (Compiled.checked_reduced, coriolis_matrix=False)
answers only for inputs the full checks accept and only when C̄η is surely finite — else None,
and the full path raises (or finds C̄η finite) — and then gives the full path's numbers exactly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import DimensionError, InvalidStateError, NumericOverflowError

FIELDS = ("D", "Ceta", "G", "P", "S", "Sdot_eta")


def _same(terms, want) -> None:
    for k in FIELDS:
        assert np.array_equal(getattr(terms, k), getattr(want, k)), k
    assert terms.C is None and want.C is None


@pytest.mark.parametrize("name", ["diff", "omni", "tiago"])
def test_checked_reduced_gives_the_full_paths_numbers(name):
    robot = mmdyn.load(name)
    fast = robot.compiled
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, eta = robot.random_state(rng, velocity_scale=0.3)
        got = fast.checked_reduced(q, eta)
        assert got is not None
        want = robot.dynamics.terms(q.copy(), eta.copy(), coriolis_matrix=False)
        assert len(got) == len(mmdyn.reduction.ReducedTerms._fields) and got[1] is None and got[7] is None
        _same(mmdyn.reduction.ReducedTerms(*got), want)
        _same(robot.reduced(q, eta, coriolis_matrix=False), want)
        _same(robot.reduced(q, eta, coriolis_matrix=False), want)  # the memoised evaluation: the same numbers
        got_terms = robot.reduced(q, eta, coriolis_matrix=False)
        assert isinstance(got_terms, mmdyn.reduction.ReducedTerms)
        assert np.array_equal(got_terms.h, want.h)
        with pytest.raises(AttributeError):  # still frozen
            got_terms.D = None  # type: ignore[misc]


def test_the_one_call_check_of_reduced_refuses_what_the_full_checks_refuse():
    robot = mmdyn.load("omni")
    fast = robot.compiled
    rng = np.random.default_rng(3)
    q, eta = robot.random_state(rng, velocity_scale=0.1)
    bad_q = q.copy()
    bad_q[2:4] *= 1 + 2e-9  # off the unit circle beyond Pinocchio's 1e-9
    assert not pin.isNormalized(robot.model, bad_q, 1e-9)
    near = q.copy()
    near[2:4] *= 1 + 5e-10
    assert pin.isNormalized(robot.model, near, 1e-9) and fast.checked_reduced(near, eta) is not None
    nan_eta, inf_q = eta.copy(), q.copy()
    nan_eta[1], inf_q[0] = np.nan, np.inf
    wide = np.zeros(2 * robot.nq)
    wide[::2] = q
    refused = [(bad_q, eta, InvalidStateError), (q, nan_eta, InvalidStateError), (inf_q, eta, InvalidStateError),
               (q, eta[:-1], DimensionError), (q[:-1], eta, DimensionError), (q, np.append(eta, 0.0), DimensionError),
               (q[None, :], eta, DimensionError), (q, eta[None, :], DimensionError),
               (q, eta.astype(np.float32), None), (list(q), eta, None), (wide[::2], eta, None)]  # fmt: skip
    for memo in (False, True):
        for qq, ee, error in refused:
            if memo and np.size(qq) == robot.nq and np.size(ee) == robot.n_eta:
                # the memoised evaluation holds these very bytes: the kernel alone must refuse
                fast.evaluate(np.ascontiguousarray(qq, dtype=float).ravel(), np.ascontiguousarray(ee, float).ravel())
            assert fast.checked_reduced(qq, ee) is None, (qq, ee)
            if error is None:  # converted by the full path: the same numbers
                _same(
                    robot.reduced(qq, ee, coriolis_matrix=False),
                    robot.dynamics.terms(np.array(qq), np.array(ee, float), coriolis_matrix=False),
                )
            else:
                with pytest.raises(error):
                    robot.reduced(qq, ee, coriolis_matrix=False)
    assert fast.checked_reduced(q[:, None].copy().ravel(), eta) is not None
    fast.evaluate(q, eta)
    assert fast.checked_reduced(q[:, None], eta) is None  # 2-D with the memo's bytes: refused before the kernel


@pytest.mark.parametrize("name", ["diff", "omni"])
def test_the_kernels_entry_points_take_read_only_and_unaligned_vectors(name):
    """checked_reduced calls its kernels through entry points resolved at their first call
    (no type dispatch): a read-only or an unaligned (but contiguous float64) vector — other
    numba types than the first call's — gives the full path's numbers, memoised or not.  A new
    state's vectors reach the checking velocity kernel only as 1-D float64 arrays (a 2-D or
    float32 one is refused before it), a strided one is refused by it; the memoised state,
    once checked, is reused for the same bytes (a strided vector of them reads the same); the
    projection's kernel sees only Pinocchio's results and the object's own buffers."""
    robot = mmdyn.load(name)
    fast = robot.compiled
    rng = np.random.default_rng(7)
    for _ in range(2):
        q, eta = robot.random_state(rng, velocity_scale=0.3)
        frozen = q.copy()
        frozen.flags.writeable = False
        odd = np.frombuffer(bytearray(8 * q.size + 1), offset=1, count=q.size)
        odd[:] = q
        assert not odd.flags.aligned and odd.strides == (8,)
        want = robot.dynamics.terms(q.copy(), eta.copy(), coriolis_matrix=False)
        for qq in (odd, frozen, q):  # a new evaluation first, then the memoised one
            fast.evaluate(q + 1.0, eta)  # (an unchecked evaluation in between: the memo is not vouched for)
            for _ in range(2):
                got = fast.checked_reduced(qq, eta)
                assert got is not None
                assert len(got) == len(mmdyn.reduction.ReducedTerms._fields) and got[1] is None and got[7] is None
                _same(mmdyn.reduction.ReducedTerms(*got), want)
        vel, project, seen, projected = fast._vel_entry, fast._into_entry, [], []
        # (the checked calls: check=True; fast.evaluate below calls the same kernel unchecked)
        fast._vel_entry = lambda *args, seen=seen, vel=vel: (args[-1] and seen.append(args)) or vel(*args)
        fast._into_entry = lambda *args, rec=projected, project=project: (
            rec.append((args, fast.scratch().M, fast.scratch().hfull)) or project(*args)
        )
        strided_q, strided_eta = np.repeat(q, 2)[::2], np.repeat(eta, 2)[::2]
        assert strided_q.tobytes() == q.tobytes()
        for qq, ee in ((q[:, None], eta), (q, eta[None, :]), (q.astype(np.float32), eta)):
            assert fast.checked_reduced(qq, ee) is None
        assert not seen and not projected
        for qq, ee in ((strided_q, eta), (q, strided_eta)):  # the checked memo's bytes: the same values
            _same(mmdyn.reduction.ReducedTerms(*fast.checked_reduced(qq, ee)), want)
        assert not seen and len(projected) == 2
        fast.evaluate(q + 1.0, eta)
        for qq, ee in ((strided_q, eta), (q, strided_eta)):  # a new state: the checking kernel refuses
            assert fast.checked_reduced(qq, ee) is None
        assert len(seen) == 2 and len(projected) == 2
        assert fast.checked_reduced(q, eta) is not None and len(seen) == 3 and len(projected) == 3
        for args, M, hfull in projected:  # the memo's crba and rnea, Pinocchio's gravity torques, our buffers
            assert args[0] is M and args[1] is hfull and args[2].shape == (fast.model.nv,)
            assert not any(np.shares_memory(args[2], x) for x in (q, eta, strided_q, strided_eta))
            assert args[4] is fast._checked_fl and args[5] is fast.scratch().terms_work
        fast._vel_entry, fast._into_entry = vel, project
        _same(robot.reduced(strided_q, eta, coriolis_matrix=False), want)


def test_reduced_vouches_for_a_finite_velocity_term_only_when_it_is_sure():
    """|h₀| beyond the bound: the kernel does not vouch (None); the full path then decides —
    finite C̄η (the same numbers) or NumericOverflowError naming η."""
    robot = mmdyn.load("diff")
    fast = robot.compiled
    q, eta = robot.random_state(np.random.default_rng(1), velocity_scale=1.0)
    big = eta * 1e151  # C̄η ~ 1e302: finite, beyond SAFE = 1e300
    assert fast.checked_reduced(q, big) is None
    want = robot.dynamics.terms(q, big, coriolis_matrix=False)
    assert np.isfinite(want.Ceta).all() and np.abs(want.Ceta).max() > 1e300
    _same(robot.reduced(q, big, coriolis_matrix=False), want)
    huge = eta * 1e200
    assert fast.checked_reduced(q, huge) is None
    with pytest.raises(NumericOverflowError, match="reduced velocity"):
        robot.reduced(q, huge, coriolis_matrix=False)


@pytest.mark.parametrize("name", ["diff", "omni", "tiago"])
def test_the_kernel_refuses_to_vouch_when_the_gravity_torques_pass_their_bound(name):
    """The gravity torques' bound SAFE/(2·Σ|S₀| + 1), computed once and appended to the
    kernel's floats: a torque just below it lets the kernel vouch (0), one at it does not (2)."""
    from mmdyn.fast.layout import Head
    from mmdyn.fast.reduced import SAFE, _project_into

    robot = mmdyn.load(name)
    fast = robot.compiled
    lay = fast.layout
    nnz = int(lay.ints[Head.NNZ])
    gmax = SAFE / (1.0 + 2.0 * np.abs(lay.fl[:nnz]).sum())
    assert fast._checked_fl[-1] == pytest.approx(gmax, rel=1e-12) and np.array_equal(fast._checked_fl[:-1], lay.fl)
    q, eta = robot.random_state(np.random.default_rng(2), velocity_scale=0.1)
    M, hfull, _, _ = fast.evaluate(q, eta)
    g = pin.computeGeneralizedGravity(fast.model, fast.scratch().gdata, q).copy()
    args = (M, hfull)
    assert _project_into(*args, g, lay.ints, fast._checked_fl, fast.scratch().terms_work) == 0
    for value in (fast._checked_fl[-1], -fast._checked_fl[-1], np.inf, np.nan):
        bad = g.copy()
        bad[-1] = value
        assert _project_into(*args, bad, lay.ints, fast._checked_fl, fast.scratch().terms_work) == 2, value
    near = g.copy()
    near[-1] = 0.999 * fast._checked_fl[-1]
    assert _project_into(*args, near, lay.ints, fast._checked_fl, fast.scratch().terms_work) == 0
