"""keep_heap: glibc's top pad set where there is glibc, nothing done elsewhere."""

from __future__ import annotations

import ctypes.util
import sys

import pytest

from linescan import allocator
from linescan.allocator import HEAP_PAD, keep_heap


def test_the_pad_is_64_mib() -> None:
    assert HEAP_PAD == 67_108_864


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_glibc_takes_the_pad() -> None:
    assert keep_heap() is True


def test_off_linux_nothing_is_done(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(allocator.sys, "platform", "darwin")
    assert keep_heap() is False


def test_without_a_c_library_nothing_is_done(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(allocator.sys, "platform", "linux")
    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None)
    assert keep_heap() is False


def test_a_library_without_mallopt_is_left_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    class NoMallopt:
        def __init__(self, name: str) -> None:
            pass

    monkeypatch.setattr(allocator.sys, "platform", "linux")
    monkeypatch.setattr(allocator.ctypes, "CDLL", NoMallopt)
    assert keep_heap() is False


def test_the_command_line_keeps_the_heap(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    from linescan.cli import main

    calls = []
    monkeypatch.setattr(allocator, "keep_heap", lambda: calls.append(True) or True)
    assert main([]) == 2  # no command: the help, after the heap was kept
    assert calls == [True]
    assert "usage" in capsys.readouterr().out


def test_the_match_workers_keep_the_heap(monkeypatch: pytest.MonkeyPatch) -> None:
    import linescan.play.match as match

    seen = {}

    class Pool:
        def __init__(self, **kwargs: object) -> None:
            seen.update(kwargs)

        def __enter__(self) -> Pool:
            return self

        def __exit__(self, *exc: object) -> None:
            pass

        def map(self, play, tasks):
            return map(play, tasks)

    monkeypatch.setattr(match, "ProcessPoolExecutor", Pool)
    assert match.map_in_workers(abs, [-1, -2], workers=2, quiet=True) == [1, 2]
    assert seen == {"max_workers": 2, "initializer": keep_heap}
