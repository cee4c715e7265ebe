"""Fault injection: the spec's validation, and each fault doing what it says, counted for the report."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pybullet as p
import pytest

from robots.body import CameraIntrinsics
from world import ScenarioError, build_world
from world.faults import FaultInjector, FaultsSpec, load_faults
from world.scenario import TableFrame
from world.sensor import look_at

SMALL = CameraIntrinsics.from_fov(160, 120, math.radians(58))
VIEW = look_at((0.75, 0.0, 1.45), (1.35, 0.0, 0.75))


@pytest.mark.parametrize(
    "spec, says",
    [
        ({"nudge": {"distance": 0.05}}, "exactly one of"),
        ({"nudge": {"after": "first_perception", "at": 3.0}}, "exactly one of"),
        ({"grasp_slip": {"dish": 1.5}}, "probability"),
        ({"grasp_slip": {"saucer": 0.5}}, "grasp_slip.saucer"),
        ({"frame_dropout": -0.1}, "frame_dropout"),
        ({"blocked_rack": "dishrack"}, "blocked_rack"),
        ({"lightning_change": {"at": 1}}, "lightning_change"),
    ],
)
def test_bad_fault_specs_are_rejected_with_the_field(spec, says):
    with pytest.raises(ScenarioError, match=says):
        load_faults(spec)


def test_faults_file_errors_have_line_numbers(tmp_path):
    path = tmp_path / "f.yaml"
    path.write_text("frame_dropout: 0.1\nnudge:\n  at: 2.0\n  distanse: 0.1\n")
    with pytest.raises(ScenarioError, match=r"f\.yaml:4:3: nudge\.distanse: unknown field.*'distance'"):
        load_faults(path)
    path.write_text("frame_dropout: 0.1\n")
    assert load_faults(path) == FaultsSpec(frame_dropout=0.1)


def test_grasp_slip_is_per_class_and_counted_when_the_object_leaves_the_hand():
    inj = FaultInjector(FaultsSpec(grasp_slip={"cutlery": 1.0, "dish": 0.0}), np.random.default_rng(0))
    world = SimpleNamespace(
        time=10.0,
        objects=[
            SimpleNamespace(body_id=5, id="fork_blue", object_class="cutlery"),
            SimpleNamespace(body_id=6, id="plate_red", object_class="dish"),
        ],
    )
    inj.attach(world)
    assert inj.should_slip(5) and not inj.should_slip(6) and not inj.should_slip(99)
    assert inj.report() == {"counts": {}, "events": []}, "deciding a slip injects nothing yet"
    world.time = 12.25  # the body reports the slip when it happens, later in the carry
    inj.slipped(5, "carry")
    assert inj.report() == {
        "counts": {"grasp_slip": 1},
        "events": [{"time": 12.25, "fault": "grasp_slip", "object": "fork_blue", "during": "carry"}],
    }


def test_lighting_change_at_a_sim_time():
    w = build_world(
        robot=None, seed=0, faults={"lighting_change": {"at": 0.5, "intensity": 0.2, "colour_temperature": 2700}}
    )
    try:
        before = w.sensor.render(VIEW, SMALL, 0.1, 10.0)[0].mean()
        w.step(0.4)
        assert w.sensor.lighting.intensity != 0.2
        w.step(0.2)
        assert w.sensor.lighting.intensity == 0.2 and w.sensor.lighting.colour_temperature == 2700
        after = w.sensor.render(VIEW, SMALL, 0.1, 10.0)[0].mean()
        assert after < before - 10
        assert w.faults.counts == {"lighting_change": 1}
    finally:
        w.close()


def test_nudge_after_the_first_perception_moves_one_object():
    w = build_world(
        robot=None,
        seed=0,
        faults={"nudge": {"after": "first_perception", "delay": 0.3, "distance": 0.06, "object": "bowl_green"}},
    )
    try:
        bowl = w.object_by_id("bowl_green")
        start = p.getBasePositionAndOrientation(bowl.body_id, physicsClientId=w.client)[0]
        w.step(1.0)
        assert p.getBasePositionAndOrientation(bowl.body_id, physicsClientId=w.client)[0] == pytest.approx(
            start, abs=1e-4
        )
        w.sensor.render(VIEW, SMALL, 0.1, 10.0)  # the robot looks
        w.step(0.2)
        assert not w.faults.counts
        w.step(0.5)
        now = p.getBasePositionAndOrientation(bowl.body_id, physicsClientId=w.client)[0]
        assert math.dist(start[:2], now[:2]) == pytest.approx(0.06, abs=0.01)
        assert w.faults.counts == {"nudge": 1} and w.faults.events[0]["object"] == "bowl_green"
        assert w.referee.report(False)["faults"]["counts"] == {"nudge": 1}
    finally:
        w.close()


def test_unreachable_object_and_blocked_basket_are_built_in():
    w = build_world(
        robot=None, seed=3, faults={"unreachable": {"object": "plate_red", "depth": 0.5}, "blocked_rack": "basket"}
    )
    try:
        frame = TableFrame(w.scenario.table)
        pos = p.getBasePositionAndOrientation(w.object_by_id("plate_red").body_id, physicsClientId=w.client)[0]
        assert frame.reach_distance(*frame.from_world(pos[0], pos[1])) >= 0.49
        basket = w.dishwasher.scoring_regions["basket"]
        lo, hi = p.getAABB(w.furniture.blocker, physicsClientId=w.client)
        for k in range(2):
            assert basket.center[k] - basket.size[k] / 2 <= lo[k] and hi[k] <= basket.center[k] + basket.size[k] / 2
        assert w.faults.counts == {"unreachable": 1, "blocked_rack": 1}
    finally:
        w.close()


def test_depth_burst_adds_heavy_noise():
    w = build_world(robot=None, seed=0, faults={"depth_burst": {"probability": 1.0, "sigma": 0.05, "fraction": 0.5}})
    try:
        pose = look_at((3.0, 2.5, 1.0), (3.0, 2.5001, 0.0))
        _, depth = w.sensor.render(pose, SMALL, 0.1, 10.0)
        assert np.nanstd(depth) > 0.02
        assert w.faults.counts["depth_burst"] == 1 and w.sensor.stats.bursts == 1
    finally:
        w.close()


def test_scenario_faults_apply_and_build_faults_replace_them(tmp_path):
    from world.scenario import load_scenario

    sc = load_scenario(None).model_copy(update={"faults": FaultsSpec(frame_dropout=1.0)})
    w = build_world(sc, robot=None, seed=0)
    try:
        assert w.sensor.render(VIEW, SMALL, 0.1, 10.0) is None
    finally:
        w.close()
    w = build_world(sc, robot=None, seed=0, faults={})
    try:
        assert w.sensor.render(VIEW, SMALL, 0.1, 10.0) is not None
    finally:
        w.close()
