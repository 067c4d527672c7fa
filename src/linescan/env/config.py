"""The numbers of the Gymnasium environment: episode length, kick-off and reward."""

from __future__ import annotations

from dataclasses import dataclass

from linescan.limits import LIMITS
from linescan.validation import Instance, Number, check_fields, checked
from linescan.world.rules import KICKOFF_CHECK

__all__ = ["EnvSpec", "RewardSpec"]


@dataclass(frozen=True)
class RewardSpec:
    """Reward of one step for the robot, which attacks the goal at +x.

    Attributes
    ----------
    progress : float
        Reward per metre the ball moved towards the attacked goal (negative when it moves back).
    goal : float
        Bonus when the ball goes into the attacked goal.
    own_goal : float
        Reward (a penalty) when the robot put the ball into its own goal.
    conceded : float
        Reward when the ball went into the robot's own goal without its touch.
    move : float
        Reward per metre the robot closed on the ball in the step (negative when it draws
        away), as rSoccer's environments pay beside ball progress and goals; 0 (the default)
        leaves it out, so the default rewards are those without it, byte for byte.
    """

    progress: float = checked(10.0, Number())
    goal: float = checked(10.0, Number())
    own_goal: float = checked(-10.0, Number())
    conceded: float = checked(-5.0, Number())
    move: float = checked(0.0, Number())

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class EnvSpec:
    """An episode of ``linescan/KheperaSot-v1``.

    Attributes
    ----------
    time_limit : float
        Simulated seconds until an episode is truncated.
    kickoff : str
        How an episode starts: ``"random"`` (robot and ball anywhere) or ``"rules"``.
    reward : RewardSpec
    """

    time_limit: float = checked(
        60.0, Number(0.0, LIMITS.max_duration, above=True, meaning="linescan.limits.LIMITS")
    )
    kickoff: str = checked("random", KICKOFF_CHECK)
    reward: RewardSpec = checked(RewardSpec(), Instance(RewardSpec))

    def __post_init__(self) -> None:
        check_fields(self)
