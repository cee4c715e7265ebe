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


# --- the rules at their edges, the held box and the messages, exactly ---------------------------------------


def _box_rec(cls, colour, centroid, lo=None, hi=None):
    rec = {"class": cls, "colour": colour, "centroid": list(centroid)}
    if lo is not None:
        rec["box_min"], rec["box_max"] = list(lo), list(hi)
    return rec


BOXED = _box_rec("bowl", "green", (1.0, 0.0, 0.75), lo=(0.875, -0.125, 0.75), hi=(1.125, 0.125, 0.8125))


def test_the_distance_rule_includes_its_radius():
    at = _box_rec("bowl", "green", (1.0625, 0.0, 0.75))  # 6.25 cm, exact in binary
    assert still_there([at], BOXED, True, 0.0625, False, 0.0) is at
    assert still_there([at], BOXED, True, 0.0624, False, 0.0) is None


def test_the_box_rule_includes_its_faces_and_grows_by_the_margin():
    for corner in (BOXED["box_min"], BOXED["box_max"]):
        on = _box_rec("bowl", "green", corner)
        assert still_there([on], BOXED, False, 0.05, True, 0.0) is on
    below = _box_rec("bowl", "green", (0.8671875, -0.1328125, 0.75))  # 7.8 mm outside the low corner in x and y
    above = _box_rec("bowl", "green", (1.1328125, 0.1328125, 0.8125))  # and outside the high one
    for r in (below, above):
        assert still_there([r], BOXED, False, 0.05, True, 0.0) is None
        assert still_there([r], BOXED, False, 0.05, True, 0.01) is r  # within the 1 cm margin


def test_the_box_rule_uses_the_whole_box_not_only_the_centroid():
    # pushed towards the box's low corner: inside the box, below the old centroid in x and y
    pushed = _box_rec("bowl", "green", (0.9, -0.1, 0.75))
    assert still_there([pushed], BOXED, False, 0.05, True, 0.0) is pushed
    # without a box the rule shrinks to the old centroid (grown by the margin)
    bare = _box_rec("bowl", "green", (1.0, 0.0, 0.75))
    near = _box_rec("bowl", "green", (1.0078125, -0.0078125, 0.75))
    assert still_there([near], bare, False, 0.05, True, 0.01) is near
    assert still_there([near], bare, False, 0.05, True, 0.0) is None


def test_other_detections_before_the_one_still_there_do_not_hide_it():
    other = _box_rec("dish", "green", (1.0, 0.0, 0.75))
    same = _box_rec("bowl", "green", (1.01, 0.0, 0.75))
    assert still_there([other, same], BOXED, True, 0.05, False, 0.0) is same


def test_the_held_box_is_as_large_as_the_objects_largest_extent_whichever_it_is():
    robot = load_robot("hsr")
    ctx = make_context(robot, perception=ScriptedPerception([[]]))
    v = VerifyGrasp("verify")
    v.setup(context=ctx)
    bb_set("/task/grasp", {"object_offset": [0.0, 0.0, 0.05]})
    q = robot.named_pose("home")
    for size, height, largest in (
        ([0.18, 0.02, 0.01], 0.01, 0.18),  # a fork: its length
        ([0.02, 0.16, 0.01], 0.01, 0.16),  # turned: still its length
        ([0.07, 0.07, 0.12], 0.12, 0.12),  # a glass: its height
    ):
        bb_set("/task/target", dict(OLD, size=size, height=height))
        _, half = v.held_box(q)
        assert half.shape == (3,) and np.allclose(half, largest / 2 + HELD_MARGIN)
    bb_set("/task/target", {k: v_ for k, v_ in OLD.items() if k not in ("size", "height")})
    _, half = v.held_box(q)
    assert np.allclose(half, HELD_MARGIN)  # nothing known about it: only the margin


class _Store:
    def __init__(self):
        self.saved = []

    def save_image(self, tag, rgb, caption=""):
        self.saved.append((tag, rgb.shape, caption))


def test_the_messages_say_what_was_seen_and_the_frame_is_saved_with_them():
    # gone: SUCCESS
    status, v, _ = _verify(ScriptedPerception([[]]))
    assert status == Status.SUCCESS and v.feedback_message == "the green bowl has left the table"
    # pushed 7 cm inside its box: still there, by the box rule
    base_xyz = (0.9 - 0.25 + 0.07, 0.1, 0.75)
    robot = load_robot("hsr")
    seen = make_info("bowl", "green", base_xyz, size=(0.15, 0.15, 0.065))
    perception = ScriptedPerception([[seen]])
    ctx = make_context(robot, perception=perception)
    ctx.artifacts = _Store()
    v = VerifyGrasp("verify", params=VerifyGrasp.Params(tag="check"))
    v.setup(context=ctx)
    bb_set("/task/target", OLD)
    bb_set("/task/grasp_opening", 0.03)
    assert tick_until_done(v, ctx) == Status.FAILURE
    assert v.feedback_message == "the green bowl is still on the table (7.0 cm from where it was)"
    ((tag, shape, caption),) = ctx.artifacts.saved
    assert tag == "check" and shape == (48, 64, 3) and caption == f"verify: {v.feedback_message}"
    assert perception.annotated == [[seen]]  # the saved frame shows what was detected


def test_each_rule_switch_reaches_the_check():
    base = (0.9 - 0.25, 0.1, 0.75)
    near = [[make_info("bowl", "green", (base[0] + 0.03, base[1], base[2]), size=(0.15, 0.15, 0.065))]]
    # 3 cm away: the distance rule alone catches it
    status, _, _ = _verify(ScriptedPerception(near), use_box=False)
    assert status == Status.FAILURE
    status, _, _ = _verify(ScriptedPerception(near), use_box=False, use_distance=False)
    assert status == Status.SUCCESS
    pushed = [[make_info("bowl", "green", (base[0] + 0.07, base[1], base[2]), size=(0.15, 0.15, 0.065))]]
    # 7 cm away, inside the old box: the box rule alone catches it
    status, _, _ = _verify(ScriptedPerception(pushed), use_distance=False)
    assert status == Status.FAILURE


def test_fingers_closed_on_nothing_say_how_far_they_closed():
    status, v, _ = _verify(ScriptedPerception([[]]), opening=0.004)
    assert status == Status.FAILURE and v.feedback_message == "the fingers closed on nothing (4 mm)"
