"""The tree as data: what the loader reads from a tree file, before any py_trees object exists.

A `TreeSpec` holds the root `NodeSpec`; each node knows its kind, name, options or skill parameters, the
blackboard keys it reads and writes (already resolved through `include` remaps), and where it is written in
which file. Validation (`executive.validation`) works on this; `executive.loader.build_tree` turns it into
py_trees behaviours.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from executive.errors import Mark


@dataclass(frozen=True)
class KeyUse:
    """One blackboard access declared by a node: the key, its type, and where the tree says so."""

    key: str
    type: Any
    port: str
    mark: Mark
    required: bool = True


@dataclass
class NodeSpec:
    """One node of a tree file (an `include` is replaced by the root of the included tree)."""

    kind: str  # a composite or decorator kind, "skill", or "error" (a node that could not be read)
    name: str
    mark: Mark
    options: dict[str, Any] = field(default_factory=dict)
    children: list[NodeSpec] = field(default_factory=list)
    skill: str = ""
    skill_cls: Any = None
    params: Any = None  # the skill's validated Params instance (None if they were invalid)
    keys: dict[str, str] = field(default_factory=dict)  # skill port -> resolved key
    reads: list[KeyUse] = field(default_factory=list)
    writes: list[KeyUse] = field(default_factory=list)
    writes_before_child: list[KeyUse] = field(default_factory=list)  # e.g. for_each's target
    named: bool = False  # the tree file gave this node a `name:`
    broken: bool = False  # its options or child could not be read (the tree will not build)
    include: str = ""  # on the root of an included tree: the file it comes from
    namespace: str = ""

    def iter(self) -> Iterator[NodeSpec]:
        """This node and all below it, parents before children."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    @property
    def category(self) -> str:
        if self.kind == "skill":
            return "skill"
        if self.kind == "error":
            return "error"
        return KINDS[self.kind].category

    def label(self) -> str:
        """`name` plus the kind when they differ, for displays."""
        what = self.skill if self.kind == "skill" else self.kind
        return self.name if self.name == what else f"{self.name} [{what}]"

    def detail(self) -> str:
        """Options or parameters and ports in one short line."""
        parts: list[str] = []
        if self.kind == "skill":
            if self.params is not None:
                given = self.params.model_fields_set
                for k in type(self.params).model_fields:  # in declaration order: the same text in every run
                    if k in given:
                        parts.append(f"{k}={getattr(self.params, k)!r}")
            parts += [
                f"{p}→{k}" if self.skill_cls.ports[p].direction == "out" else f"{p}←{k}" for p, k in self.keys.items()
            ]
        else:
            parts = [f"{k}={v!r}" for k, v in self.options.items() if v is not None]
        return ", ".join(parts)


@dataclass
class TreeSpec:
    """A loaded, validated tree file."""

    name: str
    path: str
    root: NodeSpec
    imports: list[str] = field(default_factory=list)
    inputs: list[str] = field(default_factory=list)  # keys an including tree must write (see `inputs:`)
    control_rate: float | None = None
    description: str = ""
    files: list[str] = field(default_factory=list)  # the main file and every included file
    strategy: str | None = None  # direct | tray | profile (None: the profile's), declared to the referee
    local_imports: list[str] = field(default_factory=list)  # `imports:` loaded from beside a tree file

    def nodes(self) -> list[NodeSpec]:
        return list(self.root.iter())


# --- built-in node kinds and their options ------------------------------------------------------------


class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class SequenceOptions(_Options):
    memory: bool = Field(True, description="resume at the RUNNING child (true) or re-tick from the first (false)")


class SelectorOptions(_Options):
    memory: bool = Field(True, description="resume at the RUNNING child (true) or re-check from the first (false)")


class ParallelOptions(_Options):
    policy: Literal["success_on_all", "success_on_one", "success_on_selected"] = "success_on_all"
    synchronise: bool = Field(True, description="skip children that already succeeded (all/selected policies)")
    selected: list[str] | None = Field(None, description="names of the children that must succeed (selected)")


