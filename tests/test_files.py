"""linescan.files: the temporary file a whole-or-nothing write goes to."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from linescan.files import temporary_file_beside


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_a_temporary_file_has_the_mode_open_would_give(tmp_path: Path, mask: int) -> None:
    old = os.umask(mask)
    try:
        fd, tmp = temporary_file_beside(tmp_path / "frames.csv")
        os.close(fd)
        with open(tmp_path / "plain.csv", "w"):
            pass
    finally:
        os.umask(old)
    assert tmp.parent == tmp_path
    assert tmp.name.startswith(".frames.csv.") and tmp.name.endswith(".tmp")
    assert tmp.stat().st_mode & 0o777 == (tmp_path / "plain.csv").stat().st_mode & 0o777
    assert tmp.stat().st_mode & 0o777 == 0o666 & ~mask


def test_no_folder_no_temporary_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        temporary_file_beside(tmp_path / "missing" / "frames.csv")
    assert list(tmp_path.iterdir()) == []
