"""The rules of scoring on seeded scenes: goal, own goal, conceded, and the kick-off after each.

Each rule is pinned where a score is kept: in the simulator (``SimulatedPlatform.truth``), in the
match records (``play_matches`` → ``EpisodeResults`` → the summary ``linescan match`` prints) and
in the Gymnasium environment's reward (``RewardSpec``'s defaults: goal +10, own goal −10, goal
conceded without the robot's touch −5). The scenes are physical: a robot pushes the ball, or the
ball rolls and glances off a robot standing still, so a touch is what the physics reports.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linescan.env.config import EnvSpec
from linescan.env.episodes import Episodes
from linescan.evaluation.match import summarise_episodes
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, Condition, play_matches
from linescan.representations.robot import MotionRequest, Observation
from linescan.world import DEFAULT_WORLD
from linescan.world.rules import goal_outcomes, to_attack_frame

# A ball placed 5 mm ahead of a robot's front: the robot's touch when it drives.
AHEAD = 0.0275 + 0.033 + 0.005
PUSH = MotionRequest([[0.3, 0.3]])


def play_until_goal(
    platform: SimulatedPlatform, request: MotionRequest, steps: int = 40
) -> tuple[int, Observation]:
    """Step until a match scores; the step's index and observation (fails with no goal)."""
    for i in range(steps):
        observation = platform.step(request)
        if platform.truth.scored.any():
            return i, observation
    raise AssertionError(f"no goal in {steps} steps")


def assert_rules_kick_off(platform: SimulatedPlatform, observation: Observation) -> None:
    """After a goal: ball on the centre mark, nobody's touch, each robot on its own half facing
    the goal it attacks, and told where (its placement row, in its attack frame)."""
    truth = platform.truth
    np.testing.assert_array_equal(truth.ball_xy, np.zeros_like(truth.ball_xy))
    np.testing.assert_array_equal(truth.ball_velocity, np.zeros_like(truth.ball_velocity))
    np.testing.assert_array_equal(truth.last_touch, np.full_like(truth.last_touch, -1))
    team = np.tile(np.arange(platform.robots_per_match), platform.n_matches)
    own = to_attack_frame(truth.robot_pose, team)
    assert np.all((own[:, 0] >= -0.30) & (own[:, 0] <= -0.10)), own
    assert np.all(np.abs(own[:, 1]) <= 0.15) and np.all(np.abs(own[:, 2]) <= 0.2)
    np.testing.assert_allclose(observation.placement, own, atol=1e-12)


# --- the simulator ----------------------------------------------------------------------------


def test_a_ball_pushed_into_the_attacked_goal_is_a_goal_not_an_own_goal() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.3, 0.0, 0.0]], [0.3 + AHEAD, 0.0])
    step, observation = play_until_goal(platform, PUSH)
    truth = platform.truth
    assert step == 14  # 0.75 s: the ball pushed 0.19 m, past the line, the robot behind it
    np.testing.assert_array_equal(truth.scored, [1])
    np.testing.assert_array_equal(truth.score, [[1, 0]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0]])  # touched, yet no own goal
    assert truth.first_goal_time[0, 0] == pytest.approx(0.75)
    assert np.isnan(truth.first_goal_time[0, 1])
    goal, own_goal, conceded = goal_outcomes(truth.scored, truth.own_goals[:, 0] > 0)
    assert (goal[0], own_goal[0], conceded[0]) == (True, False, False)
    assert_rules_kick_off(platform, observation)


def test_a_ball_pushed_into_the_own_goal_is_an_own_goal_not_a_goal() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, 0.05, math.pi]], [-0.3 - AHEAD, 0.05])
    step, observation = play_until_goal(platform, PUSH)
    truth = platform.truth
    assert step == 14
    np.testing.assert_array_equal(truth.scored, [-1])
    # The goal counts for the team attacking that goal (team 1, absent), and as robot 0's own goal.
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[1, 0]])
    assert np.isnan(truth.first_goal_time[0, 0])
    goal, own_goal, conceded = goal_outcomes(truth.scored, truth.own_goals[:, 0] > 0)
    assert (goal[0], own_goal[0], conceded[0]) == (False, True, False)
    assert_rules_kick_off(platform, observation)


def test_a_ball_the_robot_pushed_and_left_rolling_into_its_goal_is_its_own_goal() -> None:
    # The touch counts from the kick-off on: the robot stops, the ball rolls on into the goal.
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, 0.05, math.pi]], [-0.3 - AHEAD, 0.05])
    for _ in range(8):
        platform.step(PUSH)
    assert platform.truth.last_touch[0] == 0 and not platform.truth.scored[0]
    step, observation = play_until_goal(platform, MotionRequest([[-0.3, -0.3]]))
    truth = platform.truth
    assert step == 8
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[1, 0]])
    assert_rules_kick_off(platform, observation)


