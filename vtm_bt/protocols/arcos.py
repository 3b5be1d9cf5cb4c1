"""ARCOS (P2OS/AROS) packets as bytes: framing, checksum, commands, SIPs and resynchronisation.

Pure functions and small state machines over ``bytes``; no sockets, no serial ports, no clocks.
The driver (vtm_bt.drivers.arcos) and the served simulator (vtm_bt.serve.arcos_server) both
import it from here (vtm_bt.protocols.arcos); neither imports the other.

A packet is ``0xFA 0xFB``, a byte count (data bytes + the 2 checksum bytes, at most 249), the
data (first byte: the command number or the packet type), then the checksum, high byte first.
The checksum sums the data as successive 16-bit big-endian pairs (masked to 16 bits); an odd last
byte is XORed into the sum. A command argument is a type byte (0x3B positive integer, 0x1B
negative integer sent as its magnitude, 0x2B string) followed by a 2-byte little-endian unsigned
magnitude, or for a string a length byte and the characters.

The standard SIP (type 0x32 motors stopped, 0x33 moving) holds, little-endian: xpos, ypos
(unsigned, 15 low bits used, mm), thpos (signed, angle units of 2 pi / 4096 = 0.001534 rad),
left and right wheel velocities (signed, mm/s), battery (1 byte, 0.1 V), stall and bumpers
(2 bytes: bit 0 left wheel stall, bits 1-7 the first bumper ring, bit 8 right wheel stall,
bits 9-15 the second ring), control (signed, the heading set point in angle units), flags
(2 bytes, bit 0 motors enabled), compass (1 byte, 2-degree units), the number of new sonar
readings (1 byte) and that many (sonar number: 1 byte, range: 2 bytes unsigned mm) triples.
Optional trailing fields follow (each group read only when bytes remain, as ARIA does):
analog port selected (2), analog (1), digital in (1), digital out (1); battery in 0.1 V (2);
charge state (1); rotational velocity in 0.1 deg/s (signed 2); fault flags (2).

Connecting: the client sends SYNC0, SYNC1, SYNC2 (commands 0, 1, 2, no argument) and the robot
echoes each; the SYNC2 echo carries three NUL-terminated strings (robot name, class, subclass).
Then OPEN starts the SIPs (every 100 ms), ENABLE 1 turns the motors on, and PULSE (command 0
once open) keeps the server watchdog from stopping the robot.

Sources used (public reference text, read through the project's search tool):
- ARIA ``ArRobotPacket::calcCheckSum`` / ``finalizePacket`` / ``verifyCheckSum``: the count
  byte, the big-endian pair sum and the XOR of an odd last byte (note: XOR, not an addition;
  a one-byte SYNC0 packet is therefore FA FB 03 00 00 00).
- ARIA ``ArRobot::processMotorPacket``: the SIP field order and sizes above, ``& 0x7fff`` on
  xpos/ypos and their wrap-around (a difference beyond +-0x1000 wraps by 0x8000), thpos read as
  a signed 2-byte value, and the optional trailing groups.
- ARIA ``ArRobot::asyncConnectHandler``: SYNC0-2 echoed by number, the three strings of the
  SYNC2 echo, then ``comInt(OPEN, 1)``; a SIP (type 50) arriving while syncing means an old
  connection is still open, answered by CLOSE and a new sync.
- The Omron Pioneer LX manual (client command packet table): header 0xFA 0xFB, byte count
  maximum 249, argument types 0x3B / 0x1B / 0x2B (the string with a one-byte length prefix).
- Player/ROS p2os ``SIP::ParseStandard``: the same SIP layout (it reads the stall word as two
  bytes, each with a wheel-stall bit 0 and seven bumper bits).
Not verified against a primary ARCOS manual: the command numbers (taken from the task brief,
matching ARIA's ArCommands as remembered and the LX manual's connection commands), the meaning
of the stall-word bumper bits beyond "non-zero = touching", and the flags bits other than bit 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

HEADER = b"\xfa\xfb"
MAX_COUNT = 249  # the byte count's ceiling: data + 2 checksum bytes

# Client commands (command number = first data byte).
SYNC0, SYNC1, SYNC2 = 0, 1, 2
PULSE, OPEN, CLOSE, ENABLE = 0, 1, 2, 4
SETA, SETV, SETO, MOVE, SETRV, VEL, HEAD, DHEAD = 5, 6, 7, 8, 10, 11, 12, 13
CONFIG, RVEL, SETRA, SONAR, STOP, ESTOP = 18, 21, 23, 28, 29, 55

ARG_INT, ARG_NINT, ARG_STR = 0x3B, 0x1B, 0x2B

SIP_STOPPED, SIP_MOVING = 0x32, 0x33
CONFIG_PACKET = 0x20  # the robot's answer to CONFIG

ANGLE_UNIT = 2.0 * math.pi / 4096.0  # radians per SIP angle unit (0.001534)
_WRAP = 0x8000  # xpos / ypos are 15-bit counters
_WRAP_JUMP = 0x1000  # a change larger than this is a wrap-around (ARIA)


def checksum(data: bytes) -> int:
    """ARIA's packet checksum of ``data`` (the bytes after the count, before the checksum)."""
    total = 0
    pairs = len(data) - len(data) % 2
    for i in range(0, pairs, 2):
        total = (total + ((data[i] << 8) | data[i + 1])) & 0xFFFF
    if len(data) % 2:
        total ^= data[-1]
    return total


