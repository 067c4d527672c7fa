"""``linescan serve-serial``: the simulator behind the virtual Khepera, driven over the pty."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

from linescan.behaviour.player import Player
from linescan.cli import main
from linescan.data import load_frames, paper_train
from linescan.errors import InputError
from linescan.figures.match import write_match_video
from linescan.perception import make_recogniser
from linescan.platform.khepera.client import KheperaPlatform
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.virtual_match import VirtualMatch
from linescan.representations.robot import MotionRequest


@pytest.fixture(scope="module")
def recogniser():
    train = paper_train(0)
    return make_recogniser("threshold").fit(train.scanlines, train.labels)


def serve(match, duration=None):
    thread = threading.Thread(target=match.serve, args=(duration,), daemon=True)
    thread.start()
    return thread


def test_the_client_sees_the_simulator(recogniser):
    with VirtualMatch(seed=3) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False, virtual_placement=True) as platform:
            first = platform.observe()
            # The connection's D,0,0 is no step: the first frame is the kick-off's.
            start = match.recorder.arrays()["robot_pose"][0, 0]
            assert first.placement[0] == pytest.approx(start, abs=1e-9)
            simulated = match.platform.observe()
            assert first.scanline.tolist() == simulated.scanline.tolist()
            assert first.encoders.tolist() == simulated.encoders.tolist()
            assert first.proximity.tolist() == simulated.proximity.tolist()
            for _ in range(10):
                observation = platform.step(MotionRequest(np.array([[0.2, 0.2]])))
            assert observation.scanline.tolist() == match.platform.observe().scanline.tolist()
            assert observation.encoders[0, 0] > 0
    assert match.virtual.steps == 11  # ten steps and the stop at close


def test_a_match_that_keeps_no_truth_grows_nothing():
    with VirtualMatch(seed=3, keep_truth=False) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False) as platform:
            for _ in range(5):
                platform.step(MotionRequest.stop())
        assert match.recorder is None
        with pytest.raises(InputError, match="keeps no truth"):
            match.trace()


def test_same_bytes_as_the_simulator_run_directly(recogniser):
    # The client's frames over the pty are the simulator's, byte for byte, for the same
    # (quantised) commands: nothing is lost or changed on the way.
    speeds = np.array([[0.125, 0.0833333333]])
    direct = SimulatedPlatform(1, 1, seed=5)
    expected = [direct.step(MotionRequest(speeds)).scanline for _ in range(15)]
    with VirtualMatch(seed=5) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False) as platform:
            got = [platform.step(MotionRequest(speeds)).scanline for _ in range(15)]
    assert np.array_equal(np.stack(got), np.stack(expected))


def test_opponents(recogniser):
    with pytest.raises(InputError, match="opponent must be one of none, still, behaviours"):
        VirtualMatch(opponent="nobody")
    with pytest.raises(InputError, match="needs a recogniser"):
        VirtualMatch(opponent="behaviours")
    with VirtualMatch(seed=1, opponent="behaviours", recogniser=recogniser) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False) as platform:
            for _ in range(20):
                platform.step(MotionRequest.stop())
        moved = match.recorder.arrays()["robot_pose"][:, 1]
        # Our robot stood still; the opponent played.
        assert np.ptp(moved[:, :2], axis=0).max() > 0.01
        assert match.platform.n_robots == 2


def test_duration_ends_the_match_and_truth_is_written(recogniser, tmp_path, capsys):
    truth = tmp_path / "truth.npz"
    with VirtualMatch(seed=2) as match:
        thread = serve(match, duration=0.5)
        with KheperaPlatform(match.port, pace=False) as platform:
            player = Player(platform.description, platform.pitch)
            observation = platform.observe()
            # Ten steps reach 0.5 s and end the match.
            for _ in range(10):
                request = player.step(observation, recogniser.predict(observation.scanline))
                observation = platform.step(request)
            # The last state is still read; the stop that close() sends would step: it ends it.
            assert thread.is_alive()
        thread.join(timeout=5)
        assert not thread.is_alive()
        # Connecting: B, T,2,B, T,2,U, D, G, N, H, T,2,N; then 4 a step; the stop.
        assert match.virtual.steps == 10 and match.virtual.commands == 8 + 10 * 4 + 1
        match.save_truth(truth)
        assert "10 steps, 0.50 s of match; score 0 : 0" in match.summary()
    frames = load_frames(truth)
    assert len(frames) == 11 and frames.labels is not None
    # evaluate scores the frames the robot saw against the simulator's truth.
    assert main(["evaluate", str(truth), "--method", "threshold"]) == 0
    assert "(11 frames)" in capsys.readouterr().out


def test_serve_serial_cli_refuses(tmp_path, capsys):
    assert main(["serve-serial", "--truth", str(tmp_path / "t.csv")]) == 2
    assert "--truth must end in .npz" in capsys.readouterr().err
    assert main(["serve-serial", "--seed", "-1"]) == 2
    assert "--seed must be an integer in 0.." in capsys.readouterr().err
    assert main(["serve-serial", "--duration", "0"]) == 2
    assert "--duration must be > 0" in capsys.readouterr().err
    assert main(["serve-serial", "--opponent", "--method", "nonsense"]) == 2
    assert "unknown method 'nonsense'" in capsys.readouterr().err
    assert main(["serve-serial", "--video", str(tmp_path / "m.png")]) == 2
    assert "--video must end in .gif or .mp4" in capsys.readouterr().err


def quantised_reference(seed, steps, recogniser, kickoff="random"):
    """The behaviours on the simulator directly, as ``play`` runs them, with the wheel speeds
    rounded to the Khepera's units as the serial line carries them."""
    from linescan.platform.khepera.client import speeds_to_units
    from linescan.platform.khepera.config import DEFAULT_KHEPERA

    platform = SimulatedPlatform(1, 1, seed=seed, kickoff=kickoff)
    player = Player(platform.description, platform.pitch)
    observation = platform.observe()
    frames, speeds = [], []
    for _ in range(steps):
        frames.append(observation.scanline[0])
        request = player.step(observation, recogniser.predict(observation.scanline))
        wanted = request.checked(1, platform.description.max_wheel_speed)
        speeds.append(wanted[0])
        units = speeds_to_units(wanted) * DEFAULT_KHEPERA.units.speed_unit
        observation = platform.step(MotionRequest(units))
    return np.stack(frames), np.stack(speeds), platform.truth.score[0].tolist()


