"""A small fake robot body for the skill tests: motions that take a few polls (moving the body a step each time),
stop where they are when cancelled, fail part of the way when told to (or finish only when told); a scripted
camera, and injected perception results. Deterministic, no physics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from executive.clock import SimClock
from executive.skill import SkillContext
from robots.body import ArenaMap, CameraFrame, CameraIntrinsics, MotionStatus, Pose2D, Region
from skills.perception.objects import PRIORITY, ObjectInfo


class FakeMotion:
    """A motion handle that takes time: each poll of `status` moves the body one step of the way, for `ticks`
    polls that report RUNNING, and the next one arrives (SUCCEEDED). `ticks=None`: it runs, without moving, until
    the test calls succeed() or fail(). `cancel()` stops it where it is: the body does not move again. A motion
    told to fail at poll `fail_at` reports FAILED there, with `fail_message`, the body left part of the way."""

    def __init__(
        self,
        kind: str,
        command: dict,
        ticks: int | None = 1,
        move=None,
        fail_at: int | None = None,
        fail_message: str = "blocked",
    ) -> None:
        self.kind = kind
        self.command = command
        self._status = MotionStatus.RUNNING
        self._message = ""
        self._ticks = ticks
        self._move = move  # move(fraction): put the body `fraction` of the way from where it started to the goal
        self._fail_at = fail_at
        self._fail_message = fail_message
        self.polls = 0
        self.fraction = 0.0  # how far it got
        self.cancelled = False

    @property
    def status(self) -> MotionStatus:
        if self._status is MotionStatus.RUNNING and self._ticks is not None:
            self.polls += 1
            if self._fail_at is not None and self.polls >= self._fail_at:
                self.fail(self._fail_message)
            elif self.polls > self._ticks:
                self.succeed()
            else:
                self._go(self.polls / (self._ticks + 1))
        return self._status

    @property
    def message(self) -> str:
        return self._message

    def _go(self, fraction: float) -> None:
        self.fraction = fraction
        if self._move is not None:
            self._move(fraction)

    def succeed(self) -> None:
        if self._status is MotionStatus.RUNNING:
            self._go(1.0)
            self._status = MotionStatus.SUCCEEDED

    def fail(self, message: str = "blocked") -> None:
        if self._status is MotionStatus.RUNNING:
            self._status, self._message = MotionStatus.FAILED, message

    def cancel(self) -> None:
        if self._status is MotionStatus.RUNNING:
            self.cancelled = True
            self._status, self._message = MotionStatus.CANCELLED, "cancelled"


def _lerp(a: float, b: float, f: float) -> float:
    return b if f >= 1.0 else a + (b - a) * f


class _Part:
    def __init__(self, body: FakeBody) -> None:
        self.b = body


class _Base(_Part):
    def move_to(self, goal: Pose2D) -> FakeMotion:
        return self.b._motion("base", {"goal": goal}, self._drive(goal))

    def move_relative(self, dx: float, dy: float, dyaw: float) -> FakeMotion:
        o = self.b.pose
        x, y = o.transform_point([dx, dy, 0.0])[:2]
        goal = Pose2D(float(x), float(y), o.yaw + dyaw)
        return self.b._motion("base", {"goal": goal, "relative": (dx, dy, dyaw)}, self._drive(goal))

    def _drive(self, goal: Pose2D):
        start = self.b.pose
        turn = math.remainder(goal.yaw - start.yaw, math.tau)

        def move(f: float) -> None:
            if f >= 1.0:
                self.b.pose = goal
            else:
                self.b.pose = Pose2D(_lerp(start.x, goal.x, f), _lerp(start.y, goal.y, f), start.yaw + turn * f)

        return move


class _Head(_Part):
    def look(self, pan: float, tilt: float) -> FakeMotion:
        prof = self.b.robot.profile.head
        goal = {prof.pan_joint: pan, prof.tilt_joint: tilt}
        return self.b._motion("head", goal, self.b._joint_path([goal]))


class _Arm(_Part):
    def follow(self, waypoints, speed_scale: float = 1.0) -> FakeMotion:
        wps = [dict(w) for w in waypoints]
        return self.b._motion("arm", {"waypoints": wps, "speed_scale": speed_scale}, self.b._joint_path(wps))


class _Gripper(_Part):
    def open(self, width: float | None = None) -> FakeMotion:
        w = self.b.robot.profile.gripper.max_opening if width is None else width
        return self.b._motion("gripper", {"open": w}, self._to(w))

    def close(self) -> FakeMotion:
        return self.b._motion("gripper", {"close": True}, self._to(self.b.close_to))

    def _to(self, width: float):
        start = self.b.width

        def move(f: float) -> None:
            self.b.width = _lerp(start, width, f)

        return move

    def opening(self) -> float:
        return self.b.width


class _Camera(_Part):
    def capture(self):
        if self.b.dropped > 0:
            self.b.dropped -= 1
            return None
        k = CameraIntrinsics.from_fov(64, 48, 1.0)
        self.b.captures += 1
        return CameraFrame(
            np.zeros((48, 64, 3), np.uint8), np.full((48, 64), np.nan, np.float32), k, np.eye(4), self.b.clock.now()
        )


class FakeBody:
    """Implements robots.Body for tests. `motions` lists every command in order; `auto_ticks` sets how many
    polls a new motion runs (moving the body a step each time) before it succeeds (None: never, the test calls
    succeed()); `fail_next(kind)` makes the next motion of that kind fail part of the way."""

    def __init__(self, robot, clock: SimClock, pose: Pose2D | None = None, auto_ticks: int | None = 3):
        self.robot = robot
        self.clock = clock
        self.pose = pose if pose is not None else Pose2D(0.0, 0.0, 0.0)
        self.joints = {n: 0.0 for n in robot.joint_names}
        self.joints.update({k: v for k, v in robot.named_pose("home").items() if k in self.joints})
        self.width = robot.profile.gripper.max_opening
        self.close_to = 0.03  # what the gripper closes to (an object between the fingers)
        self.auto_ticks = auto_ticks
        self.motions: list[FakeMotion] = []
        self.dropped = 0
        self.captures = 0
        self.base, self.head, self.arm = _Base(self), _Head(self), _Arm(self)
        self.gripper, self.camera = _Gripper(self), _Camera(self)

        self._failures: dict[str, list[tuple[int | None, str]]] = {}

    def fail_next(self, kind: str, message: str = "blocked", at_poll: int | None = None) -> None:
        """The next motion of `kind` (base, head, arm, gripper) fails at poll `at_poll` (default: half-way)."""
        self._failures.setdefault(kind, []).append((at_poll, message))

    def _motion(self, kind: str, command: dict, move) -> FakeMotion:
        fail_at, message = None, "blocked"
        if self._failures.get(kind):
            fail_at, message = self._failures[kind].pop(0)
            if fail_at is None:
                fail_at = max(1, ((self.auto_ticks or 0) + 1) // 2)
        m = FakeMotion(kind, command, self.auto_ticks, move, fail_at, message)
        self.motions.append(m)
        return m

    def _joint_path(self, waypoints: list[dict]):
        """move(fraction) through `waypoints` in turn from the joints as they are now, coupled joints following
        their leaders by the robot model's own rule."""
        start = dict(self.joints)
        points = [start]
        for w in waypoints:
            points.append({**points[-1], **{k: float(v) for k, v in w.items()}})
        names = [n for n in self.robot.joint_names if n in self.joints]

        def move(f: float) -> None:
            if len(points) == 1:
                return
            x = min(max(f, 0.0), 1.0) * (len(points) - 1)
            i = min(int(x), len(points) - 2)
            a, b = points[i], points[i + 1]
            t = x - i
            q = {n: (b[n] if f >= 1.0 else a[n] + (b[n] - a[n]) * t) for n in a}
            coupled = self.robot.q_dict(self.robot.q_vector({n: q[n] for n in names}), names)
            self.joints.update({n: coupled[n] for n in names})

        return move

    def of_kind(self, kind: str) -> list[FakeMotion]:
        return [m for m in self.motions if m.kind == kind]

    def joint_positions(self) -> dict[str, float]:
        return dict(self.joints)

    def odometry(self) -> Pose2D:
        return self.pose

    def time(self) -> float:
        return self.clock.now()


