"""The referee on scripted situations: object states, placing as the referees call it (who let go, from how
high, over which region), strategies, attempts, the score sheet of a rulebook, ground truth.

The world is built without a robot; a stand-in body says which object the gripper holds and logs who opened
it, and objects are put where a situation needs them, then left to physics.
"""

from __future__ import annotations

import math

import pybullet as p
import pytest

from world import build_world


class HandStub:
    """Just what the referee asks of a body: which object the gripper holds, and the grasp log."""

    def __init__(self) -> None:
        self.held: int | None = None
        self.grasp_log: list[dict] = []

    def held_object(self) -> int | None:
        return self.held

    def pre_step(self, dt: float) -> None:
        pass


@pytest.fixture()
def world():
    w = build_world(robot=None, seed=1)
    w.body = HandStub()
    yield w
    w.close()


def obj(world, kind):
    return next(o for o in world.objects if o.kind == kind)


def put(world, o, xyz, yaw=0.0, tilt=0.0):
    q = p.getQuaternionFromEuler((tilt, 0.0, yaw))
    p.resetBasePositionAndOrientation(o.body_id, xyz, q, physicsClientId=world.client)
    p.resetBaseVelocity(o.body_id, (0, 0, 0), (0, 0, 0), physicsClientId=world.client)
    p.changeDynamics(o.body_id, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=world.client)


def hold_and_release(world, o, xyz, yaw=0.0, by="place", event="released"):
    """The gripper holds `o` at xyz (the referee sees it held there), then `by` opens it (a grasp-log event)."""
    put(world, o, xyz, yaw)
    world.body.held = o.body_id
    world.referee.check(world.time)
    world.body.held = None
    world.body.grasp_log.append({"time": world.time, "event": event, "object": o.body_id, "reason": "", "by": by})


def region_top(world, name):
    r = world.dishwasher.scoring_regions[name]
    return r.center, r.center[2] - r.size[2] / 2


def item_of(report, oid):
    """The sheet's row about object `oid` that counted, else its first row."""
    rows = [i for i in report["score"]["items"] if i["object"] == oid]
    return next((r for r in rows if r["counted"]), rows[0])


def object_of(report, oid):
    return next(x for x in report["objects"] if x["id"] == oid)


def test_start_all_on_the_table_nothing_scored(world):
    rep = world.referee.report(left_arena=False)
    assert [o["state"] for o in rep["objects"]] == ["on_table"] * 5
    assert rep["score"]["total"] == 0 and rep["score"]["rulebook"] == 2018
    assert rep["score"]["max"] == 350  # the sheet's every item, those the world cannot offer yet included
    assert all(o["outcome"] == "on_table" and not o["grasped"] and o["attempts"] == 0 for o in rep["objects"])
    assert all(
        o["release"] is None and o["why_not_placed"] == "left on the table (never attempted)" for o in rep["objects"]
    )
    why = {i["item"]: i["why"] for i in rep["score"]["items"] if i["object"] is None}
    assert why["Autonomously opening the dishwasher"].startswith("not attempted: the door was open at the start")
    assert why["Cascade Pod in the soap compartment"] == "not attempted: the world has no pod or tab yet"
    assert rep["collisions"] == [] and rep["stopped"] is None


def test_cutlery_put_into_the_basket_by_place_counts_once_at_rest(world):
    fork = obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "basket")
    hold_and_release(world, fork, (cx, cy, floor + 0.04), yaw=math.pi / 4)
    world.step(1.0 / 30)
    assert world.referee.placed_in(fork) is None, "not while it falls"
    world.step(2.0)
    rep = world.referee.report(left_arena=True)
    o = object_of(rep, fork.id)
    assert o["state"] == "basket" and o["placed_in"] == "basket" and o["outcome"] == "placed" and o["grasped"]
    assert o["release"]["by"] == "place" and o["release"]["region"] == "basket"
    assert 0.0 <= o["release"]["height_m"] <= 0.05 and o["why_not_placed"] is None
    r = item_of(rep, fork.id)
    assert (r["item"], r["points"], r["counted"]) == ("Direct: cutlery into the basket", 40, True)
    assert r["why"].startswith("placed in the basket by place, let go 0.0")
    assert rep["score"]["total"] == 40 + 10


def test_let_go_by_a_fallback_open_gripper_scores_nothing_though_it_lands_in_the_basket(world):
    fork = obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "basket")
    hold_and_release(world, fork, (cx, cy, floor + 0.04), by="open_gripper")
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, fork.id)
    assert o["state"] == "basket" and o["placed_in"] is None and o["outcome"] == "let_go"
    assert o["why_not_placed"] == "let go by open_gripper, not by a placing skill, into the basket"
    assert rep["score"]["total"] == 0


