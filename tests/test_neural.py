"""The paper's neural network (IV.2, Table 1) on synthetic scanlines built here."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.errors import InputError, NotFittedError
from linescan.labels import Label
from linescan.perception import load_recogniser, make_recogniser
from linescan.perception.neural import NeuralRecogniser, ball_targets

#: Few epochs and a larger step keep the tests fast; Table 1's defaults are tested separately.
FAST = {"n_epochs": 3000, "learning_rate": 0.5}


def toy_frames(n_frames: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A flat wall at 0.7 with, in half the frames, a bright textured ball of 3-15 pixels."""
    rng = np.random.default_rng(seed)
    pixel = np.arange(64)
    scan = 0.7 + rng.normal(0.0, 4 / 255, (n_frames, 64))
    width = rng.integers(3, 16, n_frames)
    first = rng.integers(0, 64 - width + 1)
    has_ball = rng.random(n_frames) < 0.5
    ball = has_ball[:, None] & (pixel >= first[:, None]) & (pixel < (first + width)[:, None])
    scan = np.where(ball, 0.9 * (1.0 + 0.1 * rng.standard_normal((n_frames, 64))), scan)
    labels = np.where(ball, Label.BALL, Label.WALL).astype(np.int8)
    return np.clip(scan, 0.0, 1.0), labels


@pytest.fixture(scope="module")
def toy() -> tuple[np.ndarray, np.ndarray]:
    return toy_frames(300, seed=0)


@pytest.fixture(scope="module")
def fitted(toy: tuple[np.ndarray, np.ndarray]) -> NeuralRecogniser:
    return NeuralRecogniser(**FAST, seed=1).fit(*toy)


def test_defaults_are_table_1() -> None:
    model = make_recogniser("neural")
    assert isinstance(model, NeuralRecogniser)
    params = model.get_params()
    assert params["n_hidden"] == 4
    assert params["learning_rate"] == 0.05
    assert params["momentum"] == 0.9
    assert params["n_epochs"] == 100_000


def test_targets_from_labels() -> None:
    labels = np.zeros((3, 64), dtype=np.int8)
    labels[0, 10:15] = Label.BALL  # centre 12
    labels[2, 60:64] = Label.BALL  # at the border: centre 61.5
    labels[1, 20:30] = Label.GOAL
    targets, mask = ball_targets(labels)
    np.testing.assert_array_equal(targets[:, 0], [1.0, 0.0, 1.0])
    np.testing.assert_allclose(targets[[0, 2], 1], [12 / 63, 61.5 / 63])
    np.testing.assert_array_equal(mask, [[1, 1], [1, 0], [1, 1]])


def test_learns_ball_presence_on_a_separable_toy(
    fitted: NeuralRecogniser, toy: tuple[np.ndarray, np.ndarray]
) -> None:
    scan, labels = toy
    train_accuracy = np.mean(fitted.predict(scan).ball_seen == (labels == Label.BALL).any(axis=1))
    held_scan, held_labels = toy_frames(500, seed=1)
    held_accuracy = np.mean(
        fitted.predict(held_scan).ball_seen == (held_labels == Label.BALL).any(axis=1)
    )
    assert train_accuracy >= 0.97
    assert held_accuracy >= 0.90


def test_percept_shapes_and_fields(fitted: NeuralRecogniser) -> None:
    scan, _ = toy_frames(20, seed=2)
    percept = fitted.predict(scan)
    assert len(percept) == 20
    assert percept.ball_seen.dtype == bool and percept.ball_seen.shape == (20,)
    assert percept.ball_centre.shape == (20,)
    assert np.all(np.isnan(percept.ball_centre) == ~percept.ball_seen)
    seen_centres = percept.ball_centre[percept.ball_seen]
    assert np.all((seen_centres >= 0) & (seen_centres <= 63))
    assert percept.ball_extent is None and percept.labels is None
    assert percept.goal_seen is None and percept.distance_class is None
    one = fitted.predict(scan[0])  # one frame is a batch of one
    assert len(one) == 1 and one.ball_seen[0] == percept.ball_seen[0]
    uint8 = fitted.predict(np.rint(scan * 255).astype(np.uint8))
    assert len(uint8) == 20
    outputs = fitted.network_outputs(scan)
    assert outputs.shape == (20, 2) and np.all((outputs > 0) & (outputs < 1))


def test_same_seed_same_weights_bit_for_bit(toy: tuple[np.ndarray, np.ndarray]) -> None:
    scan, labels = toy
    a = NeuralRecogniser(n_epochs=300, seed=7).fit(scan, labels)
    b = NeuralRecogniser(n_epochs=300, seed=7).fit(scan, labels)
    c = NeuralRecogniser(n_epochs=300, seed=8).fit(scan, labels)
    np.testing.assert_array_equal(a.hidden_weights_, b.hidden_weights_)
    np.testing.assert_array_equal(a.output_weights_, b.output_weights_)
    assert not np.array_equal(a.hidden_weights_, c.hidden_weights_)


