"""`SimBody`: the simulated robot, implementing `robots.Body` on a pybullet world.

Every command returns a `Motion` handle at once; the world calls `SimBody.pre_step(dt)` before each physics step
and the running motions advance there:

- base: a fixed-base robot moved kinematically along a velocity- and acceleration-limited path (holonomic:
  a straight line with simultaneous yaw; differential: rotate, drive, rotate), collision-checked against the
  world's obstacles every few steps; a blocked move ends FAILED and the base stays where it stopped;
- head, arm (and torso): joint trajectories through waypoints under the profile's velocity limits, tracked by
  pybullet POSITION_CONTROL motors with the URDF's efforts, so the arm can push things and can be stopped;
  coupled joints (HSR torso = 0.5 x arm_lift) are driven with their leader;
- gripper: open to a width, or close with a bounded grip effort until the fingers stop; after closing the
  assisted-grasp rule (`world.grasp`) decides whether a constraint holds the object;
- camera: the optical frame from the measured joints (Pinocchio FK) and the odometry, rendered by the world's
  sensor.

Cancelling any motion leaves the robot still (joints held where they are measured, base where it is).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from robots.body import CameraFrame, MotionStatus, Pose2D
from world.grasp import TOUCH_DISTANCE, AssistedGrasp, GraspCheck
from world.robot_spawn import SpawnedRobot

# Fraction of a motion's duration spent accelerating (and again decelerating): a trapezoidal velocity profile
# whose peak speed is 1 / (1 - RAMP) of the mean speed.
RAMP = 0.2
CORNER_COS = 0.95  # waypoints where the joint-space direction turns by more than ~18 degrees are stopped at
POSITION_TOL = {p.JOINT_REVOLUTE: 0.01, p.JOINT_PRISMATIC: 0.003}  # "arrived" at the end of a trajectory
BLOCK_TOL = {p.JOINT_REVOLUTE: 0.12, p.JOINT_PRISMATIC: 0.03}  # tracking error that means "blocked"
BLOCK_TIME = 0.3  # s of tracking error above BLOCK_TOL before a trajectory fails
POSITION_GAIN = 0.3  # pybullet motor gains: stiffer than its default 0.1, so a halted joint settles in 0.1 s
VELOCITY_GAIN = 1.0
SETTLE_TIME = 1.0  # s allowed after a trajectory's nominal end to reach the goal
HOLD_FORCE = 40.0  # N, the assisted-grasp constraint's bound (friction stand-in)
PAD_FRICTION = 1.0
REACH = 1.2  # m: no part of a robot is farther than this from its base's axis
LOOKAHEAD = 0.1  # m: slack measured beyond the margin while the base moves (so that checks can be spaced out)
HELD_CHECK_EVERY = 12  # physics steps between checks of a held object
MAX_DRIFT = 0.03  # m: a held object pulled this far from the hand is torn from the grasp
SLIP_FRICTION = 0.0  # friction of the hand while a slip fault makes the object slide out of the fingers
SLIP_TIME = 1.0  # s before the hand's friction comes back at the latest (at once when the object no longer touches it)


def _trapezoid(t: float, duration: float) -> tuple[float, float]:
    """Normalised progress s(t) in [0, 1] and its rate for a trapezoidal velocity profile of `duration`."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    ta = RAMP * duration
    vmax = 1.0 / (duration - ta)
    acc = vmax / ta
    if t < ta:
        return 0.5 * acc * t * t, acc * t
    if t <= duration - ta:
        return 0.5 * acc * ta * ta + vmax * (t - ta), vmax
    r = duration - t
    return 1.0 - 0.5 * acc * r * r, acc * r


def _duration(distance: float, vmax: float, amax: float | None = None) -> float:
    """Shortest trapezoid duration moving `distance` with peak speed <= vmax and acceleration <= amax."""
    d = abs(distance)
    if d <= 0.0:
        return 0.0
    t = d / (vmax * (1.0 - RAMP))
    if amax:
        t = max(t, math.sqrt(d / (amax * RAMP * (1.0 - RAMP))))
    return t


