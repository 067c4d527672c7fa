"""``KheperaPlatform``, ``linescan record`` and ``linescan drive`` against a robot written from
the documentation (:mod:`fake_khepera`), in each of the ways a real robot on a real line behaves.

Every variant either works, with zero link failures and one command a frame, or gives one line
that says what to change; both are pinned here. The variants that are answered by silence get
quick time-outs (``--timeout 0.05``) so that the file stays quick: the messages do not depend
on them.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from fake_khepera import VARIANTS, FakeKhepera, Variant
from linescan.cli import main
from linescan.data.drive_log import load_drive_log
from linescan.data.io import load_frames, load_scanlines_csv
from linescan.errors import SerialLinkError
from linescan.platform.khepera.client import KheperaPlatform
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.representations.robot import MotionRequest

#: The variants that work, with the version each answers ``B``.
WORKS = {
    "documented": ("5.02", "5.01"),
    "banner": ("5.02", "5.01"),
    "lf": ("5.02", "5.01"),
    "echo": ("5.02", "5.01"),
    "spaces": ("5.02", "5.01"),
    "version-5.02C": ("5.02C", "5.01"),
    "version-kiks": ("2.2.0", "2.2.0"),
    "slow-camera": ("5.02", "5.01"),
    "baud-38400": ("5.02", "5.01"),
}

#: What the others say (after ``serial link (kind): ``), in one line.
SAYS = {
    "mute": "no Khepera answers B on {port} at 9600 baud (timeout), nor at 38400, 19200, 57600, "
    "115200: give the robot's rate with --baud and check its mode switch is on a "
    "serial-protocol mode of that rate",
    "no-k213-refused": "no K213 camera on {port}: the robot refuses T,2,B (is the turret seated, "
    "and the robot switched on with it?)",
    "no-k213-silent": "no K213 camera on {port}: nothing answers T,2,B (is the turret seated, "
    "and the robot switched on with it?)",
}

#: The note of the robot found at another rate than the one asked for.
FOUND = (
    "no answer on {port} at 9600 baud, but at 38400: the link runs at 38400 baud (give --baud "
    "38400 to start there)"
)

#: Variants that wait on silence at some point.
SILENT = ("mute", "no-k213-silent", "baud-38400")
QUICK = DEFAULT_KHEPERA.with_answer_timeout(0.05)


def test_every_variant_is_pinned():
    assert set(WORKS) | set(SAYS) == set(VARIANTS)


def quick(name):
    return QUICK if name in SILENT else DEFAULT_KHEPERA


def timeout_option(name):
    return ["--timeout", "0.05"] if name in SILENT else []


def notes_for(name, port, command=None):
    if name != "baud-38400":
        return []
    found = FOUND.format(port=port)
    return [found if command is None else f"linescan {command}: {found}"]


@pytest.mark.parametrize("name", WORKS)
def test_the_platform_works(name):
    notes = []
    with FakeKhepera(name) as robot:
        with KheperaPlatform(robot.port, pace=False, spec=quick(name), on_note=notes.append) as p:
            for _ in range(3):
                observation = p.step(MotionRequest(np.array([[0.1, 0.1]])))
            assert observation.scanline[0].tolist() == robot.images[-1]
            assert p.version == WORKS[name]
            assert p.link.stats.n_failures == 0
            # One T,2,N a frame: at connecting and each step.
            assert robot.heard["T,2,N"] == 4 and p.link.stats.sent["T,2,N"] == 4
            assert robot.heard["D"] == 4
            # The wheels went forward: the counters count up.
            assert observation.encoders[0].min() > 0
            assert p.timing.baud_rate == (38400 if name == "baud-38400" else 9600)
        assert notes == notes_for(name, robot.port)
        if name == "banner":
            assert p.link.stats.text_lines == 2


@pytest.mark.parametrize("name", WORKS)
def test_record_works(name, tmp_path, capsys):
    out = tmp_path / "frames.csv"
    with FakeKhepera(name) as robot:
        argv = ["record", "--port", robot.port, "--out", str(out), "--frames", "4", "-q"]
        assert main(argv + timeout_option(name)) == 0
        captured = capsys.readouterr()
        # Every frame the robot answered, in order, each asked once.
        assert load_scanlines_csv(out).tolist() == robot.images
        assert robot.heard["T,2,N"] == 4
    assert captured.out.startswith(f"wrote {out}: 4 frames in ")
    assert "; 0 link failures recovered" in captured.out
    assert captured.err.splitlines() == notes_for(name, robot.port, "record")
    rate = 38400 if name == "baud-38400" else 9600
    assert f"({'khepera1'}) at {rate} baud" in out.read_text().splitlines()[0]


@pytest.mark.parametrize("name", WORKS)
def test_drive_works(name, tmp_path, capsys):
    log = tmp_path / "run.npz"
    with FakeKhepera(name) as robot:
        argv = ["drive", "--port", robot.port, "--steps", "3", "--no-pace", "-q"]
        argv += ["--method", "threshold", "--log", str(log), *timeout_option(name)]
        assert main(argv) == 0
        captured = capsys.readouterr()
        # Connecting and three steps: one frame each; the stops at connecting and closing.
        assert robot.heard["T,2,N"] == 4 and robot.heard["D"] == 5
    assert captured.out.startswith("drove 3 steps ")
    assert "; link failures recovered 0" in captured.out
    assert captured.err.splitlines() == notes_for(name, robot.port, "drive")
    arrays, meta = load_drive_log(log)
    assert arrays["scanlines"].tolist() == robot.images[:3]
    assert meta["robot_version"] == list(WORKS[name]) and meta["link_failures"] == {}
    assert meta["baud_rate"] == (38400 if name == "baud-38400" else 9600)


def pinned(name, port, kind="\\w+"):
    return f"serial link \\({kind}\\): " + re.escape(SAYS[name].format(port=port))


@pytest.mark.parametrize("name", SAYS)
def test_the_platform_says_what_to_change(name):
    with FakeKhepera(name) as robot:
        with pytest.raises(SerialLinkError) as caught:
            KheperaPlatform(robot.port, spec=quick(name))
    assert re.fullmatch(pinned(name, robot.port), str(caught.value))


@pytest.mark.parametrize("name", SAYS)
def test_record_says_what_to_change(name, tmp_path, capsys):
    out = tmp_path / "frames.csv"
    with FakeKhepera(name) as robot:
        argv = ["record", "--port", robot.port, "--out", str(out), "--frames", "4", "-q"]
        assert main(argv + timeout_option(name)) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.splitlines()) == 1
    assert re.match("linescan record: error: " + pinned(name, robot.port), captured.err)
    assert not out.exists()


@pytest.mark.parametrize("name", SAYS)
def test_drive_says_what_to_change(name, tmp_path, capsys):
    with FakeKhepera(name) as robot:
        argv = ["drive", "--port", robot.port, "--steps", "3", "--no-pace", "-q"]
        argv += ["--method", "threshold", "--log", str(tmp_path / "run.npz")]
        assert main(argv + timeout_option(name)) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert re.fullmatch("linescan drive: error: " + pinned(name, robot.port) + "\n", captured.err)
    assert not (tmp_path / "run.npz").exists()


def b_rates(robot):
    return [rate for key, rate in robot.rates if key == "B"]


def test_the_rates_are_tried_in_the_documented_order():
    # A robot at 57600: the asked rate with its retries, then 38400, 19200, 57600 once each.
    notes = []
    with FakeKhepera(Variant(baud=57600)) as robot:
        with KheperaPlatform(robot.port, pace=False, spec=QUICK, on_note=notes.append) as p:
            assert p.timing.baud_rate == 57600 and p.link.stats.n_failures == 0
            assert p.step(MotionRequest.stop()).scanline[0].tolist() == robot.images[-1]
        assert b_rates(robot) == [9600] * 4 + [38400, 19200, 57600]
        assert set(rate for _, rate in robot.rates[len(b_rates(robot)) :]) == {57600}
    assert notes == [
        f"no answer on {robot.port} at 9600 baud, but at 57600: the link runs at 57600 baud "
        "(give --baud 57600 to start there)"
    ]
    # Asked for 38400, a robot at 9600 is found last; the rate asked for is not tried twice.
    with FakeKhepera(Variant(baud=9600)) as robot:
        with KheperaPlatform(robot.port, baud_rate=38400, pace=False, spec=QUICK) as p:
            assert p.timing.baud_rate == 9600
        assert b_rates(robot) == [38400] * 4 + [19200, 57600, 115200, 9600]


def test_a_mute_robot_leaves_the_link_at_the_rate_asked_for():
    from linescan.platform.khepera.link import KheperaLink

    with FakeKhepera("mute") as robot, KheperaLink(robot.port, spec=QUICK) as link:
        with pytest.raises(SerialLinkError):
            link.hello()
        assert link.timing.baud_rate == 9600
        assert b_rates(robot) == [9600] * 4 + [38400, 19200, 57600, 115200]


@pytest.mark.parametrize(
    ("read", "command", "reduce"),
    [
        ("half", "T,2,S", lambda v: v[::2]),
        ("quarter", "T,2,T", lambda v: v[::4]),
        ("nibble", "T,2,M", lambda v: [x >> 4 for x in v]),
    ],
)
def test_record_reads_the_reduced_images_as_documented(read, command, reduce, tmp_path, capsys):
    out = tmp_path / "frames.csv"
    with FakeKhepera("documented") as robot:
        argv = ["record", "--port", robot.port, "--out", str(out), "-n", "3", "--read", read]
        assert main([*argv, "-q"]) == 0
        assert robot.heard[command] == 3 and robot.heard["T,2,N"] == 0
    assert "; 0 link failures recovered" in capsys.readouterr().out
    frames = load_frames(out)
    assert frames.scanlines.tolist() == [reduce(v) for v in robot.images]
    assert frames.camera.n_pixels == len(reduce(list(range(64))))