def test_fit_many_agrees_with_fit(toy: tuple[np.ndarray, np.ndarray]) -> None:
    scan, labels = toy
    template = NeuralRecogniser(n_epochs=300, activation="tanh")
    many = template.fit_many([3, 4, 5], scan, labels)
    assert [m.seed for m in many] == [3, 4, 5]
    assert not template.is_fitted()
    for model in many:
        alone = NeuralRecogniser(n_epochs=300, activation="tanh", seed=model.seed).fit(scan, labels)
        np.testing.assert_allclose(model.hidden_weights_, alone.hidden_weights_, rtol=1e-9)
        np.testing.assert_allclose(model.output_weights_, alone.output_weights_, rtol=1e-9)
    with pytest.raises(InputError):
        template.fit_many([], scan, labels)


def test_json_round_trip_predicts_the_same(fitted: NeuralRecogniser, tmp_path) -> None:
    path = tmp_path / "neural.json"
    fitted.save(path)
    loaded = load_recogniser(path)
    assert isinstance(loaded, NeuralRecogniser)
    assert loaded.get_params() == fitted.get_params()
    np.testing.assert_array_equal(loaded.hidden_weights_, fitted.hidden_weights_)
    scan, _ = toy_frames(50, seed=3)
    np.testing.assert_array_equal(loaded.network_outputs(scan), fitted.network_outputs(scan))
    np.testing.assert_array_equal(loaded.predict(scan).ball_seen, fitted.predict(scan).ball_seen)


def test_predict_before_fit_raises() -> None:
    model = NeuralRecogniser()
    with pytest.raises(NotFittedError):
        model.predict(np.zeros(64))
    with pytest.raises(NotFittedError):
        model.network_outputs(np.zeros(64))


def test_bad_input_raises_input_error(fitted: NeuralRecogniser) -> None:
    scan, labels = toy_frames(10, seed=4)
    with pytest.raises(InputError):
        NeuralRecogniser(n_epochs=10).fit(scan)  # no labels
    with pytest.raises(InputError):
        NeuralRecogniser(n_epochs=10).fit(scan, labels[:5])
    with pytest.raises(InputError):
        NeuralRecogniser(n_epochs=10).fit(scan[:, :63], labels[:, :63])
    with pytest.raises(InputError):
        fitted.predict(np.full((2, 64), 1.5))
    with pytest.raises(InputError):
        fitted.predict(np.zeros((2, 65)))


@pytest.mark.parametrize(
    "params",
    [
        {"momentum": 1.0},
        {"learning_rate": 0.0},
        {"n_epochs": 0},
        {"n_hidden": 2.5},
        {"activation": "relu"},
        {"init_scale": -1.0},
    ],
)
def test_bad_hyper_parameters_raise_at_fit(params: dict) -> None:
    scan, labels = toy_frames(10, seed=5)
    with pytest.raises(InputError):
        NeuralRecogniser(**{"n_epochs": 10, **params}).fit(scan, labels)


def test_centre_output_tracks_the_ball(toy: tuple[np.ndarray, np.ndarray]) -> None:
    scan, labels = toy
    model = NeuralRecogniser(n_epochs=5000, learning_rate=0.5, seed=0).fit(scan, labels)
    targets, mask = ball_targets(labels)
    seen = mask[:, 1] == 1
    centre = model.network_outputs(scan)[seen, 1] * 63
    assert np.corrcoef(centre, targets[seen, 1] * 63)[0, 1] > 0.8


def test_table_1_network_answers_the_hand_made_scenes() -> None:
    """Trained with Table 1's settings on noisy copies of the hand-made scenes, it gets each
    fresh copy right: presence, and the centre within the ball's extent (± 1 pixel)."""
    from recogniser_scenes import noisy_copies

    net = make_recogniser("neural", seed=0).fit(*noisy_copies(20, seed=0, noise=4.0))
    scan, labels = noisy_copies(5, seed=1, noise=4.0)
    percept = net.predict(scan)
    truth = (labels == Label.BALL).any(axis=1)
    np.testing.assert_array_equal(percept.ball_seen, truth)
    first = np.argmax(labels == Label.BALL, axis=1)
    last = 63 - np.argmax((labels == Label.BALL)[:, ::-1], axis=1)
    centre = percept.ball_centre[truth]
    assert np.all((centre >= first[truth] - 1) & (centre <= last[truth] + 1))
