"""The laws of the game (linescan.world.rules): kick-off, goal, own goal and goal conceded."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest
from linescan.world.rules import (
    KICKOFF_CHECK,
    KICKOFFS,
    attacked_side,
    check_kickoff,
    check_placement,
    check_robots_per_match,
    credit_goals,
    from_attack_frame,
    goal_outcomes,
    goal_side,
    goals_conceded,
    kickoff_placement,
    kickoff_scene,
    random_scene,
    scoring_team,
    to_attack_frame,
)


def test_the_kick_offs_are_named_and_checked() -> None:
    assert KICKOFFS == ("rules", "random")
    assert check_kickoff("rules") == "rules" and check_kickoff("random") == "random"
    with pytest.raises(InputError, match=r"^kickoff must be one of rules, random; got 'centre'$"):
        check_kickoff("centre")
    with pytest.raises(InputError, match=r"^spec\.kickoff must be one of rules, random; got 3$"):
        check_kickoff(3, "spec.kickoff")
    with pytest.raises(InputError, match=r"^MatchConfig\.kickoff must be one of rules, random"):
        KICKOFF_CHECK("x", "MatchConfig.kickoff")


def test_a_match_is_one_robot_or_a_1v1() -> None:
    assert check_robots_per_match(1) == 1 and check_robots_per_match(2) == 2
    with pytest.raises(InputError, match="1 or 2; got 3"):
        check_robots_per_match(3)
    with pytest.raises(InputError, match="robots_per_match"):
        check_robots_per_match(0)


def test_kick_off_puts_each_team_on_its_own_half_facing_its_target() -> None:
    pose, ball = kickoff_scene(50, 2, np.random.default_rng(0))
    np.testing.assert_array_equal(ball, np.zeros((50, 2)))
    assert np.all(pose[:, 0, 0] < 0) and np.all(pose[:, 1, 0] > 0)
    own = to_attack_frame(pose, np.array([0, 1]))
    assert np.all((own[..., 0] >= -0.3) & (own[..., 0] <= -0.1))
    assert np.all(np.abs(own[..., 2]) <= 0.2)
    np.testing.assert_allclose(from_attack_frame(own, np.array([0, 1])), pose, atol=1e-12)


def test_a_seeded_kick_off_is_pinned() -> None:
    pose, ball = kickoff_scene(1, 2, np.random.default_rng(0))
    np.testing.assert_allclose(
        pose[0],
        [
            [-0.22739233746429086, -0.1377079428191416, 0.12530809568010914],
            [0.15395734275277406, 0.14504170934144126, -2.9764904226787046],
        ],
        rtol=0,
        atol=1e-15,
    )
    np.testing.assert_array_equal(ball, [[0.0, 0.0]])
    # Team 1's robot, in its own attack frame, stands where team 0's rule puts a robot.
    np.testing.assert_allclose(
        to_attack_frame(pose[0, 1], 1),
        [-0.15395734275277406, -0.14504170934144126, 0.16510223090891],
        atol=1e-12,
    )


def test_kickoff_placement_draws_either_kick_off() -> None:
    for name, scene in (("rules", kickoff_scene), ("random", random_scene)):
        got = kickoff_placement(name, 3, 2, np.random.default_rng(4))
        want = scene(3, 2, np.random.default_rng(4))
        for a, b in zip(got, want, strict=True):
            np.testing.assert_array_equal(a, b)
    pose, ball = kickoff_placement("random", 1, 2, np.random.default_rng(0))
    np.testing.assert_allclose(
        pose[0, 0], [0.12805917764555974, -0.13007050672341328, -1.2584473065782806], atol=1e-15
    )
    np.testing.assert_allclose(ball[0], [0.42709881970094965, -0.0873137492206309], atol=1e-15)


def test_check_placement_refuses_illegal_placements() -> None:
    with pytest.raises(InputError, match="shape"):
        check_placement(np.zeros((1, 2, 3)), [0.3, 0.0], 1)
    with pytest.raises(InputError, match="shape"):
        check_placement([[0.0, 0.0, 0.0]], [0.3, 0.0, 1.0], 1)
    with pytest.raises(InputError, match="finite"):
        check_placement([[np.nan, 0.0, 0.0]], [0.3, 0.0], 1)
    with pytest.raises(InputError, match="outside the playing area"):
        check_placement([[0.51, 0.0, 0.0]], [0.0, 0.0], 1)
    with pytest.raises(InputError, match="crosses a wall"):
        check_placement([[0.0, 0.0, 0.0]], [0.3, 0.33], 1)
    with pytest.raises(InputError, match="overlaps robot 0"):
        check_placement([[0.0, 0.0, 0.0]], [0.05, 0.0], 1)
    with pytest.raises(InputError, match="overlap"):
        check_placement([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0]], [0.3, 0.0], 2)
    with pytest.raises(InputError, match="numbers"):
        check_placement([["a", 0.0, 0.0]], [0.3, 0.0], 1)
    pose, ball = check_placement([[-0.2, 0.1, 0.0], [0.2, -0.1, 3.0]], [0.0, 0.0], 2)
    assert pose.shape == (1, 2, 3) and ball.shape == (1, 2)


def test_goal_side_needs_the_whole_ball_past_the_line_inside_the_mouth() -> None:
    r = 0.033
    xy = np.array(
        [[0.525 + r, 0.0], [0.525 + r - 1e-6, 0.0], [-0.525 - r, 0.14], [-0.6, 0.16], [0, 0]]
    )
    np.testing.assert_array_equal(goal_side(xy), [1, 0, -1, 0, 0])
    # The posts: |y| up to the mouth's half width, 0.15 m.
    np.testing.assert_array_equal(goal_side(np.array([[0.56, 0.15], [0.56, -0.1501]])), [1, 0])


def test_a_goal_counts_for_the_team_attacking_that_goal() -> None:
    np.testing.assert_array_equal(attacked_side(np.array([0, 1])), [1, -1])
    np.testing.assert_array_equal(scoring_team(np.array([1, -1, 1])), [0, 1, 0])


def test_an_own_goal_is_the_defenders_last_touch() -> None:
    side = np.array([1, 0, -1, -1, 1], dtype=np.int8)
    last_touch = np.array([0, 1, 0, -1, 1])
    matches, scorer, own = credit_goals(side, last_touch)
    np.testing.assert_array_equal(matches, [0, 2, 3, 4])
    np.testing.assert_array_equal(scorer, [0, 1, 1, 0])
    # Match 2: robot 0 (team 0) last touched a ball into the goal at −x, which team 0 defends;
    # match 4: robot 1 into the goal at +x, team 1's; match 3: nobody touched it.
    np.testing.assert_array_equal(own, [False, True, False, True])
    empty = credit_goals(np.zeros(3, dtype=np.int8), np.array([0, 0, -1]))
    assert [part.size for part in empty] == [0, 0, 0]


def test_goals_conceded_are_the_other_teams_goals() -> None:
    score = np.array([[2, 1], [0, 3]])
    np.testing.assert_array_equal(goals_conceded(score, 0), [1, 3])
    np.testing.assert_array_equal(goals_conceded(score, 1), [2, 0])


def test_goal_outcomes_of_one_team() -> None:
    scored = np.array([1, -1, -1, 0], dtype=np.int8)
    own = np.array([False, True, False, False])
    goal, own_goal, conceded = goal_outcomes(scored, own)
    np.testing.assert_array_equal(goal, [True, False, False, False])
    np.testing.assert_array_equal(own_goal, [False, True, False, False])
    np.testing.assert_array_equal(conceded, [False, False, True, False])
    goal, own_goal, conceded = goal_outcomes(-scored, own, team=1)
    np.testing.assert_array_equal(goal, [True, False, False, False])
    np.testing.assert_array_equal(own_goal, [False, True, False, False])
    np.testing.assert_array_equal(conceded, [False, False, True, False])


def test_a_ball_rolled_into_the_robots_own_goal_untouched_is_conceded() -> None:
    platform = SimulatedPlatform(seed=3)
    platform.place([[0.1, 0.2, 0.0]], [-0.45, 0.0], ball_velocity=[[-0.6, 0.0]])
    for _ in range(10):
        platform.step(MotionRequest.stop())
        if platform.truth.scored[0]:
            break
    truth = platform.truth
    np.testing.assert_array_equal(truth.scored, [-1])
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0]])
    np.testing.assert_array_equal(goals_conceded(truth.score, 0), [1])
    goal, own_goal, conceded = goal_outcomes(truth.scored, truth.own_goals[:, 0] > 0)
    assert (goal[0], own_goal[0], conceded[0]) == (False, False, True)
