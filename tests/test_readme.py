"""The Python examples of the README and of docs/ run as printed: a newcomer's first copy-and-paste
must work."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The pages whose examples run: the README and every page of docs/.
PAGES = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))

#: Every ``python`` code block of those pages, in order, as (page, index on the page, code).
BLOCKS = [
    (page.relative_to(ROOT).as_posix(), index, code)
    for page in PAGES
    for index, code in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S))
]


def test_the_pages_have_their_examples() -> None:
    assert len(BLOCKS) == 6


@pytest.mark.parametrize(
    ("page", "index", "code"), BLOCKS, ids=[f"{page}:{index}" for page, index, _ in BLOCKS]
)
def test_example_runs(page: str, index: int, code: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # examples that save a file write it here
    if "make_vec_env(" in code:
        pytest.skip("needs Stable-Baselines3, which linescan does not depend on")
    exec(compile(code, f"{page} block {index}", "exec"), {"__name__": "__readme__"})
