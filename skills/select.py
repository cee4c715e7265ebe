"""Choosing what to pick, and keeping the choice attached to the same physical object across detections."""

from __future__ import annotations

import math
from typing import Literal

from py_trees.common import Status
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out, Skill, SkillParams
from skills.perception.objects import PRIORITY
from skills.tabletop import associate, failures_of


def target_score(record: dict, robot_xy, priority_weight: float, distance_weight: float, mode: str = "sum") -> float:
    """The paper's choice: the class's priority constant combined with the robot-object distance (lower first).

    `sum`: priority_weight * priority + distance_weight * distance. `product` (the Pumas' code, which sorts by
    centroid distance times the class rate): priority**priority_weight * distance**distance_weight.
    """
    prio = float(record.get("priority", PRIORITY.get(record["class"], 1.0)))
    dist = math.dist(robot_xy, record["centroid"][:2])
    if mode == "product":
        return (prio**priority_weight) * (max(dist, 1e-6) ** distance_weight)
    return priority_weight * prio + distance_weight * dist


@skill("select_target")
class SelectTarget(Skill):
    """Choose the next object to pick: the priority constant combined with the robot-object distance.

    Reads `objects` (map-frame records from `perceive_table`) and the run's per-object failure counts
    (`SkillContext.shared`). Writes `target` (the chosen record, with its `score` and `failures`). SUCCESS with a
    target; FAILURE when no object is left that failed fewer than `max_failures` times (the table is clear, or
    everything left has been given up).
    """

    class Params(SkillParams):
        priority_weight: float = Field(1.0, ge=0.0, description="weight of the class priority constant")
        distance_weight: float = Field(1.0, ge=0.0, description="weight of the robot-object distance (per m)")
        mode: Literal["sum", "product"] = Field("sum", description="how the two are combined")
        max_failures: int = Field(3, ge=1, description="skip objects whose picking failed this often")
        failure_radius: float = Field(0.1, gt=0.0, description="same object if within this distance (m)")
        classes: list[str] | None = Field(None, description="only these classes (default: all)")
        priorities: dict[Literal["glass", "dish", "bowl", "cutlery"], float] | None = Field(
            None, description="priority constant per class, in place of the one perception gives (lower first)"
        )

    ports = {
        "objects": In(list, "/perception/objects", "map-frame object records"),
        "target": Out(dict, "/task/target", "the chosen object record"),
    }

    def update(self) -> Status:
        prm = self.params
        objects = self.read("objects", [])
        odom = self.body.odometry()
        shared = self.context.shared
        candidates = []
        skipped = 0
        for rec in objects:
            if prm.classes is not None and rec["class"] not in prm.classes:
                continue
            fails = failures_of(shared, rec, prm.failure_radius)
            if fails >= prm.max_failures:
                skipped += 1
                continue
            if prm.priorities and rec["class"] in prm.priorities:
                rec = {**rec, "priority": prm.priorities[rec["class"]]}
            score = target_score(rec, (odom.x, odom.y), prm.priority_weight, prm.distance_weight, prm.mode)
            candidates.append((score, len(candidates), rec, fails))
        if not candidates:
            self.feedback_message = (
                f"nothing left to pick ({skipped} object(s) given up after {prm.max_failures} failures)"
                if skipped
                else "no object on the table"
            )
            return Status.FAILURE
        score, _, rec, fails = min(candidates, key=lambda c: (c[0], c[1]))
        chosen = dict(rec)
        chosen["score"] = float(score)
        chosen["failures"] = int(fails)
        self.write("target", chosen)
        self.feedback_message = f"{rec['colour']} {rec['class']} (score {score:.2f}, {fails} failure(s) so far)"
        return Status.SUCCESS


@skill("update_target")
class UpdateTarget(Skill):
    """Re-associate the target with a fresh detection (after driving close, as the paper's team re-perceived).

    Reads `target` (the record chosen earlier) and `objects` (a newer detection). Writes `target`: the newer
    record of the same class and colour nearest to the old centroid within `max_distance` (else of the same
    colour: seen from close up, the classifier may change its mind), replacing the old one (its selection
    `score` and `failures` are carried over); a newer record that is only partly in view (`truncated`), or much
    shorter along its main axis than the old one, does not replace a whole one. SUCCESS when found; FAILURE
    when the object is not seen any more (with `keep_if_missing`, SUCCESS and the old target stays).
    """

    class Params(SkillParams):
        max_distance: float = Field(0.12, gt=0.0, description="largest centroid shift accepted (m)")
        same_class: bool = Field(
            True,
            description="require the same class (the classifier may change its mind "
            "from close up; false accepts any class of the same colour)",
        )
        keep_if_missing: bool = Field(False, description="keep the old target when nothing matches")
        min_length_ratio: float = Field(
            0.6,
            ge=0.0,
            le=1.0,
            description="a newer record shorter along its main axis than this fraction of the old one is only part "
            "of the object (a highlight cut it) and does not replace it",
        )

    ports = {
        "target": In(dict, "/task/target", "the target to update"),
        "objects": In(list, "/perception/objects", "the newer detections"),
        "updated": Out(dict, "/task/target", "where the updated target goes (normally the same key)"),
    }

    def update(self) -> Status:
        old = self.read("target")
        objects = self.read("objects", [])
        match = associate(objects, old, self.params.max_distance, same_class=self.params.same_class)
        if match is None and self.params.same_class:
            # from close up the class may differ: the same colour at the same place is the same object
            match = associate(objects, old, self.params.max_distance, same_class=False)
        if match is None:
            if self.params.keep_if_missing:
                self.write("updated", old)
                self.feedback_message = "not seen again; keeping the earlier detection"
                return Status.SUCCESS
            self.feedback_message = f"the {old['colour']} {old['class']} is not seen near where it was"
            return Status.FAILURE
        if match.get("truncated") and not old.get("truncated"):
            # cut by the image border or hidden in part by the robot's own arm: its class and centroid are
            # those of the visible part, the earlier whole view is the better record
            self.write("updated", old)
            self.feedback_message = f"the {old['colour']} object is only partly in view; keeping the earlier detection"
            return Status.SUCCESS
        if match["length"] < self.params.min_length_ratio * old["length"]:
            # a highlight on glossy plastic can take the colour off part of an object (a fork's handle seen from
            # close up): the centroid and axis are those of the rest
            self.write("updated", old)
            self.feedback_message = (
                f"the {old['colour']} object looks {match['length'] * 100:.0f} cm long now against "
                f"{old['length'] * 100:.0f} cm before; keeping the earlier detection"
            )
            return Status.SUCCESS
        new = dict(match)
        for k in ("score", "failures"):
            if k in old:
                new[k] = old[k]
        self.write("updated", new)
        shift = math.dist(new["centroid"][:2], old["centroid"][:2])
        self.feedback_message = f"{new['colour']} {new['class']} re-detected {shift * 100:.1f} cm from before"
        return Status.SUCCESS
