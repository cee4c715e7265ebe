"""Scenario files: what the arena holds for one kind of trial, validated, and seeded random layouts.

A scenario is YAML (see `world/scenarios/pgdc2018.yaml` for every field with comments). Errors name the file,
line and column and say what to change, e.g.::

    hard.yaml:14:9: objects.2.kind: Input should be 'plate', 'bowl', 'glass', 'cup', 'spoon', 'fork' or 'knife'

Frames: the map frame has z up. The table frame has its origin at the centre of the table top, x pointing from
the table's front side (where the robot stands) to its back, y to the left as seen from the front. Explicit
object poses are in the table frame; yaw angles in the files are in degrees.

Layouts: objects without a pose are placed at random, seeded, so that (1) no two footprints come closer than
`layout.min_gap` (objects declared `touching` another are put within `layout.touching_gap` of it), (2) each
footprint is on the table with `table.edge_margin` to spare, and (3) each object's centre is within
`table.reach_depth` (one value or one per class) of a side of the table listed in `table.access_sides`. The same
seed gives the same layout.
"""

from __future__ import annotations

import contextlib
import difflib
import math
import re
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from executive.errors import Diagnostic
from executive.source import Y, decode_text, file_problem, parse_yaml, read_bytes
from world import tableware
from world.faults import FaultsSpec
from world.geometry import Footprint, rect_polygon, transform_polygon
from world.sensor import PRESETS, NoiseParams, disabled, preset_for_sensor

SCENARIO_DIR = Path(__file__).parent / "scenarios"
DEFAULT_SCENARIO = SCENARIO_DIR / "pgdc2018.yaml"

M = TypeVar("M", bound=BaseModel)


