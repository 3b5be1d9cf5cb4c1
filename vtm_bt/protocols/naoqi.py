"""NAOqi names and indices shared by the Nao driver (vtm_bt.drivers.naoqi) and the served
simulator (vtm_bt.serve.naoqi_server), as NAOqi defines them; neither side imports the other.

Units and conventions:
- ``NAOQI_PORT``: the TCP port a robot's NAOqi listens on (``tcp://HOST:9559``).
- ``SONAR_KEYS`` / ``SONAR_LEFT_KEY`` / ``SONAR_RIGHT_KEY``: ALMemory keys of the chest sonars'
  first echo, metres (a Nao reads about 0.25 to 2.55 m). ``SONAR_KEYS`` is keyed by the range
  sensor names of ``vtm_bt.robots.NAO`` (``sonar_left``, ``sonar_right``).
- ``BUMPER_KEYS``: ALMemory keys of the four foot bumpers (left and right of each foot), a
  float each: 1.0 while pressed, 0.0 when released (current state only, no latching).
- ``HEAD_JOINTS``: the head joint names, ALMotion angles in radians. HeadYaw is positive to the
  robot's left (counter-clockwise seen from above); HeadPitch is positive nose *down*.
  ``HEAD_CHAIN`` ("Head") is the chain name that stands for both joints.
- ``TOP_CAMERA`` / ``BOTTOM_CAMERA``: ALVideoDevice camera indices.
- ``K_QQVGA`` .. ``K_4VGA``: ALVideoDevice resolution indices; ``RESOLUTIONS`` gives each one's
  (width, height) in pixels.
- ``K_YUV_COLORSPACE`` (kYuvColorSpace: the Y, luma, plane only, one byte a pixel),
  ``K_RGB_COLORSPACE`` and ``K_BGR_COLORSPACE`` (three bytes a pixel): ALVideoDevice colour
  space indices.
- ``POSTURES``: the standard ALRobotPosture posture names.
- ``qi``: libqi-python (the ``naoqi`` extra) or None, its own log turned down to errors: its
  warnings (a session made without a ``qi.Application``) would otherwise print around vtm-bt's
  one-line errors, which already carry what went wrong.

An ALVideoDevice.getImageRemote reply is [width (px), height (px), layers (bytes a pixel),
colour space, time seconds, time microseconds, pixel buffer (rows top first), camera index,
left, top, right, bottom angles of the field of view (radians)].
"""

from __future__ import annotations

try:
    import qi

    qi.logging.setLevel(qi.logging.ERROR)
except ImportError:  # pragma: no cover - depends on the optional extra
    qi = None

NAOQI_PORT = 9559

SONAR_LEFT_KEY = "Device/SubDeviceList/US/Left/Sensor/Value"
SONAR_RIGHT_KEY = "Device/SubDeviceList/US/Right/Sensor/Value"
SONAR_KEYS = {
    "sonar_left": SONAR_LEFT_KEY,
    "sonar_right": SONAR_RIGHT_KEY,
}
BUMPER_KEYS = (
    "Device/SubDeviceList/LFoot/Bumper/Left/Sensor/Value",
    "Device/SubDeviceList/LFoot/Bumper/Right/Sensor/Value",
    "Device/SubDeviceList/RFoot/Bumper/Left/Sensor/Value",
    "Device/SubDeviceList/RFoot/Bumper/Right/Sensor/Value",
)

HEAD_JOINTS = ("HeadYaw", "HeadPitch")
HEAD_CHAIN = "Head"

TOP_CAMERA, BOTTOM_CAMERA = 0, 1
K_QQVGA, K_QVGA, K_VGA, K_4VGA = 0, 1, 2, 3
RESOLUTIONS = {K_QQVGA: (160, 120), K_QVGA: (320, 240), K_VGA: (640, 480), K_4VGA: (1280, 960)}
K_YUV_COLORSPACE, K_RGB_COLORSPACE, K_BGR_COLORSPACE = 0, 11, 13

POSTURES = ("Stand", "StandInit", "StandZero", "Crouch", "Sit", "SitRelax", "LyingBelly",
            "LyingBack")
