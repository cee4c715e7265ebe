"""`Robot`: a URDF + profile pair with Pinocchio kinematics, and `load_robot(name)`.

Joint values are passed as mappings from joint name to value. A joint that is not given takes its neutral
value (0), and a coupled joint (HSR `torso_lift_joint` = 0.5 * `arm_lift_joint`) always follows its leader,
whatever value is passed for it. Poses are 4x4 homogeneous matrices in the base-footprint frame (x forward, y
left, z up).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import pathlib
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from robots.body import CameraIntrinsics, Pose2D
from robots.errors import RobotError
from robots.profile import RobotProfile, load_profile

ROBOTS_DIR = pathlib.Path(__file__).resolve().parent


def known_robots() -> list[str]:
    """Names of the robots that have a profile in this package."""
    return sorted(p.parent.name for p in ROBOTS_DIR.glob("*/profile.yaml"))


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each point (N x d): its distance from the segment a-b (d-dimensional)."""
    axis = b - a
    length2 = float(axis @ axis)
    t = np.zeros(len(points)) if length2 < 1e-12 else np.clip((points - a) @ axis / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * axis), axis=1)


@dataclasses.dataclass(frozen=True)
class ArmReach:
    """The first arm joint moves on the segment `low`-`high` with the torso; the grasp frame stays within `radius`
    of it. With more than one torso joint the segment is only an estimate (`exact_torso` False)."""

    low: np.ndarray
    high: np.ndarray
    radius: float
    exact_torso: bool

    def distance(self, points) -> np.ndarray:
        """For each point (N x 3, base frame): its distance from the nearest shoulder position."""
        return _segment_distance(np.atleast_2d(np.asarray(points, dtype=float)), self.low, self.high)

    def beyond(self, points, slack: float = 0.0, horizontal: float = 0.0) -> np.ndarray:
        """For each point (N x 3, base frame): whether it lies more than `slack` outside the bound even when the
        shoulder may also move up to `horizontal` sideways (a base move, which cannot raise or lower it). Never,
        when the torso segment is only an estimate."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.exact_torso:
            return np.zeros(len(points), dtype=bool)
        if horizontal <= 0.0:
            return self.distance(points) > self.radius + slack
        # a lower bound of the distance: the height outside the segment's span, and the horizontal distance from
        # the segment's plan view less the move, each at its own nearest point
        z0, z1 = sorted((float(self.low[2]), float(self.high[2])))
        dz = np.maximum(0.0, np.maximum(z0 - points[:, 2], points[:, 2] - z1))
        dxy = np.maximum(0.0, _segment_distance(points[:, :2], self.low[:2], self.high[:2]) - horizontal)
        return np.hypot(dxy, dz) > self.radius + slack


class Robot:
    """Kinematic model of one robot: Pinocchio model with a fixed base at the footprint, plus its profile."""

    def __init__(self, profile: RobotProfile, urdf_path: pathlib.Path) -> None:
        self.profile = profile
        self.name = profile.name
        self.urdf_path = pathlib.Path(urdf_path)
        try:
            self.model = pin.buildModelFromUrdf(str(self.urdf_path))
        except (RuntimeError, ValueError) as exc:
            raise RobotError(f"{self.urdf_path}: Pinocchio cannot load this URDF: {exc}") from None
        self.data = self.model.createData()
        model = self.model
        self.joint_names: list[str] = []
        self._index: dict[str, int] = {}
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise RobotError(
                    f"{self.urdf_path}: joint {model.names[jid]} has {joint.nq} position variables; only "
                    "revolute and prismatic joints are supported (make continuous joints revolute or fixed)"
                )
            self.joint_names.append(model.names[jid])
            self._index[model.names[jid]] = joint.idx_q
        self.lower = model.lowerPositionLimit.copy()
        self.upper = model.upperPositionLimit.copy()
        self.neutral = pin.neutral(model)
        self._check_profile()
        p = profile
        self._couplings = [
            (self._index[c.joint], self._index[c.leader], c.multiplier, c.offset) for c in p.coupled_joints
        ]
        self.followers = {c.joint for c in p.coupled_joints}
        self.group_joints: list[str] = [*p.planning_groups.torso, *p.planning_groups.arm]
        self._grip_open = np.array(p.gripper.open)
        self._grip_closed = np.array(p.gripper.closed)

    # -- validation against the URDF -------------------------------------------------------------------------
    def _check_profile(self) -> None:
        p = self.profile
        frames = {f.name for f in self.model.frames}

        def joint(loc: tuple, name: str) -> None:
            if name not in self._index:
                raise p.error(
                    loc,
                    f"{name!r} is not a movable joint of {self.urdf_path.name} "
                    f"(movable joints: {', '.join(self.joint_names)})",
                )

        def frame(loc: tuple, name: str) -> None:
            if name not in frames:
                raise p.error(loc, f"{name!r} is not a link or frame of {self.urdf_path.name}")

        for group in ("torso", "arm"):
            for i, name in enumerate(getattr(p.planning_groups, group)):
                joint(("planning_groups", group, i), name)
        for i, c in enumerate(p.coupled_joints):
            joint(("coupled_joints", i, "joint"), c.joint)
            joint(("coupled_joints", i, "leader"), c.leader)
            if c.joint in p.planning_groups.torso or c.joint in p.planning_groups.arm:
                raise p.error(
                    ("coupled_joints", i, "joint"),
                    f"{c.joint} follows {c.leader}; it cannot also be in a planning group",
                )
        frame(("base", "frame"), p.base.frame)
        frame(("tool_frame",), p.tool_frame)
        frame(("grasp_frame",), p.grasp_frame)
        frame(("camera", "frame"), p.camera.frame)
        joint(("head", "pan_joint"), p.head.pan_joint)
        joint(("head", "tilt_joint"), p.head.tilt_joint)
        for i, name in enumerate(p.gripper.joints):
            joint(("gripper", "joints", i), name)
            lo, hi = self.limits(name)
            for key in ("open", "closed"):
                value = getattr(p.gripper, key)[i]
                if not lo - 1e-9 <= value <= hi + 1e-9:
                    raise p.error(("gripper", key, i), f"{value} is outside the limits [{lo}, {hi}] of {name}")
        for i, name in enumerate(p.gripper.finger_pad_links):
            frame(("gripper", "finger_pad_links", i), name)
        for pose, values in p.named_poses.items():
            for name, value in values.items():
                joint(("named_poses", pose, name), name)
                lo, hi = self.limits(name)
                if not lo - 1e-9 <= value <= hi + 1e-9:
                    raise p.error(("named_poses", pose, name), f"{value} is outside the limits [{lo}, {hi}]")
        for name in p.velocity_limits:
            joint(("velocity_limits", name), name)
        needed = [
            *p.planning_groups.torso,
            *p.planning_groups.arm,
            p.head.pan_joint,
            p.head.tilt_joint,
            *p.gripper.joints,
            *(c.joint for c in p.coupled_joints),
        ]
        missing = [n for n in needed if n not in p.velocity_limits]
        if missing:
            raise p.error(("velocity_limits",), f"add a velocity limit for {', '.join(missing)}")

    # -- joint vectors ---------------------------------------------------------------------------------------
    def limits(self, joint: str) -> tuple[float, float]:
        """(lower, upper) position limits of a joint."""
        i = self.index(joint)
        return float(self.lower[i]), float(self.upper[i])

    def index(self, joint: str) -> int:
        """Position of `joint` in the Pinocchio configuration vector."""
        try:
            return self._index[joint]
        except KeyError:
            raise RobotError(
                f"{self.name} has no joint {joint!r}; its joints are: {', '.join(self.joint_names)}"
            ) from None

    def q_vector(self, q: Mapping[str, float] | None = None) -> np.ndarray:
        """Full configuration vector from a name->value mapping (missing: neutral; couplings applied)."""
        vec = self.neutral.copy()
        if q:
            index = self._index
            for name, value in q.items():
                i = index.get(name)
                if i is None:
                    raise RobotError(
                        f"{self.name} has no joint {name!r}; its joints are: {', '.join(self.joint_names)}"
                    )
                vec[i] = value
        self.apply_couplings(vec)
        return vec

    def apply_couplings(self, vec: np.ndarray) -> np.ndarray:
        """Set every coupled joint of `vec` from its leader (in place) and return `vec`."""
        for follower, leader, mult, offset in self._couplings:
            vec[follower] = mult * vec[leader] + offset
        return vec

    def q_dict(self, vec: np.ndarray, joints: Sequence[str] | None = None) -> dict[str, float]:
        """Name->value mapping of `joints` (all movable joints when None) from a configuration vector."""
        names = self.joint_names if joints is None else joints
        return {n: float(vec[self._index[n]]) for n in names}

    def within_limits(self, q: Mapping[str, float], tol: float = 1e-9) -> bool:
        """True when every given joint is inside its limits."""
        return all(self.lower[self.index(n)] - tol <= v <= self.upper[self.index(n)] + tol for n, v in q.items())

    # -- kinematics ------------------------------------------------------------------------------------------
    def frame_id(self, frame: str) -> int:
        """Pinocchio frame id of a link or frame name."""
        fid = self.model.getFrameId(frame)
        if fid >= self.model.nframes:
            raise RobotError(
                f"{self.name} has no frame {frame!r}; e.g. {self.profile.tool_frame}, "
                f"{self.profile.grasp_frame}, {self.profile.camera.frame}"
            )
        return fid

    def frame_pose(self, frame: str, q: Mapping[str, float] | None = None) -> np.ndarray:
        """4x4 pose of `frame` in the base-footprint frame at joint values `q`."""
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, self.q_vector(q))
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def frame_poses(self, frames: Sequence[str], q: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """Poses of several frames at once (one forward-kinematics pass)."""
        ids = [self.frame_id(f) for f in frames]
        pin.forwardKinematics(self.model, self.data, self.q_vector(q))
        return {
            f: pin.updateFramePlacement(self.model, self.data, i).homogeneous.copy()
            for f, i in zip(frames, ids, strict=True)
        }

    def camera_pose(self, q: Mapping[str, float] | None = None) -> np.ndarray:
        """Pose of the camera's optical frame (z forward, x right, y down) in the base frame."""
        return self.frame_pose(self.profile.camera.frame, q)

    def camera_intrinsics(self) -> CameraIntrinsics:
        """Pinhole intrinsics of the head camera."""
        return self.profile.camera.intrinsics()

    # -- profile helpers -------------------------------------------------------------------------------------
    def named_pose(self, name: str) -> dict[str, float]:
        """Joint values of a named pose (home, carry, look_at_table, ...), coupled joints included."""
        poses = self.profile.named_poses
        if name not in poses:
            raise RobotError(f"{self.name} has no named pose {name!r}; known poses: {', '.join(sorted(poses))}")
        values = dict(poses[name])
        vec = self.q_vector(values)
        for c in self.profile.coupled_joints:
            if c.leader in values:
                values[c.joint] = float(vec[self._index[c.joint]])
        return values

    def grasp_rotation(self, approach: Sequence[float], closing: Sequence[float]) -> np.ndarray:
        """Rotation (3x3, base frame) of the grasp frame whose approach axis points along `approach` and whose
        finger-closing axis lies along `closing` (its component orthogonal to `approach` is used)."""
        a = np.asarray(approach, dtype=float)
        c = np.asarray(closing, dtype=float)
        na = np.linalg.norm(a)
        if na < 1e-9:
            raise RobotError("grasp_rotation: the approach vector is zero")
        a = a / na
        c = c - np.dot(c, a) * a
        nc = np.linalg.norm(c)
        if nc < 1e-6:
            raise RobotError("grasp_rotation: the closing vector is parallel to the approach vector")
        c = c / nc
        al = np.asarray(self.profile.grasp_approach_axis, dtype=float)
        cl = np.asarray(self.profile.grasp_closing_axis, dtype=float)
        world = np.column_stack([a, c, np.cross(a, c)])
        local = np.column_stack([al, cl, np.cross(al, cl)])
        return world @ local.T

    def gripper_joint_values(self, opening: float | None = None) -> dict[str, float]:
        """Gripper joint values giving a pad-to-pad `opening` in metres (None: fully open), clipped to
        range."""
        g = self.profile.gripper
        width = g.max_opening if opening is None else float(opening)
        s = float(np.clip((width - g.min_opening) / (g.max_opening - g.min_opening), 0.0, 1.0))
        values = self._grip_closed + s * (self._grip_open - self._grip_closed)
        return {n: float(v) for n, v in zip(g.joints, values, strict=True)}

    def gripper_opening(self, q: Mapping[str, float]) -> float:
        """Pad-to-pad opening (m) for the gripper joint values in `q` (mean over the gripper joints)."""
        g = self.profile.gripper
        span = self._grip_open - self._grip_closed
        values = np.array([q.get(n, c) for n, c in zip(g.joints, g.closed, strict=True)], dtype=float)
        s = float(np.mean((values - self._grip_closed) / span))
        return g.min_opening + s * (g.max_opening - g.min_opening)

    @functools.cached_property
    def arm_reach(self) -> ArmReach:
        """A bound on where the grasp frame can be: within `radius` of the first arm joint, wherever the torso
        puts that joint (base frame). No IK solution lies outside it; many points inside have none."""
        model = self.model
        shoulder = model.getJointId(self.profile.planning_groups.arm[0])
        grasp = model.frames[self.frame_id(self.profile.grasp_frame)]
        radius = float(np.linalg.norm(grasp.placement.translation))
        jid = grasp.parentJoint
        while jid != shoulder:
            if jid == 0:
                raise RobotError(f"{self.name}: the grasp frame does not hang below {model.names[shoulder]}")
            radius += float(np.linalg.norm(model.jointPlacements[jid].translation))
            parent = model.parents[jid]
            if parent != shoulder and "Prismatic" in model.joints[parent].shortname():
                radius += float(self.upper[model.joints[parent].idx_q] - self.lower[model.joints[parent].idx_q])
            jid = parent
        torso = list(self.profile.planning_groups.torso)
        ends = []
        for at_upper in (False, True):
            q = {j: self.limits(j)[1] if at_upper else self.limits(j)[0] for j in torso}
            pin.forwardKinematics(model, self.data, self.q_vector(q))
            ends.append(self.data.oMi[shoulder].translation.copy())
        return ArmReach(ends[0], ends[1], radius, exact_torso=len(torso) <= 1)

    # -- inverse kinematics ----------------------------------------------------------------------------------
    def solve_ik(
        self,
        target,
        frame: str | None = None,
        seed: Mapping[str, float] | None = None,
        base: str = "fixed",
        free_axis: Sequence[float] | None = None,
        base_seed: Pose2D | None = None,
        **options,
    ):
        """Joint values that put `frame` (default: the grasp frame) at `target` (4x4, base frame).

        See `robots.ik.solve` for the options (joints, tolerances, restarts, base bounds).
        """
        from robots.ik import solve

        return solve(
            self,
            target,
            frame=frame,
            seed=seed,
            base=base,
            free_axis=free_axis,
            base_seed=base_seed,
            **options,
        )

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, urdf={str(self.urdf_path)!r}, dof={self.model.nq})"


