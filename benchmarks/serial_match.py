"""``drive`` over the serial line against ``serve-serial``, beside the same match played directly.

For each seed: the behaviours with the chosen recogniser play one 120 s match on the simulator
directly, as ``linescan play`` and the match study run them (:func:`play_matches`, one match,
random kick-off), and then the same seed is served as a virtual Khepera on a pseudo-terminal and
driven over it (``KheperaPlatform`` in simulated time, kick-off placements through the ``Y``
extension). The serial line carries wheel speeds in whole units of 1/12 mm per 10 ms, so the two
runs are expected to agree until the rounding of a command first changes what happens; a third
run, directly with the speeds rounded as the line rounds them, shows that the rest is equal.

Prints, per seed, the score of each run, the step at which the frames of the direct run and of
the serial run first differ, and the wall time. ``--find-scoring`` scans seeds from ``--seed``
until the direct run scores. A script that prints, not a test.
"""

from __future__ import annotations

import argparse
import threading
import time

import numpy as np

from linescan.behaviour.player import Player
from linescan.control.drive import drive
from linescan.perception.registry import resolve_method
from linescan.platform.khepera.client import KheperaPlatform, speeds_to_units
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import Condition, fitted_recogniser, play_matches
from linescan.play.virtual_match import VirtualMatch
from linescan.representations.robot import MotionRequest

DURATION = 120.0


def direct(seed, steps, recogniser, rounded):
    """The behaviours on the simulator directly; frames (steps, 64) and the score."""
    platform = SimulatedPlatform(1, 1, seed=seed, kickoff="random")
    player = Player(platform.description, platform.pitch)
    observation = platform.observe()
    frames = []
    for _ in range(steps):
        frames.append(observation.scanline[0])
        request = player.step(observation, recogniser.predict(observation.scanline))
        speeds = request.checked(1, platform.description.max_wheel_speed)
        if rounded:
            speeds = speeds_to_units(speeds) * DEFAULT_KHEPERA.units.speed_unit
        observation = platform.step(MotionRequest(speeds))
    return np.stack(frames), platform.truth.score[0].tolist()


def served(seed, steps, recogniser):
    """The same seed driven over the pseudo-terminal; frames and the score."""
    with VirtualMatch(seed=seed, kickoff="random") as match:
        server = threading.Thread(target=match.serve, daemon=True)
        server.start()
        with KheperaPlatform(match.port, pace=False, virtual_placement=True) as platform:
            log = drive(
                platform, Player(platform.description, platform.pitch), recogniser, steps=steps
            )
            failures = platform.link.stats.n_failures
        score = list(match.score)
    return log.arrays()["scanlines"], score, failures


def first_difference(a, b):
    differ = np.flatnonzero(np.any(a != b, axis=1))
    return int(differ[0]) if differ.size else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--method", default="best")
    parser.add_argument(
        "--find-scoring",
        type=int,
        default=0,
        metavar="N",
        help="scan up to N seeds for one where the direct run scores",
    )
    args = parser.parse_args()
    method = resolve_method(args.method)
    recogniser = fitted_recogniser(method)
    steps = round(DURATION / DEFAULT_KHEPERA.units.control_period)
    seed = args.seed
    for candidate in range(args.seed, args.seed + max(args.find_scoring, 1)):
        start = time.perf_counter()
        result = play_matches(
            Condition("percept", method, method),
            1,
            DURATION,
            candidate,
            kickoff="random",
            recogniser=recogniser,
        )
        print(
            f"seed {candidate}: play {int(result.goals[0])} : {int(result.conceded[0])} "
            f"(first goal {result.first_goal[0]:.2f} s), {time.perf_counter() - start:.1f} s",
            flush=True,
        )
        seed = candidate
        if result.goals[0] > 0 or not args.find_scoring:
            break
    start = time.perf_counter()
    play_frames, play_score = direct(seed, steps, recogniser, rounded=False)
    play_time = time.perf_counter() - start
    start = time.perf_counter()
    rounded_frames, rounded_score = direct(seed, steps, recogniser, rounded=True)
    start = time.perf_counter()
    drive_frames, drive_score, failures = served(seed, steps, recogniser)
    drive_time = time.perf_counter() - start
    print(f"seed {seed}, {method}, {DURATION:.0f} s ({steps} steps), random kick-off:")
    print(
        f"  play directly:                 {play_score[0]} : {play_score[1]}  ({play_time:.1f} s)"
    )
    print(f"  directly, speeds rounded:      {rounded_score[0]} : {rounded_score[1]}")
    print(
        f"  drive over the pty:            {drive_score[0]} : {drive_score[1]}"
        f"  ({drive_time:.1f} s, {failures} link failures)"
    )
    versus_play = first_difference(play_frames, drive_frames)
    versus_rounded = first_difference(rounded_frames, drive_frames)
    print(f"  frames first differ (play vs drive):    step {versus_play}")
    print(f"  frames first differ (rounded vs drive): step {versus_rounded}")


if __name__ == "__main__":
    main()
