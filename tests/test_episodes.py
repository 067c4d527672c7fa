"""The episodes protocol: golden counts of a small seeded run, files, and every bad sequence."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from linescan.data import FrameSet, load_frames, save_csv, save_npz
from linescan.data.io import load_odometry_csv
from linescan.errors import DataFileError, InputError
from linescan.labels import Label
from linescan.play.datasets import DATA_SETS, generate
from linescan.play.episodes import EPISODE_SPEC, EpisodeSpec, episodes, sequence_starts

SMALL = EpisodeSpec(frames_per_episode=30)


@pytest.fixture(scope="module")
def small() -> FrameSet:
    return episodes(7, n=120, spec=SMALL)


def test_spec_defaults_are_pinned():
    spec = EPISODE_SPEC
    assert spec.frames_per_episode == 100
    assert (spec.sweep_share, spec.opponent_share, spec.rolling_share) == (0.5, 0.5, 0.5)
    assert spec.sweep_turn_rate == (0.5, 11.0)
    assert spec.ball_speed == (0.1, 0.5)
    assert spec.sweep_hold == (0.2, 1.2)


def test_golden_counts_of_a_small_seeded_run(small):
    assert len(small) == 120
    # Four matches of 30 frames; a goal's kick-off in one of them starts a fifth episode.
    assert np.unique(small.episode).tolist() == [0, 1, 2, 3, 4]
    assert int((small.labels == Label.BALL).any(axis=1).sum()) == 16
    assert int(np.abs(small.encoders).sum()) == 149109
    assert int(small.scanlines.astype(np.int64).sum()) == 1130094
    assert int(np.isfinite(small.opponent_pose[:, 0]).sum()) == 60
    assert small.meta["episode_kind"] == ["sweep", "sweep", "behaviour", "behaviour", "behaviour"]
    assert small.meta["episode_opponent"] == [True, False, True, False, False]


def test_same_seed_same_bytes_other_seed_other_frames(small):
    again = episodes(7, n=120, spec=SMALL)
    for name, array in small.arrays().items():
        assert np.array_equal(array, getattr(again, name), equal_nan=True), name
    other = episodes(8, n=120, spec=SMALL)
    assert not np.array_equal(other.scanlines, small.scanlines)


def test_frames_are_sequences_at_the_control_period(small):
    starts = sequence_starts(small)
    assert starts.sum() == 5
    steps = np.diff(small.time)[~starts[1:]]
    assert np.allclose(steps, 0.05)
    # Episodes start with their encoders where the previous frame left them or at a placement.
    assert small.meta["control_period"] == 0.05
    assert small.turn_rate.shape == (120,)


def test_sweeps_turn_fast():
    sweeps = episodes(3, n=60, spec=replace(SMALL, sweep_share=1.0))
    assert np.abs(sweeps.turn_rate).max() > 5.0


def test_registered_as_a_protocol(small):
    assert DATA_SETS["episodes"] is episodes
    frames = generate("episodes", 7, n=120, spec=SMALL)
    assert np.array_equal(frames.scanlines, small.scanlines)
    with pytest.raises(InputError, match=r"EpisodeSpec\.opponent_share"):
        generate("episodes", 7, n=120, opponents=0.5)


@pytest.mark.parametrize(
    "change",
    [
        {"frames_per_episode": 1},
        {"sweep_share": 1.5},
        {"opponent_share": -0.1},
        {"ball_speed": (0.5, 0.1)},
        {"sweep_turn_rate": (1.0,)},
        {"sweep_hold": (0.0, 0.0)},
    ],
)
def test_spec_refuses_bad_values(change):
    with pytest.raises(InputError):
        EpisodeSpec(**change)


def test_bad_arguments():
    with pytest.raises(InputError, match="n must be"):
        episodes(0, n=10, spec=SMALL)
    with pytest.raises(InputError, match="seed"):
        episodes(-1, n=30, spec=SMALL)
    with pytest.raises(InputError, match="EpisodeSpec"):
        episodes(0, n=30, spec={"frames_per_episode": 30})


def test_npz_round_trip(small, tmp_path):
    path = tmp_path / "ep.npz"
    save_npz(small, path)
    back = load_frames(path)
    for name, array in small.arrays().items():
        assert np.array_equal(array, getattr(back, name), equal_nan=True), name
    assert back.meta["episode_kind"] == small.meta["episode_kind"]
    assert back.encoders.dtype == np.int64 and back.episode.dtype == np.int64


def test_csv_round_trip(small, tmp_path):
    path, labels, odometry = (tmp_path / n for n in ("ep.csv", "ep.labels.csv", "ep.odometry.csv"))
    save_csv(small, path, labels_path=labels, odometry_path=odometry)
    assert odometry.read_text().splitlines()[0] == "# episode,time,encoder_left,encoder_right"
    back = load_frames(path, labels, odometry)
    assert np.array_equal(back.time, small.time)
    assert np.array_equal(back.encoders, small.encoders)
    assert np.array_equal(back.episode, small.episode)
    assert np.array_equal(back.labels, small.labels)
    assert sequence_starts(back, period=0.05).sum() == 5


def _with(frames: FrameSet, **arrays) -> FrameSet:
    return replace(frames, **arrays)


def test_missing_odometry_is_named(small):
    with pytest.raises(InputError, match="no 'encoders' column"):
        sequence_starts(_with(small, encoders=None))
    with pytest.raises(InputError, match=r"no 'time' column .* and no 'episode' column"):
        sequence_starts(_with(small, time=None, episode=None))


def test_time_running_backwards_names_the_frame(small):
    time = small.time.copy()
    time[10] = time[8]
    with pytest.raises(InputError, match="time is not increasing at frame 10"):
        sequence_starts(_with(small, time=time))


def test_a_gap_names_the_frame(small):
    time = small.time.copy()
    time[12:30] += 0.2
    with pytest.raises(InputError, match="gap in time at frame 12"):
        sequence_starts(_with(small, time=time))


def test_mixed_episode_ids_name_the_frame(small):
    episode = small.episode.copy()
    episode[60:70] = 0
    with pytest.raises(InputError, match="episode 0 comes back at frame 60"):
        sequence_starts(_with(small, episode=episode))


def test_bad_sequence_arrays_are_refused_by_the_frame_set(small):
    with pytest.raises(InputError, match="episode holds a negative episode id"):
        _with(small, episode=-small.episode - 1)
    with pytest.raises(InputError, match="encoders must be integers"):
        _with(small, encoders=small.encoders.astype(float))
    with pytest.raises(InputError, match="time holds NaN"):
        _with(small, time=np.full(len(small), np.nan))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("0,0.0,1\n", "no encoder_right column"),
        ("0,0.0,1,2,3\n", "too many columns"),
        ("0,zero,1,2\n", "time 'zero' is not a number"),
        ("0.5,0.0,1,2\n", "'0.5' is not an integer"),
        ("# only a header\n", "holds no frames"),
    ],
)
def test_bad_odometry_csv(tmp_path, text, match):
    path = tmp_path / "odometry.csv"
    path.write_text(text)
    with pytest.raises(DataFileError, match=match):
        load_odometry_csv(path)


def test_odometry_csv_must_match_the_scanlines(small, tmp_path):
    path, odometry = tmp_path / "ep.csv", tmp_path / "ep.odometry.csv"
    save_csv(small.subset(slice(0, 5)), path)
    odometry.write_text("0,0.0,0,0\n")
    with pytest.raises(DataFileError, match="1 frames of odometry but"):
        load_frames(path, odometry_path=odometry)
    with pytest.raises(DataFileError, match="go only with a CSV"):
        load_frames(tmp_path / "x.npz", odometry_path=odometry)
    with pytest.raises(DataFileError, match="carry no episode"):
        save_csv(FrameSet(small.scanlines[:2]), path, odometry_path=odometry)
    with pytest.raises(DataFileError, match="does not exist"):
        load_odometry_csv(tmp_path / "missing.csv")
