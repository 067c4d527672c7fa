"""The client and the virtual Khepera through a real OS pseudo-terminal, pyserial on the client.

The robot end is :class:`VirtualKhepera` behind :class:`ScriptedPlatform`, whose every reading is
a formula of the step; faults are injected by a subclass that corrupts chosen answers on their
way to the pseudo-terminal, so every byte crosses the kernel's tty layer.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest
import serial

from linescan.cameras import TSL1401
from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.client import KheperaPlatform
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.platform.khepera.link import KheperaLink
from linescan.platform.khepera.virtual import VirtualKhepera
from linescan.representations.robot import MotionRequest
from scripted_platform import ScriptedPlatform

#: No retries: the first failure is raised, to check what is detected.
STRICT = replace(DEFAULT_KHEPERA, link=replace(DEFAULT_KHEPERA.link, retries=0, answer_timeout=0.1))
#: Quick time-outs, so that recovery tests stay fast.
QUICK = replace(DEFAULT_KHEPERA, link=replace(DEFAULT_KHEPERA.link, answer_timeout=0.1))


class FaultyKhepera(VirtualKhepera):
    """A virtual Khepera that corrupts the answers to chosen commands (1-based counts)."""

    def __init__(self, platform, faults, **kwargs):
        super().__init__(platform, **kwargs)
        self.faults = faults
        self._held = b""

    def answer(self, line):
        good = super().answer(line)
        fault = self.faults.get(self.commands)
        if fault == "late":
            self._held = good
            return b""
        out, self._held = self._held, b""
        return out + (good if fault is None else fault(good))


def raw_port(virtual, timeout=1.0):
    return serial.Serial(virtual.port, 38400, stopbits=2, timeout=timeout)


def ask(port, command):
    port.write(command)
    return port.read_until(b"\n")


def test_every_command_of_the_table(robot):
    with raw_port(robot) as port:
        assert ask(port, b"B\r") == b"b,0.1,5.01\r\n"
        assert ask(port, b"N\r") == b"n,0,100,200,300,400,500,600,700\r\n"
        assert ask(port, b"O\r") == b"o," + b",".join([b"500"] * 8) + b"\r\n"
        # T,2,N with no D since the last frame: one control step (k = 1).
        line = ask(port, b"T,2,N\r")
        assert (
            line
            == b"t,2,n," + ",".join(str((7 + 3 * i) % 256) for i in range(64)).encode() + b"\r\n"
        )
        assert robot.steps == 1
        # KiKS' light level of the frame: (255 - 196)·7 + 200 + (196 - 101.5) = 707.5 → 2·256 + 196
        assert ask(port, b"T,2,L\r") == b"t,2,l,2,196\r\n"
        pixels = [(7 + 3 * i) % 256 for i in range(64)]

        def values(answer):
            return [int(v) for v in answer.strip().split(b",")[3:]]

        assert ask(port, b"T,2,B\r") == b"t,2,b,1,0\r\n"
        assert ask(port, b"T,2,O\r") == b"t,2,o,64\r\n"
        assert ask(port, b"T,2,P\r") == b"t,2,p,1\r\n"
        assert values(ask(port, b"T,2,Q,3\r")) == pixels[2:10]
        assert values(ask(port, b"T,2,R,49\r")) == pixels[48:64]
        assert values(ask(port, b"T,2,S\r")) == pixels[0::2]
        assert values(ask(port, b"T,2,T\r")) == pixels[0::4]
        packed = [16 * (a >> 4) + (b >> 4) for a, b in zip(pixels[0::2], pixels[1::2], strict=True)]
        assert values(ask(port, b"T,2,M\r")) == packed
        # S, T and M read whole lines: each was a client's cycle, a step of 50 ms; within the
        # scan period (200 ms at power-on) none made a new scan.
        assert robot.scans == 1 and robot.steps == 4
        assert ask(port, b"T,2,U,1\r") == b"t,2,u\r\n"
        assert robot.scan_period == 0.05
        assert ask(port, b"D,12,-12\r") == b"d\r\n"
        assert robot.steps == 5
        # 0.1 m/s for 50 ms is 60 pulses: 12 pulses per 10 ms.
        assert ask(port, b"H\r") == b"h,60,-60\r\n"
        assert ask(port, b"E\r") == b"e,12,-12\r\n"
        assert ask(port, b"G,1000,-5\r") == b"g\r\n"
        assert ask(port, b"H\r") == b"h,1000,-5\r\n"
        assert ask(port, b"L,1,1\r") == b"l\r\n"
        assert ask(port, b"L,0,2\r") == b"l\r\n"
        assert robot.leds == (1, 1)
        assert ask(port, b"L,1,2\r") == b"l\r\n"
        assert robot.leds == (1, 0)
        # linescan's extension: where the robot was placed, once (nm, nrad), then nothing new.
        assert ask(port, b"Y\r") == b"y,1,-262500000,0,0\r\n"
        assert ask(port, b"Y\r") == b"y,0,0,0,0\r\n"
        # A D after the D: one step each; a T,2,N after a D does not step again.
        ask(port, b"D,0,0\r")
        ask(port, b"T,2,N\r")
        assert robot.steps == 6


@pytest.mark.parametrize("line", [b"X\r", b"D,500,0\r", b"T,2,Q\r", b"n\r", b"D,1\r"])
def test_error_answers(robot, line):
    with raw_port(robot) as port:
        assert ask(port, line) == b"z,Protocol error\r\n"
        # The robot carries on.
        assert ask(port, b"D,0,0\r") == b"d\r\n"
    assert robot.rejected == 1


def test_line_feed_ends_a_command_too(robot):
    with raw_port(robot) as port:
        assert ask(port, b"B\n") == b"b,0.1,5.01\r\n"
        # \r\n from a terminal program: one command, not an empty second one.
        assert ask(port, b"E\r\n") == b"e,0,0\r\n"
        port.write(b"B\r")
        assert port.read_until(b"\n") == b"b,0.1,5.01\r\n"
    assert robot.commands == 3


def test_counters_wrap_as_a_32_bit_counter_does(robot):
    with raw_port(robot) as port:
        assert ask(port, b"G,2147483600,-2147483600\r") == b"g\r\n"
        assert ask(port, b"D,36,-36\r") == b"d\r\n"
        assert ask(port, b"T,2,N\r").startswith(b"t,2,n,")
        # 180 pulses a step forward on the left, back on the right: past 2**31 - 1 and -2**31.
        assert ask(port, b"D,36,-36\r") == b"d\r\n"
        assert ask(port, b"H\r") == b"h,-2147483516,2147483516\r\n"
    assert robot.rejected == 0


def test_every_complete_line_is_answered_whatever_its_end(robot):
    with raw_port(robot, timeout=2.0) as port:
        for end in (b"\n", b"\r"):
            port.write(b"B" + end * 1 + (b"B" + end) * 599)
            answers = b""
            deadline = time.monotonic() + 5.0
            while answers.count(b"\n") < 600 and time.monotonic() < deadline:
                answers += port.read(max(port.in_waiting, 1))
            assert answers == b"b,0.1,5.01\r\n" * 600
        # A line that never ends is dropped once it outgrows the longest answer; then all is well.
        port.write(b"X" * 600)
        time.sleep(0.1)
        assert ask(port, b"\rB\r").endswith(b"b,0.1,5.01\r\n")


def test_command_split_across_writes(robot):
    with raw_port(robot, timeout=0.3) as port:
        port.write(b"T,2")
        port.flush()
        time.sleep(0.05)
        assert port.in_waiting == 0
        port.write(b",N")
        time.sleep(0.05)
        port.write(b"\rH\rN")
        assert port.read_until(b"\n").startswith(b"t,2,n,7,10,")
        assert port.read_until(b"\n") == b"h,0,0\r\n"
        # The N has no line end yet: no answer.
        assert port.read_until(b"\n") == b""
        port.write(b"\r")
        assert port.read_until(b"\n").startswith(b"n,1,101,")


def test_stalled_reader_loses_nothing(robot):
    # 60 frames (about 15 kB) asked for at once and not read: more than the pty holds, so the
    # robot waits; once the reader reads, every answer arrives, in order and whole.
    with raw_port(robot) as port:
        # A scan period of 50 ms, a step: every frame a new scan.
        assert ask(port, b"T,2,U,1\r") == b"t,2,u\r\n"
        port.write(b"T,2,N\r" * 60)
        time.sleep(0.3)
        lines = [port.read_until(b"\n") for _ in range(60)]
    expected = [
        b"t,2,n," + ",".join(str((7 * k + 3 * i) % 256) for i in range(64)).encode() + b"\r\n"
        for k in range(1, 61)
    ]
    assert lines == expected


def test_a_tsl1401_robot_is_driven_over_the_link():
    # The virtual robot answers T,2,N with its platform's camera; a client told that camera
    # reads whole 128-pixel frames (519-character answers, beyond the K213's 263).
    scripted = ScriptedPlatform(camera="tsl1401")
    with VirtualKhepera(scripted) as virtual:
        assert virtual.spec.sensors.camera == TSL1401
        virtual.serve_in_thread()
        spec = DEFAULT_KHEPERA.with_camera(TSL1401)
        with KheperaPlatform(virtual.port, pace=False, spec=spec) as platform:
            assert platform.description.n_pixels == 128
            assert platform.description.fov == TSL1401.fov
            assert platform.observe().scanline.shape == (1, 128)
            observation = platform.step(MotionRequest(np.array([[0.1, 0.05]])))
            assert observation.scanline[0].tolist() == scripted.scanline(scripted.k).tolist()
            assert platform.link.stats.n_failures == 0
        # A client that expects the K213 refuses the frame (whole: too many values; in parts:
        # no line end within the K213's longest answer) rather than misreading it.
        with KheperaLink(virtual.port, spec=STRICT) as k213:
            with pytest.raises(SerialLinkError) as caught:
                k213.scanline()
            assert caught.value.kind in ("count", "garbled")


def test_platform_drives_and_reads():
    scripted = ScriptedPlatform()
    with VirtualKhepera(scripted) as virtual:
        virtual.serve_in_thread()
        with KheperaPlatform(virtual.port, pace=False) as platform:
            assert platform.n_robots == 1
            assert platform.version == ("0.1", "5.01")
            first = platform.observe()
            assert first.placement.tolist() == [[-0.2625, 0.0, 0.0]]
            assert first.encoders.tolist() == [[0, 0]]
            assert first.scanline.dtype == np.uint8 and first.scanline.shape == (1, 64)
            assert first.proximity.dtype == np.int16 and first.proximity.shape == (1, 8)
            for _ in range(5):
                observation = platform.step(MotionRequest(np.array([[0.1, 0.05]])))
            assert np.isnan(observation.placement).all()
            # 12 and 6 units: 0.1 and 0.05 m/s exactly, 60 and 30 pulses a step.
            assert observation.encoders.tolist() == [[300, 150]]
            assert observation.scanline[0].tolist() == scripted.scanline(scripted.k).tolist()
            assert observation.proximity[0].tolist() == scripted.proximity(scripted.k).tolist()
            assert platform.link.stats.n_failures == 0
            # Clipped to the robot's 0.30 m/s: 36 units.
            platform.step(MotionRequest(np.array([[1.0, -1.0]])))
            assert virtual._speeds.tolist() == pytest.approx([0.3, -0.3])
            with pytest.raises(InputError, match="wheel_speeds must have shape"):
                platform.step(MotionRequest(np.zeros((2, 2))))
        # close() stopped the wheels.
        assert virtual._speeds.tolist() == [0.0, 0.0]


def test_virtual_placement_replaces_the_start_pose(robot):
    with KheperaPlatform(robot.port, pace=False, virtual_placement=True) as platform:
        assert platform.observe().placement.tolist() == [[-0.2625, 0.0, 0.0]]
        assert np.isnan(platform.step(MotionRequest.stop()).placement).all()
        # The nominal clock without pacing: steps times the control period.
        assert platform.step(MotionRequest.stop()).time == pytest.approx(0.1)


def test_start_pose_is_checked_and_used(robot):
    with pytest.raises(InputError, match="start_pose must be three finite numbers"):
        KheperaPlatform(robot.port, start_pose=[0.0, np.nan, 0.0])
    with KheperaPlatform(robot.port, start_pose=[0.1, -0.2, 3.0], pace=False) as platform:
        assert platform.observe().placement.tolist() == [[0.1, -0.2, 3.0]]


def test_pacing_holds_the_control_period(robot):
    with KheperaPlatform(robot.port, pace=True) as platform:
        start = platform.observe().time
        for _ in range(3):
            observation = platform.step(MotionRequest.stop())
        # A lower bound only: pacing sleeps at least the period between steps.
        assert observation.time - start >= 2 * platform.description.control_period


def _garble(answer):
    return answer[:3] + b"#" + answer[4:]


def _drop_comma(answer):
    last = answer.rfind(b",")
    return answer[:last] + answer[last + 1 :]


def _drop_cr(answer):
    return answer.replace(b"\r", b"")


def _truncate(answer):
    return answer[: len(answer) // 2]


def _silence(answer):
    return b""


def _other_answer(answer):
    return b"h,1,2\r\n"


def _reject(answer):
    return b"z,Protocol error\r\n"


def _twice(answer):
    return answer + answer


@pytest.mark.parametrize(
    ("fault", "kind"),
    [
        (_garble, "garbled"),
        (_drop_comma, "count"),
        (_truncate, "timeout"),
        (_silence, "timeout"),
        (_other_answer, "wrong-answer"),
        (_reject, "rejected"),
        (_twice, "garbled"),
    ],
)
def test_faults_are_detected_and_recovered(fault, kind):
    scripted = ScriptedPlatform()
    # Command 6 is the first read after B, T,2,B, T,2,U, D, G at start-up: N H T,2,N are 6, 7,
    # 8; the step's D is 9, its N 10, H 11, T,2,N 12. Corrupt the step's frame.
    faults = {12: fault}
    with FaultyKhepera(scripted, faults) as virtual:
        virtual.serve_in_thread()
        seen = []
        with KheperaPlatform(
            virtual.port, pace=False, spec=QUICK, on_failure=seen.append
        ) as platform:
            observation = platform.step(MotionRequest.stop())
            # Recovered: the frame returned is the one the robot shows now, whole.
            assert observation.scanline[0].tolist() == scripted.scanline(scripted.k).tolist()
            assert platform.link.stats.failures[kind] == 1
            assert [error.kind for error in seen] == [kind]


def _cr_only(answer):
    return answer.replace(b"\n", b"")


def _trailing_spaces(answer):
    return answer.replace(b"\r\n", b"  \r\n")


def _echo(answer):
    return b"T,2,N\r" + answer


@pytest.mark.parametrize("variant", [_drop_cr, _cr_only, _trailing_spaces, _echo])
def test_answers_that_are_the_robot_s_own_ways_are_no_failures(variant):
    scripted = ScriptedPlatform()
    faults = {n: variant for n in range(4, 14)} if variant is not _echo else {12: _echo}
    with FaultyKhepera(scripted, faults) as virtual:
        virtual.serve_in_thread()
        with KheperaPlatform(virtual.port, pace=False, spec=QUICK) as platform:
            observation = platform.step(MotionRequest.stop())
            assert observation.scanline[0].tolist() == scripted.scanline(scripted.k).tolist()
            assert platform.link.stats.n_failures == 0


@pytest.mark.parametrize(
    ("fault", "kind"),
    [(_garble, "garbled"), (_drop_comma, "count"), (_silence, "timeout"), (_reject, "rejected")],
)
def test_faults_raise_when_retries_run_out(fault, kind):
    with FaultyKhepera(ScriptedPlatform(), {2: fault}) as virtual:
        virtual.serve_in_thread()
        link = KheperaLink(virtual.port, spec=STRICT)
        assert link.query("N").tolist() == [0, 100, 200, 300, 400, 500, 600, 700]
        with pytest.raises(SerialLinkError) as caught:
            link.query("N")
        assert caught.value.kind == kind
        assert link.stats.last_error == str(caught.value)
        link.close()


def test_a_late_answer_is_not_taken_for_the_next():
    # The answer to command 3 comes only in front of the answer to command 4 (the retry).
    with FaultyKhepera(ScriptedPlatform(), {3: "late"}) as virtual:
        virtual.serve_in_thread()
        link = KheperaLink(virtual.port, spec=QUICK)
        link.query("T,2,N")
        link.query("D", (12, 12))
        assert link.query("H").tolist() == [60, 60]
        # timeout on the late one, then both answers at once: refused, then the fourth is good.
        assert dict(link.stats.failures) == {"timeout": 1, "garbled": 1}
        link.close()


def test_stray_bytes_before_a_command_are_discarded(robot):
    link = KheperaLink(robot.port, spec=QUICK)
    # Someone else's command answered behind the link's back.
    with raw_port(robot) as intruder:
        intruder.write(b"B\r")
        time.sleep(0.1)
    assert link.query("E").tolist() == [0, 0]
    link.close()


def test_unopenable_port():
    with pytest.raises(SerialLinkError, match="cannot open /nonexistent/tty") as caught:
        KheperaLink("/nonexistent/tty")
    assert caught.value.kind == "port"


def test_real_time_steps_on_the_wall_clock():
    scripted = ScriptedPlatform()
    with VirtualKhepera(scripted, real_time=True) as virtual:
        virtual.serve_in_thread()
        with raw_port(virtual) as port:
            assert ask(port, b"D,12,12\r") == b"d\r\n"
            time.sleep(0.3)
            # D does not step in real time; the clock does (lower bound: 0.3 s holds ≥ 2 steps).
            assert virtual.steps >= 2
            steps = virtual.steps
            pulses = int(ask(port, b"H\r").split(b",")[1])
            assert pulses >= 60 * (steps - 1)


def test_baud_rate_emulation_paces_answers():
    with VirtualKhepera(ScriptedPlatform(), baud_rate=9600) as virtual:
        virtual.serve_in_thread()
        with raw_port(virtual) as port:
            start = time.monotonic()
            line = ask(port, b"T,2,N\r")
            elapsed = time.monotonic() - start
    # A lower bound only: the line cannot be faster than 11 bits a character at 9600 baud.
    assert elapsed >= len(line) * 11 / 9600 * 0.95


def test_link_symlink(tmp_path):
    link = tmp_path / "khepera"
    with VirtualKhepera(ScriptedPlatform(), link=link) as virtual:
        assert link.is_symlink() and str(link.resolve()) == virtual.port
    assert not link.exists()
    taken = tmp_path / "file"
    taken.write_text("mine")
    with pytest.raises(InputError, match="exists and is not a symlink"):
        VirtualKhepera(ScriptedPlatform(), link=taken)
    assert taken.read_text() == "mine"


def test_virtual_refuses_unknown_baud_rate():
    with pytest.raises(InputError, match="baud rate must be one of"):
        VirtualKhepera(ScriptedPlatform(), baud_rate=1234)


def test_close_stops_best_effort_when_the_robot_end_is_gone():
    # A virtual robot that ended its match has closed its end of the pty: the stop command's
    # answer then fails with an OSError (EIO) or a time-out, which close() swallows.
    with VirtualKhepera(ScriptedPlatform()) as virtual:
        virtual.serve_in_thread()
        platform = KheperaPlatform(virtual.port, pace=False)
    platform.close()
    assert not platform.link._port.is_open


class SlowCamera(VirtualKhepera):
    """A virtual Khepera whose camera takes 400 ms to answer an image read."""

    def answer(self, line):
        if line.startswith(b"T,2,N"):
            time.sleep(0.4)
        return super().answer(line)


def test_a_slow_camera_costs_time_not_failures():
    scripted = ScriptedPlatform()
    with SlowCamera(scripted) as virtual:
        virtual.serve_in_thread()
        # At 38400 baud a frame's time-out (0.38 s) is shorter than the camera's 400 ms.
        with KheperaPlatform(virtual.port, baud_rate=38400, pace=False) as platform:
            for _ in range(3):
                observation = platform.step(MotionRequest.stop())
            assert observation.scanline[0].tolist() == scripted.scanline(scripted.k).tolist()
            stats = platform.link.stats
            assert stats.n_failures == 0
            # One T,2,N a frame (the first at connecting): none sent again, none queued.
            assert stats.sent["T,2,N"] == 4
            # The first came after its time-out and was taken; the next had time enough.
            assert stats.late == 1


def test_robot_presets():
    from linescan.platform.khepera.config import ROBOTS, robot_spec

    assert set(ROBOTS) == {"khepera1", "khepera2"}
    assert robot_spec("khepera1") == DEFAULT_KHEPERA
    two = robot_spec("khepera2").units
    assert two.pulse_length == pytest.approx(0.08e-3)
    assert two.speed_unit == pytest.approx(0.008)
    assert two.counter_limit == 2**31
    with pytest.raises(InputError, match="unknown robot 'khepera3'"):
        robot_spec("khepera3")


def test_a_mute_line_says_what_to_change():
    # A robot that never answers: a wrong baud rate looks like this.
    with VirtualKhepera(ScriptedPlatform()) as virtual:
        with pytest.raises(SerialLinkError) as caught:
            KheperaPlatform(virtual.port, spec=STRICT)
    message = str(caught.value)
    assert "at 9600 baud" in message and "--baud" in message and "mode switch" in message
    assert "\n" not in message
