"""The neuro-fuzzy recogniser: features, the learned Takagi-Sugeno system, the one-ball filter."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import oracles
from linescan.data import paper_train
from linescan.errors import DataFileError, InputError
from linescan.labels import Label
from linescan.perception.edges import Regions, find_regions
from linescan.perception.neurofuzzy import (
    FEATURE_SETS,
    NeuroFuzzyRecogniser,
    TSKModel,
    one_ball_filter,
    region_features,
    region_targets,
)
from linescan.perception.registry import load_recogniser
from linescan.validation import as_scanlines
from recogniser_scenes import BALL_BEFORE_WALL, FLAT_WALL, SCENES, noisy_copies

W, B, G = Label.WALL, Label.BALL, Label.GOAL


@pytest.fixture(scope="module")
def trained() -> NeuroFuzzyRecogniser:
    train = paper_train(0)
    noisy, noisy_labels = noisy_copies(10)
    frames = np.concatenate([train.scanlines, noisy])
    labels = np.concatenate([train.labels, noisy_labels])
    return NeuroFuzzyRecogniser().fit(frames, labels)


@pytest.mark.parametrize("scene", list(SCENES))
def test_learns_the_hand_made_scenes(trained: NeuroFuzzyRecogniser, scene: str) -> None:
    grey, truth = SCENES[scene]
    percept = trained.predict(grey)  # one frame: a batch of one
    assert percept.labels.shape == (1, 64)
    has_ball = bool((truth == B).any())
    assert percept.ball_seen[0] == has_ball
    if has_ball:
        ball = np.flatnonzero(truth == B)
        assert ball[0] - 1 <= percept.ball_centre[0] <= ball[-1] + 1
    assert percept.goal_seen[0] == bool((truth == G).any())
    assert np.mean(percept.labels[0] == truth) >= 0.9


def test_beats_the_paper_on_fresh_data() -> None:
    from linescan.data import paper_test
    from linescan.evaluation import score_set, summarise

    train, test = paper_train(3), paper_test(3)
    model = NeuroFuzzyRecogniser(seed=3).fit(train.scanlines, train.labels)
    figures = {m.name: m.value for m in summarise(score_set(test, model.predict(test.scanlines)))}
    assert figures["ball_location"] >= 79.0 and figures["rate"] >= 90.0


# -- features and targets ---------------------------------------------------------------------
def test_features_of_a_ball_before_a_wall() -> None:
    regions = find_regions(as_scanlines(BALL_BEFORE_WALL[0]), 0.15)
    features = region_features(regions, FEATURE_SETS["context"])
    assert features.shape == (regions.first.size, len(FEATURE_SETS["context"]))
    by_name = dict(zip(FEATURE_SETS["context"], features.T, strict=True))
    np.testing.assert_allclose(by_name["mean"], regions.mean)
    np.testing.assert_allclose(by_name["width"], regions.width / 64)
    assert by_name["at_border"].tolist() == [1.0, 0.0, 1.0]
    assert by_name["left_contrast"][0] == 0.0 and by_name["right_contrast"][-1] == 0.0
    assert by_name["left_contrast"][1] < 0 and by_name["right_contrast"][1] < 0  # darker ball
    assert by_name["below_brightest"].min() == 0.0
    assert region_targets(regions, BALL_BEFORE_WALL[1][np.newaxis]).tolist() == [0, 1, 0]


def test_neighbour_features_stop_at_the_frame_border() -> None:
    # Two frames, two regions each, of different brightness: no feature may look across.
    scan = np.repeat([[0.5, 0.7], [0.2, 0.9]], 32, axis=1)
    regions = find_regions(scan, 0.15)
    assert regions.frame.tolist() == [0, 0, 1, 1]
    features = region_features(regions, FEATURE_SETS["context"])
    by_name = dict(zip(FEATURE_SETS["context"], features.T, strict=True))
    np.testing.assert_allclose(by_name["left_contrast"], [0.0, 0.2, 0.0, 0.7])
    np.testing.assert_allclose(by_name["right_contrast"], [-0.2, 0.0, -0.7, 0.0])
    np.testing.assert_allclose(by_name["below_brightest"], [0.2, 0.0, 0.7, 0.0])
    assert by_name["at_border"].tolist() == [1.0, 1.0, 1.0, 1.0]


def test_robot_pixels_count_as_wall() -> None:
    regions = find_regions(as_scanlines(FLAT_WALL[0]), 0.15)
    assert set(region_targets(regions, np.full((1, 64), Label.ROBOT)).tolist()) == {0}


# -- the Takagi-Sugeno system -----------------------------------------------------------------
def _small_model(rng: np.random.Generator) -> TSKModel:
    return TSKModel(rng.normal(size=(4, 3)), rng.normal(0, 0.3, (4, 3)), rng.normal(size=(4, 3)))


def test_scores_equal_the_layer_by_layer_formula() -> None:
    rng = np.random.default_rng(1)
    model, x = _small_model(rng), rng.normal(size=(20, 3))
    z = (x[:, None, :] - model.centre) / np.exp(model.log_width)
    firing = np.exp(-0.5 * (z**2).sum(axis=2))
    expected = (firing / firing.sum(axis=1, keepdims=True)) @ model.consequent
    np.testing.assert_allclose(model.scores(x), expected, rtol=1e-10)
    np.testing.assert_allclose(
        oracles.tsk_scores(x, model.centre, model.log_width, model.consequent), expected, rtol=1e-10
    )
    np.testing.assert_allclose(model.probabilities(x).sum(axis=1), 1.0)


def test_gradients_match_finite_differences() -> None:
    rng = np.random.default_rng(2)
    model, x = _small_model(rng), rng.normal(size=(15, 3))
    target, weight = rng.integers(0, 3, 15), np.full(15, 1 / 15)
    _, grads = model.loss_and_gradients(x, target, weight)
    for param, grad in zip((model.centre, model.log_width, model.consequent), grads, strict=True):
        for index in [(0, 0), (2, 1), (3, 2)]:
            saved = param[index]
            param[index] = saved + 1e-6
            up, _ = model.loss_and_gradients(x, target, weight)
            param[index] = saved - 1e-6
            down, _ = model.loss_and_gradients(x, target, weight)
            param[index] = saved
            assert grad[index] == pytest.approx((up - down) / 2e-6, rel=1e-5, abs=1e-9)


# -- the one-ball filter ----------------------------------------------------------------------
def _regions(widths_per_frame: list[list[int]]) -> Regions:
    frame, first, last, frame_start = [], [], [], [0]
    for f, widths in enumerate(widths_per_frame):
        assert sum(widths) == 64
        edges = np.cumsum([0, *widths])
        frame += [f] * len(widths)
        first += edges[:-1].tolist()
        last += (edges[1:] - 1).tolist()
        frame_start.append(frame_start[-1] + len(widths))
    n = len(frame)
    zeros = np.zeros(len(widths_per_frame), dtype=np.int64)
    return Regions(
        np.array(frame_start),
        np.array(frame),
        np.array(first),
        np.array(last),
        np.zeros(n),
        np.zeros(n),
        zeros,
        zeros,
    )


def test_filter_keeps_the_most_probable_of_two_balls() -> None:
    regions = _regions([[10, 10, 24, 10, 10]])
    labels = np.array([W, B, W, B, W])
    kept = one_ball_filter(regions, labels, np.array([0, 0.7, 0, 0.9, 0]))
    assert kept.tolist() == [W, W, W, B, W]


def test_filter_keeps_the_halves_of_a_split_ball_together() -> None:
    # A ball cut by a false middle edge, and a more probable ball elsewhere: the halves are one
    # run, so both go (or stay) together.
    regions = _regions([[20, 12, 12, 10, 10]])
    labels = np.array([W, B, B, W, B])
    kept = one_ball_filter(regions, labels, np.array([0, 0.6, 0.8, 0, 0.7]))
    assert kept.tolist() == [W, B, B, W, W]
    kept = one_ball_filter(regions, labels, np.array([0, 0.6, 0.65, 0, 0.7]))
    assert kept.tolist() == [W, W, W, W, B]


def test_filter_runs_never_join_across_frames() -> None:
    # Frame 0 ends with a ball and frame 1 starts with one: two frames, two balls, both kept.
    regions = _regions([[20, 44], [10, 54]])
    labels = np.array([W, B, B, W])
    kept = one_ball_filter(regions, labels, np.array([0, 0.6, 0.9, 0]))
    assert kept.tolist() == [W, B, B, W]


def test_filter_without_balls_changes_nothing() -> None:
    regions = _regions([[32, 32]])
    assert one_ball_filter(regions, np.array([W, G]), np.zeros(2)).tolist() == [W, G]


# -- the contract ------------------------------------------------------------------------------
def _small_fit(**params) -> NeuroFuzzyRecogniser:
    frames, labels = noisy_copies(3)
    return NeuroFuzzyRecogniser(n_steps=50, **params).fit(frames, labels)


def test_same_seed_same_weights_other_seed_other_weights() -> None:
    a, b, c = _small_fit(seed=4), _small_fit(seed=4), _small_fit(seed=5)
    np.testing.assert_array_equal(a.centre_, b.centre_)
    np.testing.assert_array_equal(a.consequent_, b.consequent_)
    assert not np.array_equal(a.centre_, c.centre_)


def test_json_round_trip_gives_identical_predictions(tmp_path: Path) -> None:
    model = _small_fit()
    model.save(tmp_path / "nf.json")
    loaded = NeuroFuzzyRecogniser.from_dict(json.loads((tmp_path / "nf.json").read_text()))
    frames, _ = noisy_copies(2, seed=9)
    np.testing.assert_array_equal(model.predict(frames).labels, loaded.predict(frames).labels)
    assert loaded.get_params() == model.get_params()
    assert len(model.rules()) == model.n_rules and model.rules()[0].startswith("rule 1: if mean")


def test_mean_std_features_and_no_filter_work() -> None:
    for params in ({"features": "mean-std"}, {"one_ball": False}):
        model = _small_fit(**params)
        assert model.predict(BALL_BEFORE_WALL[0]).ball_seen[0]


@pytest.mark.parametrize(
    "params",
    [
        {"n_rules": 0},
        {"n_rules": 2.5},
        {"n_steps": -1},
        {"learning_rate": 0.0},
        {"learning_rate": "fast"},
        {"features": "pixels"},
        {"one_ball": "yes"},
        {"seed": 1.5},
        {"edge_threshold": -0.1},
        {"backend": "gpu"},
    ],
)
def test_bad_hyper_parameters_raise(params: dict) -> None:
    frames, labels = noisy_copies(1)
    with pytest.raises(InputError):
        NeuroFuzzyRecogniser(**params).fit(frames, labels)


def test_bad_input_raises() -> None:
    model = _small_fit()
    with pytest.raises(InputError):
        model.predict(np.zeros((2, 63)))
    with pytest.raises(InputError):
        model.predict(np.full(64, 300))
    with pytest.raises(InputError):
        NeuroFuzzyRecogniser().fit(FLAT_WALL[0][np.newaxis])  # no labels
    with pytest.raises(InputError):
        NeuroFuzzyRecogniser().fit(np.zeros((0, 64), dtype=np.uint8), np.zeros((0, 64)))


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d["state"]["centre_"].update(ndarray=[[0.0, 1.0]]),
        lambda d: d["state"]["feature_scale_"].update(ndarray=[0.0] * 7),
        lambda d: d["state"]["consequent_"].update(dtype="bogus"),
        lambda d: d["state"].pop("log_width_"),
        lambda d: d["params"].update(n_rules="many"),
    ],
)
def test_corrupt_saved_state_raises_data_file_error(tmp_path: Path, edit) -> None:
    data = _small_fit().to_dict()
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(DataFileError):
        NeuroFuzzyRecogniser.from_dict(json.loads(path.read_text()), source=str(path))
    with pytest.raises(DataFileError):
        load_recogniser(path)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_diverging_fit_is_refused() -> None:
    train = paper_train(0)
    with pytest.raises(InputError, match=r"diverged|finite|must lie"):
        NeuroFuzzyRecogniser(learning_rate=1e6, n_steps=20).fit(train.scanlines, train.labels)


@pytest.mark.parametrize(
    "params",
    [{"seed": -1}, {"features": ["mean"]}, {"n_steps": 0}],
)
def test_more_bad_hyper_parameters(params: dict) -> None:
    with pytest.raises(InputError):
        NeuroFuzzyRecogniser(**params).fit(BALL_BEFORE_WALL[0][None], BALL_BEFORE_WALL[1][None])


def test_state_that_would_overflow_or_has_unknown_keys_is_refused() -> None:
    data = _small_fit().to_dict()
    bad_width = json.loads(json.dumps(data))
    bad_width["state"]["log_width_"]["ndarray"] = np.full((12, 7), -400.0).tolist()
    extra = json.loads(json.dumps(data))
    extra["state"]["bogus_"] = 1.0
    for broken, words in ((bad_width, "log_width_"), (extra, "are not neuro-fuzzy's")):
        with pytest.raises(DataFileError, match=words):
            NeuroFuzzyRecogniser.from_dict(broken)


def test_an_empty_batch_gives_an_empty_percept() -> None:
    percept = _small_fit().predict(np.zeros((0, 64), np.uint8))
    assert len(percept) == 0 and percept.labels.shape == (0, 64)


def test_forward_pass_equals_the_numpy_oracle() -> None:
    from linescan.data import large_test

    train, test = paper_train(1), large_test(3, n=500)
    compiled = NeuroFuzzyRecogniser(backend="auto").fit(train.scanlines, train.labels)
    interpreted = NeuroFuzzyRecogniser(backend="python").set_params(backend="python")
    vars(interpreted).update(compiled.learned_state())
    regions = compiled.regions(test.scanlines)
    x = compiled._standardise(region_features(regions, compiled.feature_names))
    np.testing.assert_allclose(
        compiled.model().scores(x),
        oracles.tsk_scores(x, compiled.centre_, compiled.log_width_, compiled.consequent_),
        rtol=1e-9,
        atol=1e-9,
    )
    # Compiled and interpreted exp() may differ in the last bit.
    np.testing.assert_allclose(
        compiled.model().scores(x[:200]), compiled.model().scores(x[:200], "python"), rtol=1e-13
    )
    np.testing.assert_array_equal(
        compiled.predict(test.scanlines[:50]).labels,
        interpreted.predict(test.scanlines[:50]).labels,
    )