def test_drive_over_the_pty_is_the_simulator_run_directly(recogniser):
    # Every frame the robot saw and every command it gave, over the serial line, equal those of
    # the behaviours run on the simulator directly (speeds rounded to the line's units); the
    # commands differ only by the nanometre rounding of the kick-off placement (Y).
    from linescan.control.drive import drive

    frames, speeds, score = quantised_reference(3, 80, recogniser)
    with VirtualMatch(seed=3, kickoff="random") as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False, virtual_placement=True) as platform:
            log = drive(
                platform, Player(platform.description, platform.pitch), recogniser, steps=80
            )
        arrays = log.arrays()
        assert np.array_equal(arrays["scanlines"], frames)
        assert arrays["wheel_speeds"] == pytest.approx(speeds, abs=1e-8)
        assert list(match.score) == score


def test_match_video_after_serving(recogniser, tmp_path):
    with VirtualMatch(seed=4, opponent="behaviours", recogniser=recogniser) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False) as platform:
            for _ in range(6):
                platform.step(MotionRequest(np.array([[0.2, 0.1]])))
        trace = match.trace()
        assert trace.robot_pose.shape == (8, 2, 3) and trace.scanlines.shape == (8, 2, 64)
        assert trace.behaviour[0, 0] == "serial client"
        assert write_match_video(trace, tmp_path / "match.gif", world=match.platform.world) >= 1
    assert (tmp_path / "match.gif").read_bytes()[:6] == b"GIF89a"
    with VirtualMatch() as other, pytest.raises(InputError, match=r"must name a \.gif or \.mp4"):
        write_match_video(other.trace(), tmp_path / "match.png", world=other.platform.world)


def test_drive_cli_against_serve_serial_cli(tmp_path, capsys):
    import subprocess
    import sys
    import time

    link = tmp_path / "khepera"
    truth = tmp_path / "truth.npz"
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "linescan",
            "serve-serial",
            "--link",
            str(link),
            "--seed",
            "3",
            "--duration",
            "1",
            "--truth",
            str(truth),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not link.exists() and time.monotonic() < deadline and server.poll() is None:
            time.sleep(0.05)
        assert link.is_symlink()
        status = main(
            [
                "drive",
                "--port",
                str(link),
                "--virtual",
                "--no-pace",
                # A loaded machine may keep the server's answers past the 0.25 s default.
                "--timeout",
                "5",
                "--duration",
                "1",
                "--method",
                "threshold",
                "-q",
                "--log",
                str(tmp_path / "run.npz"),
            ]
        )
        out, err = server.communicate(timeout=60)
    finally:
        if server.poll() is None:
            server.kill()
    assert status == 0
    assert capsys.readouterr().out.startswith("drove 20 steps (")
    assert server.returncode == 0, err
    assert out.splitlines()[0].startswith("virtual Khepera on /dev/pts/")
    assert "20 steps, 1.00 s of match; score 0 : 0" in out
    assert len(load_frames(truth)) == 21
    assert not link.exists()


