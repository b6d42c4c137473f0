"""Reading robot descriptions: xacro expansion, URDF parsing, mmdyn's URDF extensions.

mmdyn reads standard URDF plus three optional elements in the ``urn:mmdyn:urdf`` XML
namespace, which other URDF readers ignore::

    <robot xmlns:mmdyn="urn:mmdyn:urdf" ...>
      <mmdyn:base type="differential|omni" wheels="joint_a joint_b [joint_c]"/>
      <mmdyn:coupling joint="dependent_joint" offset="0">      <!-- θ_dep = Σ gain·θ_k + offset -->
        <mmdyn:term joint="independent_joint" gain="1"/> ...
      </mmdyn:coupling>
      <mmdyn:closure frame_a="tip_on_one_side" frame_b="tip_on_the_other"/>
    </robot>

Actuators are the joints named by standard ``<transmission>`` elements (in document
order); their ``<mechanicalReduction>`` scales the actuator torque into joint torque.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import DescriptionError
from .inertia import InertiaViolation, check_inertia

__all__ = [
    "MMDYN_NS",
    "BaseSpec",
    "CouplingSpec",
    "ClosureSpec",
    "ActuatorSpec",
    "LinkInertial",
    "Description",
    "render_xacro",
    "read_description_file",
    "parse_description",
    "captured_stderr",
]

MMDYN_NS = "urn:mmdyn:urdf"
_NS = {"mmdyn": MMDYN_NS}


@dataclass(frozen=True)
class BaseSpec:
    """The wheeled base: ``kind`` is "differential" or "omni"; ``wheels`` are joint names."""

    kind: str
    wheels: tuple[str, ...]


@dataclass(frozen=True)
class CouplingSpec:
    """A dependent joint of a closed loop: θ_joint = Σ gain_k θ_k + offset (constant)."""

    joint: str
    terms: tuple[tuple[str, float], ...]
    offset: float = 0.0


@dataclass(frozen=True)
class ClosureSpec:
    """Two frames that coincide when a kinematic loop is closed (checked in tests)."""

    frame_a: str
    frame_b: str


@dataclass(frozen=True)
class ActuatorSpec:
    """An actuated joint: joint torque = ``reduction`` × actuator torque."""

    name: str
    joint: str
    reduction: float = 1.0
    effort_limit: float | None = None


@dataclass(frozen=True)
class LinkInertial:
    """A URDF link's inertial element: mass (kg), CoM (m, link frame), tensor (kg·m², CoM)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Description:
    """A robot description ready for Pinocchio, with what mmdyn needs on top of the URDF."""

    name: str
    urdf: str
    source: str
    joint_order: tuple[str, ...]
    joint_types: Mapping[str, str]
    joint_parents: Mapping[str, str]
    joint_children: Mapping[str, str]
    effort_limits: Mapping[str, float]
    links: Mapping[str, LinkInertial]
    cylinder_radii: Mapping[str, float]
    actuators: tuple[ActuatorSpec, ...]
    base: BaseSpec | None = None
    couplings: tuple[CouplingSpec, ...] = ()
    closures: tuple[ClosureSpec, ...] = ()
    package_dirs: tuple[str, ...] = ()
    param_file: Path | None = None
    params: Mapping[str, Any] | None = None
    waived: tuple[InertiaViolation, ...] = field(default=())

    def inertia_violations(self) -> list[InertiaViolation]:
        """Every link inertia that is not physically valid (see :mod:`.inertia`)."""
        out: list[InertiaViolation] = []
        for name, inertial in self.links.items():
            out.extend(check_inertia(name, inertial.mass, inertial.inertia))
        return out


@contextlib.contextmanager
def captured_stderr() -> Iterator[dict[str, str]]:
    """Capture what C++ code (urdfdom, console_bridge) writes to file descriptor 2."""
    sys.stderr.flush()
    saved = os.dup(2)
    out: dict[str, str] = {"text": ""}
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out["text"] = tmp.read().decode("utf-8", errors="replace")


def render_xacro(path: str | Path, mappings: Mapping[str, str] | None = None) -> str:
    """Expand a xacro file with the ``xacro`` package; errors name the file and the cause."""
    import xacro  # heavy-ish import, only needed here

    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"xacro file {path} does not exist")
    try:
        with captured_stderr():
            doc = xacro.process_file(str(path), mappings=dict(mappings or {}))
    except Exception as exc:  # xacro raises XacroException, ExpatError, NameError ...
        msg = " ".join(str(exc).split())
        hint = ""
        if "substitution args not supported" in msg or "$(find" in path.read_text(errors="replace"):
            hint = (
                " Hint: $(find pkg) needs ROS, which mmdyn does not use; replace it with a "
                "path relative to the xacro file."
            )
        raise DescriptionError(
            f"{path}: xacro could not expand the file: {type(exc).__name__}: {msg}.{hint}"
        ) from None
    return doc.toprettyxml(indent="  ")


def read_description_file(path: str | Path, mappings: Mapping[str, str] | None = None) -> str:
    """The URDF text of a ``.urdf`` file, or of a ``.xacro`` file after expansion."""
    path = Path(path)
    if path.suffix == ".xacro" or path.name.endswith(".urdf.xacro"):
        return render_xacro(path, mappings)
    if not path.is_file():
        raise DescriptionError(f"URDF file {path} does not exist")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DescriptionError(f"cannot read URDF file {path}: {exc}") from None


