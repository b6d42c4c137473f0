"""What of a user's files may reach a replay page or a viewer (issue 22, item 1).

A robot package from someone else names meshes and textures; the replay page is shared.
Every case builds a small ROS package in ``tmp_path`` (``ws/src/leaky_robot``: diff's URDF
plus a decoration link whose visual mesh is the hostile part) beside a secret outside it,
and checks that the secret never reaches the page: either the scene is refused with an
error naming the mesh and the path, or the page is written and no byte of the secret is in
it (raw, or inside any base64 payload the page embeds).
"""

from __future__ import annotations

import base64
import io
import os
import re
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.description.packages import FileOutsideRobotError, PackageIndex, forbidden_root, own_root

meshcat = pytest.importorskip("meshcat", reason="meshcat is not installed")
PIL = pytest.importorskip("PIL.Image")

from mmdyn.viz.assets import MeshRefusedError, clean_obj, clean_stl  # noqa: E402
from mmdyn.viz.replay import replay_html  # noqa: E402

SECRET = "TOKEN-9f3c2a71-do-not-share"
COLLADA = "http://www.collada.org/2005/11/COLLADASchema"


# ---------------------------------------------------------------------------- a hostile package
def _stl(header: bytes = b"") -> bytes:
    tri = np.array([[0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0]], dtype="<f4").tobytes() + b"ZZ"
    return header.ljust(80, b" ")[:80] + struct.pack("<I", 1) + tri


def _png(color=(200, 30, 40)) -> bytes:
    """A 4×4 PNG that carries the secret in a text chunk (an image is more than its pixels)."""
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    info.add_text("Comment", SECRET)
    buf = io.BytesIO()
    PIL.new("RGB", (4, 4), color).save(buf, format="PNG", pnginfo=info)
    return buf.getvalue()


def _dae(texture: str) -> str:
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{COLLADA}" version="1.4.1">
  <!-- {SECRET} in a comment -->
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_images><image id="tex" name="tex"><init_from>{texture}</init_from></image></library_images>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


@pytest.fixture
def workspace(tmp_path):
    """``(package folder, outside folder)``: a ROS package with good meshes, and a folder
    beside it holding the secret in every form a mesh could name."""
    pkg = tmp_path / "ws" / "src" / "leaky_robot"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "package.xml").write_text("<package><name>leaky_robot</name></package>")
    (pkg / "meshes" / "ok.stl").write_bytes(_stl())
    (pkg / "meshes" / "tex.png").write_bytes(_png())
    (pkg / "meshes" / "notes.txt").write_text(SECRET)
    (pkg / "meshes" / ".env.png").write_bytes(_png())
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.png").write_text(SECRET)
    (outside / "image.png").write_bytes(_png((1, 2, 3)))
    (outside / "x.stl").write_bytes(_stl(SECRET.encode()))
    return pkg, outside


def _robot_file(pkg: Path, mesh: str) -> Path:
    urdf = mmdyn.load("diff").description.urdf
    root = re.search(r'<link name="([^"]+)"', urdf).group(1)
    decor = (
        f'<link name="decor"><visual><geometry><mesh filename="{mesh}"/></geometry></visual></link>'
        f'<joint name="decor_joint" type="fixed"><parent link="{root}"/><child link="decor"/></joint></robot>'
    )
    path = pkg / "urdf" / "robot.urdf"
    path.write_text(urdf.replace("</robot>", decor))
    return path


def _page(path: Path, **kw) -> str:
    robot = mmdyn.load(path, allow_nonphysical={"link1": "diff's Table 1", "link2": "diff's Table 1"}, **kw)
    q = robot.neutral()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return replay_html(robot, [0.0, 0.1], [q, q], fps=10)


def _commands(html: str) -> list[dict]:
    import json

    import umsgpack

    m = re.search(r"var commands = (\[.*?\]);", html, re.S)
    return [c for c in (umsgpack.unpackb(base64.b64decode(b)) for b in json.loads(m.group(1))) if "object" in c]


def _payloads(html: str) -> list[bytes]:
    """Every byte string the page carries: its text, its commands unpacked, every base64
    payload in them decoded."""
    import umsgpack

    out = [html.encode()]
    m = re.search(r"var commands = (\[.*?\]);", html, re.S)
    cmds = [umsgpack.unpackb(base64.b64decode(c)) for c in __import__("json").loads(m.group(1))]

    def walk(x):
        if isinstance(x, dict):
            for v in x.values():
                walk(v)
        elif isinstance(x, list | tuple):
            for v in x:
                walk(v)
        elif isinstance(x, str):
            out.append(x.encode())
            for b64 in re.findall(r"base64,([A-Za-z0-9+/=]+)", x):
                out.append(base64.b64decode(b64))
        elif isinstance(x, bytes | bytearray):
            out.append(bytes(x))
        elif isinstance(x, umsgpack.Ext):
            out.append(bytes(x.data))

    walk(cmds)
    return out


