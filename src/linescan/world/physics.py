"""Rigid-body physics of KheperaSot matches (pymunk), many matches side by side.

Each match is one pymunk :class:`~pymunk.Space` (pymunk steps in C; matches are independent):

- the field of :class:`~linescan.world.config.FieldSpec` as static segments (end and side walls,
  the four 45° corners, each goal box's sides and back), and nothing across the goal mouths:
  robots and the ball alike may enter a goal box, as on the real pitch (the renderer and the
  proximity sensors see from anywhere in the field's outline);
- the ball, a circle that bounces with ``ball_dynamics.restitution`` and rolls on at a constant
  deceleration (not pymunk's exponential damping) until it is slower than ``stop_speed``;
- each Khepera, a circle driven by its two wheels through the "tank" pattern: a kinematic control
  body moves at the velocity the wheels' ground travel gives, and a pivot joint (velocity only:
  ``max_bias = 0``) and a gear joint pull the robot towards it with at most the tyres' traction.
  Walls, the ball and the other robot push back through ordinary contacts.

The wheels follow the commanded speeds (clipped to ±max) at most ``max_wheel_acceleration``
fast; that is the *commanded* travel the encoders count. The body is moved by the *ground*
travel: commanded × (1 + N(0, slip_std²)) per wheel and step, and ``pushed_travel`` of it while
the robot pushes against a wall or a robot. See ``docs/physics.md``.

Robots are flattened match-major: robot ``k`` of match ``m`` is row ``m · robots_per_match + k``.
Robot 0 of a match plays for team 0, which attacks the goal at +x; robot 1 for team 1 (−x). What
the bodies' positions mean — kick-offs, goals, own goals — is :mod:`linescan.world.rules`'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from linescan.errors import InputError
from linescan.validation import as_count
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import wall_segments
from linescan.world.rules import check_robots_per_match, goal_side

__all__ = ["PhysicsBatch", "StepMotion"]

# pymunk collision types (which callbacks a contact reaches): a goal box's back wall is a wall
# of its own type, so that the ball's touch of it is seen (a goal, however fast the ball).
_WALL, _ROBOT, _BALL, _BACK = 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class StepMotion:
    """What one control step did to the wheels and where the bodies were during the exposure.

    Attributes
    ----------
    travel : numpy.ndarray of float, shape (B, 2)
        Commanded (encoder) travel of the left and right wheels, metres.
    exposure_pose : numpy.ndarray of float, shape (B, 3)
        Robot poses when the camera's exposure began (``exposure_time`` before the step's end);
        the heading is unwrapped so that ``pose_now - exposure_pose`` is the turn.
    exposure_ball : numpy.ndarray of float, shape (M, 2)
        Ball positions when the exposure began.
    robot_pose : numpy.ndarray of float, shape (B, 3)
        Robot poses at the end of the step (heading unwrapped).
    ball_xy : numpy.ndarray of float, shape (M, 2)
        Ball positions at the end of the step.
    pushed : numpy.ndarray of bool, shape (B,)
        Robots that pushed against a wall or a robot in this step (their wheels slipped).
    goal : numpy.ndarray of int8, shape (M,)
        The goal each ball was in during the step (:func:`~linescan.world.rules.goal_side` at
        the end of a sub-step, or the ball touching a goal box's back wall): +1 the goal at +x,
        −1 at −x, 0 none. A ball may bounce out of a box within one control step.
    """

    travel: np.ndarray
    exposure_pose: np.ndarray
    exposure_ball: np.ndarray
    robot_pose: np.ndarray
    ball_xy: np.ndarray
    pushed: np.ndarray
    goal: np.ndarray


def _new_space(world: WorldSpec) -> pymunk.Space:
    """An empty pymunk Space with the solver's numbers of ``world.control``."""
    space = pymunk.Space()
    space.iterations = world.control.solver_iterations
    space.collision_slop = world.control.collision_slop
    # pymunk's bias is the share of an overlap left after one second.
    space.collision_bias = 0.5 ** (1.0 / world.control.overlap_half_life)
    return space


def _add_walls(space: pymunk.Space, world: WorldSpec) -> None:
    """The field's walls: the octagon's edges less the goal mouths, and the goal boxes."""
    dyn = world.ball_dynamics
    start, end = wall_segments(world.field)
    back = world.field.half_length + world.field.goal_depth
    walls = [
        pymunk.Segment(space.static_body, tuple(a), tuple(b), 0.0)
        for a, b in zip(start, end, strict=True)
    ]
    for wall, a, b in zip(walls, start, end, strict=True):
        wall.collision_type = _BACK if abs(a[0]) == abs(b[0]) == back else _WALL
        # Restitution multiplies: walls 1 so that the ball's own 0.6 is the bounce.
        wall.elasticity = 1.0
        wall.friction = dyn.wall_friction
    space.add(*walls)


def _add_ball(space: pymunk.Space, world: WorldSpec) -> pymunk.Body:
    """The tennis ball: a circle that bounces and does not spin about the vertical."""
    dyn = world.ball_dynamics
    ball = pymunk.Body(dyn.mass, math.inf)  # no spin about the vertical
    ball_shape = pymunk.Circle(ball, world.ball.radius)
    ball_shape.elasticity = dyn.restitution
    ball_shape.friction = dyn.friction
    ball_shape.collision_type = _BALL
    space.add(ball, ball_shape)
    return ball


def _add_robot(space: pymunk.Space, k: int, world: WorldSpec) -> tuple[pymunk.Body, pymunk.Body]:
    """Robot ``k``: its body, and the kinematic control body that pulls it (the "tank" pattern).

    A pivot joint and a gear joint, velocity only, pull the body towards the control body with
    at most the tyres' traction; returns (body, control).
    """
    body_spec = world.body
    radius = world.robot.radius
    force = body_spec.traction_force
    body = pymunk.Body(body_spec.mass, pymunk.moment_for_circle(body_spec.mass, 0.0, radius))
    shape = pymunk.Circle(body, radius)
    shape.robot_index = k
    # 1 so that a ball's 0.6 is its bounce off a robot; robot contacts get
    # body.restitution in their begin callback.
    shape.elasticity = 1.0
    shape.friction = body_spec.friction
    shape.collision_type = _ROBOT
    control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
    pivot.max_bias = 0.0  # match velocities only: positions are the contacts' business
    pivot.max_force = force
    gear = pymunk.GearJoint(control, body, 0.0, 1.0)
    gear.max_bias = 0.0
    gear.max_force = force * world.robot.wheel_base / 2.0
    space.add(body, shape, control, pivot, gear)
    return body, control


class _Match:
    """One match: a pymunk Space with the field, the ball and 1 or 2 robots."""

    def __init__(self, n_robots: int, world: WorldSpec) -> None:
        self.world = world
        self.space = space = _new_space(world)
        _add_walls(space, world)
        self.ball = _add_ball(space, world)
        self.robots: list[pymunk.Body] = []
        self.controls: list[pymunk.Body] = []
        for k in range(n_robots):
            body, control = _add_robot(space, k, world)
            self.robots.append(body)
            self.controls.append(control)

        body_spec = world.body
        radius = world.robot.radius
        force = body_spec.traction_force
        # Largest change of a robot's velocity (angular velocity) the traction allows per sub-step.
        self._max_dv = force / body_spec.mass * world.control.substep
        moment = pymunk.moment_for_circle(body_spec.mass, 0.0, radius)
        self._max_dw = force * world.robot.wheel_base / 2.0 / moment * world.control.substep
        self.wall_contacts = [0] * n_robots
        self.robot_contacts = [0] * n_robots
        self.wall_collisions = np.zeros(n_robots, dtype=np.int64)
        self.robot_collisions = np.zeros(n_robots, dtype=np.int64)
        self.last_touch = -1
        # The goal whose back wall the ball touched in this step (+1 / −1), 0 none.
        self.ball_at_back = 0
        # Robots touching the ball, and whether it rolls: a ball at rest needs no deceleration.
        self._ball_contacts = 0
        self._ball_rolling = False
        for wall in (_WALL, _BACK):
            space.on_collision(
                _ROBOT, wall, begin=self._robot_wall_begin, separate=self._robot_wall_end
            )
        space.on_collision(_BALL, _BACK, begin=self._ball_back_begin)
        space.on_collision(
            _ROBOT, _ROBOT, begin=self._robot_robot_begin, separate=self._robot_robot_end
        )
        space.on_collision(
            _BALL, _ROBOT, begin=self._ball_robot_begin, separate=self._ball_robot_end
        )

    # Contact callbacks: a collision is counted when a robot starts touching walls (robots) after
    # touching none, so sliding from one wall segment onto the next is one collision.
    def _robot_wall_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        k = arbiter.shapes[0].robot_index
        if self.wall_contacts[k] == 0:
            self.wall_collisions[k] += 1
        self.wall_contacts[k] += 1
        arbiter.restitution = self.world.body.restitution

    def _robot_wall_end(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self.wall_contacts[arbiter.shapes[0].robot_index] -= 1

    def _robot_robot_begin(
        self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object
    ) -> None:
        for shape in arbiter.shapes:
            k = shape.robot_index
            if self.robot_contacts[k] == 0:
                self.robot_collisions[k] += 1
            self.robot_contacts[k] += 1
        arbiter.restitution = self.world.body.restitution

    def _robot_robot_end(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        for shape in arbiter.shapes:
            self.robot_contacts[shape.robot_index] -= 1

    def _ball_robot_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self.last_touch = arbiter.shapes[1].robot_index
        self._ball_contacts += 1

    def _ball_back_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self.ball_at_back = 1 if self.ball.position.x > 0.0 else -1

    def _ball_robot_end(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._ball_contacts -= 1
        self._ball_rolling = True  # it may leave the robot moving

    def place(self, robot_pose: np.ndarray, ball_xy: np.ndarray, ball_velocity: np.ndarray) -> None:
        """Put the bodies at rest at these field-frame poses (a kick-off)."""
        for body, control, (x, y, heading) in zip(
            self.robots, self.controls, robot_pose, strict=True
        ):
            for b in (body, control):
                b.position = (float(x), float(y))
                b.angle = float(heading)
                b.velocity = (0.0, 0.0)
                b.angular_velocity = 0.0
        self.ball.position = (float(ball_xy[0]), float(ball_xy[1]))
        self.ball.velocity = (float(ball_velocity[0]), float(ball_velocity[1]))
        self._ball_rolling = bool(ball_velocity[0] or ball_velocity[1])
        for body in (*self.robots, self.ball):
            self.space.reindex_shapes_for_body(body)
        self.last_touch = -1

    def _lead(self, body: pymunk.Body, target: tuple[float, float], omega: float) -> None:
        """Give a free robot the first sub-step's share of its new velocity now.

        pymunk moves a body with the velocity it had before a sub-step's solve, so a robot
        following its control body would run one sub-step behind the wheels; this traction-
        limited kick takes that lag out (a robot touching a wall or robot is left to the
        contacts).
        """
        vx, vy = body.velocity
        dvx, dvy = target[0] - vx, target[1] - vy
        change = math.hypot(dvx, dvy)
        if change > self._max_dv:
            dvx, dvy = dvx * self._max_dv / change, dvy * self._max_dv / change
        body.velocity = (vx + dvx, vy + dvy)
        w = body.angular_velocity
        body.angular_velocity = w + max(-self._max_dw, min(self._max_dw, omega - w))

    def pushing(self, k: int, forward: float) -> bool:
        """Whether robot ``k``, driving at ``forward`` m/s along its heading, pushes into a wall or
        robot it touches (the contact normal, from the robot outwards, against its motion)."""
        if self.wall_contacts[k] == 0 and self.robot_contacts[k] == 0:
            return False
        body = self.robots[k]
        heading = body.angle
        vx, vy = forward * math.cos(heading), forward * math.sin(heading)
        normals: list[tuple[float, float]] = []

        def collect(arbiter: pymunk.Arbiter) -> None:
            if arbiter.shapes[1].collision_type in (_WALL, _BACK, _ROBOT):
                normals.append(tuple(arbiter.normal))

        body.each_arbiter(collect)
        return any(vx * nx + vy * ny > 0.0 for nx, ny in normals)

    def advance(
        self, body_speed: np.ndarray, exposure_substep: int
    ) -> tuple[list, tuple, list, list]:
        """Run one control step's sub-steps with the robots driven at (v, ω), shape (K, 2).

        The control bodies move along the chord of the step's arc (the heading half-way through
        the turn), so the robots need no Python between sub-steps; the chord's error is
        ``v·T·(ωT)²/24``, under 0.1 mm at top speed. Returns the robots' (x, y, θ) and the
        ball's (x, y) after ``exposure_substep`` sub-steps, the robots' at the end, and the
        ball's after every sub-step (the last is the end); :attr:`ball_at_back` tells whether
        it touched a goal box's back wall.
        """
        control_spec = self.world.control
        dt = control_spec.substep
        half_period = control_spec.period / 2.0
        dyn = self.world.ball_dynamics
        slow = dyn.rolling_deceleration * dt
        ball = self.ball
        for k, (body, control, (v, omega)) in enumerate(
            zip(self.robots, self.controls, body_speed.tolist(), strict=True)
        ):
            heading = body.angle + omega * half_period
            target = (v * math.cos(heading), v * math.sin(heading))
            control.velocity = target
            control.angular_velocity = omega
            if self.wall_contacts[k] == 0 and self.robot_contacts[k] == 0:
                self._lead(body, target, omega)
        exposure_robots: list = []
        exposure_ball: tuple = ()
        ball_path: list = []
        self.ball_at_back = 0
        for s in range(control_spec.substeps):
            if s == exposure_substep:
                exposure_robots = [(*b.position, b.angle) for b in self.robots]
                exposure_ball = tuple(ball.position)
            if self._ball_rolling or self._ball_contacts:
                vx, vy = ball.velocity
                speed = math.hypot(vx, vy)
                if speed > 0.0:
                    # Constant rolling deceleration, and a stop below stop_speed.
                    scale = max(speed - slow, 0.0) / speed
                    if speed * scale < dyn.stop_speed:
                        scale = 0.0
                    ball.velocity = (vx * scale, vy * scale)
                # A ball at rest that no robot touches stays at rest: skip it until one does.
                self._ball_rolling = speed > 0.0 and scale > 0.0
            self.space.step(dt)
            ball_path.append(tuple(ball.position))
        final_robots = [(*b.position, b.angle) for b in self.robots]
        return exposure_robots, exposure_ball, final_robots, ball_path


class PhysicsBatch:
    """Many independent matches stepped side by side, robots flattened match-major.

    Parameters
    ----------
    n_matches : int
        Matches M (≥ 1).
    robots_per_match : int
        K: 1 (one robot against an empty goal) or 2 (1 v 1).
    world : WorldSpec
        Every number; robot ``m · K + k`` is robot ``k`` of match ``m``.

    Notes
    -----
    A new batch holds every robot at the field's centre line and the ball on the centre mark;
    :meth:`place` puts the bodies where a kick-off wants them.
    """

    def __init__(
        self, n_matches: int, robots_per_match: int = 1, world: WorldSpec = DEFAULT_WORLD
    ) -> None:
        self.n_matches = as_count(n_matches, "n_matches", minimum=1)
        k = check_robots_per_match(robots_per_match)
        self.robots_per_match = k
        if not isinstance(world, WorldSpec):
            raise InputError(f"world must be a WorldSpec; got {type(world).__name__}")
        control = world.control
        as_count(control.substeps, "world.control.substeps", minimum=1)
        share = world.camera.exposure_time / control.substep
        if not (
            0 < world.camera.exposure_time <= control.period and abs(share - round(share)) < 1e-9
        ):
            raise InputError(
                f"camera.exposure_time ({world.camera.exposure_time:g} s) must be a whole number"
                f" of physics sub-steps ({control.substep:g} s) within the control period"
            )
        self.world = world
        self._exposure_substep = control.substeps - round(share)
        self._matches = [_Match(k, world) for _ in range(self.n_matches)]
        #: Commanded wheel speeds after the acceleration limit, (B, 2), m/s.
        self.wheel_speeds = np.zeros((self.n_robots, 2))

    @property
    def n_robots(self) -> int:
        """Robots B = M · K."""
        return self.n_matches * self.robots_per_match

    def place(
        self,
        robot_pose: np.ndarray,
        ball_xy: np.ndarray,
        matches: np.ndarray | None = None,
        ball_velocity: np.ndarray | None = None,
    ) -> None:
        """Put robots and ball of some matches at rest (the wheels stopped) at field-frame poses.

        Parameters
        ----------
        robot_pose : numpy.ndarray of float, shape (n, K, 3)
        ball_xy : numpy.ndarray of float, shape (n, 2)
        matches : numpy.ndarray of int, shape (n,), optional
            Which matches (default all, n = M).
        ball_velocity : numpy.ndarray of float, shape (n, 2), optional
            The ball's velocity (default at rest).

        The poses are not checked here (see :func:`~linescan.world.rules.check_placement`).
        """
        index = np.arange(self.n_matches) if matches is None else np.asarray(matches, dtype=int)
        velocity = np.zeros((len(index), 2)) if ball_velocity is None else ball_velocity
        for i, m in enumerate(index.tolist()):
            self._matches[m].place(robot_pose[i], ball_xy[i], velocity[i])
            rows = slice(m * self.robots_per_match, (m + 1) * self.robots_per_match)
            self.wheel_speeds[rows] = 0.0

    def step(self, commanded: np.ndarray, rng: np.random.Generator | None) -> StepMotion:
        """One control step: the wheels ramp towards ``commanded``, the bodies move, sub-stepped.

        Parameters
        ----------
        commanded : numpy.ndarray of float, shape (B, 2)
            Wheel speeds (left, right), m/s, already clipped to ±max.
        rng : numpy.random.Generator or None
            Source of the wheel slip (None: no slip, ground travel = commanded travel).

        Returns
        -------
        StepMotion
        """
        world = self.world
        control = world.control
        dt = control.substep
        # Acceleration-limited ramp, (S, B, 2): after s sub-steps a wheel is at most
        # s · a · dt closer to its command.
        reach = world.body.max_wheel_acceleration * dt * np.arange(1, control.substeps + 1)
        change = commanded - self.wheel_speeds
        plan = self.wheel_speeds + np.clip(change, -reach[:, None, None], reach[:, None, None])
        self.wheel_speeds = plan[-1].copy()
        travel = plan.sum(axis=0) * dt

        ground = np.ones((self.n_robots, 2))
        if rng is not None:
            ground += world.odometry.slip_std * rng.standard_normal((self.n_robots, 2))
        forward = plan.mean(axis=(0, 2))
        pushed = np.zeros(self.n_robots, dtype=bool)
        k_per = self.robots_per_match
        for b in range(self.n_robots):
            pushed[b] = self._matches[b // k_per].pushing(b % k_per, float(forward[b]))
        ground[pushed] *= world.odometry.pushed_travel
        wheels = travel / control.period * ground  # (B, 2) mean ground speeds over the step
        body_speed = np.column_stack(
            [wheels.mean(axis=1), (wheels[:, 1] - wheels[:, 0]) / world.robot.wheel_base]
        )
        exposure_pose = np.empty((self.n_robots, 3))
        exposure_ball = np.empty((self.n_matches, 2))
        robot_pose = np.empty((self.n_robots, 3))
        ball_path = np.empty((self.n_matches, control.substeps, 2))
        for m, match in enumerate(self._matches):
            rows = slice(m * k_per, (m + 1) * k_per)
            exposure_pose[rows], exposure_ball[m], robot_pose[rows], ball_path[m] = match.advance(
                body_speed[rows], self._exposure_substep
            )
        return StepMotion(
            travel=travel,
            exposure_pose=exposure_pose,
            exposure_ball=exposure_ball,
            robot_pose=robot_pose,
            ball_xy=ball_path[:, -1].copy(),
            pushed=pushed,
            goal=self._goals(ball_path),
        )

    def _goals(self, ball_path: np.ndarray) -> np.ndarray:
        """The goal each ball was in during the step: at a sub-step's end, or at a back wall."""
        inside = goal_side(ball_path.reshape(-1, 2), self.world).reshape(ball_path.shape[:2])
        first = inside[np.arange(self.n_matches), np.argmax(inside != 0, axis=1)]
        at_back = np.array([m.ball_at_back for m in self._matches], dtype=np.int8)
        return np.where(first != 0, first, at_back).astype(np.int8)

    # --- state ------------------------------------------------------------------------------

    @property
    def robot_pose(self) -> np.ndarray:
        """Field-frame ``(x, y, θ)`` of every robot, shape (B, 3); θ unwrapped (pymunk's angle)."""
        return np.array([(*b.position, b.angle) for m in self._matches for b in m.robots])

    @property
    def robot_velocity(self) -> np.ndarray:
        """``(vx, vy, ω)`` of every robot, shape (B, 3)."""
        return np.array(
            [(*b.velocity, b.angular_velocity) for m in self._matches for b in m.robots]
        )

    @property
    def ball_xy(self) -> np.ndarray:
        """Ball centres, shape (M, 2)."""
        return np.array([tuple(m.ball.position) for m in self._matches])

    @property
    def ball_velocity(self) -> np.ndarray:
        """Ball velocities, shape (M, 2)."""
        return np.array([tuple(m.ball.velocity) for m in self._matches])

    @property
    def wall_collisions(self) -> np.ndarray:
        """Robot–wall collisions (contacts starting) of every robot so far, shape (B,)."""
        return np.concatenate([m.wall_collisions for m in self._matches])

    @property
    def robot_collisions(self) -> np.ndarray:
        """Robot–robot collisions of every robot so far, shape (B,)."""
        return np.concatenate([m.robot_collisions for m in self._matches])

    @property
    def in_contact(self) -> np.ndarray:
        """Robots touching a wall or another robot now, shape (B,)."""
        return np.array(
            [
                (w + r) > 0
                for m in self._matches
                for w, r in zip(m.wall_contacts, m.robot_contacts, strict=True)
            ]
        )

    @property
    def last_touch(self) -> np.ndarray:
        """Robot (0 .. K-1) of each match that last touched the ball since its kick-off, −1 none,
        shape (M,)."""
        return np.array([m.last_touch for m in self._matches], dtype=np.int64)

    def reset_events(self, matches: np.ndarray) -> None:
        """Zero the collision counts of some matches (a new episode)."""
        for m in np.asarray(matches, dtype=int).tolist():
            self._matches[m].wall_collisions[:] = 0
            self._matches[m].robot_collisions[:] = 0
