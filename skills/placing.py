"""Where a held object can go in a placing region, and the arm motion that puts it there (pure planning).

The held object and the fingers around it are described in the hand's horizontal frame: `c` along the fingers'
closing axis (projected on the floor) and `g` = up x c, both relative to the grasp point. A placement is a
position of the grasp point over the region and a turn of the hand about the vertical; it is valid when the
whole footprint (object and fingers) lies inside the region, a `margin` from its sides, so nothing is lowered
onto a rack's wall, and a dish, bowl or glass does not overlap one placed before (`used` entries
[x, y, radius, upright, top]). The one exception is a stack in a region deep enough (a rack): a dish or bowl
centred on an earlier one no wider than itself and not a glass, which it covers like a lid, resting on its rim
(`top`, the height of that rim, is where it is let go above). Valid placements are ranked: free before on top;
the gap between the object's rim and those of earlier placements in that region as wide as possible, up to
`spacing` (spread them out), then near the robot, then little turning; the first that the arm reaches by IK
(straight down from above the spot, then straight back up) is the plan.

`room_left` looks ahead: whether the tableware still to come (the objects still on the table) will find room
in the region too, free or stacked as above, after a placement.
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
STACK_OFFSET = 0.015  # m: a stacked object's centre this close to the centre of the one it rests on, at most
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


def held_object(grasp: dict, target: dict, opening: float, min_length: float = 0.0) -> Held:
    """The `Held` footprint from the grasp `reach` executed (map-frame closing axis and grasp point), the
    object's record (centre, radius or length and width, principal axis) and the fingers' opening now; cutlery
    at least `min_length` long, about the grasp point (perception can see it short)."""
    c = _unit2(grasp["closing"])
    g = np.array([-c[1], c[0]])
    pos = np.asarray(grasp["position"], dtype=float)[:2]
    centre = np.asarray(target.get("center", target["centroid"]), dtype=float)[:2]
    d = centre - pos
    oc, og = float(d @ c), float(d @ g)
    if target.get("class") == "cutlery":
        a = _unit2(target.get("axis", g))
        half_l = 0.5 * float(target.get("length", max(target.get("size", [0.2, 0.02])[:2])))
        half_l = max(half_l, 0.5 * min_length + abs(float(d @ a)))  # covering min_length about the grasp point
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
    """A placement: the grasp point's map XY, the hand's turn about the vertical, the object's centre XY; for
    one on top of an earlier placement, the map height of that one's rim it comes to rest on (`rests_on`)."""

    hand: np.ndarray
    turn: float
    centre: np.ndarray
    on_top: bool = False  # the object would lie on one placed before (ranked after every free spot)
    rests_on: float | None = None  # map z the object's bottom comes to rest at (None: the region's floor)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _radius(used_entry) -> float:
    """The horizontal radius of an earlier placement ([x, y], [x, y, radius] or [x, y, radius, upright]; 0 for
    cutlery)."""
    return float(used_entry[2]) if len(used_entry) > 2 else 0.0


def _upright(used_entry) -> bool:
    """Whether an earlier placement stands upright (a glass, placed as it was grasped: from the side)."""
    return len(used_entry) > 3 and bool(used_entry[3])


def _top(used_entry) -> float | None:
    """The map height of an earlier placement's rim (None when not recorded)."""
    return float(used_entry[4]) if len(used_entry) > 4 and used_entry[4] is not None else None


def _stacks_on(u, radius: float) -> bool:
    """Whether an object of horizontal `radius` may be stacked on the earlier placement `u`: u is tableware, not
    a glass, no wider than the object (it rests on u's rim like a lid), with its rim height known."""
    return _radius(u) > 0.0 and not _upright(u) and _radius(u) <= radius + 1e-9 and _top(u) is not None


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
    stackable = held.radius > 0 and not held.side_grasp and float(region.size[2]) >= STACK_DEPTH
    bases = [u for u in used if stackable and _stacks_on(u, held.radius)]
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
        # and the hand positions that centre the object on an earlier one it may be stacked on
        stack = [np.asarray(u[:2], dtype=float) - rot @ centre for u in bases]
        stack = [h for h in stack if x0 - 1e-9 <= h[0] <= x1 + 1e-9 and y0 - 1e-9 <= h[1] <= y1 + 1e-9]
        if stack:
            grid = np.vstack([grid, np.array(stack)])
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
            rests_on = None
            if held.radius > 0:  # tableware: beside the earlier tableware, or centred on one it may cover
                under = [u for u in used if math.dist(obj, u[:2]) < _radius(u) + held.radius]
                if under:
                    u = under[0]
                    if len(under) > 1 or not any(u is b for b in bases) or math.dist(obj, u[:2]) > STACK_OFFSET:
                        continue  # partly on one placed before, on or under a glass, or above a tray's lip
                    rests_on = _top(u)
            free = min((math.dist(obj, u[:2]) - _radius(u) - held.radius for u in used), default=math.inf)
            on_top = rests_on is not None
            # free before on top, then spread out (in steps of a quarter spacing, up to one spacing), then near
            # the robot
            spread = -math.floor(4.0 * min(max(free, 0.0), spacing) / spacing)
            key = (on_top, spread, round(math.dist(p, robot_xy), 2), abs(turn))
            out.append((key, Spot(p.copy(), float(turn), obj, on_top, rests_on)))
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