def test_a_ball_rolled_into_the_own_goal_untouched_is_conceded_not_an_own_goal() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.1, 0.2, 0.0]], [-0.3, -0.05], ball_velocity=[[-1.0, 0.0]])
    step, observation = play_until_goal(platform, MotionRequest.stop())
    truth = platform.truth
    assert step == 5
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0]])
    goal, own_goal, conceded = goal_outcomes(truth.scored, truth.own_goals[:, 0] > 0)
    assert (goal[0], own_goal[0], conceded[0]) == (False, False, True)
    assert_rules_kick_off(platform, observation)


def test_the_opponents_push_into_the_robots_goal_is_conceded() -> None:
    platform = SimulatedPlatform(1, 2, seed=0)
    platform.place([[[0.3, 0.2, 0.0], [-0.3, 0.0, math.pi]]], [-0.3 - AHEAD, 0.0])
    step, observation = play_until_goal(platform, MotionRequest([[0.0, 0.0], [0.3, 0.3]]))
    truth = platform.truth
    assert step == 14
    # Team 1's goal (it attacks −x), touched by robot 1: no own goal of either team.
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0]])
    for team, outcome in ((0, (False, False, True)), (1, (True, False, False))):
        goal, own_goal, conceded = goal_outcomes(truth.scored, truth.own_goals[:, team] > 0, team)
        assert (goal[0], own_goal[0], conceded[0]) == outcome
    assert_rules_kick_off(platform, observation)


@pytest.mark.parametrize(
    ("first", "own_goals"),
    [
        (0, [[0, 0]]),  # robot 0 touched first, robot 1 last: conceded by team 0
        (1, [[1, 0]]),  # robot 1 first, robot 0 last: team 0's own goal
    ],
)
def test_the_last_robot_to_touch_the_ball_decides_an_own_goal(first: int, own_goals: list) -> None:
    # The ball rolls at 1 m/s along y = 0 towards the goal at −x and glances off two robots
    # standing still beside its line, 0.5 mm inside touching, the nearer one first.
    nearer, farther = [-0.15, -0.06, 0.0], [-0.35, 0.06, math.pi]
    robots = [nearer, farther] if first == 0 else [farther, nearer]
    platform = SimulatedPlatform(1, 2, seed=0)
    platform.place([robots], [0.0, 0.0], ball_velocity=[[-1.0, 0.0]])
    touches = []
    for _ in range(30):
        platform.step(MotionRequest.stop(2))
        if platform.truth.scored[0]:
            break
        touches.append(int(platform.truth.last_touch[0]))
    assert sorted(set(touches), key=touches.index) == [-1, first, 1 - first]
    truth = platform.truth
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, own_goals)


def test_goals_in_several_matches_at_once_restart_only_those_matches() -> None:
    # Match 0: a goal; match 1: an own goal; match 2: conceded; match 3: no goal.
    platform = SimulatedPlatform(4, 1, seed=2)
    pose = np.array(
        [[[0.3, 0.0, 0.0]], [[-0.3, 0.05, math.pi]], [[0.1, 0.2, 0.0]], [[0.0, -0.2, 1.0]]]
    )
    ball = np.array([[0.3 + AHEAD, 0.0], [-0.3 - AHEAD, 0.05], [-0.3, -0.05], [0.2, 0.1]])
    velocity = np.array([[0.0, 0.0], [0.0, 0.0], [-0.465, 0.0], [0.0, 0.0]])
    platform.place(pose, ball, ball_velocity=velocity)
    request = MotionRequest([[0.3, 0.3], [0.3, 0.3], [0.0, 0.0], [0.0, 0.0]])
    for _ in range(14):
        observation = platform.step(request)
        assert not platform.truth.scored.any()
    observation = platform.step(request)
    truth = platform.truth
    np.testing.assert_array_equal(truth.scored, [1, -1, -1, 0])
    np.testing.assert_array_equal(truth.score, [[1, 0], [0, 1], [0, 1], [0, 0]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0], [1, 0], [0, 0], [0, 0]])
    np.testing.assert_array_equal(truth.ball_xy[:3], np.zeros((3, 2)))
    assert np.all(np.isfinite(observation.placement[:3]))
    assert np.all(np.isnan(observation.placement[3]))  # not kicked off again
    np.testing.assert_array_equal(truth.ball_xy[3], [0.2, 0.1])


