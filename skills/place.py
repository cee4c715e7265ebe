"""Placing: tableware into a rack, cutlery into the basket, let go gently just above the region's floor.

`place` picks the first placing region of a preference list (per kind: glass, other tableware or cutlery) where
the arm can reach a free spot by IK from where the robot stands (optionally after a small base move found by
whole-body IK; in a region, a spot on top of an earlier object only when no free one is reachable there),
spreads the objects placed in one region over a grid of spots, lowers the object slowly until its bottom is
`release_gap` above the region's floor (or above the rim of the bowl a dish is stacked on), opens, and draws
the hand back up. A release from which the object would fall more than `max_drop` is tried only when no gentle
one is possible in any preferred region. Spots that leave room for the tableware still on the table (the
`objects` port: what the last look along the table found) come first.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out
from robots.body import MotionStatus, Pose2D
from skills.action import Abort, ActionParams, ActionSkill, Wait
from skills.clearance import (
    GROW,
    arm_clear_of_boxes,
    dishwasher_boxes_by_name,
    other_boxes,
    path_clear_of_boxes,
    to_map,
)
from skills.kinematics import (
    OUT_OF_REACH,
    PlanningError,
    arm_waypoint,
    current_joints,
    grasp_frame_pose,
    pose_matrix,
    solve_line,
    transit,
)
from skills.perceive import same_object
from skills.perception.objects import PRIORITY
from skills.placing import (
    Coming,
    Held,
    PlacePlan,
    Spot,
    carried_points,
    closing_yaw_map,
    hand_extent,
    held_object,
    inside_regions,
    palm_offset,
    plan_spot,
    room_left,
    rot_z,
    spots,
)

UP = np.array([0.0, 0.0, 1.0])
PLACEMENTS_KEY = "placements"
POSE_DOF = 6  # a hand position and orientation
DEFAULT_SPACING = {"tableware": 0.03, "cutlery": 0.04}  # m between rims; cutlery (no rim) between centres
DOWN_CLEARANCE = 0.04  # m between a carried object and the dishwasher's boxes it is lowered past
REACH_STEP = 0.05  # m: placements leaving room for what is to come rank by how near it would go, in these steps
LOOK_AHEAD = 4  # candidate spots checked for the room they leave: this many times the IK budget, at most
DEFAULT_PREFERENCES = {
    # a glass first into the upper rack, whose low walls a hand holding it from the side can lower it between, and
    # which leaves the lower rack to the wide dish and bowl
    "glass": ["upper_rack", "lower_rack", "rack", "tray"],
    "tableware": ["lower_rack", "rack", "upper_rack", "tray"],
    "cutlery": ["basket", "tray"],
}


def _budget(candidates: list[Spot], n: int) -> list[Spot]:
    """The first `n` free spots, then the first `n` on top of an earlier placement: each gets its IK tries."""
    return [s for s in candidates if not s.on_top][:n] + [s for s in candidates if s.on_top][:n]


def _floor(region) -> float:
    """The map height of a region's floor (the bottom of its box)."""
    return float(region.center[2]) - float(region.size[2]) / 2.0


def allowed(region: str, strategy: str | None) -> bool:
    """Whether the declared strategy places into `region`: the tray only under `tray`, the racks and the basket
    only under `direct`; any region when none is declared."""
    if strategy == "tray":
        return region == "tray"
    if strategy == "direct":
        return region != "tray"
    return True


def kind_of(object_class: str) -> str:
    """`cutlery` for cutlery, `tableware` for dishes, bowls and glasses."""
    return "cutlery" if object_class == "cutlery" else "tableware"


def preference_key(object_class: str, preferences: dict) -> str:
    """The key of `preferences` that lists the regions for `object_class`: `glass` for a glass when given, else
    its kind (`tableware` or `cutlery`)."""
    return "glass" if object_class == "glass" and "glass" in preferences else kind_of(object_class)