def test_dropped_from_5_cm_above_where_it_rests_is_a_drop(world):
    spoon = obj(world, "spoon")
    (cx, cy, _), floor = region_top(world, "basket")
    hold_and_release(world, spoon, (cx, cy, floor + 0.10))
    world.step(2.5)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, spoon.id)
    assert o["state"] == "basket" and o["placed_in"] is None and o["outcome"] == "dropped"
    assert o["release"]["height_m"] > 0.05 and o["why_not_placed"].startswith("dropped from 0.")
    assert item_of(rep, spoon.id)["points"] == 0


def test_a_slip_is_no_placement(world):
    bowl = obj(world, "bowl")
    r = world.dishwasher.placing_regions["lower_rack"]
    floor = r.center[2] - r.size[2] / 2
    hold_and_release(world, bowl, (r.center[0], r.center[1] - 0.08, floor + 0.03), event="lost")
    world.step(2.5)
    o = object_of(world.referee.report(left_arena=False), bowl.id)
    assert o["release"]["by"] == "slip" and o["placed_in"] is None and o["rests_in"] == "lower_rack"
    assert o["why_not_placed"] == "slipped out of the hand; now in the lower_rack"


def test_in_the_lower_rack_scores(world):
    bowl = obj(world, "bowl")
    r = world.dishwasher.placing_regions["lower_rack"]
    floor = r.center[2] - r.size[2] / 2
    hold_and_release(world, bowl, (r.center[0], r.center[1] - 0.08, floor + 0.03))  # beside the basket
    world.step(2.5)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, bowl.id)
    assert o["placed_in"] == "lower_rack" and o["outcome"] == "placed"
    assert (item_of(rep, bowl.id)["item"], item_of(rep, bowl.id)["points"]) == ("Direct: tableware into a rack", 40)


def test_a_plate_leaning_on_the_rack_wall_is_in_the_rack_and_one_let_go_beyond_the_wall_is_not():
    """Let go 7.5 cm inside the lower rack's front wall, a plate comes to rest tilted, leaning on the wall from
    inside: it is in the rack, though pybullet's bounding box (wider than the plate's geometry) pokes out; let go
    above the rim, its edge fell a rack's height, so it is a drop. Let go 6 cm beyond the wall, it falls onto the
    door."""
    for offset, inside in ((0.075, True), (-0.06, False)):
        w = build_world(robot=None, seed=1)
        w.body = HandStub()
        try:
            plate = obj(w, "plate")
            r = w.dishwasher.placing_regions["lower_rack"]
            full = w.dishwasher.scoring_regions["lower_rack"]
            floor = r.center[2] - r.size[2] / 2
            rim = floor + full.size[2]
            front_y = full.center[1] + full.size[1] / 2  # the rack's front edge (the door side is +y here)
            hold_and_release(w, plate, (r.center[0], front_y - offset, rim + 0.02))
            w.step(2.5)
            pose = p.getBasePositionAndOrientation(plate.body_id, physicsClientId=w.client)
            pos = pose[0]
            if inside:
                assert pos[2] > floor + 0.03  # resting tilted on the wall, not flat on the floor
                assert p.getAABB(plate.body_id, physicsClientId=w.client)[1][1] > front_y + 0.02
                assert w.referee._extent(plate, pose)[1][1] < front_y + 0.01
                assert w.referee.tracks[plate.id].rest_region == "lower_rack"
                assert w.referee.outcome(plate) == "dropped" and w.referee.tracks[plate.id].release.height_m > 0.05
            else:
                assert w.referee.placed_in(plate) is None and w.referee.tracks[plate.id].state != "lower_rack"
                assert item_of(w.referee.report(False), plate.id)["points"] == 0
        finally:
            w.close()


def test_the_tray_counts_30_and_35_under_the_tray_strategy_and_nothing_under_direct(world):
    glass, fork = obj(world, "glass"), obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "tray")
    world.referee.declare_strategy("tray")
    hold_and_release(world, glass, (cx - 0.08, cy, floor + 0.03))
    hold_and_release(world, fork, (cx + 0.08, cy, floor + 0.02), yaw=0.3)
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    assert rep["score"]["strategy"] == "tray"
    assert (item_of(rep, glass.id)["item"], item_of(rep, glass.id)["points"]) == ("Tray: tableware into the tray", 30)
    assert (item_of(rep, fork.id)["item"], item_of(rep, fork.id)["points"]) == ("Tray: cutlery into the tray", 35)
    assert {o["outcome"] for o in rep["objects"] if o["id"] in (glass.id, fork.id)} == {"placed_in_tray"}
    world.referee.declare_strategy("direct")  # too late: the first placement locked the tray
    assert world.referee.strategy == "tray" and "tray stands" in world.referee.strategy_note