def frame(data: bytes) -> bytes:
    """A whole packet around ``data``: header, count, data, checksum (high byte first).

    Raises:
        ValueError: when ``data`` is empty or longer than 247 bytes.
    """
    if not 1 <= len(data) <= MAX_COUNT - 2:
        raise ValueError(f"ARCOS packet data must be 1..{MAX_COUNT - 2} bytes, got {len(data)}")
    chk = checksum(data)
    return HEADER + bytes([len(data) + 2]) + data + bytes([chk >> 8, chk & 0xFF])


def command(number: int, arg: int | None = None) -> bytes:
    """A client command packet, with an optional integer argument (magnitude <= 65535)."""
    if arg is None:
        return frame(bytes([number]))
    magnitude = min(abs(int(arg)), 0xFFFF)
    kind = ARG_INT if arg >= 0 else ARG_NINT
    return frame(bytes([number, kind, magnitude & 0xFF, magnitude >> 8]))


def string_command(number: int, text: str) -> bytes:
    """A client command packet with a string argument (length-prefixed, at most 200 bytes)."""
    raw = text.encode("latin-1")[:200]
    return frame(bytes([number, ARG_STR, len(raw)]) + raw)


@dataclass(frozen=True)
class Command:
    """A decoded client command: its number and argument (int, str or None)."""

    number: int
    arg: int | str | None = None


def decode_command(data: bytes) -> Command:
    """The command in a packet's data.

    Raises:
        ValueError: for an unknown argument type or an argument cut short.
    """
    if not data:
        raise ValueError("empty command packet")
    if len(data) == 1:
        return Command(data[0])
    kind = data[1]
    if kind in (ARG_INT, ARG_NINT):
        if len(data) < 4:
            raise ValueError("integer argument cut short")
        value = data[2] | (data[3] << 8)
        return Command(data[0], value if kind == ARG_INT else -value)
    if kind == ARG_STR:
        if len(data) < 3 or len(data) < 3 + data[2]:
            raise ValueError("string argument cut short")
        return Command(data[0], data[3:3 + data[2]].decode("latin-1"))
    raise ValueError(f"unknown argument type 0x{kind:02X}")


def sync2_reply(name: str, robot_class: str, subclass: str) -> bytes:
    """The robot's SYNC2 echo: packet type 2 and three NUL-terminated strings."""
    text = b"".join(s.encode("latin-1") + b"\0" for s in (name, robot_class, subclass))
    return frame(bytes([SYNC2]) + text)


def decode_sync2(data: bytes) -> tuple[str, ...]:
    """The (name, class, subclass) strings of a SYNC2 echo's data; missing ones are ""."""
    parts = data[1:].split(b"\0")
    return tuple((parts[i].decode("latin-1") if i < len(parts) else "") for i in range(3))


# --- SIPs ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Sip:
    """A standard SIP, in the packet's own units (see the module docstring).

    ``x`` and ``y`` are the raw 15-bit counters, ``theta`` and ``control`` angle units,
    velocities wheel-velocity units, ``sonars`` the new (number, range) readings in range units
    (the model's conversion factors turn these into mm, radians, mm/s: see pioneer_models);
    ``battery`` and ``real_battery`` 0.1 V (ARIA reads both as tenths of a volt: 125 is
    12.5 V), ``compass`` 2-degree units, ``rot_vel`` 0.1 deg/s (None when the SIP has no such
    field).
    """

    moving: bool
    x: int
    y: int
    theta: int
    left_vel: int = 0
    right_vel: int = 0
    battery: int = 125
    stall: int = 0
    control: int = 0
    flags: int = 1
    compass: int = 0
    sonars: tuple[tuple[int, int], ...] = ()
    analog_port: int = 0
    analog: int = 0
    digin: int = 0
    digout: int = 0
    real_battery: int = 125
    charge_state: int = 0
    rot_vel: int | None = None
    fault_flags: int = 0

    @property
    def motors_enabled(self) -> bool:
        return bool(self.flags & 0x01)

    @property
    def stalled(self) -> bool:
        """A wheel stall or any bumper (the whole stall word is non-zero)."""
        return self.stall != 0