# --- the match records ------------------------------------------------------------------------

# Scenes placed at given steps of a one-episode match with the behaviours on the true labels:
# a ball rolled into the attacked goal untouched (a goal), into the robot's own goal untouched
# (conceded), and glancing off the robot into its own goal (an own goal).
SCENES = {
    0: ([[0.0, 0.25, 0.0]], [0.3, -0.05], [1.0, 0.0]),
    20: ([[0.0, 0.25, 0.0]], [-0.3, -0.05], [-1.0, 0.0]),
    40: ([[-0.35, 0.06, 0.0]], [-0.2, 0.0], [-1.0, 0.0]),
}


def scripted_match() -> tuple[object, list[tuple[int, int, bool]]]:
    """The match of :data:`SCENES`, 3 s; its EpisodeResults and each goal's (step, side, own)."""
    goals: list[tuple[int, int, bool]] = []
    step = [0]
    seen_own = [0]

    def on_step(platform: SimulatedPlatform, player: object, percept: object) -> None:
        truth = platform.truth
        if truth.scored[0]:
            own = int(truth.own_goals[0, 0]) > seen_own[0]
            goals.append((step[0] - 1, int(truth.scored[0]), own))
            seen_own[0] = int(truth.own_goals[0, 0])
        if step[0] in SCENES:
            pose, ball, velocity = SCENES[step[0]]
            platform.place(pose, ball, ball_velocity=[velocity])
        step[0] += 1

    condition = Condition("truth", "true labels", TRUTH)
    result = play_matches(condition, 1, 3.0, seed=0, kickoff="rules", on_step=on_step)
    return result, goals


def test_match_records_count_goals_own_goals_and_conceded_apart() -> None:
    result, goals = scripted_match()
    # Each scene's goal, in its own step, and nothing else in the 3 s.
    assert [(side, own) for _, side, own in goals] == [(1, False), (-1, False), (-1, True)]
    assert [s for s, _, _ in goals] == [5, 25, 47]
    np.testing.assert_array_equal(result.goals, [1])  # the own goal is not a goal
    np.testing.assert_array_equal(result.own_goals, [1])
    np.testing.assert_array_equal(result.conceded, [2])  # the own goal and the untouched one
    assert result.first_goal[0] == pytest.approx(6 * 0.05)


def test_the_match_summary_keeps_own_goals_out_of_the_goals() -> None:
    result, _ = scripted_match()
    records = {r.metric: r for r in summarise_episodes(result, seed=0)}
    assert records["goals"].value == 1.0
    assert records["goals_total"].value == 1.0
    assert records["own_goals_total"].value == 1.0
    assert records["scoring_share"].value == 100.0
    assert records["own_goal_share"].value == 100.0


# --- the environment's reward -----------------------------------------------------------------


def reward_of_the_goal(pose: list, ball: list, velocity: list, action: list) -> tuple:
    """Place a scene in a one-match environment and step until its goal: the step's reward and
    whether the episode ended."""
    episodes = Episodes(1, 0, EnvSpec(), "scanline", DEFAULT_WORLD)
    episodes.platform.place([pose], ball, ball_velocity=[velocity])
    for _ in range(40):
        reward, terminated, truncated = episodes.step([action])
        if terminated[0]:
            return float(reward[0]), bool(truncated[0])
    raise AssertionError("no goal")


def test_the_reward_defaults_are_pinned() -> None:
    spec = EnvSpec().reward
    assert (spec.progress, spec.goal, spec.own_goal, spec.conceded) == (10.0, 10.0, -10.0, -5.0)


@pytest.mark.parametrize(
    ("pose", "ball", "velocity", "action", "reward"),
    [
        ([0.3, 0.0, 0.0], [0.3 + AHEAD, 0.0], [0.0, 0.0], [1.0, 1.0], 10.0),  # goal
        ([-0.3, 0.05, math.pi], [-0.3 - AHEAD, 0.05], [0.0, 0.0], [1.0, 1.0], -10.0),  # own goal
        ([0.1, 0.2, 0.0], [-0.3, -0.05], [-1.0, 0.0], [0.0, 0.0], -5.0),  # conceded
    ],
)
def test_the_reward_of_a_goal_an_own_goal_and_a_goal_conceded(
    pose: list, ball: list, velocity: list, action: list, reward: float
) -> None:
    # The step of the goal pays the goal's term alone (no ball-progress term).
    got, truncated = reward_of_the_goal(pose, ball, velocity, action)
    assert got == reward and not truncated
