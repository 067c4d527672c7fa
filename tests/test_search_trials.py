"""Search trials: the same lost-ball scenes for each arm, seeded, capped, and their summary."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from linescan.behaviour import DEFAULT_BEHAVIOUR
from linescan.cli import main
from linescan.errors import InputError
from linescan.evaluation.search import SEARCH_ARMS, run_search_trials, trials_table
from linescan.platform.simulated import robot_description
from linescan.play.match import TRUTH, conditions_for
from linescan.play.search import (
    DEFAULT_SEARCH_TRIALS,
    TRIAL_KINDS,
    SearchTrialConfig,
    play_search_trials,
    trial_scenes,
)

#: Search times, in control steps, of the 16 trials of seed 3 on the true labels.
NO_MODEL_STEPS = [9, 66, 70, 16, 16, 63, 4, 13, 19, 6, 10, 8, 13, 17, 61, 9]
GOLDEN_STEPS = {
    "no ball model": NO_MODEL_STEPS,
    "ball memory": [4, 38, 1, 32, 29, 25, 3, 31, 9, 3, 5, 2, 18, 8, 37, 38],
    "ball track": [4, 38, 1, 32, 29, 25, 3, 31, 9, 3, 5, 2, 18, 8, 37, 38],
}
#: The same with the approach's look on (``look_speed`` 0.02 m/s).
LOOK_STEPS = {
    "no ball model": NO_MODEL_STEPS,
    "ball memory": [4, 2, 1, 8, 8, 5, 3, 7, 9, 5, 5, 7, 7, 8, 6, 5],
    "ball track": [4, 2, 1, 8, 8, 5, 3, 7, 9, 5, 5, 7, 7, 8, 6, 5],
}
LOOK = replace(DEFAULT_BEHAVIOUR, look_speed=0.02)
GOLDEN_KINDS = [1, 1, 1, 0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 0]


@pytest.fixture(scope="module")
def golden():
    return run_search_trials(16, seed=3, methods=(TRUTH,))


@pytest.fixture(scope="module")
def looking():
    return run_search_trials(16, seed=3, methods=(TRUTH,), behaviour=LOOK)


def _steps(seconds: np.ndarray) -> list[int]:
    return np.round(seconds / robot_description().control_period).astype(int).tolist()


def test_config_defaults_are_pinned():
    assert DEFAULT_BEHAVIOUR.look_speed == 0.0
    cfg = DEFAULT_SEARCH_TRIALS
    assert (cfg.cap, cfg.watch_time, cfg.leave_limit, cfg.roll_share) == (10.0, 0.15, 3.0, 0.5)
    assert (cfg.ball_box, cfg.distance, cfg.bearing) == ((0.3, 0.1), (0.1, 0.18), 0.15)
    assert (cfg.turn_rate, cfg.overturn, cfg.roll_speed) == ((1.0, 3.0), (0.3, 1.5), (0.25, 0.45))


def test_golden_trials_are_pinned(golden, looking):
    assert golden.scenes.kind.tolist() == GOLDEN_KINDS
    for trials, steps in ((golden, GOLDEN_STEPS), (looking, LOOK_STEPS)):
        for arm in SEARCH_ARMS:
            result = trials.results[TRUTH, arm]
            assert result.valid.all() and result.found.all()
            assert _steps(result.search_time) == steps[arm]


def test_the_arms_play_the_same_scenes(golden):
    # The scripted part (watching, the turn or roll away) is the same for every arm: the ball
    # leaves by the same side in the same trials.
    sides = [golden.results[TRUTH, arm].exit_side for arm in SEARCH_ARMS]
    for other in sides[1:]:
        np.testing.assert_array_equal(other, sides[0])
    again = trial_scenes(16, 3)
    np.testing.assert_array_equal(again.robot_pose, golden.scenes.robot_pose)
    np.testing.assert_array_equal(again.ball_velocity, golden.scenes.ball_velocity)
    assert not np.array_equal(trial_scenes(16, 4).ball_xy, golden.scenes.ball_xy)


def test_the_models_turn_towards_the_ball_and_no_model_turns_one_way(golden, looking):
    none = golden.results[TRUTH, "no ball model"]
    assert (none.first_turn == 1.0).all()
    for arm in SEARCH_ARMS[1:]:
        # Without the look the approach drives off towards the approach point at first.
        result = golden.results[TRUTH, arm]
        assert int((result.first_turn == result.exit_side).sum()) == 13
        result = looking.results[TRUTH, arm]
        np.testing.assert_array_equal(result.first_turn, result.exit_side)


def test_a_turn_leaves_by_the_side_away_from_the_turn(golden):
    turns = golden.scenes.kind == TRIAL_KINDS.index("turn")
    exit_side = golden.results[TRUTH, "no ball model"].exit_side
    # Turning counter-clockwise sweeps the ball out by the right-hand side.
    np.testing.assert_array_equal(exit_side[turns], -golden.scenes.side[turns])


def test_the_summary_names_its_figures(golden):
    records = {(r.method, r.metric): r for r in golden.records}
    none, memory = "no ball model (truth)", "ball memory (truth)"
    assert records[none, "search_time_mean"].value == pytest.approx(400 * 0.05 / 16)
    assert records[memory, "search_time_mean"].value == pytest.approx(283 * 0.05 / 16)
    assert records[none, "found"].value == 1.0 and records[none, "found"].n == 16
    change = records[memory, "search_time_mean_change"]
    assert change.value == pytest.approx(100 * (283 - 400) / 400)
    assert change.low <= change.value <= change.high
    far, near = records[none, "search_time_mean_far"], records[none, "search_time_mean_near"]
    assert far.n + near.n == 16
    # Plain numbers: the records go to JSON as they are.
    json.dumps([r.to_dict() for r in golden.records])
    rows = trials_table(golden)
    assert rows[0] == ["", *SEARCH_ARMS]
    assert rows[1][0] == "truth: 16 trials"
    assert any(
        row[2] == f"{change.value:+.1f} [{change.low:+.1f}, {change.high:+.1f}]" for row in rows
    )


def test_the_cap_ends_a_search(golden):
    config = SearchTrialConfig(cap=0.5)
    scenes = trial_scenes(16, 3, config)
    result = play_search_trials(conditions_for(TRUTH)["no-model"], scenes, 3, config=config)
    assert int(result.found.sum()) == 6
    assert (result.search_time <= 0.5).all()
    np.testing.assert_array_equal(result.search_time[~result.found], 0.5)
    # Found within the cap: the same times as without it.
    full = golden.results[TRUTH, "no ball model"].search_time
    np.testing.assert_array_equal(result.search_time[result.found], full[result.found])


def test_a_ball_that_never_leaves_is_left_out():
    # A scripted turn this slow does not take the ball out of view within the limit.
    config = SearchTrialConfig(turn_rate=(0.01, 0.01), roll_share=0.0, leave_limit=0.2)
    result = play_search_trials(
        conditions_for(TRUTH)["percept"], trial_scenes(3, 0, config), 0, config=config
    )
    assert not result.valid.any() and not result.found.any()
    assert np.isnan(result.search_time).all()


@pytest.mark.parametrize(
    "change",
    [
        {"cap": 0.0},
        {"watch_time": -1.0},
        {"leave_limit": 0.0},
        {"roll_share": 1.5},
        {"distance": (0.2, 0.1)},
        {"turn_rate": (1.0,)},
        {"overturn": 0.5},
        {"roll_speed": (-0.1, 0.2)},
        {"bearing": float("nan")},
    ],
)
def test_config_refuses_bad_values(change):
    with pytest.raises(InputError):
        SearchTrialConfig(**change)


def test_bad_arguments():
    with pytest.raises(InputError, match="n_trials"):
        run_search_trials(0)
    with pytest.raises(InputError, match="methods"):
        run_search_trials(2, methods="truth")
    with pytest.raises(InputError, match="methods"):
        run_search_trials(2, methods=())
    with pytest.raises(InputError, match="unknown method"):
        run_search_trials(2, methods=("nope",))
    with pytest.raises(InputError, match="config"):
        run_search_trials(2, methods=(TRUTH,), config=object())
    with pytest.raises(InputError, match="ball_track"):
        run_search_trials(2, methods=(TRUTH,), ball_track=object())
    with pytest.raises(InputError, match="behaviour"):
        run_search_trials(2, methods=(TRUTH,), behaviour=object())
    with pytest.raises(InputError, match="seed"):
        trial_scenes(2, -1)
    scenes = trial_scenes(2, 0)
    with pytest.raises(InputError, match="opponent"):
        play_search_trials(conditions_for(TRUTH)["1v1"], scenes, 0)
    with pytest.raises(InputError, match="scenes"):
        play_search_trials(conditions_for(TRUTH)["percept"], object(), 0)


def test_benchmark_search_trials_cli_error(capsys):
    assert main(["benchmark", "--episodes", "--search-trials", "-1"]) == 2
    assert "--search-trials must be an integer ≥ 0" in capsys.readouterr().err
    assert main(["benchmark", "--search-trials", "5"]) == 2
    assert "only with --episodes" in capsys.readouterr().err
