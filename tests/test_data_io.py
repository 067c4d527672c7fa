"""Loading and saving frame sets: round trips, and one clear error for each kind of bad file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from linescan.data import FrameSet, load_frames, load_npz, save_csv, save_npz
from linescan.errors import DataFileError, InputError, LinescanError


def _frames(n: int = 5, seed: int = 0) -> FrameSet:
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, 4, (n, 64))
    return FrameSet(
        scanlines=rng.integers(0, 256, (n, 64)).astype(np.uint8),
        labels=labels,
        ball_distance=np.where(rng.random(n) < 0.5, np.nan, rng.random(n)),
        ball_extent=np.tile([3, 9], (n, 1)),
        goal_extent=np.tile([-1, -1], (n, 1)),
        robot_pose=rng.normal(size=(n, 3)) * 0.1,
        ball_xy=rng.normal(size=(n, 2)) * 0.1,
        turn_rate=rng.normal(size=n),
        meta={"generator": "test", "seed": seed},
    )


def _write(path: Path, **arrays: object) -> Path:
    np.savez(path, **arrays)
    return path


def test_npz_round_trip_keeps_every_array(tmp_path: Path) -> None:
    frames = _frames()
    save_npz(frames, tmp_path / "f.npz")
    back = load_npz(tmp_path / "f.npz")
    for name, array in frames.arrays().items():
        np.testing.assert_array_equal(getattr(back, name), array)
        assert getattr(back, name).dtype == array.dtype
    assert back.meta == frames.meta
    assert list(tmp_path.iterdir()) == [tmp_path / "f.npz"]  # no temporary file left behind


def test_saving_twice_gives_the_same_bytes(tmp_path: Path) -> None:
    save_npz(_frames(), tmp_path / "a.npz")
    save_npz(_frames(), tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_csv_round_trip(tmp_path: Path) -> None:
    frames = _frames()
    save_csv(frames, tmp_path / "s.csv", tmp_path / "l.csv")
    back = load_frames(tmp_path / "s.csv", labels_path=tmp_path / "l.csv")
    np.testing.assert_array_equal(back.scanlines, frames.scanlines)
    np.testing.assert_array_equal(back.labels, frames.labels)


def test_csv_without_labels_and_with_blank_and_comment_lines(tmp_path: Path) -> None:
    row = ",".join(str(v) for v in range(64))
    (tmp_path / "s.csv").write_text(f"# K213 frames\n{row}\n\n{row}\n")
    frames = load_frames(tmp_path / "s.csv")
    assert frames.scanlines.shape == (2, 64) and frames.labels is None


BAD_NPZ = {
    "wrong shape": (dict(scanlines=np.zeros((3, 63), np.uint8)), None, "shape"),
    "wrong dtype": (dict(scanlines=np.zeros((3, 64), np.float64)), None, "dtype float64"),
    "out of range": (
        dict(scanlines=np.r_[np.zeros((2, 64)), np.full((1, 64), 300)].astype(np.int16)),
        2,
        "outside 0..255",
    ),
    "NaN": (
        dict(
            scanlines=np.zeros((3, 64), np.uint8),
            robot_pose=np.r_[np.zeros((1, 3)), [[0, np.nan, 0]], np.zeros((1, 3))],
        ),
        1,
        "NaN",
    ),
    "unknown label": (
        dict(
            scanlines=np.zeros((3, 64), np.uint8),
            labels=np.r_[np.zeros((1, 64)), np.full((2, 64), 5)].astype(np.int8),
        ),
        1,
        "unknown label code 5",
    ),
    "mismatched lengths": (
        dict(scanlines=np.zeros((3, 64), np.uint8), labels=np.zeros((4, 64), np.int8)),
        None,
        "4 frames but scanlines have 3",
    ),
    "bad extent": (
        dict(scanlines=np.zeros((2, 64), np.uint8), ball_extent=np.array([[-1, -1], [9, 3]])),
        1,
        "ball_extent",
    ),
    "unknown array": (
        dict(scanlines=np.zeros((2, 64), np.uint8), colour=np.zeros(2)),
        None,
        "unknown arrays",
    ),
    "no scanlines": (dict(labels=np.zeros((2, 64), np.int8)), None, "no 'scanlines'"),
    "no frames": (dict(scanlines=np.zeros((0, 64), np.uint8)), None, "holds no frames"),
    "half-NaN ball_xy": (
        dict(
            scanlines=np.zeros((3, 64), np.uint8), ball_xy=np.array([[0, 0], [0, 0], [1, np.nan]])
        ),
        2,
        "ball_xy mixes",
    ),
    "distance of an unseen ball": (
        dict(
            scanlines=np.zeros((2, 64), np.uint8),
            ball_distance=np.array([0.3, 0.4]),
            ball_extent=np.array([[3, 9], [-1, -1]]),
        ),
        1,
        "ball_distance is a number where ball_extent",
    ),
    "meta not JSON": (
        dict(scanlines=np.zeros((2, 64), np.uint8), meta=np.asarray("{oops")),
        None,
        "meta",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_NPZ))
def test_bad_npz_gets_one_clear_error(tmp_path: Path, case: str) -> None:
    arrays, row, words = BAD_NPZ[case]
    path = _write(tmp_path / "bad.npz", **arrays)
    with pytest.raises(DataFileError) as info:
        load_npz(path)
    message = str(info.value)
    assert str(path) in message and words in message
    assert info.value.row == row
    if row is not None:
        assert f"row {row}" in message
    assert isinstance(info.value, ValueError) and isinstance(info.value, LinescanError)


def test_truncated_npz(tmp_path: Path) -> None:
    save_npz(_frames(), tmp_path / "f.npz")
    data = (tmp_path / "f.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(DataFileError, match=r"truncated|not a valid"):
        load_npz(tmp_path / "cut.npz")


def test_not_an_npz(tmp_path: Path) -> None:
    (tmp_path / "text.npz").write_text("hello, world\n")
    with pytest.raises(DataFileError, match=r"text\.npz: is not an \.npz archive"):
        load_npz(tmp_path / "text.npz")
    np.save(tmp_path / "single.npy", np.zeros((2, 64), np.uint8))
    with pytest.raises(DataFileError, match=r"single \.npy"):
        load_npz(tmp_path / "single.npy")


def test_missing_file_and_unknown_extension(tmp_path: Path) -> None:
    with pytest.raises(DataFileError, match="does not exist"):
        load_frames(tmp_path / "absent.npz")
    (tmp_path / "x.txt").write_text("1")
    with pytest.raises(DataFileError, match="unknown extension"):
        load_frames(tmp_path / "x.txt")


def test_pickled_object_arrays_are_refused(tmp_path: Path) -> None:
    np.savez(tmp_path / "p.npz", scanlines=np.array([{"a": 1}], dtype=object))
    with pytest.raises(DataFileError, match="pickle"):
        load_npz(tmp_path / "p.npz")


@pytest.mark.parametrize(
    ("line", "words"),
    [
        (",".join(["7"] * 63), "63 values, expected 64"),
        (",".join(["7"] * 63 + ["x"]), "'x' is not an integer"),
        (",".join(["7"] * 63 + ["256"]), "256 is outside 0..255"),
        (",".join(["7"] * 63 + ["-1"]), "-1 is outside 0..255"),
        (",".join(["7"] * 62 + ["+-5", "x"]), "'+-5' is not an integer"),
        (",".join(["7"] * 63 + ["²"]), "'²' is not an integer"),
        (",".join(["7"] * 63 + ["1_0"]), "'1_0' is not an integer"),
        (",".join(["7"] * 63 + ["٣"]), "'٣' is not an integer"),
        (",".join(["7"] * 63 + [""]), "'' is not an integer"),
        (",".join(["7"] * 63 + ["7.0"]), "'7.0' is not an integer"),
    ],
)
def test_bad_csv_row_names_the_line(tmp_path: Path, line: str, words: str) -> None:
    good = ",".join(["7"] * 64)
    path = tmp_path / "s.csv"
    path.write_text(f"{good}\n{good}\n{line}\n")
    with pytest.raises(DataFileError) as info:
        load_frames(path)
    assert words in str(info.value) and "line 3" in str(info.value) and str(path) in str(info.value)


def test_csv_labels_checked_and_counted(tmp_path: Path) -> None:
    good = ",".join(["7"] * 64)
    (tmp_path / "s.csv").write_text(f"{good}\n{good}\n")
    (tmp_path / "l.csv").write_text(",".join(["0"] * 64) + "\n")
    with pytest.raises(DataFileError, match="1 frames of labels but"):
        load_frames(tmp_path / "s.csv", labels_path=tmp_path / "l.csv")
    (tmp_path / "l.csv").write_text(",".join(["0"] * 63 + ["4"]) + "\n" + ",".join(["0"] * 64))
    with pytest.raises(DataFileError, match=r"line 1: value 4 is outside 0..3"):
        load_frames(tmp_path / "s.csv", labels_path=tmp_path / "l.csv")


def test_empty_csv(tmp_path: Path) -> None:
    (tmp_path / "e.csv").write_text("\n")
    with pytest.raises(DataFileError, match="no frames"):
        load_frames(tmp_path / "e.csv")


def test_failed_save_leaves_nothing_half_written(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "f.npz"
    target.write_bytes(b"old")
    written = []

    def half_then_fail(member, header: object) -> None:
        # The first member's header: the archive is half written when the disk fills.
        member.write(b"half an array")
        written.extend(p.name for p in tmp_path.iterdir() if p != target)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np.lib.format, "write_array_header_1_0", half_then_fail)
    with pytest.raises(OSError, match="No space"):
        save_npz(_frames(), target)
    assert len(written) == 1  # a temporary file beside the target was being written
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.npz"]


def test_failed_csv_save_keeps_the_old_pair(tmp_path: Path, monkeypatch) -> None:
    scan, lab = tmp_path / "s.csv", tmp_path / "s.labels.csv"
    scan.write_text("old scanlines\n")
    lab.write_text("old labels\n")
    real_savetxt = np.savetxt
    calls = []

    def fail_on_labels(handle, array, **kwargs: object) -> None:
        calls.append(array.shape)
        real_savetxt(handle, array[:1], **kwargs)
        if len(calls) == 2:  # the labels file, after the scanlines were written in full
            raise OSError(28, "No space left on device")
        real_savetxt(handle, array[1:], **kwargs)

    monkeypatch.setattr(np, "savetxt", fail_on_labels)
    with pytest.raises(OSError, match="No space"):
        save_csv(_frames(), scan, lab)
    assert len(calls) == 2
    assert scan.read_text() == "old scanlines\n" and lab.read_text() == "old labels\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.labels.csv"]


def test_empty_sets_are_neither_written_nor_read(tmp_path: Path) -> None:
    empty = _frames().subset(slice(0, 0))
    for save in (save_npz, save_csv):
        with pytest.raises(DataFileError, match="no frames"):
            save(empty, tmp_path / "e.x")
    assert list(tmp_path.iterdir()) == []


def test_frameset_constructor_validates() -> None:
    with pytest.raises(InputError, match="frame 2"):
        FrameSet(
            np.zeros((3, 64), np.uint8),
            labels=np.r_[np.zeros((2, 64)), np.full((1, 64), 9)].astype(int),
        )
    with pytest.raises(InputError, match="JSON"):
        FrameSet(np.zeros((1, 64), np.uint8), meta={"x": object()})


def test_frameset_checks_ball_rows_and_distances() -> None:
    with pytest.raises(InputError, match=r"ball_xy mixes .*\(frame 1\)"):
        FrameSet(np.zeros((2, 64), np.uint8), ball_xy=[[0.1, 0.2], [np.nan, 0.3]])
    with pytest.raises(InputError, match=r"ball_distance is a number .*\(frame 0\)"):
        FrameSet(np.zeros((1, 64), np.uint8), ball_distance=[0.3], ball_extent=[[-1, -1]])
    # Unseen with NaN, and a seen ball whose distance is unknown, are fine.
    FrameSet(
        np.zeros((2, 64), np.uint8), ball_distance=[np.nan] * 2, ball_extent=[[-1, -1], [2, 5]]
    )


def test_subset_of_one_integer_is_a_set_of_one() -> None:
    frames = _frames(6)
    one = frames.subset(2)
    assert len(one) == 1 and one.scanlines.shape == (1, 64)
    np.testing.assert_array_equal(one.labels[0], frames.labels[2])
    assert len(frames.subset(np.int64(-1))) == 1


def test_subset_and_concat() -> None:
    frames = _frames(6)
    both = FrameSet.concat([frames.subset(slice(0, 2)), frames.subset(slice(2, 6))])
    np.testing.assert_array_equal(both.scanlines, frames.scanlines)
    np.testing.assert_array_equal(both.ball_distance, frames.ball_distance)
    assert json.dumps(both.meta)


def test_written_files_honour_the_umask(tmp_path: Path) -> None:
    import os

    old = os.umask(0o022)
    try:
        save_npz(_frames(), tmp_path / "f.npz")
    finally:
        os.umask(old)
    assert (tmp_path / "f.npz").stat().st_mode & 0o777 == 0o644


def test_subset_out_of_range_is_an_input_error() -> None:
    frames = _frames(3)
    assert len(frames.subset(2)) == 1
    with pytest.raises(InputError, match="cannot select frames"):
        frames.subset(7)
    with pytest.raises(InputError, match="cannot select frames"):
        frames.subset(np.array([True, False]))


def test_odometry_csv_is_read_as_the_other_csv_files(tmp_path: Path, monkeypatch) -> None:
    from dataclasses import replace

    import linescan.files
    from linescan.data.io import load_odometry_csv

    path = tmp_path / "x.odometry.csv"
    path.write_text("\ufeff# episode,time,encoder_left,encoder_right\n0,0.05,3,-4\n0,0.1,5,-6\n")
    read = load_odometry_csv(path)  # the byte-order mark is skipped, as in a scanlines CSV
    assert read["episode"].tolist() == [0, 0] and read["time"].tolist() == [0.05, 0.1]
    assert read["encoders"].tolist() == [[3, -4], [5, -6]]
    path.write_bytes(b"0,0.05,\xff\xfe,1\n")
    with pytest.raises(DataFileError, match="is not a text file"):
        load_odometry_csv(path)
    with pytest.raises(DataFileError, match="is a directory"):
        load_odometry_csv(tmp_path)
    path.write_text("0,0.05,3,-4\n")
    small = replace(linescan.files.LIMITS, max_file_bytes=4)
    monkeypatch.setattr(linescan.files, "LIMITS", small)
    with pytest.raises(DataFileError, match="is larger than 4 bytes"):
        load_odometry_csv(path)