def _corner(a: tuple, b: tuple, vmax: Sequence[float]) -> bool:
    """Whether joint-space leg `b` turns sharply away from leg `a` (directions scaled by the velocity limits)."""
    da = [d / v for d, v in zip(a[1], vmax, strict=True)]
    db = [d / v for d, v in zip(b[1], vmax, strict=True)]
    dot = sum(x * y for x, y in zip(da, db, strict=True))
    na, nb = math.sqrt(sum(x * x for x in da)), math.sqrt(sum(x * x for x in db))
    return dot < CORNER_COS * na * nb


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class SimMotion:
    """A motion handle (`robots.body.Motion`); advanced by the body on every physics step while RUNNING."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._status = MotionStatus.RUNNING
        self._message = ""

    @property
    def status(self) -> MotionStatus:
        return self._status

    @property
    def message(self) -> str:
        return self._message

    @property
    def running(self) -> bool:
        return self._status is MotionStatus.RUNNING

    def cancel(self) -> None:
        """Stop where it is; the robot stays still afterwards."""
        if self.running:
            self._halt()
            self._finish(MotionStatus.CANCELLED, "cancelled")

    def _finish(self, status: MotionStatus, message: str) -> None:
        self._status, self._message = status, message

    def _halt(self) -> None:
        """Leave the robot still (subclasses)."""

    def step(self, dt: float) -> None:
        """Advance by one physics step (subclasses)."""

    def __repr__(self) -> str:
        return f"<{self.kind} motion {self._status.value}{': ' + self._message if self._message else ''}>"


def _failed(kind: str, message: str) -> SimMotion:
    """A handle that failed at once (bad command)."""
    m = SimMotion(kind)
    m._finish(MotionStatus.FAILED, message)
    return m


class _Servo:
    """Sends POSITION_CONTROL targets to the robot's joint motors (one pybullet call per command)."""

    def __init__(self, client: int, spawned: SpawnedRobot, forces: Mapping[str, float]) -> None:
        self.client = client
        self.body = spawned.body_id
        self.index = {n: j.index for n, j in spawned.joints.items()}
        self.forces = dict(forces)
        self.targets: dict[str, float] = {}  # the last target of every commanded joint
        self._groups: dict[tuple[str, ...], tuple[list[int], list[float], list[float], list[float]]] = {}

    def _group(self, names: tuple[str, ...]):
        g = self._groups.get(names)
        if g is None:
            n = len(names)
            g = self._groups[names] = (
                [self.index[k] for k in names],
                [self.forces[k] for k in names],
                [POSITION_GAIN] * n,
                [VELOCITY_GAIN] * n,
            )
        return g

    def command(
        self, names: tuple[str, ...], positions: Sequence[float], velocities: Sequence[float] | None = None
    ) -> None:
        """Target `positions` (and feed-forward `velocities`, default 0) for the joints `names`."""
        idx, forces, kp, kd = self._group(names)
        p.setJointMotorControlArray(
            self.body,
            idx,
            p.POSITION_CONTROL,
            targetPositions=positions,
            targetVelocities=velocities if velocities is not None else [0.0] * len(idx),
            forces=forces,
            positionGains=kp,
            velocityGains=kd,
            physicsClientId=self.client,
        )
        self.targets.update(zip(names, positions, strict=True))

    def measure(self, names: Sequence[str]) -> tuple[list[float], list[float]]:
        states = p.getJointStates(self.body, [self.index[n] for n in names], physicsClientId=self.client)
        return [s[0] for s in states], [s[1] for s in states]

    def hold(self, names: Iterable[str]) -> None:
        """Hold the joints where they are measured, at rest."""
        names = tuple(names)
        if names:
            self.command(names, self.measure(names)[0])


class JointMotion(SimMotion):
    """A joint-space trajectory through waypoints under per-joint velocity limits.

    The waypoints are joined by straight legs in joint space. Consecutive legs that go on in about the same
    direction (a line the skills cut into many waypoints) form one run, travelled without stopping under one
    trapezoidal speed profile; at a sharp corner the arm stops and starts a new run. On every leg no joint
    exceeds its velocity limit (times `speed_scale`).
    """

    def __init__(
        self, kind: str, body: SimBody, joints: Sequence[str], waypoints: Sequence[dict[str, float]], speed_scale: float
    ) -> None:
        super().__init__(kind)
        self.body = body
        self.joints = tuple(joints)
        vmax = [body._vel_limit(n) * speed_scale for n in self.joints]
        # Start from where the joints are, not where they were last told to be.
        prev = body._servo.measure(self.joints)[0]
        legs: list[tuple[list[float], list[float], float]] = []  # (start, delta, time at full speed)
        for wp in waypoints:
            goal = [wp.get(n, q) for n, q in zip(self.joints, prev, strict=True)]
            delta = [g - q for g, q in zip(goal, prev, strict=True)]
            t = max((abs(d) / v for d, v in zip(delta, vmax, strict=True)), default=0.0)
            if t > 1e-9:
                legs.append((prev, delta, t))
            prev = goal
        self.goal = prev
        # runs: (legs, cumulative leg end times, total time at full speed, duration with the speed ramps)
        self.runs: list[tuple[list, list[float], float, float]] = []
        current: list = []
        for leg in legs:
            if current and _corner(current[-1], leg, vmax):
                self._add_run(current)
                current = []
            current.append(leg)
        if current:
            self._add_run(current)
        self.run_index = 0
        self.run_t = 0.0
        self.leg = 0
        self.blocked_for = 0.0
        self.after_end = 0.0
        types = [body.spawned.joints[n].type for n in self.joints]
        self._arrive_tol = [POSITION_TOL[t] for t in types]
        self._block_tol = [BLOCK_TOL[t] for t in types]
        self._check_every = 4
        self._k = 0

    def _add_run(self, legs: list) -> None:
        ends, total = [], 0.0
        for _, _, t in legs:
            total += t
            ends.append(total)
        self.runs.append((legs, ends, total, total / (1.0 - RAMP)))

    def step(self, dt: float) -> None:
        servo = self.body._servo
        self._k += 1
        if self.run_index < len(self.runs):
            legs, ends, total, duration = self.runs[self.run_index]
            self.run_t += dt
            s, sd = _trapezoid(self.run_t, duration)
            tau = s * total  # time along the run at full speed
            while self.leg < len(legs) - 1 and tau > ends[self.leg]:
                self.leg += 1
            q0, delta, t_leg = legs[self.leg]
            frac = min(max((tau - (ends[self.leg] - t_leg)) / t_leg, 0.0), 1.0)
            rate = sd * total / t_leg
            ref = [a + frac * d for a, d in zip(q0, delta, strict=True)]
            servo.command(self.joints, ref, [rate * d for d in delta])
            if self.run_t >= duration:
                self.run_index += 1
                self.run_t = 0.0
                self.leg = 0
            if self._k % self._check_every:
                return
            q, _ = servo.measure(self.joints)
            if any(abs(a - b) > tol for a, b, tol in zip(q, ref, self._block_tol, strict=True)):
                self.blocked_for += dt * self._check_every
                if self.blocked_for >= BLOCK_TIME:
                    self._block(q, ref)
            else:
                self.blocked_for = 0.0
            return
        # Trajectory over: wait until the joints arrive.
        self.after_end += dt
        if self._k % self._check_every and self.after_end < SETTLE_TIME:
            return
        q, _ = servo.measure(self.joints)
        err = [abs(a - b) for a, b in zip(q, self.goal, strict=True)]
        if all(e <= tol for e, tol in zip(err, self._arrive_tol, strict=True)):
            self._finish(MotionStatus.SUCCEEDED, "")
        elif self.after_end >= SETTLE_TIME:
            i = max(range(len(err)), key=lambda k: err[k] / self._arrive_tol[k])
            servo.hold(self.joints)
            self._finish(MotionStatus.FAILED, f"blocked: {self.joints[i]} stopped {err[i]:.3f} short of its goal")

    def _block(self, q: list[float], ref: list[float]) -> None:
        i = max(range(len(q)), key=lambda k: abs(q[k] - ref[k]) / self._block_tol[k])
        self.body._servo.hold(self.joints)
        self._finish(MotionStatus.FAILED, f"blocked: {self.joints[i]} lags its trajectory by {abs(q[i] - ref[i]):.3f}")

    def _halt(self) -> None:
        self.body._servo.hold(self.joints)