class ScenarioError(ValueError):
    """A scenario (or faults) file is invalid; the message names file:line:column and what to change."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


Colour = Union[str, tuple[float, float, float]]  # noqa: UP007 - pydantic reads it at run time


def _check_colour(v: Colour) -> Colour:
    try:
        tableware.resolve_colour(v)
    except (KeyError, ValueError) as exc:
        raise ValueError(str(exc).strip("'\"")) from None
    return v


class PoseSpec(_Strict):
    """A planar pose: x, y in metres, yaw in degrees. Also accepted as [x, y, yaw_deg]."""

    x: float
    y: float
    yaw_deg: float = 0.0

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, v: Any) -> Any:
        if isinstance(v, list | tuple):
            if len(v) not in (2, 3):
                raise ValueError("a pose is [x, y] or [x, y, yaw_deg]")
            return {"x": v[0], "y": v[1], "yaw_deg": v[2] if len(v) == 3 else 0.0}
        return v

    @property
    def yaw(self) -> float:
        return math.radians(self.yaw_deg)


Side = Literal["front", "back", "left", "right"]


class TableSpec(_Strict):
    """The dining table: a top on four legs."""

    pose: PoseSpec = PoseSpec(x=1.5, y=0.0, yaw_deg=0.0)
    size: tuple[float, float] = Field((0.8, 1.2), description="depth (front to back) and width, m")
    height: float = Field(0.75, ge=0.4, le=1.2, description="top surface above the floor, m")
    thickness: float = Field(0.03, gt=0.005, le=0.1)
    colour: Colour = "light_wood"
    access_sides: list[Side] = Field(["front"], min_length=1, description="sides a robot may stand at")
    reach_depth: float | dict[Literal["glass", "dish", "bowl", "cutlery"], float] = Field(
        0.30, description="objects' centres lie this close to a usable side, m (one value, or one per class)"
    )
    edge_margin: float = Field(0.03, ge=0.0, description="footprints keep this far from the table's edge, m")

    @field_validator("reach_depth")
    @classmethod
    def _reach(cls, v: float | dict) -> float | dict:
        if isinstance(v, dict) and not v:
            raise ValueError("reach_depth is one value, or one per class: give at least one class")
        values = v.values() if isinstance(v, dict) else [v]
        if any(not 0.05 < x <= 3.0 for x in values):
            raise ValueError("reach_depth must be between 0.05 and 3 m")
        return v

    def reach_for(self, object_class: str) -> float:
        """How far from a usable side an object of this class may lie (its centre)."""
        if isinstance(self.reach_depth, dict):
            return self.reach_depth.get(object_class, max(self.reach_depth.values()))
        return self.reach_depth

    @field_validator("colour")
    @classmethod
    def _colour(cls, v: Colour) -> Colour:
        return _check_colour(v)

    @field_validator("size")
    @classmethod
    def _size(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not (0.3 <= v[0] <= 3.0 and 0.3 <= v[1] <= 4.0):
            raise ValueError("table size is [depth, width] in metres, each between 0.3 and 3-4 m")
        return v

    @field_validator("access_sides")
    @classmethod
    def _sides(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError("each side may be listed once")
        return v


class DishwasherSpec(_Strict):
    """The dishwasher: where it stands and its state at the start of the trial."""

    pose: PoseSpec = PoseSpec(x=0.15, y=-1.8, yaw_deg=90.0)
    door: Literal["open", "closed"] = "open"
    racks: Literal["out", "in"] = "out"
    lower_rack: Literal["out", "in"] | None = None
    upper_rack: Literal["out", "in"] | None = None
    basket: Literal["lower_rack", "upper_rack"] = "lower_rack"
    tray: bool = True

    @field_validator("pose")
    @classmethod
    def _right_angle(cls, v: PoseSpec) -> PoseSpec:
        if abs(v.yaw_deg / 90.0 - round(v.yaw_deg / 90.0)) > 1e-6:
            raise ValueError(
                "the dishwasher's yaw_deg must be a multiple of 90 (placing regions are axis-aligned boxes)"
            )
        return v

    @model_validator(mode="after")
    def _door(self) -> DishwasherSpec:
        if self.door == "closed" and "out" in (self.lower, self.upper):
            raise ValueError("racks can be out only with the door open: set racks: in or door: open")
        return self

    @property
    def lower(self) -> str:
        return self.lower_rack or self.racks

    @property
    def upper(self) -> str:
        return self.upper_rack or self.racks


class ObjectPose(_Strict):
    """An explicit object pose in the table frame (x to the back, y to the left, yaw in degrees)."""

    x: float
    y: float
    yaw_deg: float = 0.0

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, v: Any) -> Any:
        return PoseSpec._from_list(v)


class ObjectSpec(_Strict):
    """One object on the table."""

    id: str | None = Field(None, pattern=r"^[A-Za-z0-9_\-]+$")
    kind: Literal["plate", "bowl", "glass", "cup", "spoon", "fork", "knife"]
    object_class: Literal["glass", "dish", "bowl", "cutlery"] | None = Field(None, alias="class")
    colour: Colour
    pose: ObjectPose | None = None
    touching: str | None = Field(None, description="id of an object this one is put against")

    @field_validator("colour")
    @classmethod
    def _colour(cls, v: Colour) -> Colour:
        return _check_colour(v)

    @model_validator(mode="after")
    def _class(self) -> ObjectSpec:
        expected = tableware.KIND_CLASS[self.kind]
        if self.object_class is not None and self.object_class != expected:
            raise ValueError(
                f"a {self.kind} is of class {expected!r}, not {self.object_class!r}: drop 'class' or "
                f"set it to {expected}"
            )
        if self.pose is not None and self.touching is not None:
            raise ValueError("give either a pose or 'touching', not both")
        return self

    @property
    def cls(self) -> str:
        return tableware.KIND_CLASS[self.kind]

    @property
    def colour_name(self) -> str:
        if isinstance(self.colour, str):
            return self.colour
        return "rgb(" + ",".join(f"{c:.2f}" for c in self.colour) + ")"


MAX_LAYOUT_ATTEMPTS = 10_000  # a layout that cannot be made gives up within a few seconds (24 objects: 4 s)


class LayoutSpec(_Strict):
    min_gap: float = Field(0.03, ge=0.0, description="between footprints of random objects, m")
    touching_gap: float = Field(0.002, ge=0.0005, le=0.01, description="gap of objects declared touching, m")
    max_attempts: int = Field(3000, ge=10, le=MAX_LAYOUT_ATTEMPTS, description="tries per object, in all")


class LightingVariation(_Strict):
    """How much the lighting varies from trial to trial (uniform, +-)."""

    intensity: float = Field(0.15, ge=0, le=1, description="relative")
    ambient: float = Field(0.15, ge=0, le=1, description="relative")
    position: float = Field(0.4, ge=0, description="lamp moved in x and y, m")
    colour_temperature: float = Field(600.0, ge=0, description="K")


class LightingSpec(_Strict):
    """The room's lighting: a ceiling lamp (point light) and ambient light."""

    position: tuple[float, float, float] = (2.3, 0.3, 2.5)
    intensity: float = Field(0.75, ge=0, le=3)
    ambient: float = Field(0.35, ge=0, le=2)
    colour_temperature: float = Field(4500.0, ge=1500, le=12000, description="K")
    specular: float = Field(2.0, ge=0, le=5, description="highlight strength relative to the diffuse light")
    variation: LightingVariation = LightingVariation()


