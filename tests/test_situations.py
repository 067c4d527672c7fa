"""Situation trials: seeded scenes per kind, played through the control loop, and their table."""

from __future__ import annotations

import json

import numpy as np
import pytest

from linescan.cli import main
from linescan.errors import InputError
from linescan.evaluation.situations import run_situations, situations_table
from linescan.play.match import TRUTH, conditions_for
from linescan.play.situations import (
    DEFAULT_SITUATIONS,
    SITUATION_KINDS,
    SituationConfig,
    check_situation_kind,
    play_situations,
    situation_scenes,
)
from linescan.world.config import DEFAULT_WORLD
from linescan.world.geometry import disc_fits, field_contains

TRUTH_CONDITION = conditions_for("pixelnet-sim")["truth"]
SHORT = SituationConfig(cap=6.0)


def test_defaults_are_pinned():
    cfg = DEFAULT_SITUATIONS
    assert SITUATION_KINDS == ("wall", "corner", "mouth", "open")
    assert (cfg.cap, cfg.wall_gap, cfg.wall_x, cfg.corner_slide) == (
        20.0,
        (0.002, 0.01),
        0.35,
        0.01,
    )
    assert (cfg.mouth_depth, cfg.mouth_y, cfg.open_box) == (
        (0.034, 0.08),
        (0.04, 0.11),
        (0.35, 0.2),
    )
    assert (cfg.robot_clearance, cfg.wall_clearance) == (0.2, 0.01)


def test_scenes_are_seeded_legal_and_where_their_kind_says():
    scenes = situation_scenes(4, 5)
    again = situation_scenes(4, 5)
    assert scenes.robot_pose.tobytes() == again.robot_pose.tobytes()
    assert scenes.ball_xy.tobytes() == again.ball_xy.tobytes()
    assert scenes.kind.tolist() == [0] * 4 + [1] * 4 + [2] * 4 + [3] * 4
    radius = DEFAULT_WORLD.ball.radius
    assert disc_fits(scenes.ball_xy, radius).all()
    assert field_contains(scenes.robot_pose[:, 0, :2], DEFAULT_WORLD.robot.radius).all()
    gap = np.linalg.norm(scenes.robot_pose[:, 0, :2] - scenes.ball_xy, axis=1)
    assert (gap >= DEFAULT_SITUATIONS.robot_clearance).all()
    wall, corner, mouth, _ = np.split(scenes.ball_xy, 4)
    # Against each side wall in turn, within a ball radius plus 0.01 m of it.
    assert np.sign(wall[:, 1]).tolist() == [1, -1, 1, -1]
    assert (0.34 - np.abs(wall[:, 1]) <= radius + 0.01).all()
    # Each corner in turn: (+, +), (+, −), (−, +), (−, −).
    assert np.sign(corner).tolist() == [[1, 1], [1, -1], [-1, 1], [-1, -1]]
    assert (np.abs(corner).sum(axis=1) > 0.815 - np.sqrt(2) * (radius + 0.011)).all()
    # In the attacked mouth, off its centre, short of the line.
    assert (mouth[:, 0] < 0.525 - 0.033).all() and (mouth[:, 0] > 0.525 - 0.081).all()
    assert ((np.abs(mouth[:, 1]) >= 0.04) & (np.abs(mouth[:, 1]) <= 0.11)).all()


def test_a_kinds_scenes_do_not_depend_on_the_other_kinds():
    alone = situation_scenes(3, 9, kinds=("corner",))
    every = situation_scenes(3, 9)
    np.testing.assert_array_equal(alone.ball_xy, every.ball_xy[3:6])
    np.testing.assert_array_equal(alone.robot_pose, every.robot_pose[3:6])


