"""The MJPEG camera server: frames over HTTP, and clients that hold connections half-open."""

from __future__ import annotations

import socket
import threading
import time
import urllib.request

import cv2
import numpy as np
import pytest

from vtm_bt.serve.camera_stream import MjpegServer


@pytest.fixture
def server():
    image = np.full((48, 64), 128, np.uint8)
    served = MjpegServer(["left"], lambda: {"left": image}, fps=50.0, max_clients=4,
                         request_timeout=1.0)
    served.start()
    yield served
    served.close()


def frame(server: MjpegServer) -> np.ndarray:
    url = server.urls[0].replace(".mjpg", ".jpg")
    with urllib.request.urlopen(url, timeout=3.0) as reply:
        data = np.frombuffer(reply.read(), np.uint8)
    return cv2.imdecode(data, cv2.IMREAD_GRAYSCALE)


def test_a_frame_over_http(server):
    image = frame(server)
    assert image.shape == (48, 64) and abs(int(image.mean()) - 128) <= 2


def test_half_sent_requests_neither_pile_up_threads_nor_hold_the_server(server):
    host, port = server.urls[0].removeprefix("http://").split("/")[0].split(":")
    before = threading.active_count()
    hogs = []
    for _ in range(300):
        hog = socket.create_connection((host, int(port)))
        hog.sendall(b"GET /left.mjpg HT")  # and never the rest
        hog.settimeout(0.05)
        hogs.append(hog)
    assert threading.active_count() - before <= 4  # max_clients threads, not 300
    answers = []
    for hog in hogs:
        try:
            answers.append(hog.recv(64))
        except TimeoutError:
            answers.append(None)  # being served: waiting for the rest of its request
    refused = sum(a is not None and a.startswith(b"HTTP/1.0 503") for a in answers)
    dropped = answers.count(b"")  # held a thread until the request timeout, then closed
    assert refused + dropped + answers.count(None) == len(hogs)
    assert answers.count(None) <= 4 and refused >= 250
    time.sleep(1.2)  # past the request timeout: the half-sent requests held were dropped
    assert frame(server).shape == (48, 64)
    for hog in hogs:
        hog.close()


def test_unknown_paths_get_404(server):
    url = server.urls[0].replace("left.mjpg", "right.mjpg")
    with pytest.raises(urllib.error.HTTPError, match="404"):
        urllib.request.urlopen(url, timeout=3.0)
