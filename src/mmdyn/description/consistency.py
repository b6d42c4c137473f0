"""One truth about the model: the model Pinocchio built must be the description mmdyn checked.

Pinocchio reads a URDF with urdfdom, which silently drops an ``<inertial>`` it cannot parse
(``<mass value=" 1.308 ">``: 0 kg in the model) and ignores XML namespaces; mmdyn parses the
same text with ElementTree (:mod:`.urdf`) and checks *that* parse.  :func:`check_model`
compares, after the build, what Pinocchio has with what mmdyn read:

* the tree: the same movable joints, every link a body frame, each joint's parent joint
  and child link as in the file;
* every body's mass, first moment and rotational inertia (Pinocchio lumps links joined by
  fixed joints into one body: the parsed links of a body are composed the same way, each
  moved by its frame's placement), to ``RTOL`` relative;
* the movable joints' unit axes, and the limits (effort, velocity, and lower/upper of
  revolute and prismatic joints) where the file gives them;
* every body's pseudo-inertia ``[[½ tr(Ī)·1 − Ī, h], [hᵀ, m]]`` (Ī the rotational inertia
  about the body's origin, h = m c) positive semi-definite within the rounding tolerance of
  :mod:`.inertia` — except bodies holding a link whose violation the description accepted
  (``allow_nonphysical``, ``waive_physicality``, a warned triangle inequality).

Any disagreement is a :class:`~mmdyn.exceptions.ModelMismatchError` naming the link or
joint, the quantity and both values.  The check costs about a millisecond for TIAGo.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import ModelMismatchError, NonPhysicalDescriptionError
from .inertia import ATOL, check_inertia
from .inertia import RTOL as INERTIA_RTOL
from .urdf import Description

__all__ = ["RTOL", "check_model"]

#: Relative tolerance of the comparisons (values are equal up to rounding of the lumping).
RTOL = 1e-9

_FIX = (
    "write plain numbers (ASCII digits, no spaces, underscores or hexadecimal) and no XML "
    "namespaces on URDF elements, so that urdfdom reads what mmdyn reads"
)


def _close(a: np.ndarray | float, b: np.ndarray | float, scale: float) -> bool:
    diff = np.max(np.abs(np.asarray(a, float) - np.asarray(b, float)), initial=0.0)
    return bool(diff <= RTOL * scale + 1e-300)


def _fmt(x: np.ndarray | float) -> str:
    arr = np.atleast_1d(np.asarray(x, dtype=float))
    return f"{float(arr[0]):.12g}" if arr.size == 1 else "[" + ", ".join(f"{v:.12g}" for v in arr.ravel()) + "]"


def _hint(log: str, names: Iterable[str]) -> str:
    """urdfdom's own complaint about these links or joints, if it logged one."""
    lines = [ln.strip() for ln in log.splitlines() if ln.strip() and not ln.strip().startswith("at line")]
    wanted = [f"[{n}]" for n in names]
    for i, line in enumerate(lines):
        if any(w in line for w in wanted):
            cause = lines[i - 1] if i > 0 and not any(w in lines[i - 1] for w in wanted) else ""
            said = "; ".join(x.removeprefix("Error:").strip() for x in (cause, line) if x)
            return f" (urdfdom: {said}; {_FIX})"
    return f" ({_FIX})"


def _mismatch(
    desc: Description, element: str, quantity: str, file_value: object, model_value: object, unit: str, hint: str
) -> ModelMismatchError:
    fv = _fmt(file_value) if not isinstance(file_value, str) else file_value  # type: ignore[arg-type]
    mv = _fmt(model_value) if not isinstance(model_value, str) else model_value  # type: ignore[arg-type]
    u = f" {unit}" if unit else ""
    return ModelMismatchError(
        f"{desc.source}: {element} has {quantity} {fv}{u} in the file as mmdyn reads it but {mv}{u} in the "
        f"model Pinocchio built{hint}",
        element=element,
        quantity=quantity,
        file_value=file_value,
        model_value=model_value,
    )


