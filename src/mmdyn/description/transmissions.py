r"""Actuators from a description: ROS 1 ``<transmission>``, ROS 2 ``<ros2_control>``.

A transmission is a (constant) Jacobian from actuators to joints: the joint efforts are
``τ_joint = B τ_actuator``.  :func:`read_actuation` turns every transmission into
:class:`~.urdf.ActuatorSpec` entries, one per non-zero entry of B (an actuator that drives
several joints has several entries with its name):

* ``SimpleTransmission`` (also PAL's ``Hey5Reducer``, read as its linear part: its
  saturation and dead band are not modelled): ``τ_j = n τ_a``, with the reduction ``n``
  from ``<mechanicalReduction>`` directly under ``<transmission>`` (ROS 1, PR2's form),
  under ``<actuator>`` (ROS 1, TIAGo's form) or ``<joint><mechanical_reduction>`` (ROS 2,
  inside ``<ros2_control>``); two places giving different values are an error;
* ``DifferentialTransmission`` (ros_control's convention, actuators/joints by ``<role>`` or
  in document order): ``τ_j1 = n_j1 (n_a1 τ_a1 + n_a2 τ_a2)``, ``τ_j2 = n_j2 (n_a1 τ_a1 − n_a2 τ_a2)``;
* ``FourBarLinkageTransmission``: ``τ_j1 = n_j1 n_a1 τ_a1``,
  ``τ_j2 = n_j2 (n_a2 τ_a2 − n_j1 n_a1 τ_a1)``;
* PR2's ``WristTransmission`` (``rightActuator``/``leftActuator``, ``flexJoint``/``rollJoint``
  with ``mechanicalReduction`` attributes): ``τ_flex = n_f (n_r τ_r − n_l τ_l)``,
  ``τ_roll = n_r' (−n_r τ_r − n_l τ_l)`` (pr2_mechanism_model's differential wrist);
* PR2's ``PR2GripperTransmission`` is a screw and linkage (nonlinear): not modelled, listed in
  :attr:`Actuation.unsupported` (its joints are then undriven, see ``mmdyn info``);
* any other type is a :class:`~mmdyn.exceptions.DescriptionError` naming it.

``<ros2_control>``: every ``<joint>`` with a ``<command_interface>`` is an actuator (1:1, or
through the ``<transmission>`` of the same block that names it), except a joint that a
transmission already drives (a ROS 1 ``<transmission>`` for Gazebo beside the ROS 2 block, as
TurtleBot3's OpenMANIPULATOR-X has: the command interface is that actuator's, not a second
one) and a joint the block declares a mimic (``<param name="mimic">``: its command follows its
primary's).  Velocity- and
position-commanded joints are modelled as torque inputs all the same (mmdyn's dynamics
take efforts; the hardware's inner loops are not modelled).

Signs are kept as written (``n < 0`` reverses the actuator).  A reduction must be a finite
non-zero plain number (:func:`reduction_value`).  ``<actuator><motorInertia>`` (ROS 1) or
``<actuator><param name="motor_inertia">`` (ROS 2) is the rotor inertia J (kg·m²); it
reflects as the armature ``n² J`` on a joint driven by that actuator alone.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from ..exceptions import TransmissionError

__all__ = ["Actuation", "read_actuation", "reduction_value", "SIMPLE_TYPES", "KNOWN_TYPES"]

#: transmission types read as τ_j = n τ_a (their last ``/``-separated part)
SIMPLE_TYPES = ("SimpleTransmission", "Hey5Reducer")
#: every type :func:`read_actuation` reads (the others are errors)
KNOWN_TYPES = (
    *SIMPLE_TYPES,
    "DifferentialTransmission",
    "FourBarLinkageTransmission",
    "WristTransmission",
    "PR2GripperTransmission",
)
_RED_TAGS = ("mechanicalReduction", "mechanical_reduction")


@dataclass(frozen=True)
class Actuation:
    """What the description says about actuation (see the module docstring).

    ``entries``: one :class:`~.urdf.ActuatorSpec` per entry of B, in document order;
    ``unsupported``: ``(transmission, type)`` of nonlinear transmissions not modelled."""

    entries: tuple[object, ...]
    unsupported: tuple[tuple[str, str], ...] = ()


def reduction_value(
    text: str,
    source: str,
    transmission: str | None,
    parse: Callable[[str, str], float],
    tag: str = "mechanicalReduction",
    attribute: bool = False,
) -> float:
    """A reduction: a finite, non-zero plain number (surrounding whitespace of element text
    is fine); else a :class:`DescriptionError` naming the transmission."""
    shown = f"{tag}={text!r}" if attribute else f"<{tag}>{text.strip()}</{tag}>"
    what = f"{source}: transmission {transmission!r}: {shown}"
    value = parse(text.strip(), what)
    if not (math.isfinite(value) and value != 0):
        raise TransmissionError(
            f"{what}: the reduction must be a finite non-zero number (joint torque = reduction × actuator "
            f"torque; 0 would make the actuator do nothing); give the gear ratio, e.g. 1"
        )
    return value


def _own_reduction(el: ET.Element | None, source: str, tname: str, parse: Callable[[str, str], float]) -> float | None:
    """The reduction an element states (child text or attribute), or None."""
    if el is None:
        return None
    for tag in _RED_TAGS:
        child = el.find(tag)
        if child is not None and child.text is not None and child.text.strip():
            return reduction_value(child.text, source, tname, parse, tag)
        if el.get(tag) is not None:
            return reduction_value(el.get(tag, ""), source, tname, parse, tag, attribute=True)
    return None


def _motor_inertia(act: ET.Element | None, source: str, tname: str, parse: Callable[[str, str], float]) -> float | None:
    if act is None:
        return None
    text = act.findtext("motorInertia")
    if text is None:
        for p in act.findall("param"):
            if p.get("name") == "motor_inertia":
                text = p.text or ""
    if text is None or not text.strip():
        return None
    what = f"{source}: transmission {tname!r}: motor inertia {text.strip()!r}"
    value = parse(text.strip(), what)
    if not (math.isfinite(value) and value >= 0):
        raise TransmissionError(f"{what}: a rotor inertia must be a finite number ≥ 0 (kg·m²); fix or remove it")
    return value


def _ros2_mimic(joint: ET.Element) -> bool:
    """Whether a ``<ros2_control>`` ``<joint>`` is a mimic (``<param name="mimic">``): its command
    follows its primary's, so it is no actuator of its own."""
    return any(p.get("name") == "mimic" and (p.text or "").strip() for p in joint.findall("param"))