class RetryOptions(_Options):
    attempts: Annotated[int, Field(ge=1, description="how many times the child may run in all")]


class RepeatOptions(_Options):
    count: Annotated[int, Field(ge=-1, description="successes needed; -1 repeats forever")]


class TimeoutOptions(_Options):
    seconds: Annotated[float, Field(gt=0, description="sim seconds before the child is stopped")]


class DelayOptions(_Options):
    seconds: Annotated[float, Field(ge=0, description="sim seconds to wait before ticking the child")]


class OneShotOptions(_Options):
    policy: Literal["on_completion", "on_successful_completion"] = "on_successful_completion"


class ConditionOptions(_Options):
    status: Literal["success", "failure", "running"] = Field("success", description="the child status awaited")


class EternalGuardOptions(_Options):
    key: str = Field(description="blackboard key checked before every tick")
    equals: Any = Field(None, description="expected value; omit to require a truthy value")


class StatusToBlackboardOptions(_Options):
    key: str = Field(description="blackboard key that receives the child's status")


class ForEachOptions(_Options):
    source: str = Field(description="blackboard key of a list to iterate")
    target: str = Field(description="blackboard key set to each item in turn")


class IncludeOptions(_Options):
    file: str = Field(description="path of the tree file, relative to this file")
    remap: dict[str, str] = Field(default_factory=dict, description="subtree key -> key in this tree")


class NoOptions(_Options):
    pass


@dataclass(frozen=True)
class Kind:
    name: str
    category: str  # composite | decorator | include
    options: type[BaseModel]
    summary: str


_KIND_LIST = [
    Kind("sequence", "composite", SequenceOptions, "tick children in order; fail at the first failure"),
    Kind("selector", "composite", SelectorOptions, "tick children in order; succeed at the first success"),
    Kind("parallel", "composite", ParallelOptions, "tick all children every tick; outcome by `policy`"),
    Kind("retry", "decorator", RetryOptions, "run the child again after FAILURE, `attempts` times in all"),
    Kind("repeat", "decorator", RepeatOptions, "run the child again after SUCCESS until `count` successes"),
    Kind("timeout", "decorator", TimeoutOptions, "FAILURE when the child runs longer than `seconds` (sim time)"),
    Kind("delay", "decorator", DelayOptions, "wait `seconds` (sim time), then tick the child"),
    Kind("inverter", "decorator", NoOptions, "SUCCESS <-> FAILURE"),
    Kind("failure_is_success", "decorator", NoOptions, "FAILURE becomes SUCCESS"),
    Kind("failure_is_running", "decorator", NoOptions, "FAILURE becomes RUNNING"),
    Kind("running_is_failure", "decorator", NoOptions, "RUNNING becomes FAILURE"),
    Kind("running_is_success", "decorator", NoOptions, "RUNNING becomes SUCCESS"),
    Kind("success_is_failure", "decorator", NoOptions, "SUCCESS becomes FAILURE"),
    Kind("success_is_running", "decorator", NoOptions, "SUCCESS becomes RUNNING"),
    Kind("pass_through", "decorator", NoOptions, "the child's status unchanged"),
    Kind("one_shot", "decorator", OneShotOptions, "run the child to completion once, then keep its result"),
    Kind("condition", "decorator", ConditionOptions, "RUNNING until the child returns `status`, then SUCCESS"),
    Kind(
        "eternal_guard",
        "decorator",
        EternalGuardOptions,
        "before every tick check blackboard `key`; stop the child and fail when it does not hold",
    ),
    Kind(
        "status_to_blackboard",
        "decorator",
        StatusToBlackboardOptions,
        "the child's status, also written to blackboard `key`",
    ),
    Kind("for_each", "decorator", ForEachOptions, "run the child once per item of the list at `source`"),
    Kind("include", "include", IncludeOptions, "insert another tree file, with blackboard `remap`"),
]
KINDS: dict[str, Kind] = {k.name: k for k in _KIND_LIST}