def _carries_secret(html: str) -> bool:
    return any(SECRET.encode() in p for p in _payloads(html))


# ---------------------------------------------------------------------------- textures of a .dae
@pytest.mark.parametrize(
    "texture",
    [
        "../../../outside/secret.png",  # relative, out of the package
        "{outside}/secret.png",  # absolute
        "file://{outside}/secret.png",  # a file URL
        "/proc/self/environ",  # every token of the user's shell
        "{outside}/image.png",  # a real image, but outside
        "link.png",  # a link inside the package to a file outside
        ".env.png",  # a dot-file inside the package
    ],
)
def test_dae_texture_outside_the_package_is_refused(workspace, texture):
    pkg, outside = workspace
    os.symlink(outside / "secret.png", pkg / "meshes" / "link.png")
    (pkg / "meshes" / "bad.dae").write_text(_dae(texture.format(outside=outside)))
    with pytest.raises(FileOutsideRobotError, match=r"bad\.dae.*texture") as err:
        _page(_robot_file(pkg, "../meshes/bad.dae"))
    assert "package_dirs" in str(err.value) and SECRET not in str(err.value)


def test_dae_texture_that_is_not_an_image_is_refused(workspace):
    pkg, _ = workspace
    (pkg / "meshes" / "bad.dae").write_text(_dae("notes.txt"))  # inside, but not an image
    with pytest.raises(MeshRefusedError, match=r"notes\.txt is not an image"):
        _page(_robot_file(pkg, "../meshes/bad.dae"))


def test_dae_texture_inside_is_reencoded_and_listed(workspace):
    pkg, _ = workspace
    (pkg / "meshes" / "good.dae").write_text(_dae("tex.png"))
    html = _page(_robot_file(pkg, "../meshes/good.dae"))
    assert not _carries_secret(html)  # not even the comment of the .dae
    (dae,) = [c["object"]["object"] for c in _commands(html) if c["object"]["object"].get("format") == "dae"]
    assert list(dae["resources"]) == ["texture_0.png"]  # the path renamed
    assert "<init_from>texture_0.png</init_from>" in dae["data"]
    assert dae["data"].startswith(f'<COLLADA xmlns="{COLLADA}"') and "ns0:" not in dae["data"]  # as three.js reads it
    head, b64 = dae["resources"]["texture_0.png"].split(",", 1)
    assert head == "data:image/png;base64"
    img = PIL.open(io.BytesIO(base64.b64decode(b64)))
    assert img.size == (4, 4) and img.convert("RGB").getpixel((0, 0)) == (200, 30, 40)
    assert SECRET.encode() in _png() and SECRET.encode() not in base64.b64decode(b64)  # re-encoded, not copied
    assert "leaky_robot/meshes/good.dae (mesh" in html and "leaky_robot/meshes/tex.png (texture" in html


# ---------------------------------------------------------------------------- mesh files
@pytest.mark.parametrize(
    "mesh",
    [
        "{outside}/x.stl",  # absolute
        "file://{outside}/x.stl",  # a file URL
        "../../../../outside/x.stl",  # relative, out of the package
        "../meshes/link.stl",  # a link inside pointing out
        "package://leaky_robot/../../../outside/x.stl",  # a package path climbing out
    ],
)
def test_mesh_outside_the_package_is_refused(workspace, mesh):
    pkg, outside = workspace
    os.symlink(outside / "x.stl", pkg / "meshes" / "link.stl")
    path = _robot_file(pkg, mesh.format(outside=outside))
    with pytest.raises(mmdyn.DescriptionError) as err:  # refused, or not found at all
        _page(path, package_dirs=[pkg.parent])
    assert isinstance(err.value, FileOutsideRobotError | mmdyn.MeshNotFoundError), err.value
    assert SECRET not in str(err.value)


def test_stl_header_and_obj_comments_do_not_reach_the_page(workspace):
    pkg, _ = workspace
    (pkg / "meshes" / "h.stl").write_bytes(_stl(SECRET.encode()))
    html = _page(_robot_file(pkg, "../meshes/h.stl"))
    assert not _carries_secret(html)
    obj = "\n".join([f"# {SECRET}", "mtllib secret.mtl", "o " + SECRET, "v 0 0 0", "v 0.1 0 0", "v 0 0.1 0", "f 1 2 3"])
    (pkg / "meshes" / "c.obj").write_text(obj)
    html = _page(_robot_file(pkg, "../meshes/c.obj"))
    assert not _carries_secret(html)
    assert "leaky_robot/meshes/c.obj (mesh" in html


