"""A Meshcat server that listens on 127.0.0.1 only (run as ``python -m biped_hill.meshcat_server``).

Meshcat's own server binds its ZeroMQ socket to 127.0.0.1 but its web server to every
interface; this one binds both to the loopback address. Ports are the first free ones from
6000 (ZeroMQ) and 7000 (web), as in Meshcat. It prints ``zmq_url=...`` and ``web_url=...``
and serves until it is terminated.

Besides Meshcat's commands it answers ``viewers`` at once with the number of connected
browsers. (Meshcat's own ``wait`` answers only when a browser connects: a client that gives
up waiting leaves the request-reply pair stuck, and its next command fails.)
"""

from __future__ import annotations

import sys

HOST = "127.0.0.1"


def main() -> int:
    import tornado.web
    from meshcat.servers import zmqserver

    class LoopbackApplication(tornado.web.Application):
        def listen(self, port, address=HOST, **kwargs):
            return super().listen(port, address=HOST, **kwargs)

    class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self):
            return LoopbackApplication(
                [
                    (
                        r"/static/(.*)",
                        zmqserver.StaticFileHandlerNoCache,
                        {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                    ),
                    (r"/", zmqserver.WebSocketHandler, {"bridge": self}),
                ]
            )

        def handle_zmq(self, frames):
            if frames[0] == b"viewers":
                self.zmq_socket.send(str(len(self.websocket_pool)).encode())
            else:
                super().handle_zmq(frames)

    bridge = LoopbackBridge(host=HOST)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
