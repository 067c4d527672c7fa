"""Fixtures shared by the test modules."""

from __future__ import annotations

import pytest


@pytest.fixture
def robot():
    """A virtual Khepera in front of a fresh :class:`~scripted_platform.ScriptedPlatform`,
    answering on its pty (:func:`scripted_platform.served`)."""
    from scripted_platform import served

    with served() as virtual:
        yield virtual
