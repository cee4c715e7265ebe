"""Robot profiles (`robots/<name>/profile.yaml`): what the skills and the world need to know beyond the URDF.

A profile is validated by pydantic on load. Every error names the file, the line and the field to change, e.g.
`robots/hsr/profile.yaml:12: camera.width: Input should be greater than 0`.
"""

from __future__ import annotations

import math
import pathlib
from typing import Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from robots.body import CameraIntrinsics
from robots.errors import RobotError

REQUIRED_POSES = ("home", "carry", "look_at_table")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BaseSpec(_Strict):
    """The mobile base: kind and limits. The base frame is the footprint on the floor (x forward, z up)."""

    type: Literal["holonomic", "differential"]
    frame: str
    max_linear_velocity: float = Field(gt=0, description="forward speed, m/s")
    max_lateral_velocity: float = Field(0.0, ge=0, description="sideways speed, m/s (holonomic only)")
    max_angular_velocity: float = Field(gt=0, description="yaw rate, rad/s")
    max_linear_acceleration: float = Field(0.5, gt=0, description="m/s^2")
    max_angular_acceleration: float = Field(1.5, gt=0, description="rad/s^2")
    footprint_radius: float = Field(gt=0, description="radius of a circle around the base, m")

    @model_validator(mode="after")
    def _lateral(self) -> BaseSpec:
        if self.type == "differential" and self.max_lateral_velocity != 0:
            raise ValueError("a differential base cannot move sideways: set max_lateral_velocity to 0")
        if self.type == "holonomic" and self.max_lateral_velocity == 0:
            raise ValueError("a holonomic base needs max_lateral_velocity > 0")
        return self


class PlanningGroups(_Strict):
    """Joints that IK moves: the torso (lift) joints, then the arm joints, in chain order."""

    torso: list[str] = Field(default_factory=list)
    arm: list[str] = Field(min_length=1)


class CoupledJoint(_Strict):
    """`joint` = `multiplier` * `leader` + `offset` (e.g. HSR torso_lift = 0.5 * arm_lift)."""

    joint: str
    leader: str
    multiplier: float = 1.0
    offset: float = 0.0


class CameraSpec(_Strict):
    """The head RGB-D camera; `frame` is an optical frame (z forward, x right, y down)."""

    frame: str
    sensor: str
    width: int = Field(gt=0)
    height: int = Field(gt=0)
    horizontal_fov: float = Field(gt=0, lt=math.pi, description="radians")
    near: float = Field(gt=0, description="render clip plane, m")
    far: float = Field(gt=0, description="render clip plane, m")
    depth_range: tuple[float, float] | None = Field(None, description="valid depth readings [min, max], m")
    rate: float = Field(30.0, gt=0, description="frames per second")
    perception_model: str = Field(
        "synthetic", description="the perception model trained for this camera (a skills/perception/models name)"
    )

    @model_validator(mode="after")
    def _planes(self) -> CameraSpec:
        if self.far <= self.near:
            raise ValueError("far must be larger than near")
        if self.depth_range is not None and not 0 < self.depth_range[0] < self.depth_range[1]:
            raise ValueError("depth_range must be [min, max] with 0 < min < max")
        return self

    def intrinsics(self) -> CameraIntrinsics:
        """Square-pixel pinhole intrinsics of this camera."""
        return CameraIntrinsics.from_fov(self.width, self.height, self.horizontal_fov)

    @property
    def vertical_fov(self) -> float:
        """Vertical field of view (radians) for square pixels."""
        return 2.0 * math.atan(math.tan(self.horizontal_fov / 2.0) * self.height / self.width)


class HeadSpec(_Strict):
    pan_joint: str
    tilt_joint: str


class GripperSpec(_Strict):
    """A one-DOF gripper: every joint in `joints` moves linearly from its `closed` to its `open` value.

    The opening (distance between the finger pads' inner faces) goes linearly from `min_opening` (closed) to
    `max_opening` (open). `finger_pad_links` are the two links whose contacts decide a grasp.
    """

    joints: list[str] = Field(min_length=1)
    open: list[float]
    closed: list[float]
    min_opening: float = Field(ge=0)
    max_opening: float = Field(gt=0)
    finger_pad_links: list[str] = Field(min_length=2, max_length=2)
    max_effort: float = Field(20.0, gt=0, description="closing force (N) or torque (Nm) per joint")
    velocity: float = Field(0.05, gt=0, description="joint speed while opening/closing")

    @model_validator(mode="after")
    def _lengths(self) -> GripperSpec:
        if not len(self.open) == len(self.closed) == len(self.joints):
            raise ValueError("open, closed and joints must have the same length")
        if self.max_opening <= self.min_opening:
            raise ValueError("max_opening must be larger than min_opening")
        return self


