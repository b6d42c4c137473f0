"""Pinocchio models from descriptions.

The URDF's root link is attached to the world by a Pinocchio planar joint
(``JointModelPlanar``): configuration ``[x, y, cos θ, sin θ]`` (world frame), velocity
``[v_x, v_y, ω]`` in the **base (body) frame**.  The world-frame rates follow as
``ẋ = cos θ v_x - sin θ v_y``, ``ẏ = sin θ v_x + cos θ v_y``, ``θ̇ = ω`` (see
:mod:`mmdyn.conventions`).
"""

from __future__ import annotations

import os
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..exceptions import DescriptionError, MeshNotFoundError
from .packages import PackageIndex, environment_dirs
from .urdf import Description, captured_stderr

__all__ = [
    "build_model",
    "build_geometry",
    "checked_geometry",
    "missing_meshes",
    "package_index",
    "reattached_geometry",
    "resolved_package_uris",
]


def build_model(desc: Description) -> pin.Model:
    """The Pinocchio model of ``desc`` with a planar root joint; errors name the file.

    The model is then compared with ``desc`` (:func:`.consistency.check_model`): a model
    that differs from the description mmdyn read and checked (an ``<inertial>`` urdfdom
    dropped, a link only urdfdom saw) is refused with a
    :class:`~mmdyn.exceptions.ModelMismatchError`.
    """
    failure: Exception | None = None
    with captured_stderr() as err:
        try:
            model = pin.buildModelFromXML(desc.urdf, pin.JointModelPlanar())
        except (ValueError, RuntimeError) as exc:
            failure = exc
    text = err["text"].strip()
    if failure is not None:
        details = " | ".join(
            line.strip() for line in text.splitlines() if line.strip() and not line.strip().startswith("at line")
        )
        raise DescriptionError(
            f"{desc.source}: Pinocchio cannot build a model from this URDF: {failure}"
            + (f" (urdfdom: {details})" if details else "")
        ) from None
    from .consistency import check_model

    check_model(desc, model, text)  # the model Pinocchio built is the description mmdyn checked
    if text:  # warnings of a successful parse: pass them on
        print(text, file=sys.stderr)
    model.name = desc.name
    params = desc.params or {}
    if "gravity" in params:
        model.gravity.linear = np.array([0.0, 0.0, -float(params["gravity"])])
    return model


def package_index(desc: Description) -> PackageIndex:
    """The package index of ``desc``: its own package or folder, its package folders, then
    those of a ROS environment (:func:`.packages.environment_dirs`)."""
    return PackageIndex.build(desc.source, [*desc.package_dirs, *environment_dirs()])


_PACKAGE_URI = re.compile(r'(filename\s*=\s*")package://([^/"]+)/([^"]*)(")')


def resolved_package_uris(urdf: str, index: PackageIndex) -> str:
    """``urdf`` with every ``filename="package://PKG/rest"`` whose package the index knows
    (by its ``package.xml`` name, wherever its folder is and however it is named) written as
    that folder's absolute path; the others are left to Pinocchio's own search."""

    def repl(m: re.Match[str]) -> str:
        folder = index.find(m.group(2))
        return m.group(0) if folder is None else f"{m.group(1)}{folder / m.group(3)}{m.group(4)}"

    return _PACKAGE_URI.sub(repl, urdf)


def build_geometry(desc: Description, model: pin.Model, kind: str = "visual") -> pin.GeometryModel:
    """Visual or collision geometry of ``desc``: ``package://`` meshes resolved from its
    package index (:func:`package_index`, the same index that resolves a xacro's
    ``$(find)``), else in its package dirs as Pinocchio searches them."""
    gtype = {"visual": pin.GeometryType.VISUAL, "collision": pin.GeometryType.COLLISION}[kind]
    failure: Exception | None = None
    urdf = resolved_package_uris(desc.urdf, package_index(desc))
    with captured_stderr() as err:
        try:
            geom = pin.buildGeomFromUrdfString(model, urdf, gtype, package_dirs=list(desc.package_dirs))
        except (ValueError, RuntimeError) as exc:
            failure = exc
    if failure is not None:
        tag = "visual" if kind == "visual" else "collision"
        missing = [m for m in missing_meshes(desc) if m[2] == tag]
        if missing:
            link, mesh, _ = missing[0]
            dirs = _search_dirs(desc)
            more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
            raise MeshNotFoundError(
                f"{desc.source}: the {kind} mesh {mesh!r} of link {link!r}{more} is not on disk; looked "
                f"in {', '.join(dirs) or 'no package folder'}. Fix: pass package_dirs=[folder] to "
                f"mmdyn.load (--package-dir on the command line) with the folder that holds the "
                f"package {_package(mesh)!r}"
                + (f" (so that folder/{mesh[len('package://') :]} exists)" if mesh.startswith("package://") else "")
                + ", or write the mesh's path (relative to the URDF, or absolute) in its filename"
            ) from None
        details = " | ".join(line.strip() for line in f"{failure}\n{err['text']}".splitlines() if line.strip())
        if len(details) > 600:
            details = details[:600] + " ..."
        raise DescriptionError(
            f"{desc.source}: cannot load its {kind} geometry (a mesh file that is missing, unreadable or not "
            f"a mesh?): {details}"
        ) from None
    return geom


def _package(mesh: str) -> str:
    return mesh[len("package://") :].split("/", 1)[0] if mesh.startswith("package://") else mesh