def _by_role(els: list[ET.Element], prefix: str) -> list[ET.Element]:
    """Two-member transmissions' actuators/joints ordered by ``role`` (attribute or child), else as written."""

    def role(e: ET.Element) -> str:
        return (e.get("role") or e.findtext("role") or "").strip()

    if all(role(e).startswith(prefix) for e in els):
        return sorted(els, key=role)
    return els


def read_actuation(
    root: ET.Element,
    *,
    source: str,
    joint_types: Mapping[str, str],
    efforts: Mapping[str, float],
    parse: Callable[[str, str], float],
    make: Callable[..., object],
) -> Actuation:
    """The actuator entries of a ``<robot>`` (see the module docstring); ``make`` builds an
    :class:`~.urdf.ActuatorSpec` from keyword arguments."""
    entries: list[object] = []
    unsupported: list[tuple[str, str]] = []
    covered: set[str] = set()

    def add(act_name: str, joint: str, n: float, tname: str, kind: str, inertia: float | None, command: str) -> None:
        if joint not in joint_types:
            raise TransmissionError(
                f"{source}: transmission {tname!r} names joint {joint!r}, which is not a <joint> of the file"
            )
        covered.add(joint)
        entries.append(
            make(
                name=act_name,
                joint=joint,
                reduction=n,
                effort_limit=efforts.get(joint),
                transmission=tname,
                kind=kind,
                motor_inertia=inertia,
                command=command,
            )
        )

    def transmission(trans: ET.Element, commands: Mapping[str, str]) -> None:
        tname = trans.get("name") or "?"
        ttype = (
            trans.findtext("type") or trans.findtext("plugin") or trans.get("type") or "SimpleTransmission"
        ).strip()
        kind = ttype.split("/")[-1].split("::")[-1]
        acts, joints = trans.findall("actuator"), trans.findall("joint")
        top = _own_reduction(trans, source, tname, parse)
        if kind in SIMPLE_TYPES:
            if len(acts) > 1:
                raise TransmissionError(
                    f"{source}: transmission {tname!r} ({ttype}) has {len(acts)} actuators; a simple transmission "
                    f"has one (several joints may share an actuator: give each its own transmission)"
                )
            act = acts[0] if acts else None
            for jel in joints:
                jname = jel.get("name", "")
                given = [
                    (w, r)
                    for w, r in (
                        ("<transmission>", top),
                        ("<actuator>", _own_reduction(act, source, tname, parse)),
                        ("<joint>", _own_reduction(jel, source, tname, parse)),
                    )
                    if r is not None
                ]
                if len({r for _, r in given}) > 1:
                    raise TransmissionError(
                        f"{source}: transmission {tname!r}: reductions "
                        f"{', '.join(f'{r:g} under {w}' for w, r in given)} disagree; give the reduction once"
                    )
                n = given[0][1] if given else 1.0
                name = (act.get("name") if act is not None else None) or jname
                add(name, jname, n, tname, "simple", _motor_inertia(act, source, tname, parse), commands.get(jname, ""))
            return
        if kind in ("DifferentialTransmission", "FourBarLinkageTransmission"):
            if len(acts) != 2 or len(joints) != 2:
                raise TransmissionError(
                    f"{source}: transmission {tname!r} ({ttype}) needs 2 actuators and 2 joints, has "
                    f"{len(acts)} and {len(joints)}; fix the transmission"
                )
            a1, a2 = _by_role(acts, "actuator")
            j1, j2 = _by_role(joints, "joint")
            ar = [_own_reduction(a, source, tname, parse) or 1.0 for a in (a1, a2)]
            jr = [_own_reduction(j, source, tname, parse) or 1.0 for j in (j1, j2)]
            names = [a.get("name") or f"{tname}_actuator{k + 1}" for k, a in enumerate((a1, a2))]
            ji = [_motor_inertia(a, source, tname, parse) for a in (a1, a2)]
            jn = [j1.get("name", ""), j2.get("name", "")]
            label = "differential" if kind.startswith("Differential") else "four-bar"
            table: tuple[tuple[int, int, float], ...]
            if kind.startswith("Differential"):
                table = ((0, 0, jr[0] * ar[0]), (1, 0, jr[0] * ar[1]), (0, 1, jr[1] * ar[0]), (1, 1, -jr[1] * ar[1]))
            else:
                table = ((0, 0, jr[0] * ar[0]), (0, 1, -jr[1] * jr[0] * ar[0]), (1, 1, jr[1] * ar[1]))
            for ia, ij, n in table:
                add(names[ia], jn[ij], n, tname, label, ji[ia], commands.get(jn[ij], ""))
            return
        if kind == "WristTransmission":
            els = {t: trans.find(t) for t in ("rightActuator", "leftActuator", "flexJoint", "rollJoint")}
            missing = [t for t, e in els.items() if e is None or not e.get("name")]
            if missing:
                raise TransmissionError(
                    f"{source}: transmission {tname!r} (WristTransmission) lacks {', '.join(missing)} (with name=); "
                    f"fix the transmission"
                )
            r, left, f, o = (els[t] for t in ("rightActuator", "leftActuator", "flexJoint", "rollJoint"))
            nr, nl, nf, no = (_own_reduction(e, source, tname, parse) or 1.0 for e in (r, left, f, o))
            rn, ln = r.get("name", ""), left.get("name", "")  # type: ignore[union-attr]
            fj, oj = f.get("name", ""), o.get("name", "")  # type: ignore[union-attr]
            for an, jj, n in ((rn, fj, nf * nr), (ln, fj, -nf * nl), (rn, oj, -no * nr), (ln, oj, -no * nl)):
                add(an, jj, n, tname, "differential wrist", None, "")
            return
        if kind == "PR2GripperTransmission":
            unsupported.append((tname, ttype))
            return
        raise TransmissionError(
            f"{source}: transmission {tname!r} has type {ttype!r}, which mmdyn does not model (it reads "
            f"{', '.join(KNOWN_TYPES[:-1])}); give the actuators explicitly with actuators=[joints] "
            f"(--actuators), or use one of those types"
        )

    for trans in root.findall("transmission"):
        transmission(trans, {})
    for block in root.findall("ros2_control"):
        commands = {
            j.get("name", ""): ",".join(c.get("name", "?") for c in j.findall("command_interface"))
            for j in block.findall("joint")
            if j.findall("command_interface") and not _ros2_mimic(j)
        }
        for trans in block.findall("transmission"):
            transmission(trans, commands)
        for jname, cmd in commands.items():
            if jname in covered:  # its transmission's actuator (here, a ROS 1 one, or an earlier block)
                continue
            if jname not in joint_types:
                raise TransmissionError(
                    f"{source}: <ros2_control name={block.get('name')!r}> names joint {jname!r}, which is not a "
                    f"<joint> of the file"
                )
            add(jname, jname, 1.0, f"ros2_control {block.get('name') or '?'}", "command interface", None, cmd)
    return Actuation(tuple(entries), tuple(unsupported))