def test_a_drive_over_the_pty_scores():
    # Seed 1 with the best recogniser (pixelnet-sim): the first goal falls in step 162 (8.10 s
    # of match); benchmarks/serial_match.py plays the whole 120 s over the line and directly.
    from linescan.control.drive import drive
    from linescan.perception.registry import resolve_method
    from linescan.play.match import fitted_recogniser

    best = fitted_recogniser(resolve_method("best"))
    with VirtualMatch(seed=1, kickoff="random") as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False, virtual_placement=True) as platform:
            player = Player(platform.description, platform.pitch)
            log = drive(platform, player, best, steps=161)
            assert match.score == (0, 0)
            drive(platform, player, best, steps=1)
            assert match.score == (1, 0)
            # The kick-off after the goal reaches the client through Y, with the goal's step.
            assert np.isfinite(platform.observe().placement).all()
        assert len(log) == 161 and platform.link.stats.n_failures == 0


def test_sigterm_ends_serve_serial_as_ctrl_c_does(tmp_path):
    from processes import ended_by_sigterm, linescan_process

    link, truth = tmp_path / "khepera", tmp_path / "truth.npz"
    argv = ["serve-serial", "--link", str(link), "--seed", "2", "--truth", str(truth)]
    with linescan_process(*argv) as server:
        server.stdout.readline()  # the pty is open once this is printed
        with KheperaPlatform(str(link), pace=False) as platform:
            for _ in range(3):
                platform.step(MotionRequest.stop())
        printed = ended_by_sigterm(server)
    assert "4 steps" in printed
    assert len(load_frames(truth)) == 5
    assert not link.exists() and not link.is_symlink()


@pytest.mark.parametrize(("client", "factor"), [("khepera2", 1.0), ("khepera1", 1.0 / 12 / 0.08)])
def test_a_khepera2_match_counts_in_khepera2_units(client, factor):
    # The simulator counts 1/12 mm pulses; the virtual Khepera II answers in 0.08 mm pulses and
    # takes 8 mm/s speed units, so a Khepera II client's odometry is the simulator's to a pulse.
    from linescan.platform.khepera.config import robot_spec

    with VirtualMatch(seed=3, spec=robot_spec("khepera2")) as match:
        serve(match)
        with KheperaPlatform(match.port, pace=False, spec=robot_spec(client)) as platform:
            start = match.platform.observe().encoders[0].copy()
            for _ in range(10):
                observation = platform.step(MotionRequest(np.array([[0.2, 0.1]])))
            true = (match.platform.observe().encoders[0] - start) * (1e-3 / 12)
            believed = observation.encoders[0] * platform.description.pulse_length
            # E: the speeds measured over the last step, in the robot's units.
            measured = platform.link.query("E").tolist()
    # A Khepera I client believes the Khepera II's pulses 1/12 mm long: 4 % too far.
    assert believed == pytest.approx(true * factor, abs=0.1e-3)
    assert measured == ([25, 12] if client == "khepera2" else [24, 12])


def test_drive_khepera2_against_serve_serial_khepera2(tmp_path, capsys):
    # The two commands in-process, serve-serial in a thread: the drive's odometry follows the
    # simulator's path.
    link, truth, log = tmp_path / "khepera", tmp_path / "truth.npz", tmp_path / "run.npz"
    argv = ["serve-serial", "--link", str(link), "--robot", "khepera2", "--seed", "3"]
    server = threading.Thread(
        target=main, args=([*argv, "--duration", "2", "--truth", str(truth)],), daemon=True
    )
    server.start()
    while not link.exists() and server.is_alive():
        server.join(timeout=0.02)
    argv = ["drive", "--port", str(link), "--robot", "khepera2", "--virtual", "--no-pace"]
    assert main([*argv, "--duration", "2", "--method", "threshold", "-q", "--log", str(log)]) == 0
    server.join(timeout=30)
    printed = capsys.readouterr().out
    assert "simulated time, khepera2 units; Ctrl-C ends the match" in printed
    assert "40 steps, 2.00 s of match" in printed
    true_path = np.load(truth)["robot_pose"][:41, :2]
    believed = np.load(log)["pose"][:, :2]
    assert json.loads(str(np.load(log)["meta"]))["robot"] == "khepera2"

    def length(path):
        return np.linalg.norm(np.diff(path, axis=0), axis=1).sum()

    # Wheel slip apart, the same path (a Khepera I's units would make it 4 % longer).
    assert length(believed) == pytest.approx(length(true_path[:-1]), rel=0.02)
    assert np.linalg.norm(believed[-1] - true_path[-2]) < 1e-3
