"""A live meshcat viewer: a server (started here, or an existing one) and a client.

:class:`LiveViewer` starts a :class:`~mmdyn.viz.server.MeshcatServer` (web server on
127.0.0.1 unless ``host`` says otherwise) or connects to a running ``meshcat-server`` at
``zmq_url``, and gives a ``meshcat.Visualizer`` (``.visualizer``) talking to it through a
:class:`~mmdyn.viz.server.ServerWindow` (timeouts instead of endless waits).
"""

from __future__ import annotations

from .deps import require_meshcat
from .server import MeshcatServer, ServerWindow, open_browser

__all__ = ["LiveViewer"]


class LiveViewer:
    """A meshcat server and a connected ``meshcat.Visualizer``; ``url`` is the page to open."""

    def __init__(
        self,
        *,
        host: str | None = None,
        zmq_url: str | None = None,
        open: bool = False,
        timeout: float = 15.0,
    ) -> None:
        mc = require_meshcat()
        self.server = None
        web_url = None
        if zmq_url is None:
            self.server = MeshcatServer(host)
            zmq_url, web_url = self.server.zmq_url, self.server.web_url
        try:
            self.window = ServerWindow(zmq_url, web_url=web_url, timeout=timeout)
        except BaseException:
            if self.server is not None:
                self.server.shutdown()
            raise
        self.visualizer = mc.meshcat.Visualizer(window=self.window)
        self.url: str = self.window.web_url
        if open:
            self.open()

    def open(self) -> bool:
        """Open the page in a browser (if this machine has a display)."""
        return open_browser(self.url)

    def alive(self) -> bool:
        """False once a server started here has exited."""
        return self.server is None or self.server.alive()

    def close(self) -> None:
        """Disconnect, and stop the server if it was started here (idempotent)."""
        self.window.close()
        if self.server is not None:
            self.server.shutdown()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"LiveViewer({self.url!r}, {'own server' if self.server else 'external server'})"
