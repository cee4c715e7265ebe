"""Fault injection: what can go wrong in a trial, as a validated spec, and the hooks that make it happen.

A faults spec lives in the scenario (`faults:`) or is handed to `build_world(faults=...)` (a mapping, a YAML
path or a `FaultsSpec`), which then replaces the scenario's. Each fault is drawn from the world's seeded random
generator, so a seed reproduces it. `FaultInjector.counts` says how many of each were injected, for the report.

- `grasp_slip`: probability per object class that a grasp that holds slips out of the hand after closing
  (`SimBody` asks `should_slip(object_id)` when the assisted grasp attaches, and calls
  `slipped(object_id, during)` when the object really leaves the hand, as the fingers close or later in the
  carry: the event carries that time; a planned slip that never happens, because the hand opened or the trial
  ended first, is not counted);
- `frame_dropout`: probability that a camera capture delivers no frame (`capture()` returns None);
- `depth_burst`: probability per frame of a burst of heavy depth noise (sigma, on a fraction of the pixels);
- `lighting_change`: at a sim time, the lamp changes (intensity, ambient, colour temperature);
- `nudge`: an object is pushed after the robot first looked (`after: first_perception`, plus `delay`) or at a
  sim time (`at`), by `distance` m in a random direction and `yaw_deg`;
- `unreachable`: an object is placed beyond reach, `depth` m from every side the robot may use;
- `blocked_rack`: a placing region (`lower_rack`, `upper_rack`, `basket` or `tray`) is filled by a box.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pybullet as p
from pydantic import BaseModel, ConfigDict, Field, model_validator

if TYPE_CHECKING:
    from world.build import World

CLASS_NAMES = ("glass", "dish", "bowl", "cutlery")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class DepthBurst(_Strict):
    probability: float = Field(ge=0, le=1, description="per frame")
    sigma: float = Field(0.03, gt=0, description="noise standard deviation, m")
    fraction: float = Field(0.3, gt=0, le=1, description="share of the pixels hit")


class LightingChange(_Strict):
    at: float = Field(ge=0, description="sim time, s")
    intensity: float | None = Field(None, ge=0)
    ambient: float | None = Field(None, ge=0)
    colour_temperature: float | None = Field(None, ge=1500, le=12000)


class Nudge(_Strict):
    object: str | None = Field(None, description="object id; a random object on the table when omitted")
    after: Literal["first_perception"] | None = None
    at: float | None = Field(None, ge=0, description="sim time, s")
    delay: float = Field(0.5, ge=0, description="s after the first perception")
    distance: float = Field(0.06, gt=0, le=0.5, description="m")
    yaw_deg: float = 20.0

    @model_validator(mode="after")
    def _when(self) -> Nudge:
        if (self.after is None) == (self.at is None):
            raise ValueError("a nudge needs exactly one of 'after: first_perception' or 'at: <sim time>'")
        return self


class Unreachable(_Strict):
    object: str | None = Field(None, description="object id; a random object when omitted")
    depth: float = Field(0.55, gt=0, description="distance from every usable table side, m")


class FaultsSpec(_Strict):
    """Faults of one trial; every field is optional and off by default."""

    grasp_slip: dict[Literal["glass", "dish", "bowl", "cutlery"], float] = Field(default_factory=dict)
    frame_dropout: float = Field(0.0, ge=0, le=1)
    depth_burst: DepthBurst | None = None
    lighting_change: LightingChange | None = None
    nudge: Nudge | None = None
    unreachable: Unreachable | None = None
    blocked_rack: Literal["lower_rack", "upper_rack", "basket", "tray"] | None = None

    @model_validator(mode="after")
    def _probabilities(self) -> FaultsSpec:
        for cls, prob in self.grasp_slip.items():
            if not 0.0 <= prob <= 1.0:
                raise ValueError(f"grasp_slip.{cls} must be a probability in [0, 1], not {prob}")
        return self


def load_faults(value: Any) -> FaultsSpec | None:
    """A FaultsSpec from None, a FaultsSpec, a mapping or a YAML file path (errors as ScenarioError)."""
    from world.scenario import ScenarioError, load_yaml_model

    if value is None or isinstance(value, FaultsSpec):
        return value
    if isinstance(value, str | Path):
        return load_yaml_model(Path(value), FaultsSpec)
    if isinstance(value, dict):
        from pydantic import ValidationError

        try:
            return FaultsSpec.model_validate(value)
        except ValidationError as exc:
            lines = [f"faults: {'.'.join(map(str, e['loc'])) or '(top)'}: {e['msg']}" for e in exc.errors()]
            raise ScenarioError("\n".join(lines)) from None
    raise ScenarioError(f"faults must be a mapping, a YAML file or a FaultsSpec, not {type(value).__name__}")


class FaultInjector:
    """Applies a FaultsSpec during a trial and counts what it injected."""

    def __init__(self, spec: FaultsSpec | None, rng: np.random.Generator) -> None:
        self.spec = spec or FaultsSpec()
        self.rng = rng
        self.counts: dict[str, int] = {}
        self.events: list[dict] = []
        self.object_class: dict[int, str] = {}
        self._first_capture: float | None = None
        self._lighting_done = False
        self._nudge_done = False
        self._world: World | None = None

    def attach(self, world: World) -> None:
        """Bind to a built world (object classes, clock, sensor)."""
        self._world = world
        self.object_class = {o.body_id: o.object_class for o in world.objects}

    def _count(self, name: str, **info: Any) -> None:
        self.counts[name] = self.counts.get(name, 0) + 1
        t = self._world.time if self._world is not None else 0.0
        self.events.append({"time": round(t, 3), "fault": name, **info})

    # -- hooks called by the body and the sensor -----------------------------------------------------------

    def should_slip(self, object_id: int) -> bool:
        """Whether a grasp of `object_id` that holds is to slip out (asked once per grasp; counts nothing)."""
        prob = self.spec.grasp_slip.get(self.object_class.get(object_id, ""), 0.0)
        return bool(prob > 0 and self.rng.random() < prob)

    def slipped(self, object_id: int, during: str) -> None:
        """A slip decided by `should_slip` happened now: the object left the hand (`during`: closing or carry)."""
        self._count("grasp_slip", object=self._name(object_id), during=during)

    def frame_dropped(self, rng: np.random.Generator) -> bool:
        """Whether this camera frame is dropped."""
        if self.spec.frame_dropout > 0 and rng.random() < self.spec.frame_dropout:
            self._count("frame_dropout")
            return True
        return False

    def depth_burst(self, rng: np.random.Generator) -> tuple[float, float] | None:
        """(sigma, fraction) of a depth noise burst on this frame, or None."""
        burst = self.spec.depth_burst
        if burst is not None and rng.random() < burst.probability:
            self._count("depth_burst")
            return burst.sigma, burst.fraction
        return None

    def on_capture(self) -> None:
        """The camera took a frame (the robot perceives)."""
        if self._first_capture is None and self._world is not None:
            self._first_capture = self._world.time

    # -- hooks called by the world ---------------------------------------------------------------------------

    def on_step(self, world: World) -> None:
        """Time-driven faults: the lighting change and the nudge."""
        spec = self.spec
        if spec.lighting_change is not None and not self._lighting_done and world.time >= spec.lighting_change.at:
            change = {k: v for k, v in spec.lighting_change.model_dump().items() if k != "at" and v is not None}
            world.sensor.set_lighting(**change)
            self._lighting_done = True
            self._count("lighting_change", **change)
        nudge = spec.nudge
        if nudge is not None and not self._nudge_done:
            due = (
                nudge.at
                if nudge.at is not None
                else (None if self._first_capture is None else self._first_capture + nudge.delay)
            )
            if due is not None and world.time >= due:
                self._nudge_done = True
                self._nudge(world, nudge)

    def _nudge(self, world: World, nudge: Nudge) -> None:
        candidates = [o for o in world.objects if world.referee.state_of(o) == "on_table"]
        if nudge.object is not None:
            candidates = [o for o in candidates if o.id == nudge.object]
        if not candidates:
            self.events.append({"time": round(world.time, 3), "fault": "nudge", "skipped": "no object on the table"})
            return
        obj = candidates[int(self.rng.integers(len(candidates)))]
        pos, orn = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=world.client)
        for _ in range(20):
            ang = self.rng.uniform(0, 2 * math.pi)
            new = (pos[0] + nudge.distance * math.cos(ang), pos[1] + nudge.distance * math.sin(ang), pos[2] + 0.002)
            if world.on_table_xy(new, margin=0.05):
                break
        else:
            new = pos
        yaw = math.radians(nudge.yaw_deg) * (1 if self.rng.random() < 0.5 else -1)
        _, new_orn = p.multiplyTransforms((0, 0, 0), (0, 0, math.sin(yaw / 2), math.cos(yaw / 2)), (0, 0, 0), orn)
        p.resetBasePositionAndOrientation(obj.body_id, new, new_orn, physicsClientId=world.client)
        p.changeDynamics(obj.body_id, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=world.client)
        self._count("nudge", object=obj.id, moved=round(math.dist(pos[:2], new[:2]), 3))

    def note_build(self, name: str, **info: Any) -> None:
        """A fault applied while the world was built (unreachable object, blocked rack)."""
        self._count(name, **info)

    def _name(self, object_id: int) -> str:
        if self._world is not None:
            for o in self._world.objects:
                if o.body_id == object_id:
                    return o.id
        return str(object_id)

    def report(self) -> dict:
        """Counts and events of the faults injected so far."""
        return {"counts": dict(self.counts), "events": list(self.events)}
