"""The tracking recogniser, the sequence benchmark and the command lines that run them."""

from __future__ import annotations

import copy
import json
from dataclasses import replace

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import save_npz
from linescan.data.protocols import large_test, paper_train
from linescan.errors import InputError
from linescan.evaluation.sequences import (
    SPLITS,
    SequenceBenchmarkConfig,
    run_sequence_benchmark,
    sequence_splits,
    sequence_table,
)
from linescan.labels import Label
from linescan.modeling.odometry import encoder_turn_rates
from linescan.modeling.tracking import (
    DEFAULT_TRACKING,
    MOTION_TRACKING,
    TrackingConfig,
    TrackingRecogniser,
    decide_sequence,
    episode_grid,
    inner_answer,
    tracking_config_for,
)
from linescan.perception import make_recogniser
from linescan.platform.simulated import robot_description
from linescan.play.episodes import EpisodeSpec, episodes

SMALL = EpisodeSpec(frames_per_episode=30)


@pytest.fixture(scope="module")
def small():
    return episodes(7, n=120, spec=SMALL)


@pytest.fixture(scope="module")
def fuzzy():
    train = paper_train(0)
    return make_recogniser("fuzzy-v2").fit(train.scanlines, train.labels)


@pytest.fixture(scope="module")
def tracked(small, fuzzy):
    recogniser = TrackingRecogniser(fuzzy, robot_description())
    return recogniser.track_sequence(small.scanlines, small.encoders, small.time, small.episode)


def test_config_defaults_are_pinned():
    cfg = DEFAULT_TRACKING
    assert (cfg.report_tentative, cfg.coast_predicted) == (False, True)
    assert (cfg.edge_threshold, cfg.min_width_ratio, cfg.max_width_ratio) == (0.15, 0.4, 2.5)
    assert (cfg.min_region_mean, cfg.search_bearing_sd, cfg.steady_turn_rate) == (0.3, 0.04, 2.0)
    assert (cfg.sure_evidence, cfg.steady_evidence, cfg.track_evidence) == (None, 0.7, None)
    # over a recogniser that reads the turn rate
    assert (MOTION_TRACKING.sure_evidence, MOTION_TRACKING.track_evidence) == (0.7, 0.85)
    assert MOTION_TRACKING == replace(cfg, sure_evidence=0.7, track_evidence=0.85)


@pytest.mark.parametrize(
    "change",
    [
        {"report_tentative": 1},
        {"edge_threshold": 0.0},
        {"min_width_ratio": 3.0},
        {"min_region_mean": float("nan")},
        {"max_width_ratio": "2"},
        {"sure_evidence": -0.5},
        {"sure_evidence": 1.5},
        {"steady_evidence": None},
        {"steady_evidence": 2.0},
        {"track_evidence": 1.01},
        {"track_evidence": "0.8"},
    ],
)
def test_config_refuses_bad_values(change):
    with pytest.raises(InputError, match="TrackingConfig"):
        TrackingConfig(**change)


def test_decide_sequence_is_the_walk_behind_track_sequence(small, fuzzy, tracked):
    from linescan.modeling.ball_track import DEFAULT_BALL_TRACK
    from linescan.perception.edges import find_regions

    x = small.scanlines / 255.0
    rates = encoder_turn_rates(small.encoders, small.time, small.episode, robot_description())
    base, evidence = inner_answer(fuzzy, x, rates)
    seen, extent, centre, status, in_view = decide_sequence(
        base,
        find_regions(x, DEFAULT_TRACKING.edge_threshold),
        evidence,
        rates,
        small.encoders,
        small.time,
        small.episode,
        robot_description(),
        DEFAULT_BALL_TRACK,
        DEFAULT_TRACKING,
    )
    np.testing.assert_array_equal(seen, tracked.percept.ball_seen)
    np.testing.assert_array_equal(extent[seen], tracked.percept.ball_extent[seen])
    assert (extent[~seen] == -1).all()
    np.testing.assert_array_equal(centre, tracked.track_centre)
    np.testing.assert_array_equal(status, tracked.track_status)
    np.testing.assert_array_equal(in_view, tracked.track_in_view)