class SensorSpec(_Strict):
    """The head camera's model: a preset naming the sensor it imitates, and optional overrides."""

    preset: Literal["auto", "kinect_v1", "xtion", "realsense_d435"] = "auto"
    noise: Literal["model", "none"] = "model"
    depth_sigma_base: float | None = Field(None, ge=0)
    depth_sigma_quadratic: float | None = Field(None, ge=0)
    depth_sigma_z0: float | None = Field(None, ge=0)
    disparity_step: float | None = Field(None, ge=0)
    depth_unit: float | None = Field(None, ge=0)
    min_range: float | None = Field(None, ge=0)
    max_range: float | None = Field(None, gt=0)
    edge_missing: float | None = Field(None, ge=0, le=1)
    edge_jump: float | None = Field(None, gt=0)
    transparent_missing: float | None = Field(None, ge=0, le=1)
    see_through: float | None = Field(None, ge=0, le=1)
    specular_missing: float | None = Field(None, ge=0, le=1)
    specular_threshold: float | None = Field(None, gt=0)
    dropout_patch_px: int | None = Field(None, ge=1, le=64)
    rgb_read_noise: float | None = Field(None, ge=0)
    rgb_shot_noise: float | None = Field(None, ge=0)
    exposure_jitter: float | None = Field(None, ge=0, lt=1)
    white_balance_jitter: float | None = Field(None, ge=0, lt=0.5)
    awb_temperature: float | None = Field(None, ge=1500, le=12000)

    def resolve(self, camera_sensor: str = "", depth_range: Sequence[float] | None = None) -> NoiseParams:
        """The parameters for a robot whose camera is called `camera_sensor` (for preset: auto)."""
        name = preset_for_sensor(camera_sensor) if self.preset == "auto" else self.preset
        params = PRESETS[name]
        if depth_range is not None:  # the robot's camera cannot see beyond its own cut-offs either
            params = NoiseParams(
                **{
                    **params.__dict__,
                    "min_range": max(params.min_range, depth_range[0]),
                    "max_range": min(params.max_range, depth_range[1]),
                }
            )
        overrides = {k: v for k, v in self.model_dump().items() if k not in ("preset", "noise") and v is not None}
        params = NoiseParams(**{**params.__dict__, **overrides})
        return disabled(params) if self.noise == "none" else params


class RefereeSpec(_Strict):
    """How the referee decides: rest, safe placing, collision severity."""

    rest_speed: float = Field(0.02, gt=0, description="m/s below which an object may be at rest")
    rest_angular_speed: float = Field(0.3, gt=0, description="rad/s")
    rest_time: float = Field(0.3, gt=0, description="s an object must stay still to count as at rest")
    max_drop_height: float = Field(
        0.05, gt=0, description="m: an object let go higher than this above where it comes to rest is dropped"
    )
    placing_skills: tuple[str, ...] = Field(
        ("place",), min_length=1, description="skills whose release of an object counts as placing it"
    )
    major_collision_force: float = Field(40.0, gt=0, description="N; above it an arm-table contact is major")
    check_every: int = Field(8, ge=1, le=240, description="physics steps between referee checks")


class PlacesSpec(_Strict):
    """Base poses of the robot's start and of the arena's exit (map frame)."""

    start: PoseSpec = PoseSpec(x=0.75, y=1.3, yaw_deg=-90.0)
    exit: PoseSpec = PoseSpec(x=0.75, y=1.9, yaw_deg=90.0)


