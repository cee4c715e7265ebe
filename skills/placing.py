"""Where a held object can go in a placing region, and the arm motion that puts it there (pure planning).

The held object and the fingers around it are described in the hand's horizontal frame: `c` along the fingers'
closing axis (projected on the floor) and `g` = up x c, both relative to the grasp point. A placement is a
position of the grasp point over the region and a turn of the hand about the vertical; it is valid when the
whole footprint (object and fingers) lies inside the region, a `margin` from its sides, so nothing is lowered
onto a rack's wall, and a dish, bowl or glass does not overlap one placed before (`used` entries
[x, y, radius, upright]) in a shallow region (a tray), nor a glass in any region. Valid placements are ranked:
the gap between the object's rim and those of earlier placements in that region as wide as possible, up to
`spacing` (spread them out; in a rack, where a dish may go onto a bowl, the spots on top of one come after
every free one), then near the robot, then little turning; the first that the arm reaches by IK (straight down
from above the spot, then straight back up) is the plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from robots.body import Pose2D
from skills.kinematics import (
    OUT_OF_REACH,
    PlanningError,
    Unreachable,
    grasp_frame_pose,
    hand_corner_points,
    hand_links,
    link_corners,
    pose_matrix,
    solve_line,
    solve_pose,
)

UP = np.array([0.0, 0.0, 1.0])
PAD_HALF_WIDTH = 0.02  # m: the finger pads' half extent across the closing axis (generous for all robots)
PAD_THICKNESS = 0.015  # m: how far a pad reaches beyond the opening
STACK_DEPTH = (
    0.1  # m: a region at least this deep holds a dish on a bowl; in a shallower one tableware must not overlap
)
RELEASE_RESTARTS = 2  # random IK restarts per release pose: many spots are tried, most unreachable ones fail fast


def rot_z(yaw: float) -> np.ndarray:
    """3x3 rotation about the vertical."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _unit2(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)[:2]
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-9 else np.array([1.0, 0.0])


@dataclass
class Held:
    """The held object and the fingers, in the hand's horizontal frame (metres from the grasp point).

    `box` = (c_min, c_max, g_min, g_max) of object and fingers together; `centre` = (c, g) of the object's
    centre; `hold_depth` how far the object reaches below the grasp point; `side_grasp` for a glass; `kind`
    tableware or cutlery.
    """

    box: tuple[float, float, float, float]
    centre: tuple[float, float]
    hold_depth: float
    side_grasp: bool
    kind: str = "tableware"
    radius: float = 0.0  # the object's horizontal radius (tableware; 0 for cutlery)

    def corners(self) -> np.ndarray:
        c0, c1, g0, g1 = self.box
        return np.array([[c0, g0], [c1, g0], [c1, g1], [c0, g1]])

    def with_hand(self, hand: tuple[float, float, float, float]) -> Held:
        """The footprint grown to cover the hand's (`hand_extent`, same frame)."""
        c0, c1, g0, g1 = self.box
        box = (min(c0, hand[0]), max(c1, hand[1]), min(g0, hand[2]), max(g1, hand[3]))
        return replace(self, box=box)


def hand_extent(robot, q: dict, height: float) -> tuple[float, float, float, float]:
    """(c_min, c_max, g_min, g_max) of the hand's collision shapes up to `height` above the grasp point, in the
    hand's horizontal frame (c along the fingers' closing axis, g across it): what of the hand goes down between
    a region's walls with the object."""
    grasp = grasp_frame_pose(robot, q)
    c = _unit2(grasp[:3, :3] @ np.asarray(robot.profile.grasp_closing_axis, dtype=float))
    g = np.array([-c[1], c[0]])
    pts = hand_corner_points(robot, q) - grasp[:3, 3]
    pts = pts[pts[:, 2] <= height]
    if not len(pts):
        return (0.0, 0.0, 0.0, 0.0)
    pc, pg = pts[:, :2] @ c, pts[:, :2] @ g
    return (float(pc.min()), float(pc.max()), float(pg.min()), float(pg.max()))


