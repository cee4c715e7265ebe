"""The referee: ground truth of every object, arm-furniture collisions, and the score sheet of a rulebook.

It reads pybullet directly and is never handed to skills. The world calls `check()` every few physics steps.

Object states: `in_gripper` (held by the assisted grasp), `on_table`, `lower_rack`, `upper_rack`, `basket`,
`tray`, `on_floor`, `elsewhere` (on the door, the worktop, the robot, in the air...).

Placing as the referees call it ("dumped or dropped objects are not scored"): an object is placed in a region
only when a placing skill (`referee.placing_skills`, default `place`) opened the fingers while the object was
over the region and in it (its lowest point at most `max_drop_height` above the rim), it came to rest in that
region (slower than `rest_speed` for `rest_time`), and its lowest point fell at most `max_drop_height` from the
release to the rest. An object let go by any other skill (a fallback's `open_gripper`), that slipped out, or that
was dropped scores nothing, wherever it lands. Being in a region means: its centre of mass over the region's
footprint and above its floor, its lowest point below the rim, and its bounding box inside the footprint (2 cm
of slack), so an object lying across a rack's edge is not in the rack. Each release is recorded: who opened the
hand (the acting skill's name, "slip" when physics tore it out, "fault" for an injected slip), the height of
the fall, and the region it was let go in.

Strategy: the sheets of 2018-2024 have the team choose the racks and basket (`direct`) or the tray (`tray`);
the trial's strategy is declared before the run (`declare_strategy`) and locked at the first placing release.
Under `direct`, tableware is placed in a rack and cutlery in the basket; under `tray`, both in the tray.

A major collision (a contact between the robot and the table or dishwasher above `major_collision_force`)
stops the trial, as the referees stop the robot: `stop_reason()` says why, and the score stands as it was.

The score sheet is `world.scoring.score_sheet` applied to the facts gathered here (`facts()`), with the
rulebook given to `report()` (`world/rulebooks/<year>.yaml`).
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
from world.rulebook import Rulebook, load_rulebook
from world.scoring import ObjectFacts, Release, TrialFacts, score_sheet, why_not_placed
from world.tableware import Material

if TYPE_CHECKING:
    from world.build import World

REGION_ORDER = ("basket", "tray", "lower_rack", "upper_rack")
TABLEWARE = ("dish", "bowl", "glass")
STRATEGY_REGIONS = {  # where each kind counts as placed under each strategy
    "direct": {"tableware": ("lower_rack", "upper_rack"), "cutlery": ("basket",)},
    "tray": {"tableware": ("tray",), "cutlery": ("tray",)},
}
AABB_SLACK = 0.02
NEAR_HAND = 0.10  # m: a gripper closure this close to an object is an attempt on it
LIFTED = 0.05  # m: an object held this far above where it rested has been picked
AT_TABLE = 0.35  # m: the base this close to the table's approach place has navigated to the table
DOOR_CLOSED, DOOR_OPEN = 0.2, 1.2  # rad
# An object that moved less than this (m, and about 0.2 deg) since its place was last worked out is where it was:
# objects resting against each other in a rack never quite sleep.
SAME_PLACE = 2e-4
SAME_TURN = 1e-6  # 1 - |q . q'| of the orientations
RELEASE_EVENTS = {"released": None, "lost": "slip", "slipped": "fault"}  # grasp-log event -> release `by`
NOT_IN_THIS_WORLD = {
    "pod_in_compartment": "not attempted: the world has no pod or tab yet",
    "pod_in_dishwasher": "not attempted: the world has no pod or tab yet",
    "pod_picked": "not attempted: the world has no pod or tab yet",
    "spot_cleaned": "not attempted: the world has no dirty spot yet",
    "wiped": "not attempted: the world has no dirty spot yet",
    "spot_smudged": "not incurred: the world has no dirty spot yet",
    "human_help": "not incurred: no person helps in the simulation",
}


def kind_of(object_class: str) -> str:
    """`cutlery` for cutlery, `tableware` for everything else the sheets place."""
    return "cutlery" if object_class == "cutlery" else "tableware"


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
    rest_region: str | None = None  # the region it rests in, whatever let it go
    gentle: bool = False  # its last release was by a placing skill, over a region, and fell at most max_drop_height
    placing: bool = False  # ... and it rests in the region it was let go over
    still_since: float | None = 0.0
    held: bool = False
    rest_low: float | None = None  # z of its lowest point at its last rest
    rest_state: str = "on_table"  # its state at its last rest
    rest_up: float = 1.0  # z of its own up axis at its last rest
    pending: Release | None = None  # let go, not yet at rest
    pending_low: float = 0.0  # z of its lowest point when it was let go
    release: Release | None = None  # the last release, with the height of its fall
    drops: int = 0
    picked_at: float | None = None
    from_floor: bool = False
    touched: tuple[float, str, str] | None = None  # (time, robot link, what the tree was doing) of the last touch
    knocked: str | None = None  # how the robot moved it off the table, without holding it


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
        for o in w.objects:
            pose = p.getBasePositionAndOrientation(o.body_id, physicsClientId=w.client)
            self.tracks[o.id].rest_low = float(self._extent(o, pose)[0][2])
        self._furniture = {w.furniture.table: "table"}
        for bid in w.dishwasher.body_ids():
            self._furniture[bid] = "dishwasher"
        self._door_start = self._door_max = w.dishwasher.door_angle()
        self._dishwasher_polys = [ob.polygon() for ob in w.obstacles if ob.name.startswith("dishwasher")]
        self._places: dict[str, tuple] = {}  # object id -> (pose, region, state), while it does not move
        self._link_names: dict[int, str] = {}
        if w.spawned is not None:
            self._link_names = {i: name for name, i in w.spawned.link_index.items()}
        self.strategy: str | None = None
        self.strategy_note = ""
        self._strategy_locked = False
        self.stop: dict | None = None
        self.reached_table = False
        self.doing = ""  # what the tree is doing, set by the composition root every tick (for the events)
        self.events: list[dict] = []  # what the robot did to objects it did not hold
        self.check(0.0)

    # -- what the team declares ----------------------------------------------------------------------------

    def declare_strategy(self, strategy: str) -> None:
        """The team's strategy (`direct` or `tray`); after the first placing release it can no longer change."""
        if strategy not in STRATEGY_REGIONS:
            raise ValueError(f"unknown strategy {strategy!r}: choose one of {', '.join(STRATEGY_REGIONS)}")
        if self._strategy_locked and strategy != self.strategy:
            self.strategy_note = f"{strategy} declared after the first placement; {self.strategy} stands"
            return
        self.strategy = strategy

    # -- per-step check ----------------------------------------------------------------------------------

    def check(self, now: float) -> None:
        """Update every object's state, rest and placement, the grasp attempts and the collisions."""
        w, spec = self.world, self.spec
        client = w.client
        held = w.body.held_object() if w.body is not None else None
        for obj in w.objects:
            tr = self.tracks[obj.id]
            pose = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=client)
            if held == obj.body_id:
                self._while_held(obj, tr, pose, now)
                continue
            if tr.held:  # just let go
                self._let_go(obj, tr, pose, now)
            lin, ang = p.getBaseVelocity(obj.body_id, physicsClientId=client)
            still = math.hypot(*lin) < spec.rest_speed and math.hypot(*ang) < spec.rest_angular_speed
            before = tr.state
            region, tr.state = self._where(obj, pose)
            if not still:
                self._touches(obj, tr, now)
            if before == "on_table" and tr.state in ("on_floor", "elsewhere") and tr.pending is None:
                self._knocked_off(obj, tr, now)
            if not still:
                tr.still_since = None
                continue
            if tr.still_since is None:
                tr.still_since = now
            if now - tr.still_since + 1e-9 >= spec.rest_time:
                self._at_rest(obj, tr, pose, region)
        self._attempts()
        self._contacts(now)
        self._robot_and_door()

    def _while_held(self, obj: WorldObject, tr: Track, pose, now: float) -> None:
        """In the hand: it has been picked once it is lifted `LIFTED` above where it rested."""
        tr.state, tr.grasped, tr.held, tr.still_since = "in_gripper", True, True, None
        if tr.picked_at is None and tr.rest_low is not None and self._extent(obj, pose)[0][2] - tr.rest_low >= LIFTED:
            tr.picked_at, tr.from_floor = now, tr.rest_state == "on_floor"

    def _let_go(self, obj: WorldObject, tr: Track, pose, now: float) -> None:
        """The hand no longer holds it: record who let it go, from where, and over which region."""
        tr.held, tr.still_since = False, None
        low = float(self._extent(obj, pose)[0][2])
        by = self._released_by(obj)
        region = self._release_region(obj, pose)
        if by in self.spec.placing_skills and region is not None and not self._strategy_locked:
            self._strategy_locked = True
            if self.strategy is None:
                self.strategy = "tray" if region == "tray" else "direct"
                self.strategy_note = f"no strategy declared: {self.strategy} taken from the first placement"
        tr.pending, tr.pending_low = Release(by=by, time=now, region=region), low

    def _at_rest(self, obj: WorldObject, tr: Track, pose, region: str | None) -> None:
        """Once still for `rest_time`: where it lies, and whether its last release placed it there."""
        low = float(self._extent(obj, pose)[0][2])
        if tr.pending is not None:
            rel = tr.pending
            height = max(0.0, tr.pending_low - low)
            tr.release = Release(by=rel.by, time=rel.time, height_m=height, region=rel.region)
            tr.pending = None
            low_enough = height <= self.spec.max_drop_height + 1e-9
            tr.drops += not low_enough
            tr.gentle = low_enough and rel.by in self.spec.placing_skills and rel.region is not None
        tr.placing = tr.gentle and region is not None and tr.release is not None and region == tr.release.region
        tr.rest_region, tr.rest_low, tr.rest_state = region, low, tr.state
        tr.rest_up = 1.0 - 2.0 * (pose[1][0] ** 2 + pose[1][1] ** 2)  # z of the object's own z axis

    def _touches(self, obj: WorldObject, tr: Track, now: float) -> None:
        """While a loose object moves, remember the robot link touching it (and what the tree was doing)."""
        w = self.world
        if w.spawned is None:
            return
        contacts = p.getContactPoints(bodyA=w.spawned.body_id, bodyB=obj.body_id, physicsClientId=w.client)
        if contacts:
            c = max(contacts, key=lambda c: c[9])
            tr.touched = (now, self._link_names.get(c[3], str(c[3])), self.doing)

    def _knocked_off(self, obj: WorldObject, tr: Track, now: float) -> None:
        """It left the table without being let go: by the robot link that last touched it, if one did."""
        if tr.touched is not None and now - tr.touched[0] <= 2.0:
            t, link, doing = tr.touched
            what = f"knocked off the table by the {link} at {t:.1f} s" + (f" while {doing}" if doing else "")
        else:
            what = f"fell off the table at {now:.1f} s, untouched by the robot"
        tr.knocked = what
        self.events.append({"time": round(now, 3), "object": obj.id, "event": "knocked off", "what": what})

    def _released_by(self, obj: WorldObject) -> str:
        """Who opened the hand on `obj`: the last release event of the body's grasp log about it."""
        log = getattr(self.world.body, "grasp_log", None) or []
        for event in reversed(log):
            if event.get("object") == obj.body_id and event.get("event") in RELEASE_EVENTS:
                named = RELEASE_EVENTS[event["event"]]
                return named or str(event.get("by") or "unknown")
        return "unknown"

    def _release_region(self, obj: WorldObject, pose) -> str | None:
        """The scoring region the object is over and in as it is let go (lowest point at most
        `max_drop_height` above the rim), or None."""
        return self._region_of(obj, pose, above_rim=self.spec.max_drop_height)

    def _robot_and_door(self) -> None:
        """What the sheets judge of the robot and the door: has the base been to the table; how far the door
        has opened."""
        w = self.world
        self._door_max = max(self._door_max, w.dishwasher.door_angle())
        table = w.arena.places.get("table") if w.arena is not None else None
        if self.reached_table or w.spawned is None or table is None:
            return
        x, y, _ = p.getBasePositionAndOrientation(w.spawned.body_id, physicsClientId=w.client)[0]
        self.reached_table = math.hypot(x - table.x, y - table.y) <= AT_TABLE

    def _where(self, obj: WorldObject, pose) -> tuple[str | None, str]:
        """(scoring region or None, state) of the object at `pose`; reused while the object does not move."""
        known = self._places.get(obj.id)
        if known is not None and _same_pose(known[0], pose):
            return known[1], known[2]
        region = self._region_of(obj, pose)
        where = (pose, region, region or self._place_of(pose[0]))
        self._places[obj.id] = where
        return where[1], where[2]

    def _region_of(self, obj: WorldObject, pose, above_rim: float = 0.0) -> str | None:
        """The scoring region the object lies in, or None.

        In: the centre of mass over the region's footprint and above its floor, the bottom of the object below
        the region's rim (up to `above_rim` over it, for a release), and the object's bounding box within the
        footprint (AABB_SLACK to spare). The box is that of the object's collision geometry at its pose
        (pybullet's own AABB is up to 4 cm wider).
        """
        pos = pose[0]
        aabb = None
        for name in REGION_ORDER:
            r = self.regions.get(name)
            if r is None:
                continue
            (cx, cy, cz), (sx, sy, sz) = r.center, r.size
            floor, rim = cz - sz / 2, cz + sz / 2
            if not (
                abs(pos[0] - cx) <= sx / 2
                and abs(pos[1] - cy) <= sy / 2
                and floor - 0.02 <= pos[2] <= rim + 0.2 + above_rim
            ):
                continue
            if aabb is None:
                aabb = self._extent(obj, pose)
            lo, hi = aabb
            if (
                lo[2] <= rim - 0.005 + above_rim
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
                if self.stop is None and force > self.spec.major_collision_force:
                    self.stop = {"time": round(now, 3), "link": link, "with": name, "force": round(force, 1)}
        for key in [k for k in self._open if k not in seen]:
            self.collisions.append(self._episode(self._open.pop(key)))

    # -- queries -----------------------------------------------------------------------------------------

    def state_of(self, obj: WorldObject) -> str:
        """The object's current state (see the module doc)."""
        return self.tracks[obj.id].state

    def all_collisions(self) -> list[dict]:
        """Closed contact episodes and the ones still going on."""
        return sorted([*self.collisions, *(self._episode(ep) for ep in self._open.values())], key=lambda c: c["time"])

    def _episode(self, ep: Contact) -> dict:
        severity = "major" if ep.force > self.spec.major_collision_force else "minor"
        return {
            "time": round(ep.start, 3),
            "link": ep.link,
            "with": ep.other,
            "severity": severity,
            "force": round(ep.force, 1),
            "duration": round(ep.seen - ep.start, 3),
        }

    def major_collision(self) -> bool:
        """Whether a major collision happened (the rules stop the run)."""
        return self.stop is not None or any(c["severity"] == "major" for c in self.all_collisions())

    def stop_reason(self) -> str | None:
        """Why the referee stops the trial (a major collision), or None while it goes on."""
        s = self.stop
        if s is None:
            return None
        return f"major collision: {s['link']} hit the {s['with']} with {s['force']:g} N at {s['time']:.1f} s"

    def placed_in(self, obj: WorldObject) -> str | None:
        """The region the object counts as placed in under the trial's strategy, or None."""
        tr = self.tracks[obj.id]
        if tr.state == "in_gripper" or not tr.placing or tr.rest_region is None:
            return None
        fits = STRATEGY_REGIONS[self.strategy or "direct"][kind_of(obj.object_class)]
        return tr.rest_region if tr.rest_region in fits else None

    def outcome(self, obj: WorldObject) -> str:
        """placed, placed_in_tray, wrong_place, dropped, let_go, in_gripper, on_table, on_floor or elsewhere.

        `wrong_place`: placed gently, but where the strategy does not count it (tableware in the basket);
        `dropped`: its last release fell more than `max_drop_height`; `let_go`: it rests in a region, let go by
        something other than a placing skill or slipped out.
        """
        tr = self.tracks[obj.id]
        if tr.state == "in_gripper":
            return "in_gripper"
        where = self.placed_in(obj)
        if where is not None:
            return "placed_in_tray" if where == "tray" else "placed"
        if tr.placing and tr.rest_region is not None:
            return "wrong_place"
        rel = tr.release
        if rel is not None and rel.height_m is not None and rel.height_m > self.spec.max_drop_height + 1e-9:
            return "dropped"
        if tr.rest_region is not None and rel is not None:
            return "let_go"
        return tr.state if tr.state in ("on_table", "on_floor") else "elsewhere"

    def _correct(self, obj: WorldObject, tr: Track) -> bool:
        """Whether it rests as a person would put it: a plate on its edge in a rack, a bowl or a glass upside
        down in a rack, cutlery in the basket."""
        if obj.object_class == "cutlery":
            return tr.rest_region == "basket"
        if tr.rest_region not in ("lower_rack", "upper_rack"):
            return False
        if obj.object_class == "dish":
            return abs(tr.rest_up) < 0.5
        return tr.rest_up < -0.5

    def facts(self, left_arena: bool) -> TrialFacts:
        """What this trial's referee saw, for `world.scoring.score_sheet`."""
        w = self.world
        objects = []
        for obj in w.objects:
            tr = self.tracks[obj.id]
            placed = self.placed_in(obj)
            if placed is None and tr.placing and tr.state != "in_gripper":
                placed = tr.rest_region  # gently placed where this strategy does not count it: the sheet says so
            objects.append(
                ObjectFacts(
                    id=obj.id,
                    object_class=obj.object_class,
                    state=tr.state,
                    placed_in=placed,
                    rests_in=tr.rest_region if tr.state != "in_gripper" else None,
                    release=tr.release,
                    picked_at=tr.picked_at,
                    from_floor=tr.from_floor,
                    correct=placed is not None and self._correct(obj, tr),
                    drops=tr.drops,
                    attempts=tr.attempts,
                    knocked=tr.knocked,
                )
            )
        events, notes = self._events(left_arena)
        return TrialFacts(
            objects=tuple(objects),
            events=events,
            notes=notes,
            strategy=self.strategy,
            max_drop_height=self.spec.max_drop_height,
            placing_skills=tuple(self.spec.placing_skills),
        )

    def _events(self, left_arena: bool) -> tuple[dict[str, int], dict[str, str]]:
        """The trial's events, and a note for each judge that did not happen."""
        d = self.world.dishwasher
        events: dict[str, int] = {}
        notes = dict(NOT_IN_THIS_WORLD)
        stopped = self.stop_reason()
        if left_arena and stopped is None:
            events["left_arena"] = 1
        notes["left_arena"] = f"stopped by the referee ({stopped})" if stopped else "did not leave the arena in time"
        if self.reached_table:
            events["reached_table"] = 1
        notes["reached_table"] = "never drove to the table"
        door = d.door_angle()
        if self._door_start < DOOR_CLOSED and door > DOOR_OPEN:
            events["door_opened"] = 1
        if self._door_max > DOOR_OPEN and door < DOOR_CLOSED:
            events["door_closed"] = 1
        started_open = self._door_start > DOOR_OPEN
        notes["door_opened"] = (
            "not attempted: the door was open at the start (the team did not ask for it closed)"
            if started_open
            else "not attempted: the door stayed closed"
        )
        notes["door_closed"] = (
            "not attempted: the door stayed open"
            if self._door_max > DOOR_OPEN
            else ("not attempted: the door was never open")
        )
        racks_out = d.state.lower_out and d.state.upper_out
        notes["rack_pulled"] = (
            "not attempted: the racks were out at the start" if racks_out else "not attempted: the racks stayed in"
        )
        notes["rack_pushed"] = (
            "not attempted: the racks stayed out" if racks_out else "not attempted: the racks were in"
        )
        notes["tray_in_dishwasher"] = (
            "not attempted: the tray stayed on top of the dishwasher" if d.tray_id is not None else "no tray here"
        )
        return events, notes

    def report(self, left_arena: bool, rulebook: Rulebook | None = None) -> dict:
        """The score sheet (by `rulebook`, default 2018), per-object outcomes and releases, and the collisions."""
        w = self.world
        self.check(w.time)
        book = rulebook if rulebook is not None else load_rulebook()
        facts = self.facts(left_arena)
        sheet = score_sheet(book, facts)
        if self.strategy_note:
            sheet["strategy_note"] = self.strategy_note
        objects = []
        for obj, fact in zip(w.objects, facts.objects, strict=True):
            tr = self.tracks[obj.id]
            objects.append(
                {
                    "id": obj.id,
                    "class": obj.object_class,
                    "kind": obj.kind,
                    "colour": obj.colour,
                    "state": tr.state,
                    "grasped": tr.grasped,
                    "picked": tr.picked_at is not None,
                    "attempts": tr.attempts,
                    "placed_in": self.placed_in(obj),
                    "rests_in": fact.rests_in,
                    "outcome": self.outcome(obj),
                    "release": tr.release.as_dict() if tr.release is not None else None,
                    "why_not_placed": None if self.placed_in(obj) else why_not_placed(fact, sheet["strategy"], facts),
                }
            )
        return {
            "score": sheet,
            "objects": objects,
            "collisions": self.all_collisions(),
            "events": list(self.events),
            "stopped": self.stop,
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
