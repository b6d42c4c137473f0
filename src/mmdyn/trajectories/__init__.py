"""Reference trajectories with exact position, velocity and acceleration.

* :mod:`.harmonic` — sums of sinusoids with exact derivatives of any order.
* :mod:`.planar` — base paths (circle (33), lemniscate (34), Lissajous (35)) and the
  heading/speed/yaw rate a differential base needs (atan2, v_d, the *true* θ̇_d).

A reference is a callable ``ref(t) -> ReferenceSample`` (t scalar or array, s).  The
papers' own references live in their packages: :mod:`mmdyn.papers.omni.reference` ((39)-(44))
and :mod:`mmdyn.papers.diff.reference` (IK (5), paths (33)-(35)).
"""

from .harmonic import Harmonic
from .planar import HarmonicPath, Heading, Lemniscate, PlanarPath, circle, heading, lissajous
from .sample import ReferenceSample, wrap_angle

__all__ = [
    "Harmonic",
    "HarmonicPath",
    "Heading",
    "Lemniscate",
    "PlanarPath",
    "ReferenceSample",
    "circle",
    "heading",
    "lissajous",
    "wrap_angle",
]