class GripperClose(SimMotion):
    """Close the fingers with a bounded effort until they stop, then apply the assisted-grasp rule.

    The motion SUCCEEDS once the fingers stopped, whatever they closed on; its message gives their opening.
    """

    STALL_SPEED = {p.JOINT_REVOLUTE: 0.05, p.JOINT_PRISMATIC: 0.004}
    STALL_TIME = 0.08

    def __init__(self, body: SimBody) -> None:
        super().__init__("gripper")
        self.body = body
        g = body._gripper_spec
        self.fingers = tuple(g.joints)
        self.joints = body._gripper_joints  # the fingers, then the joints coupled to them
        self.start = body._servo.measure(self.fingers)[0]
        self.closed = [g.closed[n] for n in self.fingers]
        self.delta = [c - q for c, q in zip(self.closed, self.start, strict=True)]
        self.duration = max(_duration(d, body._vel_limit(n)) for n, d in zip(self.fingers, self.delta, strict=True))
        self.t = 0.0
        self.still_for = 0.0
        self.timeout = self.duration + 1.5
        self._stall = [self.STALL_SPEED[body.spawned.joints[n].type] for n in self.fingers]

    def _targets(self, q: list[float], qd: list[float]) -> tuple[list[float], list[float]]:
        """Finger targets plus those of the joints coupled to them."""
        values = dict(zip(self.fingers, q, strict=True))
        rates = dict(zip(self.fingers, qd, strict=True))
        for f, lead, m, o in self.body._gripper_spec.coupled:
            values[f], rates[f] = m * values[lead] + o, m * rates[lead]
        return [values[n] for n in self.joints], [rates[n] for n in self.joints]

    def step(self, dt: float) -> None:
        servo = self.body._servo
        self.t += dt
        s, sd = _trapezoid(self.t, self.duration)
        servo.command(
            self.joints,
            *self._targets(
                [a + s * d for a, d in zip(self.start, self.delta, strict=True)], [sd * d for d in self.delta]
            ),
        )
        if self.t < 0.05:
            return
        _, qd = servo.measure(self.fingers)
        if all(abs(v) < lim for v, lim in zip(qd, self._stall, strict=True)):
            self.still_for += dt
        else:
            self.still_for = 0.0
        if (self.still_for >= self.STALL_TIME and self.t >= min(self.duration, 0.15)) or self.t >= self.timeout:
            # Keep squeezing with the bounded grip effort.
            servo.command(self.joints, *self._targets(self.closed, [0.0] * len(self.closed)))
            self.body._after_close()
            # Only what a real gripper reports: where its fingers stopped (whether the grasp holds is for the
            # referee; the skills must find out by looking, as on the robot).
            stopped_mm = max(self.body._opening(), 0.0) * 1000
            self._finish(MotionStatus.SUCCEEDED, f"the fingers stopped at {stopped_mm:.0f} mm")

    def _halt(self) -> None:
        self.body._servo.hold(self.joints)


class BaseMotion(SimMotion):
    """Kinematic base motion along straight segments (each with a trapezoidal profile), collision-checked."""

    def __init__(self, body: SimBody, segments: list[tuple[Pose2D, Pose2D, float]]) -> None:
        super().__init__("base")
        self.body = body
        self.segments = segments
        self.seg = 0
        self.t = 0.0
        self._k = 0
        self._next_check = 0
        self._last_distance = body._base_clearance()

    def step(self, dt: float) -> None:
        if self.seg >= len(self.segments):
            self._finish(MotionStatus.SUCCEEDED, "")
            return
        a, b, dur = self.segments[self.seg]
        self.t += dt
        s, _ = _trapezoid(self.t, dur)
        pose = Pose2D(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), _wrap(a.yaw + s * _wrap(b.yaw - a.yaw)))
        self.body._move_base(pose)
        if self.t >= dur:
            self.seg += 1
            self.t = 0.0
        self._k += 1
        last = self.seg >= len(self.segments)
        if self._k >= self._next_check or last:
            d, what = self.body._base_clearance_with(LOOKAHEAD)
            if d < 0.0 and d < self._last_distance - 1e-4:  # inside the margin and closing in
                self._finish(MotionStatus.FAILED, f"blocked: {what}")
                return
            self._last_distance = d
            self._next_check = self._k + self.body._steps_clear(d)
        if last:
            self._finish(MotionStatus.SUCCEEDED, "")


