"""The ARCOS packet codec on known byte strings, round trips and resynchronisation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.protocols import arcos as codec


def test_sync0_packet_bytes():
    # one data byte 0x00: count 3, checksum 0 ^ 0x00 = 0
    assert codec.command(codec.SYNC0) == bytes.fromhex("FAFB03000000")


def test_vel_200_and_minus_200_bytes():
    # data 0B 3B C8 00: pairs 0x0B3B + 0xC800 = 0xD33B
    assert codec.command(codec.VEL, 200) == bytes.fromhex("FAFB060B3BC800D33B")
    # negative: type 0x1B and the magnitude: 0x0B1B + 0xC800 = 0xD31B
    assert codec.command(codec.VEL, -200) == bytes.fromhex("FAFB060B1BC800D31B")


def test_odd_last_byte_is_xored_as_aria_does():
    # 0x0102 ^ 0x03 = 0x0101 (an addition would give 0x0105)
    assert codec.checksum(bytes([1, 2, 3])) == 0x0101
    assert codec.frame(bytes([1, 2, 3])) == bytes.fromhex("FAFB050102030101")


def test_pair_sum_wraps_at_16_bits():
    assert codec.checksum(bytes([0xFF, 0xFF, 0x00, 0x02])) == 0x0001


def test_commands_decode_back():
    assert codec.decode_command(codec.command(codec.MOVE, 250)[3:-2]) == codec.Command(8, 250)
    assert codec.decode_command(codec.command(codec.RVEL, -30)[3:-2]) == codec.Command(21, -30)
    assert codec.decode_command(codec.command(codec.PULSE)[3:-2]) == codec.Command(0)
    text = codec.string_command(42, "hello")[3:-2]
    assert text == bytes([42, 0x2B, 5]) + b"hello"
    assert codec.decode_command(text) == codec.Command(42, "hello")
    with pytest.raises(ValueError, match="argument type"):
        codec.decode_command(bytes([11, 0x99, 1, 0]))
    with pytest.raises(ValueError, match="cut short"):
        codec.decode_command(bytes([11, 0x3B, 1]))


def test_sync2_reply_carries_three_strings():
    packet = codec.sync2_reply("sim", "Pioneer", "p3dx")
    assert packet[3:-2] == b"\x02sim\0Pioneer\0p3dx\0"
    assert codec.decode_sync2(packet[3:-2]) == ("sim", "Pioneer", "p3dx")


def test_sip_decodes_known_bytes():
    data = bytes([0x33,
                  0xE8, 0x03,  # x 1000 mm
                  0xD0, 0x87,  # y 0x87D0 & 0x7fff = 2000 mm
                  0x00, 0xFC,  # theta -1024 units = -pi/2
                  0x64, 0x00, 0x9C, 0xFF,  # left 100, right -100 mm/s
                  0x7B,  # battery 12.3 V
                  0x01, 0x01,  # stall 0x0101: both wheels
                  0x00, 0x00, 0x01, 0x00,  # control 0, flags: motors enabled
                  0x00,  # compass
                  0x02, 0x00, 0x2C, 0x01, 0x07, 0x88, 0x13])  # sonar 0: 300 mm, 7: 5000 mm
    sip = codec.decode_sip(data)
    assert sip.moving and (sip.x, sip.y, sip.theta) == (1000, 2000, -1024)
    assert (sip.left_vel, sip.right_vel, sip.battery) == (100, -100, 123)
    assert sip.stalled and sip.motors_enabled
    assert sip.sonars == ((0, 300), (7, 5000))
    assert sip.rot_vel is None  # no optional trailing groups
    assert math.isclose(sip.theta * codec.ANGLE_UNIT, -math.pi / 2)


def test_sip_round_trip_with_trailing_groups():
    sip = codec.Sip(moving=False, x=31000, y=5, theta=-2048, left_vel=-350, right_vel=420,
                    stall=0x0200, control=17, flags=0x0003, compass=90,
                    sonars=tuple((i, 300 + 500 * i) for i in range(8)), rot_vel=-125,
                    real_battery=1234, fault_flags=0x8001)
    packet = codec.encode_sip(sip)
    assert packet[:2] == codec.HEADER and packet[2] == len(packet) - 3
    assert packet[3] == codec.SIP_STOPPED
    assert codec.decode_sip(packet[3:-2]) == sip


def test_bad_sips_raise_value_error():
    with pytest.raises(ValueError, match="cut short"):
        codec.decode_sip(codec.encode_sip(codec.Sip(True, 0, 0, 0))[3:15])
    with pytest.raises(ValueError, match="not a standard SIP"):
        codec.decode_sip(bytes([0x90, 1, 2]))


def test_angle_units_wrap():
    assert codec.angle_units(math.pi / 2) == 1024
    assert codec.angle_units(-math.pi / 2) == -1024
    assert codec.angle_units(math.pi) == -2048
    assert codec.angle_units(3 * math.pi / 2) == -1024


def test_odometer_unwraps_15_bit_counters():
    odo = codec.Odometer()
    odo.update(codec.Sip(False, x=0x8000 - 1000, y=32000, theta=1024))
    assert (odo.x_mm, odo.y_mm) == (-1000.0, -768.0)  # first SIP: signed 15-bit
    assert math.isclose(odo.theta, math.pi / 2)
    odo.update(codec.Sip(False, x=0x8000 - 100, y=150, theta=0))  # y wrapped past 0x7fff
    assert (odo.x_mm, odo.y_mm) == (-100.0, -768.0 + 918.0)


def _stream(n: int) -> list[bytes]:
    return [codec.encode_sip(codec.Sip(i % 2 == 0, x=10 * i, y=i, theta=i)) for i in range(n)]


def test_reader_resynchronises_after_random_garbage():
    rng = np.random.default_rng(7)
    packets = _stream(30)
    stream = b""
    for packet in packets:
        garbage = rng.integers(0, 256, rng.integers(0, 40)).astype(np.uint8).tobytes()
        stream += garbage + b"\xfa\xfb" + garbage[:5] + packet  # also fake headers
    reader = codec.PacketReader()
    got = []
    for i in range(0, len(stream), 7):  # arbitrary chunking
        got += reader.feed(stream[i:i + 7])
    assert got == [p[3:-2] for p in packets]
    assert reader.skipped_bytes > 0


def test_corrupted_checksum_is_dropped_and_the_next_packet_decoded():
    first, second, third = _stream(3)
    bad = second[:-1] + bytes([second[-1] ^ 0x40])
    reader = codec.PacketReader()
    assert reader.feed(first + bad + third) == [first[3:-2], third[3:-2]]
    assert reader.bad_packets == 1


def test_bad_count_bytes_are_skipped():
    good = _stream(1)[0]
    reader = codec.PacketReader()
    assert reader.feed(b"\xfa\xfb\x00" + b"\xfa\xfb\xff\x01" + good) == [good[3:-2]]
    assert reader.bad_packets == 2


def test_truncated_packet_waits_for_more_bytes():
    packet = _stream(1)[0]
    reader = codec.PacketReader()
    assert reader.feed(packet[:1]) == []  # half a header is kept
    assert reader.feed(packet[1:10]) == []
    assert reader.feed(packet[10:]) == [packet[3:-2]]
    assert reader.skipped_bytes == 0 and reader.bad_packets == 0
