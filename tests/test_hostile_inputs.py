"""Hostile inputs, one row per class: a clear linescan error, nothing lost, nothing left behind.

The CLI table runs each row through ``linescan.cli.main`` and checks exit status 2, one line on
stderr naming the problem, no traceback, every input file byte for byte as it was and no
temporary file left. The API table checks that the library raises the linescan error type with
the same words.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from linescan.cameras import K213, TSL1401, LineCameraSpec, camera_by_name
from linescan.cli import main
from linescan.data import FrameSet, load_frames, save_csv, save_npz
from linescan.data.io import load_odometry_csv
from linescan.data.protocols import paper_test
from linescan.env.config import EnvSpec
from linescan.env.kheperasot import KheperaSotEnv
from linescan.env.vector import KheperaSotVectorEnv
from linescan.errors import DataFileError, InputError, LinescanError
from linescan.evaluation.benchmark import BenchmarkConfig
from linescan.figures.match import check_video_path
from linescan.files import Terminated, atomic_write, read_json
from linescan.limits import LIMITS
from linescan.modeling.tracking import TrackingConfig
from linescan.perception import load_recogniser, make_recogniser
from linescan.perception.edges import find_regions
from linescan.play.match import MatchConfig
from linescan.validation import as_duration, as_labels, as_scanlines
from linescan.world import CameraSpec, render, world_with_camera
from recogniser_scenes import BALL_BEFORE_WALL, GOAL_BETWEEN_WALLS

FRAMES = np.stack([BALL_BEFORE_WALL[0], GOAL_BETWEEN_WALLS[0]])
LABELS = np.stack([BALL_BEFORE_WALL[1], GOAL_BETWEEN_WALLS[1]])


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    """A small labelled set as .npz and as CSV pair, and a saved model, in ``tmp_path``."""
    frames = FrameSet(FRAMES, labels=LABELS)
    paths = {
        "npz": tmp_path / "data.npz",
        "csv": tmp_path / "data.csv",
        "labels": tmp_path / "data.labels.csv",
        "model": tmp_path / "model.json",
    }
    save_npz(frames, paths["npz"])
    save_csv(frames, paths["csv"], labels_path=paths["labels"])
    make_recogniser("threshold").fit(FRAMES).save(paths["model"])
    return paths


def _model_text(edit: Callable[[dict], None]) -> str:
    data = make_recogniser("threshold").to_dict()
    edit(data)
    return json.dumps(data)


def _neural_text(edit: Callable[[dict], None]) -> str:
    data = make_recogniser("neural", n_epochs=2).fit(FRAMES, LABELS).to_dict()
    edit(data)
    return json.dumps(data)


def _huge_npz(path: Path) -> None:
    """A few hundred bytes whose scanlines header claims 10**12 frames."""
    header = {"descr": "|u1", "fortran_order": False, "shape": (10**12, 64)}
    with zipfile.ZipFile(path, "w") as archive, archive.open("scanlines.npy", "w") as member:
        np.lib.format.write_array_header_1_0(member, header)


def _deep_json(depth: int) -> str:
    return "[" * depth + "]" * depth


CSV_ROW = ",".join(["100"] * 64)


def _camera_csv(**numbers: object) -> str:
    """A CSV of one 64-level row whose camera line says ``numbers`` (over the K213's)."""
    camera = {**K213.to_dict(), **numbers}
    return f"# linescan camera: {json.dumps(camera)}\n{CSV_ROW}\n"


def _tsl1401_npz(path: Path) -> None:
    """Frames of the K213's 64 pixels whose archive says they are of the 128-pixel TSL1401."""
    save_npz(FrameSet(FRAMES), path)
    with np.load(path) as archive:
        arrays = dict(archive)
    arrays["camera"] = np.asarray(json.dumps(TSL1401.to_dict()))
    np.savez(path, **arrays)


def _tsl1401_csv(path: Path) -> None:
    """Two frames of the 128-pixel TSL1401, as a CSV recording its camera."""
    save_csv(FrameSet(np.repeat(FRAMES, 2, axis=1), camera=TSL1401), path)


def _pixelnet_text(edit: Callable[[dict], None]) -> str:
    tiny = {"n_epochs": 1, "channels": 4, "dilations": (1, 2), "copies": 1}
    data = make_recogniser("pixelnet", **tiny).fit(FRAMES, LABELS).to_dict()
    edit(data)
    return json.dumps(data)


def _fuzzy_text(edit: Callable[[dict], None]) -> str:
    data = make_recogniser("fuzzy-v2").to_dict()
    edit(data)
    return json.dumps(data)


def _oversized_model(path: Path) -> None:
    """A model file one byte over the bound: JSON whitespace around a threshold model."""
    text = _model_text(lambda d: None)
    path.write_text(" " * (LIMITS.max_model_bytes + 1 - len(text)) + text)


#: An odometry CSV of two frames (beside the fixture's two-frame CSV), the second line ``row``.
def _odometry(row: str) -> str:
    return f"0,0.0,1,2\n{row}\n"


#: name -> (files to write: name -> text, or a callable writing the path; argv template with
#: {name} for a path in tmp_path; words stderr must hold; whether stdout must stay empty).
CLI_ROWS: dict[str, tuple[dict, list[str], str]] = {
    "predict --out is the data": ({}, ["predict", "{npz}", "--out", "{npz}"], "inputs"),
    "predict --out is the --labels": (
        {},
        ["predict", "{csv}", "--labels", "{labels}", "--out", "{labels}"],
        "inputs",
    ),
    "predict --out is the --train": (
        {},
        ["predict", "{csv}", "--train", "{npz}", "--out", "{npz}"],
        "inputs",
    ),
    "predict --out links to the data": (
        {"link.npz": "->npz"},
        ["predict", "{npz}", "--out", "{link.npz}"],
        "inputs",
    ),
    "evaluate --json is the --model": (
        {},
        ["evaluate", "{npz}", "--model", "{model}", "--json", "{model}"],
        "inputs",
    ),
    "evaluate --json of a wrong extension": (
        {},
        ["evaluate", "{npz}", "--json", "{out.txt}"],
        "--json must end in .json",
    ),
    "predict --out of a wrong extension": (
        {},
        ["predict", "{npz}", "--out", "{out.json}"],
        "--out must end in .csv or .npz",
    ),
    "benchmark --png of a wrong extension": (
        {},
        ["benchmark", "--seeds", "0", "--png", "{out.jpg}"],
        "--png must end in .png",
    ),
    "generate --out is a directory": (
        {"folder.npz/": None},
        ["generate", "paper-test", "--out", "{folder.npz}"],
        "is a directory",
    ),
    "generate --out in a missing folder": (
        {},
        ["generate", "paper-test", "--out", "{missing/x.npz}"],
        "does not exist",
    ),
    "render --png in a missing folder": (
        {},
        ["render", "--png", "{missing/x.png}"],
        "does not exist",
    ),
    "generate --frames beyond the limit": (
        {},
        ["generate", "paper-test", "--frames", str(10**12), "--out", "{x.npz}"],
        "at most",
    ),
    "generate --seed beyond the limit": (
        {},
        ["generate", "paper-test", "--seed", str(2**70), "--out", "{x.npz}"],
        "seed must be an integer in 0..",
    ),
    "benchmark --seeds of a huge range": (
        {},
        ["benchmark", "--seeds", "0-99999999999"],
        "at most 1000",
    ),
    "benchmark --seeds with a thousand digits": (
        {},
        ["benchmark", "--seeds", "1" * 1000],
        "--seeds takes",
    ),
    "benchmark --large beyond the limit": (
        {},
        ["benchmark", "--seeds", "0", "--large", str(10**9)],
        "--large must be at most",
    ),
    "an .npz claiming 10**12 frames": (
        {"huge.npz": _huge_npz},
        ["predict", "{huge.npz}"],
        "claims 1000000000000 frames",
    ),
    "a CSV integer of 5000 digits": (
        {"long.csv": ",".join(["1" * 5000] + ["100"] * 63) + "\n"},
        ["predict", "{long.csv}"],
        "value of 5000 digits",
    ),
    "a CSV mixing separators": (
        {"mixed.csv": CSV_ROW.replace(",", ";", 3) + "\n"},
        ["predict", "{mixed.csv}"],
        "mixes ',' and ';'",
    ),
    "a ragged CSV": (
        {"ragged.csv": ",".join(["100"] * 63) + "\n"},
        ["predict", "{ragged.csv}"],
        "has 63 values",
    ),
    "a binary file as CSV": (
        {"binary.csv": "\udcff"},
        ["predict", "{binary.csv}"],
        "not a text file",
    ),
    "a directory as data": ({"dir.csv/": None}, ["predict", "{dir.csv}"], "is a directory"),
    "a model threshold far out of range": (
        {"m.json": _model_text(lambda d: d["params"].update(threshold1=10**10))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "must be",
    ),
    "a model JSON integer too long to parse": (
        {"m.json": '{"format": "linescan-recogniser/2", "x": ' + "9" * 5000 + "}"},
        ["predict", "{npz}", "--model", "{m.json}"],
        "5000 digits",
    ),
    "a model nested 100000 deep": (
        {"m.json": _deep_json(100_000)},
        ["predict", "{npz}", "--model", "{m.json}"],
        "nests deeper",
    ),
    "a model nested 40 deep": (
        {"m.json": _deep_json(40)},
        ["predict", "{npz}", "--model", "{m.json}"],
        "nests deeper than 32",
    ),
    "a model with a Python attribute as state": (
        {"m.json": _model_text(lambda d: d["state"].update(__class__="NeuralRecogniser"))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "are not threshold's",
    ),
    "a model with an unknown top-level key": (
        {"m.json": _model_text(lambda d: d.update(code="print(1)"))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "unknown keys ['code']",
    ),
    "a model with thresholds out of order": (
        {"m.json": _model_text(lambda d: d["params"].update(threshold1=0.8))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "threshold2 must be >= 0.8",
    ),
    "a model with a nested parameter": (
        {"m.json": _model_text(lambda d: d["params"].update(threshold1={"a": [1]}))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "must be a number, string, boolean or null",
    ),
    "a model with huge weights": (
        {
            "m.json": _neural_text(
                lambda d: d["state"]["output_weights_"].update(ndarray=[[1e300] * 2] * 5)
            )
        },
        ["predict", "{npz}", "--model", "{m.json}"],
        "must lie in",
    ),
    "a model with an object dtype": (
        {"m.json": _neural_text(lambda d: d["state"]["output_weights_"].update(dtype="object"))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "malformed dtype",
    ),
    "render --camera of an unknown name": (
        {},
        ["render", "--camera", "tsl9999"],
        "unknown camera 'tsl9999'; known cameras: k213, tsl1401, tsl3301",
    ),
    "generate --camera of an unknown name": (
        {},
        ["generate", "paper-test", "--camera", "e-puck", "--out", "{x.npz}"],
        "unknown camera 'e-puck'",
    ),
    "predict --camera of an unknown name": (
        {},
        ["predict", "{npz}", "--camera", "K-213"],
        "unknown camera 'K-213'",
    ),
    "predict --camera other than the file's": (
        {},
        ["predict", "{npz}", "--camera", "tsl1401"],
        "holds frames of camera k213 (64 px, 36.0°, 256 grey levels), not tsl1401",
    ),
    "a CSV camera of 0 pixels": (
        {"c.csv": _camera_csv(n_pixels=0)},
        ["predict", "{c.csv}"],
        "camera n_pixels must be an integer in 3..4096; got 0",
    ),
    "a CSV camera of NaN fov": (
        {"c.csv": _camera_csv(fov=math.nan)},
        ["predict", "{c.csv}"],
        "camera fov must lie in (0, π) radians; got nan",
    ),
    "a CSV camera of 1 grey level": (
        {"c.csv": _camera_csv(grey_levels=1)},
        ["predict", "{c.csv}"],
        "camera grey_levels must be an integer in 2..256; got 1",
    ),
    "a CSV camera of an unknown key": (
        {"c.csv": _camera_csv(lens="8mm")},
        ["predict", "{c.csv}"],
        "camera must be an object of ['name', 'n_pixels', 'fov', 'grey_levels']",
    ),
    "an .npz whose camera disagrees with its scanlines": (
        {"c.npz": _tsl1401_npz},
        ["predict", "{c.npz}"],
        "scanlines must have shape (N, 128) for camera tsl1401",
    ),
    "a model of another camera's pixel count": (
        {"m.json": _neural_text(lambda d: d.update(camera=TSL1401.to_dict()))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "hidden_weights_ must have shape (129, 4); got (65, 4)",
    ),
    "a K213 network asked to read a TSL1401": (
        {"m.json": _neural_text(lambda d: None), "t.csv": _tsl1401_csv},
        ["predict", "{t.csv}", "--model", "{m.json}"],
        "neural was fitted on camera k213 (64 px, 36.0°, 256 grey levels) and cannot read"
        " tsl1401 (128 px, 53.9°, 256 grey levels): the paper's 65-4-2 network has one input per"
        " pixel",
    ),
    # -- Every size that decides memory or time bounded (linescan.limits.LIMITS) -----------------
    "a pixelnet model of a 1999999 dilation": (
        {"m.json": _pixelnet_text(lambda d: d["params"].update(dilations=[1, 1999999]))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "pixelnet: dilation must be at most 256 (linescan.limits.LIMITS); got 1999999",
    ),
    "a pixelnet model of 100000 channels": (
        {"m.json": _pixelnet_text(lambda d: d["params"].update(channels=100000))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "pixelnet: channels must be at most 128",
    ),
    "a model file larger than its bound": (
        {"big.json": _oversized_model},
        ["predict", "{npz}", "--model", "{big.json}"],
        "is larger than 16777216 bytes (linescan.limits.LIMITS.max_model_bytes)",
    ),
    "a fuzzy-v2 model of edge_threshold 1e300": (
        {"m.json": _fuzzy_text(lambda d: d["params"].update(edge_threshold=1e300))},
        ["predict", "{npz}", "--model", "{m.json}"],
        "fuzzy-v2: edge_threshold must be <= 1.0",
    ),
    "play --duration 1e300": (
        {},
        ["play", "-m", "truth", "--duration", "1e300"],
        "--duration must be at most 3600 seconds (linescan.limits.LIMITS)",
    ),
    "play --out of more pictures than the bound": (
        {},
        ["play", "-m", "truth", "--duration", "900", "--out", "{p.gif}"],
        "--out would hold 4500 pictures; at most 3000 are drawn",
    ),
    "match --duration 1e300": (
        {},
        ["match", "--duration", "1e300"],
        "--duration must be at most 3600 seconds",
    ),
    "match --episodes beyond the limit": (
        {},
        ["match", "--episodes", "10000000"],
        "--episodes must be at most 10000",
    ),
    "drive --duration 1e300": (
        {},
        ["drive", "--port", "{no-port}", "--duration", "1e300"],
        "--duration must be at most 3600 seconds",
    ),
    "drive --steps beyond the limit": (
        {},
        ["drive", "--port", "{no-port}", "--steps", "100000000"],
        "--steps must be at most 72000",
    ),
    "record --duration 1e300": (
        {},
        ["record", "--port", "{no-port}", "--out", "{r.csv}", "--duration", "1e300"],
        "--duration must be at most 3600 seconds",
    ),
    "serve-serial --duration 1e300": (
        {},
        ["serve-serial", "--duration", "1e300"],
        "--duration must be at most 3600 seconds",
    ),
    "benchmark --search beyond the limit": (
        {},
        ["benchmark", "--episodes", "--search", "100000000"],
        "--search must be at most 10000",
    ),
    "train --channels 100000": (
        {},
        ["train", "--out", "{t.json}", "--channels", "100000", "--frames", "100", "--epochs", "1"],
        "--channels must be at most 128",
    ),
    "train --epochs beyond the limit": (
        {},
        ["train", "--out", "{t.json}", "--epochs", "10000000"],
        "--epochs must be at most 1000000",
    ),
    "train --frames beyond the limit": (
        {},
        ["train", "--out", "{t.json}", "--frames", str(10**12)],
        "--frames must be at most 2000000",
    ),
    "an odometry encoder beyond int64": (
        {"odo.csv": _odometry("0,0.05,9999999999999999999,2")},
        ["predict", "{csv}", "--odometry", "{odo.csv}"],
        "odo.csv, line 2: encoder_left 9999999999999999999 is outside a 64-bit integer",
    ),
    "an odometry counter of 5000 digits": (
        {"odo.csv": _odometry("0,0.05,1," + "7" * 5000)},
        ["predict", "{csv}", "--odometry", "{odo.csv}"],
        "odo.csv, line 2: encoder_right of 5000 digits is outside a 64-bit integer",
    ),
    "an odometry time of infinity": (
        {"odo.csv": _odometry("0,1e999,1,2")},
        ["predict", "{csv}", "--odometry", "{odo.csv}"],
        "odo.csv, line 2: time '1e999' is not finite",
    ),
    # -- No option silently ignored -------------------------------------------------------------
    "benchmark --search without --episodes": (
        {},
        ["benchmark", "--search", "2"],
        "--search applies only with --episodes",
    ),
    "benchmark --seeds with --robustness": (
        {},
        ["benchmark", "--robustness", "--seeds", "0"],
        "--seeds does not apply to --robustness",
    ),
    "benchmark --cameras with --episodes": (
        {},
        ["benchmark", "--episodes", "--cameras", "tsl1401"],
        "--cameras does not apply to --episodes",
    ),
    "evaluate --episode without --png": (
        {},
        ["evaluate", "{npz}", "--episode", "3"],
        "--episode picks the episode --png draws: it needs --png",
    ),
    "render --seed with --noiseless": (
        {},
        ["render", "--noiseless", "--seed", "3"],
        "--seed seeds noise: it does not apply with --noiseless",
    ),
    # -- One convention for outputs: a missing folder is refused; extensions checked ------------
    "play --out in a missing folder": (
        {},
        ["play", "-m", "truth", "--duration", "1", "--out", "{missing/p.gif}"],
        "folder",
    ),
    "match --json of a wrong extension": (
        {},
        ["match", "--json", "{m.txt}"],
        "--json must end in .json",
    ),
    "match --json in a missing folder": (
        {},
        ["match", "--json", "{missing/m.json}"],
        "does not exist",
    ),
    "record --out in a missing folder": (
        {},
        ["record", "--port", "{no-port}", "--out", "{missing/r.csv}"],
        "does not exist",
    ),
    "serve-serial --truth in a missing folder": (
        {},
        ["serve-serial", "--truth", "{missing/t.npz}"],
        "does not exist",
    ),
    "serve-serial --video of a wrong extension": (
        {},
        ["serve-serial", "--video", "{v.png}"],
        "--video must end in .gif or .mp4",
    ),
    "drive --video of a wrong extension": (
        {},
        ["drive", "--port", "{no-port}", "--video", "{v.png}"],
        "--video must end in .gif or .mp4",
    ),
    "drive --log in a missing folder": (
        {},
        ["drive", "--port", "{no-port}", "--log", "{missing/run.npz}"],
        "does not exist",
    ),
    # -- Options that would be ignored, and the bounds of data sets larger than memory ----------
    "serve-serial --method without --opponent": (
        {},
        ["serve-serial", "--method", "threshold"],
        "linescan serve-serial: error: --method is the opponent's recogniser: it needs"
        " --opponent\n",
    ),
    "record --method under --quiet": (
        {},
        ["record", "--port", "{no-port}", "--out", "{r.csv}", "--method", "threshold", "-q"],
        "linescan record: error: --method labels the live view, which --quiet turns off: give"
        " one or the other\n",
    ),
    "record --model under --quiet": (
        {},
        ["record", "--port", "{no-port}", "--out", "{r.csv}", "--model", "{m.json}", "-q"],
        "--model labels the live view, which --quiet turns off",
    ),
    "drive --start-pose with --virtual": (
        {},
        ["drive", "--port", "{no-port}", "--virtual", "--start-pose", "0,0,0"],
        "linescan drive: error: --start-pose places a real robot; with --virtual serve-serial"
        " places it at each kick-off: give one or the other\n",
    ),
    "generate -n beyond the frame cap": (
        {},
        ["generate", "large-test", "-n", "20000000", "--out", "{g.npz}"],
        "linescan generate: error: -n (--frames) must be at most 10000000"
        " (linescan.limits.LIMITS.max_frames); got 20000000\n",
    ),
    "generate episodes beyond one piece": (
        {},
        ["generate", "episodes", "-n", "3000000", "--out", "{g.npz}"],
        "-n (--frames) must be at most 2000000 (linescan.limits.LIMITS.max_batch_frames);"
        " got 3000000\n",
    ),
    "evaluate --block 0": (
        {},
        ["evaluate", "{npz}", "--block", "0"],
        "linescan evaluate: error: --block must be an integer ≥ 1; got 0\n",
    ),
    "predict --block beyond one batch": (
        {},
        ["predict", "{npz}", "--block", "2000001"],
        "--block must be at most 2000000 (linescan.limits.LIMITS.max_batch_frames); got 2000001",
    ),
    "evaluate --track by --block": (
        {},
        ["evaluate", "{npz}", "--track", "--block", "7"],
        "--track follows whole sequences: it reads the file whole, not by --block",
    ),
}


def _materialise(text: str, tmp: Path, files: dict[str, Path]) -> str:
    """``{npz}`` -> the fixture's file; ``{other/name}`` -> that name in ``tmp``."""

    def path_of(match: re.Match) -> str:
        name = match.group(1)
        return str(files[name]) if name in files else str(tmp / name)

    return re.sub(r"\{([^}]+)\}", path_of, text)


def _write(name: str, content: object, tmp: Path, files: dict[str, Path]) -> None:
    path = tmp / name.rstrip("/")
    if name.endswith("/"):
        path.mkdir()
    elif content == "->npz":
        path.symlink_to(files["npz"])
    elif callable(content):
        content(path)
    elif "\udcff" in str(content):
        path.write_bytes(b"\xff\xfe\x00\x01" * 40)
    else:
        path.write_text(str(content))


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


@pytest.mark.parametrize("row", sorted(CLI_ROWS))
def test_cli_row_is_one_line_and_loses_nothing(
    row: str, tmp_path: Path, files: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    extra, argv, words = CLI_ROWS[row]
    for name, content in extra.items():
        _write(name, content, tmp_path, files)
    before = _snapshot(tmp_path)
    status = main([_materialise(a, tmp_path, files) for a in argv])
    out, err = capsys.readouterr()
    assert status == 2, (row, out, err)
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert words in err, err
    assert out == "", out  # refused before any work was printed
    assert _snapshot(tmp_path) == before  # inputs unchanged, nothing new, no temporary file


#: name -> (a call, the error type, words of its message).
API_ROWS: dict[str, tuple[Callable[[], object], type[LinescanError], str]] = {
    "ragged scanlines": (lambda: as_scanlines([[1] * 64, [1] * 63]), InputError, "rectangular"),
    "ragged labels": (lambda: as_labels([[0] * 64, [0]]), InputError, "rectangular"),
    "ragged frame set": (
        lambda: FrameSet([[1] * 64, [2] * 3]),
        InputError,
        "scanlines is not a rectangular array",
    ),
    "nested text as scanlines": (lambda: as_scanlines([["a"] * 64]), InputError, "dtype"),
    "too many frames to generate": (lambda: paper_test(n=10**12), InputError, "at most"),
    "too many seeds to benchmark": (
        lambda: BenchmarkConfig(seeds=tuple(range(LIMITS.max_seeds + 1))),
        InputError,
        "number of seeds must be at most",
    ),
    "a seed beyond int64": (lambda: render(np.zeros(3), rng=2**64), InputError, "rng"),
    "a camera of 0 pixels": (lambda: LineCameraSpec(0, 0.6), InputError, "n_pixels"),
    "a camera of NaN fov": (lambda: LineCameraSpec(64, math.nan), InputError, "fov must lie"),
    "a camera of a straight angle": (lambda: LineCameraSpec(64, math.pi), InputError, "fov"),
    "a camera of 1 grey level": (lambda: LineCameraSpec(64, 0.6, 1), InputError, "grey_levels"),
    "a camera of 10-bit grey levels": (
        lambda: LineCameraSpec(64, 0.6, 1024),
        InputError,
        "grey_levels must be an integer in 2..256",
    ),
    "a camera of a float pixel count": (lambda: LineCameraSpec(64.0, 0.6), InputError, "n_pixels"),
    "an unknown camera name": (lambda: camera_by_name("tsl1402"), InputError, "unknown camera"),
    "a world of an unknown camera": (
        lambda: world_with_camera("tsl1402"),
        InputError,
        "unknown camera",
    ),
    "a world camera of 0 pixels": (
        lambda: CameraSpec(line=LineCameraSpec(0, 0.6)),
        InputError,
        "n_pixels",
    ),
    "a world camera of an unknown name": (
        lambda: CameraSpec(line="tsl1402"),
        InputError,
        "unknown camera 'tsl1402'",
    ),
    "K213 scanlines said to be a TSL1401's": (
        lambda: as_scanlines(FRAMES, camera=TSL1401),
        InputError,
        "must have shape \\(128,\\) or \\(N, 128\\) for camera tsl1401",
    ),
    "grey levels above a 6-bit camera's": (
        lambda: as_scanlines(FRAMES, camera=LineCameraSpec(64, 0.6, 64)),
        InputError,
        "as integers must lie in 0..63",
    ),
    "frame sets of two cameras joined": (
        lambda: FrameSet.concat(
            [FrameSet(FRAMES), FrameSet(np.repeat(FRAMES, 2, axis=1), camera=TSL1401)]
        ),
        InputError,
        "one camera",
    ),
    "unknown state key via from_dict": (
        lambda: type(make_recogniser("neural")).from_dict(
            {**make_recogniser("neural").to_dict(), "state": {"__dict__": {}}}
        ),
        DataFileError,
        "are not neural's",
    ),
    # -- Sizes of a learned model, checked at construction (the same check as at load) -----------
    "a pixelnet of a 1999999 dilation": (
        lambda: make_recogniser("pixelnet", dilations=(1, 2, 4, 1999999)),
        InputError,
        "pixelnet: dilation must be at most 256",
    ),
    "a pixelnet of 100000 channels": (
        lambda: make_recogniser("pixelnet", channels=100000),
        InputError,
        "pixelnet: channels must be at most 128",
    ),
    "a pixelnet of 13 dilated layers": (
        lambda: make_recogniser("pixelnet", dilations=(1,) * 13),
        InputError,
        "the count of dilations must be at most 12",
    ),
    "a pixelnet kernel of 99 taps": (
        lambda: make_recogniser("pixelnet", kernel=99),
        InputError,
        "pixelnet: kernel must be at most 15",
    ),
    "a pixelnet of more weights than the bound": (
        lambda: make_recogniser("pixelnet", channels=128, kernel=15, dilations=(1,) * 12),
        InputError,
        "weights and biases must be at most 262144",
    ),
    "a pixelnet batch beyond the bound": (
        lambda: make_recogniser("pixelnet", batch_size=10**6),
        InputError,
        "batch_size must be at most 256",
    ),
    "a pixelnet of 10**6 copies": (
        lambda: make_recogniser("pixelnet", copies=10**6),
        InputError,
        "copies must be at most 64",
    ),
    "a neural network of 10**6 hidden units": (
        lambda: make_recogniser("neural", n_hidden=10**6),
        InputError,
        "n_hidden must be at most 128",
    ),
    "a neuro-fuzzy system of 10**6 rules": (
        lambda: make_recogniser("neuro-fuzzy", n_rules=10**6),
        InputError,
        "n_rules must be at most 128",
    ),
    # -- Degenerate values, refused at construction (the same check as at load) -----------------
    "fuzzy-v2 of edge_threshold 1e300": (
        lambda: make_recogniser("fuzzy-v2", edge_threshold=1e300),
        InputError,
        "fuzzy-v2: edge_threshold must be <= 1.0",
    ),
    "threshold of edge_threshold 2": (
        lambda: make_recogniser("threshold", edge_threshold=2.0),
        InputError,
        "threshold: edge_threshold must be <= 1.0",
    ),
    "edges of edge_threshold 5": (
        lambda: find_regions(FRAMES, 5.0),
        InputError,
        "edges: edge_threshold must be <= 1.0",
    ),
    "set_params of edge_threshold 5": (
        lambda: make_recogniser("fuzzy-v2").set_params(edge_threshold=5.0),
        InputError,
        "edge_threshold must be <= 1.0",
    ),
    "a tracking config of edge_threshold 5": (
        lambda: TrackingConfig(edge_threshold=5.0),
        InputError,
        "TrackingConfig.edge_threshold must be <= 1.0",
    ),
    "threshold-std of threshold1 5": (
        lambda: make_recogniser("threshold-std", threshold1=5.0),
        InputError,
        "threshold1 must be <= 1.0",
    ),
    "threshold-std of a negative std threshold": (
        lambda: make_recogniser("threshold-std", std_threshold=-1.0),
        InputError,
        "std_threshold must be >= 0.0",
    ),
    "fuzzy-v2 of mean_max 3": (
        lambda: make_recogniser("fuzzy-v2", mean_max=3.0),
        InputError,
        "mean_max must be <= 1.0",
    ),
    "fuzzy-v2 of std_max 0.9": (
        lambda: make_recogniser("fuzzy-v2", std_max=0.9),
        InputError,
        "std_max must be <= 0.5",
    ),
    "neural of presence_threshold 2": (
        lambda: make_recogniser("neural", presence_threshold=2.0),
        InputError,
        "presence_threshold must be <= 1.0",
    ),
    # -- Durations and episodes ------------------------------------------------------------------
    "a match config of 1e300 seconds": (
        lambda: MatchConfig(duration=1e300),
        InputError,
        "MatchConfig.duration must be <= 3600",
    ),
    "a match config of 10**6 episodes": (
        lambda: MatchConfig(episodes=10**6),
        InputError,
        "MatchConfig.episodes must be at most 10000",
    ),
    "an environment's time limit of 1e300 seconds": (
        lambda: EnvSpec(time_limit=1e300),
        InputError,
        "EnvSpec.time_limit must be <= 3600",
    ),
    "a duration of 1e300 seconds": (
        lambda: as_duration(1e300, "--duration"),
        InputError,
        "--duration must be at most 3600 seconds",
    ),
    "a match view of more pictures than the bound": (
        lambda: check_video_path("view.gif", "--video", duration=1e4),
        InputError,
        "--video would hold 50000 pictures; at most 3000 are drawn",
    ),
    # -- The environments ------------------------------------------------------------------------
    "a step of an integer beyond a float": (
        lambda: _reset(KheperaSotEnv()).step([10**400, 0]),
        InputError,
        "action is not a rectangular array of numbers",
    ),
    "a vector step of an integer beyond a float": (
        lambda: _reset(KheperaSotVectorEnv(2)).step([[10**400, 0], [0, 0]]),
        InputError,
        "actions is not a rectangular array of numbers",
    ),
    "a vector reset of 2 seeds for 3 environments": (
        lambda: KheperaSotVectorEnv(3).reset(seed=[1, 2]),
        InputError,
        "seed must be one seed or a list of 3, one per environment; got a list of 2",
    ),
    "a reset seed below 0": (
        lambda: KheperaSotEnv().reset(seed=-1),
        InputError,
        "seed must be an integer in 0..",
    ),
}


def _reset(env: object) -> object:
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("row", sorted(API_ROWS))
def test_api_row_raises_the_linescan_error(row: str) -> None:
    call, error, words = API_ROWS[row]
    with pytest.raises(error, match=words):
        call()


#: The same hostile files through the library: CLI row -> (the loader, the error type).
API_FILE_ROWS: dict[str, tuple[Callable[[Path], object], type[LinescanError]]] = {
    "an .npz claiming 10**12 frames": (load_frames, DataFileError),
    "a CSV integer of 5000 digits": (load_frames, DataFileError),
    "a CSV mixing separators": (load_frames, DataFileError),
    "a ragged CSV": (load_frames, DataFileError),
    "a binary file as CSV": (load_frames, DataFileError),
    "a directory as data": (load_frames, DataFileError),
    "a model threshold far out of range": (load_recogniser, DataFileError),
    "a model JSON integer too long to parse": (load_recogniser, DataFileError),
    "a model nested 100000 deep": (load_recogniser, DataFileError),
    "a model nested 40 deep": (load_recogniser, DataFileError),
    "a model with a Python attribute as state": (load_recogniser, DataFileError),
    "a model with an unknown top-level key": (load_recogniser, DataFileError),
    "a model with thresholds out of order": (load_recogniser, DataFileError),
    "a model with a nested parameter": (load_recogniser, DataFileError),
    "a model with huge weights": (load_recogniser, DataFileError),
    "a model with an object dtype": (load_recogniser, DataFileError),
    "a CSV camera of 0 pixels": (load_frames, DataFileError),
    "a CSV camera of NaN fov": (load_frames, DataFileError),
    "a CSV camera of 1 grey level": (load_frames, DataFileError),
    "a CSV camera of an unknown key": (load_frames, DataFileError),
    "an .npz whose camera disagrees with its scanlines": (load_frames, DataFileError),
    "a model of another camera's pixel count": (load_recogniser, DataFileError),
    "a pixelnet model of a 1999999 dilation": (load_recogniser, DataFileError),
    "a pixelnet model of 100000 channels": (load_recogniser, DataFileError),
    "a model file larger than its bound": (load_recogniser, DataFileError),
    "a fuzzy-v2 model of edge_threshold 1e300": (load_recogniser, DataFileError),
    "an odometry encoder beyond int64": (load_odometry_csv, DataFileError),
    "an odometry counter of 5000 digits": (load_odometry_csv, DataFileError),
    "an odometry time of infinity": (load_odometry_csv, DataFileError),
}


@pytest.mark.parametrize("row", sorted(API_FILE_ROWS))
def test_api_reads_the_same_hostile_file_with_the_same_words(
    row: str, tmp_path: Path, files: dict[str, Path]
) -> None:
    extra, _, words = CLI_ROWS[row]
    ((name, content),) = extra.items()
    _write(name, content, tmp_path, files)
    before = _snapshot(tmp_path)
    loader, error = API_FILE_ROWS[row]
    with pytest.raises(error, match=re.escape(words)):
        loader(tmp_path / name.rstrip("/"))
    assert _snapshot(tmp_path) == before


def test_api_refuses_an_output_that_is_an_input(files: dict[str, Path]) -> None:
    from linescan.validation import check_output

    with pytest.raises(InputError, match="is one of the command's inputs"):
        check_output(files["npz"], "--out", (".npz",), inputs=[files["csv"], files["npz"]])
    with pytest.raises(InputError, match=r"must end in \.npz"):
        check_output(files["csv"], "--out", (".npz",))


def test_huge_npz_header_is_refused_before_reading(tmp_path: Path) -> None:
    _huge_npz(tmp_path / "huge.npz")
    with pytest.raises(DataFileError, match="claims 1000000000000 frames"):
        load_frames(tmp_path / "huge.npz")


def test_deep_and_long_json_are_clear_errors(tmp_path: Path) -> None:
    cases = {
        "deep.json": (_deep_json(10**5), "nests deeper"),
        "long.json": ("[" + "7" * 30 + "]", "30 digits"),
        "bom.json": ("\ufeff[1]", None),
    }
    for name, (text, words) in cases.items():
        (tmp_path / name).write_text(text)
        if words is None:
            assert read_json(tmp_path / name) == [1]
        else:
            with pytest.raises(DataFileError, match=words):
                read_json(tmp_path / name)


def test_a_directory_as_output_names_the_user_s_path(tmp_path: Path) -> None:
    target = tmp_path / "out.npz"
    target.mkdir()
    with pytest.raises(DataFileError, match=r"out\.npz: is a directory") as info:
        save_npz(FrameSet(FRAMES), target)
    assert ".tmp" not in str(info.value)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid:RuntimeWarning")
def test_failed_fit_leaves_the_earlier_fit_in_place() -> None:
    recogniser = make_recogniser("neuro-fuzzy", n_steps=3).fit(FRAMES, LABELS)
    before = {k: np.copy(v) for k, v in recogniser.learned_state().items()}
    recogniser.set_params(learning_rate=1e300)  # diverges: the fit raises
    with pytest.raises(InputError, match="diverged"):
        recogniser.fit(FRAMES, LABELS)
    after = recogniser.learned_state()
    assert set(after) == set(before)
    for key, value in before.items():
        np.testing.assert_array_equal(after[key], value)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid:RuntimeWarning")
def test_failed_first_fit_leaves_nothing_learned() -> None:
    recogniser = make_recogniser("neuro-fuzzy", n_steps=3, learning_rate=1e300)
    with pytest.raises(InputError, match="diverged"):
        recogniser.fit(FRAMES, LABELS)
    assert recogniser.learned_state() == {} and not recogniser.is_fitted()


def test_model_file_records_the_versions(files: dict[str, Path]) -> None:
    from linescan import __version__

    data = json.loads(files["model"].read_text())
    assert data["format"] == "linescan-recogniser/3"
    assert data["linescan_version"] == __version__
    assert data["camera"] == {
        "name": "k213",
        "n_pixels": 64,
        "fov": math.radians(36),
        "grey_levels": 256,
    }
    version_2 = {k: v for k, v in data.items() if k != "camera"}
    version_2["format"] = "linescan-recogniser/2"
    files["model"].write_text(json.dumps(version_2))
    assert load_recogniser(files["model"]).camera == K213
    version_1 = {k: v for k, v in version_2.items() if k != "linescan_version"}
    version_1["format"] = "linescan-recogniser/1"
    files["model"].write_text(json.dumps(version_1))
    assert load_recogniser(files["model"]).name == "threshold"


@pytest.mark.parametrize(
    "line",
    [
        CSV_ROW,
        "t,2,n," + CSV_ROW,
        "T,2,N," + CSV_ROW,
        "\ufeff" + CSV_ROW,
        "\ufefft,2,n," + CSV_ROW,
        CSV_ROW.replace(",", ";"),
        "t;2;n;" + CSV_ROW.replace(",", ";"),
        " " + CSV_ROW.replace(",", " , ") + " ",
    ],
    ids=["plain", "k213", "K213", "bom", "bom-k213", "semicolons", "k213-semicolons", "spaces"],
)
def test_csv_forms_that_are_accepted_read_the_same(line: str, tmp_path: Path) -> None:
    path = tmp_path / "x.csv"
    path.write_text(f"{line}\n# a comment\n\n{CSV_ROW}\n", encoding="utf-8")
    frames = load_frames(path)
    np.testing.assert_array_equal(frames.scanlines, np.full((2, 64), 100, np.uint8))


def test_k213_prefix_alone_on_labels_too(tmp_path: Path) -> None:
    (tmp_path / "x.csv").write_text("t,2,n," + CSV_ROW + "\n")
    (tmp_path / "y.csv").write_text("T;2;N;" + ";".join(["1"] * 64) + "\n")
    frames = load_frames(tmp_path / "x.csv", labels_path=tmp_path / "y.csv")
    assert frames.labels.tolist() == [[1] * 64]


def test_float_grey_levels_give_the_uint8_labels() -> None:
    """The knife-edge: thresholds sit on grey steps, so float rounding must not move a label."""
    frames = paper_test(3, n=200).scanlines
    forms = {
        "float16": (frames / 255).astype(np.float16),
        "float16 times 1/255": frames.astype(np.float16) * np.float16(1 / 255),
        "float32": (frames / np.float32(255)).astype(np.float32),
        "times 1/255": frames * (1 / 255),
        "float64 /255": frames / 255.0,
        "longdouble": frames / np.longdouble(255),
    }
    names = ("threshold", "threshold-std", "fuzzy-v2", "fuzzy-v3-argmax", "pixelnet-sim")
    for name in names:
        recogniser = make_recogniser(name)
        reference = recogniser.predict(frames).labels
        for form, values in forms.items():
            np.testing.assert_array_equal(
                recogniser.predict(values).labels, reference, err_msg=f"{name}, {form}"
            )
    for form, values in forms.items():
        np.testing.assert_array_equal(as_scanlines(values), frames / 255.0, err_msg=form)


def test_floats_between_grey_steps_are_read_as_the_nearest_level() -> None:
    levels = np.array([100.4, 100.6, 0.3, 254.7]) / 255
    expected = np.array([100, 101, 0, 255]) / 255
    np.testing.assert_array_equal(as_scanlines(np.resize(levels, 64))[0], np.resize(expected, 64))
    six_bit = LineCameraSpec(64, 0.6, 64)
    np.testing.assert_array_equal(
        as_scanlines(np.full(64, 10.4 / 63), camera=six_bit), np.full((1, 64), 10 / 63)
    )


def test_sigterm_while_writing_leaves_no_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "x.bin"
    target.write_bytes(b"old")
    with pytest.raises(Terminated) as info:
        with atomic_write(target) as handle:
            handle.write(b"new, half")
            os.kill(os.getpid(), signal.SIGTERM)
            handle.write(b" never")
    assert info.value.code == 128 + signal.SIGTERM
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.bin"]
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=60
    )


def test_sigterm_in_a_cli_write_exits_143_quietly(tmp_path: Path) -> None:
    # The signal arrives while the archive is written (patched in to be certain of the moment).
    code = (
        "import os, signal, numpy as np\n"
        "def slow(member, header):\n"
        "    member.write(b'partial')\n"
        "    os.kill(os.getpid(), signal.SIGTERM)\n"
        "np.lib.format.write_array_header_1_0 = slow\n"
        "from linescan.cli import main\n"
        "raise SystemExit(main(['generate', 'paper-test', '--frames', '3', '--out', 'x.npz']))\n"
    )
    done = _run(code, tmp_path)
    assert done.returncode == 143 and done.stderr == "" and done.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_closed_stdout_ends_quietly(tmp_path: Path) -> None:
    path = tmp_path / "many.csv"
    path.write_text((CSV_ROW + "\n") * 5000)
    process = subprocess.Popen(
        [sys.executable, "-m", "linescan", "predict", str(path), "--method", "threshold"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    process.stdout.readline()
    process.stdout.close()  # the reader goes away, as `| head -1` does
    err = process.stderr.read().decode()
    process.stderr.close()
    assert process.wait(timeout=60) == 128 + signal.SIGPIPE
    assert err == ""


def test_without_numba_the_same_kernels_run_interpreted(tmp_path: Path) -> None:
    """numba is declared, but a platform without it must still work, with the same answers."""
    frames = paper_test(4, n=20)
    save_npz(frames, tmp_path / "f.npz")
    expected = {
        name: make_recogniser(name).predict(frames.scanlines).labels.tolist()
        for name in ("threshold", "fuzzy-v2", "fuzzy-v3-argmax")
    }
    code = (
        "import sys, json\n"
        "sys.modules['numba'] = None  # import numba now fails, as where it is not installed\n"
        "from linescan.jit import HAVE_NUMBA, resolve_backend\n"
        "from linescan.data import load_frames\n"
        "from linescan.perception import make_recogniser\n"
        "frames = load_frames('f.npz')\n"
        "names = ('threshold', 'fuzzy-v2', 'fuzzy-v3-argmax')\n"
        "out = {n: make_recogniser(n).predict(frames.scanlines).labels.tolist() for n in names}\n"
        "print(json.dumps([HAVE_NUMBA, resolve_backend('auto'), out]))\n"
    )
    done = _run(code, tmp_path)
    assert done.returncode == 0, done.stderr
    have_numba, backend, labels = json.loads(done.stdout)
    assert (have_numba, backend) == (False, "python")
    assert labels == expected


def test_the_limits_are_the_documented_values() -> None:
    assert LIMITS.max_frames == 10_000_000
    assert LIMITS.max_batch_frames == 2_000_000
    assert LIMITS.max_seeds == 1_000
    assert LIMITS.max_seed == 9_223_372_036_854_775_807
    assert LIMITS.max_file_bytes == 1_073_741_824
    assert LIMITS.max_array_bytes == 1_073_741_824
    assert LIMITS.max_integer_digits == 20
    assert LIMITS.max_json_depth == 32
    assert LIMITS.max_state_magnitude == 1e6
    assert LIMITS.max_model_bytes == 16 * 2**20
    assert LIMITS.max_model_parameters == 262_144
    assert (LIMITS.max_units, LIMITS.max_taps, LIMITS.max_layers) == (128, 15, 12)
    assert (LIMITS.max_dilation, LIMITS.max_batch_size, LIMITS.max_copies) == (256, 256, 64)
    assert LIMITS.max_epochs == 1_000_000
    assert LIMITS.max_duration == 3600.0
    assert LIMITS.max_control_steps == 72_000
    assert LIMITS.max_episodes == 10_000
    assert LIMITS.max_video_pictures == 3_000


def test_counts_at_the_limit_pass_and_one_more_is_refused() -> None:
    from linescan.validation import as_count, as_seed

    assert as_count(LIMITS.max_batch_frames, "n") == LIMITS.max_batch_frames
    with pytest.raises(InputError, match=r"at most 2000000 \(linescan.limits.LIMITS.max_batch_"):
        as_count(LIMITS.max_batch_frames + 1, "n")
    assert as_count(LIMITS.max_frames, "n", limit="max_frames") == LIMITS.max_frames
    assert as_seed(LIMITS.max_seed) == LIMITS.max_seed
    with pytest.raises(InputError, match="a huge integer"):
        as_seed(10**400)


def test_a_model_of_thousands_of_long_keys_gives_a_short_message(tmp_path: Path) -> None:
    data = make_recogniser("threshold").to_dict()
    data.update({f"{'k' * 500}{i}": i for i in range(5000)})
    (tmp_path / "m.json").write_text(json.dumps(data))
    with pytest.raises(DataFileError, match="and 4995 more") as info:
        load_recogniser(tmp_path / "m.json")
    assert len(str(info.value)) < 400
