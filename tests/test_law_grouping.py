"""The compiled leader-follower law's base rows, bit for bit, in the diff paper's grouping.

The papers' controllers and the generic ones share one kernel per law kind
(:mod:`mmdyn.fast.laws`).  The diff paper's reproduced numbers were made with
``a_ω = ω̇_d + k_p2 e_ω + u2`` where ``u2 = k2 v_d sinc(e_θ) e_ry + k3 e_θ`` is summed
first; summing left to right instead differs in the last bit in about a quarter of the
states, which a long run carries into every reproduced number.  So the kernel's two base
rows are checked for exact equality against the same operations in plain Python floats
(IEEE doubles; the same libm ``sin``/``cos``/``atan2``), at seeded random states of the
diff robot.
"""

from __future__ import annotations

import math

import numpy as np

from mmdyn.fast.laws import leader_follower_law
from mmdyn.papers.diff import DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.papers.diff.reference import ArmGeometry

from .helpers import random_states


def _base_rows(q, eta, rq, reta, retad, kp, k):
    """a_v, a_ω of (14)-(18) as the diff paper's controller has always computed them."""
    th = math.atan2(q[3], q[2])
    c, s = math.cos(th), math.sin(th)
    ex, ey = rq[0] - q[0], rq[1] - q[1]
    eth = math.pi - (math.pi - (rq[2] - th)) % (2.0 * math.pi)
    erx, ery = c * ex + s * ey, -s * ex + c * ey
    sinc = math.sin(eth) / eth if eth != 0.0 else 1.0
    u1 = k[0] * erx
    u2 = k[1] * reta[0] * sinc * ery + k[2] * eth
    return retad[0] + kp[0] * (reta[0] - eta[0]) + u1, retad[1] + kp[1] * (reta[1] - eta[1]) + u2


def test_leader_follower_kernel_keeps_the_diff_papers_grouping_bit_for_bit(robots):
    robot = robots["diff"]
    gains = DiffGains([30, 40, 50, 60], [20, 30, 100, 300, 350])
    law = DiffLeaderFollower(robot, diff_paper_reference("circle", ArmGeometry.from_robot(robot)), gains)
    assert law.law_kernel is leader_follower_law
    pf, pi = law.law_params
    rng = np.random.default_rng(1313)
    kp, k = [float(x) for x in gains.kp], [float(x) for x in gains.k]
    out = np.empty(robot.n_eta)
    for q, eta in random_states(robot, 400, seed=1314, velocity_scale=2.0):
        rq = robot.coordinates(q) + rng.normal(scale=0.3, size=5)
        reta, retad = rng.normal(size=4), rng.normal(size=4)
        leader_follower_law(q, eta, rq, reta, retad, pf, pi, out)
        want = _base_rows(q.tolist(), eta.tolist(), rq.tolist(), reta.tolist(), retad.tolist(), kp, k)
        assert (float(out[0]), float(out[1])) == want
