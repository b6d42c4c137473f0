"""What of a robot's files may reach a viewer or a replay page: checked, rebuilt meshes.

A replay page (``replay.html``) is meant to be shared, and ``mmdyn view`` sends the scene
to a browser, so every byte of a mesh or texture that goes into them comes from a file the
robot's author chose.  Pinocchio's meshcat loader would embed whatever a mesh names —
``DaeMeshGeometry`` base64-encodes every ``<init_from>`` path of a ``.dae``, wherever it
points (``../``, ``/proc/self/environ``), and ``.obj``/``.stl`` files are sent verbatim.
Here every visual mesh is prepared **before meshcat sees it**:

* **Containment** (the guarantee): the mesh file Pinocchio resolved, and every texture it
  names, must lie inside the robot's own package or folder, or one of its packages
  (:class:`mmdyn.description.packages.PackageIndex`), after resolving links, with no
  dot-named part below that root.  Anything else is a :class:`FileOutsideRobotError`
  naming the mesh, the path and the fix — nothing is sent.
* **Rebuilt, never copied**: an ``.stl`` is re-written as a binary STL with a blank header
  and blank attribute bytes; an ``.obj`` keeps only its ``v``/``vn``/``vt``/``f``/``l``
  lines (numbers checked; comments, names, ``mtllib`` dropped); a ``.dae`` is re-serialised
  from its parsed XML (comments dropped), its ``library_images`` entries renamed
  ``texture_<k>.<ext>`` and each texture **decoded as an image and re-encoded** (PNG, or
  JPEG for a JPEG) — a file that is not an image is refused.  Other formats are drawn from
  the vertices Pinocchio parsed.
* Bounded: at most :data:`MAX_MESH_BYTES` per mesh file and :data:`MAX_TEXTURE_PIXELS`
  per texture.

:class:`MeshAssets` does this for one geometry model and keeps the list of what it
embedded (:class:`Asset`: the root's name, the path relative to it, bytes embedded), which
a replay page prints.
"""

from __future__ import annotations

import base64
import io
import re
import struct
import urllib.parse
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..description.packages import PackageIndex
from ..exceptions import DescriptionError

__all__ = [
    "Asset",
    "MeshAssets",
    "MAX_MESH_BYTES",
    "MAX_TEXTURE_PIXELS",
    "clean_stl",
    "clean_obj",
    "clean_dae",
    "clean_image",
]

#: Largest mesh file (bytes) a scene takes.
MAX_MESH_BYTES = 128 * 1024 * 1024
#: Largest texture (pixels) a scene takes.
MAX_TEXTURE_PIXELS = 4096 * 4096
_COLLADA_NAMESPACES = ("http://www.collada.org/2005/11/COLLADASchema", "http://www.collada.org/2008/03/COLLADASchema")


class MeshRefusedError(DescriptionError):
    """A mesh or texture that is inside the robot's folders but cannot be used as one."""


@dataclass(frozen=True)
class Asset:
    """A file whose content (rebuilt) a scene embeds: ``kind`` ``"mesh"`` or ``"texture"``,
    the allowed root's name (a package name or the robot's folder name), the path below it,
    and the number of bytes embedded."""

    kind: str
    root: str
    path: str
    size: int

    def line(self) -> str:
        """``root/path (kind, N bytes)``."""
        return f"{self.root}/{self.path} ({self.kind}, {self.size} bytes)"


def _read(path: Path, what: str) -> bytes:
    try:
        size = path.stat().st_size
        if size > MAX_MESH_BYTES:
            raise MeshRefusedError(f"{what}: {path} has {size} bytes, more than the {MAX_MESH_BYTES} a scene takes")
        with open(path, "rb") as fh:
            return fh.read(MAX_MESH_BYTES + 1)
    except OSError as exc:
        raise MeshRefusedError(f"{what}: cannot read {path} ({exc.strerror or exc})") from None


# --------------------------------------------------------------------------- STL
_ASCII_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_ASCII_VERTEX = re.compile(rf"^\s*vertex\s+({_ASCII_NUMBER})\s+({_ASCII_NUMBER})\s+({_ASCII_NUMBER})\s*$", re.M)