def test_episode_grid_lays_out_frames_by_episode_and_step():
    grid = episode_grid(np.array([4, 4, 4, 7, 9, 9]))
    assert grid.tolist() == [[0, 1, 2], [3, -1, -1], [4, 5, -1]]


def test_golden_counts_on_a_small_run(small, fuzzy, tracked):
    base = fuzzy.predict(small.scanlines)
    percept = tracked.percept
    no_ball = small.ball_extent[:, 0] < 0
    assert int(base.ball_seen.sum()) == 48
    # Re-pinned when a steady robot's first sightings became reported at once, refusals had to
    # agree with each other to restart a track, confirm_hits became 3 and a track vaguer than
    # gate_bearing_sd stopped taking in measurements.
    assert int(percept.ball_seen.sum()) == 28
    assert int(base.ball_seen[no_ball].sum()) == 36
    assert int(percept.ball_seen[no_ball].sum()) == 20
    assert int((tracked.track_status == 2).sum()) == 72
    assert int(tracked.track_in_view.sum()) == 21


def test_the_percept_is_consistent(small, tracked):
    percept = tracked.percept
    assert len(percept) == len(small)
    assert np.array_equal(np.isnan(percept.ball_centre), ~percept.ball_seen)
    assert np.all(percept.ball_extent[~percept.ball_seen] == -1)
    columns = np.arange(64)
    ball = percept.labels == Label.BALL
    inside = (columns >= percept.ball_extent[:, :1]) & (columns <= percept.ball_extent[:, 1:])
    assert not np.any(ball & ~inside)
    assert np.all(np.isfinite(tracked.track_centre))


def test_tracking_cuts_false_balls(small, fuzzy, tracked):
    no_ball = small.ball_extent[:, 0] < 0
    base = fuzzy.predict(small.scanlines)
    assert tracked.percept.ball_seen[no_ball].sum() < base.ball_seen[no_ball].sum()


def test_reporting_tentative_balls_keeps_more_of_them(small, fuzzy, tracked):
    eager = TrackingRecogniser(
        fuzzy, robot_description(), config=TrackingConfig(report_tentative=True)
    )
    percept = eager.predict_sequence(small.scanlines, small.encoders, small.time, small.episode)
    assert percept.ball_seen.sum() > tracked.percept.ball_seen.sum()


def test_bad_input(small, fuzzy):
    recogniser = TrackingRecogniser(fuzzy, robot_description())
    with pytest.raises(InputError, match="must have shapes"):
        recogniser.predict_sequence(small.scanlines, small.encoders[:5], small.time, small.episode)
    neural = make_recogniser("neural")
    train = paper_train(0)
    neural.set_params(n_epochs=10).fit(train.scanlines, train.labels)
    with pytest.raises(InputError, match="labels no pixels"):
        TrackingRecogniser(neural, robot_description()).predict_sequence(
            small.scanlines, small.encoders, small.time, small.episode
        )
    with pytest.raises(InputError, match="must be a Recogniser"):
        TrackingRecogniser("fuzzy-v2", robot_description())
    with pytest.raises(InputError, match="TrackingConfig"):
        TrackingRecogniser(fuzzy, robot_description(), config={"report_tentative": True})


def test_splits(small):
    splits = sequence_splits(small)
    assert tuple(splits) == SPLITS
    assert np.array_equal(splits["stationary"], ~splits["turning"])
    assert np.array_equal(splits["no-ball"], small.ball_extent[:, 0] < 0)
    assert int(splits["entering-leaving"].sum()) == 10
    assert int(splits["occluded"].sum()) == 10
    with pytest.raises(InputError, match="carry no turn_rate"):
        sequence_splits(type(small)(small.scanlines, labels=small.labels))


