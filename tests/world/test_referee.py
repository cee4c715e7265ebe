"""The referee on scripted situations: object states, safe placing, attempts, the 2018 scoresheet, ground truth.

The world is built without a robot; a stand-in body says which object the gripper holds, and objects are put
where a situation needs them, then left to physics.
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


def hold_and_release(world, o, xyz, yaw=0.0):
    """The gripper holds `o` at xyz (the referee sees it held there), then lets go."""
    put(world, o, xyz, yaw)
    world.body.held = o.body_id
    world.referee.check(world.time)
    world.body.held = None


def region_top(world, name):
    r = world.dishwasher.scoring_regions[name]
    return r.center, r.center[2] - r.size[2] / 2


def item_of(report, oid):
    return next(i for i in report["score"]["items"] if i["object"] == oid)


def test_start_all_on_the_table_nothing_scored(world):
    rep = world.referee.report(left_arena=False)
    assert [o["state"] for o in rep["objects"]] == ["on_table"] * 5
    assert rep["score"]["total"] == 0
    assert rep["score"]["max"] == 3 * 40 + 2 * 40 + 10
    assert all(o["outcome"] == "on_table" and not o["grasped"] and o["attempts"] == 0 for o in rep["objects"])
    na = {i["item"] for i in rep["score"]["not_applicable"]}
    assert "autonomously opening the dishwasher" in na and "tray into the dishwasher" in na
    assert rep["collisions"] == []


def test_cutlery_let_go_above_the_basket_counts_once_at_rest(world):
    fork = obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "basket")
    hold_and_release(world, fork, (cx, cy, floor + 0.12), yaw=math.pi / 4)
    world.step(1.0 / 30)
    assert world.referee.tracks[fork.id].placed_in is None, "not while it falls"
    world.step(2.0)
    rep = world.referee.report(left_arena=True)
    o = next(x for x in rep["objects"] if x["id"] == fork.id)
    assert o["state"] == "basket" and o["placed_in"] == "basket" and o["outcome"] == "placed" and o["grasped"]
    assert item_of(rep, fork.id) == {"item": "cutlery into the basket", "points": 40, "object": fork.id}
    assert rep["score"]["total"] == 40 + 10


def test_dropped_from_high_up_does_not_score(world):
    spoon = obj(world, "spoon")
    (cx, cy, _), floor = region_top(world, "basket")
    hold_and_release(world, spoon, (cx, cy, floor + 0.6))
    world.step(2.5)
    rep = world.referee.report(left_arena=False)
    o = next(x for x in rep["objects"] if x["id"] == spoon.id)
    assert o["state"] == "basket" and o["placed_in"] is None and o["outcome"] == "dropped"
    assert item_of(rep, spoon.id)["points"] == 0


def test_in_the_lower_rack_scores(world):
    bowl = obj(world, "bowl")
    r = world.dishwasher.placing_regions["lower_rack"]
    floor = r.center[2] - r.size[2] / 2
    hold_and_release(world, bowl, (r.center[0], r.center[1] - 0.08, floor + 0.05))  # beside the basket
    world.step(2.5)
    rep = world.referee.report(left_arena=False)
    o = next(x for x in rep["objects"] if x["id"] == bowl.id)
    assert o["placed_in"] == "lower_rack" and o["outcome"] == "placed"
    assert item_of(rep, bowl.id) == {"item": "tableware into a rack", "points": 40, "object": bowl.id}


def test_a_plate_leaning_on_the_rack_wall_counts_and_one_let_go_beyond_the_wall_does_not():
    """Let go 7.5 cm inside the lower rack's front wall, a plate comes to rest tilted, leaning on the wall from
    inside: it is in the rack, though pybullet's bounding box (wider than the plate's geometry) pokes out. Let go
    6 cm beyond the wall, it falls onto the door and scores nothing."""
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
            track = w.referee.tracks[plate.id]
            if inside:
                assert pos[2] > floor + 0.03  # resting tilted on the wall, not flat on the floor
                assert p.getAABB(plate.body_id, physicsClientId=w.client)[1][1] > front_y + 0.02
                assert w.referee._extent(plate, pose)[1][1] < front_y + 0.01
                assert track.placed_in == "lower_rack"
            else:
                assert track.placed_in is None and track.state != "lower_rack"
                assert item_of(w.referee.report(False), plate.id)["points"] == 0
        finally:
            w.close()


def test_tray_alternative_scores_30_and_35(world):
    glass, fork = obj(world, "glass"), obj(world, "fork")
    (cx, cy, _), floor = region_top(world, "tray")
    hold_and_release(world, glass, (cx - 0.08, cy, floor + 0.07))
    hold_and_release(world, fork, (cx + 0.08, cy, floor + 0.02), yaw=0.3)
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    assert item_of(rep, glass.id) == {"item": "tableware into the tray", "points": 30, "object": glass.id}
    assert item_of(rep, fork.id) == {"item": "cutlery into the tray", "points": 35, "object": fork.id}
    assert {o["outcome"] for o in rep["objects"] if o["id"] in (glass.id, fork.id)} == {"placed_in_tray"}


def test_cutlery_in_a_rack_is_the_wrong_place_and_the_floor_is_the_floor(world):
    knife_like, bowl = obj(world, "spoon"), obj(world, "bowl")
    r = world.dishwasher.placing_regions["lower_rack"]
    hold_and_release(world, knife_like, (r.center[0], r.center[1], r.center[2] - r.size[2] / 2 + 0.02))
    put(world, bowl, (2.5, 1.5, 0.05))
    world.step(2.0)
    rep = world.referee.report(left_arena=False)
    states = {o["id"]: o for o in rep["objects"]}
    assert states[knife_like.id]["outcome"] == "wrong_place" and item_of(rep, knife_like.id)["points"] == 0
    assert states[bowl.id]["state"] == "on_floor" and states[bowl.id]["outcome"] == "on_floor"


def test_held_object_is_in_the_gripper_and_counts_attempts(world):
    plate = obj(world, "plate")
    pos = p.getBasePositionAndOrientation(plate.body_id, physicsClientId=world.client)[0]
    world.body.grasp_log.append({"time": 0.0, "event": "missed", "object": None, "reason": "closed on air"})
    world.body.grasp_log.append({"time": 0.1, "event": "grasped", "object": plate.body_id, "reason": "ok"})
    world.body.grasp_log.append({"time": 0.2, "event": "released", "object": plate.body_id, "reason": "open"})
    world.referee._nearest_to_hand = lambda: plate.id  # no robot here: the closure happened at the plate
    world.body.held = plate.body_id
    world.step(0.1)
    rep = world.referee.report(left_arena=False)
    o = next(x for x in rep["objects"] if x["id"] == plate.id)
    assert o["state"] == "in_gripper" and o["outcome"] == "in_gripper" and o["grasped"]
    assert o["attempts"] == 2, "a miss near it and a grasp; the release is no attempt"
    assert pos[2] > 0.7


def test_ground_truth_has_identity_and_pose(world):
    gt = world.referee.ground_truth()
    assert [g["id"] for g in gt] == [o.id for o in world.objects]
    for g, o in zip(gt, world.objects, strict=True):
        assert set(g) >= {"id", "class", "kind", "colour", "pose"}
        assert g["class"] == o.object_class and g["kind"] == o.kind
        assert len(g["pose"]["xyz"]) == 3 and len(g["pose"]["quat"]) == 4
        assert g["pose"]["xyz"][2] == pytest.approx(0.75, abs=0.07)


def test_door_item_applies_only_with_a_door_skill_and_a_closed_door():
    from world.scenario import load_scenario

    sc = load_scenario(None)
    closed = sc.model_copy(update={"dishwasher": sc.dishwasher.model_copy(update={"door": "closed", "racks": "in"})})
    w = build_world(closed, robot=None, seed=0)
    try:
        rep = w.referee.report(left_arena=False, door_skill=True)
        door = [i for i in rep["score"]["items"] if i["item"] == "autonomously opening the dishwasher"]
        assert door == [{"item": "autonomously opening the dishwasher", "points": 0, "object": None}]
        assert rep["score"]["max"] == 3 * 40 + 2 * 40 + 10 + 50
        assert "tray" in w.arena.placing_regions and "lower_rack" not in w.arena.placing_regions
        rep = w.referee.report(left_arena=False)
        assert any(i["item"] == "autonomously opening the dishwasher" for i in rep["score"]["not_applicable"])
    finally:
        w.close()
