"""``linescan drive`` and :func:`drive` against the virtual Khepera (scripted world) on a pty."""

from __future__ import annotations

import json

import numpy as np
import pytest

from linescan.behaviour import BEHAVIOURS
from linescan.behaviour.player import Player
from linescan.cli import main
from linescan.control.drive import drive
from linescan.data import paper_train
from linescan.data.drive_log import LOG_ARRAYS, DriveLog, load_drive_log
from linescan.data.io import load_scanlines_csv
from linescan.errors import DataFileError, InputError
from linescan.perception import make_recogniser
from linescan.platform.khepera.client import KheperaPlatform, speeds_to_units
from scripted_platform import ScriptedPlatform, served


@pytest.fixture
def world():
    scripted = ScriptedPlatform()
    with served(scripted) as virtual:
        yield scripted, virtual


@pytest.fixture(scope="module")
def recogniser():
    train = paper_train(0)
    return make_recogniser("threshold").fit(train.scanlines, train.labels)


def test_drive_logs_every_step_and_commands_reach_the_robot(world, recogniser, tmp_path):
    scripted, virtual = world
    with KheperaPlatform(virtual.port, pace=False) as platform:
        player = Player(platform.description, platform.pitch)
        log = drive(platform, player, recogniser, steps=30, meta={"port": virtual.port})
    assert len(log) == 30
    arrays = log.arrays()
    # The virtual robot steps once per D after the first frame: the 30 steps, the stop at close.
    assert len(scripted.requests) == 31
    assert scripted.requests[-1].tolist() == [[0.0, 0.0]]
    sent = np.array([r[0] for r in scripted.requests[:30]])
    units = speeds_to_units(arrays["wheel_speeds"])
    assert sent == pytest.approx(units * (1e-3 / 12) / 0.010)
    # Each logged frame is the one the robot showed before that step's command.
    assert arrays["scanlines"].tolist() == [scripted.scanline(k).tolist() for k in range(30)]
    assert np.isfinite(arrays["placement"][0]).all() and np.isnan(arrays["placement"][1:]).all()
    assert arrays["pose"][0].tolist() == [-0.2625, 0.0, 0.0]
    csv_path = log.save(tmp_path / "run.npz")
    loaded, meta = load_drive_log(tmp_path / "run.npz")
    assert set(loaded) == set(LOG_ARRAYS)
    assert meta["format"] == "linescan-drive-log/1" and meta["port"] == virtual.port
    assert meta["behaviours"] == list(BEHAVIOURS)
    assert load_scanlines_csv(csv_path).tolist() == arrays["scanlines"].tolist()
    assert "drove 30 steps" in log.summary()


def _drive_cli(virtual, *options: str) -> int:
    """``linescan drive`` of the threshold method on the virtual robot, unpaced and quiet."""
    return main(
        ["drive", "--port", virtual.port, "--no-pace", "--method", "threshold", "-q", *options]
    )