def palm_offset(robot, q: dict) -> float:
    """How far above the grasp point the lowest part of the hand other than the finger pads is at `q` (m; the
    hand keeps it while placing, turning only about the vertical); infinite when the URDF gives no shapes."""
    pads = set(robot.profile.gripper.finger_pad_links)
    links = [link for link in hand_links(robot) if link not in pads and len(link_corners(robot, link))]
    if not links:
        return math.inf
    return float(hand_corner_points(robot, q, links)[:, 2].min() - grasp_frame_pose(robot, q)[2, 3])


def held_object(grasp: dict, target: dict, opening: float) -> Held:
    """The `Held` footprint from the grasp `reach` executed (map-frame closing axis and grasp point), the
    object's record (centre, radius or length and width, principal axis) and the fingers' opening now."""
    c = _unit2(grasp["closing"])
    g = np.array([-c[1], c[0]])
    pos = np.asarray(grasp["position"], dtype=float)[:2]
    centre = np.asarray(target.get("center", target["centroid"]), dtype=float)[:2]
    d = centre - pos
    oc, og = float(d @ c), float(d @ g)
    if target.get("class") == "cutlery":
        a = _unit2(target.get("axis", g))
        half_l = 0.5 * float(target.get("length", max(target.get("size", [0.2, 0.02])[:2])))
        half_w = 0.5 * float(target.get("width", min(target.get("size", [0.2, 0.02])[:2])))
        ac, ag = abs(float(a @ c)), abs(float(a @ g))
        ec = half_l * ac + half_w * ag
        eg = half_l * ag + half_w * ac
    else:
        ec = eg = float(target.get("radius", 0.05))
    fc = 0.5 * max(float(opening), 0.0) + PAD_THICKNESS
    box = (min(oc - ec, -fc), max(oc + ec, fc), min(og - eg, -PAD_HALF_WIDTH), max(og + eg, PAD_HALF_WIDTH))
    kind = "cutlery" if target.get("class") == "cutlery" else "tableware"
    radius = 0.0 if kind == "cutlery" else ec
    return Held(box, (oc, og), float(grasp.get("hold_depth", 0.05)), bool(grasp.get("side_grasp", False)), kind, radius)


def carried_points(grasp: dict, target: dict, sides: int = 12) -> np.ndarray:
    """Points (N x 3, grasp frame) on the rim of a piece of tableware in the hand, at its top and bottom: a
    disc of the object's radius, level as it was grasped, around its centre (`grasp_record`'s
    `object_offset`). Empty for cutlery, which stays within the fingers' reach."""
    if target.get("class") == "cutlery" or "object_offset" not in grasp or "rotation_base" not in grasp:
        return np.zeros((0, 3))
    up = np.asarray(grasp["rotation_base"], dtype=float).T @ UP  # the vertical, in the grasp frame
    u = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(up, u)
    a = np.arange(sides) * 2.0 * math.pi / sides
    ring = float(target.get("radius", 0.05)) * (np.outer(np.cos(a), u) + np.outer(np.sin(a), v))
    centre = np.asarray(grasp["object_offset"], dtype=float)
    half = 0.5 * float(target.get("height", 0.0)) * up
    return np.vstack([centre + half + ring, centre - half + ring])


@dataclass
class Spot:
    """A placement: the grasp point's map XY, the hand's turn about the vertical, the object's centre XY."""

    hand: np.ndarray
    turn: float
    centre: np.ndarray
    on_top: bool = False  # the object would lie partly on one placed before (ranked after every free spot)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _radius(used_entry) -> float:
    """The horizontal radius of an earlier placement ([x, y], [x, y, radius] or [x, y, radius, upright]; 0 for
    cutlery)."""
    return float(used_entry[2]) if len(used_entry) > 2 else 0.0


