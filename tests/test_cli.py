"""The command line as a whole: sub-commands, exit codes, negative coordinates."""

from __future__ import annotations

import subprocess
import sys

import pytest

from linescan.cli import _glue_negative_values, main


def test_every_command_is_listed(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for command in ("benchmark", "evaluate", "predict", "generate", "render"):
        assert command in out


def test_no_command_prints_help_and_exits_2(capsys) -> None:
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_negative_coordinates_need_no_equals_sign(capsys) -> None:
    assert _glue_negative_values(["render", "--pose", "-0.2,0.1,-1", "--seed", "3"]) == [
        "render",
        "--pose=-0.2,0.1,-1",
        "--seed",
        "3",
    ]
    assert _glue_negative_values(["render", "-q", "--png", "x.png"]) == [
        "render",
        "-q",
        "--png",
        "x.png",
    ]
    assert main(["render", "--pose", "-0.2,0.1,0", "--turn-rate", "-2"]) == 0
    assert "pose (-0.200, 0.100, 0.000 rad)" in capsys.readouterr().out


def test_user_error_is_one_line_without_traceback() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "linescan", "render", "--pose", "9,9,0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr
    assert run.stderr.startswith("linescan render: error:")


def test_progress_is_silent_off_a_terminal(capsys) -> None:
    from linescan.progress import Progress

    with Progress() as bar:
        task = bar.add_task("work", 3)
        bar.describe(task, "more work")
        bar.advance(task)
    assert not bar.enabled and task is None
    assert capsys.readouterr() == ("", "")
    assert not Progress(quiet=True).enabled
