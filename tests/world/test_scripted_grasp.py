"""With each robot, a scripted grasp of each class holds, and a badly oriented one does not.

The world is `build_world` on a scenario with explicit object poses (assets/grasp_scenario.yaml): one object per
case along the table's front. The grasp is the skills' own (`skills.grasping.plan_grasp` on the record perception
would give), the pick what a skill does: the base placed in front of the object by whole-body IK, the arm moved
by IK to a pre-grasp and down to the class-specific grasp pose (plate and bowl: the rim from above; knife: from
above, fingers across it; glass: from the side), close, lift by the plan's lift height,
then drive back and turn away from the table and return. "Holds" means the assisted grasp took the object, it
rose with the hand and it was still held after the drive. A bad grasp (fingers closing along
the knife, so the pads land on its handle; or closing in the air beside a glass) must leave it on the table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from simbody_grasping import place_base_for, run, scripted_pick, seen_record, shipped_grasps, step

from robots.body import MotionStatus, Pose2D
from world import build_world
from world.tableware import model

SCENARIO = Path(__file__).parent / "assets" / "grasp_scenario.yaml"
ROBOTS = ("hsr", "justina", "tiago")


@pytest.fixture(scope="module", params=ROBOTS)
def world(request):
    w = build_world(SCENARIO, robot=request.param, seed=0)
    yield w
    w.close()


def _bottom(world, obj) -> tuple[np.ndarray, float]:
    """Footprint centre (on the table) and yaw of an object, from its centre-of-mass pose."""
    pos, orn = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=world.client)
    rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
    return np.asarray(pos) - rot @ model(obj.kind).com, float(np.arctan2(rot[1, 0], rot[0, 0]))


def _pick(world, object_id: str, bad: str | None = None):
    """Pick one object by script, then carry it away from the table and back (back 0.2 m, turning 0.6 rad).

    Returns (held, rise of the object, referee state, {stage: (status, message)}).
    """
    robot, body, arena = world.robot, world.body, world.arena
    obj = world.object_by_id(object_id)
    origin, _ = _bottom(world, obj)
    start_z = origin[2]
    front = arena.table_center[0] - arena.table_size[0] / 2
    guess = Pose2D(front - 0.45, origin[1], 0.0)
    radius = robot.profile.base.footprint_radius
    # In front of its object (within 0.15 m sideways), so that the arm never sweeps over a neighbour.
    bounds = ((front - 0.8, front - radius - 0.03), (origin[1] - 0.15, origin[1] + 0.15), (-0.6, 0.6))
    plan, base, joints = place_base_for(
        robot, shipped_grasps(robot, seen_record(world, obj), guess, arena.table_height, bad=bad), guess, bounds
    )
    try:
        log = scripted_pick(body, robot, world, plan, base, joints)
        rise = float(_bottom(world, obj)[0][2] - start_z)
        for stage, motion in (("carry", body.base.move_relative(-0.2, 0.0, 0.6)), ("return", None)):
            motion = motion or body.base.move_to(base)
            run(body, motion, world)
            log[stage] = (motion.status, motion.message)
        held = body.held_object() == obj.body_id
        return held, rise, world.referee.state_of(obj), log
    finally:
        body.gripper.open()  # releases at once; the next pick's open() supersedes the motion
        step(body, world, 60)


@pytest.mark.parametrize("object_id", ["plate", "bowl", "knife", "glass"])  # dish, bowl, cutlery, glass
def test_class_specific_grasp_holds(world, object_id):
    held, rise, state, log = _pick(world, object_id)
    body_id = world.object_by_id(object_id).body_id
    assert held and state == "in_gripper", (log, world.body.grasp_log[-3:])
    assert [e["event"] for e in world.body.grasp_log if e["object"] == body_id] == ["grasped", "released"]
    assert rise > 0.08, f"the {object_id} rose only {rise:.3f} m: {log}"
    assert all(status is MotionStatus.SUCCEEDED for status, _ in log.values()), log


@pytest.mark.parametrize(("object_id", "bad"), [("knife_bad", "long_axis"), ("glass_bad", "air")])
def test_badly_oriented_grasp_does_not_hold(world, object_id, bad):
    held, rise, state, log = _pick(world, object_id, bad=bad)
    assert not held and state == "on_table", log
    last = world.body.grasp_log[-1]  # the close (a miss logs no object, so nothing is released after it)
    assert last["event"] == "missed", last
    assert ("no finger pad touches" if bad == "air" else "do not push on it along the closing axis") in last["reason"]
    assert abs(rise) < 0.02, f"the {object_id} moved {rise:.3f} m up without a grasp: {log}"
