"""The tournament: the naive chaser, controllers by name, the team split, the side swap, the
pinned counts of a tiny seeded tournament, its table and its command line."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from linescan.behaviour import DEFAULT_BEHAVIOUR, Chaser
from linescan.cli import main
from linescan.control.loop import ControlLoop, LoopHooks
from linescan.errors import InputError
from linescan.evaluation.tournament import (
    TournamentStudy,
    print_tournament,
    run_tournament,
    summarise_pairing,
)
from linescan.platform.simulated import SimulatedPlatform, robot_description
from linescan.play.controllers import (
    CONTROLLERS,
    DEFAULT_PLAYERS,
    Team,
    build_team,
    check_players,
)
from linescan.play.tournament import (
    PairingResults,
    TeamSplit,
    TournamentConfig,
    play_pairing,
    play_tournament,
)
from linescan.representations.percept import Percept
from linescan.representations.robot import MotionRequest, Observation
from linescan.world.config import DEFAULT_WORLD

DESCRIPTION = robot_description(DEFAULT_WORLD)


def _percept(extents: list[tuple[int, int]]) -> Percept:
    extent = np.array(extents)
    seen = extent[:, 0] >= 0
    centre = np.where(seen, extent.sum(axis=1) / 2.0, np.nan)
    return Percept(ball_seen=seen, ball_centre=centre, ball_extent=extent)


def _observation(n: int) -> Observation:
    return Observation(
        0.0,
        np.zeros((n, 64), np.uint8),
        np.zeros((n, 8), np.int16),
        np.zeros((n, 2), np.int64),
        np.full((n, 3), np.nan),
    )


# --- the naive chaser ---------------------------------------------------------------------------


def test_the_chaser_drives_at_the_ball_and_spins_without_it():
    chaser = Chaser(DESCRIPTION)
    # Straight ahead, far left, right, none, and a two-pixel run (narrower than the ball's 4).
    percept = _percept([(30, 33), (2, 8), (50, 60), (-1, -1), (31, 32)])
    speeds = chaser.step(_observation(5), percept).wheel_speeds
    np.testing.assert_allclose(
        speeds,
        [
            [0.27, 0.27],  # cruise_speed 0.9 of the 0.3 m/s top speed, straight on
            [0.21808332, 0.3],  # turning left: the right wheel faster
            [0.3, 0.22712659],  # turning right
            [-0.039, 0.039],  # no ball: on the spot at the search rate, left before any sighting
            [-0.039, 0.039],
        ],
        atol=1e-8,
    )
    np.testing.assert_array_equal(chaser.chasing, [True, True, True, False, False])
    np.testing.assert_array_equal(chaser.sense, [1.0, 1.0, -1.0, 1.0, 1.0])


def test_the_chaser_spins_towards_the_side_it_last_saw_the_ball_on():
    chaser = Chaser(DESCRIPTION)
    chaser.step(_observation(2), _percept([(2, 8), (50, 60)]))
    speeds = chaser.step(_observation(2), _percept([(-1, -1), (-1, -1)])).wheel_speeds
    np.testing.assert_allclose(speeds, [[-0.039, 0.039], [0.039, -0.039]])
    chaser.reset()
    speeds = chaser.step(_observation(2), _percept([(-1, -1), (-1, -1)])).wheel_speeds
    np.testing.assert_allclose(speeds, [[-0.039, 0.039], [-0.039, 0.039]])


def test_the_chaser_refuses_a_percept_of_other_robots_and_a_bad_config():
    with pytest.raises(InputError, match="the percept has 1 frames for 2 robots"):
        Chaser(DESCRIPTION).step(_observation(2), _percept([(30, 33)]))
    with pytest.raises(InputError, match="config must be a BehaviourConfig"):
        Chaser(DESCRIPTION, config={"cruise_speed": 1.0})  # type: ignore[arg-type]


# --- controllers by name --------------------------------------------------------------------------


def test_the_controllers_and_the_default_players_are_pinned():
    assert tuple(CONTROLLERS) == ("behaviours-best", "behaviours-truth", "chaser", "policy")
    assert {name: spec.method for name, spec in CONTROLLERS.items()} == {
        "behaviours-best": "best",
        "behaviours-truth": "truth",
        "chaser": "best",
        "policy": "best",
    }
    assert DEFAULT_PLAYERS == ("behaviours-best", "behaviours-truth", "chaser", "policy")


def test_the_command_line_spells_the_default_players_as_the_registry_has_them():
    from linescan.cli import tournament

    assert tournament.DEFAULT_PLAYERS == ",".join(DEFAULT_PLAYERS)


@pytest.mark.parametrize(
    ("players", "message"),
    [
        (["chaser", "striker"], "unknown controller 'striker'; known: behaviours-best,"),
        (["chaser", "chaser"], "'chaser' is given more than once"),
        (["chaser"], "must name at least two controllers; got 1"),
        ("chaser,behaviours-best", "must be a list of controller names"),
        ([3, "chaser"], "unknown controller 3"),
    ],
)
def test_bad_players_are_refused(players, message):
    with pytest.raises(InputError, match=message):
        check_players(players)


def test_a_team_of_an_unknown_controller_is_refused():
    platform = SimulatedPlatform(1, 2, seed=0)
    with pytest.raises(InputError, match="unknown controller 'nobody'"):
        build_team("nobody", platform, np.array([0]))


def test_build_team_gives_each_controller_its_own_kind():
    platform = SimulatedPlatform(1, 2, seed=0)
    teams = {name: build_team(name, platform, np.array([1])) for name in CONTROLLERS}
    assert type(teams["chaser"].controller).__name__ == "Chaser"
    assert type(teams["behaviours-best"].controller).__name__ == "Player"
    # The truth team reads the true labels of its own robot only.
    observation = platform.observe().take(np.array([1]))
    np.testing.assert_array_equal(
        teams["behaviours-truth"].perceive(observation).labels, platform.truth.labels[[1]]
    )


# --- the team split -------------------------------------------------------------------------------


class _Spy:
    """A controller that records what it is given and drives its robots at a fixed speed."""

    def __init__(self, speed: float) -> None:
        self.speed = speed
        self.seen: list[tuple[np.ndarray, int]] = []
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def step(self, observation: Observation, percept: Percept) -> MotionRequest:
        self.seen.append((observation.scanline.copy(), len(percept)))
        return MotionRequest(np.full((len(observation), 2), self.speed))


def test_each_controller_gets_only_its_own_teams_frames_and_drives_only_its_robots():
    platform = SimulatedPlatform(3, 2, seed=4)
    spies = (_Spy(0.1), _Spy(-0.1))
    robots = (np.array([0, 2, 4]), np.array([1, 3, 5]))
    teams = [
        Team("a", robots[0], spies[0], lambda obs: Percept.from_labels(np.zeros((len(obs), 64)))),
        Team("b", robots[1], spies[1], lambda obs: Percept.from_labels(np.zeros((len(obs), 64)))),
    ]
    split = TeamSplit(teams)
    frames, requests = [], []

    def acted(loop, now):
        frames.append(now.observation.scanline.copy())
        requests.append(now.request.wheel_speeds.copy())

    ControlLoop(platform, split, split.perceive, LoopHooks(acted=acted)).run(steps=3)
    for spy, rows in zip(spies, robots, strict=True):
        assert len(spy.seen) == 3
        for (scan, n_percept), full in zip(spy.seen, frames, strict=True):
            np.testing.assert_array_equal(scan, full[rows])
            assert n_percept == 3
    for request in requests:
        np.testing.assert_array_equal(request[:, 0], [0.1, -0.1, 0.1, -0.1, 0.1, -0.1])
    split.reset()
    assert [spy.resets for spy in spies] == [1, 1]


@pytest.mark.parametrize(
    ("robots", "message"),
    [
        (([0, 1], [1]), "each robot in exactly one team"),
        (([0], [2]), "must cover robots 0..1"),
        (([], []), "each robot in exactly one team"),
    ],
)
def test_a_split_that_does_not_cover_the_robots_once_is_refused(robots, message):
    teams = [Team(str(i), np.array(r, dtype=int), _Spy(0.0), len) for i, r in enumerate(robots)]
    with pytest.raises(InputError, match=message):
        TeamSplit(teams)


# --- the side swap and the pinned counts ----------------------------------------------------------


def _fields(result: PairingResults) -> dict[str, list[int]]:
    names = ("a_team", "kickoff", "goals_a", "goals_b", "own_goals_a", "own_goals_b")
    return {name: getattr(result, name).tolist() for name in names}


def test_a_swapped_batch_is_the_same_kickoffs_with_the_controllers_exchanged():
    kwargs = {"n_matches": 2, "duration": 3.0, "seed": 11}
    swapped = play_pairing("behaviours-truth", "chaser", swapped=True, **kwargs)
    exchanged = play_pairing("chaser", "behaviours-truth", **kwargs)
    assert swapped.a_team.tolist() == [1, 1] and exchanged.a_team.tolist() == [0, 0]
    # The same scenes and noise with the controllers on the other robots: the same match.
    np.testing.assert_array_equal(swapped.goals_a, exchanged.goals_b)
    np.testing.assert_array_equal(swapped.own_goals_b, exchanged.own_goals_a)
    teams = []
    play_pairing(
        "behaviours-truth",
        "chaser",
        swapped=True,
        on_step=lambda platform, split, now: teams.append([t.name for t in split.teams]),
        **kwargs,
    )
    assert teams[0] == ["chaser", "behaviours-truth"]  # team 0 (robot 0 of each match): B


def test_both_sides_in_one_batch_replay_each_kickoff_with_the_controllers_exchanged():
    starts, teams = [], []

    def first_step(platform, split, now):
        if now.index == 0:
            starts.append((now.observation.placement.copy(), platform.truth.ball_xy.copy()))
            teams.append([(t.name, t.robots.tolist()) for t in split.teams])

    both = play_pairing(
        "behaviours-truth", "chaser", 2, 1.0, 11, both_sides=True, on_step=first_step
    )
    assert both.a_team.tolist() == [0, 0, 1, 1] and both.kickoff.tolist() == [0, 1, 0, 1]
    # Robots 0..7: match m's robots are 2m and 2m + 1; A plays team 0, then team 1.
    assert teams[0] == [("behaviours-truth", [0, 2, 5, 7]), ("chaser", [1, 3, 4, 6])]
    placement, ball = starts[0]
    # Matches 2 and 3 start where matches 0 and 1 do: the same robots' poses, the same ball.
    np.testing.assert_array_equal(placement[4:], placement[:4])
    np.testing.assert_array_equal(ball[2:], ball[:2])
    with pytest.raises(InputError, match="not with swapped"):
        play_pairing("behaviours-truth", "chaser", 2, 1.0, 11, both_sides=True, swapped=True)


def test_episodes_are_put_side_by_side():
    mixed = replace(
        _hand_made(),
        a_team=np.array([0, 1, 0, 1, 0, 1]),
        kickoff=np.array([0, 0, 1, 1, 2, 2]),
    )
    ordered = mixed.by_side()
    assert ordered.a_team.tolist() == [0, 0, 0, 1, 1, 1]
    assert ordered.kickoff.tolist() == [0, 1, 2, 0, 1, 2]
    assert ordered.goals_a.tolist() == [3, 0, 0, 1, 2, 1]


TINY = TournamentConfig(
    players=("behaviours-truth", "chaser"), episodes=4, duration=20.0, seed=13, workers=1
)


@pytest.fixture(scope="module")
def tiny():
    return run_tournament(TINY, quiet=True)


def test_a_tiny_seeded_tournament_is_pinned(tiny):
    (result,) = tiny.results
    assert (result.a, result.b) == ("behaviours-truth", "chaser")
    assert _fields(result) == PINNED_TINY
    counts = {m: tiny.find(result.a, result.b, m).value for m in ("wins", "draws", "losses")}
    assert counts == PINNED_TINY_COUNTS


#: Seed 13: the chaser's own goal in episode 0 counts for A's team (the rules), winning it 1–0;
#: counting it for its scorer would make episode 0 a loss. In episode 2 (kick-off 0 again, the
#: sides swapped) the chaser scores, a goal conceded by A. (Re-pinned, from seed 5, when the
#: tournament came to play both sides of a kick-off in one batch.)
PINNED_TINY = {
    "a_team": [0, 0, 1, 1],
    "kickoff": [0, 1, 0, 1],
    "goals_a": [1, 0, 0, 0],
    "goals_b": [0, 0, 1, 0],
    "own_goals_a": [0, 0, 0, 0],
    "own_goals_b": [1, 0, 0, 0],
}
PINNED_TINY_COUNTS = {"wins": 1.0, "draws": 2.0, "losses": 1.0}


def test_worker_processes_give_the_same_figures(tiny):
    (result,) = play_tournament(replace(TINY, workers=2), quiet=True)
    assert _fields(result) == _fields(tiny.results[0])


def test_the_tournament_plays_both_sides_of_every_kickoff(tiny):
    (result,) = tiny.results
    assert result.a_team.tolist() == [0, 0, 1, 1]
    assert result.kickoff.tolist() == [0, 1, 0, 1]
    assert len(play_tournament(TINY, quiet=True)) == 1


# --- the summary and the table --------------------------------------------------------------------


def _hand_made() -> PairingResults:
    return PairingResults(
        a="behaviours-best",
        b="chaser",
        duration=120.0,
        a_team=np.array([0, 0, 0, 1, 1, 1]),
        kickoff=np.array([0, 1, 2, 0, 1, 2]),
        goals_a=np.array([3, 1, 0, 2, 0, 1]),
        goals_b=np.array([1, 1, 2, 0, 0, 0]),
        own_goals_a=np.array([0, 1, 0, 0, 0, 0]),
        own_goals_b=np.array([1, 0, 0, 0, 0, 0]),
    )


def test_a_pairing_is_summarised_as_wins_draws_losses_and_a_paired_goal_difference():
    records = {r.metric: r for r in summarise_pairing(_hand_made(), seed=0)}
    assert {m: records[m].value for m in ("wins", "draws", "losses")} == {
        "wins": 3.0,
        "draws": 2.0,
        "losses": 1.0,
    }
    assert records["goals_total"].value == 7.0 and records["conceded_total"].value == 4.0
    gd = records["goal_difference"]
    assert gd.value == pytest.approx(0.5) and gd.n == 3  # resampled by kick-off: 3 of them
    # The kick-offs' means are 2, 0 and -0.5; resampling the episodes (2, 0, -2, 2, 0, 1) would
    # reach below -0.5.
    assert (gd.low, gd.high) == (-0.5, 2.0)
    assert records["own_goal_share"].value == pytest.approx(100 / 6)
    assert records["own_goal_share"].low == pytest.approx(3.0053369748306635)
    assert records["opponent_own_goal_share"].value == pytest.approx(100 / 6)
    assert {r.dataset for r in records.values()} == {"tournament:behaviours-best-v-chaser"}


def test_the_table_prints_every_pairing_and_the_verdicts(tiny, capsys):
    print_tournament(tiny)
    out = capsys.readouterr().out
    assert "4 episodes of 20 s per pairing (2 random kick-offs" in out
    row = next(line for line in out.splitlines() if line.startswith("behaviours-truth v chaser"))
    assert row.split()[3:8] == ["4", "1", "2", "1", "1–1"]
    assert "behaviours-truth own goals against chaser: 0 % of episodes (target ≤ 3 %): met" in out


# --- configuration and the command line -----------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"episodes": 3}, "TournamentConfig.episodes must be even"),
        ({"episodes": 0}, "TournamentConfig.episodes must be an integer ≥ 2"),
        ({"episodes": 20_000}, "TournamentConfig.episodes must be at most 10000"),
        ({"duration": 0.0}, "TournamentConfig.duration"),
        ({"duration": 4000.0}, "TournamentConfig.duration must be <= 3600"),
        ({"players": ("chaser",)}, "TournamentConfig.players must name at least two"),
        ({"seed": -1}, "TournamentConfig.seed"),
        ({"kickoff": "centre"}, "TournamentConfig.kickoff must be one of rules, random"),
        ({"workers": 0}, "TournamentConfig.workers"),
        ({"behaviour": None}, "TournamentConfig.behaviour must be a BehaviourConfig"),
    ],
)
def test_tournament_config_rejects_bad_values(kwargs, message):
    with pytest.raises(InputError, match=message):
        TournamentConfig(**kwargs)


def test_the_default_config_is_the_commands():
    config = TournamentConfig()
    assert (config.players, config.episodes, config.duration) == (DEFAULT_PLAYERS, 50, 120.0)
    assert config.pairings == (
        ("behaviours-best", "behaviours-truth"),
        ("behaviours-best", "chaser"),
        ("behaviours-best", "policy"),
        ("behaviours-truth", "chaser"),
        ("behaviours-truth", "policy"),
        ("chaser", "policy"),
    )
    assert config.behaviour is DEFAULT_BEHAVIOUR


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--episodes", "3"], "--episodes must be even"),
        (["--episodes", "0"], "--episodes must be an integer ≥ 2"),
        (["--episodes", "1000000"], "--episodes must be at most 10000"),
        (["--duration", "0"], "--duration"),
        (["--duration", "nan"], "--duration"),
        (["--duration", "1e300"], "--duration must be at most 3600 seconds"),
        (["--players", "chaser,striker"], "--players: unknown controller 'striker'; known:"),
        (["--players", "chaser"], "--players must name at least two controllers"),
        (["--players", "chaser,chaser"], "--players: 'chaser' is given more than once"),
        (["--players", "chaser,,behaviours-best"], "--players: unknown controller ''"),
        (["--workers", "0"], "--workers"),
        (["--workers", "65"], "--workers must be at most 64"),
        (["--seed", "-1"], "--seed"),
        (["--json", "t.png"], "--json must end in .json"),
        (["--json", "missing/t.json"], "folder missing does not exist"),
    ],
)
def test_cli_errors_exit_2_with_one_line(argv, message, capsys):
    assert main(["tournament", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_cli_tournament_tiny_run(capsys, tmp_path):
    out = tmp_path / "t.json"
    argv = ["tournament", "--players", "behaviours-truth,chaser", "-n", "2", "--duration", "1"]
    assert main([*argv, "--workers", "1", "-q", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "behaviours-truth v chaser" in printed and f"wrote {out}" in printed
    records = json.loads(out.read_text())
    assert {r["metric"] for r in records} == {
        "wins",
        "draws",
        "losses",
        "goals_total",
        "conceded_total",
        "goal_difference",
        "own_goal_share",
        "opponent_own_goal_share",
    }


def test_a_verdict_counts_one_point_in_the_singular(capsys):
    # 1 own goal in 26 episodes: 3.8 % (printed 4 %), 0.8 points over the target of 3 %.
    n = 26
    one = np.zeros(n, dtype=np.int64)
    one[0] = 1
    result = PairingResults(
        a="behaviours-best",
        b="chaser",
        duration=20.0,
        a_team=np.arange(n) % 2,
        kickoff=np.arange(n) // 2,
        goals_a=np.ones(n, dtype=np.int64),
        goals_b=np.zeros(n, dtype=np.int64),
        own_goals_a=one,
        own_goals_b=np.zeros(n, dtype=np.int64),
    )
    config = TournamentConfig(players=("behaviours-best", "chaser"), episodes=n, duration=20.0)
    study = TournamentStudy(config, (result,), summarise_pairing(result, seed=0))
    print_tournament(study)
    out = capsys.readouterr().out
    assert "behaviours-best own goals against chaser: 4 % of episodes (target ≤ 3 %): " in out
    assert "missed by 1 point\n" in out
    assert "behaviours-best beats chaser" in out
