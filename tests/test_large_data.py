"""Data larger than memory (issue 19, item 13): sets written, read and scored a block at a time.

The files of today's sizes keep their bytes; a set larger than a block is drawn in blocks of
their own seeds, written block by block and loaded back as the set generated in memory; a file
read and scored in blocks of 7 frames gives the figures and predictions of one piece; every
error of the block readers and writers is reached. Speed and memory are measured by
``benchmarks/large_data.py``, not here.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

import linescan.play.datasets as datasets
from linescan.cameras import TSL1401
from linescan.cli import main
from linescan.data import FrameSet, load_frames, save_npz
from linescan.data.io import iter_frames
from linescan.data.npz_stream import NpzWriter
from linescan.data.protocols import large_test, paper_test
from linescan.data.writing import FrameSetWriter, npz_others
from linescan.errors import DataFileError, InputError
from linescan.evaluation.benchmark import predict_set, score_set
from linescan.evaluation.metrics import ScoreTotals, summarise
from linescan.perception import make_recogniser
from linescan.play.datasets import block_seed, generate, generate_blocks


def _members_digest(path: Path) -> str:
    """Each member's name, decompressed bytes and compressed size: the archive but its dates."""
    digest = hashlib.sha256()
    with zipfile.ZipFile(path) as archive:
        for info in archive.infolist():
            digest.update(info.filename.encode())
            digest.update(archive.read(info))
            digest.update(str(info.compress_size).encode())
    return digest.hexdigest()


def _arrays_equal(a: FrameSet, b: FrameSet) -> None:
    assert a.arrays().keys() == b.arrays().keys()
    for name, array in a.arrays().items():
        assert array.dtype == b.arrays()[name].dtype, name
        assert np.array_equal(array, b.arrays()[name], equal_nan=True), name


# -- Today's files keep their bytes ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "members"),
    [
        # Digests of the files main wrote before blocks existed (their members; dates aside).
        (
            ["paper-train"],
            "13543f5849149cb34985ac7ccad101d269b6d67c7c07208d6749e50420ad441b",
        ),
        (
            ["paper-test"],
            "736fc20accdf506a6c737ae6fe89e3bf0c135e9a36bdb265622f9890c2594e85",
        ),
        (
            ["large-test", "-n", "10000"],
            "6acec4c1b9856449ba442d1219e07e5c3c97d966e69a929d7f9388e0a50a54f7",
        ),
    ],
)
def test_generated_files_keep_the_bytes_they_had(argv, members, tmp_path, capsys) -> None:
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    assert main(["generate", *argv, "--seed", "0", "--out", str(first), "-q"]) == 0
    assert _members_digest(first) == members
    time.sleep(1.1)  # the members' dates are fixed: a second later, the same bytes
    assert main(["generate", *argv, "--seed", "0", "--out", str(second), "-q"]) == 0
    assert first.read_bytes() == second.read_bytes()


def test_save_npz_is_numpys_archive_with_fixed_dates(tmp_path, monkeypatch) -> None:
    frames = paper_test(4)
    save_npz(frames, tmp_path / "ours.npz")
    monkeypatch.setattr(zipfile.time, "localtime", lambda *a: time.gmtime(315532800))
    arrays = {
        **frames.arrays(),
        **{k: np.asarray(v) for k, v in npz_others(frames.meta, frames.camera).items()},
    }
    np.savez_compressed(tmp_path / "numpy.npz", **arrays)
    assert (tmp_path / "ours.npz").read_bytes() == (tmp_path / "numpy.npz").read_bytes()


def test_a_csv_written_by_blocks_is_the_csv_written_whole(tmp_path, monkeypatch) -> None:
    assert main(["generate", "large-test", "-n", "90", "--out", str(tmp_path / "w.csv"), "-q"]) == 0
    monkeypatch.setattr(datasets, "BLOCK_FRAMES", 40)
    frames = generate("large-test", 0, n=90)
    with FrameSetWriter(tmp_path / "b.csv", tmp_path / "b.labels.csv") as out:
        for start in range(0, 90, 40):
            out.append(frames.subset(slice(start, start + 40)))
        out.finish(frames.meta)
    # Blocks of 40 draw other frames than the one piece of 90; the same frames, the same bytes.
    from linescan.data import save_csv

    save_csv(frames, tmp_path / "c.csv", labels_path=tmp_path / "c.labels.csv")
    for name in ("{}.csv", "{}.labels.csv"):
        ours, whole = tmp_path / name.format("b"), tmp_path / name.format("c")
        assert ours.read_bytes() == whole.read_bytes()


