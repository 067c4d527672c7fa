"""Bounded and exact (issue 19): the causes a row of ``test_hostile_inputs.py`` cannot reach.

A write cut short by the file-size limit, the model-file bound against the largest legitimate
model, sizes checked before any frame is rendered, a match that keeps no trace it will not
draw, a closed stdout for every command, and Ctrl-C before, during and after a command. Each
test fails on the code before the issue and passes after it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import FrameSet, save_npz
from linescan.data.protocols import paper_test
from linescan.errors import InputError
from linescan.limits import LIMITS
from linescan.perception import load_recogniser, make_recogniser
from linescan.perception.pixelnet import PixelNetRecogniser
from linescan.perception.pixelnet.network import n_parameters
from linescan.perception.pixelnet.shipped import MODELS_PACKAGE

SRC = Path(__file__).resolve().parents[1] / "src"


def _python(code: str, cwd: Path, **kwargs: object) -> subprocess.CompletedProcess:
    """``python -c code`` in ``cwd`` with this tree's package first on the path."""
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        **kwargs,
    )


# -- 1. render --png is written whole or not at all ------------------------------------------------


def test_render_png_over_the_file_size_limit_keeps_the_old_file(tmp_path: Path) -> None:
    # `ulimit -f 16; linescan render --png r.png`: the PNG (about 100 kB) cannot be written.
    (tmp_path / "r.png").write_bytes(b"the old picture")
    code = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (16384, 16384))\n"
        "sys.argv = ['linescan', 'render', '--png', 'r.png']\n"
        "from linescan.cli import main\n"
        "sys.exit(main())\n"
    )
    done = _python(code, tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert "File too large" in done.stderr
    assert (tmp_path / "r.png").read_bytes() == b"the old picture"
    assert [p.name for p in tmp_path.iterdir()] == ["r.png"]  # no temporary file left


def test_render_png_is_the_png_it_was(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from linescan.figures.scene import draw_figure, pyplot
    from linescan.world import render

    assert main(["render", "--seed", "2", "--png", str(tmp_path / "atomic.png")]) == 0
    capsys.readouterr()
    # The same figure written in place, as before, is the same bytes.
    out = render(np.array((0.0, 0.0, 0.0)), np.array((0.30, 0.05)), rng=2, camera_seed=0)
    plt = pyplot()
    real = plt.Figure.savefig
    plt.Figure.savefig = lambda fig, target, **kw: real(fig, tmp_path / "plain.png", dpi=110)
    try:
        draw_figure(out, tmp_path / "ignored.png")
    finally:
        plt.Figure.savefig = real
    assert (tmp_path / "atomic.png").read_bytes() == (tmp_path / "plain.png").read_bytes()


# -- 2. Model files: the bound sits near the largest legitimate file -------------------------------


def test_the_shipped_models_and_the_largest_bounded_model_fit_the_file_bound(
    tmp_path: Path,
) -> None:
    from importlib import resources

    for name in ("pixelnet-sim.json", "pixelnet-motion.json"):
        size = (resources.files(MODELS_PACKAGE) / name).stat().st_size
        assert 250_000 < size < LIMITS.max_model_bytes / 50, (name, size)
    # The largest network the other bounds allow, saved as `linescan train` saves it, loads.
    params = {"channels": 128, "dilations": (1, 2, 4, 8, 16), "kernel": 3, "window": 15}
    model = PixelNetRecogniser(**params)
    n = n_parameters(model.layers)
    assert 0.7 * LIMITS.max_model_parameters < n <= LIMITS.max_model_parameters
    model.parameters_ = np.random.default_rng(0).normal(0, 0.3, n).astype(np.float32)
    model.parameters_[::7] *= 1e-4  # some weights in exponent notation, the longest to write
    model.n_pixels_, model.label_set_, model.training_loss_ = 64, "WALL,BALL,GOAL,ROBOT", 0.1
    model.save(tmp_path / "largest.json")
    size = (tmp_path / "largest.json").stat().st_size
    assert LIMITS.max_model_bytes / 3 < size < LIMITS.max_model_bytes
    assert load_recogniser(tmp_path / "largest.json").channels == 128


def test_a_dilation_is_checked_where_it_is_loaded_and_where_it_is_made() -> None:
    data = make_recogniser("pixelnet", n_epochs=1, channels=4, copies=1).to_dict()
    data["params"]["dilations"] = [1, 2, 4, 1999999]
    with pytest.raises(ValueError) as made:
        PixelNetRecogniser(**{**data["params"], "dilations": (1, 2, 4, 1999999)})
    with pytest.raises(ValueError) as loaded:
        PixelNetRecogniser.from_dict(data)
    assert str(made.value) in str(loaded.value)


# -- 3. A degenerate value is refused by set_params, which keeps the value it had ------------------


def test_set_params_refuses_and_keeps_the_old_value() -> None:
    recogniser = make_recogniser("fuzzy-v2")
    with pytest.raises(InputError, match=r"edge_threshold must be <= 1\.0"):
        recogniser.set_params(edge_threshold=1e300)
    assert recogniser.edge_threshold == 0.2
    frames = paper_test(3, n=50).scanlines
    assert recogniser.predict(frames).labels.shape == (50, 64)


# -- 5. play keeps only what it will write --------------------------------------------------------


def test_play_without_out_keeps_no_trace(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    import linescan.play.recording as match

    kept = []
    real = match.record_match

    def spy(*args: object, **kwargs: object):
        result, trace = real(*args, **kwargs)
        kept.append(trace)
        return result, trace

    monkeypatch.setattr(match, "record_match", spy)
    assert main(["play", "-m", "truth", "--duration", "2", "-q"]) == 0
    assert kept == [None]
    assert "goals" in capsys.readouterr().out


# -- 6. Training sizes are checked before a frame is rendered --------------------------------------


def test_train_refuses_a_network_before_rendering(monkeypatch: pytest.MonkeyPatch) -> None:
    import linescan.training.pixelnet as trainer

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("frames rendered before the sizes were checked")

    monkeypatch.setattr(trainer, "simulated_training_set", never)
    with pytest.raises(InputError, match="channels must be at most 128"):
        trainer.train_pixelnet(n_frames=100, params={"channels": 100000, "n_epochs": 1})


# -- 8. A closed stdout: every command runs as usual, without a traceback --------------------------

#: argv -> (exit status, a file the command must have written, or None).
CLOSED_STDOUT_ROWS = {
    "render": (["render"], 0, None),
    "render of a bad pose": (["render", "--pose", "9,9,0"], 2, None),
    "generate": (["generate", "paper-test", "-n", "3", "--out", "g.npz"], 0, "g.npz"),
    "predict": (["predict", "data.npz", "--method", "threshold"], 0, None),
    "predict --out": (["predict", "data.npz", "-m", "threshold", "--out", "p.csv"], 0, "p.csv"),
    "evaluate": (["evaluate", "data.npz", "--method", "threshold"], 0, None),
    "no command": ([], 2, None),
}


@pytest.mark.parametrize("row", sorted(CLOSED_STDOUT_ROWS))
def test_a_closed_stdout_is_no_traceback(row: str, tmp_path: Path) -> None:
    argv, status, written = CLOSED_STDOUT_ROWS[row]
    frames = paper_test(3, n=5)
    save_npz(FrameSet(frames.scanlines, labels=frames.labels), tmp_path / "data.npz")
    code = f"import sys\nsys.argv = ['linescan', *{argv!r}]\nimport linescan.__main__\n"
    # `linescan ... >&-`: the child starts with file descriptor 1 closed.
    done = _python(code, tmp_path, stdout=None, preexec_fn=lambda: os.close(1))
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode == status, done.stderr
    if written is not None:
        assert (tmp_path / written).stat().st_size > 0


# -- 11. Ctrl-C before, during and after a command -------------------------------------------------


def test_ctrl_c_while_the_commands_load_exits_130_quietly(tmp_path: Path) -> None:
    # The interrupt lands while a command's module (and numba) is being imported.
    code = (
        "import importlib, sys\n"
        "real = importlib.import_module\n"
        "def interrupted(name, *args):\n"
        "    if name == 'linescan.cli.render':\n"
        "        raise KeyboardInterrupt\n"
        "    return real(name, *args)\n"
        "importlib.import_module = interrupted\n"
        "sys.argv = ['linescan', 'render']\n"
        "from linescan.cli import main\n"
        "sys.exit(main())\n"
    )
    done = _python(code, tmp_path)
    assert (done.returncode, done.stderr, done.stdout) == (130, "", "")


def test_ctrl_c_just_after_a_command_ends_quietly(tmp_path: Path) -> None:
    code = (
        "import os, signal, sys, time\n"
        "sys.argv = ['linescan', 'render']\n"
        "from linescan.cli import main\n"
        "status = main()\n"
        "os.kill(os.getpid(), signal.SIGINT)  # as the script returns from main\n"
        "time.sleep(10)\n"
        "sys.exit(status)\n"
    )
    done = _python(code, tmp_path)
    assert done.returncode == -signal.SIGINT and "Traceback" not in done.stderr
    assert "goal pixels" in done.stdout  # the command itself ran to its end


def test_import_linescan_loads_neither_numba_nor_gymnasium(tmp_path: Path) -> None:
    code = (
        "import sys, linescan, linescan.cli\n"
        "assert 'numba' not in sys.modules and 'gymnasium' not in sys.modules\n"
        "from linescan import Label\n"
        "import gymnasium\n"
        "assert 'linescan/KheperaSot-v1' in gymnasium.registry\n"
        "print(Label.BALL.name)\n"
    )
    done = _python(code, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "BALL\n"


@pytest.mark.parametrize("delay", [0.3, 0.6])
def test_ctrl_c_in_the_first_second_is_no_traceback(delay: float, tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    process = subprocess.Popen(
        [sys.executable, "-m", "linescan", "render"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
    )
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    err = process.communicate(timeout=60)[1].decode()
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert process.returncode in (0, 130, -signal.SIGINT)
