"""Small fake skills and a fake world for the executive tests: no physics, deterministic, fast.

The skills are registered under names starting with `t_` so they cannot clash with the project's skills.
"""

from __future__ import annotations

import numpy as np
from py_trees.common import Status
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out, Skill, SkillParams
from robots.body import ArenaMap, Pose2D

EVENTS: list[tuple[str, str, str]] = []  # (skill name, event, detail): initialise / terminate / update


def reset_events() -> None:
    EVENTS.clear()


@skill("t_move")
class FakeMove(Skill):
    """Start a motion that takes `duration` sim seconds; RUNNING until then, SUCCESS after; cancel on halt."""

    class Params(SkillParams):
        duration: float = Field(1.0, ge=0)
        fail: bool = False

    def initialise(self) -> None:
        self.until = self.clock.now() + self.params.duration
        self.body.started.append(self.name)
        EVENTS.append((self.name, "initialise", f"{self.clock.now():.3f}"))

    def update(self) -> Status:
        if self.clock.now() >= self.until - 1e-9:
            return Status.FAILURE if self.params.fail else Status.SUCCESS
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        EVENTS.append((self.name, "terminate", new_status.name))
        if new_status == Status.INVALID:
            self.body.cancelled.append(self.name)
        elif new_status == Status.SUCCESS:
            self.body.finished.append(self.name)


@skill("t_write")
class FakeWrite(Skill):
    """Write `value` to the `out` port; SUCCESS."""

    class Params(SkillParams):
        value: int = 1

    ports = {"out": Out(int, "/t/value")}

    def update(self) -> Status:
        self.write("out", self.params.value)
        return Status.SUCCESS


@skill("t_read")
class FakeRead(Skill):
    """Read the `inp` port (an int); SUCCESS when it is positive, else FAILURE."""

    ports = {"inp": In(int, "/t/value")}

    def update(self) -> Status:
        return Status.SUCCESS if self.read("inp") > 0 else Status.FAILURE


@skill("t_read_optional")
class FakeReadOptional(Skill):
    """Read the optional `inp` port; SUCCESS whether or not it is set."""

    ports = {"inp": In(int, "/t/maybe", required=False)}

    def update(self) -> Status:
        self.read("inp", None)
        return Status.SUCCESS


@skill("t_list_reader")
class FakeListReader(Skill):
    """Read a list from `inp` (a type that clashes with t_write's int)."""

    ports = {"inp": In(list, "/t/value")}

    def update(self) -> Status:
        return Status.SUCCESS


@skill("t_count")
class FakeCount(Skill):
    """FAILURE for the first `failures` ticks it is entered, then SUCCESS (counts in context.shared)."""

    class Params(SkillParams):
        failures: int = 0

    def update(self) -> Status:
        n = self.context.shared.get(self.name, 0)
        self.context.shared[self.name] = n + 1
        EVENTS.append((self.name, "update", str(n)))
        return Status.FAILURE if n < self.params.failures else Status.SUCCESS


@skill("t_boom")
class FakeBoom(Skill):
    """Raise in update (a bug in a skill)."""

    def update(self) -> Status:
        raise ZeroDivisionError("boom")


@skill("t_interrupt")
class FakeInterrupt(Skill):
    """Raise KeyboardInterrupt after `after` sim seconds (a user pressing Ctrl-C mid-run)."""

    class Params(SkillParams):
        after: float = 1.0

    def update(self) -> Status:
        if self.clock.now() >= self.params.after - 1e-9:
            raise KeyboardInterrupt
        return Status.RUNNING


@skill("t_snap")
class FakeSnap(Skill):
    """Save a small image through the artifact store; SUCCESS."""

    def update(self) -> Status:
        img = np.zeros((8, 8, 3), np.uint8)
        img[:, :, 0] = 200
        self.context.artifacts.save_image("camera", img, caption="a red square")
        return Status.SUCCESS


@skill("t_detect")
class FakeDetect(Skill):
    """Write one map-frame detection record, like perceive_table does."""

    ports = {"objects": Out(list, "/perception/objects")}

    def update(self) -> Status:
        self.write("objects", [{"class": "bowl", "colour": "red", "centroid": [1.01, 0.0, 0.8]}])
        return Status.SUCCESS


class FakeBody:
    """Records the motions of `t_move`: started, finished (ran their whole duration) and cancelled (halted)."""

    def __init__(self) -> None:
        self.started: list[str] = []
        self.finished: list[str] = []
        self.cancelled: list[str] = []

    def odometry(self) -> Pose2D:
        return Pose2D(0.0, 0.0, 0.0)


class FakeReferee:
    """The referee's side of a trial: the score from what the fake world saw, the declared strategy, and a
    stop after `stop_after` world steps (None: never), as a major collision would stop it."""

    def __init__(self, world: FakeWorld) -> None:
        self.world = world
        self.left_arena = None
        self.rulebook = None
        self.strategies: list[str] = []
        self.stop_after: int | None = None

    def declare_strategy(self, strategy: str) -> None:
        self.strategies.append(strategy)

    def stop_reason(self) -> str | None:
        if self.stop_after is not None and self.world.steps >= self.stop_after:
            return f"major collision: test_link hit the table at step {self.stop_after}"
        return None

    def ground_truth(self) -> list[dict]:
        return [
            {
                "id": "dish_1",
                "class": "dish",
                "kind": "tableware",
                "colour": "red",
                "pose": {"xyz": [1.0, 0.0, 0.8], "quat": [0, 0, 0, 1]},
            }
        ]

    GRASP_POINTS = 10
    LEAVE_POINTS = 5

    def report(self, left_arena: bool, rulebook=None) -> dict:
        """The score from what the world saw: the dish counts as grasped once a `t_move` motion ran to its end
        (GRASP_POINTS, once), leaving the arena adds LEAVE_POINTS; a halted motion grasps nothing."""
        self.left_arena, self.rulebook = left_arena, rulebook
        body = self.world.body
        grasped = bool(body.finished)
        items = []
        if grasped:
            items.append({"item": "grasp", "points": self.GRASP_POINTS, "object": "dish_1"})
        if left_arena:
            items.append({"item": "leave the arena", "points": self.LEAVE_POINTS, "object": None})
        return {
            "score": {
                "total": sum(i["points"] for i in items),
                "max": 100,
                "items": items,
            },
            "objects": [
                {
                    "id": "dish_1",
                    "class": "dish",
                    "kind": "tableware",
                    "colour": "red",
                    "state": "gripper" if grasped else "table",
                    "grasped": grasped,
                    "attempts": len(body.started),
                    "placed_in": None,
                    "outcome": "grasped" if grasped else "on_table",
                }
            ],
            "collisions": [],
        }


class FakeWorld:
    """Implements the parts of `world.World` the runner uses; counts steps."""

    instances: list[FakeWorld] = []

    def __init__(self, scenario=None, robot="hsr", seed=0, faults=None, gui=False) -> None:
        self.time = 0.0
        self.steps = 0
        self.seed = seed
        self.robot = None
        self.body = FakeBody()
        self.arena = ArenaMap(
            places={"exit": Pose2D(5.0, 0.0, 0.0)},
            table_height=0.72,
            table_center=(1.0, 0.0),
            table_size=(0.8, 1.2),
        )
        self.referee = FakeReferee(self)
        self.closed = False
        FakeWorld.instances.append(self)

    def step(self, dt: float) -> None:
        self.time += dt
        self.steps += 1

    def observer_image(self, width: int = 640, height: int = 480) -> np.ndarray:
        return np.full((height, width, 3), 90, np.uint8)

    def close(self) -> None:
        self.closed = True
