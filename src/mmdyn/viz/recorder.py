"""An in-process stand-in for the meshcat server that records a scene for a static page.

:class:`RecordingWindow` takes the place of ``meshcat.visualizer.ViewerWindow``: a
``meshcat.Visualizer(window=RecordingWindow())`` (and Pinocchio's ``MeshcatVisualizer`` on
top of it) sends its commands here instead of over ZeroMQ.  The window keeps the scene
tree exactly as the meshcat server does (last object, properties, transform and
animation of every path), and :meth:`RecordingWindow.static_html` writes the page that
``meshcat.Visualizer.static_html()`` would ask the server for: meshcat's viewer script
inlined and the scene as embedded binary commands.  The page needs no server and no
network (no external scripts, fonts or images), so it plays offline from a file.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..exceptions import UnsupportedOperationError
from .deps import require_meshcat

__all__ = ["RecordingWindow", "viewer_script"]


def viewer_script() -> str:
    """meshcat's bundled viewer (three.js + msgpack + GUI), as shipped with meshcat."""
    mc = require_meshcat()
    path = Path(mc.meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    return path.read_text(encoding="utf-8")


class RecordingWindow:
    """Collects meshcat commands into a scene tree (no server, no sockets)."""

    web_url = None  # a recording has no URL; see static_html()

    def __init__(self) -> None:
        self._mc = require_meshcat()
        self.tree = self._mc.tree.SceneTree()
        self.n_commands = 0

    # -- the ViewerWindow interface used by meshcat.Visualizer ---------------------
    def send(self, command: Any) -> None:
        """Apply one meshcat command (set_object, set_transform, ...) to the recorded scene tree."""
        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = self._mc.umsgpack.packb(data)
        find = self._mc.tree.find_node
        self.n_commands += 1
        if kind == "delete":
            if path:
                parent = find(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = self._mc.tree.SceneTree()
            return
        node = find(self.tree, path)
        if kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        else:  # capture_image and the like need a browser
            raise UnsupportedOperationError(
                f"a recorded scene cannot do {kind!r} (that needs a browser); use a live viewer (mmdyn.viz.view)"
            )

    def close(self) -> None:
        """Nothing to close (meshcat's window interface)."""

    # -- output ---------------------------------------------------------------------
    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene: objects, then properties and
        transforms, path by path (parents first), animations last."""
        out, animations = [], []
        for node in self._mc.tree.walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        return out + animations

    def static_html(
        self,
        title: str = "mmdyn",
        caption: str | None = None,
        legend: Sequence[tuple[str, str]] = (),
        embedded: Sequence[str] = (),
    ) -> str:
        """A self-contained HTML page showing the recorded scene (and playing its animation),
        with ``caption`` at the bottom, a ``legend`` of (label, CSS colour) at the top left and
        the list of the robot's files whose (rebuilt) content the page carries, ``embedded``
        (one line each), at the bottom right."""
        script = viewer_script().replace("</script", "<\\/script")
        cmds = json.dumps([base64.b64encode(c).decode("ascii") for c in self.commands()])
        caption_html = f'<div id="mmdyn-caption">{html.escape(caption)}</div>' if caption else ""
        if legend:
            items = "".join(
                f'<li><span class="swatch" style="background:{html.escape(color)}"></span>{html.escape(label)}</li>'
                for label, color in legend
            )
            caption_html += f'\n<ul id="mmdyn-legend">{items}</ul>'
        files = "".join(f"<li>{html.escape(line)}</li>" for line in embedded)
        caption_html += (
            f'\n<details id="mmdyn-embedded"><summary>Files of the robot in this page: {len(embedded)}</summary>'
            f"<ul>{files}</ul></details>"
        )
        return _PAGE.format(title=html.escape(title), script=script, commands=cmds, caption=caption_html)


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#mmdyn-caption {{ position: absolute; left: 8px; bottom: 6px; font: 12px sans-serif; color: #fff;
  background: rgba(0, 0, 0, 0.55); padding: 2px 6px; border-radius: 3px; pointer-events: none; }}
#mmdyn-legend {{ position: absolute; left: 8px; top: 6px; margin: 0; padding: 4px 8px; list-style: none;
  font: 12px sans-serif; color: #fff; background: rgba(0, 0, 0, 0.55); border-radius: 3px; pointer-events: none; }}
#mmdyn-embedded {{ position: absolute; right: 8px; top: 28px; max-height: 40vh; overflow: auto;
  font: 11px sans-serif; color: #fff; background: rgba(0, 0, 0, 0.55); padding: 2px 6px; border-radius: 3px; }}
#mmdyn-legend .swatch {{ display: inline-block; width: 18px; height: 3px; margin: 0 6px 3px 0;
  vertical-align: middle; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{caption}
<script>
{script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var s = atob(commands[i]);
    var bytes = new Uint8Array(s.length);
    for (var k = 0; k < s.length; k++) bytes[k] = s.charCodeAt(k);
    viewer.handle_command_bytearray(bytes);
  }}
  document.body.setAttribute("data-mmdyn-commands", String(commands.length));
}})();
</script>
</body>
</html>
"""