def test_sequence_benchmark_on_a_tiny_run():
    config = SequenceBenchmarkConfig(
        methods=("fuzzy-v2",), train_seed=5, train_frames=100, test_seeds=(6,), test_frames=100
    )
    result = run_sequence_benchmark(config, quiet=True)
    assert result.methods == ("fuzzy-v2", "fuzzy-v2+track")
    table = sequence_table(result, 6)
    assert table[0] == ["", "fuzzy-v2", "fuzzy-v2+track"]
    assert table[1][0] == "ball location (all, 100 frames)"
    cell = result.find("fuzzy-v2+track", "ball_location", "all", 6)
    assert table[1][2] == f"{cell.value:.1f} [{cell.low:.1f}–{cell.high:.1f}]"
    false = result.find("fuzzy-v2", "false_ball", "no-ball", 6)
    presence = result.find("fuzzy-v2", "ball_presence", "no-ball", 6)
    assert false.value == pytest.approx(100.0 - presence.value)
    # By default the recogniser for a moving robot, the recommended one and the paper's best two.
    default = ("pixelnet-motion", "pixelnet-sim", "neuro-fuzzy", "fuzzy-v2")
    assert SequenceBenchmarkConfig().methods == default
    with pytest.raises(InputError, match="also a test seed"):
        SequenceBenchmarkConfig(train_seed=6, test_seeds=(6,))
    with pytest.raises(InputError, match="unknown method"):
        SequenceBenchmarkConfig(methods=("nope",))