def _upright(used_entry) -> bool:
    """Whether an earlier placement stands upright (a glass, placed as it was grasped: from the side)."""
    return len(used_entry) > 3 and bool(used_entry[3])


def spots(
    region,
    held: Held,
    closing_yaw: float,
    used: list,
    robot_xy,
    margin: float = 0.01,
    step: float = 0.03,
    spacing: float = 0.1,
    keep_out: list | None = None,
) -> list[Spot]:
    """Valid placements of `held` in `region` (map frame), best first (see the module docstring).

    `closing_yaw` is the map-frame direction of the closing axis now; `used` the object centres already placed
    in this region; `keep_out` regions (e.g. the cutlery basket standing in a rack) the footprint must not
    overlap, grown by `margin`. The hand keeps its heading or turns so that the footprint is square to the
    region's sides (the boxes are axis-aligned), whichever fits.
    """
    turns = sorted({round(_wrap(t), 9) for t in [0.0] + [k * math.pi / 2 - closing_yaw for k in range(4)]}, key=abs)
    cx, cy, _ = region.center
    hx, hy = region.size[0] / 2.0 - margin, region.size[1] / 2.0 - margin
    if hx <= 0 or hy <= 0:
        return []
    out: list[tuple[tuple, Spot]] = []
    shallow = held.radius > 0 and float(region.size[2]) < STACK_DEPTH
    corners = held.corners()
    centre = np.asarray(held.centre)
    for turn in turns:
        yaw = closing_yaw + turn
        cc, ss = math.cos(yaw), math.sin(yaw)
        rot = np.array([[cc, -ss], [ss, cc]])  # (c, g) -> map
        world_corners = corners @ rot.T
        lo = world_corners.min(axis=0)
        hi = world_corners.max(axis=0)
        # the hand positions that keep the footprint inside: a box, sampled with its ends and middle
        x0, x1 = cx - hx - lo[0], cx + hx - hi[0]
        y0, y1 = cy - hy - lo[1], cy + hy - hi[1]
        if x1 < x0 - 1e-9 or y1 < y0 - 1e-9:
            continue
        xs = np.linspace(x0, x1, max(2, int((x1 - x0) / step) + 2)) if x1 > x0 else np.array([x0])
        ys = np.linspace(y0, y1, max(2, int((y1 - y0) / step) + 2)) if y1 > y0 else np.array([y0])
        xs = np.unique(np.append(xs, 0.5 * (x0 + x1)))
        ys = np.unique(np.append(ys, 0.5 * (y0 + y1)))
        grid = np.array([[x, y] for x in xs for y in ys])
        ok = np.ones(len(grid), dtype=bool)
        for other in keep_out or ():
            ox, oy, _ = other.center
            ex, ey = other.size[0] / 2.0 + margin, other.size[1] / 2.0 + margin
            apart = (
                (grid[:, 0] + lo[0] >= ox + ex)
                | (grid[:, 0] + hi[0] <= ox - ex)
                | (grid[:, 1] + lo[1] >= oy + ey)
                | (grid[:, 1] + hi[1] <= oy - ey)
            )
            ok &= apart
        for p in grid[ok]:
            obj = p + rot @ centre
            if any(
                (shallow or held.side_grasp or _upright(u)) and math.dist(obj, u[:2]) < _radius(u) + held.radius
                for u in used
            ):
                continue  # it would lie above the region's top on one placed before, or on (or under) a glass
            free = min((math.dist(obj, u[:2]) - _radius(u) - held.radius for u in used), default=math.inf)
            on_top = held.radius > 0 and free < 0.0
            # free before on top, then spread out (in steps of a quarter spacing, up to one spacing), then near
            # the robot
            spread = -math.floor(4.0 * min(max(free, 0.0), spacing) / spacing)
            key = (on_top, spread, round(math.dist(p, robot_xy), 2), abs(turn))
            out.append((key, Spot(p.copy(), float(turn), obj, on_top)))
    out.sort(key=lambda kv: kv[0])
    return [s for _, s in out]