def _u16(value: int) -> bytes:
    value &= 0xFFFF
    return bytes([value & 0xFF, value >> 8])


def _s16(value: int) -> bytes:
    return _u16(max(-0x8000, min(0x7FFF, int(value))))


def encode_sip(sip: Sip) -> bytes:
    """The whole packet of a standard SIP, with every optional trailing group.

    Raises:
        ValueError: when there are too many sonar readings for one packet.
    """
    data = bytearray([SIP_MOVING if sip.moving else SIP_STOPPED])
    data += _u16(sip.x & 0x7FFF) + _u16(sip.y & 0x7FFF) + _s16(sip.theta)
    data += _s16(sip.left_vel) + _s16(sip.right_vel)
    data += bytes([sip.battery & 0xFF]) + _u16(sip.stall) + _s16(sip.control)
    data += _u16(sip.flags) + bytes([sip.compass & 0xFF, len(sip.sonars)])
    for number, rng in sip.sonars:
        data += bytes([number & 0xFF]) + _u16(max(0, min(0xFFFF, int(rng))))
    data += _u16(sip.analog_port) + bytes([sip.analog & 0xFF, sip.digin & 0xFF,
                                          sip.digout & 0xFF])
    data += _u16(sip.real_battery) + bytes([sip.charge_state & 0xFF])
    data += _s16(0 if sip.rot_vel is None else sip.rot_vel) + _u16(sip.fault_flags)
    return frame(bytes(data))


class _Cursor:
    """Reads little-endian fields off packet data; ValueError when it runs out."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0

    def left(self) -> int:
        return len(self.data) - self.pos

    def take(self, n: int) -> bytes:
        if self.left() < n:
            raise ValueError(f"SIP cut short at byte {self.pos} (needed {n} more)")
        chunk = self.data[self.pos:self.pos + n]
        self.pos += n
        return chunk

    def u8(self) -> int:
        return self.take(1)[0]

    def u16(self) -> int:
        b = self.take(2)
        return b[0] | (b[1] << 8)

    def s16(self) -> int:
        v = self.u16()
        return v - 0x10000 if v & 0x8000 else v


def is_sip(data: bytes) -> bool:
    """True when a packet's data is a standard SIP (type 0x32 or 0x33)."""
    return bool(data) and data[0] in (SIP_STOPPED, SIP_MOVING)


def decode_sip(data: bytes) -> Sip:
    """A standard SIP from a packet's data (type byte first).

    Raises:
        ValueError: when the data is not a SIP or is cut short.
    """
    if not is_sip(data):
        raise ValueError(f"not a standard SIP (type 0x{data[0]:02X})" if data else "empty SIP")
    c = _Cursor(data)
    moving = c.u8() == SIP_MOVING
    x, y, theta = c.u16() & 0x7FFF, c.u16() & 0x7FFF, c.s16()
    left_vel, right_vel = c.s16(), c.s16()
    battery, stall, control, flags, compass = c.u8(), c.u16(), c.s16(), c.u16(), c.u8()
    sonars = tuple((c.u8(), c.u16()) for _ in range(c.u8()))
    extra: dict[str, int | None] = {}
    if c.left() > 0:
        extra.update(analog_port=c.u16(), analog=c.u8(), digin=c.u8(), digout=c.u8())
    if c.left() > 0:
        extra["real_battery"] = c.u16()
    if c.left() > 0:
        extra["charge_state"] = c.u8()
    if c.left() > 0:
        extra["rot_vel"] = c.s16()
    if c.left() > 0:
        extra["fault_flags"] = c.u16()
    return Sip(moving, x, y, theta, left_vel, right_vel, battery, stall, control, flags,
               compass, sonars, **extra)  # type: ignore[arg-type]


def angle_units(radians: float, unit: float = ANGLE_UNIT) -> int:
    """An angle as SIP angle units of ``unit`` radians, wrapped into [-pi, pi) first."""
    return round(((radians + math.pi) % (2.0 * math.pi) - math.pi) / unit)


