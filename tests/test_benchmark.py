"""The benchmark command, its JSON and PNG, and ``linescan evaluate`` on generated files."""

from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.cli.benchmark import parse_methods, parse_seeds
from linescan.data import save_csv
from linescan.data.protocols import paper_test
from linescan.errors import InputError
from linescan.evaluation.benchmark import (
    PAPER_TABLE2,
    BenchmarkConfig,
    breakdown,
    run_benchmark,
    sees_cut_corner,
)
from linescan.evaluation.report import print_benchmark

METHODS = ("threshold", "threshold-std", "fuzzy-v2", "fuzzy-v3-argmax")


@pytest.fixture(scope="module")
def result():
    return run_benchmark(BenchmarkConfig(seeds=(0, 1), large_n=400, methods=METHODS), quiet=True)


def test_records_cover_every_seed_method_and_set(result) -> None:
    for method in METHODS:
        for seed in (0, 1):
            rec = result.find(method, "ball_location", "paper-test", seed)
            assert rec is not None and rec.n == 100 and rec.low <= rec.value <= rec.high
        mean = result.find(method, "ball_location", "paper-test")
        per_seed = [result.find(method, "ball_location", "paper-test", s).value for s in (0, 1)]
        assert mean.value == pytest.approx(np.mean(per_seed))
        assert mean.sd == pytest.approx(np.std(per_seed, ddof=1))
        assert mean.n == 2
        large = result.find(method, "rate", "large-test", 1000)
        presence = result.find(method, "ball_presence", "large-test", 1000)
        location = result.find(method, "ball_location", "large-test", 1000)
        assert large.value == pytest.approx(100 * location.value / presence.value)
        assert result.find(method, "ball_location", "large-test:far", 1000) is not None
        false = result.find(method, "ball_false", "large-test:no-ball", 1000)
        absent = result.find(method, "ball_presence", "large-test:no-ball", 1000)
        assert false.value == pytest.approx(100 - absent.value)
    assert result.find("fuzzy-v2", "rate", "paper").value == PAPER_TABLE2["rate"]["fuzzy-v2"]


def test_breakdown_groups_partition_the_frames() -> None:
    frames = paper_test(2)
    groups = breakdown(frames)
    assert (groups["turning"] ^ groups["stationary"]).all()
    ball = (frames.labels == 1).any(axis=1)
    near_mid_far = groups["near"] | groups["middle"] | groups["far"]
    assert np.array_equal(near_mid_far, ball)
    assert groups["no-ball"].sum() == 25
    wall_only = ~((frames.labels == 1) | (frames.labels == 2)).any(axis=1)
    assert np.array_equal(groups["wall-only"], wall_only)
    assert not (groups["corner"] & ~wall_only).any()


def test_cut_corner_is_seen_from_a_corner_facing_it() -> None:
    from linescan.data import FrameSet

    # A robot near the (+x, +y) corner looking at it; one at the centre facing a side wall.
    pose = np.array([[0.40, 0.22, np.pi / 4], [0.0, 0.0, np.pi / 2]])
    frames = FrameSet(np.zeros((2, 64), np.uint8), robot_pose=pose, ball_xy=np.full((2, 2), np.nan))
    assert sees_cut_corner(frames).tolist() == [True, False]


def test_printed_table_sits_beside_the_paper(result) -> None:
    out = io.StringIO()
    print_benchmark(result, out)
    text = out.getvalue()
    assert "Table 2" in text and "paper 85" in text and "paper 95" in text
    for method in METHODS[:3]:  # the paper's columns among ours
        for metric in ("ball_presence", "ball_location", "rate"):
            mean = result.find(method, metric, "paper-test")
            large = result.find(method, metric, "large-test", 1000)
            assert f"{mean.value:.1f} ± {mean.sd:.1f}" in text
            assert f"{large.value:.1f} [{large.low:.1f}–{large.high:.1f}]" in text
    assert "Rate of successful classifications" in text
    assert "Where the methods fail" in text and "fuzzy-v3-argmax" in text


