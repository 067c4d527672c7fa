"""The Khepera protocol codec and its settings: pure functions, no port."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linescan.cameras import K213, TSL1401, LineCameraSpec
from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.client import (
    default_start_pose,
    khepera_description,
    kheperasot_pitch,
    speeds_to_units,
)
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.platform.khepera.link import link_timing
from linescan.platform.khepera.protocol import (
    COMMANDS,
    PROTOCOL_ERROR,
    ProtocolError,
    Request,
    answer_length,
    command_table,
    format_answer,
    format_command,
    parse_answer,
    parse_command,
)


def test_settings_are_pinned():
    serial, units, sensors = DEFAULT_KHEPERA.serial, DEFAULT_KHEPERA.units, DEFAULT_KHEPERA.sensors
    assert serial.baud_rate == 9600
    assert serial.baud_rates == (9600, 19200, 38400, 57600, 115200)
    assert (serial.data_bits, serial.parity, serial.stop_bits) == (8, "N", 2)
    assert serial.bits_per_character == 11
    assert serial.command_end == b"\r" and serial.answer_end == b"\r\n"
    assert units.pulse_length == pytest.approx(1e-3 / 12)
    assert units.speed_unit == pytest.approx(0.008333333)
    assert units.max_speed_units == 127
    assert units.wheel_base == 0.052
    assert units.max_wheel_speed == 0.30
    assert sensors.proximity_max == 1023 and sensors.light_max == 1023
    assert sensors.camera == K213
    assert (sensors.camera.n_pixels, sensors.camera.grey_levels) == (64, 256)
    assert sensors.camera.fov == pytest.approx(0.6283, abs=1e-4)


def test_answer_timeout_setting():
    assert DEFAULT_KHEPERA.link.answer_timeout == 0.25
    assert DEFAULT_KHEPERA.with_answer_timeout(None) is DEFAULT_KHEPERA
    assert DEFAULT_KHEPERA.with_answer_timeout(1.5).link.answer_timeout == 1.5
    assert DEFAULT_KHEPERA.with_answer_timeout(1.5).link.retries == 3
    with pytest.raises(InputError, match="answer timeout must be > 0"):
        DEFAULT_KHEPERA.with_answer_timeout(0)


def test_the_camera_behind_t2n_is_a_setting():
    assert DEFAULT_KHEPERA.with_camera(None) is DEFAULT_KHEPERA
    assert DEFAULT_KHEPERA.with_camera("k213") is DEFAULT_KHEPERA
    tsl = DEFAULT_KHEPERA.with_camera("tsl1401")
    assert tsl.sensors.camera == TSL1401 and tsl.sensors.camera.name == "tsl1401"
    assert tsl.units == DEFAULT_KHEPERA.units and tsl.link == DEFAULT_KHEPERA.link
    assert DEFAULT_KHEPERA.with_camera(khepera_description(tsl)) == tsl
    # T,2,N follows the camera: its pixels, its grey levels, its answer's length.
    row = command_table(tsl)["T,2,N"]
    assert row.n_values == 128 and row.value_limits == (0, 255)
    assert answer_length("T,2,N", tsl) == len(b"t,2,n") + 128 * 4 + 2 == 519
    frame = np.arange(128) % 256
    assert parse_answer("T,2,N", format_answer("T,2,N", frame, tsl)[:-2], tsl).tolist() == (
        frame.tolist()
    )
    with pytest.raises(SerialLinkError, match="has 64 values, expected 128") as caught:
        parse_answer("T,2,N", format_answer("T,2,N", np.zeros(64))[:-2], tsl)
    assert caught.value.kind == "count"
    six_bits = DEFAULT_KHEPERA.with_camera(LineCameraSpec(64, K213.fov, grey_levels=64))
    assert command_table(six_bits)["T,2,N"].value_limits == (0, 63)
    description = khepera_description(tsl)
    assert (description.n_pixels, description.fov) == (128, TSL1401.fov)
    with pytest.raises(InputError, match="unknown camera"):
        DEFAULT_KHEPERA.with_camera("vga")


def test_description_and_pitch():
    description = khepera_description()
    assert description.n_proximity == 8
    assert description.proximity_angles[0] == pytest.approx(math.radians(85))
    assert description.proximity_angles[6] == pytest.approx(math.pi)
    assert description.wheel_base == 0.052
    pitch = kheperasot_pitch()
    assert (pitch.length, pitch.width, pitch.goal_width, pitch.corner_cut) == (
        1.05,
        0.68,
        0.3,
        0.05,
    )
    assert default_start_pose(pitch).tolist() == [-0.2625, 0.0, 0.0]
    kiks = replace(DEFAULT_KHEPERA, units=replace(DEFAULT_KHEPERA.units, wheel_base=0.053))
    assert khepera_description(kiks).wheel_base == 0.053


def test_answer_lengths_and_link_timing():
    assert answer_length("T,2,N") == 263
    assert answer_length("N") == 43
    assert answer_length("H") == 27
    assert answer_length("D") == 3
    slow = link_timing(38400)
    # 6 + 263 characters of 11 bits.
    assert slow.camera_time == pytest.approx(269 * 11 / 38400)
    assert slow.camera_time == pytest.approx(0.07706, abs=1e-5)
    assert slow.step_time == pytest.approx(0.10255, abs=1e-5)
    fast = link_timing(115200)
    assert fast.camera_rate == pytest.approx(38.93, abs=0.01)
    assert fast.step_rate == pytest.approx(29.25, abs=0.01)
    assert link_timing().baud_rate == 9600
    with pytest.raises(InputError, match="baud rate must be one of"):
        link_timing(12345)


def test_speeds_to_units():
    units = speeds_to_units(np.array([[0.1, -0.1], [5.0, -5.0], [0.004, 0.0042]]))
    assert units.tolist() == [[12, -12], [127, -127], [0, 1]]


def test_format_command():
    assert format_command("D", (10, -10)) == b"D,10,-10\r"
    assert format_command("T,2,N") == b"T,2,N\r"
    assert format_command("L", (1, 2)) == b"L,1,2\r"
    assert format_command("G", (np.int64(-5), 0)) == b"G,-5,0\r"
    arguments = {"D": (0, 0), "G": (0, 0), "L": (0, 0), "T,2,Q": (1,), "T,2,R": (1,), "T,2,U": (0,)}
    lines = [format_command(k, arguments.get(k, ())) for k in COMMANDS]
    assert lines == [
        b"B\r",
        b"D,0,0\r",
        b"E\r",
        b"G,0,0\r",
        b"H\r",
        b"N\r",
        b"O\r",
        b"L,0,0\r",
        b"T,2,B\r",
        b"T,2,N\r",
        b"T,2,M\r",
        b"T,2,O\r",
        b"T,2,P\r",
        b"T,2,Q,1\r",
        b"T,2,R,1\r",
        b"T,2,S\r",
        b"T,2,T\r",
        b"T,2,U,0\r",
        b"T,2,L\r",
    ]


@pytest.mark.parametrize(
    ("key", "args", "match"),
    [
        ("X", (), "unknown Khepera command 'X'; known: B, D, E, G, H, N, O, L, T,2,B, T,2,N, "),
        ("T,2,Q", (58,), r"must lie in 1\.\.57"),
        ("D", (1,), "takes 2 argument"),
        ("D", (1.0, 2), "must be an integer"),
        ("D", (True, 2), "must be an integer"),
        ("D", (128, 0), r"must lie in -127\.\.127"),
        ("L", (2, 0), r"must lie in 0\.\.1"),
    ],
)
def test_format_command_refuses(key, args, match):
    with pytest.raises(InputError, match=match):
        format_command(key, args)


def test_parse_command_every_row():
    assert parse_command(b"B") == Request("B", ())
    assert parse_command(b"D,10,-10") == Request("D", (10, -10))
    assert parse_command(b"G,-2147483647,5") == Request("G", (-2147483647, 5))
    assert parse_command(b"L,0,2") == Request("L", (0, 2))
    assert parse_command(b"T,2,N") == Request("T,2,N", ())
    assert parse_command(b"T,2,L") == Request("T,2,L", ())
    for key in ("E", "H", "N", "O"):
        assert parse_command(key.encode()) == Request(key, ())


@pytest.mark.parametrize(
    "line",
    [b"", b"X", b"b", b"D,1", b"D,a,1", b"D,200,0", b"T,2,X", b"T,3,N", b"N,1", b"L,0,3", b"D,,1"],
)
def test_parse_command_refuses(line):
    with pytest.raises(ProtocolError):
        parse_command(line)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_answers_round_trip(data):
    for row in command_table().values():
        if row.value_limits is None:
            values = ("5.02", "5.01") if row.n_values else ()
            line = format_answer(row.key, values)
            assert line.endswith(b"\r\n")
            parsed = parse_answer(row.key, line[:-2])
            assert parsed.tolist() == list(values)
            continue
        low, high = row.value_limits
        values = data.draw(
            st.lists(st.integers(low, high), min_size=row.n_values, max_size=row.n_values)
        )
        line = format_answer(row.key, values)
        assert line.startswith(row.prefix) and line.endswith(b"\r\n")
        assert parse_answer(row.key, line[:-2]).tolist() == values


def test_format_answer_examples_and_refusals():
    assert format_answer("D") == b"d\r\n"
    assert format_answer("H", [12, -3]) == b"h,12,-3\r\n"
    assert format_answer("T,2,L", (1, 200)) == b"t,2,l,1,200\r\n"
    with pytest.raises(InputError, match="takes 8 values; got 2"):
        format_answer("N", [1, 2])
    with pytest.raises(InputError, match=r"must lie in 0\.\.1023"):
        format_answer("N", [1024] * 8)
    with pytest.raises(InputError, match="takes 2 values; got 1"):
        format_answer("B", ["5.02"])


@pytest.mark.parametrize(
    ("line", "version"),
    [
        (b"b,5.02,5.01", ["5.02", "5.01"]),
        (b"b,5.02C,5.01", ["5.02C", "5.01"]),
        (b"b,2.2.0,2.2.0", ["2.2.0", "2.2.0"]),
        (b"b,5.02 ", ["5.02"]),
        (b"b,Rev 6,x", ["Rev 6", "x"]),
    ],
)
def test_any_version_text_is_a_version(line, version):
    assert parse_answer("B", line).tolist() == version


def test_tolerant_where_it_does_not_matter_strict_where_it_does():
    assert parse_answer("H", b"h,12,-3  ").tolist() == [12, -3]
    assert parse_answer("H", b" h,12,-3").tolist() == [12, -3]
    limit = 2**31
    assert parse_answer("H", b"h,%d,%d" % (-limit, limit - 1)).tolist() == [-limit, limit - 1]
    assert format_command("G", (-limit, limit - 1)) == b"G,%d,%d\r" % (-limit, limit - 1)
    with pytest.raises(SerialLinkError, match="outside"):
        parse_answer("H", b"h,%d,0" % limit)
    with pytest.raises(SerialLinkError) as caught:
        parse_answer("H", b"b,5.02,5.01")
    assert caught.value.kind == "wrong-answer"
    with pytest.raises(SerialLinkError):
        parse_answer("B", b"b,")


@pytest.mark.parametrize(
    ("key", "line", "kind"),
    [
        ("N", PROTOCOL_ERROR, "rejected"),
        ("H", b"n,1,2,3,4,5,6,7,8", "wrong-answer"),
        ("T,2,N", b"h,1,2", "wrong-answer"),
        ("N", b"n,1,2,3,4,5,6,78", "count"),
        ("N", b"n,1,2,3,4,5,6,7,8,9", "count"),
        ("T,2,N", b"t,2,n," + b",".join([b"1"] * 63), "count"),
        ("N", b"n,1,2,3,4,5,6,7,1024", "garbled"),
        ("N", b"n,1,2,3,4,5,6,7,", "garbled"),
        ("H", b"h,1,#", "garbled"),
        ("H", b"", "garbled"),
        ("D", b"dd", "garbled"),
        ("T,2,N", b"t,2,n," + b",".join([b"256"] * 64), "garbled"),
    ],
)
def test_parse_answer_diagnoses(key, line, kind):
    with pytest.raises(SerialLinkError) as caught:
        parse_answer(key, line)
    assert caught.value.kind == kind
    assert key in str(caught.value)


def test_serial_link_error_kinds():
    assert SerialLinkError("timeout", "x").kind == "timeout"
    assert str(SerialLinkError("port", "gone")) == "serial link (port): gone"
    with pytest.raises(ValueError, match="unknown serial link error kind"):
        SerialLinkError("odd", "x")