@dataclass
class ScriptedPerception:
    """Stands in for skills.perception.Perception: `detect` returns the next scripted list (base frame)."""

    script: list[list[ObjectInfo]] = field(default_factory=list)
    calls: int = 0
    annotated: list[list[ObjectInfo]] = field(default_factory=list)  # what each annotate() call was given

    def detect(self, frame) -> list[ObjectInfo]:
        self.calls += 1
        if not self.script:
            return []
        return self.script.pop(0) if len(self.script) > 1 else list(self.script[0])

    def annotate(self, frame, objects):
        self.annotated.append(list(objects))
        return frame.rgb


def make_info(cls: str, colour: str, xyz, size=(0.07, 0.07, 0.1), axis=(1.0, 0.0), confidence: float = 0.9):
    """An ObjectInfo at base-frame `xyz` (centroid) with a box `size` and principal axis `axis`."""
    c = np.asarray(xyz, dtype=float)
    e = np.array([axis[0], axis[1], 0.0]) / math.hypot(*axis)
    e2 = np.array([-e[1], e[0], 0.0])
    half = np.asarray(size[:2]) / 2.0
    nearest = c.copy()
    nearest[0] -= half[0]
    return ObjectInfo(
        object_class=cls,
        colour=colour,
        centroid=c,
        center_point=c.copy(),
        nearest_point=nearest,
        eigenvalues=np.array([0.01, 0.005, 0.001]),
        eigenvectors=np.column_stack([e, e2, [0.0, 0.0, 1.0]]),
        size=np.asarray(size, dtype=float),
        height=float(size[2]),
        bbox=(10, 10, 8, 8),
        centroid_px=(14.0, 14.0),
        pixel_area=64,
        metric_area=0.004,
        point_count=50,
        roll=0.0,
        pitch=0.0,
        yaw=0.0,
        priority=PRIORITY[cls],
        confidence=confidence,
    )


