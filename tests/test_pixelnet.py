"""The pixel network: forward pass against a reference, gradients, fit, files, shipped model."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import paper_train
from linescan.data.protocols import large_test
from linescan.errors import DataFileError, InputError
from linescan.evaluation.benchmark import score_set
from linescan.evaluation.metrics import summarise
from linescan.labels import Label
from linescan.perception.optim import ADAM, Adam
from linescan.perception.pixelnet import (
    AUGMENT,
    AUGMENTATIONS,
    LABEL_SET,
    N_CLASSES,
    SCORE_CHUNK,
    SHIPPED_MODEL,
    TURN_INPUT_SCALE,
    Layer,
    PixelNetRecogniser,
    ShippedPixelNet,
    augment,
    frame_features,
    layer_shapes,
    log_softmax,
    multiply_adds,
    network_forward,
    network_gradients,
    network_inputs,
    one_ball,
)
from linescan.perception.pixelnet.augmentation import epoch_batches, zoom
from linescan.perception.pixelnet.recogniser import MAX_WEIGHT
from linescan.perception.registry import (
    BEST_METHOD,
    load_recogniser,
    make_recogniser,
    resolve_method,
)

W, B, G, R = Label.WALL, Label.BALL, Label.GOAL, Label.ROBOT


def _random_net(layers, seed: int = 0, dtype=np.float64) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = sum(layer.n_weights + layer.c_out for layer in layers)
    return (rng.standard_normal(n) * 0.5).astype(dtype)


def reference_forward(features: np.ndarray, flat: np.ndarray, layers) -> np.ndarray:
    """A direct convolution, tap by tap and pixel by pixel (an independent oracle)."""
    n, p, _ = features.shape
    x = features.astype(np.float64)
    at = 0
    for index, (width, dilation, c_in, c_out, depthwise) in enumerate(layers):
        n_w = width * c_in * (1 if depthwise else c_out)
        w = flat[at : at + n_w].reshape((width, c_in) if depthwise else (width, c_in, c_out))
        b = flat[at + n_w : at + n_w + c_out]
        at += n_w + c_out
        out = np.zeros((n, p, c_out))
        for i in range(p):
            out[:, i] = b
            for tap in range(width):
                j = i + (tap - (width - 1) // 2) * dilation
                if 0 <= j < p:
                    out[:, i] += x[:, j] * w[tap] if depthwise else x[:, j] @ w[tap]
        last = index == len(layers) - 1
        x = out if last or depthwise else np.maximum(out, 0.0)
    return x


def test_layer_shapes_are_pinned() -> None:
    dense = layer_shapes(5, 3, (1, 2), 8)
    assert dense == [Layer(5, 1, 5, 8), Layer(3, 1, 8, 8), Layer(3, 2, 8, 8), Layer(1, 1, 8, 4)]
    assert multiply_adds(dense) == 200 + 2 * 192 + 32 == 616
    separable = layer_shapes(5, 3, (4,), 8, separable=True)
    assert separable == [
        Layer(5, 1, 5, 8),
        Layer(3, 4, 8, 8, depthwise=True),
        Layer(1, 1, 8, 8),
        Layer(1, 1, 8, 4),
    ]
    assert multiply_adds(separable) == 200 + 24 + 64 + 32
    assert LABEL_SET == "WALL,BALL,GOAL,ROBOT" and N_CLASSES == 4
    assert (ADAM.beta1, ADAM.beta2, ADAM.eps) == (0.9, 0.999, 1e-8)
    assert AUGMENT.gain == (0.75, 1.33) and AUGMENT.mirror == 0.5 and AUGMENT.zoom == 0.3


def test_regime_one_defaults_are_pinned() -> None:
    params = PixelNetRecogniser().get_params()
    assert params == {
        "window": 5,
        "kernel": 3,
        "dilations": (1, 2, 4, 8),
        "channels": 12,
        "separable": False,
        "n_epochs": 400,
        "batch_size": 32,
        "learning_rate": 0.01,
        "copies": 2,
        "ball_weight": 1.0,
        "augment": "splice",
        "seed": 0,
        "backend": "auto",
        "mirror_average": False,
        "turn_input": False,
    }
    spec = AUGMENTATIONS["splice"]
    assert spec.zoom == 0.0 and spec.wall_scale == (0.88, 1.4) and spec.blur_width == (1.0, 10.0)
    s = spec.splice
    assert (s.remove, s.paste, s.join, s.wall_view) == (0.5, 0.5, 0.0, 0.15)
    assert (s.width_factor, s.brightness, s.brightness_exponent) == ((0.4, 2.5), (0.9, 1.1), 0.3)
    assert (s.context, s.min_width, s.min_visible, s.min_wall_run) == (4, 2.0, 2, 8)
    assert s.wall_slope_kept == 0.5 and spec.whole_epoch
    # the camera and mirror augmentations splice nothing
    assert not AUGMENT.splice.active and not AUGMENTATIONS["mirror"].splice.active


ARCHITECTURES = [
    (5, 3, (1, 2, 4), False),
    (7, 1, (1,), False),
    (3, 3, (8, 16, 32), False),
    (5, 3, (1, 4, 32), True),
]


@pytest.mark.parametrize("arch", ARCHITECTURES, ids=str)
def test_forward_matches_a_direct_convolution(arch) -> None:
    window, kernel, dilations, separable = arch
    layers = layer_shapes(window, kernel, dilations, 6, separable)
    rng = np.random.default_rng(1)
    features = frame_features(rng.uniform(0, 1, size=(3, 64)))
    flat = _random_net(layers, 2)
    ours, _ = network_forward(features.astype(np.float64), flat, layers)
    np.testing.assert_allclose(ours, reference_forward(features, flat, layers), atol=1e-10)


@pytest.mark.parametrize("separable", [False, True], ids=["dense", "separable"])
def test_gradients_match_finite_differences(separable: bool) -> None:
    layers = layer_shapes(3, 3, (2, 4), 4, separable)
    rng = np.random.default_rng(3)
    features = rng.standard_normal((2, 12, 5))
    labels = rng.integers(0, 4, size=(2, 12))
    flat = _random_net(layers, 4)
    weight = np.array([1.0, 2.0, 1.0, 0.5])
    _, grad = network_gradients(features, labels, flat, layers, weight)
    step = 1e-6
    numeric = np.empty_like(flat)
    for i in range(flat.size):
        e = np.zeros_like(flat)
        e[i] = step
        up = network_gradients(features, labels, flat + e, layers, weight)[0]
        down = network_gradients(features, labels, flat - e, layers, weight)[0]
        numeric[i] = (up - down) / (2 * step)
    np.testing.assert_allclose(grad, numeric, atol=1e-7)


@pytest.mark.parametrize("separable", [False, True], ids=["dense", "separable"])
def test_scores_in_chunks_are_one_forward_pass(separable: bool) -> None:
    assert SCORE_CHUNK == 64
    model = PixelNetRecogniser(channels=6, dilations=(1, 4, 16), separable=separable)
    model.parameters_ = _random_net(model.layers, 5, np.float32)
    model.n_pixels_ = 64
    x = large_test(4242, n=150).scanlines / 255.0  # two whole chunks and a part
    whole, _ = network_forward(frame_features(x), model.parameters_, model.layers)
    np.testing.assert_allclose(model.scores(x), whole, rtol=1e-5, atol=1e-5)


def test_mirror_average_adds_the_mirrored_pass_and_is_mirror_symmetric() -> None:
    model = PixelNetRecogniser(channels=6, dilations=(1, 4, 16), mirror_average=True)
    model.parameters_ = _random_net(model.layers, 5, np.float32)
    model.n_pixels_ = 64
    raw = large_test(4242, n=75).scanlines  # two chunks of 32 frames and a part
    x = raw / 255.0
    seen, _ = network_forward(frame_features(x), model.parameters_, model.layers)
    mirrored, _ = network_forward(frame_features(x[:, ::-1]), model.parameters_, model.layers)
    expected = log_softmax(seen) + log_softmax(mirrored[:, ::-1])
    np.testing.assert_allclose(model.scores(x), expected, rtol=1e-5, atol=1e-5)
    # a frame and its mirror image get mirrored labels
    labels = model.predict(raw).labels
    np.testing.assert_array_equal(model.predict(raw[:, ::-1]).labels, labels[:, ::-1])
    # one frame alone gets the labels it gets in the batch
    np.testing.assert_array_equal(model.predict(raw[3:4]).labels, labels[3:4])


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_one_ball_kernel_matches_one_ball(backend: str) -> None:
    from linescan.jit import kernel
    from linescan.perception.pixelnet.cleanup import one_ball_kernel

    rng = np.random.default_rng(9)
    # Coarse random scores: many frames with several ball runs, ties and no ball at all.
    scores = rng.integers(0, 4, size=(300, 64, 4)).astype(np.float32)
    labels = np.empty((300, 64), dtype=np.int8)
    kernel(one_ball_kernel, backend)(scores, labels)
    np.testing.assert_array_equal(labels, one_ball(scores))


def test_features_ignore_a_gain_and_stay_finite_on_black() -> None:
    x = np.random.default_rng(5).uniform(0.2, 0.6, size=(2, 64))
    # the normalised channels (2, 3) are blind to a gain; the level channels (0, 1) scale with it
    a, b = frame_features(x), frame_features(1.5 * x)
    np.testing.assert_allclose(a[:, :, 2:], b[:, :, 2:], atol=1e-5)
    np.testing.assert_allclose(1.5 * a[:, :, :2], b[:, :, :2], atol=1e-6)
    assert np.all(np.isfinite(frame_features(np.zeros((1, 64)))))


def test_one_ball_keeps_the_most_probable_run() -> None:
    scores = np.zeros((2, 8, 4))
    scores[:, :, W] = 1.0
    scores[0, 1:3, B] = 3.0  # two pixels, ball probability high
    scores[0, 5:6, B] = 1.5  # one pixel, lower
    scores[0, 5, G] = 1.2  # its runner-up is the goal
    labels = one_ball(scores)
    assert labels[0].tolist() == [W, B, B, W, W, G, W, W]
    assert labels[1].tolist() == [W] * 8


def test_augment_is_seeded_and_keeps_ranges() -> None:
    train = paper_train(0)
    x = train.scanlines[:20] / 255.0
    a = augment(x, train.labels[:20], np.random.default_rng(7))
    b = augment(x, train.labels[:20], np.random.default_rng(7))
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert a[0].min() >= 0.0 and a[0].max() <= 1.0
    # without zooming, mirrored frames carry mirrored labels: each frame's class counts are kept
    plain_spec = replace(AUGMENT, zoom=0.0)
    plain = augment(x, train.labels[:20], np.random.default_rng(7), plain_spec)
    for k in range(4):
        np.testing.assert_array_equal((plain[1] == k).sum(1), (train.labels[:20] == k).sum(1))


def test_zoom_by_one_is_the_identity_and_by_two_halves_the_view() -> None:
    x = np.tile(np.arange(64, dtype=np.float32) / 64, (2, 1))
    y = np.tile(np.arange(64) % 4, (2, 1)).astype(np.int8)
    same_x, same_y = zoom(x, y, np.array([1.0, 1.0]), np.random.default_rng(0))
    np.testing.assert_allclose(same_x, x, atol=1e-6)
    np.testing.assert_array_equal(same_y, y)
    half_x, _ = zoom(x, y, np.array([2.0, 2.0]), np.random.default_rng(0))
    # 32 source pixels stretched over 64: neighbours half a pixel apart in the source
    np.testing.assert_allclose(np.diff(half_x[:, 1:-1]), 0.5 / 64, atol=1e-6)


def test_adam_takes_the_textbook_first_step() -> None:
    p = np.array([1.0, -2.0])
    Adam([p], 0.1).step([np.array([0.5, -3.0])])
    # the first bias-corrected step is lr · sign(g) (up to eps)
    np.testing.assert_allclose(p, [0.9, -1.9], atol=1e-7)


TINY = {"n_epochs": 20, "copies": 1, "batch_size": 16, "channels": 6, "dilations": (1, 2)}


def test_tiny_seeded_fit_golden() -> None:
    train = paper_train(0)
    model = PixelNetRecogniser(**TINY).fit(train.scanlines, train.labels)
    again = PixelNetRecogniser(**TINY).fit(train.scanlines, train.labels)
    assert model.parameters_.tobytes() == again.parameters_.tobytes()
    percept = model.predict(train.scanlines)
    counts = np.bincount(percept.labels.ravel(), minlength=4).tolist()
    assert counts == GOLDEN_COUNTS
    assert int(percept.ball_seen.sum()) == GOLDEN_BALLS


GOLDEN_COUNTS = [4174, 153, 2713, 0]
GOLDEN_BALLS = 94


def test_tiny_fit_varied_batch_by_batch_golden() -> None:
    # The regime-2 path (augment="mirror", batch by batch): the same counts as before the splice
    # augmentation moved to whole epochs, so that `linescan train` still gives the shipped bytes.
    train = paper_train(0)
    params = {**TINY, "augment": "mirror", "ball_weight": 0.7}
    model = PixelNetRecogniser(**params).fit(train.scanlines, train.labels)
    percept = model.predict(train.scanlines)
    assert np.bincount(percept.labels.ravel(), minlength=4).tolist() == [2231, 2129, 2680, 0]
    assert int(percept.ball_seen.sum()) == 99


def test_whole_epoch_batches_follow_the_order() -> None:
    train = paper_train(0)
    x, y = train.scanlines.astype(np.float32) / 255.0, train.labels
    order = np.random.default_rng(3).permutation(110)[:40]
    spec = AUGMENTATIONS["splice"]
    assert spec.whole_epoch and not AUGMENTATIONS["mirror"].whole_epoch
    inputs = lambda xb, rows: frame_features(xb)  # noqa: E731 - the plain inputs
    batches = list(epoch_batches(x, y, order, 16, np.random.default_rng(5), spec, inputs))
    assert [b[0].shape for b in batches] == [(16, 64, 5), (16, 64, 5), (8, 64, 5)]
    # one augmentation of the whole epoch, cut into batches in order
    epoch_x, epoch_y = augment(x[order], y[order], np.random.default_rng(5), spec)
    np.testing.assert_array_equal(np.concatenate([b[1] for b in batches]), epoch_y)
    np.testing.assert_array_equal(np.concatenate([b[0] for b in batches]), frame_features(epoch_x))


def test_shipped_model_loads_and_scores() -> None:
    model = make_recogniser("best")
    assert isinstance(model, ShippedPixelNet) and model.is_fitted()
    frames = large_test(4242, n=400)
    scores = {
        m.name: m.value for m in summarise(score_set(frames, model.predict(frames.scanlines)))
    }
    assert scores["ball_presence"] >= SHIPPED_FLOOR["ball_presence"]
    assert scores["ball_location"] >= SHIPPED_FLOOR["ball_location"]
    assert scores["pixel_accuracy"] >= SHIPPED_FLOOR["pixel_accuracy"]


#: What the shipped model scored on these 400 frames (99.00 / 98.25 / 97.66), less half a point.
SHIPPED_FLOOR = {"ball_presence": 98.5, "ball_location": 97.75, "pixel_accuracy": 97.16}


def test_best_resolves_to_the_pixel_network() -> None:
    assert resolve_method("best") == BEST_METHOD == "pixelnet-sim"
    with pytest.raises(InputError, match="unknown method 'bestest'"):
        resolve_method("bestest")


def test_predict_cli_takes_best(tmp_path: Path, capsys) -> None:
    frames = tmp_path / "f.csv"
    np.savetxt(frames, paper_train(0).scanlines[:3], fmt="%d", delimiter=",")
    assert main(["predict", str(frames), "--method", "best"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 3


def _model_file(tmp_path: Path, edit) -> Path:
    data = make_recogniser("pixelnet", **TINY).fit(*_two_frames()).to_dict()
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    return path


def _two_frames():
    train = paper_train(0)
    return train.scanlines[:2], train.labels[:2]


BAD_FILES = {
    "unknown state key": (lambda d: d["state"].update(extra_=1.0), "are not pixelnet's"),
    "wrong shape": (
        lambda d: d["state"]["parameters_"].update(ndarray=[0.0, 1.0]),
        "parameters_ must have shape",
    ),
    "NaN": (
        lambda d: d["state"]["parameters_"]["ndarray"].__setitem__(0, float("nan")),
        "must hold finite numbers",
    ),
    "huge weight": (
        lambda d: d["state"]["parameters_"]["ndarray"].__setitem__(0, 1e9),
        r"must lie in \[-1000, 1000\]",
    ),
    "another pixel count": (lambda d: d["state"].update(n_pixels_=128), "trained for 128 pixels"),
    "another label set": (
        lambda d: d["state"].update(label_set_="WALL,BALL,GOAL"),
        "scores labels",
    ),
    "even window": (lambda d: d["params"].update(window=4), "window must be odd"),
    "bad augment": (lambda d: d["params"].update(augment="sepia"), "augment must be one of"),
    "bad dilations": (lambda d: d["params"].update(dilations="12"), "dilations must be"),
    "bad separable": (lambda d: d["params"].update(separable=1), "separable must be true or false"),
    "bad backend": (lambda d: d["params"].update(backend="gpu"), "backend must be one of"),
    "bad mirror average": (
        lambda d: d["params"].update(mirror_average="yes"),
        "mirror_average must be true or false",
    ),
    "another method": (lambda d: d.update(method="pixelnet-sim"), "unexpected keyword"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_model_files_are_refused(case: str, tmp_path: Path) -> None:
    edit, message = BAD_FILES[case]
    with pytest.raises(DataFileError, match=message):
        load_recogniser(_model_file(tmp_path, edit))


@pytest.mark.parametrize(
    ("weight", "message"),
    [
        (1e9, r"must lie in \[-1000, 1000\]"),
        (-1e9, r"must lie in \[-1000, 1000\]"),
        (MAX_WEIGHT * (1 + 1e-6), r"must lie in \[-1000, 1000\]"),
        (float("nan"), "must hold finite numbers"),
        (float("inf"), "must hold finite numbers"),
    ],
)
def test_the_weight_field_bounds_refuse_a_bad_weight_first(weight: float, message: str) -> None:
    # The bound on the weights is the one declared in state_fields, which the base class checks
    # before the pixel network's own checks run: nothing else needs to bound them.
    field = PixelNetRecogniser.state_fields["parameters_"]
    assert (field.low, field.high) == (-MAX_WEIGHT, MAX_WEIGHT) == (-1000.0, 1000.0)
    model = PixelNetRecogniser(**TINY).fit(*_two_frames())
    flat = model.parameters_.copy()
    flat[1] = weight
    model.parameters_ = flat
    with pytest.raises(InputError, match=f"^pixelnet: parameters_ {message}"):
        model.check_state()
    # On the bound itself the weight is accepted.
    flat[1] = -MAX_WEIGHT
    flat[2] = MAX_WEIGHT
    model.parameters_ = flat
    model.check_state()
    assert model.parameters_.dtype == np.float32


def test_bad_parameters_raise() -> None:
    with pytest.raises(InputError, match="channels"):
        PixelNetRecogniser(channels=0).fit(*_two_frames())
    with pytest.raises(InputError, match="learning_rate"):
        PixelNetRecogniser(learning_rate=-1.0).fit(*_two_frames())


def test_shipped_file_is_in_the_package() -> None:
    from importlib import resources

    from linescan.perception.pixelnet.shipped import MODELS_PACKAGE

    assert MODELS_PACKAGE == "linescan.perception.pixelnet.models"
    assert (resources.files(MODELS_PACKAGE) / SHIPPED_MODEL).is_file()


def test_shipped_data_is_the_file_read_once() -> None:
    from importlib import resources

    from linescan.perception.pixelnet.shipped import MODELS_PACKAGE, shipped_data

    data = shipped_data()
    assert data["method"] == "pixelnet" and shipped_data(SHIPPED_MODEL) == data
    assert shipped_data() is data
    on_disk = json.loads((resources.files(MODELS_PACKAGE) / SHIPPED_MODEL).read_text())
    assert on_disk == data
    with pytest.raises(DataFileError, match="the shipped model cannot be read"):
        shipped_data("no-such-model.json")


def test_n_parameters_and_initial_parameters() -> None:
    from linescan.perception.pixelnet.network import initial_parameters, n_parameters

    layers = layer_shapes(5, 3, (1, 2), 6, separable=True, extra_inputs=1)
    n = n_parameters(layers)
    assert n == sum(layer.n_weights + layer.c_out for layer in layers)
    flat = initial_parameters(layers, np.random.default_rng(3))
    assert flat.shape == (n,) and flat.dtype == np.float32
    np.testing.assert_array_equal(flat, initial_parameters(layers, np.random.default_rng(3)))
    at = 0
    for layer in layers:
        weights = flat[at : at + layer.n_weights]
        bias = flat[at + layer.n_weights : at + layer.n_weights + layer.c_out]
        at += layer.n_weights + layer.c_out
        # He-normal: spread sqrt(2 / fan_in) (loosely, for a few dozen draws), zero biases
        fan_in = layer.width * (1 if layer.depthwise else layer.c_in)
        assert 0.4 < weights.std() / np.sqrt(2.0 / fan_in) < 1.6
        np.testing.assert_array_equal(bias, 0.0)
    assert at == n
    # A fitted model's weight vector has the architecture's length.
    model = PixelNetRecogniser(**TINY).fit(*_two_frames())
    assert model.parameters_.shape == (n_parameters(model.layers),)


def test_the_motion_model_is_shipped_and_reads_the_turn_rate() -> None:
    from linescan.evaluation.benchmark import predict_set
    from linescan.perception.pixelnet import MOTION_MODEL, ShippedMotionPixelNet
    from linescan.perception.registry import make_recogniser

    assert MOTION_MODEL == "pixelnet-motion.json"
    model = make_recogniser("pixelnet-motion")
    assert isinstance(model, ShippedMotionPixelNet) and model.name == "pixelnet-motion"
    assert model.turn_input and not model.learns
    assert (model.channels, model.n_epochs, model.mirror_average) == (24, 12, False)
    frames = large_test(1000, n=400)
    told = predict_set(model, frames)
    np.testing.assert_array_equal(
        told.labels, model.predict_turning(frames.scanlines, frames.turn_rate).labels
    )
    # Standing still (predict) is the same answer where the frame did not turn, not elsewhere.
    still = model.predict(frames.scanlines)
    differs = (told.labels != still.labels).any(axis=1)
    assert not differs[frames.turn_rate == 0].any() and differs.any()
    # The shipped weights, pinned by their answers on large-test's first 400 frames.
    scores = score_set(frames, told)
    assert (int(scores.ball_presence_ok.sum()), int(scores.ball_location_ok.sum())) == (396, 395)


def test_the_motion_model_reads_another_camera_with_the_turn_rate() -> None:
    from linescan.evaluation.benchmark import predict_set
    from linescan.perception.registry import make_recogniser
    from linescan.world import world_with_camera

    frames = large_test(1000, n=200, world=world_with_camera("tsl1401"))
    model = make_recogniser("pixelnet-motion")
    told = predict_set(model, frames)
    assert told.labels.shape == (200, 128) and told.camera == frames.camera
    assert told.ball_distance is not None
    still = model.predict(frames.scanlines, camera=frames.camera)
    differs = (told.labels != still.labels).any(axis=1)
    assert not differs[frames.turn_rate == 0].any() and differs.any()
    # Pinned: ball location on these frames, told and taken at rest.
    located = (score_set(frames, told).ball_location_ok, score_set(frames, still).ball_location_ok)
    assert tuple(int(ok.sum()) for ok in located) == (196, 182)


def test_predict_set_gives_other_recognisers_the_frames_camera() -> None:
    from linescan.evaluation.benchmark import predict_set
    from linescan.perception.registry import make_recogniser

    frames = large_test(1000, n=50)
    model = make_recogniser("pixelnet-sim")
    np.testing.assert_array_equal(
        predict_set(model, frames).labels, model.predict(frames.scanlines).labels
    )


def test_train_cli_refuses_bad_output(tmp_path: Path, capsys) -> None:
    assert main(["train", "--out", str(tmp_path / "no" / "m.json")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "m.npy")]) == 2
    assert "must end in .json" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "m.json"), "--frames", "0"]) == 2


def test_train_cli_is_reproducible(tmp_path: Path) -> None:
    args = ["train", "--frames", "40", "--epochs", "1", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "a.json")]) == 0
    assert main([*args, "--out", str(tmp_path / "b.json")]) == 0
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    loaded = load_recogniser(tmp_path / "a.json")
    assert loaded.name == "pixelnet" and loaded.predict(paper_train(0).scanlines).labels.shape == (
        110,
        64,
    )


def test_benchmark_and_model_options_take_best(tmp_path: Path, capsys) -> None:
    from linescan.cli.benchmark import parse_methods

    assert parse_methods("best,fuzzy-v2,pixelnet-sim") == ("pixelnet-sim", "fuzzy-v2")
    model = tmp_path / "best.json"
    make_recogniser("best").save(model)
    frames = tmp_path / "f.csv"
    np.savetxt(frames, paper_train(0).scanlines[:2], fmt="%d", delimiter=",")
    assert main(["predict", str(frames), "--model", str(model), "--method", "best"]) == 0
    assert main(["predict", str(frames), "--model", str(model), "--method", "pixelnet"]) == 2
    assert "holds method 'pixelnet-sim', not 'pixelnet'" in capsys.readouterr().err


def test_shipped_model_labels_the_opponent() -> None:
    from linescan.data.frames import FrameSet
    from linescan.training import TrainingSpec, opponents_in_view
    from linescan.world import DEFAULT_WORLD, render

    scenes = large_test(4243, n=200)
    rng = np.random.default_rng(4243)
    # the placement the shipped models were first measured with: 0.08-0.8 m, ±0.6 fields of view
    placement = TrainingSpec(opponent_distance=(0.08, 0.8), opponent_bearing=0.6)
    opponent = opponents_in_view(rng, scenes.robot_pose, scenes.ball_xy, placement, DEFAULT_WORLD)
    assert int(np.isfinite(opponent[:, 0]).sum()) == 188
    shot = render(
        scenes.robot_pose,
        scenes.ball_xy,
        opponent_pose=opponent,
        turn_rate=scenes.turn_rate,
        rng=4243,
    )
    frames = FrameSet(
        scanlines=shot.scanlines,
        labels=shot.labels,
        ball_extent=shot.ball_extent,
        goal_extent=shot.goal_extent,
    )
    percept = make_recogniser("best").predict(frames.scanlines)
    scores = {m.name: m.value for m in summarise(score_set(frames, percept))}
    # measured 98.98 % robot F1 and 91.0 % ball location on these frames
    assert scores["f1_robot"] >= 98.4
    assert scores["ball_location"] >= 90.5


# -- the turn-rate input ----------------------------------------------------------------------
def test_network_inputs_add_the_scaled_turn_rate() -> None:
    assert TURN_INPUT_SCALE == 11.5  # the Khepera's fastest turn on the spot, 2 · 0.30 / 0.052
    x = large_test(4242, n=3).scanlines / 255.0
    plain = network_inputs(x)
    turning = network_inputs(x, np.array([0.0, -5.75, 11.5]))
    assert plain.shape == (3, 64, 5) and turning.shape == (3, 64, 6)
    np.testing.assert_array_equal(turning[..., :5], frame_features(x))
    np.testing.assert_allclose(turning[:, :, 5], [[0.0] * 64, [0.5] * 64, [1.0] * 64])


def _turn_model(**extra) -> PixelNetRecogniser:
    params = {**TINY, "augment": "mirror", "turn_input": True, **extra}
    frames = large_test(4243, n=40)
    turn = np.where(np.arange(40) % 2 == 0, 0.0, 6.0)
    model = PixelNetRecogniser(**params)
    return model.fit_frames(frames.scanlines / 255.0, frames.labels, turn_rate=turn)


def test_a_turn_input_model_reads_the_turn_rate() -> None:
    model = _turn_model()
    assert model.layers[0] == Layer(5, 1, 6, 6)
    assert model.training_loss_ == pytest.approx(GOLDEN_TURN_LOSS, abs=1e-6)
    frames = large_test(4242, n=20)
    still = model.predict(frames.scanlines)
    # standing still is a turn rate of 0; another turn rate gives other scores
    at_rest = model.predict_turning(frames.scanlines, np.zeros(20))
    np.testing.assert_array_equal(at_rest.labels, still.labels)
    x = frames.scanlines / 255.0
    assert not np.allclose(model.scores(x, np.full(20, 9.0)), model.scores(x, np.zeros(20)))
    # the mirror average reads it the same way
    model.mirror_average = True
    seen, _ = network_forward(network_inputs(x, np.full(20, 9.0)), model.parameters_, model.layers)
    mirrored, _ = network_forward(
        network_inputs(x[:, ::-1], np.full(20, 9.0)), model.parameters_, model.layers
    )
    np.testing.assert_allclose(
        model.scores(x, np.full(20, 9.0)),
        log_softmax(seen) + log_softmax(mirrored[:, ::-1]),
        rtol=1e-5,
        atol=1e-5,
    )
    # a model without the input ignores a turn rate given to predict_turning
    plain = make_recogniser("best")
    np.testing.assert_array_equal(
        plain.predict_turning(frames.scanlines, np.full(20, 9.0)).labels,
        plain.predict(frames.scanlines).labels,
    )


GOLDEN_TURN_LOSS = 0.8863712


TURN_ERRORS = {
    "fit without turn rates": (
        lambda m, x, y: m.fit(x, y),
        "needs each frame's turn rate to fit",
    ),
    "no turn rate to fit_frames": (
        lambda m, x, y: m.fit_frames(x / 255.0, y),
        "needs each frame's turn_rate",
    ),
    "turn rate of the wrong shape": (
        lambda m, x, y: m.fit_frames(x / 255.0, y, turn_rate=np.zeros(3)),
        r"turn_rate must have shape \(2,\)",
    ),
    "NaN turn rate": (
        lambda m, x, y: m.fit_frames(x / 255.0, y, turn_rate=np.array([0.0, np.nan])),
        "turn_rate is NaN or infinite",
    ),
    "turn rate to a model without the input": (
        lambda m, x, y: PixelNetRecogniser(**TINY).fit_frames(x / 255.0, y, turn_rate=[0, 0]),
        "turn_rate given to a model without turn_input",
    ),
    "the splice augmentation": (
        lambda m, x, y: PixelNetRecogniser(turn_input=True).fit_frames(x, y, turn_rate=[0, 0]),
        "turn_input takes augment='mirror'",
    ),
    "turn_input not a bool": (
        lambda m, x, y: PixelNetRecogniser(turn_input=1, augment="mirror").fit(x, y),
        "turn_input must be true or false",
    ),
}


@pytest.mark.parametrize("case", list(TURN_ERRORS))
def test_turn_input_errors(case: str) -> None:
    call, message = TURN_ERRORS[case]
    model = PixelNetRecogniser(**{**TINY, "augment": "mirror", "turn_input": True})
    with pytest.raises(InputError, match=message):
        call(model, *_two_frames())


def test_train_cli_takes_the_turn_input(tmp_path: Path) -> None:
    out = tmp_path / "turning.json"
    args = ["train", "--frames", "30", "--epochs", "1", "--set", "motion", "--turn-input", "-q"]
    assert main([*args, "--out", str(out)]) == 0
    model = load_recogniser(out)
    assert model.turn_input is True and model.layers[0].c_in == 6


def test_evaluate_gives_a_turn_input_model_the_frames_turn_rates(tmp_path: Path, capsys) -> None:
    from linescan.data import save_npz

    model = _turn_model()
    path = tmp_path / "turning.json"
    model.save(path)
    frames = large_test(4242, n=60)
    data = tmp_path / "frames.npz"
    save_npz(frames, data)
    assert main(["evaluate", str(data), "--model", str(path)]) == 0
    shown = capsys.readouterr().out
    # the file's turn rates (2,495 pixels right), not a robot standing still (2,483)
    right = int(
        (model.predict_turning(frames.scanlines, frames.turn_rate).labels == frames.labels).sum()
    )
    still = int((model.predict(frames.scanlines).labels == frames.labels).sum())
    assert (right, still) == (2495, 2483)
    assert f"{right} / 3840" in shown