@dataclass
class _GripperSpec:
    joints: list[str]
    open: dict[str, float]
    closed: dict[str, float]
    min_opening: float
    max_opening: float
    pad_links: tuple[str, str]
    coupled: list[tuple[str, str, float, float]]

    def followers(self, q: Mapping[str, float]) -> list[tuple[str, float]]:
        return [(f, m * q[lead] + o) for f, lead, m, o in self.coupled if lead in q and f not in q]


class _BaseController:
    def __init__(self, body: SimBody) -> None:
        self._body = body

    def move_to(self, goal: Pose2D) -> SimMotion:
        """Drive to `goal` (map frame) along a velocity-limited path."""
        return self._body._start_base(goal)

    def move_relative(self, dx: float, dy: float, dyaw: float) -> SimMotion:
        """Drive by an offset in the robot's own frame."""
        o = self._body.odometry()
        c, s = math.cos(o.yaw), math.sin(o.yaw)
        return self._body._start_base(Pose2D(o.x + c * dx - s * dy, o.y + s * dx + c * dy, _wrap(o.yaw + dyaw)))


class _HeadController:
    def __init__(self, body: SimBody) -> None:
        self._body = body

    def look(self, pan: float, tilt: float) -> SimMotion:
        """Turn the head to the given joint angles."""
        b = self._body
        return b._start_joints("head", [b._pan, b._tilt], [{b._pan: pan, b._tilt: tilt}], 1.0)


class _ArmController:
    def __init__(self, body: SimBody) -> None:
        self._body = body

    def follow(self, waypoints: Sequence[Mapping[str, float]], speed_scale: float = 1.0) -> SimMotion:
        """Move through joint-space waypoints under the profile's velocity limits (see robots.body)."""
        b = self._body
        if not waypoints:
            return _failed("arm", "no waypoints given")
        if not (0.0 < float(speed_scale) <= 1.0):
            return _failed("arm", f"speed_scale must be in (0, 1], got {speed_scale}")
        allowed = set(b._arm_joints)
        for i, wp in enumerate(waypoints):
            for name in wp:
                if name in b._follower_of:
                    return _failed("arm", f"waypoint {i}: {name} follows {b._follower_of[name]}; command that")
                if name not in allowed:
                    return _failed("arm", f"waypoint {i}: {name!r} is not an arm or torso joint of {b.robot.name}")
        return b._start_joints("arm", b._arm_joints, waypoints, float(speed_scale))


class _GripperController:
    def __init__(self, body: SimBody) -> None:
        self._body = body

    def open(self, width: float | None = None) -> SimMotion:
        """Open to `width` metres (the profile's maximum when None); releases a held object."""
        return self._body._start_open(width)

    def close(self) -> SimMotion:
        """Close until the fingers stop; SUCCEEDED once they no longer move."""
        return self._body._start_close()

    def opening(self) -> float:
        """The measured distance between the finger pads, in metres."""
        return self._body._opening()


class _CameraAdapter:
    def __init__(self, body: SimBody) -> None:
        self._body = body

    def capture(self) -> CameraFrame | None:
        """Take a frame now. None when the sensor delivered nothing (a dropped frame)."""
        return self._body._capture()