def _resolve_urdf(profile: RobotProfile) -> pathlib.Path:
    if profile.urdf is not None:
        path = (profile.path.parent if profile.path else ROBOTS_DIR) / profile.urdf
        if not path.is_file():
            raise profile.error(("urdf",), f"file {path} does not exist")
        return path
    module_name, _, func_name = profile.urdf_builder.partition(":")
    try:
        builder = getattr(importlib.import_module(module_name), func_name)
    except (ImportError, AttributeError) as exc:
        raise profile.error(("urdf_builder",), f"cannot import {profile.urdf_builder!r}: {exc}") from None
    return pathlib.Path(builder())


@functools.cache
def _load_cached(name: str) -> Robot:
    profile = load_profile(ROBOTS_DIR / name / "profile.yaml")
    if profile.name != name:
        raise profile.error(("name",), f"the profile in robots/{name}/ must be named {name!r}")
    return Robot(profile, _resolve_urdf(profile))


def load_robot(name: str) -> Robot:
    """The robot called `name` (hsr, justina, tiago). Raises RobotError for an unknown name or a bad profile.

    Robots are cached per process, so repeated calls are cheap and share one instance; a Robot's methods keep
    no state between calls apart from a Pinocchio data buffer, so sharing is safe within one thread.
    """
    known = known_robots()
    if not isinstance(name, str) or name not in known:
        raise RobotError(f"unknown robot {name!r}; known robots: {', '.join(known)}")
    return _load_cached(name)


def load_robot_from_profile(path: pathlib.Path | str) -> Robot:
    """A robot from any profile file (e.g. a team's own robot outside this package)."""
    profile = load_profile(path)
    return Robot(profile, _resolve_urdf(profile))