@skill("place")
class Place(ActionSkill):
    """Put the held object into the dishwasher: the first reachable region of the preference list for its kind.

    Reads `target` (its class and size) and `grasp` (from `reach`: how deep the object hangs below the grasp
    frame and where its centre is relative to the hand). Writes `placement` ({region, spot [x, y, z]}).
    RUNNING while the arm moves; SUCCESS once the object is released and the hand is back up; FAILURE when no
    preferred region is reachable (the object stays in the hand), a motion fails, or `timeout` passes.
    """

    class Params(ActionParams):
        timeout: float = Field(60.0, ge=0.0, description="sim seconds for the whole placement")
        preferences: dict[str, list[str]] = Field(
            default_factory=lambda: dict(DEFAULT_PREFERENCES),
            description="placing regions to try in order, per kind (tableware, cutlery; glass, when given, for "
            "glasses)",
        )
        release_gap: float = Field(0.03, ge=0.0, description="object bottom this far above the floor at release")
        approach_height: float = Field(0.15, gt=0.0, description="pre-place point this far above the release")
        retreat_height: float = Field(0.15, ge=0.0, description="hand back up this far after releasing")
        speed_scale: float = Field(0.3, gt=0.0, le=1.0, description="speed of the descent")
        spacing: dict[str, float] = Field(
            default_factory=lambda: dict(DEFAULT_SPACING),
            description="gap (m) between the rims of objects in one region (cutlery: centres), per kind",
        )
        margin: float = Field(0.01, ge=0.0, description="object and fingers keep this far from the region's sides (m)")
        step: float = Field(0.015, gt=0.0, description="grid step of the candidate spots (m)")
        max_spots: int = Field(40, ge=1, description="candidate spots checked by IK per region (free, then on top)")
        max_base_spots: int = Field(15, ge=1, description="candidate spots tried with a base move per region (same)")
        max_side_base_spots: int = Field(
            40,
            ge=1,
            description="the same for an object held from the side (a glass): fewer of its spots let the arm in",
        )
        open_width: float | None = Field(
            None, gt=0.0, description="gripper opening to release (m; default: the opening now plus `open_extra`)"
        )
        open_extra: float = Field(0.04, gt=0.0, description="how much wider than now the fingers open to let go")
        settle: float = Field(0.5, ge=0.0, description="sim seconds after opening before the hand goes up")
        base_adjust: float = Field(0.4, ge=0.0, description="largest base move to reach a region (0: none)")
        base_forward: float = Field(
            0.02,
            ge=0.0,
            description="the base may move this far forwards (m), and farther while its footprint keeps "
            "`keep_out_clearance` from the arena map's keep-out areas (up to `base_adjust`)",
        )
        keep_out_clearance: float = Field(
            0.05, ge=0.0, description="gap between the footprint circle and the keep-out areas after a base move (m)"
        )
        base_turn: float = Field(0.8, ge=0.0, description="the base may turn at most this much (rad)")
        side_clearance: float = Field(
            0.1, ge=0.0, description="a side-held object's hand stays this far above the region's walls (m)"
        )
        wall_clearance: float = Field(
            0.015, ge=0.0, description="the palm stays this far above the region's walls when `max_drop` allows (m)"
        )
        side_slack: float = Field(
            0.025,
            ge=0.0,
            description="an object held from the side sits along the fingers only where it was seen: its "
            "footprint keeps this much more room both ways along the approach (m)",
        )
        cutlery_length: float = Field(
            0.19,
            ge=0.0,
            description="cutlery takes at least this much room along its axis (m): perception can see a fork "
            "or spoon short (a few cm of it lost against the table)",
        )
        max_drop: float = Field(
            0.035,
            ge=0.0,
            description="the object may be let go this high above the floor to keep the palm up (m; the referee "
            "counts a fall of more than 5 cm as a drop)",
        )

    ports = {
        "target": In(dict, "/task/target", "the object held"),
        "grasp": In(dict, "/task/grasp", "the grasp executed by reach"),
        "region": In(str, "/task/place_region", "a region to try first (from approach_region)", required=False),
        "strategy": In(str, "/task/strategy", "direct (racks and basket) or tray, as declared", required=False),
        "objects": In(list, "/perception/objects", "what is still on the table, to leave room for", required=False),
        "placement": Out(dict, "/task/placement", "where the object was put"),
    }

    def run(self):
        prm = self.params
        target, grasp = self.read("target"), self.read("grasp")
        names = self.region_names(target)
        self._why: list[str] = []
        odom = self.body.odometry()
        q = current_joints(self.robot, self.body)
        held = self.held(grasp, target)
        self._coming = self.coming(target)
        plan, step = None, None
        for gentle_only in (True, False):  # a release the object falls farther from only when no gentle one is left
            plan = self.find(names, held, odom, q, gentle_only)
            if plan is None and prm.base_adjust > 0:
                step = self.find_with_base(names, held, odom, q, gentle_only)
            if plan is not None or step is not None:
                break
        if plan is None and step is not None:
            lift = self.clear_for_base_move(q, odom, step.base)
            if lift is None:
                raise Abort("the held object cannot be kept clear of the dishwasher for the base move it needs")
            if lift:
                self.feedback_message = "lifting the hand above the dishwasher before the base moves"
                yield self.body.arm.follow(lift)
            self.feedback_message = "moving the base to reach the dishwasher"
            yield self.body.base.move_to(step.base)
            # the same placement from where the base really stopped (the whole-body solution as the seed)
            now = self.body.odometry()
            seed = {**current_joints(self.robot, self.body), **step.above}
            same = Spot(step.spot.hand, 0.0, step.spot.centre, step.spot.on_top, step.spot.rests_on)
            try:
                plan = plan_spot(
                    self.robot,
                    step.region,
                    same,
                    float(step.release[2]),
                    now,
                    seed,
                    rot_z(-now.yaw) @ step.rotation_map,
                    prm.approach_height,
                    prm.retreat_height,
                    clear=self._clear(step.region, now),
                )
            except PlanningError:
                plan = self.find(names, held, now, current_joints(self.robot, self.body))
        if plan is None:
            firsts = {}
            for w in self._why:
                firsts.setdefault(w.split(":")[0], w)
            why = f" ({'; '.join(firsts.values())})" if firsts else ""
            raise Abort(f"no reachable spot in {', '.join(names)} from here{why}")
        self.feedback_message = f"placing into {plan.region}"
        yield self.body.arm.follow(self.transit_to(plan, carried_points(grasp, target)))
        yield self.body.arm.follow(
            [arm_waypoint(self.robot, w) for w in plan.descent[1:]] or [arm_waypoint(self.robot, plan.above)],
            speed_scale=prm.speed_scale,
        )
        # open only as far as letting go needs (a wide-open hand can hit the rack's walls); a blocked finger
        # has let go all the same
        width = prm.open_width
        if width is None:
            width = min(
                float(self.robot.profile.gripper.max_opening), float(self.body.gripper.opening()) + prm.open_extra
            )
        opening = self.body.gripper.open(width)
        while opening.status is MotionStatus.RUNNING:
            yield None
        if prm.settle > 0:
            yield Wait(prm.settle)
        used = self.context.shared.setdefault(PLACEMENTS_KEY, {}).setdefault(plan.region, [])
        region = self.arena.placing_regions[plan.region]
        bottom = plan.spot.rests_on if plan.spot.rests_on is not None else _floor(region)
        top = bottom + float(target.get("height", 0.0))  # its rim: what a dish stacked on it will rest on
        used.append([*(float(v) for v in plan.spot.centre[:2]), held.radius, held.side_grasp, top])
        self.write(
            "placement",
            {"region": plan.region, "spot": plan.release.tolist(), "centre": [float(v) for v in plan.spot.centre]},
        )
        if plan.retreat:
            yield self.body.arm.follow([arm_waypoint(self.robot, w) for w in plan.retreat[1:]])
        self.feedback_message = f"released into {plan.region}"
        return True

    # --- planning ----------------------------------------------------------------------------------------
    def clear_for_base_move(self, q: dict, start: Pose2D, goal: Pose2D, samples: int = 12) -> list[dict] | None:
        """Arm waypoints that keep the arm out of the dishwasher while the base drives from `start` to `goal` with
        the arm held still: none when it already is clear, else the hand straight up to above the dishwasher's
        boxes; None when even that is not clear (or not reachable)."""
        every = list(dishwasher_boxes_by_name(self.arena).values())
        poses = [
            Pose2D(
                start.x + (goal.x - start.x) * t,
                start.y + (goal.y - start.y) * t,
                start.yaw + math.remainder(goal.yaw - start.yaw, 2 * math.pi) * t,
            )
            for t in np.linspace(0.0, 1.0, samples)
        ]

        def clear(qq: dict) -> bool:
            return all(arm_clear_of_boxes(self.robot, qq, pose, every) for pose in poses)

        if clear(q):
            return []
        hand = grasp_frame_pose(self.robot, q)
        top = max(float(hi[2]) for _, hi in every) + self.params.side_clearance
        if hand[2, 3] >= top:
            return None
        try:
            up = solve_line(
                self.robot,
                hand[:3, 3],
                [hand[0, 3], hand[1, 3], top],
                hand[:3, :3],
                q,
                what="lift before the base moves",
                free_axis=hand[:3, :3].T @ UP,
            )
        except PlanningError:
            return None
        if not clear(up[-1]) or not path_clear_of_boxes(self.robot, q, up[1:], start, every):
            return None
        return [arm_waypoint(self.robot, w) for w in up[1:]]

    def transit_to(self, plan: PlacePlan, carried: np.ndarray) -> list[dict]:
        """Arm waypoints from where the arm is to above the spot, keeping the arm and the object it carries
        (`carried`: points in the grasp frame) out of the dishwasher: straight, or first up to the height of
        the pre-place point, or through the profile's ready poses, or to high above the spot and straight down
        (a plate hanging from its rim clears the upper rack's front that way)."""
        robot = self.robot
        q = current_joints(robot, self.body)
        odom = self.body.odometry()
        every, target = self._boxes(plan.region)
        options = []
        hand = grasp_frame_pose(robot, q)
        above = grasp_frame_pose(robot, plan.above)
        top = float(above[2, 3])
        if top > hand[2, 3] + 0.02:  # up first, then over: the space above the dishwasher is the free one
            try:
                up = solve_line(
                    robot,
                    hand[:3, 3],
                    [hand[0, 3], hand[1, 3], top],
                    hand[:3, :3],
                    q,
                    what="lift before placing",
                    free_axis=hand[:3, :3].T @ UP,
                )
                options.append([arm_waypoint(robot, w) for w in up[1:]] + transit(robot, up[-1], plan.above))
            except PlanningError:
                pass
        options.append(transit(robot, q, plan.above))
        for seed in self._seeds(q):
            options.append(transit(robot, q, seed) + transit(robot, seed, plan.above))
        down = self._down_onto(plan, above, carried, odom, every, target)
        if down is not None:
            options.append(transit(robot, q, down[0]) + [arm_waypoint(robot, w) for w in down[1:]])
        for path in options:
            if path_clear_of_boxes(robot, q, path, odom, every, target, carried=carried):
                return path
        return options[0]

    def _down_onto(
        self, plan: PlacePlan, above: np.ndarray, carried: np.ndarray, odom: Pose2D, every, target
    ) -> list[dict] | None:
        """Joint waypoints of a straight line down onto `plan.above` (grasp frame at `above`, base frame) from
        where the carried object clears the tops of the dishwasher's other boxes by `DOWN_CLEARANCE`; None when
        it already does, or no line."""
        if not len(carried):
            return None
        robot = self.robot
        pts = to_map(carried @ above[:3, :3].T + above[:3, 3], odom)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        tops = [
            float(b_hi[2] - GROW)
            for b_lo, b_hi in other_boxes(every, target)
            if np.all(b_lo[:2] <= hi[:2] + GROW) and np.all(b_hi[:2] >= lo[:2] - GROW)
        ]
        rise = max(tops, default=-math.inf) + DOWN_CLEARANCE - float(lo[2])
        if rise <= 0.0:
            return None
        high = above[:3, 3] + rise * UP
        try:  # solved upwards from the pre-place pose, so that the way down ends exactly there
            up = solve_line(robot, above[:3, 3], high, above[:3, :3], plan.above, what="up from the pre-place pose")
        except PlanningError:
            return None
        return up[::-1]

    def region_names(self, target: dict, first: str | None = None, strategy: str | None = None) -> list[str]:
        """The preferred regions for the target's kind that the arena has and the strategy allows (`region`
        port's first; `strategy` None reads the `strategy` port)."""
        prm = self.params
        kind = preference_key(target["class"], prm.preferences)
        if strategy is None and "strategy" in self.keys:
            strategy = self.read("strategy", None)
        names = [n for n in prm.preferences.get(kind, []) if n in self.arena.placing_regions and allowed(n, strategy)]
        first = self.read("region", None) if first is None and "region" in self.keys else first
        if first in names:
            names = [first] + [n for n in names if n != first]
        if not names:
            known = ", ".join(sorted(self.arena.placing_regions)) or "none"
            raise Abort(
                f"no placing region for {kind} among {prm.preferences.get(kind, [])} under the {strategy} "
                f"strategy; the arena has {known}"
            )
        return names

    def release_heights(self, region, held: Held) -> list[float]:
        """Map-frame heights of the grasp point at release to try, the gentlest first.

        The gentlest has the object's bottom `release_gap` above the region's floor. A hand above the object
        (top grasp) may let go higher, to keep its palm `wall_clearance` above the walls, while the object falls
        at most `max_drop`. A hand beside the object (a glass) has the arm behind it at about its height: it
        also tries with the hand `wall_clearance`, then `side_clearance`, above the walls (the top of the
        region's box); the arm's clearance check decides which one is possible. A fall higher than the
        referee's limit scores nothing, so the higher ones come last.
        """
        prm = self.params
        floor = float(region.center[2]) - float(region.size[2]) / 2.0
        walls = floor + float(region.size[2])
        gentle = floor + held.hold_depth + prm.release_gap
        if held.side_grasp:
            return sorted({gentle, max(gentle, walls + prm.wall_clearance), max(gentle, walls + prm.side_clearance)})
        above = walls + prm.wall_clearance - self._palm
        heights = [gentle]
        if gentle < above <= floor + held.hold_depth + prm.max_drop:
            heights.append(above)
        return heights

    def _spots(self, name: str, held: Held, q: dict, odom: Pose2D, z: float) -> list:
        """Candidate spots in region `name` for the object and the part of the hand that goes down between
        the region's walls with it, released with the grasp point at height `z` over the floor (free spots) or
        as much higher as the rim it is stacked on (spots on top, after every free one)."""
        prm = self.params
        region = self.arena.placing_regions[name]
        floor = _floor(region)
        wall_top = floor + float(region.size[2])
        used = self.context.shared.setdefault(PLACEMENTS_KEY, {}).get(name, [])
        keep_out = inside_regions(self.arena.placing_regions, name)
        yaw = closing_yaw_map(self.robot, q, odom)
        spacing = prm.spacing.get(held.kind, DEFAULT_SPACING[held.kind])

        def at(zz: float) -> list[Spot]:
            grown = held.with_hand(hand_extent(self.robot, q, wall_top - zz))
            return spots(region, grown, yaw, used, (odom.x, odom.y), prm.margin, prm.step, spacing, keep_out)

        out = [sp for sp in at(z) if sp.rests_on is None]
        for top in sorted({float(u[4]) for u in used if len(u) > 4 and u[4] is not None}):
            out += [sp for sp in at(z + top - floor) if sp.rests_on is not None and abs(sp.rests_on - top) < 1e-9]
        return out

    def _heights(self, names: list[str], held: Held, gentle_only: bool = False) -> list[tuple[str, float]]:
        """(region, release height) pairs in the order to try: the releases the object falls at most `max_drop`
        from, regions in order, each from its gentlest height; then (unless `gentle_only`) the higher ones."""
        prm = self.params
        pairs = []
        for i, n in enumerate(names):
            region = self.arena.placing_regions[n]
            for j, z in enumerate(self.release_heights(region, held)):
                fall = z - held.hold_depth - _floor(region)
                pairs.append((fall > prm.max_drop + 1e-9, i, j, n, z))
        return [(n, z) for high, _, _, n, z in sorted(pairs) if not (high and gentle_only)]

    def held(self, grasp: dict, target: dict) -> Held:
        """The footprint of the object in the hand and the fingers (`held_object`), cutlery at least
        `cutlery_length` long, an object held from the side with `side_slack` more room along the approach."""
        prm = self.params
        held = held_object(grasp, target, float(self.body.gripper.opening()), min_length=prm.cutlery_length)
        if held.side_grasp and prm.side_slack > 0:
            c0, c1, g0, g1 = held.box
            held = replace(held, box=(c0, c1, g0 - prm.side_slack, g1 + prm.side_slack))
        return held

    def coming(self, target: dict) -> dict[str, list[Coming]]:
        """The tableware still on the table besides the target (the `objects` port), in the order it will be
        picked (by class priority), by the first region each one would be placed into."""
        if "objects" not in self.keys:
            return {}
        records = [
            r
            for r in self.read("objects", None) or []
            if r.get("class") in ("dish", "bowl", "glass") and not same_object(r, target, 0.1, 0.02)
        ]
        records.sort(key=lambda r: float(r.get("priority", PRIORITY.get(r["class"], 1.0))))
        out: dict[str, list[Coming]] = {}
        for r in records:
            try:
                first = self.region_names(r, first="")[0]
            except Abort:
                continue
            out.setdefault(first, []).append(Coming(float(r.get("radius", 0.05)), r["class"] == "glass"))
        return out

    def _leave_room(self, name: str, held: Held, candidates: list[Spot], wanted: int, odom: Pose2D) -> list[Spot]:
        """`candidates` with those that leave room for all the tableware still to come into region `name` first
        (`room_left`), the nearer to the robot at `odom` that room the sooner, then those that leave room for
        fewer; the search stops once `wanted` good ones are found, or `LOOK_AHEAD` times as many are checked (the
        rest keep their order, after them)."""
        coming = getattr(self, "_coming", {}).get(name, [])
        if not coming or held.radius <= 0 or not candidates:
            return candidates
        prm = self.params
        region = self.arena.placing_regions[name]
        used = self.context.shared.setdefault(PLACEMENTS_KEY, {}).get(name, [])
        keep_out = inside_regions(self.arena.placing_regions, name)
        near = (float(odom.x), float(odom.y))
        cache: dict[tuple, tuple[int, float]] = {}
        scored: list[tuple[int, int, int, Spot]] = []
        good = 0
        for i, spot in enumerate(candidates):
            key = (round(float(spot.centre[0]), 2), round(float(spot.centre[1]), 2), spot.on_top)
            if key not in cache:
                me = [float(spot.centre[0]), float(spot.centre[1]), held.radius, held.side_grasp]
                me.append(None if held.side_grasp or spot.on_top else 0.0)  # what may be stacked on it
                cache[key] = room_left(region, [*used, me], coming, prm.margin, keep_out, near=near)
            count, far = cache[key]
            # all of them first; then the nearer to the robot they would go (in steps of `REACH_STEP`), then as
            # ranked before
            scored.append((-count, math.floor(far / REACH_STEP), i, spot))
            good += count == len(coming)
            if good >= wanted or len(scored) >= LOOK_AHEAD * wanted:
                break
        scored.sort(key=lambda t: t[:3])
        return [t[3] for t in scored] + candidates[len(scored) :]

    def _release_z(self, name: str, spot: Spot, z: float) -> float:
        """The release height for `spot` when the object goes on top of an earlier one: `z` (planned over the
        region's floor) raised by the height of that one's rim above the floor."""
        if spot.rests_on is None:
            return z
        return z + spot.rests_on - _floor(self.arena.placing_regions[name])

    def _clear(self, name: str, odom: Pose2D):
        """The predicate `q -> bool`: the arm keeps out of the dishwasher's boxes; the hand may enter `name`."""
        every, target = self._boxes(name)
        return lambda qq: arm_clear_of_boxes(self.robot, qq, odom, every, target)

    def _boxes(self, name: str) -> tuple[list, tuple]:
        """All the dishwasher's boxes, and those the hand may enter placing into `name`: its own and the ones
        around it (the rack the basket stands in)."""
        boxes = dishwasher_boxes_by_name(self.arena)
        lo, hi = boxes[name]
        around = tuple(b for b in boxes.values() if np.all(b[0] <= lo + 1e-9) and np.all(b[1] >= hi - 1e-9))
        return list(boxes.values()), around

    def _seeds(self, q: dict) -> list[dict]:
        return [
            {**q, **self.robot.named_pose(p)} for p in ("pregrasp_high", "home") if p in self.robot.profile.named_poses
        ]

    def _within_reach(
        self, name: str, candidates: list[Spot], z: float, odom: Pose2D, slack: float, base_move: float = 0.0
    ) -> list[Spot]:
        """The spots whose release point (at height `z`) the arm may reach from `odom`, `slack` to spare, after a
        base move that carries the shoulder up to `base_move` sideways; no IK is tried for the others."""
        if not candidates:
            return candidates
        hands = np.array([[*s.hand[:2], z] for s in candidates])
        base = (hands - [odom.x, odom.y, 0.0]) @ odom.matrix()[:3, :3]  # into the base frame
        beyond = self.robot.arm_reach.beyond(base, slack, base_move)
        kept = [s for s, out in zip(candidates, beyond, strict=True) if not out]
        if not kept:
            self._why.append(f"{name}: every free spot is out of the arm's reach from here")
        return kept

    def find(self, names: list[str], held: Held, odom: Pose2D, q: dict, gentle_only: bool = False) -> PlacePlan | None:
        """The first reachable placement, regions in order, from `odom` with the arm at `q`; None if none
        (`gentle_only`: none the object would fall from farther than `max_drop`).

        None at once for an arm of fewer than 6 joints (HSR's 5): it meets a release pose, position and heading,
        from a fixed base only by chance, so the search is left to `find_with_base`.
        """
        prm = self.params
        if len(self.robot.group_joints) < POSE_DOF:
            self._why.append("the arm alone: its joints cannot meet a hand position and heading from a fixed base")
            return None
        self._palm = palm_offset(self.robot, q)
        rot = grasp_frame_pose(self.robot, q)[:3, :3]
        for name, z in self._heights(names, held, gentle_only):
            candidates = self._spots(name, held, q, odom, z)
            if not candidates:
                c0, c1, g0, g1 = held.box
                self._why.append(
                    f"{name}: no free spot for the object and fingers ({c1 - c0:.2f} x {g1 - g0:.2f} m, hand "
                    "not counted)"
                )
            candidates = self._within_reach(name, candidates, z, odom, OUT_OF_REACH)
            candidates = self._leave_room(name, held, candidates, prm.max_spots, odom)
            for spot in _budget(candidates, prm.max_spots):
                try:
                    return plan_spot(
                        self.robot,
                        name,
                        spot,
                        self._release_z(name, spot, z),
                        odom,
                        q,
                        rot,
                        prm.approach_height,
                        prm.retreat_height,
                        clear=self._clear(name, odom),
                        extra_seeds=self._seeds(q),
                    )
                except PlanningError as exc:
                    self._why.append(f"{name}: {exc}")
        return None

    def find_with_base(
        self, names: list[str], held: Held, odom: Pose2D, q: dict, gentle_only: bool = False
    ) -> PlacePlan | None:
        """A placement after a small base move (whole-body IK for the release pose, then the fixed-base plan
        checked from there); its `base` is the base goal. None if none (`gentle_only`: as in `find`).

        The base steps sideways, backs off or turns, and moves forwards (into the dishwasher it faces) only
        `base_forward`, or farther while its footprint keeps `keep_out_clearance` from the arena map's keep-out
        areas (the dishwasher and its open door).
        """
        robot, prm = self.robot, self.params
        self._palm = palm_offset(robot, q)
        rot_now = grasp_frame_pose(robot, q)[:3, :3]
        d = prm.base_adjust
        footprint = float(robot.profile.base.footprint_radius)
        room = self.arena.keep_out_distance(odom.x, odom.y)
        forward = max(prm.base_forward, min(d, room - footprint - prm.keep_out_clearance))
        bounds = ((-d, forward), (-d, d), (-prm.base_turn, prm.base_turn))  # in the robot's own frame
        reach = robot.arm_reach
        shoulder_moves = math.hypot(max(d, forward), d) + float(np.linalg.norm(reach.high[:2]) * prm.base_turn)
        budget = prm.max_side_base_spots if held.side_grasp else prm.max_base_spots
        for name, z0 in self._heights(names, held, gentle_only):
            candidates = self._within_reach(
                name, self._spots(name, held, q, odom, z0), z0, odom, OUT_OF_REACH, shoulder_moves
            )
            candidates = self._leave_room(name, held, candidates, budget, odom)
            for spot in _budget(candidates, budget):
                z = self._release_z(name, spot, z0)
                release = odom.inverse_transform_point([spot.hand[0], spot.hand[1], z])
                rot = rot_z(spot.turn) @ rot_now
                res = robot.solve_ik(
                    pose_matrix(release, rot),
                    seed=q,
                    base="planar",
                    base_seed=Pose2D(0.0, 0.0, 0.0),
                    base_bounds=bounds,
                    give_up_beyond=OUT_OF_REACH,
                )
                if not res.success or res.base is None:
                    continue
                st = res.base
                p = odom.transform_point([st.x, st.y, 0.0])
                goal = Pose2D(float(p[0]), float(p[1]), odom.yaw + st.yaw)
                if st.x > prm.base_forward + 1e-6 and (
                    self.arena.keep_out_distance(goal.x, goal.y) < footprint + prm.keep_out_clearance - 1e-3
                ):
                    continue  # farther forwards than `base_forward` only while clear of the keep-out areas
                rot_goal = rot_z(-st.yaw) @ rot_now  # the hand as now, seen from the moved base
                try:
                    return plan_spot(
                        robot,
                        name,
                        spot,
                        z,
                        goal,
                        {**q, **res.joints},
                        rot_goal,
                        prm.approach_height,
                        prm.retreat_height,
                        clear=self._clear(name, goal),
                        extra_seeds=self._seeds(q),
                    )
                except PlanningError:
                    continue
        return None