def test_evaluate_track_cli(small, tmp_path, capsys):
    data = tmp_path / "ep.npz"
    save_npz(small, data)
    png, out = tmp_path / "seq.png", tmp_path / "seq.json"
    options = ["--track", "--method", "fuzzy-v2", "--png", str(png), "--episode", "2"]
    assert main(["evaluate", str(data), *options, "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "fuzzy-v2+track" in printed and "false ball (no-ball" in printed
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    records = json.loads(out.read_text())
    assert {r["method"] for r in records} == {"fuzzy-v2", "fuzzy-v2+track"}


def test_evaluate_track_cli_errors(small, tmp_path, capsys):
    data = tmp_path / "ep.npz"
    save_npz(small, data)
    assert main(["evaluate", str(data), "--png", str(tmp_path / "x.png")]) == 2
    assert "needs --track" in capsys.readouterr().err
    assert (
        main(
            ["evaluate", str(data), "--track", "--png", str(tmp_path / "x.png"), "--episode", "99"]
        )
        == 2
    )
    assert "no episode 99" in capsys.readouterr().err
    flat = tmp_path / "flat.npz"
    save_npz(type(small)(small.scanlines, labels=small.labels), flat)
    assert main(["evaluate", str(flat), "--track"]) == 2
    assert "not a sequence" in capsys.readouterr().err


def test_benchmark_episodes_cli_errors(capsys):
    assert main(["benchmark", "--episodes", "--robustness"]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["benchmark", "--episodes", "--large", "0"]) == 2
    assert main(["benchmark", "--episodes", "--png", "x.png"]) == 2
    assert "--png does not apply" in capsys.readouterr().err


def test_search_turns_to_the_side_the_ball_left_by():
    from khepera import KHEPERA, PITCH, observation
    from linescan.behaviour import Player
    from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, Side
    from linescan.representations.percept import Percept

    player = Player(KHEPERA, PITCH, ball_track=DEFAULT_BALL_TRACK)
    labels = np.zeros((1, 64), dtype=np.int8)
    labels[0, 40:46] = Label.BALL
    seen, empty = Percept.from_labels(labels), Percept.from_labels(np.zeros((1, 64), np.int8))
    start = observation(time=0.0, placement=[-0.2, 0.0, 0.0])
    player.step(start, seen)
    player.step(observation(time=0.05), seen)
    # Turning left on the spot carries the ball out by the right.
    wheel = round(0.6 * 0.026 / KHEPERA.pulse_length)
    for k in range(2, 8):
        obs = observation(time=0.05 * k, encoders=[[-(k - 1) * wheel, (k - 1) * wheel]])
        player.step(obs, empty)
    assert player.situation.track.left_side[0] == Side.RIGHT
    search = next(b for b in player.arbiter.behaviours if b.name == "search")
    search.start(player.situation, np.array([True]))
    assert search._direction[0] == -1.0
    with pytest.raises(InputError, match="ball_track must be"):
        Player(KHEPERA, PITCH, ball_track={"gate": 3.0})


def test_search_comparison_on_a_tiny_run():
    from linescan.evaluation.search import SEARCH_ARMS, compare_search, search_table

    comparison = compare_search(n_matches=2, duration=3.0, seed=1, method="fuzzy-v2")
    assert SEARCH_ARMS == ("no ball model", "ball memory", "ball track")
    assert set(comparison.search_time) == set(SEARCH_ARMS) == set(comparison.out_of_view)
    for arm in SEARCH_ARMS:
        assert np.all((comparison.out_of_view[arm] >= 0) & (comparison.out_of_view[arm] <= 1))
        assert np.all((comparison.searching[arm] >= 0) & (comparison.searching[arm] <= 1))
    rows = search_table(comparison)
    assert rows[0] == ["", *SEARCH_ARMS]
    assert rows[1][0].startswith("search spell")
    assert rows[2][0].startswith("ball out of view")
    metrics = {r.metric for r in comparison.records}
    assert metrics >= {"search_time", "out_of_view", "searching", "time_to_ball", "goals"}
    assert {"out_of_view_change_vs_none", "out_of_view_change_vs_memory"} <= metrics
    change = next(r for r in comparison.records if r.metric == "out_of_view_change_vs_none")
    track, none = comparison.out_of_view["ball track"], comparison.out_of_view["no ball model"]
    assert change.value == pytest.approx(100 * (track - none).mean() / none.mean())
    with pytest.raises(InputError, match="duration"):
        compare_search(n_matches=1, duration=0.0)


def test_benchmark_episodes_cli_on_a_tiny_run(capsys, tmp_path):
    out = tmp_path / "seq.json"
    options = ["--episodes", "--large", "100", "--large-seed", "7", "--methods", "fuzzy-v2", "-q"]
    assert main(["benchmark", *options, "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "episodes seed 7 (100 frames)" in printed and "fuzzy-v2+track" in printed
    records = json.loads(out.read_text())
    assert {r["dataset"] for r in records} == {f"episodes:{s}" for s in SPLITS}


def test_match_condition_e_plays_with_the_ball_track():
    from linescan.play.match import CONDITIONS, conditions_for, play_matches

    assert CONDITIONS == ("percept", "truth", "fuzzy-v2", "1v1", "track", "no-model", "policy")
    condition = conditions_for("fuzzy-v2")["track"]
    assert condition.ball_track and not conditions_for("fuzzy-v2")["percept"].ball_track
    trackers = []
    play_matches(
        condition,
        1,
        0.2,
        0,
        on_step=lambda platform, player, percept: trackers.append(player.tracker),
    )
    assert trackers and all(t is not None for t in trackers)


def test_match_condition_f_plays_with_no_ball_model():
    from linescan.play.match import conditions_for, play_matches

    condition = conditions_for("fuzzy-v2")["no-model"]
    assert not condition.ball_memory and not condition.ball_track
    assert conditions_for("fuzzy-v2")["percept"].ball_memory
    memories = []
    result = play_matches(
        condition,
        1,
        0.2,
        0,
        on_step=lambda platform, player, percept: memories.append(player.ball_memory.keep),
    )
    assert memories and not any(memories)
    assert result.out_of_view.shape == (1,) and 0 <= result.out_of_view[0] <= 1


def test_sequence_benchmark_resolves_best():
    from linescan.perception.registry import resolve_method

    config = SequenceBenchmarkConfig(methods=("best", "fuzzy-v2"))
    assert config.methods == (resolve_method("best"), "fuzzy-v2")


def test_unconfirmed_balls_are_reported_only_while_the_robot_turns_slowly(small, fuzzy, tracked):
    seen, status = tracked.percept.ball_seen, tracked.track_status
    robot = robot_description()
    pulse_turn = robot.pulse_length / robot.wheel_base
    turned = np.diff(small.encoders, axis=0) @ np.array([-1.0, 1.0]) * pulse_turn
    rate = np.r_[0.0, turned / np.diff(small.time)]
    first = np.r_[True, small.episode[1:] != small.episode[:-1]]
    rate[first] = 0.0
    unconfirmed = seen & (status != 2)
    assert unconfirmed.any()
    assert np.all(np.abs(rate[unconfirmed]) <= DEFAULT_TRACKING.steady_turn_rate + 1e-9)
    # Without the steady rule (rate 0 allows none but standing still) fewer are reported.
    strict = TrackingRecogniser(
        fuzzy, robot, config=TrackingConfig(steady_turn_rate=0.0)
    ).track_sequence(small.scanlines, small.encoders, small.time, small.episode)
    assert strict.percept.ball_seen.sum() < seen.sum()


def hooked(recogniser, probability):
    """``recogniser`` with the evidence hook, its ball probability ``probability(scanlines)``."""
    twin = copy.copy(recogniser)
    twin.predict_with_ball_probability = lambda x: (recogniser.predict(x), probability(x))
    return twin


def test_inner_answer_without_the_hook_is_predict_and_nan(small, fuzzy):
    x = small.scanlines / 255.0
    percept, evidence = inner_answer(fuzzy, x)
    assert np.array_equal(percept.labels, fuzzy.predict(x).labels)
    assert evidence.shape == (len(small),) and np.isnan(evidence).all()


def test_inner_answer_is_the_mean_probability_over_the_reported_ball(small, fuzzy):
    x = small.scanlines / 255.0
    base = fuzzy.predict(small.scanlines)
    percept, evidence = inner_answer(hooked(fuzzy, lambda x: x), x)
    assert np.array_equal(percept.ball_extent, base.ball_extent)
    assert base.ball_seen.any()
    for frame in range(len(small)):
        if base.ball_seen[frame]:
            first, last = base.ball_extent[frame]
            assert evidence[frame] == pytest.approx(x[frame, first : last + 1].mean())
        else:
            assert np.isnan(evidence[frame])


@pytest.mark.parametrize(
    ("probability", "message"),
    [
        (lambda x: x[:, :10], "must give probabilities of shape"),
        (lambda x: x + 1.0, "on \\[0, 1\\]"),
        (lambda x: np.full(x.shape, np.nan), "not be NaN"),
    ],
)
def test_inner_answer_refuses_a_bad_hook(small, fuzzy, probability, message):
    with pytest.raises(InputError, match=message):
        inner_answer(hooked(fuzzy, probability), small.scanlines / 255.0)


def run_tracked(recogniser, small, config=DEFAULT_TRACKING):
    tracker = TrackingRecogniser(recogniser, robot_description(), config=config)
    return tracker.predict_sequence(small.scanlines, small.encoders, small.time, small.episode)


def test_a_ball_the_inner_recogniser_is_sure_of_is_reported_whatever_the_track_says(
    small, fuzzy, tracked
):
    sure = run_tracked(
        hooked(fuzzy, lambda x: np.ones_like(x)), small, TrackingConfig(sure_evidence=0.9)
    )
    plain = tracked.percept.ball_seen
    # Every ball of the inner recogniser is reported (fast first sightings, refused balls), and
    # every ball the track reported without the hook.
    assert np.all(sure.ball_seen[fuzzy.predict(small.scanlines).ball_seen])
    assert np.all(sure.ball_seen[plain])
    assert int(sure.ball_seen.sum()) - int(plain.sum()) == 20
    # Off by default: the same sure recogniser changes nothing then.
    assert np.array_equal(
        run_tracked(hooked(fuzzy, lambda x: np.ones_like(x)), small).ball_seen, plain
    )


def test_weak_evidence_withholds_a_steady_first_sighting(small, fuzzy, tracked):
    doubtful = run_tracked(hooked(fuzzy, lambda x: np.full(x.shape, 0.5)), small)
    plain = tracked.percept.ball_seen
    assert not np.any(doubtful.ball_seen & ~plain)
    assert int(plain.sum()) - int(doubtful.ball_seen.sum()) == 11
    # A confirmed track still reports what it takes in.
    assert doubtful.ball_seen.any()


def same_percept(one, other):
    return all(
        np.array_equal(getattr(one, name), getattr(other, name), equal_nan=True)
        for name in ("ball_seen", "ball_centre", "ball_extent", "labels", "ball_distance")
    )


def test_the_shipped_and_fitted_recognisers_give_ball_probabilities(small):
    from linescan.perception.neurofuzzy import NeuroFuzzyRecogniser

    x = small.scanlines / 255.0
    net = make_recogniser("pixelnet-sim")
    percept, probability = net.predict_with_ball_probability(small.scanlines)
    assert same_percept(percept, net.predict(small.scanlines))
    scores = net.scores(x).astype(np.float64)
    softmax = np.exp(scores) / np.exp(scores).sum(axis=-1, keepdims=True)
    assert np.allclose(probability, softmax[..., Label.BALL])
    train = paper_train(0)
    fuzzy_net = NeuroFuzzyRecogniser(n_steps=3).fit(train.scanlines, train.labels)
    percept, probability = fuzzy_net.predict_with_ball_probability(x)
    assert same_percept(percept, fuzzy_net.predict(x))
    regions = fuzzy_net.regions(x)
    ball = fuzzy_net.probabilities(regions)[:, fuzzy_net.classes.index(Label.BALL)]
    assert probability.shape == x.shape
    assert np.allclose(probability, regions.paint(ball))
    assert ((probability >= 0) & (probability <= 1)).all()


@pytest.mark.parametrize("method", ["pixelnet", "neuro-fuzzy"])
def test_the_hook_needs_a_fitted_model(small, method):
    from linescan.errors import NotFittedError

    with pytest.raises(NotFittedError, match="fitted"):
        make_recogniser(method).predict_with_ball_probability(small.scanlines)


def test_error_breakdown_counts_every_wrong_frame_once(small, fuzzy, tracked):
    from dataclasses import replace

    from linescan.evaluation.benchmark import score_set
    from linescan.evaluation.sequences import error_breakdown

    splits = sequence_splits(small)
    single = fuzzy.predict(small.scanlines)
    table = error_breakdown(small, single, tracked, splits)
    wrong = ~score_set(small, tracked.percept).ball_location_ok
    assert sum(table.values()) == int(wrong.sum()) == 31
    counts = list(table.values())
    assert counts == sorted(counts, reverse=True)
    for error, inner, before, turn, split in table:
        assert error in ("miss", "false", "misplaced") and inner in ("none", "right", "wrong")
        assert before in ("none", "tentative", "confirmed") and turn in ("fast", "slow")
        assert split in ("entering-leaving", "occluded", "-")
    assert next(iter(table.items())) == (("false", "wrong", "confirmed", "slow", "-"), 9)
    with pytest.raises(InputError, match="turn_rate"):
        error_breakdown(replace(small, turn_rate=None), single, tracked, splits)


def test_a_turn_input_inner_gets_the_encoders_turn_rate(small) -> None:
    from linescan.perception.pixelnet import PixelNetRecogniser

    frames = large_test(4243, n=40)
    inner = PixelNetRecogniser(
        n_epochs=2, copies=1, channels=6, dilations=(1, 2), augment="mirror", turn_input=True
    ).fit_frames(frames.scanlines / 255.0, frames.labels, turn_rate=np.linspace(0, 9, 40))
    tracker = TrackingRecogniser(inner, robot_description())
    rates = encoder_turn_rates(small.encoders, small.time, small.episode, robot_description())
    assert np.abs(rates).max() > 2.0  # the sequence turns
    single = tracker.predict_frames(small.scanlines, small.encoders, small.time, small.episode)
    np.testing.assert_array_equal(
        single.labels, inner.predict_turning(small.scanlines, rates).labels
    )
    # a recogniser without the input answers each frame as predict does
    fuzzy = make_recogniser("neuro-fuzzy").fit(*_paper_train_frames())
    plain = TrackingRecogniser(fuzzy, robot_description())
    np.testing.assert_array_equal(
        plain.predict_frames(small.scanlines, small.encoders, small.time, small.episode).labels,
        fuzzy.predict(small.scanlines).labels,
    )
    with pytest.raises(InputError, match="must have shapes"):
        tracker.predict_frames(small.scanlines, small.encoders[:3], small.time, small.episode)


def _paper_train_frames():
    train = paper_train(0)
    return train.scanlines, train.labels


def test_evaluate_cli_takes_sure_evidence_with_track_only(small, tmp_path, capsys) -> None:
    data = tmp_path / "seq.npz"
    save_npz(small, data)
    args = ["evaluate", str(data), "--method", "neuro-fuzzy"]
    assert main([*args, "--track", "--sure-evidence", "0.8"]) == 0
    assert "neuro-fuzzy+track" in capsys.readouterr().out
    assert main([*args, "--sure-evidence", "0.8"]) == 2
    assert "it needs --track" in capsys.readouterr().err
    assert main([*args, "--track", "--sure-evidence", "1.5"]) == 2
    assert "is a probability" in capsys.readouterr().err


def test_agreeing_sightings_add_up_their_evidence(small, fuzzy, tracked):
    # Each sighting 0.75 sure (log-odds 1.10): two agreeing ones make 2.20, which passes 0.85
    # (1.73) but not 0.95 (2.94), which takes three (3.30).
    fairly = hooked(fuzzy, lambda x: np.full(x.shape, 0.75))
    plain = tracked.percept.ball_seen
    assert np.array_equal(run_tracked(fairly, small).ball_seen, plain)
    two = run_tracked(fairly, small, TrackingConfig(track_evidence=0.85)).ball_seen
    three = run_tracked(fairly, small, TrackingConfig(track_evidence=0.95)).ball_seen
    assert not np.any(plain & ~two) and not np.any(three & ~two) and not np.any(plain & ~three)
    assert (int(two.sum()) - int(plain.sum()), int(three.sum()) - int(plain.sum())) == (8, 3)
    # No hook, no evidence: the rule never passes.
    unhooked = run_tracked(fuzzy, small, TrackingConfig(track_evidence=0.5)).ball_seen
    assert np.array_equal(unhooked, plain)


def test_the_defaults_follow_the_inner_recogniser(small, fuzzy):
    from linescan.perception.pixelnet import PixelNetRecogniser

    assert tracking_config_for(fuzzy) == DEFAULT_TRACKING
    turning = PixelNetRecogniser(turn_input=True, augment="mirror")
    assert tracking_config_for(turning) == MOTION_TRACKING
    assert TrackingRecogniser(turning, robot_description()).config == MOTION_TRACKING
    assert TrackingRecogniser(fuzzy, robot_description()).config == DEFAULT_TRACKING
    given = TrackingConfig(steady_turn_rate=1.0)
    assert TrackingRecogniser(turning, robot_description(), config=given).config == given


def test_the_command_lines_give_pixelnet_motion_the_files_turn_rates(small, tmp_path, capsys):
    data = tmp_path / "seq.npz"
    save_npz(small, data)
    assert main(["evaluate", str(data), "--track", "--method", "pixelnet-motion"]) == 0
    assert "pixelnet-motion+track" in capsys.readouterr().out
    out = tmp_path / "labels.npz"
    assert main(["predict", str(data), "--method", "pixelnet-motion", "--out", str(out)]) == 0
    model = make_recogniser("pixelnet-motion")
    told = model.predict_turning(small.scanlines, small.turn_rate).labels
    with np.load(out) as saved:
        np.testing.assert_array_equal(saved["labels"], told)
    assert not np.array_equal(told, model.predict(small.scanlines).labels)