def test_cli_writes_json_and_png(tmp_path: Path, capsys) -> None:
    args = ["benchmark", "--seeds", "0", "--large", "200", "--methods", "threshold,neural", "-q"]
    assert main([*args, "--json", str(tmp_path / "r.json"), "--png", str(tmp_path / "r.png")]) == 0
    assert "Table 2" in capsys.readouterr().out
    records = json.loads((tmp_path / "r.json").read_text())
    keys = {"method", "metric", "dataset", "seed", "value", "low", "high"}
    assert all(keys <= set(r) for r in records)
    assert {r["dataset"] for r in records} >= {"paper-test", "large-test", "paper"}
    assert {r["method"] for r in records} >= {"threshold", "neural"}
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_user_errors_exit_2(tmp_path: Path, capsys) -> None:
    assert main(["benchmark", "--methods", "magic"]) == 2
    assert "unknown method" in capsys.readouterr().err
    assert main(["benchmark", "--seeds", "a-b"]) == 2
    assert main(["benchmark", "--json", str(tmp_path / "no" / "r.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_fits_in_worker_processes_give_the_same_records() -> None:
    # The learning methods are fitted in two processes or in this one: every fit is seeded.
    config = dict(seeds=(0, 1), large_n=0, methods=("neural", "neuro-fuzzy", "fuzzy-v2"))
    apart = run_benchmark(BenchmarkConfig(**config, workers=2), quiet=True).records
    alone = run_benchmark(BenchmarkConfig(**config, workers=1), quiet=True).records
    # Records are compared as their JSON, where NaN equals NaN.
    assert json.dumps([asdict(r) for r in apart]) == json.dumps([asdict(r) for r in alone])
    assert len([r for r in apart if r.method == "neuro-fuzzy" and r.dataset == "paper-test"]) > 0
    with pytest.raises(InputError, match="workers"):
        BenchmarkConfig(workers=0)


def test_parse_seeds_and_methods() -> None:
    assert parse_seeds("0-3,7") == (0, 1, 2, 3, 7)
    assert parse_methods("paper")[0] == "threshold"
    with pytest.raises(InputError):
        parse_seeds("")
    with pytest.raises(InputError):
        BenchmarkConfig(seeds=())


def test_evaluate_npz_and_csv(tmp_path: Path, capsys) -> None:
    frames = paper_test(7, n=40)
    assert (
        main(
            [
                "generate",
                "paper-test",
                "--seed",
                "7",
                "-n",
                "40",
                "--out",
                str(tmp_path / "t.npz"),
                "-q",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "evaluate",
                str(tmp_path / "t.npz"),
                "-m",
                "threshold",
                "--json",
                str(tmp_path / "e.json"),
            ]
        )
        == 0
    )
    records = json.loads((tmp_path / "e.json").read_text())
    location = next(r for r in records if r["metric"] == "ball_location")
    assert (
        location["dataset"] == "t.npz"
        and location["seed"] == 7
        and location["method"] == "threshold"
    )
    save_csv(frames, tmp_path / "s.csv", tmp_path / "l.csv")
    capsys.readouterr()
    assert (
        main(
            [
                "evaluate",
                str(tmp_path / "s.csv"),
                "--labels",
                str(tmp_path / "l.csv"),
                "-m",
                "threshold",
            ]
        )
        == 0
    )
    assert "ball_location" in capsys.readouterr().out
    assert main(["evaluate", str(tmp_path / "s.csv"), "-m", "threshold"]) == 2
    assert "no labels" in capsys.readouterr().err


def test_evaluate_with_train_and_model(tmp_path: Path, capsys) -> None:
    main(["generate", "paper-train", "--seed", "1", "--out", str(tmp_path / "tr.npz"), "-q"])
    main(
        [
            "generate",
            "paper-test",
            "--seed",
            "1",
            "-n",
            "30",
            "--out",
            str(tmp_path / "te.npz"),
            "-q",
        ]
    )
    assert (
        main(
            [
                "evaluate",
                str(tmp_path / "te.npz"),
                "-m",
                "fuzzy-v1",
                "--train",
                str(tmp_path / "tr.npz"),
            ]
        )
        == 0
    )
    (tmp_path / "bad.json").write_text("{not json")
    assert main(["evaluate", str(tmp_path / "te.npz"), "--model", str(tmp_path / "bad.json")]) == 2
    assert "is not JSON" in capsys.readouterr().err
