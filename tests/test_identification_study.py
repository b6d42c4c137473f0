"""Issue 26, item 5, the fast version of ``scripts/identification_study.py``: the diff robot
on a plant perturbed ±30 %, 2¹⁶-count encoders, 0.05 N·m torque noise, 8 noise seeds of an
8 s excitation at 5 ms: the 95 % intervals cover the truth on average at ≥ 85 % (nominal
95 %; 8 seeds × 30 parameters), the held-out torque error is at the noise floor (median
ratio ≤ 1.2), the URDF's model is far off it, and the consistent estimate is as good."""

from __future__ import annotations

import numpy as np

import mmdyn
from mmdyn.identification.study import noise_study


def test_noise_study_fast():
    res = noise_study(mmdyn.load("diff"), seeds=8, sdp_seeds=1, t_final=8.0, dt=0.005, candidates=4)
    assert res.coverage.mean() >= 0.85, res.coverage
    assert np.median(res.ratio) <= 1.2 and res.ratio.max() <= 1.3, res.ratio
    assert res.ratio_urdf > 3.0
    assert res.consistent_ratio.size == 1 and res.consistent_ratio[0] <= 1.2
    s = res.summary()
    assert "mx_link2" in s["rel_std_le_5pct"]  # the arm's last link's first moment is well excited