@dataclass
class Odometer:
    """Unwraps the 15-bit SIP position counters into a continuous odometric pose.

    The first SIP's counters are read as signed 15-bit values (so a pose within 16384 units of
    the robot's origin comes out as itself); later ones add the wrapped difference, as ARIA
    does. ``dist_conv`` (mm per position unit) and ``angle_conv`` (radians per angle unit) are
    the robot model's factors; ``x_mm``/``y_mm`` are millimetres, ``theta`` radians (SIP
    thpos, absolute, wrapped into [-pi, pi]).
    """

    dist_conv: float = 1.0
    angle_conv: float = ANGLE_UNIT
    x_mm: float = 0.0
    y_mm: float = 0.0
    theta: float = 0.0
    _last: tuple[int, int] | None = field(default=None, repr=False)

    def update(self, sip: Sip) -> None:
        if self._last is None:
            self.x_mm = (sip.x - _WRAP if sip.x >= _WRAP // 2 else sip.x) * self.dist_conv
            self.y_mm = (sip.y - _WRAP if sip.y >= _WRAP // 2 else sip.y) * self.dist_conv
        else:
            self.x_mm += _wrapped(sip.x - self._last[0]) * self.dist_conv
            self.y_mm += _wrapped(sip.y - self._last[1]) * self.dist_conv
        self._last = (sip.x, sip.y)
        self.theta = math.remainder(sip.theta * self.angle_conv, 2.0 * math.pi)


def _wrapped(delta: int) -> int:
    if delta > _WRAP_JUMP:
        delta -= _WRAP
    if delta < -_WRAP_JUMP:
        delta += _WRAP
    return delta


# --- the configuration packet ----------------------------------------------------------------

#: The configuration packet's fields after its type byte (0x20), in order, as ARIA's
#: ArRobotConfigPacketReader reads them: "s" a NUL-terminated string, "B"/"b" an unsigned/signed
#: byte, "H"/"h" 2 bytes, "I" 4 bytes, little-endian. Speeds are mm/s and deg/s, accelerations
#: mm/s^2 and deg/s^2, times ms, voltages 0.1 V.
CONFIG_FIELDS: tuple[tuple[str, str], ...] = (
    ("type", "s"), ("subtype", "s"), ("serial", "s"), ("four_mot", "B"),
    ("rot_vel_top", "H"), ("trans_vel_top", "H"), ("rot_accel_top", "H"),
    ("trans_accel_top", "H"), ("pwm_max", "H"), ("name", "s"), ("sip_cycle", "B"),
    ("host_baud", "B"), ("aux1_baud", "B"), ("gripper", "H"), ("front_sonar", "H"),
    ("rear_sonar", "B"), ("low_battery", "H"), ("rev_count", "H"), ("watchdog", "H"),
    ("normal_mpacs", "B"), ("stall_val", "H"), ("stall_count", "H"), ("joy_vel", "H"),
    ("joy_rot_vel", "H"), ("rot_vel_max", "H"), ("trans_vel_max", "H"), ("rot_accel", "H"),
    ("rot_decel", "H"), ("rot_kp", "H"), ("rot_kv", "H"), ("rot_ki", "H"),
    ("trans_accel", "H"), ("trans_decel", "H"), ("trans_kp", "H"), ("trans_kv", "H"),
    ("trans_ki", "H"), ("front_bumps", "B"), ("rear_bumps", "B"), ("charger", "B"),
    ("sonar_cycle", "B"), ("reset_baud", "B"), ("gyro_type", "B"), ("drift_factor", "h"),
    ("aux2_baud", "B"), ("aux3_baud", "B"), ("ticks_mm", "H"), ("shutdown_volts", "H"),
    ("firmware", "s"), ("gyro_cw", "H"), ("gyro_ccw", "H"), ("kinematics_delay", "B"),
    ("lat_vel_top", "H"), ("lat_accel_top", "H"), ("lat_vel_max", "H"), ("lat_accel", "H"),
    ("lat_decel", "H"), ("charge_threshold", "H"), ("pdb_port", "B"),
    ("gyro_rate_limit", "H"), ("high_temperature_shutdown", "b"), ("power_bits", "H"),
    ("battery_type", "B"), ("soc_low", "H"), ("soc_shutdown", "H"), ("bootloader", "s"),
    ("config_flags", "I"), ("gyro_firmware", "h"),
)
_FIELD_BYTES = {"B": 1, "b": 1, "H": 2, "h": 2, "I": 4}


def encode_config(values: dict[str, int | str]) -> bytes:
    """The whole configuration packet; fields left out are 0 (strings empty).

    Raises:
        KeyError: for a field name that is not in CONFIG_FIELDS.
    """
    unknown = set(values) - {name for name, _ in CONFIG_FIELDS}
    if unknown:
        raise KeyError(f"unknown configuration fields {sorted(unknown)}")
    data = bytearray([CONFIG_PACKET])
    for name, kind in CONFIG_FIELDS:
        value = values.get(name, "" if kind == "s" else 0)
        if kind == "s":
            data += str(value).encode("latin-1") + b"\0"
        else:
            data += int(value).to_bytes(_FIELD_BYTES[kind], "little", signed=kind.islower())
    return frame(bytes(data))


def decode_config(data: bytes) -> dict[str, int | str]:
    """A configuration packet's data (type byte first) as {field: value}.

    Raises:
        ValueError: when the data is not a configuration packet or is cut short.
    """
    if not data or data[0] != CONFIG_PACKET:
        raise ValueError("not a configuration packet")
    out: dict[str, int | str] = {}
    pos = 1
    for name, kind in CONFIG_FIELDS:
        if kind == "s":
            end = data.find(b"\0", pos)
            if end < 0:
                raise ValueError(f"configuration packet cut short in '{name}'")
            out[name] = data[pos:end].decode("latin-1")
            pos = end + 1
            continue
        size = _FIELD_BYTES[kind]
        if pos + size > len(data):
            raise ValueError(f"configuration packet cut short in '{name}'")
        out[name] = int.from_bytes(data[pos:pos + size], "little", signed=kind.islower())
        pos += size
    return out


# --- resynchronising reader ------------------------------------------------------------------

class PacketReader:
    """Splits a byte stream into packets' data, skipping garbage and dropping bad packets.

    ``feed(chunk)`` returns the data of every whole, valid packet completed by ``chunk``. It
    searches the next 0xFA 0xFB, checks the count (3..249) and the checksum; a bad one is
    dropped by skipping its first header byte only (a real packet may start inside it), so the
    reader is back in step at the next good header. An incomplete packet waits for more bytes,
    unless a complete valid packet already starts inside it (then its header was garbage, e.g.
    a corrupted count, and waiting would only delay the good packets behind it).
    ``bad_packets`` counts dropped headers, ``skipped_bytes`` every byte thrown away.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self.bad_packets = 0
        self.skipped_bytes = 0
        self.packets = 0

    def feed(self, chunk: bytes) -> list[bytes]:
        self._buf += chunk
        out: list[bytes] = []
        while True:
            start = self._buf.find(HEADER)
            if start < 0:  # keep a trailing 0xFA: it may be half of a header
                keep = 1 if self._buf.endswith(HEADER[:1]) else 0
                self._skip(len(self._buf) - keep)
                return out
            self._skip(start)
            if len(self._buf) < 3:
                return out
            count = self._buf[2]
            if not 3 <= count <= MAX_COUNT:
                self._drop()
                continue
            if len(self._buf) < 3 + count:
                if self._valid_packet_after(0):  # this header is garbage: don't wait on it
                    self._drop()
                    continue
                return out
            data = self._valid_at(0)
            if data is None:
                self._drop()
                continue
            del self._buf[:3 + count]
            self.packets += 1
            out.append(data)

    def _valid_at(self, start: int) -> bytes | None:
        """The data of the complete, valid packet at ``start`` of the buffer, else None."""
        buf = self._buf
        if len(buf) < start + 3 or buf[start:start + 2] != HEADER:
            return None
        count = buf[start + 2]
        end = start + 3 + count
        if not 3 <= count <= MAX_COUNT or len(buf) < end:
            return None
        data = bytes(buf[start + 3:end - 2])
        return data if (buf[end - 2] << 8) | buf[end - 1] == checksum(data) else None

    def _valid_packet_after(self, start: int) -> bool:
        """True when a complete, valid packet starts somewhere after ``start``."""
        at = self._buf.find(HEADER, start + 1)
        while at >= 0:
            if self._valid_at(at) is not None:
                return True
            at = self._buf.find(HEADER, at + 1)
        return False

    def _skip(self, n: int) -> None:
        if n > 0:
            del self._buf[:n]
            self.skipped_bytes += n

    def _drop(self) -> None:
        self.bad_packets += 1
        self._skip(1)
