"""The one control loop: the order of its hooks, what stops it, and what a hook may change."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.behaviour.player import Player
from linescan.control.loop import ControlLoop, LoopHooks
from linescan.errors import InputError
from linescan.representations.percept import Percept
from linescan.representations.robot import MotionRequest
from scripted_platform import ScriptedPlatform


def _blind(observation):
    return Percept.from_labels(np.zeros((len(observation), 64), dtype=np.int8))


def test_hooks_run_in_order_around_each_platform_step():
    platform = ScriptedPlatform()
    calls = []
    hooks = LoopHooks(
        before=lambda loop: calls.append(("before", loop.steps)) or loop.steps == 3,
        acted=lambda loop, now: calls.append(("acted", now.index, len(platform.requests))),
        stepped=lambda loop, now: calls.append(("stepped", now.index, len(platform.requests))),
    )
    loop = ControlLoop(platform, Player(platform.description, platform.pitch), _blind, hooks)
    assert loop.run() == 3
    assert calls == [
        ("before", 0),
        ("acted", 0, 0),
        ("stepped", 0, 1),
        ("before", 1),
        ("acted", 1, 1),
        ("stepped", 1, 2),
        ("before", 2),
        ("acted", 2, 2),
        ("stepped", 2, 3),
        ("before", 3),
    ]
    assert loop.observation.time == pytest.approx(0.15)


def test_a_command_hook_replaces_the_players_request():
    platform = ScriptedPlatform()
    seen = []
    hooks = LoopHooks(
        command=lambda loop, now: MotionRequest(np.array([[0.01, -0.01]])),
        acted=lambda loop, now: seen.append(now.request.wheel_speeds.tolist()),
    )
    loop = ControlLoop(platform, Player(platform.description, platform.pitch), _blind, hooks)
    loop.run(steps=2)
    assert seen == [[[0.01, -0.01]], [[0.01, -0.01]]]
    assert [r.tolist() for r in platform.requests] == [[[0.01, -0.01]], [[0.01, -0.01]]]


def test_steps_and_duration_bound_the_run():
    platform = ScriptedPlatform()
    loop = ControlLoop(platform, Player(platform.description, platform.pitch), _blind)
    assert loop.run(steps=4) == 4
    # The clock is at 0.20 s; a duration of 0.30 s leaves two steps of 50 ms.
    assert loop.run(duration=0.30) == 2
    assert loop.steps == 6 and len(platform.requests) == 6


def test_without_a_player_the_request_comes_from_outside():
    platform = ScriptedPlatform()
    loop = ControlLoop(platform)
    loop.step(MotionRequest(np.array([[0.02, 0.02]])))
    assert platform.requests[0].tolist() == [[0.02, 0.02]]
    with pytest.raises(InputError, match="has no player to decide"):
        loop.step()


def test_bad_loops_are_refused():
    platform = ScriptedPlatform()
    with pytest.raises(InputError, match="needs perceive"):
        ControlLoop(platform, Player(platform.description, platform.pitch))
    with pytest.raises(InputError, match="the loop never ends"):
        ControlLoop(platform).run()