def make_arena(table_height: float = 0.72) -> ArenaMap:
    """A table 1.2 x 0.8 m centred at (1.0, 0), long side along y; the robot's place faces it from x = 0.3."""
    return ArenaMap(
        places={
            "table": Pose2D(0.25, 0.0, 0.0),
            "dishwasher": Pose2D(0.0, -1.5, -math.pi / 2),
            "exit": Pose2D(-2.0, 0.0, math.pi),
        },
        table_height=table_height,
        table_center=(1.0, 0.0),
        table_size=(0.8, 1.2),
        table_yaw=0.0,
        placing_regions={
            "rack": Region(center=(0.0, -2.1, 0.45), size=(0.4, 0.4, 0.15)),
            "basket": Region(center=(0.15, -2.05, 0.45), size=(0.12, 0.12, 0.12)),
        },
    )


def make_context(
    robot,
    pose: Pose2D | None = None,
    auto_ticks: int | None = 3,
    perception: ScriptedPerception | None = None,
    arena: ArenaMap | None = None,
) -> SkillContext:
    """A SkillContext with a FakeBody (at `pose`, default the fake table place), a SimClock, the fake arena and
    (optionally) scripted perception."""
    pose = pose if pose is not None else Pose2D(0.25, 0.0, 0.0)
    clock = SimClock()
    body = FakeBody(robot, clock, pose, auto_ticks)
    ctx = SkillContext(body=body, clock=clock, robot=robot, arena=arena or make_arena())
    if perception is not None:
        ctx.shared["perception_models"] = dict.fromkeys(
            {"synthetic", ctx.robot.profile.camera.perception_model}, perception
        )
    return ctx


def tick_until_done(behaviour, ctx: SkillContext, max_ticks: int = 500, dt: float = 0.1):
    """Tick a behaviour (or tree root) until it leaves RUNNING, advancing the clock; returns its status."""
    from py_trees.common import Status

    for _ in range(max_ticks):
        behaviour.tick_once()
        if behaviour.status != Status.RUNNING:
            return behaviour.status
        ctx.clock.advance(dt)
    return behaviour.status


def setup_all(root, ctx: SkillContext) -> None:
    """setup(context=ctx) on a behaviour and everything below it."""
    for node in root.iterate():
        node.setup(context=ctx)


def bb_set(key: str, value) -> None:
    """Put a value on the blackboard as an earlier node would have."""
    import py_trees

    py_trees.blackboard.Blackboard.set(key, value)


def bb_get(key: str):
    """A value from the blackboard."""
    import py_trees

    return py_trees.blackboard.Blackboard.get(key)