@dataclass(frozen=True)
class Coming:
    """Tableware still to be placed in a region, as a disc: its horizontal radius; `upright` for a glass (nothing
    goes onto it, it goes onto nothing)."""

    radius: float
    upright: bool = False


def room_left(
    region,
    used: list,
    coming: list[Coming],
    margin: float = 0.01,
    keep_out: list | None = None,
    step: float = 0.02,
    gap: float = 0.02,
    branches: int = 24,
    near=None,
) -> tuple[int, float]:
    """How many of `coming`, in that order, still find a spot in `region` (map frame) besides the `used` ones,
    and how far the farthest of those spots is from `near` (the robot: the nearer, the likelier the arm reaches
    it; 0 without `near`).

    A spot is a free disc (`margin` inside the region's sides, off the `keep_out` boxes grown by `margin`, `gap`
    off every earlier disc), or, for a dish or bowl in a region deep enough, centred on an earlier one it may
    cover as in `spots`. Of the arrangements found, the one placing the most wins, then the one whose farthest
    near rim is nearest to `near`. The search tries up to `branches` spots for the first object (a quarter as many
    for the later ones but the last: stacks first, then spots a wider one still to come could be stacked on, then
    the others, each group nearest first) before it gives up on the rest: a lower bound, cheap enough to rank
    many candidate placements by.
    """
    cx, cy, _ = (float(v) for v in region.center)
    sx, sy, sz = (float(v) for v in region.size)
    deep = sz >= STACK_DEPTH
    boxes = [
        (float(b.center[0]), float(b.center[1]), b.size[0] / 2.0 + margin, b.size[1] / 2.0 + margin)
        for b in keep_out or ()
    ]
    nx, ny = (float(near[0]), float(near[1])) if near is not None else (cx, cy)
    far = (lambda x, y, r: np.hypot(x - nx, y - ny) - r) if near is not None else (lambda x, y, r: 0.0 * x)

    def options(placed: list, k: int) -> tuple[list, np.ndarray]:
        c = coming[k]
        r = c.radius
        hx, hy = sx / 2.0 - margin - r, sy / 2.0 - margin - r
        out: list = []
        if deep and not c.upright:
            for u in placed:
                inside = abs(u[0] - cx) <= hx + 1e-9 and abs(u[1] - cy) <= hy + 1e-9
                alone = all(v is u or math.dist(v[:2], u[:2]) >= _radius(v) + r for v in placed)  # covers only u
                if _stacks_on(u, c.radius) and inside and alone:
                    out.append([float(u[0]), float(u[1]), c.radius, False, None])
        costs = [float(far(np.float64(o[0]), np.float64(o[1]), r)) for o in out]
        if hx < 0 or hy < 0:
            return out, np.array(costs)
        xs = np.unique(np.append(np.linspace(cx - hx, cx + hx, max(2, int(2 * hx / step) + 2)), cx))
        ys = np.unique(np.append(np.linspace(cy - hy, cy + hy, max(2, int(2 * hy / step) + 2)), cy))
        gx, gy = (a.ravel() for a in np.meshgrid(xs, ys))
        ok = np.ones(gx.shape, dtype=bool)
        for v in placed:
            ok &= np.hypot(gx - v[0], gy - v[1]) >= _radius(v) + r + gap - 1e-9
        for bx, by, ex, ey in boxes:
            ok &= (np.abs(gx - bx) >= ex + r) | (np.abs(gy - by) >= ey + r)
        cost = far(gx, gy, r)
        if k == len(coming) - 1:  # the last one: its nearest free spot
            groups = [np.flatnonzero(ok)]
            room = 1
        else:
            # first where a wider one still to come could be stacked on it
            wider = [w.radius for w in coming[k + 1 :] if not w.upright and w.radius >= c.radius]
            inner = np.zeros(gx.shape, dtype=bool)
            if deep and not c.upright and wider:
                wx, wy = sx / 2.0 - margin - max(wider), sy / 2.0 - margin - max(wider)
                inner = (np.abs(gx - cx) <= wx + 1e-9) & (np.abs(gy - cy) <= wy + 1e-9)
            groups = [np.flatnonzero(ok & inner), np.flatnonzero(ok & ~inner)]
            room = branches if k == 0 else max(2, branches // 4)  # deeper down, fewer
        idx: list = []
        for group in groups:
            left = room - len(idx)
            if left > 0 and len(group):
                idx += list(group[np.argsort(cost[group], kind="stable")][:left])
        out += [[float(gx[i]), float(gy[i]), c.radius, c.upright, None if c.upright else 0.0] for i in idx]
        return out, np.array(costs + [float(cost[i]) for i in idx])

    best = (0, 0.0)

    def fit(placed: list, k: int, worst: float) -> None:
        nonlocal best
        if k > best[0] or (k == best[0] and worst < best[1]):
            best = (k, worst)
        if k == len(coming) or (best[0] == len(coming) and worst >= best[1]):
            return  # all placed, or no nearer arrangement of them all down this way
        found, costs = options(placed, k)
        for o, c in zip(found, costs, strict=True):
            fit(placed + [o], k + 1, max(worst, float(c)))
            if best[0] == len(coming) and near is None:
                return  # any arrangement of them all will do

    fit([list(u) for u in used], 0, 0.0)
    return best