class Scenario(_Strict):
    """A whole scenario file."""

    name: str
    description: str = ""
    time_limit: float = Field(600.0, gt=0, description="s (the 2018 test: 10 minutes)")
    rulebook: int | None = Field(
        None, ge=2000, le=2100, description="the year whose score sheet judges this scenario (default 2018)"
    )
    table: TableSpec = TableSpec()
    dishwasher: DishwasherSpec = DishwasherSpec()
    objects: list[ObjectSpec] = Field(min_length=1, max_length=24)
    layout: LayoutSpec = LayoutSpec()
    lighting: LightingSpec = LightingSpec()
    sensor: SensorSpec = SensorSpec()
    referee: RefereeSpec = RefereeSpec()
    places: PlacesSpec = PlacesSpec()
    faults: FaultsSpec | None = None

    @model_validator(mode="after")
    def _ids(self) -> Scenario:
        seen: set[str] = set()
        for i, obj in enumerate(self.objects):
            oid = obj.id or ""
            if oid and oid in seen:
                raise ValueError(f"objects.{i}: id {oid!r} is used twice; ids must be unique")
            seen.add(oid)
        ids = set(self.object_ids())
        for i, (obj, oid) in enumerate(zip(self.objects, self.object_ids(), strict=True)):
            if obj.touching is not None:
                if obj.touching not in ids:
                    near = difflib.get_close_matches(obj.touching, sorted(ids), n=1)
                    hint = f" (did you mean {near[0]!r}?)" if near else ""
                    raise ValueError(f"objects.{i}.touching: no object with id {obj.touching!r}{hint}")
                if obj.touching == oid:
                    raise ValueError(f"objects.{i}.touching: an object cannot touch itself")
        return self

    def object_ids(self) -> list[str]:
        """Each object's id: its own, or '<kind>_<colour>' (numbered when repeated)."""
        out: list[str] = []
        taken = {o.id for o in self.objects if o.id}
        for obj in self.objects:
            if obj.id:
                out.append(obj.id)
                continue
            base = f"{obj.kind}_{obj.colour_name}" if isinstance(obj.colour, str) else obj.kind
            name, k = base, 2
            while name in taken or name in out:
                name, k = f"{base}_{k}", k + 1
            out.append(name)
        return out


# ----------------------------------------------------------------------------------------------------------------
# YAML with line numbers


def _marks(doc: Y) -> dict[tuple, tuple[int, int]]:
    """(line, column), 1-based, of every key and item, by path (an alias's paths lead into its anchor)."""
    out: dict[tuple, tuple[int, int]] = {(): (doc.mark.line, doc.mark.column)}
    todo: list[tuple[tuple, Y]] = [((), doc)]
    while todo:
        path, y = todo.pop()
        if isinstance(y.value, dict):
            for key, value in y.value.items():
                m = y.key_mark(key)
                out[path + (key,)] = (m.line, m.column)
                todo.append((path + (key,), value))
        elif isinstance(y.value, list):
            for i, item in enumerate(y.value):
                out[path + (i,)] = (item.mark.line, item.mark.column)
                todo.append((path + (i,), item))
    return out


def _unwrap(annotation: Any) -> Any:
    """The model (or element type) inside Optional[...], Union[...], list[...] annotations."""
    while get_origin(annotation) is not None:
        args = [a for a in get_args(annotation) if a is not type(None)]
        if not args:
            return annotation
        models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
        annotation = models[0] if models else args[0]
    return annotation


def _fields_at(model: type[BaseModel], loc: Sequence) -> list[str]:
    """Field names (by alias) of the model reached by following `loc` from `model` (best effort)."""
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        current = _unwrap(current)
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return []
        field = next((f for n, f in current.model_fields.items() if (f.alias or n) == part), None)
        if field is None:
            return []
        current = field.annotation
    current = _unwrap(current)
    if isinstance(current, type) and issubclass(current, BaseModel):
        return [f.alias or n for n, f in current.model_fields.items()]
    return []


_MESSAGE_PATH = re.compile(r"^([A-Za-z_]+(?:\.(?:\d+|[A-Za-z_]+))*)(?=: )")