def clean_stl(data: bytes, what: str) -> bytes:
    """A binary STL of the triangles in ``data`` (binary or ASCII STL) with a blank 80-byte
    header and blank attribute bytes; :class:`MeshRefusedError` if it is not an STL."""
    if len(data) >= 84:
        (n,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * n:
            tri = np.frombuffer(data, dtype=np.uint8, count=50 * n, offset=84).reshape(n, 50).copy()
            tri[:, 48:] = 0
            return bytes(80) + struct.pack("<I", n) + tri.tobytes()
    head = data[:512].lstrip().lower()
    if head.startswith(b"solid"):
        text = data.decode("ascii", errors="replace")
        verts = np.array(_ASCII_VERTEX.findall(text), dtype=np.float32)
        if len(verts) and len(verts) % 3 == 0:
            v = verts.reshape(-1, 3, 3)
            normals = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
            norm = np.linalg.norm(normals, axis=1, keepdims=True)
            normals = np.divide(normals, norm, out=np.zeros_like(normals), where=norm > 0)
            rec = np.zeros(len(v), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
            rec["n"], rec["v"] = normals, v
            return bytes(80) + struct.pack("<I", len(v)) + rec.tobytes()
    raise MeshRefusedError(f"{what}: the file is not an STL mesh (neither binary nor ASCII STL)")


# --------------------------------------------------------------------------- OBJ
_OBJ_NUMBERS = {"v": (3, 4), "vn": (3, 3), "vt": (1, 3)}
_OBJ_INDEX = re.compile(r"^-?\d+(?:/-?\d*){0,2}$")


def clean_obj(data: bytes, what: str) -> bytes:
    """The ``v``/``vn``/``vt``/``f``/``l`` lines of an OBJ mesh, numbers checked and
    re-printed; everything else (comments, object and group names, ``mtllib``,
    ``usemtl``) dropped.  :class:`MeshRefusedError` if there is no vertex."""
    out: list[str] = []
    vertices = 0
    for raw in data.decode("utf-8", errors="replace").splitlines():
        tokens = raw.split()
        if not tokens:
            continue
        key, rest = tokens[0], tokens[1:]
        if key in _OBJ_NUMBERS:
            lo, hi = _OBJ_NUMBERS[key]
            try:
                values = [float(t) for t in rest]
            except ValueError:
                continue
            if not lo <= len(values) <= hi or not all(np.isfinite(values)):
                continue
            out.append(key + " " + " ".join(repr(x) for x in values))
            vertices += key == "v"
        elif key in ("f", "l") and rest and all(_OBJ_INDEX.match(t) for t in rest):
            out.append(key + " " + " ".join(rest))
    if vertices == 0:
        raise MeshRefusedError(f"{what}: the file is not an OBJ mesh (no vertex line)")
    return ("\n".join(out) + "\n").encode("ascii")


# --------------------------------------------------------------------------- images
def clean_image(path: Path, what: str) -> tuple[bytes, str]:
    """The image at ``path`` decoded and re-encoded: ``(bytes, mime type)`` (PNG, or JPEG
    for a JPEG); :class:`MeshRefusedError` if it is not an image Pillow decodes or has more
    than :data:`MAX_TEXTURE_PIXELS` pixels."""
    from PIL import Image  # meshcat's dependency

    data = _read(path, what)
    try:
        with Image.open(io.BytesIO(data)) as img:
            if img.width * img.height > MAX_TEXTURE_PIXELS:
                raise MeshRefusedError(
                    f"{what}: texture {path} is {img.width}×{img.height} pixels, more than the "
                    f"{MAX_TEXTURE_PIXELS} a scene takes; scale it down"
                )
            fmt = img.format
            img.load()
            mode = "RGBA" if img.mode in ("RGBA", "LA", "P", "PA") else "RGB"
            clean = img.convert(mode)
    except MeshRefusedError:
        raise
    except Exception as exc:  # PIL raises UnidentifiedImageError, OSError, DecompressionBombError ...
        raise MeshRefusedError(
            f"{what}: texture {path} is not an image mmdyn can decode ({type(exc).__name__}); "
            f"give the mesh PNG or JPEG textures"
        ) from None
    buf = io.BytesIO()
    if fmt == "JPEG" and mode == "RGB":
        clean.save(buf, format="JPEG", quality=95)
        return buf.getvalue(), "image/jpeg"
    clean.save(buf, format="PNG")
    return buf.getvalue(), "image/png"


# --------------------------------------------------------------------------- COLLADA
def _texture_path(text: str, dae: Path) -> Path:
    ref = text.strip()
    if ref.startswith("file://"):
        ref = ref[len("file://") :]
    ref = urllib.parse.unquote(ref)
    p = Path(ref)
    return p if p.is_absolute() else dae.parent / p


def clean_dae(
    data: bytes, dae: Path, index: PackageIndex, what: str
) -> tuple[str, dict[str, str], list[tuple[Path, int]]]:
    """A COLLADA mesh re-serialised from its parsed XML, with its ``library_images``
    renamed ``texture_<k>.<ext>``: ``(text, {name: data URI}, [(texture path, bytes)])``.
    Every texture is checked by ``index`` and re-encoded by :func:`clean_image`."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise MeshRefusedError(f"{what}: the file is not a COLLADA mesh (not well-formed XML: {exc})") from None
    ns = root.tag[1:].split("}", 1)[0] if root.tag.startswith("{") else ""
    if ns not in _COLLADA_NAMESPACES or root.tag != f"{{{ns}}}COLLADA":
        raise MeshRefusedError(f"{what}: the file is not a COLLADA mesh (root element {root.tag!r})")
    resources: dict[str, str] = {}
    textures: list[tuple[Path, int]] = []
    for lib in root.iter(f"{{{ns}}}library_images"):
        for image in list(lib.iter(f"{{{ns}}}init_from")):
            holder = image.find(f"{{{ns}}}ref")
            if holder is None:
                holder = image
            text = holder.text or ""
            if not text.strip():
                continue
            tex_what = f"{what}, texture {text.strip()!r}"
            path = index.check(_texture_path(text, dae), tex_what)
            content, mime = clean_image(path, tex_what)
            name = f"texture_{len(resources)}.{'jpg' if mime == 'image/jpeg' else 'png'}"
            holder.text = name
            resources[name] = f"data:{mime};base64,{base64.b64encode(content).decode('ascii')}"
            textures.append((path, len(content)))
    ET.register_namespace("", ns)
    text = ET.tostring(root, encoding="unicode")
    return text, resources, textures


# --------------------------------------------------------------------------- scene
def _mesh_file(geometry_object: Any) -> str:
    """The file a geometry object was read from ("" for a primitive: a box's meshPath is
    "BOX").  A convex hull counts as a file: its vertices come from one."""
    path = str(getattr(geometry_object, "meshPath", "") or "")
    try:
        import coal
    except ImportError:  # Pinocchio without coal: every non-empty path is a file
        return path
    geom = geometry_object.geometry
    if isinstance(geom, coal.ShapeBase) and not isinstance(geom, coal.ConvexBase):
        return ""
    return path


class MeshAssets:
    """The checked, rebuilt meshes of one visual geometry model (see the module docstring).

    ``MeshAssets(description, geometry)`` checks every mesh file at once (raising before
    anything is sent); :meth:`meshcat_object` then gives the meshcat object of a geometry
    object; :attr:`assets` lists what is embedded.
    """

    def __init__(self, description: Any, geometry: Any) -> None:
        from ..description.model import package_index

        self.index = package_index(description)
        self.assets: list[Asset] = []
        self._objects: dict[str, Any] = {}
        for g in geometry.geometryObjects:
            path = _mesh_file(g)
            if path:
                self._prepare(g, path)

    def _asset(self, kind: str, path: Path, size: int) -> None:
        found = self.index.root_of(path)
        root, rel = found if found is not None else (path.parent, Path(path.name))
        self.assets.append(Asset(kind, root.name, rel.as_posix(), size))

    def _prepare(self, g: Any, mesh_path: str) -> None:
        what = f"the visual mesh {Path(mesh_path).name!r} of {g.name!r}"
        real = self.index.check(mesh_path, what)
        ext = real.suffix.lower()
        if ext not in (".dae", ".stl", ".obj"):
            return  # drawn from the vertices Pinocchio parsed; no byte of the file is sent
        data = _read(real, what)
        if ext == ".stl":
            clean = clean_stl(data, what)
            self._objects[g.name] = ("stl", clean)
            self._asset("mesh", real, len(clean))
        elif ext == ".obj":
            clean = clean_obj(data, what)
            self._objects[g.name] = ("obj", clean)
            self._asset("mesh", real, len(clean))
        else:
            text, resources, textures = clean_dae(data, real, self.index, what)
            self._objects[g.name] = ("dae", (text, resources))
            self._asset("mesh", real, len(text.encode("utf-8")))
            for tex, size in textures:
                self._asset("texture", tex, size)

    def meshcat_object(self, geometry_object: Any) -> Any:
        """The meshcat object of ``geometry_object``'s mesh file (None: not a mesh file)."""
        entry = self._objects.get(geometry_object.name)
        if entry is None:
            return None
        from .deps import require_meshcat

        mc = require_meshcat()
        kind, payload = entry
        if kind == "stl":
            return mc.geometry.StlMeshGeometry.from_stream(io.BytesIO(payload))
        if kind == "obj":
            return mc.geometry.MeshGeometry(payload.decode("ascii"), "obj")
        from pinocchio.visualize.meshcat_visualizer import DaeMeshGeometry

        text, resources = payload
        obj = DaeMeshGeometry.__new__(DaeMeshGeometry)
        mc.geometry.ReferenceSceneElement.__init__(obj)
        obj.path = None
        obj.material = None
        obj.intrinsic_transform = mc.meshcat.transformations.identity_matrix()
        obj.dae_raw = text
        obj.img_resources = dict(resources)
        return obj
