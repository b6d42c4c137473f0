r"""Writing identified inertias back into the robot's URDF.

Pinocchio's tree has one body per joint; links fixed to it are **lumped** into it.  Joint
torques see only the lumped body, so that is what identification gives.  It is written
back to the body's **first link** (the joint's child; for the base, the root link), as
that link's ``<inertial>`` (the centre of mass as ``<origin xyz>``, ``rpy="0 0 0"``, the
rotational inertia about the centre of mass in the link's axes); every other link lumped
into the same body loses its ``<inertial>`` (its mass is in the first link's now).  The
written URDF has the identified model's dynamics exactly (tested: it reloads to the same
D̄, C̄η, Ḡ); how the mass splits between links fixed to each other is not identifiable
from joint torques, so no split is claimed.  The rest of the file (joints, geometry,
transmissions) is the loaded description's, unchanged.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import IdentificationError
from ..inertial.parameters import ParameterLayout, inertia_from_parameters

__all__ = ["identified_urdf", "write_urdf"]


def _fmt(x: float) -> str:
    return repr(float(x)) if x != 0 else "0"


def identified_urdf(robot: Any, layout: ParameterLayout, pi: np.ndarray) -> str:
    """The loaded description's URDF text with the bodies' inertias from ``pi`` (module docstring)."""
    model = robot.model
    root = ET.fromstring(robot.description.urdf)
    links = {el.get("name"): el for el in root.findall("link")}
    first: dict[int, str] = {}
    lumped: dict[int, list[str]] = {}
    for f in model.frames:
        if f.type != pin.FrameType.BODY or not (0 < f.parentJoint < model.njoints):
            continue
        if f.parentJoint not in first:
            first[f.parentJoint] = f.name
            if not f.placement.isIdentity(1e-12):
                raise IdentificationError(
                    f"write-back: link {f.name!r} is not at its joint's frame; cannot write its inertia back"
                )
        else:
            lumped.setdefault(f.parentJoint, []).append(f.name)
    for j in range(1, model.njoints):
        name = first.get(j)
        if name is None or name not in links:
            continue
        inertia = inertia_from_parameters(layout.body_parameters(pi, j - 1))
        for other in lumped.get(j, []):
            el = links.get(other)
            old = el.find("inertial") if el is not None else None
            if el is not None and old is not None:
                el.remove(old)
        link = links[name]
        old = link.find("inertial")
        if old is not None:
            link.remove(old)
        if inertia.mass <= 0 and np.abs(inertia.inertia).max() == 0:
            continue
        el = ET.SubElement(link, "inertial")
        c = inertia.lever
        ET.SubElement(el, "origin", xyz=" ".join(_fmt(x) for x in c), rpy="0 0 0")
        ET.SubElement(el, "mass", value=_fmt(inertia.mass))
        Ic = inertia.inertia
        ET.SubElement(
            el,
            "inertia",
            ixx=_fmt(Ic[0, 0]),
            ixy=_fmt(Ic[0, 1]),
            ixz=_fmt(Ic[0, 2]),
            iyy=_fmt(Ic[1, 1]),
            iyz=_fmt(Ic[1, 2]),
            izz=_fmt(Ic[2, 2]),
        )
    ET.indent(root)
    note = (
        "<!-- inertias identified by mmdyn (mmdyn.identification): each Pinocchio body written to its first "
        "link; links lumped into it have no <inertial> -->\n"
    )
    return '<?xml version="1.0" ?>\n' + note + ET.tostring(root, encoding="unicode") + "\n"


def write_urdf(path: str | Path, robot: Any, layout: ParameterLayout, pi: np.ndarray) -> Path:
    """Write :func:`identified_urdf` to ``path`` (atomically)."""
    from ..io import write_text

    return write_text(path, identified_urdf(robot, layout, pi))