def test_a_file_that_is_no_mesh_is_refused(workspace):
    """A text file inside the package given a mesh's name: not copied as one."""
    pkg, _ = workspace
    (pkg / "meshes" / "fake.obj").write_text(f"# {SECRET}\n# only comments\n")
    with pytest.raises(mmdyn.DescriptionError) as err:  # Pinocchio cannot parse it, or mmdyn refuses it
        _page(_robot_file(pkg, "../meshes/fake.obj"))
    assert "\n" not in str(err.value) and SECRET not in str(err.value)  # one line, no content


def test_clean_stl_and_obj_keep_the_geometry():
    data = _stl(SECRET.encode())
    clean = clean_stl(data, "m")
    assert clean[:80] == bytes(80) and clean[84:132] == data[84:132] and clean[132:134] == b"\0\0"
    ascii_stl = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
    tri = np.frombuffer(clean_stl(ascii_stl, "m")[84:], dtype="<f4", count=12)
    np.testing.assert_array_equal(tri, [0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0])
    with pytest.raises(MeshRefusedError, match="not an STL"):
        clean_stl(SECRET.encode(), "m")
    got = clean_obj(b"v 1 2 3\nvn 0 0 1\nf 1//1 1//1 1//1\n# x\n", "m")
    assert got == b"v 1.0 2.0 3.0\nvn 0.0 0.0 1.0\nf 1//1 1//1 1//1\n"
    with pytest.raises(MeshRefusedError, match="no vertex"):
        clean_obj(b"# nothing\n", "m")


def test_tiago_replay_lists_its_meshes(tiago):
    q = tiago.neutral()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        html = replay_html(tiago, [0.0, 0.1], [q, q], fps=10)
    meshes = r"example-robot-data/robots/tiago_description/meshes/[^<]+\.stl"
    listed = re.findall(rf"<li>({meshes}) \(mesh, (\d+) bytes\)", html)
    assert len(listed) >= 40


# ---------------------------------------------------------------------------- roots
def test_a_home_folder_or_the_temp_folder_is_never_a_root(tmp_path, monkeypatch):
    home = tmp_path / "home" / "alice"
    (home / ".ssh").mkdir(parents=True)
    (home / "Downloads").mkdir()
    monkeypatch.setenv("HOME", str(home))
    assert forbidden_root(home) and forbidden_root(home.parent) and forbidden_root("/")
    assert own_root(home / "robot.urdf") is None  # saved straight into ~
    assert own_root(home / "Downloads" / "robot.urdf") == home / "Downloads"
    index = PackageIndex.build(home / "Downloads" / "robot.urdf", [home])
    assert index.skipped and index.skipped[0][0] == home  # --package-dir ~ gives no root
    with pytest.raises(FileOutsideRobotError, match="outside the robot's folders"):
        index.check(home / ".ssh" / "id_ed25519", "a texture")
    (home / "Downloads" / ".hidden").mkdir()
    with pytest.raises(FileOutsideRobotError, match="dot-file"):
        index.check(home / "Downloads" / ".hidden" / "x.png", "a texture")
    sibling = tmp_path / "home" / "alice-other"  # shares the prefix, not the folder
    sibling.mkdir()
    with pytest.raises(FileOutsideRobotError):
        PackageIndex.build(home / "Downloads" / "robot.urdf").check(sibling / "x.png", "a texture")


def test_packages_found_by_their_manifest_name(tmp_path):
    ws = tmp_path / "ws"
    (ws / "src" / "folder_a").mkdir(parents=True)
    (ws / "src" / "folder_a" / "package.xml").write_text("<package><name>real_name</name></package>")
    (ws / "src" / "folder_a" / "inner").mkdir()
    (ws / "src" / "folder_a" / "inner" / "package.xml").write_text("<package><name>hidden</name></package>")
    (ws / "src" / "skipped").mkdir()
    (ws / "src" / "skipped" / "COLCON_IGNORE").write_text("")
    (ws / "src" / "skipped" / "p").mkdir()
    (ws / "src" / "skipped" / "p" / "package.xml").write_text("<package><name>ignored</name></package>")
    index = PackageIndex.build(None, [ws])
    assert index.find("real_name") == ws / "src" / "folder_a"
    assert index.find("hidden") is None  # scanning stops at a package
    assert index.find("ignored") is None
    assert index.find("src") == ws / "src"  # Pinocchio's meaning: sub-folders are packages