def _float(el: ET.Element, attr: str, source: str, default: float | None = None) -> float:
    text = el.get(attr)
    if text is None:
        if default is not None:
            return default
        raise DescriptionError(f"{source}: <{el.tag}> needs the attribute {attr!r}")
    try:
        return float(text)
    except ValueError:
        raise DescriptionError(f"{source}: <{el.tag} {attr}={text!r}> is not a number") from None


def _vec(text: str | None, n: int = 3) -> np.ndarray:
    if not text:
        return np.zeros(n)
    return np.array([float(x) for x in text.split()], dtype=float)


def parse_description(
    urdf: str,
    *,
    source: str,
    name: str | None = None,
    package_dirs: tuple[str, ...] = (),
    param_file: Path | None = None,
    params: Mapping[str, Any] | None = None,
) -> Description:
    """Parse URDF text into a :class:`Description` (links, joints, actuators, extensions)."""
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as exc:
        raise DescriptionError(f"{source}: not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise DescriptionError(f"{source}: the root element is <{root.tag}>, a URDF needs <robot>")

    links: dict[str, LinkInertial] = {}
    radii: dict[str, float] = {}
    link_names = set()
    for link in root.findall("link"):
        lname = link.get("name")
        if not lname:
            raise DescriptionError(f"{source}: a <link> has no name")
        link_names.add(lname)
        inertial = link.find("inertial")
        if inertial is not None:
            mass_el = inertial.find("mass")
            inertia_el = inertial.find("inertia")
            origin = inertial.find("origin")
            mass = _float(mass_el, "value", source) if mass_el is not None else 0.0
            if inertia_el is not None:
                vals = [_float(inertia_el, k, source, 0.0) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
                ixx, iyy, izz, ixy, ixz, iyz = vals
                tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            else:
                tensor = np.zeros((3, 3))
            com = _vec(origin.get("xyz") if origin is not None else None)
            if origin is not None and np.any(_vec(origin.get("rpy"))):
                from scipy.spatial.transform import Rotation

                rot = Rotation.from_euler("xyz", _vec(origin.get("rpy"))).as_matrix()
                tensor = rot @ tensor @ rot.T
            links[lname] = LinkInertial(mass, com, tensor)
        for tag in ("collision", "visual"):
            for geo in link.findall(f"{tag}/geometry/cylinder"):
                radii.setdefault(lname, _float(geo, "radius", source))

    joint_order: list[str] = []
    types: dict[str, str] = {}
    parents: dict[str, str] = {}
    children: dict[str, str] = {}
    efforts: dict[str, float] = {}
    for joint in root.findall("joint"):
        jname = joint.get("name")
        jtype = joint.get("type")
        if not jname or not jtype:
            raise DescriptionError(f"{source}: a <joint> lacks its name or type")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise DescriptionError(f"{source}: joint {jname!r} needs <parent> and <child>")
        for role, el in (("parent", parent), ("child", child)):
            if el.get("link") not in link_names:
                raise DescriptionError(
                    f"{source}: joint {jname!r} names {role} link {el.get('link')!r}, "
                    f"which is not a <link> of the file"
                )
        types[jname] = jtype
        parents[jname] = parent.get("link")
        children[jname] = child.get("link")
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") is not None:
            efforts[jname] = _float(limit, "effort", source)
        if jtype != "fixed":
            joint_order.append(jname)

    actuators = []
    for trans in root.findall("transmission"):
        for jel in trans.findall("joint"):
            act = trans.find("actuator")
            red = 1.0
            if act is not None:
                red_el = act.find("mechanicalReduction")
                if red_el is not None and red_el.text:
                    red = float(red_el.text)
            jname = jel.get("name")
            if jname not in types:
                raise DescriptionError(
                    f"{source}: transmission {trans.get('name')!r} names joint {jname!r}, "
                    f"which is not a <joint> of the file"
                )
            actuators.append(
                ActuatorSpec(
                    name=(act.get("name") if act is not None else None) or jname,
                    joint=jname,
                    reduction=red,
                    effort_limit=efforts.get(jname),
                )
            )

    base = None
    base_el = root.find("mmdyn:base", _NS)
    if base_el is not None:
        kind = base_el.get("type", "")
        if kind not in ("differential", "omni"):
            raise DescriptionError(
                f"{source}: <mmdyn:base type={kind!r}>: type must be 'differential' or 'omni'"
            )
        base = BaseSpec(kind, tuple(base_el.get("wheels", "").split()))
    couplings = []
    for cel in root.findall("mmdyn:coupling", _NS):
        terms = tuple(
            (t.get("joint", ""), _float(t, "gain", source)) for t in cel.findall("mmdyn:term", _NS)
        )
        couplings.append(CouplingSpec(cel.get("joint", ""), terms, _float(cel, "offset", source, 0.0)))
    closures = tuple(
        ClosureSpec(c.get("frame_a", ""), c.get("frame_b", "")) for c in root.findall("mmdyn:closure", _NS)
    )
    return Description(
        name=name or root.get("name") or "robot",
        urdf=urdf,
        source=source,
        joint_order=tuple(joint_order),
        joint_types=types,
        joint_parents=parents,
        joint_children=children,
        effort_limits=efforts,
        links=links,
        cylinder_radii=radii,
        actuators=tuple(actuators),
        base=base,
        couplings=tuple(couplings),
        closures=closures,
        package_dirs=package_dirs,
        param_file=param_file,
        params=params,
    )


def as_file_like(text: str) -> io.StringIO:
    """A file object over ``text`` (for readers that want files, such as yourdfpy)."""
    return io.StringIO(text)