class SimBody:
    """The simulated robot body (`robots.Body`) on a pybullet world.

    Arguments:
      client: the pybullet physics client id.
      robot: the `robots.Robot` (profile, Pinocchio FK, gripper opening model).
      spawned: the `SpawnedRobot` from `world.robot_spawn.spawn_robot`.
      sensor: the world's camera renderer, `sensor.render(camera_pose_world, intrinsics, near, far)` returning
        `(rgb, depth)` or an object with `.rgb` and `.depth`, or None for a dropped frame. May be None when no
        camera is needed (capture then fails with a clear error).
      clock: the world's simulated time: an object with `now()` or a callable.
      obstacles: pybullet body ids the robot must not drive into (table, dishwasher, walls); never graspable.
      rng: numpy Generator for the faults (seeded by the world).
      faults: None, or the world's fault injector (`world.faults.FaultInjector`): `should_slip(object_id)` is
        asked once per grasp that holds; a slip then happens at once (the object never holds) or at a random
        moment 0.5-3 s into the carry, half of the time each, and `slipped(object_id, during)` reports it
        when it happens (a carry slip is dropped when the hand opens or loses the object first).
      ignore_grasp: further bodies that can never be grasped (the floor).
      obstacle_names: what each obstacle is, for the messages of a blocked motion (else its pybullet id).
      collision_margin: the clearance (m) at which a base motion closing in on an obstacle stops (half of it
        for arm and head links and a held object).
      hold_force: the assisted-grasp constraint's force bound (N) as a friction stand-in. The constraint also
        stands in for the pads' contacts, so its bound adds the friction the two pads could give at the
        gripper's effort (2 x PAD_FRICTION x max_effort).

    Sim-only, for the world and the referee (not in `robots.Body`): `pre_step(dt)` (the world calls it before
    every physics step), `held_object()`, `grasp_log` (dicts with `time`, `event`, `object`, `reason`; events
    "grasped", "missed" (closed on nothing graspable), "released" (opened; `by` names the skill that opened it,
    from `acting`, a callable the composition root sets), "slipped" (a fault; the reason
    says "as it closed" or "during the carry"), "lost" (torn from the grasp or a pad lost it)),
    `joint_velocities()`, `busy()`, `stop_all()`.
    """

    def __init__(
        self,
        client: int,
        robot,
        spawned: SpawnedRobot,
        sensor,
        clock,
        obstacles: Iterable[int] = (),
        rng: np.random.Generator | None = None,
        faults=None,
        *,
        ignore_grasp: Iterable[int] = (),
        collision_margin: float = 0.02,
        hold_force: float = HOLD_FORCE,
        physics_dt: float = 1.0 / 240.0,
        obstacle_names: Mapping[int, str] | None = None,
    ) -> None:
        self.client = client
        self.robot = robot
        self.spawned = spawned
        self.sensor = sensor
        self.clock = clock
        self.obstacles = list(obstacles)
        self.obstacle_names = dict(obstacle_names or {})
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.faults = faults
        self.collision_margin = float(collision_margin)
        self.grasp_log: list[dict] = []
        self.acting: Callable[[], str | None] = lambda: None
        self._read_profile(robot.profile)
        self._check_joints()
        self._gripper_joints = tuple(self._gripper_spec.joints) + tuple(f for f, *_ in self._gripper_spec.coupled)
        forces = {n: j.max_force for n, j in spawned.joints.items()}
        for n in self._gripper_joints:
            forces[n] = min(forces[n], self._grip_effort)
        self._servo = _Servo(client, spawned, forces)
        self._servo.hold(spawned.joints)  # every joint holds its initial position
        self._motions: dict[str, SimMotion] = {}
        body = spawned.body_id
        pads = (
            spawned.link_of_frame(self._gripper_spec.pad_links[0]),
            spawned.link_of_frame(self._gripper_spec.pad_links[1]),
        )
        for link in pads:
            p.changeDynamics(body, link, lateralFriction=PAD_FRICTION, physicsClientId=client)
        hand = spawned.link_of_frame(self._grasp_frame)
        palm = spawned.joints[self._gripper_spec.joints[0]].parent_index
        self._grasp = AssistedGrasp(
            client,
            body,
            hand,
            pads,
            max_force=hold_force + 2.0 * PAD_FRICTION * self._grip_effort,
            ignore=frozenset(self.obstacles) | frozenset(ignore_grasp),
            hand_links=frozenset({palm} | spawned.descendants(palm)),
        )
        self._slip_at: float | None = None
        self._slipping: list[tuple[int, float]] = []  # (object, when the hand gets its friction back at the latest)
        self._hand_friction: dict[int, float] = {}  # the hand links' own friction while a slip lasts
        self._lost_contact = 0
        self._k = 0
        # How far any link (the hand may be 1 m from the base's axis) can move in one physics step of a base
        # motion: the base checks its clearance again before the slack it measured can be used up.
        self._travel_per_step = (max(self._base_vmax, self._base_vlat) + self._base_wmax * REACH) * physics_dt
        self._arm_links = self._links_below([*robot.profile.planning_groups.arm, self._pan])
        self.base = _BaseController(self)
        self.head = _HeadController(self)
        self.arm = _ArmController(self)
        self.gripper = _GripperController(self)
        self.camera = _CameraAdapter(self)

    # ----------------------------------------------------------------------------------------------- profile
    def _read_profile(self, prof) -> None:
        base = prof.base
        self._holonomic = base.type == "holonomic"
        self._base_vmax = float(base.max_linear_velocity)
        self._base_vlat = float(base.max_lateral_velocity) if self._holonomic else 0.0
        self._base_wmax = float(base.max_angular_velocity)
        self._base_amax = float(base.max_linear_acceleration)
        self._base_alpha = float(base.max_angular_acceleration)
        self._footprint = float(base.footprint_radius)
        self._coupled = [(c.joint, c.leader, float(c.multiplier), float(c.offset)) for c in prof.coupled_joints]
        self._follower_of = {f: lead for f, lead, _, _ in self._coupled}
        groups = prof.planning_groups
        self._arm_joints = [j for j in [*groups.torso, *groups.arm] if j not in self._follower_of]
        self._pan, self._tilt = prof.head.pan_joint, prof.head.tilt_joint
        self._grasp_frame = prof.grasp_frame
        self._closing_axis = np.array(prof.grasp_closing_axis, dtype=float)
        g = prof.gripper
        self._gripper_spec = _GripperSpec(
            joints=[j for j in g.joints if j not in self._follower_of],
            open=dict(zip(g.joints, g.open, strict=True)),
            closed=dict(zip(g.joints, g.closed, strict=True)),
            min_opening=float(g.min_opening),
            max_opening=float(g.max_opening),
            pad_links=(g.finger_pad_links[0], g.finger_pad_links[1]),
            coupled=[c for c in self._coupled if c[1] in g.joints],
        )
        self._grip_effort = float(g.max_effort)
        self._vel_limits = {n: float(v) for n, v in prof.velocity_limits.items()}
        for n in g.joints:
            self._vel_limits.setdefault(n, float(g.velocity))
        cam = prof.camera
        self._cam_frame = cam.frame
        self._intrinsics = cam.intrinsics()
        self._near, self._far = float(cam.near), float(cam.far)

    def _check_joints(self) -> None:
        """Every joint the profile names must be a movable joint of the loaded body."""
        wanted = set(self._arm_joints) | {self._pan, self._tilt} | set(self._gripper_spec.joints)
        wanted |= {f for f, *_ in self._coupled}
        missing = sorted(n for n in wanted if n not in self.spawned.joints)
        if missing:
            raise ValueError(
                f"{self.spawned.urdf_path}: the profile of {self.robot.name} names joints that are "
                f"not movable joints of the URDF: {', '.join(missing)}"
            )

    def _links_below(self, joints: Iterable[str]) -> frozenset[int]:
        """The pybullet links moved by any of `joints` (their child links and everything below them)."""
        out: set[int] = set()
        for n in joints:
            info = self.spawned.joints.get(n)
            if info is not None:
                out.add(info.index)
                out |= self.spawned.descendants(info.index)
        return frozenset(out)

    def _vel_limit(self, name: str) -> float:
        v = self._vel_limits.get(name)
        return v if v else self.spawned.joints[name].max_velocity

    # ------------------------------------------------------------------------------------------- stepping
    def pre_step(self, dt: float) -> None:
        """Advance every running motion by one physics step of `dt` seconds (call before stepSimulation)."""
        self._k += 1
        if self._motions:
            for key, m in list(self._motions.items()):
                if m.running:
                    m.step(dt)
                if not m.running:
                    del self._motions[key]
        if self._k % HELD_CHECK_EVERY == 0:
            if self._grasp.holding:
                self._watch_held()
            if self._slipping:
                self._restore_slipped()

    def stop_all(self) -> None:
        """Cancel every running motion (the robot stays still)."""
        for m in list(self._motions.values()):
            m.cancel()
        self._motions.clear()

    def busy(self) -> bool:
        """Whether any motion is running (sim-only)."""
        return any(m.running for m in self._motions.values())

    def _replace(self, key: str, motion: SimMotion) -> SimMotion:
        """Make `motion` the controller's running motion; a still running predecessor is superseded."""
        old = self._motions.pop(key, None)
        if old is not None and old.running:
            old._finish(MotionStatus.CANCELLED, "superseded by a new command")
        if motion.running:
            self._motions[key] = motion
        return motion

    # ------------------------------------------------------------------------------------------ commands
    def _start_joints(
        self, kind: str, joints: Sequence[str], waypoints: Sequence[Mapping[str, float]], speed_scale: float
    ) -> SimMotion:
        wps = []
        for i, wp in enumerate(waypoints):
            out = {}
            for name, value in wp.items():
                info = self.spawned.joints.get(name)
                if info is None:
                    return _failed(kind, f"waypoint {i}: {name!r} is not a movable joint of {self.robot.name}")
                try:
                    v = float(value)
                except (TypeError, ValueError):
                    return _failed(kind, f"waypoint {i}: {name}: target {value!r} is not a number")
                if not math.isfinite(v):
                    return _failed(kind, f"waypoint {i}: {name}: target {value} is not finite")
                if not (info.lower - 1e-6 <= v <= info.upper + 1e-6):
                    return _failed(
                        kind,
                        f"waypoint {i}: {name}: target {v:.4f} outside its limits [{info.lower:.4f}, {info.upper:.4f}]",
                    )
                out[name] = min(max(v, info.lower), info.upper)
            for f, lead, m, o in self._coupled:
                if lead in out:
                    out[f] = m * out[lead] + o
            wps.append(out)
        joints = list(joints)
        joints += [f for f, lead, *_ in self._coupled if lead in joints and f not in joints]
        return self._replace(kind, JointMotion(kind, self, joints, wps, speed_scale))

    def _start_base(self, goal: Pose2D) -> SimMotion:
        if not all(math.isfinite(float(v)) for v in (goal.x, goal.y, goal.yaw)):
            return _failed("base", f"goal {goal} is not finite")
        start = self.odometry()
        segments: list[tuple[Pose2D, Pose2D, float]] = []
        ang = (self._base_wmax, self._base_alpha)
        if self._holonomic:
            dyaw = _wrap(goal.yaw - start.yaw)
            dist = math.hypot(goal.x - start.x, goal.y - start.y)
            vmax = self._holonomic_speed(start, goal, dyaw)
            t = max(_duration(dist, vmax, self._base_amax), _duration(dyaw, *ang))
            if t > 0.0:
                segments.append((start, Pose2D(goal.x, goal.y, start.yaw + dyaw), t))
        else:
            lin = (self._base_vmax, self._base_amax)
            dist = math.hypot(goal.x - start.x, goal.y - start.y)
            heading = math.atan2(goal.y - start.y, goal.x - start.x) if dist > 1e-4 else start.yaw
            # Drive backwards when that needs less turning.
            back_heading = _wrap(heading + math.pi)
            turn = lambda h: abs(_wrap(h - start.yaw)) + abs(_wrap(goal.yaw - h))  # noqa: E731
            h = heading if turn(heading) <= turn(back_heading) else back_heading
            a, b = start, Pose2D(start.x, start.y, start.yaw + _wrap(h - start.yaw))
            c = Pose2D(goal.x, goal.y, b.yaw)
            d = Pose2D(goal.x, goal.y, c.yaw + _wrap(goal.yaw - c.yaw))
            for s, e in ((a, b), (b, c), (c, d)):
                t = max(_duration(math.hypot(e.x - s.x, e.y - s.y), *lin), _duration(e.yaw - s.yaw, *ang))
                if t > 1e-6:
                    segments.append((s, e, t))
        if not segments:
            m = SimMotion("base")
            m._finish(MotionStatus.SUCCEEDED, "already there")
            return self._replace("base", m)
        return self._replace("base", BaseMotion(self, segments))

    def _holonomic_speed(self, start: Pose2D, goal: Pose2D, dyaw: float) -> float:
        """Peak path speed so that the velocity in the turning robot's frame stays inside the vx/vy ellipse."""
        dx, dy = goal.x - start.x, goal.y - start.y
        if math.hypot(dx, dy) < 1e-9:
            return self._base_vmax
        direction = math.atan2(dy, dx)
        vx, vy = self._base_vmax, self._base_vlat
        worst = math.inf
        for k in range(11):
            rel = direction - (start.yaw + dyaw * k / 10.0)
            c, s = math.cos(rel), math.sin(rel)
            worst = min(worst, 1.0 / math.sqrt((c / vx) ** 2 + (s / vy) ** 2))
        return worst

    def _start_open(self, width: float | None) -> SimMotion:
        g = self._gripper_spec
        width = g.max_opening if width is None else float(width)
        if not (g.min_opening - 1e-9 <= width <= g.max_opening + 1e-9):
            return _failed("gripper", f"width {width} outside [{g.min_opening}, {g.max_opening}] m")
        released = self._grasp.release()
        if released is not None:
            self._log("released", released, "the gripper opened", by=self.acting())
        self._slip_at = None
        target = {n: v for n, v in self.robot.gripper_joint_values(width).items() if n in g.open}
        return self._start_joints("gripper", list(g.joints), [target], 1.0)

    def _start_close(self) -> SimMotion:
        return self._replace("gripper", GripperClose(self))

    # ------------------------------------------------------------------------------------------- grasping
    def _closing_axis_world(self) -> np.ndarray:
        """The grasp frame's closing axis in the world, from the measured joints and the odometry."""
        t = self.robot.frame_pose(self._grasp_frame, self.joint_positions())
        return self.odometry().matrix()[:3, :3] @ (t[:3, :3] @ self._closing_axis)

    def _after_close(self) -> GraspCheck:
        """Apply the grasp rule once the fingers have stopped; attach the object when it holds."""
        if self._grasp.holding:
            return GraspCheck(True, self._grasp.object_id, "already holding")
        check = self._grasp.check(self._closing_axis_world())
        if not check.holds:
            self._log("missed", None, check.reason)
            return check
        obj = check.object_id
        self._slip_at = None  # a slip planned for an earlier grasp that was lost does not carry over
        if self.faults is not None and self.faults.should_slip(obj):
            if self.rng.random() < 0.5:
                self._log("slipped", obj, "fault: the grasp slipped as it closed")
                self.faults.slipped(obj, "closing")
                self._slip(obj)
                return GraspCheck(False, None, "the object slipped out of the fingers")
            self._slip_at = self.time() + float(self.rng.uniform(0.5, 3.0))
        self._grasp.attach(obj)
        # The constraint now stands for the pads' contacts: the fingers stay where the object stopped them.
        self._servo.hold(self._gripper_joints)
        self._lost_contact = 0
        self._log("grasped", obj, check.reason)
        return check

    def _watch_held(self) -> None:
        """Drop the held object when it is torn away, loses a pad, or a slip fault fires."""
        obj = self._grasp.object_id
        if self._slip_at is not None and self.time() >= self._slip_at:
            self._drop()
            self._slip_at = None
            self._log("slipped", obj, "fault: the object slipped during the carry")
            self.faults.slipped(obj, "carry")
            self._slip(obj)
            return
        if self._grasp.drift() > MAX_DRIFT:
            self._drop()
            self._log("lost", obj, "the object was pulled out of the grasp")
            return
        if self._grasp.pads_touching():
            self._lost_contact = 0
            return
        self._lost_contact += 1
        if self._lost_contact >= 3:
            self._drop()
            self._log("lost", obj, "a finger pad no longer touches the object")

    def _drop(self) -> None:
        """Lose the held object with the gripper still closed: the fingers squeeze on, onto whatever is left."""
        self._grasp.release()
        g = self._gripper_spec
        closed = {n: g.closed[n] for n in g.joints}
        closed.update(g.followers(closed))
        self._servo.command(self._gripper_joints, [closed[n] for n in self._gripper_joints])

    def _slip(self, obj: int) -> None:
        """Make a slipping object slide out of the fingers (a fault): the hand loses its friction while the object
        still touches the robot, for a second at most. Only the fingers lose their grip: the object keeps its
        friction with the table it falls on (a frictionless object would skate away from the squeezing fingers)."""
        robot = self._grasp.robot_id
        if not self._hand_friction:
            for link in sorted(self._grasp.hand_links):
                self._hand_friction[link] = p.getDynamicsInfo(robot, link, physicsClientId=self.client)[1]
                p.changeDynamics(robot, link, lateralFriction=SLIP_FRICTION, physicsClientId=self.client)
        self._slipping.append((obj, self.time() + SLIP_TIME))

    def _restore_slipped(self) -> None:
        """Give the hand its friction back once no slipping object touches it, or their time is up."""
        now, robot = self.time(), self._grasp.robot_id
        self._slipping = [
            (obj, until)
            for obj, until in self._slipping
            if now < until and p.getClosestPoints(robot, obj, TOUCH_DISTANCE, physicsClientId=self.client)
        ]
        if not self._slipping:
            for link, friction in self._hand_friction.items():
                p.changeDynamics(robot, link, lateralFriction=friction, physicsClientId=self.client)
            self._hand_friction = {}

    def _log(self, event: str, obj: int | None, reason: str, by: str | None = None) -> None:
        entry = {"time": self.time(), "event": event, "object": obj, "reason": reason}
        if by is not None:
            entry["by"] = by
        self.grasp_log.append(entry)

    def held_object(self) -> int | None:
        """The pybullet id of the object held by the assisted grasp, or None (sim-only, for the referee)."""
        return self._grasp.object_id

    # -------------------------------------------------------------------------------------------- sensing
    def joint_positions(self) -> dict[str, float]:
        """Measured joint positions by name."""
        names = list(self.spawned.joints)
        q, _ = self._servo.measure(names)
        return dict(zip(names, q, strict=True))

    def joint_velocities(self) -> dict[str, float]:
        """Measured joint velocities by name (sim-only)."""
        names = list(self.spawned.joints)
        _, qd = self._servo.measure(names)
        return dict(zip(names, qd, strict=True))

    def odometry(self) -> Pose2D:
        """The base pose in the map frame."""
        return self.spawned.base_pose

    def time(self) -> float:
        """Simulated seconds from the world's clock."""
        clock = self.clock
        if hasattr(clock, "now"):
            return float(clock.now())
        return float(clock())

    def _opening(self) -> float:
        q, _ = self._servo.measure(self._gripper_spec.joints)
        return float(self.robot.gripper_opening(dict(zip(self._gripper_spec.joints, q, strict=True))))

    def _capture(self) -> CameraFrame | None:
        if self.sensor is None:
            raise RuntimeError("this SimBody was built without a sensor; pass the world's sensor to capture")
        cam_base = self.robot.frame_pose(self._cam_frame, self.joint_positions())
        cam_world = self.odometry().matrix() @ cam_base
        out = self.sensor.render(cam_world, self._intrinsics, self._near, self._far)
        if out is None:
            return None
        rgb, depth = (out[0], out[1]) if isinstance(out, tuple) else (out.rgb, out.depth)
        return CameraFrame(rgb=rgb, depth=depth, intrinsics=self._intrinsics, camera_pose=cam_base, stamp=self.time())

    # -------------------------------------------------------------------------------------------- base
    def _move_base(self, pose: Pose2D) -> None:
        """Put the base at `pose` for this step; a held object moves with the hand.

        The base is kinematic: its links jump to the new pose without a velocity, so the hold constraint alone
        would let the object lag (and a pad lose it). The held object therefore takes the same rigid motion,
        as it would in a real hand; the constraint and the fingers keep acting on it as before.
        """
        old = self.spawned.base_pose
        self.spawned.set_base_pose(pose)
        obj = self._grasp.object_id
        if obj is None:
            return
        pos, orn = p.getBasePositionAndOrientation(obj, physicsClientId=self.client)
        dyaw = pose.yaw - old.yaw
        c, s = math.cos(dyaw), math.sin(dyaw)
        x, y = pos[0] - old.x, pos[1] - old.y
        new_pos = (pose.x + c * x - s * y, pose.y + s * x + c * y, pos[2])
        half = 0.5 * dyaw
        qz, qw = math.sin(half), math.cos(half)
        ax, ay, az, aw = orn
        new_orn = (qw * ax - qz * ay, qw * ay + qz * ax, qw * az + qz * aw, qw * aw - qz * az)
        p.resetBasePositionAndOrientation(obj, new_pos, new_orn, physicsClientId=self.client)

    def _steps_clear(self, slack: float) -> int:
        """Physics steps of a base motion before a link can have used up `slack` (at least 1; 1 when another
        motion, e.g. of the arm, runs at the same time)."""
        if slack <= 0.0 or any(key != "base" for key in self._motions):
            return 1
        return max(1, int(min(slack, LOOKAHEAD) / self._travel_per_step))

    def _base_clearance_with(self, look: float = 0.0) -> tuple[float, str]:
        """Clearance slack (m) of the robot to the obstacles, and what is closest.

        The slack is the smallest (distance - margin) over the robot's links: the full margin for the base and
        torso, half of it for the arm and head, which may pass closer (a hand just above the table top).
        Every link counts: an arm sweeping into the table stops the base as its body would. Only obstacles
        whose bounding boxes come within REACH of the base are measured. A held object counts as part of the arm.
        Slack up to `look` is measured; beyond it, inf.
        """
        best, what = math.inf, ""
        arm = self._arm_links
        full = self.collision_margin
        o = self.spawned.base_pose
        lo, hi = (o.x - REACH, o.y - REACH, -1.0), (o.x + REACH, o.y + REACH, 3.0)
        near = {b for b, _ in p.getOverlappingObjects(lo, hi, physicsClientId=self.client) or ()}
        held = self._grasp.object_id
        for obs in self.obstacles:
            if obs not in near:
                continue
            for c in p.getClosestPoints(self.spawned.body_id, obs, full + look, physicsClientId=self.client):
                slack = c[8] - (0.5 * full if c[3] in arm else full)
                if slack < best:
                    best, what = slack, f"{self.spawned.link_name(c[3])} {max(c[8], 0.0):.3f} m from {self._name(obs)}"
            if held is not None:  # the held object moves with the base too
                for c in p.getClosestPoints(held, obs, 0.5 * full + look, physicsClientId=self.client):
                    if c[8] - 0.5 * full < best:
                        best, what = c[8] - 0.5 * full, f"the held object {max(c[8], 0.0):.3f} m from {self._name(obs)}"
        return best, what

    def _name(self, body: int) -> str:
        """What an obstacle is (the world's name for it), else its pybullet id."""
        return f"the {self.obstacle_names[body]}" if body in self.obstacle_names else f"obstacle {body}"

    def _base_clearance(self) -> float:
        return self._base_clearance_with()[0]
