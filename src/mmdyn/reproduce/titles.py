"""The cases' names and one-line titles, apart from the cases themselves so that
``mmdyn reproduce --help`` lists them without importing numpy or Pinocchio."""

from __future__ import annotations

__all__ = ["CASE_TITLES"]

#: case name → one-line title (the order of :data:`mmdyn.reproduce.cases.CASES`).
CASE_TITLES = {
    "omni": "omni paper run: 5 ms, 150 s, χ(0) = [0, 0, 0, π/2, π, 0, 0…]",
    "diff-circle": "diff paper, circle (33), Table 2 gains",
    "diff-lemniscate": "diff paper, lemniscate (34), Table 3 gains",
    "diff-lissajous": "diff paper, Lissajous (35)-(37), Table 4 gains",
    "robustness-omni": "omni: ±10 % model error, 3 N·m saturation, measurement noise",
    "robustness-diff": "diff (lemniscate): ±10 % model error, saturation, measurement noise",
}