def test_drive_cli(world, tmp_path, capsys):
    _, virtual = world
    out = tmp_path / "run.npz"
    start = ["--start-pose", "-0.3,0.1,0"]
    assert _drive_cli(virtual, "--duration", "1", "--log", str(out), *start) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("drove 20 steps")
    assert f"wrote {out} and {out.with_suffix('.csv')}" in printed
    arrays, meta = load_drive_log(out)
    assert arrays["placement"][0].tolist() == [-0.3, 0.1, 0.0]
    assert meta["method"] == "threshold" and meta["baud_rate"] == 9600
    assert meta["robot"] == "khepera1" and meta["robot_version"] == ["0.1", "5.01"]
    # predict reads the frames the drive saw.
    assert main(["predict", str(out.with_suffix(".csv")), "--method", "threshold"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 20


def test_drive_video(world, tmp_path, capsys):
    from linescan.figures.drive import drive_trace

    _, virtual = world
    video = tmp_path / "drive.gif"
    log = tmp_path / "run.npz"
    assert _drive_cli(virtual, "--steps", "12", "--video", str(video), "--log", str(log)) == 0
    assert f"wrote {video}: " in capsys.readouterr().out
    assert video.read_bytes()[:6] == b"GIF89a"
    arrays, meta = load_drive_log(log)
    trace = drive_trace(arrays, meta)
    assert trace.robot_pose.shape == (12, 1, 3) and np.isnan(trace.ball_xy).all()
    assert set(trace.behaviour[:, 0]) <= set(BEHAVIOURS)
    without = {k: v for k, v in arrays.items() if k != "labels"}
    with pytest.raises(InputError, match="has no labels"):
        drive_trace(without, meta)
    assert main(["drive", "--port", virtual.port, "--video", str(tmp_path / "d.png")]) == 2
    assert "--video must end in .gif or .mp4" in capsys.readouterr().err


def test_drive_refuses(world, recogniser, tmp_path, capsys):
    _, virtual = world
    assert main(["drive", "--port", virtual.port, "--log", str(tmp_path / "x.csv")]) == 2
    assert "--log must end in .npz" in capsys.readouterr().err
    model = tmp_path / "m.npz"
    model.write_text("x")
    assert main(["drive", "--port", virtual.port, "--log", str(model), "--model", str(model)]) == 2
    assert "is one of the command's inputs" in capsys.readouterr().err
    assert main(["drive", "--port", virtual.port, "--steps", "0"]) == 2
    assert "--steps must be an integer ≥ 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["drive", "--port", virtual.port, "--start-pose", "1,2"])
    with KheperaPlatform(virtual.port, pace=False) as platform:
        player = Player(platform.description, platform.pitch)
        with pytest.raises(InputError, match="give steps or duration"):
            drive(platform, player, recogniser)
    with pytest.raises(InputError, match="drive runs one robot"):
        drive(ScriptedPlatform(2), player, recogniser, steps=1)
    with pytest.raises(InputError, match="logged no step"):
        DriveLog().save(tmp_path / "empty.npz")
    with pytest.raises(InputError, match=r"is an \.npz file"):
        DriveLog().save(tmp_path / "empty.txt")


def _write(path, meta, **arrays):
    np.savez(path, meta=np.asarray(json.dumps(meta)), **arrays)


def test_load_drive_log_refuses_bad_files(world, recogniser, tmp_path):
    with pytest.raises(DataFileError, match="does not exist"):
        load_drive_log(tmp_path / "none.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(DataFileError, match=r"is not a readable \.npz drive log"):
        load_drive_log(tmp_path / "text.npz")
    np.savez(tmp_path / "nometa.npz", time=np.zeros(2))
    with pytest.raises(DataFileError, match="has no JSON meta"):
        load_drive_log(tmp_path / "nometa.npz")
    _write(tmp_path / "other.npz", {"format": "something"}, time=np.zeros(2))
    with pytest.raises(DataFileError, match="is not a drive log"):
        load_drive_log(tmp_path / "other.npz")
    _, virtual = world
    with KheperaPlatform(virtual.port, pace=False) as platform:
        log = drive(platform, Player(platform.description, platform.pitch), recogniser, steps=3)
    log.save(tmp_path / "good.npz")
    good, meta = load_drive_log(tmp_path / "good.npz")
    extra = dict(good, secret=np.zeros(3))
    _write(tmp_path / "extra.npz", meta, **extra)
    with pytest.raises(DataFileError, match=r"unknown arrays \['secret'\]"):
        load_drive_log(tmp_path / "extra.npz")
    short = dict(good, pose=good["pose"][:2])
    _write(tmp_path / "short.npz", meta, **short)
    with pytest.raises(DataFileError, match=r"pose has shape \(2, 3\), expected \(3, 3\)"):
        load_drive_log(tmp_path / "short.npz")
    wrong = dict(good, time=good["time"].astype(str))
    _write(tmp_path / "wrong.npz", meta, **wrong)
    with pytest.raises(DataFileError, match="time has dtype"):
        load_drive_log(tmp_path / "wrong.npz")


def test_a_tsl1401_drive_writes_a_log_that_loads(tmp_path):
    """Any camera end to end: a 128-pixel robot's log keeps its pixels and reloads."""
    from linescan.cameras import TSL1401
    from linescan.platform.simulated import SimulatedPlatform
    from linescan.world import DEFAULT_WORLD, world_with_camera

    world = world_with_camera(TSL1401, DEFAULT_WORLD)
    platform = SimulatedPlatform(1, 1, seed=3, world=world)
    train = paper_train(0, world=world)
    fuzzy = make_recogniser("fuzzy-v2").fit(train.scanlines, train.labels, camera=train.camera)
    log = drive(platform, Player(platform.description, platform.pitch), fuzzy, steps=12)
    log.save(tmp_path / "tsl.npz")
    arrays, meta = load_drive_log(tmp_path / "tsl.npz")
    assert arrays["scanlines"].shape == (12, 128)
    assert arrays["labels"].shape == (12, 128)
    assert meta["behaviours"] == list(BEHAVIOURS)
    # The CSV records its camera, so ``linescan predict tsl.csv`` reads it as the TSL1401's.
    assert load_scanlines_csv(tmp_path / "tsl.csv").shape == (12, 128)


def test_load_drive_log_refuses_pixel_rows_no_camera_has(tmp_path):
    arrays = {
        "time": np.zeros(2),
        "scanlines": np.zeros((2, 0), dtype=np.uint8),
        "proximity": np.zeros((2, 8), dtype=np.int16),
        "encoders": np.zeros((2, 2), dtype=np.int64),
        "placement": np.zeros((2, 3)),
        "ball_seen": np.zeros(2, dtype=bool),
        "ball_centre": np.zeros(2),
        "behaviour": np.zeros(2, dtype=np.int64),
        "pose": np.zeros((2, 3)),
        "wheel_speeds": np.zeros((2, 2)),
    }
    _write(tmp_path / "none.npz", {"format": "linescan-drive-log/1"}, **arrays)
    with pytest.raises(
        DataFileError, match=r"scanlines has shape \(2, 0\), expected \(N, 1\.\.4096"
    ):
        load_drive_log(tmp_path / "none.npz")


def test_sigterm_ends_a_drive_and_keeps_its_log(robot, tmp_path):
    import time

    from processes import ended_by_sigterm, linescan_process

    log = tmp_path / "run.npz"
    argv = ("drive", "--port", robot.port, "--no-pace", "--steps", "60000", "--log", str(log))
    with linescan_process(*argv, "-q") as driver:
        deadline = time.monotonic() + 60
        while robot.scans < 5 and time.monotonic() < deadline:
            time.sleep(0.05)
        printed = ended_by_sigterm(driver)
    assert "(stopped by Ctrl-C)" in printed
    arrays, meta = load_drive_log(log)
    assert meta["interrupted"] is True and len(arrays["time"]) >= 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.npz"]