def _search_dirs(desc: Description) -> list[str]:
    env = [d for var in ("ROS_PACKAGE_PATH",) for d in os.environ.get(var, "").split(os.pathsep) if d]
    return list(dict.fromkeys([*desc.package_dirs, *env]))


def missing_meshes(desc: Description) -> list[tuple[str, str, str]]:
    """The meshes of ``desc`` that are not on disk: ``(link, filename, "visual"|"collision")``.

    ``package://pkg/rest`` is looked for in the package index (:func:`package_index`) and as
    ``dir/pkg/rest`` (and ``dir/rest``) in the description's package dirs and
    ``ROS_PACKAGE_PATH``; a relative path next to the URDF.
    """
    try:
        root = ET.fromstring(desc.urdf)
    except ET.ParseError:
        return []
    base = Path(desc.source).parent
    dirs = [Path(d) for d in _search_dirs(desc)]
    index = package_index(desc)
    out = []
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for mesh in link.findall(f"{tag}/geometry/mesh"):
                name = mesh.get("filename", "")
                if name.startswith("package://"):
                    rest = name[len("package://") :]
                    tail = rest.split("/", 1)[1] if "/" in rest else rest
                    found = index.find(rest.split("/", 1)[0])
                    candidates = [d / rest for d in dirs] + [d / tail for d in dirs]
                    candidates += [found / tail] if found is not None else []
                elif name.startswith("file://"):
                    candidates = [Path(name[len("file://") :])]
                else:
                    candidates = [Path(name)] if os.path.isabs(name) else [base / name, *(d / name for d in dirs)]
                if not any(c.is_file() for c in candidates):
                    out.append((link.get("name", "?"), name, tag))
    return out


_MESH_FILENAME = re.compile(r'(<mesh\b[^>]*?\bfilename\s*=\s*")([^"]*)(")')


def _mesh_candidates(desc: Description, name: str, index: PackageIndex) -> list[Path]:
    """Where ``name`` (a ``<mesh filename>``) may be, in the order :func:`missing_meshes` looks."""
    dirs = [Path(d) for d in _search_dirs(desc)]
    if name.startswith("package://"):
        rest = name[len("package://") :]
        tail = rest.split("/", 1)[1] if "/" in rest else rest
        found = index.find(rest.split("/", 1)[0])
        return ([found / tail] if found is not None else []) + [d / rest for d in dirs] + [d / tail for d in dirs]
    if name.startswith("file://"):
        return [Path(name[len("file://") :])]
    if os.path.isabs(name):
        return [Path(name)]
    return [Path(desc.source).parent / name, *(d / name for d in dirs)]


def checked_geometry(desc: Description, model: pin.Model, kind: str = "visual") -> pin.GeometryModel:
    """:func:`build_geometry` after every mesh of ``kind`` is found and checked against the
    robot's package index (:meth:`.packages.PackageIndex.check`): a mesh that leads outside
    the robot's own package or folder and its packages (an absolute path, ``../``, a link out,
    a dot-file) is a :class:`~.packages.FileOutsideRobotError` before Pinocchio reads any file;
    the URDF Pinocchio reads names each mesh by its checked path."""
    try:
        root = ET.fromstring(desc.urdf)
    except ET.ParseError:
        return build_geometry(desc, model, kind)
    index = package_index(desc)
    checked: dict[str, str] = {}
    for link in root.findall("link"):
        for mesh in link.findall(f"{kind}/geometry/mesh"):
            name = mesh.get("filename", "")
            if name in checked:
                continue
            found = next((c for c in _mesh_candidates(desc, name, index) if c.is_file()), None)
            if found is None:
                continue  # not on disk: build_geometry's MeshNotFoundError names it
            what = f"the {kind} mesh {name!r} of link {link.get('name', '?')!r}"
            checked[name] = str(index.check(found, what))

    def repl(m: re.Match[str]) -> str:
        name = m.group(2).replace("&amp;", "&")
        return m.group(0) if name not in checked else f"{m.group(1)}{checked[name]}{m.group(3)}"

    from dataclasses import replace

    return build_geometry(replace(desc, urdf=_MESH_FILENAME.sub(repl, desc.urdf)), model, kind)


def reattached_geometry(geometry: pin.GeometryModel | None, source: pin.Model, model: pin.Model) -> pin.GeometryModel:
    """Copies of ``geometry``'s objects (built on ``source``) attached to ``model``'s joints and
    frames by their frames' names (a joint of ``source`` locked in ``model`` carries its
    objects on the joint it became fixed to); an empty model for None."""
    out = pin.GeometryModel()
    if geometry is None:
        return out
    for g in geometry.geometryObjects:
        frame = source.frames[g.parentFrame] if 0 <= g.parentFrame < len(source.frames) else None
        if frame is None or frame.parentJoint != g.parentJoint:  # attached to a joint only
            frame_name = source.names[g.parentJoint]
            src_placement = pin.SE3.Identity()
        else:
            frame_name, src_placement = frame.name, frame.placement
        if not model.existFrame(frame_name):
            continue  # a frame the robot does not have (a joint merged away): not shown
        fid = model.getFrameId(frame_name)
        dst = model.frames[fid]
        h = g.copy()
        h.parentJoint = dst.parentJoint
        h.parentFrame = fid
        h.placement = dst.placement * src_placement.inverse() * g.placement
        out.addGeometryObject(h)
    return out