# -- Sets larger than a block ----------------------------------------------------------------------


def test_the_block_seeds_are_pinned() -> None:
    assert datasets.BLOCK_FRAMES == 50_000
    assert block_seed(0, 0) == 4868945729436451532
    assert block_seed(0, 1) == 3135136702484309759
    assert block_seed(5, 0) == 4387173066372299583
    with pytest.raises(InputError, match=r"seed must be an integer in 0\.\."):
        block_seed(-1, 0)


def test_a_set_larger_than_a_block_is_drawn_by_blocks(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(datasets, "BLOCK_FRAMES", 40)
    blocks = list(generate_blocks("large-test", 3, n=100))
    assert [len(b) for b in blocks] == [40, 40, 20]
    assert [b.meta["block"] for b in blocks] == [0, 1, 2]
    assert {b.meta["seed"] for b in blocks} == {3} and blocks[0].meta["block_frames"] == 40
    # Block k is the protocol's set of the block's own seed.
    _arrays_equal(blocks[1], large_test(block_seed(3, 1), n=40))
    whole = generate("large-test", 3, n=100)
    assert len(whole) == 100 and "block" not in whole.meta
    assert whole.meta["categories"] == [c for b in blocks for c in b.meta["categories"]]
    assert (
        main(
            ["generate", "large-test", "-n", "100", "--seed", "3", "--out", str(tmp_path / "g.npz")]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert out.startswith(f"wrote {tmp_path / 'g.npz'}: 100 frames of large-test (seed 3,")
    loaded = load_frames(tmp_path / "g.npz")
    _arrays_equal(loaded, whole)
    assert loaded.meta == json.loads(json.dumps(whole.meta))  # tuples read back as lists
    # Opponents in blocks: every block has its share, from its own opponent stream.
    with_them = generate("opponent-test", 3, n=100)
    assert int(np.isfinite(with_them.opponent_pose[:, 0]).sum()) == 50
    # A set of at most a block is the set of the seed itself.
    _arrays_equal(generate("large-test", 3, n=40), large_test(3, n=40))


def test_arguments_are_checked_before_the_first_block(monkeypatch) -> None:
    monkeypatch.setattr(datasets, "BLOCK_FRAMES", 40)
    with pytest.raises(InputError, match="opponents"):
        next(generate_blocks("large-test", 0, n=100, opponents=2.0))
    with pytest.raises(
        InputError,
        match=r"n must be at most 10000000 \(linescan.limits.LIMITS.max_frames\); got 10000001",
    ):
        next(generate_blocks("large-test", 0, n=10_000_001))


# -- Read and scored in blocks: the figures of one piece -------------------------------------------


@pytest.fixture(scope="module")
def labelled(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("large") / "set.npz"
    save_npz(generate("opponent-test", 11, n=150), path)
    return path


def test_iter_frames_gives_the_file_in_blocks(labelled: Path) -> None:
    whole = load_frames(labelled)
    blocks = list(iter_frames(labelled, 7))
    assert [len(b) for b in blocks] == [7] * 21 + [3]
    _arrays_equal(FrameSet.concat(blocks), whole)
    assert [c for b in blocks for c in b.meta["categories"]] == whole.meta["categories"]
    assert blocks[0].meta["seed"] == 11 and blocks[0].camera == whole.camera


@pytest.mark.parametrize("method", ["fuzzy-v2", "threshold", "neural", "pixelnet-motion"])
def test_evaluate_by_blocks_of_7_is_evaluate_in_one_piece(
    method, labelled, tmp_path, capsys
) -> None:
    outputs = []
    for block in ("7", "150"):
        report = tmp_path / f"r{block}.json"
        argv = ["evaluate", str(labelled), "-m", method, "--json", str(report), "--block", block]
        assert main(argv) == 0
        table = capsys.readouterr().out.rsplit("wrote", 1)[0]
        outputs.append((table, report.read_bytes()))
    assert outputs[0] == outputs[1]
    assert "/ 150 │" in outputs[0][0]  # ball presence over the 150 frames


def test_score_totals_of_blocks_are_the_totals_of_the_whole(labelled) -> None:
    recogniser = make_recogniser("fuzzy-v2")
    whole = load_frames(labelled)
    scores = score_set(whole, predict_set(recogniser, whole))
    parts = [
        ScoreTotals.of(score_set(b, predict_set(recogniser, b))) for b in iter_frames(labelled, 7)
    ]
    total = sum(parts[1:], parts[0])
    assert repr(summarise(total)) == repr(summarise(scores))  # NaN figures compare by repr
    assert total.frames == 150 and total.confusion.sum() == 150 * 64
    with pytest.raises(InputError, match="cannot add scores with goal_presence to scores without"):
        total + ScoreTotals(frames=1, ball_presence=1, ball_location=1)


@pytest.mark.parametrize("out", [None, "p.csv", "p.npz"])
def test_predict_by_blocks_of_7_is_predict_in_one_piece(out, labelled, tmp_path, capsys) -> None:
    results = []
    for block in ("7", "150"):
        argv = ["predict", str(labelled), "-m", "fuzzy-v2", "--block", block]
        target = None if out is None else tmp_path / f"{block}-{out}"
        assert main(argv + ([] if target is None else ["--out", str(target)])) == 0
        printed = capsys.readouterr().out
        results.append(printed if target is None else target.read_bytes())
    assert results[0] == results[1]
    if out is None:
        assert results[0].count("\n") == 150 and results[0].splitlines()[149].startswith("  149  ")


def test_predict_npz_holds_the_percept(labelled, tmp_path, capsys) -> None:
    target = tmp_path / "p.npz"
    assert (
        main(["predict", str(labelled), "-m", "fuzzy-v2", "--block", "7", "--out", str(target)])
        == 0
    )
    assert capsys.readouterr().out == f"wrote {target}: 150 frames labelled by fuzzy-v2\n"
    frames = load_frames(labelled)
    percept = make_recogniser("fuzzy-v2").predict(frames.scanlines)
    with np.load(target, allow_pickle=False) as archive:
        assert str(archive["method"]) == "fuzzy-v2"
        assert np.array_equal(archive["labels"], percept.labels)
        assert np.array_equal(archive["ball_centre"], percept.ball_centre, equal_nan=True)


# -- Every error of the block readers and writers --------------------------------------------------


def _raw_npz(path: Path, **arrays: np.ndarray) -> Path:
    np.savez_compressed(path, **arrays)
    return path


def test_a_bad_value_in_a_later_block_names_its_frame_in_the_file(tmp_path) -> None:
    labels = np.zeros((30, 64), dtype=np.int8)
    labels[23, 5] = 9
    path = _raw_npz(tmp_path / "b.npz", scanlines=np.zeros((30, 64), np.uint8), labels=labels)
    blocks = iter_frames(path, 10)
    assert len(next(blocks)) == 10 and len(next(blocks)) == 10
    with pytest.raises(DataFileError, match=r"b.npz, row 23: labels hold unknown label code 9"):
        next(blocks)


def test_a_truncated_member_is_one_error(tmp_path, labelled) -> None:
    data = bytearray(labelled.read_bytes())
    with zipfile.ZipFile(labelled) as archive:
        info = archive.getinfo("scanlines.npy")
    start = info.header_offset + 30 + len(info.filename) + len(info.extra) + 200
    data[start : start + 64] = bytes(64)  # the deflate stream corrupted, its directory intact
    broken = tmp_path / "broken.npz"
    broken.write_bytes(bytes(data))
    with pytest.raises(DataFileError, match=r"broken.npz: is truncated or not an .npz archive"):
        list(iter_frames(broken, 7))


def test_archives_that_cannot_be_read_by_rows_are_read_whole(tmp_path) -> None:
    scanlines = np.asfortranarray(np.arange(20 * 64).reshape(20, 64) % 256).astype(np.uint8)
    column_major = _raw_npz(tmp_path / "f.npz", scanlines=np.asfortranarray(scanlines))
    blocks = list(iter_frames(column_major, 6))
    assert [len(b) for b in blocks] == [6, 6, 6, 2]
    assert np.array_equal(FrameSet.concat(blocks).scanlines, scanlines)
    # The whole reader's errors, word for word.
    objects = _raw_npz(tmp_path / "o.npz", scanlines=np.array([None, 1], dtype=object))
    with pytest.raises(DataFileError, match="holds object arrays"):
        next(iter_frames(objects, 6))
    unknown = _raw_npz(tmp_path / "u.npz", scanlines=scanlines, extra=np.zeros(20))
    with pytest.raises(DataFileError, match=r"holds unknown arrays \['extra'\]"):
        next(iter_frames(unknown, 6))
    ragged = _raw_npz(tmp_path / "r.npz", scanlines=scanlines, labels=np.zeros((19, 64), np.int8))
    with pytest.raises(DataFileError, match="labels has 19 frames but scanlines have 20"):
        next(iter_frames(ragged, 6))


def test_iter_frames_checks_its_block_and_the_camera(labelled) -> None:
    with pytest.raises(InputError, match="the block size must be an integer ≥ 1; got 0"):
        next(iter_frames(labelled, 0))
    with pytest.raises(DataFileError, match=r"holds frames of camera k213 .*, not tsl1401"):
        next(iter_frames(labelled, 7, camera=TSL1401))


def test_the_block_writers_refuse_what_they_cannot_write(tmp_path) -> None:
    target = tmp_path / "w.npz"
    with pytest.raises(InputError, match="needs the writer entered"):
        NpzWriter(target).append({"a": np.zeros(3)})
    with NpzWriter(target) as out:
        out.append({"a": np.zeros(3), "b": np.zeros((3, 2))})
        with pytest.raises(InputError, match="a block holds arrays"):
            out.append({"a": np.zeros(3, np.int8), "b": np.zeros((3, 2))})
        with pytest.raises(InputError, match="must hold one number of rows"):
            out.append({"a": np.zeros(3), "b": np.zeros((2, 2))})
        out.finish({"note": "é"})
    with np.load(target) as archive:
        assert archive["a"].shape == (3,) and str(archive["note"]) == "é"
    with (
        pytest.raises(InputError, match="needs at least one block"),
        NpzWriter(tmp_path / "e.npz") as out,
    ):
        out.finish({})
    frames = paper_test(0, n=3)
    with pytest.raises(DataFileError, match="cannot take frames of camera tsl1401"):
        with FrameSetWriter(tmp_path / "c.npz") as out:
            out.append(frames)
            out.append(FrameSet(np.zeros((2, 128), np.uint8), camera=TSL1401))
    with (
        pytest.raises(DataFileError, match="the frame set holds no frames"),
        FrameSetWriter(tmp_path / "n.npz") as out,
    ):
        out.finish({})
    with pytest.raises(DataFileError, match="carry no episode, time and encoders"):
        with FrameSetWriter(tmp_path / "s.csv", odometry_path=tmp_path / "s.odometry.csv") as out:
            out.append(frames)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.npz"]


# -- serve-serial --truth keeps a bounded match ----------------------------------------------------


@pytest.mark.parametrize(("given", "served"), [([], 3600.0), (["--duration", "5"], 5.0)])
def test_serve_serial_truth_ends_at_the_duration_bound(
    given, served, tmp_path, monkeypatch, capsys
) -> None:
    from linescan.play.virtual_match import VirtualMatch

    asked = []
    monkeypatch.setattr(VirtualMatch, "serve", lambda self, duration=None: asked.append(duration))
    monkeypatch.setattr(VirtualMatch, "save_truth", lambda self, path: None)
    assert main(["serve-serial", "--truth", str(tmp_path / "t.npz"), *given]) == 0
    assert asked == [served]
    first = capsys.readouterr().out.splitlines()[0]
    ending = "(or 3600 s of match time: --truth keeps every step)"
    assert first.endswith(ending) == (not given), first
    json.dumps(asked)  # plain floats


@pytest.mark.parametrize(
    ("given", "served", "ending"),
    [
        ([], 600.0, "(or 600 s of match time: --video keeps every step)"),
        (
            ["--truth", "t.npz"],
            600.0,
            "(or 600 s of match time: --truth and --video keep every step)",
        ),
        (["--duration", "5"], 5.0, "Ctrl-C ends the match"),
    ],
)
def test_serve_serial_video_ends_when_its_pictures_reach_their_bound(
    given, served, ending, tmp_path, monkeypatch, capsys
) -> None:
    from linescan.play.virtual_match import VirtualMatch

    asked = []
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(VirtualMatch, "serve", lambda self, duration=None: asked.append(duration))
    monkeypatch.setattr(VirtualMatch, "save_truth", lambda self, path: None)
    monkeypatch.setattr("linescan.figures.match.write_match_video", lambda *a, **k: 0)
    assert main(["serve-serial", "--video", "v.gif", *given]) == 0
    assert asked == [served]
    assert capsys.readouterr().out.splitlines()[0].endswith(ending)


def test_a_member_corrupt_past_its_header_is_one_error_when_loaded_whole(tmp_path) -> None:
    # Random levels compress little: the damage lies well past the first read of the member.
    rng = np.random.default_rng(0)
    path = tmp_path / "n.npz"
    save_npz(FrameSet(rng.integers(0, 256, (2000, 64), dtype=np.uint8)), path)
    data = bytearray(path.read_bytes())
    data[60_000:60_064] = bytes(64)
    path.write_bytes(bytes(data))
    with pytest.raises(DataFileError, match=r"n.npz: is truncated or not an .npz archive"):
        load_frames(path)
    with pytest.raises(DataFileError, match=r"n.npz: is truncated or not an .npz archive"):
        list(iter_frames(path, 500))


# -- A long categories list is stored as codes -----------------------------------------------------


def _stored_meta(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as archive:
        return json.loads(str(archive["meta"]))


def test_a_long_categories_list_is_stored_as_codes(tmp_path, monkeypatch) -> None:
    from linescan.data import categories

    assert categories.COMPACT_CATEGORIES == 50_000
    monkeypatch.setattr(categories, "COMPACT_CATEGORIES", 10)
    frames = paper_test(2, n=30)
    save_npz(frames, tmp_path / "c.npz")
    stored = _stored_meta(tmp_path / "c.npz")["categories"]
    assert stored["kinds"] == list(dict.fromkeys(frames.meta["categories"]))
    assert len(stored["codes"]) == 40  # 30 bytes in base64
    assert load_frames(tmp_path / "c.npz").meta["categories"] == frames.meta["categories"]
    blocks = list(iter_frames(tmp_path / "c.npz", 7))
    assert [b.meta["categories"] for b in blocks[:2]] == [
        frames.meta["categories"][:7],
        frames.meta["categories"][7:14],
    ]
    # Ten or fewer are stored as they are.
    save_npz(paper_test(2, n=10), tmp_path / "l.npz")
    assert isinstance(_stored_meta(tmp_path / "l.npz")["categories"], list)


@pytest.mark.parametrize(
    ("stored", "words"),
    [
        ({"kinds": ["a"]}, "meta categories must be a list of names, or {'kinds': [names],"),
        ({"kinds": [1], "codes": "AA=="}, "meta categories must be a list of names"),
        ({"kinds": ["a"], "codes": "A?=="}, "meta categories codes are not base64"),
        ({"kinds": ["a"], "codes": "AAE="}, "meta categories codes name kind 1 of 1 kinds"),
    ],
)
def test_coded_categories_are_checked(stored, words, tmp_path) -> None:
    meta = json.dumps({"categories": stored})
    path = _raw_npz(
        tmp_path / "k.npz", scanlines=np.zeros((2, 64), np.uint8), meta=np.asarray(meta)
    )
    with pytest.raises(DataFileError, match=re.escape(f"k.npz: {words}")):
        load_frames(path)
    with pytest.raises(DataFileError, match=re.escape(f"k.npz: {words}")):
        next(iter_frames(path, 1))


def test_coded_categories_of_another_length_are_kept_whole(tmp_path) -> None:
    meta = json.dumps({"categories": {"kinds": ["a", "b"], "codes": "AAEA"}})  # codes 0 1 0
    path = _raw_npz(
        tmp_path / "k.npz", scanlines=np.zeros((2, 64), np.uint8), meta=np.asarray(meta)
    )
    assert load_frames(path).meta["categories"] == ["a", "b", "a"]
    assert [b.meta["categories"] for b in iter_frames(path, 1)] == [["a", "b", "a"]] * 2
