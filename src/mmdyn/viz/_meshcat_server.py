"""Run meshcat's server with its web port bound to one address (run as a script).

meshcat 0.3.2's ``meshcat-server`` listens for browsers on **all** interfaces (tornado's
``listen(port)`` with no address) although it prints a 127.0.0.1 URL.  This script starts
the same ``ZMQWebSocketBridge`` with the web server bound to ``--host`` (default
127.0.0.1); its ZeroMQ command socket is always on 127.0.0.1.  It prints ``zmq_url=...``
and ``web_url=...`` on two lines, then serves until it is terminated or until the process
``--parent-pid`` is gone (so a server never outlives the program that started it).

It is run by path (not ``-m``) so that it does not import mmdyn (and Pinocchio).
"""

import argparse
import os
import socket
import sys
from typing import Any

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]


def _url_host(host: str) -> str:
    if host in ("", "0.0.0.0", "::"):
        host = socket.gethostname()
    return f"[{host}]" if ":" in host else host


def main(argv: list[str] | None = None) -> None:
    """Run the meshcat server until the parent process (``--parent-pid``) is gone."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1", help="address the web server binds")
    parser.add_argument("--parent-pid", type=int, default=None, help="exit when this process is gone")
    args = parser.parse_args(argv)

    import tornado.ioloop
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    web_host = args.host

    class Bridge(ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def bound_listen(port: int, address: str | None = None, **kwargs: Any) -> Any:
                return listen(port, address=web_host, **kwargs)

            app.listen = bound_listen
            return app

    bridge = Bridge(host="127.0.0.1")
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url=http://{_url_host(web_host)}:{bridge.fileserver_port}/static/", flush=True)
    sys.stdout = sys.stderr  # nobody reads stdout from here on

    if args.parent_pid:
        parent = args.parent_pid

        def check_parent() -> None:
            if os.getppid() != parent:
                tornado.ioloop.IOLoop.current().stop()

        tornado.ioloop.PeriodicCallback(check_parent, 500).start()
    bridge.run()


if __name__ == "__main__":
    main()