@skill("approach_region")
class ApproachRegion(ActionSkill):
    """Drive to the dishwasher place from which the arm reaches the object's preferred placing region.

    For each region of the preference list of the object's kind (tableware or cutlery) in order, and each of the
    candidate `places` of the arena map (e.g. in front of the door, beside the dishwasher), checks by IK with the
    hand as it holds the object now whether a free spot of the region is reachable from there; drives to the
    first place that works. Reads `target` and `grasp`. Writes `region` (the region name it chose). RUNNING
    while driving; SUCCESS there; FAILURE when no candidate place is in the arena map, the drive is blocked, or
    `timeout` passes. When no place reaches any region, it drives to the first place and writes no region
    (`place` then tries a small base move). Writes `place`, the name of the place it drove to.
    """

    class Params(ActionParams):
        timeout: float = Field(90.0, ge=0.0, description="sim seconds to get there")
        places: list[str] = Field(["dishwasher", "dishwasher_side"], description="candidate places, in order")
        preferences: dict[str, list[str]] = Field(
            default_factory=lambda: dict(DEFAULT_PREFERENCES), description="as in place"
        )
        release_gap: float = Field(0.03, ge=0.0, description="as in place")
        approach_height: float = Field(0.15, gt=0.0, description="as in place")
        spacing: dict[str, float] = Field(default_factory=lambda: dict(DEFAULT_SPACING), description="as in place")
        margin: float = Field(0.01, ge=0.0, description="as in place")
        base_adjust: bool = Field(True, description="also count regions reachable after place's small base move")

    ports = {
        "target": In(dict, "/task/target", "the object held"),
        "grasp": In(dict, "/task/grasp", "the grasp executed by reach"),
        "region": Out(str, "/task/place_region", "the region chosen"),
        "place": Out(str, "/task/place_from", "the named place it drove to"),
        "strategy": In(str, "/task/strategy", "direct (racks and basket) or tray, as declared", required=False),
    }

    def run(self):
        prm = self.params
        target, grasp = self.read("target"), self.read("grasp")
        places = [p for p in prm.places if p in self.arena.places]
        if not places:
            raise Abort(
                f"none of the places {prm.places} is in the arena map (it has {', '.join(sorted(self.arena.places))})"
            )
        planner = Place(
            f"{self.name}/check",
            params=Place.Params(
                preferences=prm.preferences,
                release_gap=prm.release_gap,
                approach_height=prm.approach_height,
                spacing=prm.spacing,
                margin=prm.margin,
            ),
        )
        planner.context = self.context
        planner._why = []
        regions = planner.region_names(target, first="", strategy=self.read("strategy", None))
        q = current_joints(self.robot, self.body)
        held = planner.held(grasp, target)
        planner._coming = planner.coming(target)
        goal, chosen, where = self.arena.places[places[0]], None, places[0]
        for gentle_only in (True, False):  # a place with a gentle release into any region first
            for region in regions:
                for name in places:
                    at = self.arena.places[name]
                    if planner.find([region], held, at, q, gentle_only) is not None or (
                        prm.base_adjust and planner.find_with_base([region], held, at, q, gentle_only) is not None
                    ):
                        goal, chosen, where = at, region, name
                        break
                if chosen is not None:
                    break
            if chosen is not None:
                break
        if chosen is not None:
            self.write("region", chosen)
        self.write("place", where)
        self.feedback_message = f"driving to place into {chosen or 'the dishwasher'}"
        odom = self.body.odometry()
        if math.hypot(goal.x - odom.x, goal.y - odom.y) > 0.01 or abs(goal.yaw - odom.yaw) > 0.02:
            yield self.body.base.move_to(goal)
        return True