def _parameters(desc: Description, link: str, placement: pin.SE3) -> np.ndarray:
    """The dynamic parameters ``[m, m·c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (inertia about the
    body origin) of ``link`` as mmdyn parsed it, moved by its frame's ``placement`` — in
    numpy: ``pin.Inertia`` refuses the tensors the description accepted as rounding."""
    li = desc.links.get(link)
    if li is None:
        return np.zeros(10)
    rot, trans = np.asarray(placement.rotation), np.asarray(placement.translation)
    m = float(li.mass)
    c = rot @ np.asarray(li.com, float) + trans
    inertia = rot @ np.asarray(li.inertia, float) @ rot.T + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    return np.array(
        [m, *(m * c), inertia[0, 0], inertia[0, 1], inertia[1, 1], inertia[0, 2], inertia[1, 2], inertia[2, 2]]
    )


def _body_label(model: pin.Model, j: int, links: Sequence[str]) -> str:
    if len(links) == 1:
        return f"link {links[0]!r}"
    return f"the body of joint {model.names[j]!r} (links {', '.join(map(repr, links))}, joined by fixed joints)"


def check_model(desc: Description, model: pin.Model, log: str = "") -> None:
    """Refuse any disagreement between ``model`` (built from ``desc.urdf``) and ``desc``.

    ``log``: what urdfdom wrote while parsing (its complaints name the element it dropped;
    quoted in the message).  Raises :class:`~mmdyn.exceptions.ModelMismatchError`, or
    :class:`~mmdyn.exceptions.NonPhysicalDescriptionError` for a body whose pseudo-inertia
    is not positive semi-definite (see the module docstring).
    """
    _check_tree(desc, model, log)
    frames = {f.name: f for f in model.frames if f.type == pin.FrameType.BODY}
    _check_inertias(desc, model, frames, log)
    _check_joints(desc, model, log)


def _check_tree(desc: Description, model: pin.Model, log: str) -> None:
    movable = [n for n in desc.joint_order if desc.joint_types.get(n) != "fixed"]
    in_model = list(model.names)[2:]  # 0: universe, 1: the planar root joint
    extra = sorted(set(in_model) - set(movable))
    missing = sorted(set(movable) - set(in_model))
    if extra or missing:
        name = (missing or extra)[0]
        raise _mismatch(
            desc,
            f"joint {name!r}",
            "the movable joints",
            f"{len(movable)} joints ({'with' if missing else 'without'} {name!r})",
            f"{len(in_model)} ({'without' if missing else 'with'} it)",
            "",
            _hint(log, [name]),
        )
    body_frames = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    names = set(desc.link_names) or {*desc.joint_parents.values(), *desc.joint_children.values()}
    extra = sorted(body_frames - names)
    missing = sorted(names - body_frames)
    if extra or missing:
        name = (missing or extra)[0]
        raise _mismatch(
            desc,
            f"link {name!r}",
            "the links",
            f"{len(names)} links ({'with' if missing else 'without'} {name!r})",
            f"{len(body_frames)} ({'without' if missing else 'with'} it)",
            "",
            _hint(log, [name]),
        )
    frame_joint = {f.name: int(f.parentJoint) for f in model.frames if f.type == pin.FrameType.BODY}
    for name in movable:
        j = model.getJointId(name)
        parent_link, child_link = desc.joint_parents[name], desc.joint_children[name]
        want_parent = frame_joint[parent_link]
        if int(model.parents[j]) != want_parent or frame_joint[child_link] != j:
            raise _mismatch(
                desc,
                f"joint {name!r}",
                "the parent joint",
                f"{model.names[want_parent]!r} (parent link {parent_link!r}, child {child_link!r})",
                f"{model.names[int(model.parents[j])]!r}",
                "",
                _hint(log, [name, parent_link, child_link]),
            )


