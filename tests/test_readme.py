"""The README's Python examples run as printed: a newcomer's first copy-and-paste must work."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"

#: The README's ``python`` code blocks, in order.
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_its_examples() -> None:
    assert len(BLOCKS) == 5


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index: int, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # examples that save a file write it here
    code = BLOCKS[index]
    if "make_vec_env(" in code:
        pytest.skip("needs Stable-Baselines3, which linescan does not depend on")
    exec(compile(code, f"README block {index}", "exec"), {"__name__": "__readme__"})
