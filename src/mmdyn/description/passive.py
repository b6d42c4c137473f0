"""Passive joints on the wheel path: suspension locking and ``<mimic>`` joints.

* :func:`find_suspension` names the passive suspension joints of a description: a
  prismatic or bounded revolute joint without a transmission whose child link carries a
  continuous joint named ``*wheel*`` (erd's ``tiago_dual``: ``suspension_left_joint`` /
  ``suspension_right_joint``, z, ±5 mm), or any such joint named ``*suspension*``; not a
  revolute joint about its parent's vertical (a steer joint, :mod:`mmdyn.bases.steered`).
* :func:`find_casters` names passive caster joints: continuous joints named
  ``*caster*``/``*castor*`` without a transmission (swivel and spin).
* :func:`lock_joints` makes joints fixed at a stated position: the URDF's joint becomes
  ``type="fixed"`` with its origin moved by the joint's motion at that position (a
  prismatic joint's origin shifts by ``value · axis``, a revolute's rotates by ``value``
  about its axis), so Pinocchio merges the child into its parent body and the wheels hang
  from the base through fixed joints.
* :func:`mimic_specs` turns ``<mimic joint=.. multiplier=.. offset=..>`` into linear
  couplings on the primary joint (chains resolved to the first primary; a loop or a
  missing primary is a :class:`~mmdyn.exceptions.MimicError` naming both joints).
  Pinocchio builds the tree with the mimic joints as independent joints (its own mimic
  support takes one primary and its Coriolis matrix is wrong with it); mmdyn's reduction
  couples them (:class:`~mmdyn.reduction.maps.LinearCoupling`).
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import numpy as np

from ..exceptions import DescriptionError, JointNotFoundError, MimicError
from .urdf import CouplingSpec, Description, parse_number, split_vector

__all__ = ["find_suspension", "find_casters", "lock_joints", "lock_position", "mimic_specs"]


#: Largest ``lock_joints`` position (m or rad) accepted.
MAX_LOCK_POSITION = 1e3


def _root(desc: Description) -> ET.Element:
    return ET.fromstring(desc.urdf)


def _actuated(root: ET.Element) -> set[str]:
    return {j.get("name", "") for t in root.findall("transmission") for j in t.findall("joint")}


def _vertical_revolutes(root: ET.Element) -> set[str]:
    """Revolute joints turning about their parent link's z axis: steer joints (a suspension
    moves its wheel up and down, it does not turn it about the vertical)."""
    out = set()
    for j in root.findall("joint"):
        if j.get("type") != "revolute":
            continue
        axis_el, origin = j.find("axis"), j.find("origin")
        try:
            axis = split_vector(axis_el.get("xyz", "1 0 0"), 3, "axis ") if axis_el is not None else np.eye(3)[0]
            rpy = split_vector(origin.get("rpy", "0 0 0"), 3, "rpy ") if origin is not None else np.zeros(3)
        except DescriptionError:  # malformed: the parser reports it elsewhere
            continue
        if not np.linalg.norm(axis) > 0:
            continue
        z = (_rpy_matrix(rpy) @ (axis / np.linalg.norm(axis)))[2]
        if abs(abs(z) - 1.0) < 1e-9:
            out.add(j.get("name", ""))
    return out


def find_suspension(desc: Description) -> tuple[str, ...]:
    """Passive suspension joints of ``desc`` (see the module docstring), in document order."""
    root = _root(desc)
    actuated = _actuated(root)
    wheel_parents = {
        desc.joint_parents[n] for n, t in desc.joint_types.items() if t == "continuous" and "wheel" in n.lower()
    }
    vertical = _vertical_revolutes(root)
    out = []
    for n in desc.joint_order:
        t = desc.joint_types[n]
        if t not in ("prismatic", "revolute") or n in actuated or n in vertical:
            continue
        if desc.joint_children[n] in wheel_parents or "suspension" in n.lower():
            out.append(n)
    return tuple(out)


def find_casters(desc: Description) -> tuple[str, ...]:
    """Passive caster joints (continuous, named ``*caster*``/``*castor*``, no transmission)."""
    actuated = _actuated(_root(desc))
    return tuple(
        n
        for n in desc.joint_order
        if desc.joint_types[n] == "continuous"
        and n not in actuated
        and ("caster" in n.lower() or "castor" in n.lower())
    )


def lock_position(desc: Description, joint: str) -> float:
    """The default lock position of ``joint``: 0 (its URDF zero), clipped into its limits."""
    if joint not in desc.joint_types:
        raise JointNotFoundError(joint, desc.joint_order, role="locked joint")
    lim = desc.joint_limits.get(joint)
    if lim is None or desc.joint_types[joint] == "continuous":
        return 0.0
    lo = 0.0 if lim.lower is None else lim.lower  # urdfdom's defaults
    hi = 0.0 if lim.upper is None else lim.upper
    return float(min(max(0.0, lo), hi)) if lo <= hi else 0.0


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.rpy.rpyToMatrix(*(float(a) for a in rpy)))


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.exp3(np.asarray(axis, float) / np.linalg.norm(axis) * angle))


def lock_joints(desc: Description, positions: Mapping[str, float]) -> Description:
    """``desc`` with the joints ``positions`` names made fixed at those positions (m or rad)."""
    if not positions:
        return desc
    import pinocchio as pin

    root = _root(desc)
    found = set()
    for j in root.findall("joint"):
        name = j.get("name", "")
        if name not in positions:
            continue
        jtype = j.get("type")
        value = float(positions[name])
        if not (np.isfinite(value) and abs(value) <= MAX_LOCK_POSITION):
            raise DescriptionError(
                f"{desc.source}: lock position of joint {name!r} is {value!r}; give a number in "
                f"[-{MAX_LOCK_POSITION:g}, {MAX_LOCK_POSITION:g}] (m or rad)"
            )
        if jtype not in ("prismatic", "revolute", "continuous"):
            raise DescriptionError(
                f"{desc.source}: joint {name!r} is {jtype!r}; only prismatic, revolute and continuous "
                f"joints can be locked"
            )
        origin = j.find("origin")
        if origin is None:
            origin = ET.SubElement(j, "origin")
        where = f"{desc.source}: joint {name!r}: "
        xyz = split_vector(origin.get("xyz") or "0 0 0", 3, where + "<origin> xyz=")
        rpy = split_vector(origin.get("rpy") or "0 0 0", 3, where + "<origin> rpy=")
        axis = np.asarray(desc.joint_axes.get(name, np.array([1.0, 0.0, 0.0])), float)
        R = _rpy_matrix(rpy)
        if jtype == "prismatic":
            xyz = xyz + R @ (axis / np.linalg.norm(axis)) * value
        else:
            R = R @ _axis_rotation(axis, value)
            rpy = np.asarray(pin.rpy.matrixToRpy(R))
        origin.set("xyz", " ".join(repr(float(c)) for c in xyz))
        origin.set("rpy", " ".join(repr(float(c)) for c in rpy))
        j.set("type", "fixed")
        for tag in ("limit", "mimic", "dynamics", "safety_controller", "axis"):
            for el in j.findall(tag):
                j.remove(el)
        found.add(name)
    missing = [n for n in positions if n not in found]
    if missing:
        raise JointNotFoundError(missing[0], desc.joint_order, role="locked joint")
    types = dict(desc.joint_types)
    types.update({n: "fixed" for n in found})
    return dataclasses.replace(
        desc,
        urdf=ET.tostring(root, encoding="unicode"),
        joint_types=types,
        joint_order=tuple(n for n in desc.joint_order if n not in found),
    )


def mimic_specs(desc: Description) -> tuple[CouplingSpec, ...]:
    """``<mimic>`` joints of ``desc`` as couplings ``dependent = multiplier · primary + offset``.

    A chain (``c`` mimics ``b`` mimics ``a``) is resolved onto ``a``; a loop, or a mimic
    of a joint that is not a movable joint of the file, raises :class:`MimicError`
    naming both joints.
    """
    root = _root(desc)
    mimic: dict[str, tuple[str, float, float]] = {}
    for j in root.findall("joint"):
        el = j.find("mimic")
        if el is None or j.get("type") == "fixed":
            continue
        name = j.get("name", "")
        primary = el.get("joint", "")
        try:
            mult = parse_number(el.get("multiplier", "1"), "multiplier")
            off = parse_number(el.get("offset", "0"), "offset")
        except DescriptionError as exc:
            raise MimicError(
                f"{desc.source}: joint {name!r} <mimic joint={primary!r} multiplier={el.get('multiplier')!r} "
                f"offset={el.get('offset')!r}>: multiplier and offset must be numbers ({exc})"
            ) from None
        if not (np.isfinite(mult) and np.isfinite(off)):
            raise MimicError(f"{desc.source}: joint {name!r} <mimic>: multiplier and offset must be finite")
        mimic[name] = (primary, mult, off)
    specs = []
    for name, (primary, mult, off) in mimic.items():
        seen = [name]
        while primary in mimic:
            if primary in seen:
                loop = " → ".join([*seen, primary])
                raise MimicError(
                    f"{desc.source}: mimic loop: joint {name!r} and joint {primary!r} mimic each other "
                    f"({loop}); one joint of the loop must be a primary (remove its <mimic>)"
                )
            seen.append(primary)
            p2, m2, o2 = mimic[primary]
            primary, mult, off = p2, mult * m2, mult * o2 + off
        if desc.joint_types.get(primary) in (None, "fixed"):
            what = "is not a joint of the file" if primary not in desc.joint_types else "is a fixed joint"
            raise MimicError(
                f"{desc.source}: joint {name!r} mimics joint {primary!r}, which {what}; name a movable "
                f"joint in <mimic joint=...>, or remove the <mimic> element"
            )
        specs.append(CouplingSpec(name, ((primary, mult),), off))
    return tuple(specs)