def _check_inertias(desc: Description, model: pin.Model, frames: dict[str, pin.Frame], log: str) -> None:
    by_joint: dict[int, list[str]] = {}
    for name in desc.link_names or frames:
        by_joint.setdefault(int(frames[name].parentJoint), []).append(name)
    for j, links in by_joint.items():
        parts = [_parameters(desc, n, frames[n].placement) for n in links]
        p_file = np.sum(parts, axis=0)
        theirs = model.inertias[j]
        p_model = np.asarray(theirs.toDynamicParameters())
        label = _body_label(model, j, links)
        m_file, m_model = float(p_file[0]), float(p_model[0])
        if not _close(m_file, m_model, max(abs(m_file), abs(m_model))):
            element, fv, mv = label, m_file, m_model
            for n, y in zip(links, parts, strict=True):  # a link of the body whose inertial was dropped
                if len(links) > 1 and y[0] != 0 and _close(m_file - y[0], m_model, max(abs(m_file), abs(m_model))):
                    element, fv, mv = f"link {n!r}", float(y[0]), 0.0
            raise _mismatch(desc, element, "mass", fv, mv, "kg", _hint(log, links))
        h_scale = max(np.max(np.abs(p_file[1:4])), np.max(np.abs(p_model[1:4])), 1e-300)
        if not _close(p_file[1:4], p_model[1:4], h_scale):
            raise _mismatch(
                desc,
                label,
                "first moment of mass (m·c, body frame)",
                p_file[1:4],
                p_model[1:4],
                "kg·m",
                _hint(log, links),
            )
        i_scale = max(np.max(np.abs(p_file[4:])), np.max(np.abs(p_model[4:])), 1e-300)
        if not _close(p_file[4:], p_model[4:], i_scale):
            raise _mismatch(
                desc,
                label,
                "rotational inertia (Ixx, Ixy, Iyy, Ixz, Iyz, Izz about the body origin)",
                p_file[4:],
                p_model[4:],
                "kg·m²",
                _hint(log, links),
            )
        _check_pseudo_inertia(desc, model, j, links, theirs)


def _accepted(desc: Description, links: Sequence[str]) -> bool:
    """Whether a link of ``links`` has a violation the description accepted: waived
    (``allow_nonphysical``, ``waive_physicality``) or a warned triangle inequality."""
    waived = {v.link for v in desc.waived}
    for n in links:
        if n in waived:
            return True
        li = desc.links.get(n)
        found = check_inertia(n, li.mass, li.inertia) if li is not None else []
        if found and all(v.condition == "triangle inequality" for v in found):
            return True
    return False


def _check_pseudo_inertia(desc: Description, model: pin.Model, j: int, links: Sequence[str], y: pin.Inertia) -> None:
    if y.mass == 0 and not np.any(y.inertia):
        return  # a massless frame
    pseudo = np.asarray(y.toPseudoInertia().toMatrix())
    if not np.all(np.isfinite(pseudo)):
        lam0, scale = float("nan"), 0.0
    else:
        lam = np.linalg.eigvalsh(pseudo)
        lam0, scale = float(lam[0]), float(np.max(np.abs(lam)))
    if not lam0 >= -max(INERTIA_RTOL * scale, ATOL * len(links)) and not _accepted(desc, links):
        raise NonPhysicalDescriptionError(
            links[0] if len(links) == 1 else model.names[j],
            "positive definiteness",
            f"the model body {_body_label(model, j, links)} has a pseudo-inertia whose smallest eigenvalue "
            f"is {lam0:.4g} < 0",
            desc.source,
        )


def _check_joints(desc: Description, model: pin.Model, log: str) -> None:
    q = pin.neutral(model)
    for name in desc.joint_order:
        if name not in desc.joint_axes:
            continue
        j = model.getJointId(name)
        joint = model.joints[j]
        if joint.nv != 1:
            continue
        jdata = joint.createData()  # not model.createData(): its size grows as the cube of the joints
        joint.calc(jdata, q)
        motion = np.asarray(jdata.S).reshape(6, -1)[:, 0]
        prismatic = desc.joint_types[name] == "prismatic"
        axis = motion[:3] if prismatic else motion[3:]
        rest = motion[3:] if prismatic else motion[:3]
        want = np.asarray(desc.joint_axes[name], float)
        if not (_close(axis, want, 1.0) and _close(rest, 0.0, 1.0)):
            raise _mismatch(desc, f"joint {name!r}", "the unit axis", want, axis, "", _hint(log, [name]))
        lim = desc.joint_limits.get(name)
        if lim is None:
            continue
        checks = [
            ("effort limit", lim.effort, model.effortLimit[joint.idx_v], "N·m or N"),
            ("velocity limit", lim.velocity, model.velocityLimit[joint.idx_v], "rad/s or m/s"),
        ]
        if joint.nq == 1:  # a continuous joint's (cos, sin) has no position limit from the file
            checks += [
                ("lower position limit", lim.lower, model.lowerPositionLimit[joint.idx_q], "rad or m"),
                ("upper position limit", lim.upper, model.upperPositionLimit[joint.idx_q], "rad or m"),
            ]
        for what, given, built, unit in checks:
            if given is None or (np.isnan(given) and np.isnan(built)):
                continue
            if not (given == built or _close(given, built, max(abs(given), abs(float(built))))):
                raise _mismatch(desc, f"joint {name!r}", f"the {what}", given, float(built), unit, _hint(log, [name]))
