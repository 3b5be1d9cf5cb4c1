"""Simulated cameras served over HTTP as MJPEG streams, readable by cv2.VideoCapture.

``GET /<camera>.mjpg`` answers ``multipart/x-mixed-replace`` with one JPEG part per new frame;
``GET /<camera>.jpg`` answers the latest frame once. Frames come from a ``grab`` callable
(camera name -> image) run by one render thread at ``fps`` frames per second, and only while
some client is streaming, so an idle server costs nothing.

Abusive clients cost little too: a request must arrive within ``REQUEST_TIMEOUT`` seconds and a
stream that stops reading for as long is dropped; at most ``MAX_CLIENTS`` connections are served
at once (one thread each), and further ones are answered 503 and closed at once.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Sequence
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import cv2
import numpy as np

BOUNDARY = "vtmbtframe"
REQUEST_TIMEOUT = 5.0  # wall seconds for a request to arrive, or a frame to be taken
MAX_CLIENTS = 16  # connections served at once
_BUSY = (b"HTTP/1.0 503 Service Unavailable\r\nContent-Length: 0\r\nConnection: close\r\n"
         b"\r\n")


class _BoundedServer(ThreadingHTTPServer):
    """ThreadingHTTPServer with at most ``max_clients`` connections (threads) at a time."""

    daemon_threads = True
    request_queue_size = 64  # the listen backlog: refusals are quick, let them queue

    def __init__(self, address: tuple[str, int], handler: type[BaseHTTPRequestHandler],
                 max_clients: int) -> None:
        super().__init__(address, handler)
        self._slots = threading.BoundedSemaphore(max_clients)

    def process_request(self, request: Any, client_address: Any) -> None:
        if not self._slots.acquire(blocking=False):
            with contextlib.suppress(OSError):
                request.sendall(_BUSY)
            self.shutdown_request(request)
            return
        try:
            super().process_request(request, client_address)
        except BaseException:
            self._slots.release()
            raise

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()


class MjpegServer:
    """An HTTP server streaming every camera ``grab()`` renders.

    Args:
        names: the camera names (the URL paths).
        grab: returns {camera name: (H, W) or (H, W, 3) uint8 image}; called from the render
            thread, so it must do its own locking.
        host, port: where to listen (port 0: any free port).
        fps: render rate while a client streams, frames per second.
        quality: JPEG quality, 0-100.
        max_clients: connections served at once.
        request_timeout: wall seconds for a request to arrive or a streamed frame to be taken.
    """

    def __init__(self, names: Sequence[str], grab: Callable[[], dict[str, np.ndarray]],
                 host: str = "127.0.0.1", port: int = 0, fps: float = 10.0,
                 quality: int = 90, max_clients: int = MAX_CLIENTS,
                 request_timeout: float = REQUEST_TIMEOUT) -> None:
        self.names = list(names)
        self._grab = grab
        self._period = 1.0 / fps
        self._quality = quality
        self._frames: dict[str, bytes] = {}
        self._seq = 0
        self._cond = threading.Condition()
        self._viewers = 0
        self._closed = threading.Event()
        self.request_timeout = request_timeout
        self._httpd = _BoundedServer((host, port), _handler(self), max_clients)
        self.frames_rendered = 0
        self._threads: list[threading.Thread] = []

    @property
    def urls(self) -> list[str]:
        """One ``http://HOST:PORT/<camera>.mjpg`` per camera, in ``names`` order."""
        host, port = self._httpd.server_address[:2]
        return [f"http://{host}:{port}/{name}.mjpg" for name in self.names]

    def start(self) -> None:
        """Start serving and rendering in background threads."""
        self._threads = [threading.Thread(target=self._httpd.serve_forever, name="mjpeg-http",
                                          kwargs={"poll_interval": 0.05}, daemon=True),
                         threading.Thread(target=self._render_loop, name="mjpeg-render",
                                          daemon=True)]
        for thread in self._threads:
            thread.start()

    def close(self) -> None:
        """Stop rendering and serving; open streams end."""
        self._closed.set()
        with self._cond:
            self._cond.notify_all()
        self._httpd.shutdown()
        self._httpd.server_close()
        for thread in self._threads:
            thread.join(timeout=2.0)

    # --- rendering -----------------------------------------------------------------------

    def _render_once(self) -> None:
        images = self._grab()
        params = [cv2.IMWRITE_JPEG_QUALITY, self._quality]
        encoded = {}
        for name in self.names:
            ok, jpeg = cv2.imencode(".jpg", images[name], params)
            if ok:
                encoded[name] = jpeg.tobytes()
        with self._cond:
            self._frames.update(encoded)
            self._seq += 1
            self.frames_rendered += 1
            self._cond.notify_all()

    def _render_loop(self) -> None:
        while not self._closed.is_set():
            with self._cond:
                while self._viewers == 0 and not self._closed.is_set():
                    self._cond.wait(0.5)
            if self._closed.is_set():
                return
            started = time.monotonic()
            self._render_once()
            self._closed.wait(max(0.0, self._period - (time.monotonic() - started)))

    def next_frame(self, name: str, after: int, timeout: float = 2.0) -> tuple[int, bytes] | None:
        """The first frame of ``name`` newer than sequence number ``after``, or None on
        timeout or close."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._seq <= after or name not in self._frames:
                left = deadline - time.monotonic()
                if left <= 0 or self._closed.is_set():
                    return None
                self._cond.wait(left)
            return self._seq, self._frames[name]

    @property
    def closed(self) -> bool:
        return self._closed.is_set()

    def _viewer(self, delta: int) -> None:
        with self._cond:
            self._viewers += delta
            self._cond.notify_all()


def _handler(server: MjpegServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        timeout = server.request_timeout  # the socket's: a slow request or reader ends

        def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - quiet
            return

        def do_GET(self) -> None:  # noqa: N802 - http.server's name
            name, _, kind = self.path.lstrip("/").partition(".")
            if name not in server.names or kind not in ("mjpg", "jpg"):
                self.send_error(404, f"cameras: {', '.join(server.names)} (.mjpg or .jpg)")
                return
            server._viewer(+1)
            try:
                if kind == "jpg":
                    self._single(name)
                else:
                    self._stream(name)
            except OSError:  # the client went away, or stopped reading (timeout)
                pass
            finally:
                server._viewer(-1)

        def _single(self, name: str) -> None:
            got = server.next_frame(name, after=-1)
            if got is None:
                self.send_error(503, "no frame")
                return
            self.send_response(200)
            self.send_header("Content-Type", "image/jpeg")
            self.send_header("Content-Length", str(len(got[1])))
            self.end_headers()
            self.wfile.write(got[1])

        def _stream(self, name: str) -> None:
            self.send_response(200)
            self.send_header("Content-Type", f"multipart/x-mixed-replace; boundary={BOUNDARY}")
            self.send_header("Cache-Control", "no-cache")
            self.end_headers()
            seq = -1
            while True:
                got = server.next_frame(name, seq)
                if got is None:
                    if server.closed:
                        return
                    continue
                seq, jpeg = got
                self.wfile.write(f"--{BOUNDARY}\r\nContent-Type: image/jpeg\r\n"
                                 f"Content-Length: {len(jpeg)}\r\n\r\n".encode() + jpeg
                                 + b"\r\n")
                self.wfile.flush()

    return Handler
