"""Base kinds: one class a kind, one file a class, one registry (:mod:`.kind`).

``from mmdyn.bases import Skid``; ``mmdyn.load(path, base=Skid(icr_offset=0.1))`` or
``base="skid"``.  :func:`names` lists the kinds in their order; :func:`make` turns ``base=``
into an instance; :func:`detect` decides a kind from the wheels when ``base=`` is not given.
A new kind is a new file here (a :class:`BaseKind` subclass decorated with :func:`register`)
imported below.
"""

from __future__ import annotations

# the kinds (each class's ``order`` sets its place in listings, not the import order)
from .differential import Differential
from .kind import BaseKind, detect, hint, kind_class, kinds, make, names, register, summaries
from .mecanum import Mecanum, MecanumO
from .omni import Omni
from .planar import Planar
from .skid import Skid
from .steered import Steered, Swerve
from .swedish import Swedish

__all__ = [
    "BaseKind",
    "register",
    "kinds",
    "names",
    "summaries",
    "hint",
    "kind_class",
    "make",
    "detect",
    "Differential",
    "Skid",
    "Omni",
    "Mecanum",
    "MecanumO",
    "Swedish",
    "Planar",
    "Steered",
    "Swerve",
    "HOLONOMIC_KINDS",
    "LEADER_FOLLOWER_KINDS",
]

#: the kinds the holonomic computed torque applies to
HOLONOMIC_KINDS = tuple(k.name for k in kinds() if k.law == "holonomic")
#: the kinds the leader-follower law applies to
LEADER_FOLLOWER_KINDS = tuple(k.name for k in kinds() if k.law == "leader-follower")
