"""Every tunable of the behaviours, with its default in one place (see ``docs/behaviour.md``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from linescan.validation import NON_NEGATIVE, POSITIVE, Number, check_fields, checked

__all__ = ["DEFAULT_BEHAVIOUR", "BehaviourConfig", "middle_pixels", "pixels_spanning"]

#: What the behaviours' numbers may be: lengths, times, rates and gains are finite and >= 0
#: (NON_NEGATIVE), some of them > 0 (POSITIVE), and speeds given as shares of the top speed at
#: most 1.
SHARE = Number(0.0, 1.0, meaning="a share of the top speed")


@dataclass(frozen=True)
class BehaviourConfig:
    """The behaviours' numbers. Speeds are fractions of the robot's ``max_wheel_speed``.

    Attributes
    ----------
    ball_diameter : float
        Diameter of the ball, metres (a rule of the game: a 0.066 m tennis ball).
    ball_min_width : float
        Narrowest ball run taken as a sighting, radians: 2.25°, four K213 pixels (the ball is at
        least ~5 of them wide anywhere on the pitch, so narrower runs are recogniser noise). On
        a camera it is the fewest whole pixels that span it at the camera's mean pitch
        (:func:`pixels_spanning`): 4 on the K213, 6 on a 128-pixel 53.9° line.
    ball_gate : float
        A sighting this near the believed ball (metres) updates it at once.
    ball_confirm : int
        Frames running a new sighting elsewhere must be seen before it is believed.
    sighting_turn_rate : float
        Above this turn rate (rad/s) the blurred frames give no new sightings, only updates near
        the belief: the recognisers' false balls come mostly from blurred frames.
    ball_vanish_time : float
        Seconds a ball believed in view may go unseen before the belief is dropped.
    max_turn_rate : float
        Fastest turn the driving behaviours ask for, rad/s (faster blurs the camera).
    turn_gain : float
        Turn rate asked per radian of heading error, rad/s per rad.
    cruise_speed : float
        Forward speed when driving to a point.
    dribble_speed : float
        Forward speed when pushing the ball.
    ball_memory : float
        Seconds a ball out of view is still believed where it was last seen.
    approach_offset : float
        Distance behind the ball, on the line from the attacked goal's centre through the ball,
        of the point the robot drives to before it pushes.
    push_turn_step : float
        Step (radians) by which the push direction turns away from the goal's centre when the
        approach point would be off the pitch.
    approach_clearance : float
        Distance from the ball's centre at which the robot passes beside it when it must get
        round it (body radius + ball radius + a margin).
    approach_tolerance : float
        Distance from the approach point that counts as arrived (the robot then faces the ball).
    dribble_distance : float
        Ball nearer than this (metres) may be pushed.
    dribble_bearing : float
        The ball must lie within this angle of the heading to start pushing, radians.
    dribble_alignment : float
        To start pushing, the robot→ball and ball→goal directions differ by at most this, rad.
    dribble_exit_alignment : float
        Pushing stops when they differ by more than this, radians (hysteresis: larger).
    dribble_exit_distance : float
        Pushing stops when the ball is believed further than this, metres.
    dribble_lost_time : float
        Pushing stops after the ball has been out of view this long, seconds.
    contact_time : float
        Seconds after its last sighting that a ball believed near and ahead explains the front
        proximity readings (it is pushed, not avoided), and keeps a push going.
    dribble_lead : float
        Share of the ball-to-goal bearing difference the robot heads off the ball by, so that it
        pushes the ball's far side and turns it towards the goal.
    dribble_max_lead : float
        Largest such heading offset from the ball, radians.
    goal_trust : float
        A seen goal whose bearing lies within this of the odometry's goal bearing (radians) is
        taken as the attacked goal and steered on.
    heading_correction : float
        Share of a seen goal's heading error corrected at each frame (1: the whole error). A goal
        seen whole is rare by the walls, where the heading drifts most (a robot turning while
        it rubs a wall turns less than its wheels count), so each sighting is taken in full:
        measured in ``docs/behaviour.md``.
    position_correction : float
        Share of the difference between the believed position and the one a goal seen whole
        gives (:func:`linescan.modeling.landmarks.goal_position_fix`) corrected at each frame:
        the position drifts most while the wheels slip against a wall.
    slip_reading : float
        A proximity sensor reading at least this share of ``proximity_max`` (the body all but
        touching) within ``front_sector`` of the direction of travel says that the body presses
        an obstacle (:func:`linescan.modeling.walls.pressing`), unless a ball believed within
        ``avoid_ball_distance`` and in the open lies in the sensor's direction (a ball by a
        wall or in a corner is held there, and blocks the robot as the wall does).
    slip_share : float
        Share of the encoders' travel odometry believes while the body presses an obstacle:
        the wheels then slip by an amount the robot cannot measure (between none of the travel
        and all of it), so it takes half.
    avoid_reading : float
        Share of the proximity range's full reading (``proximity_max``) at which a front sensor
        reports an obstacle.
    avoid_ball_distance : float
        A ball seen nearer than this explains the front sensors' readings (it is not avoided).
    avoid_robot_width : float
        An opponent (ROBOT pixels) at least this wide, radians (7.875°: 14 K213 pixels), is
        avoided when some of it lies ahead...
    avoid_cone : float
        ... within this angle of the heading, radians (9°: the K213's middle half).
    avoid_speed : float
        Forward speed (m/s, odometry) above which the robot is driving into what it senses.
    avoid_time : float
        Seconds the robot backs away and turns once it starts avoiding.
    avoid_back_speed : float
        Backward speed while avoiding.
    avoid_turn : float
        Turn rate while avoiding, as a share of the robot's fastest turn.
    front_sector : float
        Proximity sensors within this angle of the heading are the front ones, radians.
    search_turn_rate : float
        Turn rate while searching on the spot, rad/s (slow enough that the blur keeps the ball
        visible).
    search_sweep : float
        Angle turned on the spot before the search drives off somewhere else, radians.
    search_drive_time : float
        Seconds the search drives towards the centre spot between two sweeps.
    look_speed : float
        A believed ball lost from view while the robot's forward speed is below this (m/s:
        standing or turning on the spot) is looked for, turning towards it, before the approach
        drives on; a robot driving round the ball loses it from view on purpose. 0 (the
        default) turns the look off: it shortens the search but costs goals in matches.
    wall_band : float
        A ball whose centre lies within a ball radius plus this of a side wall is *against
        the wall* (metres).
    corner_band : float
        A ball within a ball radius plus this of a 45° corner wall, or of the attacked end
        wall beside the goal mouth, is *in the corner* (metres).
    mouth_depth : float
        A ball believed within this of the attacked goal line, between the posts, is *in the
        mouth* (metres): it is pushed straight over the line from where it lies.
    push_gap : float
        Gap (metres) between robot and ball at the *tight* approach point: where no point
        ``approach_offset`` behind the ball fits on the pitch, the robot stands as far behind
        it as fits, down to touching plus this.
    wall_margin : float
        Least gap between the body and a wall at the tight approach point, metres.
    wall_turn_step : float
        Step (radians) of the push line's turns tried at the tight approach point (finer than
        ``push_turn_step``: a ball in a corner has a few degrees to be pushed out by).
    wall_lean : float
        While pushing along a wall, the robot heads this far (radians) off the ball, away from
        the wall: heading into it pinned robot and ball against the wall.
    wall_play_distance : float
        While the ball believed by a wall or in a corner is nearer than this (metres), avoid
        does not take walls for obstacles: the wall play drives along them on purpose.
    wall_exit_distance : float
        Pushing along a wall stops when the ball is believed further than this, metres.
    back_time : float
        Seconds a robot wedged between the ball and a wall backs out for.
    wedge_margin : float
        A robot whose body lies within this of a wall (metres), beside a ball it is not behind,
        is wedged.
    wedge_distance : float
        ... and the ball within this of it (metres).
    own_goal_margin : float
        The own-goal guard widens the defended mouth by this on each side (metres): no push
        while the line from the robot through the ball runs into it.
    defend_offset : float
        Defending, the robot stands this far from the ball (metres) on the line from the ball
        to the centre of the goal it defends.
    defend_margin : float
        The robot defends when an opponent is believed nearer the ball than it by this, metres.
    opponent_memory : float
        Seconds an opponent out of view is still believed where it was last seen.
    mouth_time : float
        Seconds the mouth push keeps going once started (it ignores the sensors: the posts and
        the goal's back read as obstacles).
    """

    ball_diameter: float = checked(0.066, POSITIVE)
    ball_min_width: float = checked(math.radians(2.25), NON_NEGATIVE)
    ball_gate: float = checked(0.15, NON_NEGATIVE)
    ball_confirm: int = checked(2, NON_NEGATIVE)
    sighting_turn_rate: float = checked(2.5, NON_NEGATIVE)
    ball_vanish_time: float = checked(0.6, NON_NEGATIVE)
    max_turn_rate: float = checked(3.5, POSITIVE)
    turn_gain: float = checked(6.0, POSITIVE)
    cruise_speed: float = checked(0.9, SHARE)
    dribble_speed: float = checked(0.85, SHARE)
    ball_memory: float = checked(4.0, NON_NEGATIVE)
    approach_offset: float = checked(0.14, NON_NEGATIVE)
    push_turn_step: float = checked(math.radians(15.0), POSITIVE)
    approach_clearance: float = checked(0.10, NON_NEGATIVE)
    approach_tolerance: float = checked(0.04, NON_NEGATIVE)
    dribble_distance: float = checked(0.22, NON_NEGATIVE)
    dribble_bearing: float = checked(0.15, NON_NEGATIVE)
    dribble_alignment: float = checked(0.6, NON_NEGATIVE)
    dribble_exit_alignment: float = checked(1.2, NON_NEGATIVE)
    dribble_exit_distance: float = checked(0.32, NON_NEGATIVE)
    dribble_lost_time: float = checked(0.6, NON_NEGATIVE)
    contact_time: float = checked(1.5, NON_NEGATIVE)
    dribble_lead: float = checked(0.5, NON_NEGATIVE)
    dribble_max_lead: float = checked(0.25, NON_NEGATIVE)
    goal_trust: float = checked(0.6, NON_NEGATIVE)
    heading_correction: float = checked(1.0, Number(0.0, 1.0))
    position_correction: float = checked(0.3, Number(0.0, 1.0))
    slip_reading: float = checked(0.85, Number(0.0, 1.0))
    slip_share: float = checked(0.5, Number(0.0, 1.0))
    avoid_reading: float = checked(0.45, NON_NEGATIVE)
    avoid_ball_distance: float = checked(0.14, NON_NEGATIVE)
    avoid_robot_width: float = checked(math.radians(7.875), NON_NEGATIVE)
    avoid_cone: float = checked(math.radians(9.0), NON_NEGATIVE)
    avoid_speed: float = checked(0.02, NON_NEGATIVE)
    avoid_time: float = checked(0.6, NON_NEGATIVE)
    avoid_back_speed: float = checked(0.5, SHARE)
    avoid_turn: float = checked(0.35, SHARE)
    front_sector: float = checked(math.radians(60.0), NON_NEGATIVE)
    search_turn_rate: float = checked(1.5, POSITIVE)
    search_sweep: float = checked(2.0 * math.pi, NON_NEGATIVE)
    search_drive_time: float = checked(1.5, NON_NEGATIVE)
    look_speed: float = checked(0.0, NON_NEGATIVE)
    wall_band: float = checked(0.03, NON_NEGATIVE)
    corner_band: float = checked(0.04, NON_NEGATIVE)
    mouth_depth: float = checked(0.10, NON_NEGATIVE)
    push_gap: float = checked(0.01, NON_NEGATIVE)
    wall_margin: float = checked(0.004, NON_NEGATIVE)
    wall_turn_step: float = checked(math.radians(5.0), POSITIVE)
    wall_lean: float = checked(0.1, NON_NEGATIVE)
    wall_exit_distance: float = checked(0.16, NON_NEGATIVE)
    wall_play_distance: float = checked(0.3, NON_NEGATIVE)
    back_time: float = checked(1.0, NON_NEGATIVE)
    wedge_margin: float = checked(0.03, NON_NEGATIVE)
    wedge_distance: float = checked(0.14, NON_NEGATIVE)
    own_goal_margin: float = checked(0.03, NON_NEGATIVE)
    defend_offset: float = checked(0.15, NON_NEGATIVE)
    defend_margin: float = checked(0.05, NON_NEGATIVE)
    opponent_memory: float = checked(1.0, NON_NEGATIVE)
    mouth_time: float = checked(1.0, NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self)


#: The defaults.
DEFAULT_BEHAVIOUR = BehaviourConfig()


def pixels_spanning(angle: float, n_pixels: int, fov: float) -> int:
    """The fewest whole pixels of a camera that span ``angle`` at its mean pitch (at least 1).

    Parameters
    ----------
    angle : float
        Radians.
    n_pixels : int
    fov : float
        The camera's field of view, radians.
    """
    return max(1, math.ceil(angle / (fov / n_pixels) - 1e-9))


def middle_pixels(cone: float, n_pixels: int, fov: float) -> slice:
    """The pixels within ``cone`` of the camera's axis (radians), at its mean pitch: the middle
    half of the K213 for 9°."""
    side = n_pixels // 2 - round(0.5 * n_pixels * min(cone / (0.5 * fov), 1.0))
    return slice(side, n_pixels - side)