@dataclass
class PlacePlan:
    """Joint waypoints of one placement (base frame of `base`)."""

    region: str
    spot: Spot
    release: np.ndarray  # map-frame grasp-point position at release
    above: dict[str, float]
    descent: list[dict[str, float]]  # above ... release
    retreat: list[dict[str, float]]  # release ... up
    base: Pose2D
    rotation_map: np.ndarray  # the hand's rotation (map frame) along the placement


def plan_spot(
    robot,
    region_name: str,
    spot: Spot,
    z: float,
    base: Pose2D,
    q: dict,
    rot_base: np.ndarray,
    approach_height: float,
    retreat_height: float,
    clear=None,
    extra_seeds=(),
) -> PlacePlan:
    """The arm motion for one placement from `base` with the hand rotation `rot_base` (before the turn).

    `clear(q) -> bool`, when given, must hold along the descent (e.g. the arm keeps out of the dishwasher);
    solutions that break it are refused and the `extra_seeds` tried in turn (a redundant arm reaches one pose
    in many ways).
    """
    rot = rot_z(spot.turn) @ rot_base
    release = base.inverse_transform_point([spot.hand[0], spot.hand[1], z])
    above = release + approach_height * UP
    error: PlanningError | None = None
    for seed in [q, *extra_seeds]:
        q_release = None
        try:
            # one cheap IK first: most unreachable spots fail here
            q_release = solve_pose(
                robot,
                pose_matrix(release, rot),
                seed,
                what="release",
                restarts=RELEASE_RESTARTS,
                give_up_beyond=OUT_OF_REACH,
            )
            q_above = solve_pose(robot, pose_matrix(above, rot), q_release, what="pre-place")
            descent = solve_line(robot, above, release, rot, q_above, what="placing descent")
        except Unreachable as exc:
            error = exc
            if q_release is None:  # the release pose itself has no IK solution: another seed will not find one
                break
            continue
        except PlanningError as exc:
            error = exc
            continue
        if clear is not None and not all(clear(qq) for qq in descent):
            error = PlanningError(f"the arm would hit the dishwasher placing into {region_name}")
            continue
        retreat: list[dict] = []
        if retreat_height > 0:
            try:
                retreat = solve_line(
                    robot,
                    release,
                    release + retreat_height * UP,
                    rot,
                    descent[-1],
                    what="retreat",
                    free_axis=rot.T @ UP,
                )
            except PlanningError:
                retreat = descent[::-1]  # back up the way the hand came in, which is known to be solvable
            # not checked with `clear`: straight up is the way the hand came in (the open fingers are a little
            # wider than the closed ones the descent was checked with), and staying down is worse
        return PlacePlan(
            region_name,
            spot,
            np.array([spot.hand[0], spot.hand[1], z]),
            q_above,
            descent,
            retreat,
            base,
            rot_z(base.yaw) @ rot,
        )
    raise error if error is not None else PlanningError("no placement")


def inside_regions(regions: dict, name: str) -> list:
    """The smaller regions whose boxes overlap region `name` (e.g. the basket standing in a rack): keep-out
    zones when placing into `name`."""
    a = regions[name]
    out = []
    for other_name, b in regions.items():
        if other_name == name or b.size[0] * b.size[1] >= a.size[0] * a.size[1]:
            continue
        overlap = all(abs(a.center[i] - b.center[i]) < (a.size[i] + b.size[i]) / 2.0 for i in range(3))
        if overlap:
            out.append(b)
    return out


def closing_yaw_map(robot, q: dict, base: Pose2D) -> float:
    """Map-frame direction of the fingers' closing axis for joints `q` on a base at `base`."""
    rot = grasp_frame_pose(robot, q)[:3, :3]
    c = rot_z(base.yaw) @ rot @ np.asarray(robot.profile.grasp_closing_axis, dtype=float)
    return math.atan2(float(c[1]), float(c[0]))