def format_errors(
    exc: ValidationError, source: str, marks: dict[tuple, tuple[int, int]], model: type[BaseModel]
) -> str:
    """One line per error: file:line:column: field: message (hint)."""
    lines = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        named = _MESSAGE_PATH.match(str(err["msg"]).removeprefix("Value error, "))
        if named:  # a model check that names the field it is about: `objects.3.touching: ...`
            loc = loc + tuple(int(p) if p.isdigit() else p for p in named.group(1).split("."))
        at = loc
        while at not in marks and at:
            at = at[:-1]
        line, col = marks.get(at, (1, 1))
        where = ".".join(str(x) for x in loc) or "(top level)"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            allowed = _fields_at(model, loc[:-1])
            near = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
            msg = f"unknown field {loc[-1]!r}" + (f" (did you mean {near[0]!r}?)" if near else "")
            if allowed:
                msg += f"; allowed here: {', '.join(allowed)}"
        elif err["type"] == "missing":
            msg = f"missing required field {loc[-1]!r}"
        lines.append(f"{source}:{line}:{col}: {msg}" if named else f"{source}:{line}:{col}: {where}: {msg}")
    return "\n".join(lines)


def _read_yaml(text: str, source: str) -> tuple[Any, dict]:
    """The data of a YAML text and the (line, column) of every key and item; ScenarioError on any fault."""
    diags: list = []
    doc = parse_yaml(text, source, diags, empty_hint="the file needs its fields, e.g. `name:` and `objects:`")
    if doc is not None:
        diags += _non_finite(doc)
    if diags:
        raise ScenarioError(_diagnostic_lines(diags)) from None
    return doc.plain(), _marks(doc)


def _diagnostic_lines(diags: list) -> str:
    lines = []
    for d in diags:
        text = f"{d.mark}: {d.message.replace('YAML syntax error: ', 'not valid YAML: ')}"
        if d.hint:
            text += f" ({d.hint})"
        lines.append(text)
    return "\n".join(lines)


def _non_finite(doc: Y) -> list:
    """Diagnostics for .inf and .nan (and floats past 1e308): no field of these files takes them."""
    out, seen, todo = [], set(), [doc]
    while todo:
        y = todo.pop()
        if id(y) in seen:
            continue
        seen.add(id(y))
        if isinstance(y.value, dict):
            todo.extend(y.value.values())
        elif isinstance(y.value, list):
            todo.extend(y.value)
        elif isinstance(y.value, float) and not math.isfinite(y.value):
            out.append(Diagnostic(y.mark, f"{y.value} is not a finite number", "write a number", code="yaml"))
    return sorted(out, key=lambda d: (d.mark.line, d.mark.column))


def read_yaml_file(path: str | Path) -> tuple[Any, dict]:
    """Read a YAML input file safely (a regular file, at most 1 MiB, UTF-8; see `executive.source`)."""
    path = Path(path)
    raw, problem = read_bytes(path)
    if raw is None:
        raise ScenarioError(f"{path}:1:1: {problem}")
    diags: list = []
    text = decode_text(raw, str(path), diags)
    if text is None:
        raise ScenarioError(_diagnostic_lines(diags))
    return _read_yaml(text, str(path))


def yaml_marks(path: Path) -> dict[tuple, tuple[int, int]]:
    """(line, column) of every key and item of a YAML file that has been read once already, by path."""
    return read_yaml_file(path)[1]


def load_yaml_model(path: Path, model: type[M]) -> M:
    """Read and validate a YAML file as `model`; every error is a ScenarioError with file:line:column."""
    path = Path(path)
    data, marks = read_yaml_file(path)
    if not isinstance(data, dict):
        where = marks.get((), (1, 1))
        what = "nothing" if data is None else f"a {type(data).__name__}"
        raise ScenarioError(f"{path}:{where[0]}:{where[1]}: the file must hold a mapping of fields, not {what}")
    try:
        out = model.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_errors(exc, str(path), marks, model)) from None
    _remember_source(out, str(path), marks)
    return out


_SOURCES: dict[int, tuple[Any, str, dict]] = {}


def _remember_source(obj: Any, path: str, marks: dict) -> None:
    """Keep where a loaded model came from, so that later errors (a layout that cannot be made) name a line."""
    with contextlib.suppress(TypeError):
        key = id(obj)
        _SOURCES[key] = (weakref.ref(obj), path, marks)
        weakref.finalize(obj, _SOURCES.pop, key, None)


def located(obj: Any, path: tuple, message: str) -> str:
    """`file:line:column: message` when `obj` was read from a file (the line of `path` in it), else `message`."""
    got = _SOURCES.get(id(obj))
    if got is None or got[0]() is not obj:
        return message
    _, source, marks = got
    at = tuple(path)
    while at not in marks and at:
        at = at[:-1]
    line, col = marks.get(at, (1, 1))
    return f"{source}:{line}:{col}: {message}"


