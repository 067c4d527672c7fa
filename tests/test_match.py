"""Matches: a pinned seeded run, the summaries' statistics, play/match CLI errors and a GIF."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from linescan.cli import main
from linescan.errors import InputError
from linescan.evaluation.match import summarise_episodes
from linescan.figures.match import check_video_path, write_match_video
from linescan.perception.registry import BEST_METHOD, resolve_method
from linescan.play.match import TRUTH, Condition, MatchConfig, play_matches
from linescan.play.recording import record_match

TRUE_LABELS = Condition("truth", "true labels", TRUTH)

#: What the seeded golden run gives; a change of physics, rendering or behaviour shows here.
GOLDEN_GOALS = [1, 2]
GOLDEN_COLLISIONS = [0, 0]
GOLDEN_FIRST_GOAL = [7.65, 3.75]


@pytest.fixture(scope="module")
def golden():
    # Two episodes of 8 simulated seconds, from the rules' kick-off, on the true labels.
    return play_matches(TRUE_LABELS, 2, 8.0, seed=3, kickoff="rules")


def test_golden_match_is_pinned(golden):
    assert golden.goals.tolist() == GOLDEN_GOALS
    assert golden.own_goals.tolist() == [0, 0]
    assert golden.collisions.tolist() == GOLDEN_COLLISIONS
    np.testing.assert_allclose(golden.first_goal, GOLDEN_FIRST_GOAL)
    np.testing.assert_allclose(golden.behaviour_share.sum(axis=1), 1.0)
    assert golden.duration == 8.0


def test_the_same_seed_gives_the_same_match(golden):
    again = play_matches(TRUE_LABELS, 2, 8.0, seed=3, kickoff="rules")
    np.testing.assert_array_equal(again.first_goal, golden.first_goal)
    np.testing.assert_array_equal(again.behaviour_share, golden.behaviour_share)


def test_summaries_name_their_figures(golden):
    records = {r.metric: r for r in summarise_episodes(golden, seed=3)}
    assert records["goals_total"].value == sum(GOLDEN_GOALS)
    assert records["scoring_share"].value == 100.0 * np.mean(np.array(GOLDEN_GOALS) > 0)
    assert records["scoring_share"].dataset == "match-truth"
    assert "conceded" not in records
    assert set(records) >= {"first_goal", "collisions", "stuck_time", "time_to_ball"}


def test_best_resolves_in_one_place():
    assert resolve_method("best") == BEST_METHOD == "pixelnet-sim"
    with pytest.raises(InputError, match="unknown method 'nope'"):
        resolve_method("nope")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"episodes": 0}, "episodes"),
        ({"duration": -1.0}, "duration"),
        ({"duration": math.nan}, "duration"),
        ({"seed": -1}, "seed"),
        ({"method": "nope"}, "unknown method"),
        ({"conditions": ("percept", "z")}, "conditions"),
        ({"conditions": ()}, "conditions"),
        ({"kickoff": "sideways"}, "kickoff"),
        ({"workers": 0}, "workers"),
    ],
)
def test_match_config_rejects_bad_values(kwargs, match):
    with pytest.raises(InputError, match=match):
        MatchConfig(**kwargs)


def test_video_path_checks():
    assert check_video_path("a.GIF").suffix == ".GIF"
    with pytest.raises(InputError, match=r"\.gif or \.mp4"):
        check_video_path("a.png")


def test_recorded_match_draws_a_readable_gif(tmp_path):
    _, trace = record_match(TRUE_LABELS, 1.0, seed=1, quiet=True)
    assert len(trace) == 20 and trace.robot_pose.shape == (20, 1, 3)
    out = tmp_path / "match.gif"
    pictures = write_match_video(trace, out)
    assert pictures == 5  # one picture every 0.2 s
    with Image.open(out) as image:
        assert image.format == "GIF"
        assert image.n_frames == 5


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["play", "--duration", "0"], "--duration"),
        (["play", "--duration", "nan"], "--duration"),
        (["play", "--seed", "-1"], "--seed"),
        (["play", "--method", "nope"], "unknown method"),
        (["play", "--out", "x.png"], ".gif or .mp4"),
        (["match", "--episodes", "0"], "episodes"),
        (["match", "--duration", "-5"], "duration"),
        (["match", "--conditions", "a,q"], "conditions"),
        (["match", "--png", "x.jpg"], "--png must end in .png"),
        (["match", "--json", "s.png"], "--json must end in .json"),
        (["match", "--json", "missing/s.json"], "folder missing does not exist"),
        (["match", "--duration", "1e300"], "--duration must be at most 3600 seconds"),
        (["match", "--episodes", "1000000"], "--episodes must be at most 10000"),
        (["play", "--duration", "1e300"], "--duration must be at most 3600 seconds"),
        (["play", "--duration", "900", "--out", "x.gif"], "at most 3000 are drawn"),
        (["match", "--workers", "0"], "--workers must be an integer ≥ 1; got 0"),
        (
            ["match", "--workers", "65"],
            "--workers must be at most 64 (linescan.limits.LIMITS); got 65",
        ),
        (["match", "--method", "nope"], "unknown method"),
    ],
)
def test_cli_errors_exit_2_with_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_cli_play_tiny_run(capsys, tmp_path):
    out = tmp_path / "m.gif"
    assert main(["play", "--method", "truth", "--duration", "1", "-q", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "goals" in printed and "collisions" in printed and "time to first goal" in printed
    assert out.exists()


def test_cli_match_tiny_run(capsys, tmp_path):
    json_path, png = tmp_path / "m.json", tmp_path / "m.png"
    argv = ["match", "-n", "2", "--duration", "1", "--conditions", "truth", "--workers", "1", "-q"]
    assert main([*argv, "--json", str(json_path), "--png", str(png)]) == 0
    printed = capsys.readouterr().out
    assert "(truth) true labels" in printed
    assert json_path.read_text().startswith("[")
    with Image.open(png) as image:
        assert image.format == "PNG"


def test_mp4_where_imageio_ffmpeg_is_installed(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    _, trace = record_match(TRUE_LABELS, 1.0, seed=1, quiet=True)
    out = tmp_path / "match.mp4"
    assert write_match_video(trace, out) == 5
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert meta["size"] == (512, 576)
    assert sum(1 for _ in reader) == 5


def test_match_cli_default_conditions_are_the_config_s():
    # The CLI spells its default out (importing the match study would slow every --help).
    from linescan.cli import build_parser
    from linescan.play.match import DEFAULT_CONDITIONS, MatchConfig

    args = build_parser().parse_args(["match"])
    assert tuple(args.conditions.split(",")) == DEFAULT_CONDITIONS == MatchConfig().conditions
    assert DEFAULT_CONDITIONS == ("percept", "truth", "fuzzy-v2", "1v1")
