"""Visual verification of a grasp: both rules, each switchable, the gripper cue, and the retry bound."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from executive.loader import build_tree, load_tree_text
from robots import load_robot
from robots.body import Pose2D
from skills.kinematics import grasp_frame_pose
from skills.tabletop import failures_of, to_record
from skills.verify import HELD_MARGIN, VerifyGrasp, still_there
from tests.skills.fakes import (
    ScriptedPerception,
    bb_get,
    bb_set,
    make_context,
    make_info,
    setup_all,
    tick_until_done,
)

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def _rec(cls, colour, xyz, size=(0.07, 0.07, 0.1)):
    return to_record(make_info(cls, colour, xyz, size=size), ORIGIN)


OLD = _rec("bowl", "green", (0.9, 0.1, 0.75), size=(0.15, 0.15, 0.065))


def test_same_class_and_colour_near_the_old_centroid_means_the_grasp_failed():
    near = _rec("bowl", "green", (0.93, 0.11, 0.75))
    assert still_there([near], OLD, True, 0.05, False, 0.0) is near
    assert still_there([near], OLD, True, 0.02, False, 0.0) is None  # farther than the radius
    # other colour or other class at the same place: a different object, the grasp worked
    assert still_there([_rec("bowl", "red", (0.9, 0.1, 0.75))], OLD, True, 0.05, True, 0.01) is None
    assert still_there([_rec("dish", "green", (0.9, 0.1, 0.75))], OLD, True, 0.05, True, 0.01) is None


def test_a_centroid_inside_the_old_box_means_the_grasp_failed():
    pushed = _rec("bowl", "green", (0.96, 0.14, 0.75))  # 7 cm away, inside the 15 cm box
    assert still_there([pushed], OLD, True, 0.05, False, 0.0) is None  # the radius rule alone misses it
    assert still_there([pushed], OLD, False, 0.05, True, 0.0) is pushed
    assert still_there([pushed], OLD, False, 0.05, False, 0.0) is None  # both rules off


def test_an_object_lifted_in_the_hand_is_not_on_the_table():
    held = _rec("bowl", "green", (0.9, 0.1, 0.95))  # right above, 20 cm up
    assert still_there([held], OLD, True, 0.05, True, 0.01) is None


def _verify(perception, opening=0.03, **params):
    robot = load_robot("hsr")
    ctx = make_context(robot, perception=perception)
    v = VerifyGrasp("verify", params=VerifyGrasp.Params(**params))
    v.setup(context=ctx)
    bb_set("/task/target", OLD)
    if opening is not None:
        bb_set("/task/grasp_opening", opening)
    return tick_until_done(v, ctx), v, ctx


def test_verify_fails_when_the_object_is_still_there_and_succeeds_when_it_is_gone():
    base_xyz = (0.9 - 0.25, 0.1, 0.75)  # OLD in the base frame of the robot at (0.25, 0, 0)
    still = ScriptedPerception([[make_info("bowl", "green", base_xyz, size=(0.15, 0.15, 0.065))]])
    status, v, ctx = _verify(still)
    assert status == Status.FAILURE and "still on the table" in v.feedback_message
    assert ctx.body.of_kind("head"), "it looks at the old centroid first"
    gone = ScriptedPerception([[make_info("dish", "red", (0.7, -0.3, 0.75))]])
    status, v, _ = _verify(gone)
    assert status == Status.SUCCESS
    assert [r["class"] for r in bb_get("/perception/verify_objects")] == ["dish"]


def test_fingers_closed_on_nothing_fail_without_looking_unless_switched_off():
    gone = ScriptedPerception([[]])
    status, v, ctx = _verify(gone, opening=0.004)
    assert status == Status.FAILURE and "nothing" in v.feedback_message
    assert gone.calls == 0
    status, v, ctx = _verify(gone, opening=0.004, use_gripper=False)
    assert status == Status.SUCCESS


def test_an_object_that_slipped_out_after_the_grasp_is_noticed_from_the_live_opening():
    robot = load_robot("hsr")
    gone = ScriptedPerception([[]])  # the camera would not see it on the table (it fell elsewhere)
    ctx = make_context(robot, perception=gone)
    ctx.body.width = robot.profile.gripper.min_opening + 0.001  # closed since; 30 mm when the grasp closed
    v = VerifyGrasp("verify")
    v.setup(context=ctx)
    bb_set("/task/target", OLD)
    bb_set("/task/grasp_opening", 0.03)
    assert tick_until_done(v, ctx) == Status.FAILURE and "nothing" in v.feedback_message
    assert gone.calls == 0
    ctx.body.width = 0.03  # still held: the camera decides
    v = VerifyGrasp("verify")
    v.setup(context=ctx)
    assert tick_until_done(v, ctx) == Status.SUCCESS and gone.calls == 1


def test_the_object_in_the_hand_is_masked_where_the_grasp_record_puts_it():
    robot = load_robot("hsr")
    ctx = make_context(robot, perception=ScriptedPerception([[]]))
    v = VerifyGrasp("verify")
    v.setup(context=ctx)
    bb_set("/task/target", OLD)
    q = robot.named_pose("home")
    assert v.held_box(q) is None  # no grasp record: nothing but the body is masked
    bb_set("/task/grasp", {"object_offset": [0.0, 0.0, 0.07]})
    pose, half = v.held_box(q)
    hand = grasp_frame_pose(robot, q)
    assert np.allclose(pose[:3, 3], hand[:3, 3] + 0.07 * hand[:3, 2])
    assert np.allclose(half, 0.15 / 2 + HELD_MARGIN)  # the bowl's largest extent, whichever way it hangs


def test_dropped_frames_are_waited_out():
    gone = ScriptedPerception([[]])
    robot = load_robot("hsr")
    ctx = make_context(robot, perception=gone)
    ctx.body.dropped = 3
    v = VerifyGrasp("verify")
    v.setup(context=ctx)
    bb_set("/task/target", OLD)
    assert tick_until_done(v, ctx) == Status.SUCCESS
    assert ctx.body.captures == 1 and ctx.body.dropped == 0


RETRY_TREE = """
name: retry_bound
imports: [skills]
root:
  sequence:
    children:
      - perceive_table: {objects: /perception/objects}
      - select_target: {objects: /perception/objects, target: /task/target}
      - retry:
          attempts: 3
          child:
            selector:
              children:
                - sequence:
                    children:
                      - grasp: {}
                      - verify_grasp: {target: /task/target, look: false}
                - sequence:
                    children:
                      - mark_failed: {target: /task/target}
                      - always_failure: {}
"""


@pytest.mark.parametrize("succeed_on", [None, 2])
def test_a_failed_verification_is_retried_at_most_three_times(succeed_on):
    robot = load_robot("hsr")
    info = make_info("glass", "blue", (0.6, 0.0, 0.78))
    # the first detection, then what each verification sees: the glass is still there, until `succeed_on`
    views = [[info]] + [[info] if succeed_on is None or k < succeed_on else [] for k in range(1, 6)] + [[]]
    perception = ScriptedPerception(views)
    ctx = make_context(robot, perception=perception)
    tree = build_tree(load_tree_text(RETRY_TREE))
    setup_all(tree.root, ctx)
    status = tick_until_done(tree.root, ctx)
    closes = [m for m in ctx.body.of_kind("gripper") if "close" in m.command]
    target = bb_get("/task/target")
    if succeed_on is None:
        assert status == Status.FAILURE
        assert len(closes) == 3  # three attempts, no more
        assert failures_of(ctx.shared, target) == 3
    else:
        assert status == Status.SUCCESS
        assert len(closes) == succeed_on
        assert failures_of(ctx.shared, target) == succeed_on - 1
    assert np.isfinite(target["centroid"]).all()