def test_bad_kinds_and_counts_are_refused():
    assert check_situation_kind("mouth") == "mouth"
    with pytest.raises(InputError, match="kind must be one of wall, corner, mouth, open"):
        check_situation_kind("corners")
    with pytest.raises(InputError, match="must be one of"):
        situation_scenes(2, 0, kinds=("wall", "goal"))
    with pytest.raises(InputError, match="at least one situation kind"):
        situation_scenes(2, 0, kinds=())
    with pytest.raises(InputError, match="n_per_kind"):
        situation_scenes(0, 0)
    with pytest.raises(InputError, match="no robot pose fits"):
        situation_scenes(1, 0, config=SituationConfig(robot_clearance=5.0))
    with pytest.raises(InputError, match="without an opponent"):
        play_situations(conditions_for("pixelnet-sim")["1v1"], situation_scenes(1, 0), 0)
    with pytest.raises(InputError, match="SituationScenes"):
        play_situations(TRUTH_CONDITION, "scenes", 0)
    with pytest.raises(InputError, match="n_per_kind"):
        run_situations(10**9, methods=(TRUTH,))
    with pytest.raises(InputError, match="non-empty tuple"):
        run_situations(1, methods="truth")
    with pytest.raises(InputError, match="SituationConfig"):
        run_situations(1, methods=(TRUTH,), config="short")


@pytest.fixture(scope="module")
def tiny():
    return run_situations(2, seed=3, methods=(TRUTH,), config=SHORT, quiet=True)


def test_a_tiny_seeded_run_scores_what_it_scored(tiny):
    result = tiny.results[TRUTH]
    assert result.kind.tolist() == [0, 0, 1, 1, 2, 2, 3, 3]
    assert result.scored.tolist() == GOLDEN_SCORED
    assert not result.own_goal.any()
    assert np.isfinite(result.time[result.scored]).all()
    assert np.isnan(result.time[~result.scored]).all()
    again = run_situations(2, seed=3, methods=(TRUTH,), config=SHORT, quiet=True)
    assert again.results[TRUTH].time.tobytes() == result.time.tobytes()


#: Which of the 8 trials (2 per kind) of seed 3, capped at 6 s, score on the true labels.
GOLDEN_SCORED = [False, False, False, False, True, True, True, True]


def test_records_and_table_say_the_shares_with_intervals(tiny):
    record = next(
        r for r in tiny.records if r.dataset == "situations:mouth" and r.metric == "scored"
    )
    assert (record.value, record.n, record.method) == (100.0, 2, TRUTH)
    assert record.low == pytest.approx(34.24, abs=0.01) and record.high == 100.0
    rows = situations_table(tiny)
    assert rows[0] == ["kind", "truth: scored in 6 s", "own goals"]
    assert [row[0] for row in rows[1:]] == list(SITUATION_KINDS)
    assert rows[3][1] == "2/2 = 100 % [34, 100]"


def test_a_trace_follows_scene_zero_to_its_goal():
    scenes = situation_scenes(1, 0, kinds=("mouth",))
    result, trace = play_situations(TRUTH_CONDITION, scenes, 0, config=SHORT, trace=True)
    assert result.scored[0]
    steps = round(result.time[0] / 0.05)
    assert trace.time.shape == (steps,)
    assert trace.robot_pose.shape == (steps, 1, 3)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["benchmark", "--situations", "-1"], "--situations"),
        (["benchmark", "--situations", "100000000"], "--situations"),
        (["benchmark", "--situations", "2", "--episodes"], "does not apply with --episodes"),
        (["benchmark", "--situations", "2", "--seeds", "0"], "--seeds does not apply"),
        (["benchmark", "--situations", "2", "--methods", "best"], "--methods does not apply"),
        (["play", "--situation", "corners"], "--situation must be one of"),
        (["play", "--situation", "wall", "--opponent"], "--opponent does not apply"),
    ],
)
def test_cli_refuses_bad_situation_options(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert len(err.strip().splitlines()) == 1


def test_cli_benchmark_situations_prints_and_writes(tmp_path, capsys, monkeypatch):
    import linescan.evaluation.situations as situations

    def tiny_run(n, quiet=False):
        return run_situations(n, seed=3, methods=(TRUTH,), config=SHORT, quiet=quiet)

    monkeypatch.setattr(situations, "run_situations", tiny_run)
    out = tmp_path / "s.json"
    assert main(["benchmark", "--situations", "1", "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "situation trials" in printed and "mouth" in printed
    records = json.loads(out.read_text())
    assert len(records["records"] if isinstance(records, dict) else records) == 8