def load_scenario(source: str | Path | Scenario | None = None) -> Scenario:
    """A Scenario from a path (None = the embedded default, pgdc2018) or a Scenario (returned as it is).

    A bare name such as 'hard' is looked up among the shipped scenarios.
    """
    if isinstance(source, Scenario):
        return source
    if source is None:
        path = DEFAULT_SCENARIO
    else:
        path = Path(source)
        problem = file_problem(path)
        if problem == "file not found" and not path.suffix and (SCENARIO_DIR / f"{path.name}.yaml").is_file():
            path, problem = SCENARIO_DIR / f"{path.name}.yaml", ""
        if problem == "file not found":
            shipped = ", ".join(sorted(f.stem for f in SCENARIO_DIR.glob("*.yaml")))
            raise ScenarioError(f"{path}: no such scenario file (shipped scenarios: {shipped})")
    return load_yaml_model(path, Scenario)


def check_scenario(source: str | Path | Scenario | None, seeds: Sequence[int] = (0,)) -> Scenario:
    """What `build_world` checks before any physics: the file, then a layout for each seed (with the
    scenario's own `unreachable` fault). Raises ScenarioError with file:line:column."""
    sc = load_scenario(source)
    unreachable = None
    if sc.faults is not None and sc.faults.unreachable is not None:
        unreachable = (sc.faults.unreachable.object, sc.faults.unreachable.depth)
    for seed in seeds:
        layout(sc, int(seed), unreachable=unreachable)
    return sc


def shipped_scenarios() -> list[Path]:
    """The scenario files that come with the package."""
    return sorted(SCENARIO_DIR.glob("*.yaml"))


# ----------------------------------------------------------------------------------------------------------------
# layouts


@dataclass(frozen=True)
class Placement:
    """Where one object goes: its footprint centre (bottom frame origin) in the table frame, and its yaw."""

    index: int
    id: str
    kind: str
    object_class: str
    colour: str
    albedo: tuple[float, float, float]
    x: float
    y: float
    yaw: float

    def footprint(self) -> Footprint:
        m = tableware.model(self.kind)
        if m.footprint_radius > 0:
            return Footprint((self.x, self.y), radius=m.footprint_radius)
        return Footprint((self.x, self.y), polygon=transform_polygon(m.footprint, self.x, self.y, self.yaw))


class TableFrame:
    """The table top as a rectangle in its own frame, with its usable sides."""

    def __init__(self, spec: TableSpec) -> None:
        self.spec = spec
        self.depth, self.width = spec.size
        self.inner = rect_polygon(
            -self.depth / 2 + spec.edge_margin,
            self.depth / 2 - spec.edge_margin,
            -self.width / 2 + spec.edge_margin,
            self.width / 2 - spec.edge_margin,
        )

    def side_distance(self, x: float, y: float, side: str) -> float:
        """Distance of a table-frame point from one side's edge."""
        return {
            "front": x + self.depth / 2,
            "back": self.depth / 2 - x,
            "left": self.width / 2 - y,
            "right": y + self.width / 2,
        }[side]

    def reach_distance(self, x: float, y: float) -> float:
        """Distance to the nearest usable side."""
        return min(self.side_distance(x, y, s) for s in self.spec.access_sides)

    def contains(self, fp: Footprint) -> bool:
        """Whether a footprint lies inside the table top (less the edge margin)."""
        lo, hi = self.inner.min(0), self.inner.max(0)
        if fp.polygon is None:
            c, r = np.asarray(fp.centre), fp.radius
            return bool(np.all(c - r >= lo - 1e-9) and np.all(c + r <= hi + 1e-9))
        return bool(np.all(fp.polygon >= lo - 1e-9) and np.all(fp.polygon <= hi + 1e-9))

    def to_world(self, x: float, y: float) -> tuple[float, float]:
        pose = self.spec.pose
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return pose.x + c * x - s * y, pose.y + s * x + c * y

    def from_world(self, wx: float, wy: float) -> tuple[float, float]:
        pose = self.spec.pose
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = wx - pose.x, wy - pose.y
        return c * dx + s * dy, -s * dx + c * dy

    def sample_reachable(self, rng: np.random.Generator, reach: float) -> tuple[float, float]:
        """A point within `reach` of a usable side (uniform over the band along each side)."""
        sides = self.spec.access_sides
        lengths = np.array([self.width if s in ("front", "back") else self.depth for s in sides])
        side = sides[int(rng.choice(len(sides), p=lengths / lengths.sum()))]
        d = rng.uniform(0.0, reach)
        along = rng.uniform(-0.5, 0.5)
        if side == "front":
            return -self.depth / 2 + d, along * self.width
        if side == "back":
            return self.depth / 2 - d, along * self.width
        if side == "left":
            return along * self.depth, self.width / 2 - d
        return along * self.depth, -self.width / 2 + d

    def sample_unreachable(self, rng: np.random.Generator, depth: float) -> tuple[float, float] | None:
        """A point at least `depth` from every usable side, or None when the table has no such point."""
        for _ in range(200):
            x = rng.uniform(-self.depth / 2, self.depth / 2)
            y = rng.uniform(-self.width / 2, self.width / 2)
            if self.reach_distance(x, y) >= depth:
                return x, y
        return None


