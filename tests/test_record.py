"""``linescan record`` and :func:`record_scanlines` against the virtual Khepera on a pty."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest

from linescan.cameras import TSL1401
from linescan.cli import main
from linescan.data.io import load_frames, load_scanlines_csv
from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.platform.khepera.link import KheperaLink
from linescan.platform.khepera.recording import record_scanlines
from linescan.platform.khepera.virtual import VirtualKhepera, VirtualSpec
from scripted_platform import ScriptedPlatform
from test_khepera_serial import FaultyKhepera

STRICT = replace(DEFAULT_KHEPERA, link=replace(DEFAULT_KHEPERA.link, retries=0, answer_timeout=0.1))


def expected_frames(first, count):
    scripted = ScriptedPlatform()
    return np.stack([scripted.scanline(k) for k in range(first, first + count)])


def test_record_cli_writes_every_frame(robot, tmp_path, capsys):
    out = tmp_path / "frames.csv"
    assert main(["record", "--port", robot.port, "--out", str(out), "--frames", "25", "-q"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith(f"wrote {out}: 25 frames in ")
    assert "0 link failures recovered" in printed
    # Each T,2,N is one step of the virtual robot: frames 1..25, none skipped or repeated.
    frames = load_frames(out)
    assert frames.scanlines.tolist() == expected_frames(1, 25).tolist()
    assert out.read_text().startswith("# linescan record: K213 frames (T,2,N) from ")
    # predict reads it.
    assert main(["predict", str(out), "--method", "threshold"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 25


class BrightScripted(ScriptedPlatform):
    """Grey levels of three digits only, so that every frame has the longest answer."""

    def scanline(self, k):
        return (200 + super().scanline(k) % 56).astype(np.uint8)


def test_a_tsl1401_robot_records_frames_that_read_back_with_their_camera(tmp_path, capsys):
    out = tmp_path / "tsl1401.csv"
    # At the line's speed, 256 characters at a time, a 519-character frame arrives in pieces
    # and the first 512 have no line end: longer than any K213 answer, yet not garbled.
    pieces = VirtualSpec(write_chunk=256)
    scripted = BrightScripted(camera=TSL1401)
    with VirtualKhepera(scripted, baud_rate=115200, virtual=pieces) as virtual:
        virtual.serve_in_thread()
        with KheperaLink(virtual.port, spec=DEFAULT_KHEPERA.with_camera(TSL1401)) as link:
            summary = record_scanlines(link, out, n_frames=4)
    assert summary.n_frames == 4 and summary.failures == 0
    text = out.read_text()
    assert text.startswith("# linescan record: TSL1401 frames (T,2,N) from ")
    frames = load_frames(out)
    assert frames.camera == TSL1401
    assert frames.scanlines.tolist() == [scripted.scanline(k).tolist() for k in range(1, 5)]
    assert len(text.splitlines()[-1]) == 128 * 4 - 1
    # predict reads it with its camera.
    assert main(["predict", str(out), "--method", "threshold"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 4


def test_a_k213_recording_records_no_camera(robot, tmp_path):
    with KheperaLink(robot.port) as link:
        record_scanlines(link, tmp_path / "k213.csv", n_frames=1)
    assert "camera" not in (tmp_path / "k213.csv").read_text()


def test_ctrl_c_keeps_the_frames_read(robot, tmp_path):
    out = tmp_path / "frames.csv"

    def interrupt_at_seven(scanline, index):
        if index == 6:
            raise KeyboardInterrupt

    with KheperaLink(robot.port) as link:
        summary = record_scanlines(link, out, on_frame=interrupt_at_seven)
    assert summary.interrupted and summary.n_frames == 7
    assert load_scanlines_csv(out).tolist() == expected_frames(1, 7).tolist()
    assert [p.name for p in tmp_path.iterdir()] == ["frames.csv"]


def test_duration_ends_a_recording(robot, tmp_path):
    with KheperaLink(robot.port) as link:
        summary = record_scanlines(link, tmp_path / "f.csv", duration=0.2)
    assert not summary.interrupted and summary.n_frames >= 1
    assert summary.frame_rate > 0


def test_link_failure_saves_frames_then_raises(tmp_path):
    out = tmp_path / "frames.csv"
    # B, T,2,B and T,2,U, then three frames, then silence.
    silent = {n: (lambda answer: b"") for n in range(7, 100)}
    with FaultyKhepera(ScriptedPlatform(), silent) as virtual:
        virtual.serve_in_thread()
        with KheperaLink(virtual.port, spec=STRICT) as link:
            with pytest.raises(
                SerialLinkError, match=r"the 3 frames read are in .*frames\.csv"
            ) as caught:
                record_scanlines(link, out)
    assert caught.value.kind == "timeout"
    assert load_scanlines_csv(out).shape == (3, 64)


def test_failure_before_any_frame_leaves_the_target_alone(tmp_path):
    out = tmp_path / "frames.csv"
    out.write_text("old\n")
    # B unanswered at the link's rate and at each rate tried after it (one attempt each).
    silent = {n: lambda answer: b"" for n in range(1, 6)}
    with FaultyKhepera(ScriptedPlatform(), silent) as virtual:
        virtual.serve_in_thread()
        with KheperaLink(virtual.port, spec=STRICT) as link:
            with pytest.raises(
                SerialLinkError, match=r"no frame was read, so .*frames\.csv was not written"
            ):
                record_scanlines(link, out)
    assert out.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["frames.csv"]


def test_record_refuses_bad_arguments(robot, tmp_path, capsys):
    assert main(["record", "--port", robot.port, "--out", str(tmp_path / "f.npz"), "-q"]) == 2
    assert "--out must end in .csv" in capsys.readouterr().err
    assert main(["record", "--port", robot.port, "--out", str(tmp_path / "f.csv"), "-n", "0"]) == 2
    assert "--frames must be an integer ≥ 1" in capsys.readouterr().err
    model = tmp_path / "m.csv"
    model.write_text("x")
    assert main(["record", "--port", robot.port, "--out", str(model), "--model", str(model)]) == 2
    assert "is one of the command's inputs" in capsys.readouterr().err
    assert (
        main(["record", "--port", robot.port, "--out", str(tmp_path / "f.csv"), "--timeout", "0"])
        == 2
    )
    assert "answer timeout must be > 0" in capsys.readouterr().err
    assert main(["record", "--port", "/nonexistent/tty", "--out", str(tmp_path / "f.csv")]) == 2
    assert "cannot open /nonexistent/tty" in capsys.readouterr().err
    with KheperaLink(robot.port) as link, pytest.raises(InputError, match="is the port being read"):
        record_scanlines(link, robot.port)


def test_raw_k213_answers_are_read_as_frames(tmp_path):
    frames = expected_frames(3, 2)
    lines = ["t,2,n," + ",".join(map(str, row)) + "\r" for row in frames.tolist()]
    path = tmp_path / "terminal.csv"
    path.write_text("\n".join(lines) + "\n")
    assert load_scanlines_csv(path).tolist() == frames.tolist()


def test_live_view_draws_in_a_terminal(monkeypatch, capsys):
    from linescan.figures.live_view import ScanlineView

    monkeypatch.setattr("sys.stderr.isatty", lambda: True, raising=False)
    view = ScanlineView("K213 on test")
    assert view.enabled
    with view:
        labels = np.zeros(64, dtype=np.int8)
        labels[10:20] = 1
        view.update(expected_frames(1, 1)[0], labels, "frame 1  status line")
    import re

    drawn = re.sub(r"\x1b\[[0-9;?]*[a-zA-Z]", "", capsys.readouterr().err)
    assert "K213 on test" in drawn and "frame 1  status line" in drawn
    assert "█" * 64 in drawn
    assert "o" * 10 + "*" * 10 + "o" * 44 in drawn
    quiet = ScanlineView("x", quiet=True)
    assert not quiet.enabled
    with quiet:
        quiet.update(expected_frames(1, 1)[0], None, "nothing")
    assert capsys.readouterr().err == ""


def test_sigterm_ends_a_recording_and_keeps_its_frames(robot, tmp_path):
    from processes import ended_by_sigterm, linescan_process

    out = tmp_path / "frames.csv"
    with linescan_process("record", "--port", robot.port, "--out", str(out), "-q") as recorder:
        deadline = time.monotonic() + 30
        while robot.scans < 5 and time.monotonic() < deadline:
            time.sleep(0.05)
        printed = ended_by_sigterm(recorder)
    assert "(stopped by Ctrl-C)" in printed
    assert len(load_scanlines_csv(out)) >= 5
    assert [p.name for p in tmp_path.iterdir()] == ["frames.csv"]


def test_a_terminal_display_is_opened_and_closed_only_in_a_terminal(monkeypatch):
    from linescan.progress import TerminalDisplay

    events = []

    class Fake:
        def __enter__(self):
            events.append("enter")

        def __exit__(self, *exc):
            events.append("exit")

    class Shown(TerminalDisplay):
        def open(self, console):
            assert console.stderr
            return Fake()

    monkeypatch.setattr("sys.stderr.isatty", lambda: True, raising=False)
    with Shown() as shown:
        assert isinstance(shown.display, Fake)
    assert events == ["enter", "exit"] and shown.display is None
    with Shown(quiet=True) as quiet:
        assert quiet.display is None
    assert events == ["enter", "exit"]


@pytest.mark.parametrize(
    ("read", "command", "reduce"),
    [
        ("half", "T,2,S", lambda frames: frames[:, ::2]),
        ("quarter", "T,2,T", lambda frames: frames[:, ::4]),
        ("nibble", "T,2,M", lambda frames: frames >> 4),
    ],
)
def test_reduced_reads_record_their_camera(read, command, reduce, robot, tmp_path, capsys):
    from linescan.platform.khepera.protocol import read_camera

    out = tmp_path / f"{read}.csv"
    argv = ["record", "--port", robot.port, "--out", str(out), "-n", "6", "--read", read, "-q"]
    assert main(argv) == 0
    assert "6 frames" in capsys.readouterr().out
    frames = load_frames(out)
    camera = read_camera(DEFAULT_KHEPERA.sensors.camera, read)
    assert frames.camera == camera
    assert frames.scanlines.tolist() == reduce(expected_frames(1, 6)).tolist()
    # Each frame one reduced read, a step of the virtual robot, none asked twice.
    assert robot.steps == 6
    text = out.read_text()
    assert text.startswith(f"# linescan record: {camera.name.upper()} frames ({command}) from ")
    # predict reads it with its camera.
    assert main(["predict", str(out), "--method", "threshold"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 6


def test_reduced_cameras():
    from linescan.cameras import K213
    from linescan.platform.khepera.protocol import read_camera, read_pixels

    assert read_camera(K213, "full") is K213
    half, quarter, nibble = (read_camera(K213, r) for r in ("half", "quarter", "nibble"))
    assert (half.n_pixels, half.grey_levels, half.fov, half.name) == (
        32,
        256,
        K213.fov,
        "k213-half",
    )
    assert (quarter.n_pixels, quarter.name) == (16, "k213-quarter")
    assert (nibble.n_pixels, nibble.grey_levels, nibble.name) == (64, 16, "k213-4bit")
    assert read_pixels("nibble", np.array([0x12, 0xF0])).tolist() == [1, 2, 15, 0]
    assert read_pixels("half", np.array([7, 200])).tolist() == [7, 200]
    with pytest.raises(InputError, match="unknown image read 'double'"):
        read_camera(K213, "double")
