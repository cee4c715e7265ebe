"""The base class of every skill, and the declarations a skill makes: parameters and blackboard ports.

A skill is a py_trees behaviour that declares, as class attributes,

- `Params`: a pydantic model of its parameters (types, defaults, bounds), checked when the tree is loaded;
- `ports`: its blackboard ports, `In(...)` or `Out(...)`, each with a type and a default key.

In a tree file, a port is set like a parameter whose value is a blackboard key (`objects: /perception/objects`).
The loader checks every parameter and port before the first tick, including that each key a skill reads is
written by something that can run before it.

At `setup()` the runner hands every skill a `SkillContext`: the robot's body, the clock, the arena map and the
kinematic model. Skills are non-blocking: a long action starts in `initialise()` and `update()` returns RUNNING
while the world advances; `terminate()` cancels what is still running.
"""

from __future__ import annotations

import contextvars
import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import py_trees
from pydantic import BaseModel, ConfigDict

_MISSING = object()
_ACTING: contextvars.ContextVar[str | None] = contextvars.ContextVar("acting_skill", default=None)


def acting_skill() -> str | None:
    """The registered name of the skill being ticked or halted right now (None between skills).

    A body can ask it to say which skill commanded a motion: the referee tells a `place` that let an object go
    from a fallback's `open_gripper` by it.
    """
    return _ACTING.get()


@dataclass(frozen=True)
class Port:
    """A blackboard port: its direction, the type of its value, its default key and what it carries."""

    direction: str  # "in" or "out"
    type: Any
    default: str
    description: str = ""
    required: bool = True

    @property
    def type_name(self) -> str:
        return getattr(self.type, "__name__", str(self.type))


def In(type_: Any, default: str, description: str = "", required: bool = True) -> Port:  # noqa: N802
    """An input port: the skill reads `type_` from the key (default `default`)."""
    return Port("in", type_, default, description, required)


def Out(type_: Any, default: str, description: str = "") -> Port:  # noqa: N802
    """An output port: the skill writes `type_` to the key (default `default`)."""
    return Port("out", type_, default, description, False)


class NoParams(BaseModel):
    """A skill without parameters."""

    model_config = ConfigDict(extra="forbid")


class SkillParams(BaseModel):
    """Base model for skill parameters: unknown fields are errors."""

    model_config = ConfigDict(extra="forbid")


@dataclass
class SkillContext:
    """What the runner hands every skill at setup.

    `body` implements `robots.Body`; `robot` is the `robots.Robot` kinematic model; `arena` the
    `robots.body.ArenaMap`; `clock` the runner's clock; `artifacts` stores pictures for the report (may be
    None); `shared` is a per-run scratch space for skills that must agree on something (e.g. failure counts).
    `time_limit` is the trial's limit in sim seconds (set by the runner; None outside a run) and `start_time`
    the sim time its first tick happens at; `time_left()` is what remains.
    """

    body: Any
    clock: Any
    robot: Any = None
    arena: Any = None
    artifacts: Any = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    shared: dict = field(default_factory=dict)
    time_limit: float | None = None
    start_time: float = 0.0

    def time_elapsed(self) -> float:
        """Sim seconds since the run's first tick."""
        return float(self.clock.now()) - self.start_time if self.clock is not None else 0.0

    def time_left(self) -> float | None:
        """Sim seconds left before the trial's time limit (None when there is no limit), never below 0."""
        if self.time_limit is None:
            return None
        return max(0.0, self.time_limit - self.time_elapsed())


class Skill(py_trees.behaviour.Behaviour):
    """Base class for registered skills (see the module docstring)."""

    skill_name: ClassVar[str] = ""
    Params: ClassVar[type[BaseModel]] = NoParams
    ports: ClassVar[dict[str, Port]] = {}

    def __init__(self, name: str, params: BaseModel | None = None, keys: dict[str, str] | None = None):
        super().__init__(name)
        self.params = params if params is not None else self.Params()
        self.keys = {port: (keys or {}).get(port, spec.default) for port, spec in self.ports.items()}
        self.context: SkillContext | None = None
        self._bb = self.attach_blackboard_client(name=name)
        for port, spec in self.ports.items():
            access = py_trees.common.Access.READ if spec.direction == "in" else py_trees.common.Access.WRITE
            self._bb.register_key(key=self.keys[port], access=access)

    def setup(self, **kwargs: Any) -> None:
        """Keep the run's `SkillContext` (passed as `context=`)."""
        self.context = kwargs.get("context", self.context)

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        """py_trees' tick, with this skill named as the acting one while it runs (see `acting_skill`)."""
        token = _ACTING.set(self.skill_name)
        try:
            visited = list(super().tick())
        finally:
            _ACTING.reset(token)
        yield from visited

    def stop(self, new_status: py_trees.common.Status) -> None:
        """py_trees' stop, with this skill named as the acting one while it halts."""
        token = _ACTING.set(self.skill_name)
        try:
            super().stop(new_status)
        finally:
            _ACTING.reset(token)

    # --- blackboard access through ports -------------------------------------------------------------
    def read(self, port: str, default: Any = _MISSING) -> Any:
        """The value on the key of input `port`; `default` (if given) when the key is not set."""
        key = self.keys[port]
        if self._bb.exists(key):
            return self._bb.get(key)
        if default is _MISSING:
            raise KeyError(f"{self.name}: port {port!r} reads {key!r}, which is not on the blackboard")
        return default

    def write(self, port: str, value: Any) -> None:
        """Write `value` to the key of output `port`."""
        self._bb.set(self.keys[port], value, overwrite=True)

    # --- shortcuts to the context --------------------------------------------------------------------
    @property
    def body(self) -> Any:
        return self._ctx().body

    @property
    def clock(self) -> Any:
        return self._ctx().clock

    @property
    def robot(self) -> Any:
        return self._ctx().robot

    @property
    def arena(self) -> Any:
        return self._ctx().arena

    def _ctx(self) -> SkillContext:
        if self.context is None:
            raise RuntimeError(f"skill {self.name!r} was ticked before setup(context=...)")
        return self.context

    @classmethod
    def describe(cls) -> dict:
        """Name, summary, parameters and ports, for `dishwasher skills` and the docs."""
        doc = (cls.__doc__ or "").strip()
        params = []
        for pname, f in cls.Params.model_fields.items():
            default = None if f.is_required() else f.get_default(call_default_factory=True)
            if isinstance(default, BaseModel):
                default = default.model_dump()
            params.append(
                {
                    "name": pname,
                    "type": getattr(f.annotation, "__name__", str(f.annotation)),
                    "default": default,
                    "required": f.is_required(),
                    "description": f.description or "",
                }
            )
        ports = [
            {"name": p, **{k: v for k, v in dataclasses.asdict(s).items() if k != "type"}, "type": s.type_name}
            for p, s in cls.ports.items()
        ]
        return {
            "name": cls.skill_name,
            "summary": doc.splitlines()[0] if doc else "",
            "doc": doc,
            "params": params,
            "ports": ports,
        }
