r"""The end-effector frame: chosen by name (``mmdyn.load(..., ee_frame=NAME)``), else guessed.

The end effector is the Pinocchio frame whose world position mmdyn traces and draws (the
replay's and the live viewer's ``ee_actual`` trace, ``mmdyn track``'s end-effector path,
the papers' figures) and that inverse kinematics aims.  :func:`choose_end_effector` returns
``(frame name, how it was chosen)``:

1. ``ee_frame=NAME`` given: that frame (any Pinocchio frame: a link, a joint, an operational
   frame); an unknown name raises :class:`~mmdyn.exceptions.FrameNotFoundError` listing
   close candidates.
2. Else the **documented guess**, among the model's link (BODY) and operational (OP_FRAME)
   frames:

   a. a frame named ``end_effector`` (mmdyn's built-in robots: the papers' numbers use it);
   b. else the first keyword group, in this order, that names some frame (a name's
      ``_``/``-``/``.``-separated words; long keywords may start a word, short ones must
      be one): ``tcp``; ``grasp`` (``*grasping_frame``: TIAGo's); ``ee``, ``eef``,
      ``end_effector``; ``tool``; ``gripper``; ``flange``; ``hand``, ``palm`` — and among
      that group's frames the deepest (most joints between it and the root), ties broken
      by name (so of two arms, ``*left*`` before ``*right*``);
   c. else the last frame of the longest chain: the deepest link frame (ties: the last in
      the model's frame order), skipping collision helpers (names ending ``_sc`` or
      containing ``collision``) and the frames carried by ``skip_joints`` (the base's
      wheels and casters, given by :class:`mmdyn.assembly.Assembly`); if that skips every
      frame, the deepest of all.

   A model with only the root (no link frame) has no end effector: ``None``.
"""

from __future__ import annotations

import re
from collections.abc import Collection

import pinocchio as pin

from ..exceptions import FrameNotFoundError

__all__ = ["KEYWORD_GROUPS", "choose_end_effector", "frame_depth", "is_helper_frame"]

#: the keyword groups of the guess (2b), in order of preference
KEYWORD_GROUPS: tuple[tuple[str, ...], ...] = (
    ("tcp",),
    ("grasp",),
    ("ee", "eef", "end_effector", "endeffector"),
    ("tool",),
    ("gripper",),
    ("flange",),
    ("hand", "palm"),
)


def frame_depth(model: pin.Model, frame_id: int) -> int:
    """Number of joints between a frame and the root (its parent joint's chain, universe excluded)."""
    j, depth = int(model.frames[frame_id].parentJoint), 0
    while j > 0:
        depth += 1
        j = int(model.parents[j])
    return depth


def _words(name: str) -> list[str]:
    return [w for w in re.split(r"[_\-.\s/]+", name.lower()) if w]


def _matches(name: str, group: tuple[str, ...]) -> bool:
    low = name.lower()
    for kw in group:
        if "_" in kw:
            if kw in low:
                return True
            continue
        for w in _words(name):
            if w == kw or (len(kw) >= 4 and w.startswith(kw)):
                return True
    return False


def is_helper_frame(name: str) -> bool:
    """Whether a frame is a collision helper (a name ending ``_sc`` or containing ``collision``)."""
    low = name.lower()
    return low.endswith("_sc") or "collision" in low


def _carried_by(model: pin.Model, frame_id: int, joints: Collection[int]) -> bool:
    j = int(model.frames[frame_id].parentJoint)
    while j > 0:
        if j in joints:
            return True
        j = int(model.parents[j])
    return False


def choose_end_effector(
    model: pin.Model, ee_frame: str | None = None, *, skip_joints: Collection[str] = ()
) -> tuple[str | None, str]:
    """``(frame name, how it was chosen)`` (see the module docstring); None if there is no link frame.
    ``skip_joints``: joints (wheels, casters) whose frames the fallback guess (2c) passes over.

    Raises :class:`~mmdyn.exceptions.FrameNotFoundError` for an ``ee_frame`` the model lacks.
    """
    names = [f.name for f in model.frames]
    if ee_frame is not None:
        if not model.existFrame(str(ee_frame)):
            links = [f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)]
            raise FrameNotFoundError(str(ee_frame), names, links)
        return str(ee_frame), "given (ee_frame=)"
    cand = [(i, f.name) for i, f in enumerate(model.frames)
            if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME) and i > 0]  # fmt: skip
    if not cand:
        return None, "the model has no link frame"
    if any(n == "end_effector" for _, n in cand):
        return "end_effector", "guessed: the frame named 'end_effector'"
    for group in KEYWORD_GROUPS:
        hits = [(i, n) for i, n in cand if _matches(n, group)]
        if hits:
            i, n = min(hits, key=lambda h: (-frame_depth(model, h[0]), h[1]))
            others = len(hits) - 1
            more = (
                f" ({others} other frame{'s' if others != 1 else ''} match; deepest, then name order)" if others else ""
            )
            return n, f"guessed: the deepest frame named like {'/'.join(group)!r}{more}"
    skip = {model.getJointId(n) for n in skip_joints if model.existJointName(n)}
    kept = [(i, n) for i, n in cand if not is_helper_frame(n) and not _carried_by(model, i, skip)]
    skipped = " (collision helpers, wheels and casters skipped)" if kept and len(kept) < len(cand) else ""
    pool = kept or cand
    depth = max(frame_depth(model, i) for i, _ in pool)
    i, n = [(i, n) for i, n in pool if frame_depth(model, i) == depth][-1]
    return n, (
        f"guessed: no frame named like an end effector; the last frame of the longest chain ({depth} joints){skipped}"
    )
