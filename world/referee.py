"""The referee: ground truth of every object, arm-furniture collisions, and the 2018 P&G scoresheet.

It reads pybullet directly and is never handed to skills. The world calls `check()` every few physics steps.

Object states: `in_gripper` (held by the assisted grasp), `on_table`, `lower_rack`, `upper_rack`, `basket`,
`tray`, `on_floor`, `elsewhere` (on the door, the worktop, the robot, in the air...).

Safe placing (2018 rules: "dumped or dropped objects are not scored"): an object counts in a region only once it
has come to rest there (slower than `rest_speed` for `rest_time`), not while it falls or is held, and only if
it was let go at most `max_drop_height` above where it came to rest. Being in a region means: its centre of mass
over the region's footprint and above its floor, its lowest point below the rim, and its bounding box inside the
footprint (2 cm of slack), so an object lying across a rack's edge is not in the rack.

Scoresheet items that apply (RoboCup@Home 2018, P&G Dishwasher Challenge): tableware into a rack 40 each,
cutlery into the basket 40 each; the tray alternative, tableware 30 and cutlery 35 each; autonomously leaving
the arena 10; autonomously opening the dishwasher 50 only when the door started closed and the tree has a door
skill. Not applicable here: putting the tray into the dishwasher (no skill moves the tray), the Cascade Pod
and cleaning the spot (not simulated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from robots.body import Region
from world import tableware
from world.geometry import point_polygon_distance
from world.tableware import Material

if TYPE_CHECKING:
    from world.build import World

REGION_ORDER = ("basket", "tray", "lower_rack", "upper_rack")
TABLEWARE = ("dish", "bowl", "glass")
AABB_SLACK = 0.02
NEAR_HAND = 0.10  # m: a gripper closure this close to an object is an attempt on it
# An object that moved less than this (m, and about 0.2 deg) since its place was last worked out is where it was:
# objects resting against each other in a rack never quite sleep.
SAME_PLACE = 2e-4
SAME_TURN = 1e-6  # 1 - |q . q'| of the orientations

POINTS = {
    "tableware into a rack": 40,
    "cutlery into the basket": 40,
    "tableware into the tray": 30,
    "cutlery into the tray": 35,
    "autonomously leaving the arena": 10,
    "autonomously opening the dishwasher": 50,
}


@dataclass
class WorldObject:
    """One object of the trial as the world knows it."""

    id: str
    kind: str
    object_class: str
    colour: str
    body_id: int
    material: Material


@dataclass
class Track:
    """What the referee has seen of one object."""

    state: str = "on_table"
    grasped: bool = False
    attempts: int = 0
    placed_in: str | None = None
    rest_region: str | None = None
    dropped: bool = False
    still_since: float | None = 0.0
    held: bool = False
    release_z: float | None = None


@dataclass
class Contact:
    """An ongoing contact episode between a robot link and a piece of furniture."""

    start: float
    link: str
    other: str
    force: float
    seen: float


@dataclass
class Referee:
    """Ground truth and scoring for one world."""

    world: World
    tracks: dict[str, Track] = field(default_factory=dict)
    collisions: list[dict] = field(default_factory=list)
    _open: dict[tuple[str, str], Contact] = field(default_factory=dict)
    _log_seen: int = 0

    def __post_init__(self) -> None:
        w = self.world
        self.spec = w.scenario.referee
        self.regions: dict[str, Region] = dict(w.dishwasher.scoring_regions)
        self.tracks = {o.id: Track() for o in w.objects}
        self._furniture = {w.furniture.table: "table"}
        for bid in w.dishwasher.body_ids():
            self._furniture[bid] = "dishwasher"
        self._door_start = w.dishwasher.door_angle()
        self._dishwasher_polys = [ob.polygon() for ob in w.obstacles if ob.name.startswith("dishwasher")]
        self._places: dict[str, tuple] = {}  # object id -> (pose, region, state), while it does not move
        self._link_names: dict[int, str] = {}
        if w.spawned is not None:
            self._link_names = {i: name for name, i in w.spawned.link_index.items()}
        self.check(0.0)

    # -- per-step check ----------------------------------------------------------------------------------

    def check(self, now: float) -> None:
        """Update every object's state, rest and placement, the grasp attempts and the collisions."""
        w, spec = self.world, self.spec
        client = w.client
        held = w.body.held_object() if w.body is not None else None
        for obj in w.objects:
            tr = self.tracks[obj.id]
            pose = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=client)
            pos = pose[0]
            if held == obj.body_id:
                tr.state, tr.grasped, tr.held, tr.still_since = "in_gripper", True, True, None
                tr.dropped = False
                continue
            if tr.held:  # just let go
                tr.held, tr.release_z, tr.still_since = False, pos[2], None
            lin, ang = p.getBaseVelocity(obj.body_id, physicsClientId=client)
            still = math.hypot(*lin) < spec.rest_speed and math.hypot(*ang) < spec.rest_angular_speed
            region, tr.state = self._where(obj, pose)
            if not still:
                tr.still_since = None
                continue
            if tr.still_since is None:
                tr.still_since = now
            if now - tr.still_since + 1e-9 < spec.rest_time:
                continue
            # at rest: decide where it lies (once per rest)
            if tr.release_z is not None:
                tr.dropped = region is not None and tr.release_z - pos[2] > spec.max_drop_height
                tr.release_z = None
            tr.rest_region = region
            tr.placed_in = region if region is not None and not tr.dropped else None
        self._attempts()
        self._contacts(now)

    def _where(self, obj: WorldObject, pose) -> tuple[str | None, str]:
        """(scoring region or None, state) of the object at `pose`; reused while the object does not move."""
        known = self._places.get(obj.id)
        if known is not None and _same_pose(known[0], pose):
            return known[1], known[2]
        region = self._region_of(obj, pose)
        where = (pose, region, region or self._place_of(pose[0]))
        self._places[obj.id] = where
        return where[1], where[2]

    def _region_of(self, obj: WorldObject, pose) -> str | None:
        """The scoring region the object lies in, or None.

        In: the centre of mass over the region's footprint and above its floor, the bottom of the object below
        the region's rim, and the object's bounding box within the footprint (AABB_SLACK to spare). The box is
        that of the object's collision geometry at its pose (pybullet's own AABB is up to 4 cm wider).
        """
        pos = pose[0]
        aabb = None
        for name in REGION_ORDER:
            r = self.regions.get(name)
            if r is None:
                continue
            (cx, cy, cz), (sx, sy, sz) = r.center, r.size
            floor, rim = cz - sz / 2, cz + sz / 2
            if not (abs(pos[0] - cx) <= sx / 2 and abs(pos[1] - cy) <= sy / 2 and floor - 0.02 <= pos[2] <= rim + 0.2):
                continue
            if aabb is None:
                aabb = self._extent(obj, pose)
            lo, hi = aabb
            if (
                lo[2] <= rim - 0.005
                and lo[0] >= cx - sx / 2 - AABB_SLACK
                and hi[0] <= cx + sx / 2 + AABB_SLACK
                and lo[1] >= cy - sy / 2 - AABB_SLACK
                and hi[1] <= cy + sy / 2 + AABB_SLACK
            ):
                return name
        return None

    def _extent(self, obj: WorldObject, pose) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the axis-aligned box around the object's collision geometry at `pose`."""
        rot = np.asarray(p.getMatrixFromQuaternion(pose[1]), dtype=float).reshape(3, 3)
        pts = tableware.model(obj.kind).extreme_points @ rot.T + np.asarray(pose[0])
        return pts.min(axis=0), pts.max(axis=0)

    def _place_of(self, pos) -> str:
        """Where an object outside every region is: on the table, on the floor, or elsewhere."""
        table = self.world.scenario.table
        if self.world.on_table_xy(pos) and table.height - 0.01 <= pos[2] <= table.height + 0.25:
            return "on_table"
        if pos[2] < 0.12 and not self._over_dishwasher(pos):
            return "on_floor"
        return "elsewhere"

    def _over_dishwasher(self, pos) -> bool:
        return any(point_polygon_distance(pos[:2], poly) == 0.0 for poly in self._dishwasher_polys)

    def _attempts(self) -> None:
        """Count gripper closures near each object (from the body's grasp log)."""
        body = self.world.body
        log = getattr(body, "grasp_log", None)
        if log is None or len(log) <= self._log_seen:
            return
        for event in log[self._log_seen :]:
            closing = event["event"] in ("grasped", "missed") or (
                event["event"] == "slipped" and "as it closed" in event.get("reason", "")
            )
            if not closing:
                continue
            target = self._by_body(event.get("object")) or self._nearest_to_hand()
            if target is not None:
                self.tracks[target].attempts += 1
        self._log_seen = len(log)

    def _by_body(self, body_id: int | None) -> str | None:
        for o in self.world.objects:
            if o.body_id == body_id:
                return o.id
        return None

    def _nearest_to_hand(self) -> str | None:
        w = self.world
        if w.spawned is None or w.robot is None:
            return None
        link = w.spawned.link_of_frame(w.robot.profile.grasp_frame)
        hand = p.getLinkState(w.spawned.body_id, link, computeForwardKinematics=1, physicsClientId=w.client)[0]
        best, best_d = None, NEAR_HAND
        for o in w.objects:
            lo, hi = p.getAABB(o.body_id, physicsClientId=w.client)
            d = math.dist(hand, [min(max(hand[k], lo[k]), hi[k]) for k in range(3)])
            if d <= best_d:
                best, best_d = o.id, d
        return best

    def _contacts(self, now: float) -> None:
        """Open, extend and close contact episodes between the robot and the furniture."""
        w = self.world
        if w.spawned is None:
            return
        seen: set[tuple[str, str]] = set()
        robot = w.spawned.body_id
        for bid, name in self._furniture.items():
            for c in p.getContactPoints(bodyA=robot, bodyB=bid, physicsClientId=w.client):
                link = self._link_names.get(c[3], str(c[3]))
                key = (link, name)
                force = float(c[9])
                ep = self._open.get(key)
                if ep is None:
                    ep = self._open[key] = Contact(now, link, name, force, now)
                ep.force, ep.seen = max(ep.force, force), now
                seen.add(key)
        for key in [k for k in self._open if k not in seen]:
            self._close(self._open.pop(key))

    def _close(self, ep: Contact) -> None:
        severity = "major" if ep.force > self.spec.major_collision_force else "minor"
        self.collisions.append(
            {
                "time": round(ep.start, 3),
                "link": ep.link,
                "with": ep.other,
                "severity": severity,
                "force": round(ep.force, 1),
                "duration": round(ep.seen - ep.start, 3),
            }
        )

    # -- queries -----------------------------------------------------------------------------------------

    def state_of(self, obj: WorldObject) -> str:
        """The object's current state (see the module doc)."""
        return self.tracks[obj.id].state

    def all_collisions(self) -> list[dict]:
        """Closed contact episodes and the ones still going on."""
        out = list(self.collisions)
        for ep in self._open.values():
            severity = "major" if ep.force > self.spec.major_collision_force else "minor"
            out.append(
                {
                    "time": round(ep.start, 3),
                    "link": ep.link,
                    "with": ep.other,
                    "severity": severity,
                    "force": round(ep.force, 1),
                    "duration": round(ep.seen - ep.start, 3),
                }
            )
        return sorted(out, key=lambda c: c["time"])

    def major_collision(self) -> bool:
        """Whether a major collision happened (the rules stop the run)."""
        return any(c["severity"] == "major" for c in self.all_collisions())

    def outcome(self, obj: WorldObject) -> str:
        """placed, placed_in_tray, wrong_place, dropped, in_gripper, on_table, on_floor or elsewhere."""
        tr = self.tracks[obj.id]
        if tr.state == "in_gripper":
            return "in_gripper"
        if tr.placed_in is not None:
            if tr.placed_in == "tray":
                return "placed_in_tray"
            fits = tr.placed_in == "basket" if obj.object_class == "cutlery" else True
            return "placed" if fits else "wrong_place"
        if tr.dropped and tr.rest_region is not None:
            return "dropped"
        return tr.state if tr.state in ("on_table", "on_floor") else "elsewhere"

    def _item(self, obj: WorldObject) -> tuple[str, int]:
        tr = self.tracks[obj.id]
        where = tr.placed_in if tr.state != "in_gripper" else None
        if obj.object_class in TABLEWARE:
            if where in ("lower_rack", "upper_rack", "basket"):
                return "tableware into a rack", POINTS["tableware into a rack"]
            if where == "tray":
                return "tableware into the tray", POINTS["tableware into the tray"]
            return "tableware into a rack", 0
        if where == "basket":
            return "cutlery into the basket", POINTS["cutlery into the basket"]
        if where == "tray":
            return "cutlery into the tray", POINTS["cutlery into the tray"]
        return "cutlery into the basket", 0

    def report(self, left_arena: bool, door_skill: bool = False) -> dict:
        """The score sheet, per-object outcomes and the collisions (see the module doc for the items)."""
        w = self.world
        self.check(w.time)
        items, total, maximum = [], 0, 0
        for obj in w.objects:
            name, points = self._item(obj)
            items.append({"item": name, "points": points, "object": obj.id})
            total += points
            maximum += (
                POINTS["tableware into a rack"] if obj.object_class in TABLEWARE else POINTS["cutlery into the basket"]
            )
        leave = POINTS["autonomously leaving the arena"]
        items.append({"item": "autonomously leaving the arena", "points": leave if left_arena else 0, "object": None})
        total += leave if left_arena else 0
        maximum += leave
        not_applicable = [
            {"item": "tray into the dishwasher", "reason": "no skill moves the tray"},
            {"item": "Cascade Pod", "reason": "not simulated"},
            {"item": "cleaning the spot", "reason": "not simulated"},
        ]
        door_closed_at_start = self._door_start < 0.2
        if door_skill and door_closed_at_start:
            opened = w.dishwasher.door_angle() > 1.2
            pts = POINTS["autonomously opening the dishwasher"]
            items.append(
                {"item": "autonomously opening the dishwasher", "points": pts if opened else 0, "object": None}
            )
            total += pts if opened else 0
            maximum += pts
        else:
            reason = "the door was open at the start" if not door_closed_at_start else "the tree has no door skill"
            not_applicable.insert(0, {"item": "autonomously opening the dishwasher", "reason": reason})
        objects = []
        for obj in w.objects:
            tr = self.tracks[obj.id]
            objects.append(
                {
                    "id": obj.id,
                    "class": obj.object_class,
                    "kind": obj.kind,
                    "colour": obj.colour,
                    "state": tr.state,
                    "grasped": tr.grasped,
                    "attempts": tr.attempts,
                    "placed_in": tr.placed_in,
                    "outcome": self.outcome(obj),
                }
            )
        return {
            "score": {"total": total, "max": maximum, "items": items, "not_applicable": not_applicable},
            "objects": objects,
            "collisions": self.all_collisions(),
            "faults": w.faults.report(),
            "sensor": {"frames": w.sensor.stats.frames, "dropped": w.sensor.stats.dropped},
        }

    def ground_truth(self) -> list[dict]:
        """Every object's identity and pose (centre of mass, map frame), for scene.json and labels."""
        out = []
        for obj in self.world.objects:
            pos, orn = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=self.world.client)
            out.append(
                {
                    "id": obj.id,
                    "class": obj.object_class,
                    "kind": obj.kind,
                    "colour": obj.colour,
                    "pose": {"xyz": [round(v, 5) for v in pos], "quat": [round(v, 6) for v in orn]},
                    "state": self.tracks[obj.id].state,
                }
            )
        return out


def _same_pose(a, b) -> bool:
    """Whether two (position, quaternion) poses are the same up to `SAME_PLACE` and `SAME_TURN`."""
    (pa, qa), (pb, qb) = a, b
    if abs(pa[0] - pb[0]) > SAME_PLACE or abs(pa[1] - pb[1]) > SAME_PLACE or abs(pa[2] - pb[2]) > SAME_PLACE:
        return False
    return 1.0 - abs(qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]) <= SAME_TURN