def layout(
    scenario: Scenario,
    seed: int,
    unreachable: tuple[str | None, float] | None = None,
    rng: np.random.Generator | None = None,
) -> list[Placement]:
    """Where every object goes, for a seed. ScenarioError when the table cannot hold them.

    `unreachable` = (object id or None for a random one, depth): that object is put at least `depth` from
    every usable side (a fault).
    """
    rng = rng if rng is not None else np.random.default_rng([int(seed), 0x1A7])
    table = TableFrame(scenario.table)
    gap = scenario.layout.min_gap
    ids = scenario.object_ids()
    placed: dict[str, Placement] = {}
    far_id: str | None = None
    if unreachable is not None:
        random_ids = [
            i
            for i, o in zip(ids, scenario.objects, strict=True)
            if o.pose is None and not o.touching and not any(other.touching == i for other in scenario.objects)
        ]
        far_id = unreachable[0] or (random_ids[int(rng.integers(len(random_ids)))] if random_ids else None)
        if far_id is not None and far_id not in ids:
            raise ScenarioError(
                located(
                    scenario,
                    ("faults", "unreachable", "object"),
                    f"faults.unreachable.object: no object with id {far_id!r}",
                )
            )

    def make(i: int, x: float, y: float, yaw: float) -> Placement:
        o = scenario.objects[i]
        return Placement(i, ids[i], o.kind, o.cls, o.colour_name, tableware.resolve_colour(o.colour), x, y, yaw)

    footprints: dict[str, Footprint] = {}

    def clear(cand: Placement, skip: str | None = None) -> bool:
        fp = cand.footprint()
        return all(fp.clear_of(footprints[k], gap) for k in placed if k != skip)

    # explicit poses first
    for i, obj in enumerate(scenario.objects):
        if obj.pose is not None:
            cand = make(i, obj.pose.x, obj.pose.y, math.radians(obj.pose.yaw_deg))
            if not table.contains(cand.footprint()):
                raise ScenarioError(
                    located(
                        scenario,
                        ("objects", i, "pose"),
                        f"objects.{i} ({ids[i]}): its pose puts it (partly) off the table",
                    )
                )
            for q in placed.values():
                if cand.footprint().distance(q.footprint()) <= 0:
                    raise ScenarioError(
                        located(scenario, ("objects", i, "pose"), f"objects.{i} ({ids[i]}): its pose overlaps {q.id}")
                    )
            placed[ids[i]] = cand
            footprints[ids[i]] = cand.footprint()
    # random ones: partners before the objects touching them
    pending = [i for i, o in enumerate(scenario.objects) if o.pose is None]
    order: list[int] = []
    while pending:
        ready = [
            i
            for i in pending
            if scenario.objects[i].touching is None
            or scenario.objects[i].touching in placed
            or scenario.objects[i].touching in [ids[j] for j in order]
        ]
        if not ready:
            raise ScenarioError(located(scenario, ("objects",), "objects: the 'touching' references form a cycle"))
        order += ready
        pending = [i for i in pending if i not in ready]
    explicit = dict(placed)
    restarts = LAYOUT_RESTARTS
    per_try = max(scenario.layout.max_attempts // restarts, 10)
    failed = None
    for _restart in range(restarts):  # a partner can leave no room for what must touch it: start again
        placed = dict(explicit)
        footprints = {k: v.footprint() for k, v in placed.items()}
        failed = _place_random(
            scenario, order, ids, placed, footprints, far_id, unreachable, make, clear, table, rng, per_try
        )
        if failed is None:
            break
    if failed is not None:
        raise ScenarioError(
            located(
                scenario,
                ("objects", failed),
                f"objects.{failed} ({ids[failed]}): no free place found on the table after "
                f"{scenario.layout.max_attempts} tries; use fewer objects, a bigger table.reach_depth or table, or a "
                "smaller layout.min_gap",
            )
        )
    return [placed[i] for i in ids]


LAYOUT_RESTARTS = 10


def _place_random(
    scenario, order, ids, placed, footprints, far_id, unreachable, make, clear, table, rng, attempts: int
) -> int | None:
    """Place the random objects in `order` (into `placed`); the index of the first that found no place."""
    for i in order:
        obj = scenario.objects[i]
        for _attempt in range(attempts):
            yaw = rng.uniform(-math.pi, math.pi)
            if obj.touching is not None:
                towards = table.sample_reachable(rng, scenario.table.reach_for(obj.cls))
                cand = _touching(make, i, placed[obj.touching], yaw, rng, scenario.layout.touching_gap, towards)
                if cand is None:
                    continue
                ok_clear = clear(cand, skip=obj.touching)
            else:
                if ids[i] == far_id:
                    point = table.sample_unreachable(rng, unreachable[1])
                    if point is None:
                        message = (
                            f"faults.unreachable.depth: no point of the table is {unreachable[1]} m "
                            "from every usable side"
                        )
                        own = scenario.faults.unreachable if scenario.faults is not None else None
                        if own is not None and own.depth == unreachable[1]:  # the scenario's own fault
                            message = located(scenario, ("faults", "unreachable", "depth"), message)
                        raise ScenarioError(message)
                else:
                    point = table.sample_reachable(rng, scenario.table.reach_for(obj.cls))
                cand = make(i, point[0], point[1], yaw)
                ok_clear = table.contains(cand.footprint()) and clear(cand)
            if not ok_clear or not table.contains(cand.footprint()):
                continue
            if ids[i] != far_id and table.reach_distance(cand.x, cand.y) > scenario.table.reach_for(obj.cls):
                continue
            placed[ids[i]] = cand
            footprints[ids[i]] = cand.footprint()
            break
        else:
            return i
    return None


def _touching(
    make,
    i: int,
    partner: Placement,
    yaw: float,
    rng: np.random.Generator,
    max_gap: float,
    towards: tuple[float, float],
) -> Placement | None:
    """A placement of object i against `partner`, its footprint 0.5 mm to `max_gap` from it, on the side of
    `partner` that faces the point `towards` (a point within reach, so that the result tends to be in reach)."""
    d = np.array([towards[0] - partner.x, towards[1] - partner.y])
    if np.linalg.norm(d) < 1e-6:
        ang = rng.uniform(-math.pi, math.pi)
        d = np.array([math.cos(ang), math.sin(ang)])
    d /= np.linalg.norm(d)
    target = rng.uniform(0.0005, max_gap)
    lo, hi = 0.0, 0.6
    part_fp = partner.footprint()
    probe_fp = make(i, partner.x, partner.y, yaw).footprint()
    if probe_fp.polygon is None and part_fp.polygon is None:  # two round objects: exact
        r = part_fp.radius + probe_fp.radius + target
        return make(i, partner.x + r * d[0], partner.y + r * d[1], yaw)
    shape = None if probe_fp.polygon is None else probe_fp.polygon - np.array([partner.x, partner.y])

    def at(dist: float) -> Footprint:  # the object's footprint moved `dist` along d (rotation fixed)
        x, y = partner.x + dist * d[0], partner.y + dist * d[1]
        if shape is None:
            return Footprint((x, y), radius=probe_fp.radius)
        return Footprint((x, y), polygon=shape + np.array([x, y]))

    if at(hi).distance(part_fp) < target:
        return None
    for _ in range(16):
        mid = (lo + hi) / 2
        if at(mid).distance(part_fp) < target:
            lo = mid
        else:
            hi = mid
    return make(i, partner.x + hi * d[0], partner.y + hi * d[1], yaw)