def test_direct_strategy_counts_no_tray_placement(world):
    fork = obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "tray")
    world.referee.declare_strategy("direct")
    hold_and_release(world, fork, (cx, cy, floor + 0.02))
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, fork.id)
    assert o["placed_in"] is None and o["outcome"] == "wrong_place" and rep["score"]["total"] == 0
    assert o["why_not_placed"] == "placed in the tray, where the direct strategy does not count a cutlery"
    tray_row = next(i for i in rep["score"]["items"] if i["item"] == "Tray: cutlery into the tray")
    assert tray_row["why"] == "direct strategy: tray placements do not count"


def test_cutlery_in_a_rack_is_the_wrong_place_and_the_floor_is_the_floor(world):
    spoon, bowl = obj(world, "spoon"), obj(world, "bowl")
    r = world.dishwasher.placing_regions["lower_rack"]
    hold_and_release(world, spoon, (r.center[0], r.center[1], r.center[2] - r.size[2] / 2 + 0.02))
    put(world, bowl, (2.5, 1.5, 0.05))
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    states = {o["id"]: o for o in rep["objects"]}
    assert states[spoon.id]["outcome"] == "wrong_place" and item_of(rep, spoon.id)["points"] == 0
    assert states[bowl.id]["state"] == "on_floor" and states[bowl.id]["outcome"] == "on_floor"


def test_held_object_is_in_the_gripper_counts_attempts_and_is_picked_once_lifted(world):
    plate = obj(world, "plate")
    pos = p.getBasePositionAndOrientation(plate.body_id, physicsClientId=world.client)[0]
    world.body.grasp_log.append({"time": 0.0, "event": "missed", "object": None, "reason": "closed on air"})
    world.body.grasp_log.append({"time": 0.1, "event": "grasped", "object": plate.body_id, "reason": "ok"})
    world.referee._nearest_to_hand = lambda: plate.id  # no robot here: the closure happened at the plate
    world.body.held = plate.body_id
    world.referee.check(world.time)
    assert world.referee.tracks[plate.id].picked_at is None, "held where it lay: not yet picked"
    put(world, plate, (pos[0], pos[1], pos[2] + 0.1))
    world.referee.check(world.time)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, plate.id)
    assert o["state"] == "in_gripper" and o["outcome"] == "in_gripper" and o["grasped"] and o["picked"]
    assert o["attempts"] == 2, "a miss near it and a grasp"
    assert o["why_not_placed"] == "still in the hand"


def test_ground_truth_has_identity_and_pose(world):
    gt = world.referee.ground_truth()
    assert [g["id"] for g in gt] == [o.id for o in world.objects]
    for g, o in zip(gt, world.objects, strict=True):
        assert set(g) >= {"id", "class", "kind", "colour", "pose"}
        assert g["class"] == o.object_class and g["kind"] == o.kind
        assert len(g["pose"]["xyz"]) == 3 and len(g["pose"]["quat"]) == 4
        assert g["pose"]["xyz"][2] == pytest.approx(0.75, abs=0.07)


def test_a_closed_door_that_stays_closed_is_not_attempted_and_another_years_sheet_judges():
    from world.rulebook import load_rulebook
    from world.scenario import load_scenario

    sc = load_scenario(None)
    closed = sc.model_copy(update={"dishwasher": sc.dishwasher.model_copy(update={"door": "closed", "racks": "in"})})
    w = build_world(closed, robot=None, seed=0)
    w.body = HandStub()
    try:
        rep = w.referee.report(left_arena=False, rulebook=load_rulebook(2026))
        door = next(i for i in rep["score"]["items"] if i["item"] == "Door open without help")
        assert door == {
            "item": "Door open without help",
            "points": 0,
            "object": None,
            "counted": False,
            "why": "not attempted: the door stayed closed",
        }
        assert rep["score"]["rulebook"] == 2026 and rep["score"]["strategy"] is None
        assert "tray" in w.arena.placing_regions and "lower_rack" not in w.arena.placing_regions
    finally:
        w.close()


def test_an_object_that_leaves_the_table_unheld_is_an_event_and_says_so(world):
    bowl = obj(world, "bowl")
    t = world.scenario.table
    put(world, bowl, (t.pose.x - t.size[0] / 2 - 0.2, t.pose.y, t.height + 0.05))  # just off the front edge
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    o = object_of(rep, bowl.id)
    assert o["state"] == "on_floor" and o["release"] is None
    assert o["why_not_placed"].startswith("fell off the table at ") and o["why_not_placed"].endswith(
        "untouched by the robot; now on the floor"
    )
    assert [e["object"] for e in rep["events"]] == [bowl.id]
