"""Driving one robot with the behaviours on any platform, and the log of every step.

:func:`drive` runs the control loop (:class:`~linescan.control.loop.ControlLoop`) of a
:class:`~linescan.behaviour.player.Player` on a :class:`~linescan.representations.Platform` of
one robot (a real Khepera through :class:`~linescan.platform.khepera.KheperaPlatform`, or the
virtual one) and keeps a :class:`~linescan.data.drive_log.DriveLog` of every step.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from linescan.behaviour.player import BEHAVIOURS, Player
from linescan.cameras import as_camera
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep
from linescan.control.perceiver import Perceiver
from linescan.data.drive_log import DriveLog
from linescan.errors import InputError, SerialLinkError
from linescan.perception.base import Recogniser
from linescan.representations.robot import Platform

__all__ = ["drive"]


def drive(
    platform: Platform,
    player: Player,
    recogniser: Recogniser,
    *,
    steps: int | None = None,
    duration: float | None = None,
    on_step: Callable[[int, DriveLog], None] | None = None,
    meta: dict | None = None,
) -> DriveLog:
    """Run the behaviours on ``platform`` (one robot) and log every step (the log's ``meta`` names
    the behaviours its codes index).

    Parameters
    ----------
    platform : Platform
        One robot (``n_robots == 1``).
    player : Player
        The behaviours (for the platform's description and pitch).
    recogniser : Recogniser
        Fitted; labels each step's scanline.
    steps : int, optional
        Stop after this many control steps.
    duration : float, optional
        Stop when the platform's clock (``Observation.time``) reaches this many seconds.
    on_step : callable, optional
        ``on_step(step, log)`` after each step (a progress line).
    meta : dict, optional
        Kept in the log's ``meta``.

    Returns
    -------
    DriveLog
        Every step run, also when Ctrl-C ended the drive (``meta["interrupted"]``) or the link
        failed beyond its retries (``meta["link_error"]``). Closing the platform stops the
        wheels.
    """
    if platform.n_robots != 1:
        raise InputError(f"drive runs one robot; the platform has {platform.n_robots}")
    if steps is None and duration is None:
        raise InputError("give steps or duration, or the drive never ends")
    log = DriveLog(
        meta={**(meta or {}), "interrupted": False, "behaviours": list(BEHAVIOURS)},
        camera=as_camera(platform.description),
    )
    max_speed = platform.description.max_wheel_speed

    def acted(loop: ControlLoop, now: LoopStep) -> None:
        observation, percept = now.observation, now.percept
        row = {
            "time": observation.time,
            "scanlines": observation.scanline[0],
            "proximity": observation.proximity[0],
            "encoders": observation.encoders[0],
            "placement": observation.placement[0],
            "ball_seen": percept.ball_seen[0],
            "ball_centre": percept.ball_centre[0],
            "behaviour": player.active[0],
            "pose": player.pose.pose[0],
            "wheel_speeds": now.request.checked(1, max_speed)[0],
        }
        if percept.labels is not None:
            row["labels"] = percept.labels[0]
        log.append(**row)

    def stepped(loop: ControlLoop, now: LoopStep) -> None:
        if on_step is not None:
            on_step(loop.steps, log)

    loop = ControlLoop(
        platform,
        player,
        Perceiver(recogniser, platform.description),
        LoopHooks(acted=acted, stepped=stepped),
    )
    started = time.monotonic()
    try:
        loop.run(steps=steps, duration=duration)
    except KeyboardInterrupt:
        log.meta["interrupted"] = True
    except SerialLinkError as exc:
        # The link gave up (the robot went silent, the match ended): keep the steps so far.
        log.meta["link_error"] = str(exc)
    log.meta["wall_seconds"] = time.monotonic() - started
    return log
