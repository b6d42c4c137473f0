"""Reference trajectories with exact position, velocity and acceleration.

* :mod:`.harmonic` — sums of sinusoids with exact derivatives of any order.
* :mod:`.omni` — the omni paper's joint-space reference (39)-(44).
* :mod:`.planar` — base paths (circle (33), lemniscate (34), Lissajous (35)) and the
  heading/speed/yaw rate a differential base needs (atan2, v_d, the *true* θ̇_d).
* :mod:`.diff` — the diff paper's references: IK (5) from z_ef,d and ψ_ef,d, q_d, η_d, η̇_d.

A reference is a callable ``ref(t) -> ReferenceSample`` (t scalar or array, s).
"""

from .diff import DIFF_TRAJECTORIES, ArmGeometry, DiffReference, diff_paper_reference
from .harmonic import Harmonic
from .omni import JointSpaceReference, omni_paper_reference
from .planar import HarmonicPath, Heading, Lemniscate, PlanarPath, circle, heading, lissajous
from .sample import ReferenceSample, wrap_angle

__all__ = [
    "ArmGeometry",
    "DIFF_TRAJECTORIES",
    "DiffReference",
    "Harmonic",
    "HarmonicPath",
    "Heading",
    "JointSpaceReference",
    "Lemniscate",
    "PlanarPath",
    "ReferenceSample",
    "circle",
    "diff_paper_reference",
    "heading",
    "lissajous",
    "omni_paper_reference",
    "wrap_angle",
]
