"""Any line camera: the presets, the world, data files, every method and the metrics, end to end.

The 128-pixel TSL1401-like and the 102-pixel TSL3301-like cameras go through render → save →
load → every method of the benchmark's camera section → metrics; files without a camera load
as the K213; a model of one camera is refused (or resampled) on another.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oracles
from linescan.cameras import (
    CAMERAS,
    K213,
    TSL1401,
    TSL3301,
    LineCameraSpec,
    as_camera,
    pixel_map,
    preset_or_custom,
    resample_scanlines,
)
from linescan.cli import main
from linescan.data import FrameSet, load_frames, load_npz, save_csv, save_npz
from linescan.data.protocols import large_test, paper_train
from linescan.errors import DataFileError, InputError
from linescan.evaluation.benchmark import CAMERA_METHODS, BenchmarkConfig, score_set
from linescan.evaluation.metrics import summarise
from linescan.labels import Label, Third
from linescan.limits import as_integer, is_integer, short_repr
from linescan.optics import angle_to_pixel, pixel_edges
from linescan.perception import load_recogniser, make_recogniser
from linescan.perception.base import resampling_camera
from linescan.perception.edges import BACKENDS, edge_responses, find_regions, mask_half_width
from linescan.perception.neurofuzzy import region_features
from linescan.platform.simulated import robot_description
from linescan.representations.percept import Percept
from linescan.world import DEFAULT_WORLD, CameraSpec, render, world_with_camera

#: Hyper-parameters that keep the learned methods' fits short in the end-to-end test.
QUICK = {"neural": {"n_epochs": 2000}, "neuro-fuzzy": {"n_steps": 100}}


def test_the_presets_are_the_documented_numbers() -> None:
    assert (K213.n_pixels, K213.fov, K213.grey_levels) == (64, math.radians(36.0), 256)
    assert (TSL1401.n_pixels, TSL1401.grey_levels) == (128, 256)
    assert TSL1401.fov == pytest.approx(0.940054215564121, abs=1e-15)  # 2·atan(4.064 / 8)
    assert (TSL3301.n_pixels, TSL3301.grey_levels) == (102, 256)
    assert TSL3301.fov == pytest.approx(0.6908160557834339, abs=1e-15)  # 2·atan(4.318 / 12)
    assert list(CAMERAS) == ["k213", "tsl1401", "tsl3301"]
    assert TSL1401.describe() == "tsl1401 (128 px, 53.9°, 256 grey levels)"


def test_a_camera_is_its_numbers_not_its_name() -> None:
    assert LineCameraSpec(64, math.radians(36.0), 256, name="mine") == K213
    assert as_camera(None) is K213 and as_camera("TSL1401") is TSL1401
    assert as_camera(DEFAULT_WORLD.camera).name == "k213"
    assert as_camera(world_with_camera("tsl3301").camera) is TSL3301


def test_the_world_takes_any_camera_and_keeps_its_mount() -> None:
    world = world_with_camera(TSL1401)
    assert world.camera.line == TSL1401
    assert world.camera.height == DEFAULT_WORLD.camera.height
    assert world.camera.exposure_time == DEFAULT_WORLD.camera.exposure_time
    assert world.field == DEFAULT_WORLD.field


def test_a_camera_counts_its_pixels_and_levels_with_the_one_integer_check() -> None:
    assert as_integer(np.int16(64), "n", 3, 4096) == 64
    assert is_integer(np.int64(3)) and not is_integer(True) and not is_integer(3.0)
    with pytest.raises(InputError, match=r"^x must be an integer in 0\.\.9; got 10$"):
        as_integer(10, "x", 0, 9)
    with pytest.raises(
        InputError, match=r"^camera n_pixels must be an integer in 3\.\.4096; got True$"
    ):
        LineCameraSpec(True, 0.6)
    with pytest.raises(
        InputError, match=r"^camera grey_levels must be an integer in 2\.\.256; got 1$"
    ):
        LineCameraSpec(64, 0.6, 1)
    assert short_repr(10**40) == "a huge integer"
    assert short_repr("a" * 50) == repr("a" * 50)[:37] + "..."


def test_a_camera_described_by_its_numbers_is_named_after_its_preset() -> None:
    assert preset_or_custom(LineCameraSpec(128, TSL1401.fov, name="mine")) is TSL1401
    odd = preset_or_custom(LineCameraSpec(100, 0.5, name="mine"))
    assert odd == LineCameraSpec(100, 0.5) and odd.name == "custom"
    assert preset_or_custom(odd) is odd


def test_the_world_camera_is_a_line_camera_and_its_mounting() -> None:
    camera = DEFAULT_WORLD.camera
    assert camera.line is K213
    assert (camera.n_pixels, camera.fov, camera.grey_levels, camera.max_level) == (
        64,
        math.radians(36.0),
        256,
        255,
    )
    assert CameraSpec(line=LineCameraSpec(128, TSL1401.fov, name="mine")).line is TSL1401
    assert CameraSpec(line="tsl3301").line is TSL3301
    world = world_with_camera(LineCameraSpec(100, 0.5, name="mine"))
    assert world.camera.line.name == "custom" and world.camera.n_pixels == 100
    assert world_with_camera("k213") == DEFAULT_WORLD
    assert hash(world_with_camera("k213")) == hash(DEFAULT_WORLD)


def test_a_robot_description_carries_its_camera() -> None:
    description = robot_description(world_with_camera("tsl1401"))
    assert description.camera is TSL1401
    assert (description.n_pixels, description.fov, description.grey_levels) == (
        128,
        TSL1401.fov,
        256,
    )
    assert as_camera(description) is TSL1401


@pytest.mark.parametrize("camera", [TSL1401, TSL3301], ids=lambda c: c.name)
def test_render_of_another_camera_sees_the_same_ball_over_the_same_angle(
    camera: LineCameraSpec,
) -> None:
    pose, ball = np.array([0.0, 0.0, 0.0]), np.array([0.30, 0.05])
    k213 = render(pose, ball, rng=0)
    other = render(pose, ball, rng=0, world=world_with_camera(camera))
    turning = render(pose, ball, rng=0, world=world_with_camera(camera), turn_rate=40.0)
    for out in (other, turning):
        assert out.scanlines.shape == (1, camera.n_pixels) and out.scanlines.dtype == np.uint8
    # The angle the ball's pixels span (pinhole cells), to within a K213 pixel.
    widths = []
    for out, cam in ((k213, K213), (other, camera)):
        first, last = out.ball_extent[0]
        widths.append(pixel_edges(cam)[first] - pixel_edges(cam)[last + 1])
    assert widths[1] == pytest.approx(widths[0], abs=K213.mean_pitch)


def test_resampling_onto_the_same_camera_changes_nothing() -> None:
    x = np.random.default_rng(0).random((3, 64))
    np.testing.assert_allclose(resample_scanlines(x, K213, K213), x, atol=1e-12)
    np.testing.assert_array_equal(pixel_map(TSL1401, TSL1401), np.arange(128))


def test_resampling_is_the_mean_over_each_target_cell() -> None:
    rng = np.random.default_rng(1)
    x = rng.random((2, TSL1401.n_pixels))
    out = resample_scanlines(x, TSL1401, TSL3301)
    # Oracle: many points evenly over each target cell, in the source's pixel coordinate, each
    # reading the source pixel it falls in.
    cell = angle_to_pixel(pixel_edges(TSL3301), TSL1401)
    for j in (0, 17, 50, 101):
        points = np.linspace(cell[j], cell[j + 1], 100_001)
        middles = 0.5 * (points[1:] + points[:-1])
        expected = x[:, np.clip(np.floor(middles).astype(int), 0, 127)].mean(axis=1)
        np.testing.assert_allclose(out[:, j], expected, atol=1e-4)


def test_a_constant_frame_resamples_to_the_same_constant() -> None:
    flat = np.full((1, 102), 0.25)
    for target in (K213, TSL1401, resampling_camera(TSL3301, K213)):
        np.testing.assert_allclose(resample_scanlines(flat, TSL3301, target), 0.25)


def test_the_resampling_camera_has_the_model_s_pitch_and_covers_the_field() -> None:
    assert resampling_camera(K213, K213) == K213
    wide = resampling_camera(TSL1401, K213)
    assert wide.n_pixels == 101  # ceil(2·tan(26.9°) / (tan(18°) / 32)) = ceil(100.07)
    assert wide.fov >= TSL1401.fov
    assert math.tan(wide.fov / 2) / (wide.n_pixels / 2) == pytest.approx(
        math.tan(K213.fov / 2) / 32, rel=1e-12
    )
    assert resampling_camera(LineCameraSpec(32, 0.3), K213).n_pixels == 64


def test_a_k213_file_keeps_its_bytes_and_an_old_one_loads_as_k213(tmp_path: Path) -> None:
    frames = FrameSet(np.full((2, 64), 100, dtype=np.uint8))
    save_csv(frames, tmp_path / "k.csv")
    assert (tmp_path / "k.csv").read_text().splitlines()[0] == ",".join(["100"] * 64)
    np.savez(tmp_path / "old.npz", scanlines=frames.scanlines)  # no camera key: before cameras
    assert load_npz(tmp_path / "old.npz").camera is K213
    assert load_frames(tmp_path / "k.csv").camera is K213


def test_another_camera_s_files_record_it(tmp_path: Path) -> None:
    frames = paper_train(0, world=world_with_camera("tsl3301"))
    save_npz(frames, tmp_path / "t.npz")
    save_csv(frames, tmp_path / "t.csv", labels_path=tmp_path / "t.labels.csv")
    first = (tmp_path / "t.csv").read_text().splitlines()[0]
    assert first.startswith("# linescan camera: ") and json.loads(first[19:])["n_pixels"] == 102
    for back in (
        load_npz(tmp_path / "t.npz"),
        load_frames(tmp_path / "t.csv", tmp_path / "t.labels.csv"),
    ):
        assert back.camera == TSL3301 and back.camera.name == "tsl3301"
        np.testing.assert_array_equal(back.scanlines, frames.scanlines)
        np.testing.assert_array_equal(back.labels, frames.labels)
    assert frames.meta["camera"] == "TSL3301 (102 px, 39.6 deg, 256 grey levels), linescan.world"


def test_a_headerless_csv_of_another_camera_is_read_as_told(tmp_path: Path) -> None:
    (tmp_path / "raw.csv").write_text(",".join(["7"] * 128) + "\n")
    with pytest.raises(DataFileError, match="has 128 values, expected 64 grey levels"):
        load_frames(tmp_path / "raw.csv")
    assert load_frames(tmp_path / "raw.csv", camera="tsl1401").camera == TSL1401


def test_extents_are_checked_against_the_camera() -> None:
    scan = np.zeros((1, 102), dtype=np.uint8)
    FrameSet(scan, ball_extent=[[90, 101]], camera=TSL3301)
    with pytest.raises(InputError, match="0 <= first <= last <= 101"):
        FrameSet(scan, ball_extent=[[90, 102]], camera=TSL3301)


def test_a_shallower_grey_depth_scales_the_levels() -> None:
    six_bit = LineCameraSpec(64, K213.fov, 64)
    from linescan.validation import as_scanlines

    np.testing.assert_array_equal(as_scanlines(np.full((1, 64), 63), camera=six_bit), 1.0)
    k213 = make_recogniser("fuzzy-v2").predict(np.full((1, 64), 204))
    coarse = make_recogniser("fuzzy-v2").predict(np.full((1, 64), 51), camera=six_bit)
    np.testing.assert_array_equal(k213.labels, coarse.labels)  # 204/255 = 0.80, 51/63 = 0.81


def test_the_thirds_are_those_of_the_camera() -> None:
    centre = np.array([40.0, 50.0, 90.0])
    percept = Percept(ball_seen=np.ones(3, bool), ball_centre=centre, camera=TSL1401)
    assert percept.ball_third.tolist() == [Third.LEFT, Third.CENTRE, Third.RIGHT]


def test_the_edge_masks_span_the_k213_s_angle() -> None:
    assert [mask_half_width(c) for c in (K213, TSL1401, TSL3301)] == [2, 3, 3]
    assert mask_half_width(LineCameraSpec(16, K213.fov)) == 1
    # A step of h peaks at 2h whatever the mask's width: the thresholds keep their meaning.
    step = np.r_[np.full(60, 0.2), np.full(68, 0.6)]  # grey levels 51 and 153
    found = edge_responses(step, 0.2, camera=TSL1401)
    assert found.rising.max() == pytest.approx(0.8)
    assert np.flatnonzero(found.rising_edges[0]).tolist() == [59]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**16), threshold=st.floats(0.0, 1.0))
def test_wider_masks_agree_exactly_with_the_numpy_oracle(seed: int, threshold: float) -> None:
    levels = np.random.default_rng(seed).integers(0, 256, (4, TSL1401.n_pixels))
    x = levels / 255.0
    expected = oracles.regions(x, threshold, half=3)
    for backend in BACKENDS:
        found = find_regions(x, threshold, backend, camera=TSL1401)
        for field, value in expected.items():
            np.testing.assert_array_equal(getattr(found, field), value, err_msg=field)
        responses = edge_responses(x, threshold, backend, camera=TSL1401)
        np.testing.assert_array_equal(responses.rising, oracles.rising_response(x, 3))


def test_the_width_feature_is_an_angle() -> None:
    # A ball region of 16 K213 pixels spans the same angle as 16·pitch_k213 / pitch_tsl1401.
    k213 = np.full((1, 64), 200, dtype=np.uint8)
    k213[0, 24:40] = 100
    tsl = np.full((1, 128), 200, dtype=np.uint8)
    n = round(16 * K213.mean_pitch / TSL1401.mean_pitch)
    tsl[0, 56 : 56 + n] = 100
    widths = []
    for scan, camera in ((k213, K213), (tsl, TSL1401)):
        regions = find_regions(scan / 255.0, 0.15, camera=camera)
        widths.append(region_features(regions, ("width",))[1, 0])
    assert widths[0] == 16 / 64
    assert widths[1] == pytest.approx(widths[0], rel=0.05)


@pytest.fixture(scope="module", params=["tsl1401", "tsl3301"])
def camera_sets(request: pytest.FixtureRequest, tmp_path_factory) -> tuple[FrameSet, FrameSet]:
    """paper-train and a 200-frame large-test of the camera, through an .npz file each."""
    world = world_with_camera(request.param)
    folder = tmp_path_factory.mktemp(request.param)
    sets = []
    for name, frames in (
        ("train", paper_train(0, world=world)),
        ("test", large_test(7, n=200, world=world)),
    ):
        save_npz(frames, folder / f"{name}.npz")
        sets.append(load_npz(folder / f"{name}.npz"))
    return sets[0], sets[1]


#: (camera, method) -> frames of the 200 with the ball's location right: pinned, so that a
#: change in how a method reads another camera shows.
LOCATION_COUNTS = {
    ("tsl1401", "threshold"): 91,
    ("tsl1401", "threshold-std"): 110,
    ("tsl1401", "neural"): 50,
    ("tsl1401", "fuzzy-v1"): 82,
    ("tsl1401", "fuzzy-v2"): 138,
    ("tsl1401", "fuzzy-v3"): 54,
    ("tsl1401", "neuro-fuzzy"): 173,
    ("tsl1401", "pixelnet-sim"): 195,
    ("tsl3301", "threshold"): 98,
    ("tsl3301", "threshold-std"): 110,
    ("tsl3301", "neural"): 66,
    ("tsl3301", "fuzzy-v1"): 89,
    ("tsl3301", "fuzzy-v2"): 145,
    ("tsl3301", "fuzzy-v3"): 67,
    ("tsl3301", "neuro-fuzzy"): 170,
    ("tsl3301", "pixelnet-sim"): 194,
}


@pytest.mark.parametrize("method", CAMERA_METHODS)
def test_every_method_reads_another_camera_end_to_end(
    method: str, camera_sets: tuple[FrameSet, FrameSet]
) -> None:
    train, test = camera_sets
    recogniser = make_recogniser(method, **QUICK.get(method, {}))
    recogniser.fit(train.scanlines, train.labels, camera=train.camera)
    percept = recogniser.predict(test.scanlines, camera=test.camera)
    assert percept.camera == test.camera
    if percept.labels is not None:
        assert percept.labels.shape == (200, test.camera.n_pixels)
    metrics = {m.name: m for m in summarise(score_set(test, percept))}
    location = metrics["ball_location"]
    assert location.n == 200
    assert location.k == LOCATION_COUNTS[test.camera.name, method]


def test_a_network_fitted_on_one_camera_refuses_another(tmp_path: Path) -> None:
    train = paper_train(0, world=world_with_camera("tsl3301"))
    network = make_recogniser("neural", n_epochs=20).fit(
        train.scanlines, train.labels, camera="tsl3301"
    )
    assert network.hidden_weights_.shape == (103, 4)
    network.save(tmp_path / "n.json")
    back = load_recogniser(tmp_path / "n.json")
    assert back.camera == TSL3301
    np.testing.assert_array_equal(back.hidden_weights_, network.hidden_weights_)
    with pytest.raises(InputError, match="one input per pixel"):
        back.predict(np.zeros((1, 64), dtype=np.uint8), camera=K213)
    with pytest.raises(InputError, match=r"shape \(102,\) or \(N, 102\)"):
        back.predict(np.zeros((1, 64), dtype=np.uint8))


def test_the_shipped_network_resamples_other_cameras() -> None:
    shipped = make_recogniser("pixelnet-sim")
    assert shipped.camera == K213
    shipped.fit(np.zeros((1, 128), dtype=np.uint8), camera=TSL1401)
    assert shipped.camera == K213  # it learns nothing: its camera is its model's
    frames = large_test(3, n=50, world=world_with_camera("tsl1401"))
    percept = shipped.predict(frames.scanlines, camera="tsl1401")
    assert percept.labels.shape == (50, 128) and percept.camera == TSL1401
    ball = (percept.labels == Label.BALL).any(axis=1) == (frames.labels == Label.BALL).any(axis=1)
    assert ball.mean() > 0.9


def test_a_pixel_network_of_one_camera_is_refused_on_another_pixel_count() -> None:
    from linescan.perception.pixelnet import PixelNetRecogniser
    from linescan.perception.pixelnet.shipped import shipped_data

    data = {**shipped_data(), "camera": TSL1401.to_dict()}
    with pytest.raises(DataFileError, match="trained for 64 pixels, not the 128 of its camera"):
        PixelNetRecogniser.from_dict(data)


def test_the_benchmark_camera_section_follows_the_config() -> None:
    config = BenchmarkConfig(large_n=500, methods=("fuzzy-v2", "pixelnet"))
    assert config.camera_methods == ("fuzzy-v2",) and config.camera_frames == 500
    assert BenchmarkConfig(cameras=()).camera_frames == 0
    assert BenchmarkConfig().camera_frames == 3000
    with pytest.raises(InputError, match="unknown camera"):
        BenchmarkConfig(cameras=("k214",))


def test_cli_generates_and_evaluates_another_camera(tmp_path: Path, capsys) -> None:
    out = tmp_path / "t.npz"
    assert (
        main(["generate", "paper-test", "--camera", "tsl1401", "--frames", "20", "--out", str(out)])
        == 0
    )
    assert "camera tsl1401 (128 px" in capsys.readouterr().out
    assert load_npz(out).camera == TSL1401
    assert main(["evaluate", str(out), "--method", "fuzzy-v2"]) == 0
    assert "ball_location" in capsys.readouterr().out


@settings(max_examples=60, deadline=None)
@given(
    source=st.tuples(st.integers(3, 300), st.floats(0.05, 2.8)),
    target=st.tuples(st.integers(3, 300), st.floats(0.05, 2.8)),
    seed=st.integers(0, 2**16),
)
def test_resampling_stays_within_the_source_s_grey_levels(source, target, seed) -> None:
    a, b = LineCameraSpec(*source), LineCameraSpec(*target)
    x = np.random.default_rng(seed).random((2, a.n_pixels))
    out = resample_scanlines(x, a, b)
    assert out.shape == (2, b.n_pixels) and np.all(np.isfinite(out))
    assert np.all(out >= x.min(axis=1, keepdims=True) - 1e-12)
    assert np.all(out <= x.max(axis=1, keepdims=True) + 1e-12)
    np.testing.assert_allclose(resample_scanlines(np.full((1, a.n_pixels), 0.5), a, b), 0.5)
    assert pixel_map(a, b).min() >= 0 and pixel_map(a, b).max() < a.n_pixels


@settings(max_examples=60, deadline=None)
@given(
    n_pixels=st.one_of(st.integers(-5, 5000), st.floats(allow_nan=True), st.none()),
    fov=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 4)),
    grey_levels=st.one_of(st.integers(-2, 1000), st.booleans()),
)
def test_a_camera_is_valid_or_one_input_error(n_pixels, fov, grey_levels) -> None:
    try:
        camera = LineCameraSpec(n_pixels, fov, grey_levels)
    except InputError as exc:
        assert str(exc).startswith("camera ")
        return
    assert 3 <= camera.n_pixels <= 4096 and 0 < camera.fov < math.pi
    assert 2 <= camera.grey_levels <= 256


# -- the closed loop -------------------------------------------------------------------------
def test_a_match_plays_on_the_128_pixel_camera_from_its_own_frames() -> None:
    from linescan.play.match import Condition
    from linescan.play.recording import record_match

    world = world_with_camera(TSL1401)
    condition = Condition("play", "neuro-fuzzy", "neuro-fuzzy")
    result, trace = record_match(condition, 4.0, 1, quiet=True, world=world)
    assert trace.scanlines.shape[1:] == (1, 128)
    assert trace.labels.shape[1:] == (1, 128)
    # The recogniser read the robot's own 128 pixels: the ball it reported lies on them.
    assert np.any(trace.labels == Label.BALL)
    assert result.goals.shape == (1,)


def test_the_cli_plays_on_another_camera_and_refuses_an_unknown_one(capsys) -> None:
    assert main(["play", "--seed", "1", "--duration", "2", "--camera", "tsl3301", "-q"]) == 0
    assert "camera tsl3301" in capsys.readouterr().out
    assert main(["play", "--camera", "k999", "-q"]) == 2
    assert "unknown camera 'k999'" in capsys.readouterr().err


def test_a_match_study_takes_a_camera_and_refuses_an_unknown_one() -> None:
    from linescan.evaluation.match import run_match_study
    from linescan.play.match import MatchConfig

    small = dict(episodes=2, duration=3.0, conditions=("truth",), workers=1, chunk=2)
    default = run_match_study(MatchConfig(**small), quiet=True).records
    k213 = run_match_study(MatchConfig(**small, camera="k213"), quiet=True).records
    assert json.dumps([r.__dict__ for r in default]) == json.dumps([r.__dict__ for r in k213])
    other = run_match_study(MatchConfig(**small, camera="tsl3301"), quiet=True)
    assert other.results[0].goals.shape == (2,)
    with pytest.raises(InputError, match="unknown camera 'k64'"):
        MatchConfig(camera="k64")