class RobotProfile(_Strict):
    """Everything about a robot that is not in its URDF."""

    name: str
    description: str = ""
    urdf: str | None = Field(None, description="URDF file, relative to the profile")
    urdf_builder: str | None = Field(None, description="'module:function' returning the URDF path")
    ik_seeds: str | None = Field(None, description="'module:function'(robot, frame) -> closed-form IK seeder")
    strategy: Literal["direct", "tray"] = Field(
        "direct",
        description="where the team places with this robot when the tree leaves it to the profile: the racks and "
        "basket (direct) or the tray",
    )
    grasp_geometry: dict[str, float] = Field(
        default_factory=dict,
        description="this hand's class-specific grasp numbers (fields of skills.grasping.GraspGeometry, e.g. "
        "glass_pitch) in place of the defaults; a tree that sets one keeps its own",
    )
    base: BaseSpec
    planning_groups: PlanningGroups
    coupled_joints: list[CoupledJoint] = Field(default_factory=list)
    tool_frame: str
    grasp_frame: str
    grasp_approach_axis: tuple[float, float, float]
    grasp_closing_axis: tuple[float, float, float]
    camera: CameraSpec
    head: HeadSpec
    gripper: GripperSpec
    named_poses: dict[str, dict[str, float]]
    velocity_limits: dict[str, float]

    _path: pathlib.Path | None = PrivateAttr(None)
    _lines: dict[tuple, int] = PrivateAttr(default_factory=dict)

    @field_validator("grasp_approach_axis", "grasp_closing_axis")
    @classmethod
    def _unit(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if abs(float(np.linalg.norm(v)) - 1.0) > 1e-6:
            raise ValueError(f"must be a unit vector (its norm is {np.linalg.norm(v):.4f})")
        return v

    @field_validator("velocity_limits")
    @classmethod
    def _positive(cls, v: dict[str, float]) -> dict[str, float]:
        for name, value in v.items():
            if not value > 0:
                raise ValueError(f"the velocity limit of {name} must be > 0 (it is {value})")
        return v

    @model_validator(mode="after")
    def _whole(self) -> RobotProfile:
        if (self.urdf is None) == (self.urdf_builder is None):
            raise ValueError("give exactly one of urdf (a file) or urdf_builder ('module:function')")
        if abs(float(np.dot(self.grasp_approach_axis, self.grasp_closing_axis))) > 1e-6:
            raise ValueError("grasp_approach_axis and grasp_closing_axis must be orthogonal")
        missing = [p for p in REQUIRED_POSES if p not in self.named_poses]
        if missing:
            raise ValueError(f"named_poses lacks {', '.join(missing)} (required: {', '.join(REQUIRED_POSES)})")
        return self

    # -- where things are in the file ------------------------------------------------------------------------
    @property
    def path(self) -> pathlib.Path | None:
        """The YAML file this profile came from (None when built in code)."""
        return self._path

    def where(self, *loc) -> str:
        """'file:line' of the deepest existing key along `loc` (for error messages)."""
        name = str(self._path) if self._path else "<profile>"
        loc = tuple(loc)
        while loc and loc not in self._lines:
            loc = loc[:-1]
        line = self._lines.get(loc, 1)
        return f"{name}:{line}"

    def error(self, loc: tuple, message: str) -> RobotError:
        """A RobotError pointing at field `loc` of this profile."""
        return RobotError(f"{self.where(*loc)}: {_dotted(loc)}: {message}")


def _dotted(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "<top level>"


def _line_map(node, path=(), out=None) -> dict[tuple, int]:
    """Map every key path of a composed YAML node tree to its 1-based line."""
    if out is None:
        out = {(): node.start_mark.line + 1}
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            sub = (*path, key.value)
            out[sub] = key.start_mark.line + 1
            _line_map(value, sub, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            sub = (*path, i)
            out[sub] = item.start_mark.line + 1
            _line_map(item, sub, out)
    return out


def parse_profile(text: str, path: pathlib.Path | str = "<profile>") -> RobotProfile:
    """Validate profile YAML `text`; `path` is only used in error messages."""
    path = pathlib.Path(path)
    try:
        node = yaml.compose(text)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 1
        where = ""
        if exc.context and exc.context_mark is not None and exc.context_mark.line + 1 != line:
            where = f" ({exc.context} started at line {exc.context_mark.line + 1})"
        raise RobotError(f"{path}:{line}: not valid YAML: {exc.problem or exc}{where}") from None
    if not isinstance(data, dict):
        raise RobotError(f"{path}:1: a profile must be a mapping of fields (name, base, camera, ...)")
    lines = _line_map(node) if node is not None else {}
    try:
        profile = RobotProfile.model_validate(data)
    except ValidationError as exc:
        messages = []
        for err in exc.errors():
            loc = tuple(err["loc"])
            probe = loc
            while probe and probe not in lines:
                probe = probe[:-1]
            line = lines.get(probe, 1)
            what = err["msg"].removeprefix("Value error, ")
            if err["type"] == "extra_forbidden":
                what = "unknown field (remove it or check its spelling)"
            messages.append(f"{path}:{line}: {_dotted(loc)}: {what}")
        raise RobotError("invalid robot profile:\n  " + "\n  ".join(messages)) from None
    profile._path = path
    profile._lines = lines
    return profile


def load_profile(path: pathlib.Path | str) -> RobotProfile:
    """Read and validate a profile file."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise RobotError(f"cannot read robot profile {path}: {exc.strerror}") from None
    return parse_profile(text, path)
