"""The whole world with a robot: building, stepping, arm-table collisions seen by the referee, and the
`dishwasher scene` command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robots.body import Body, MotionStatus
from world import build_world
from world.build import DT


@pytest.fixture(scope="module")
def hsr_world():
    w = build_world(robot="hsr", seed=2, start="table")
    yield w
    w.close()


def run(world, motion, limit=8.0):
    t_end = world.time + limit
    while motion.status is MotionStatus.RUNNING and world.time < t_end:
        world.step(0.05)
    return motion


def test_the_built_world_offers_a_body_and_keeps_sim_time(hsr_world):
    w = hsr_world
    assert isinstance(w.body, Body)
    assert w.robot.name == "hsr" and w.arena.places["table"] == w.body.odometry()
    t0 = w.time
    w.step(0.1)
    w.step(1.0 / 480)  # half a physics step is kept for later, not lost
    w.step(1.0 / 480)
    assert w.time == pytest.approx(t0 + 0.1 + DT)
    assert w.body.time() == pytest.approx(w.time)
    assert w.body.held_object() is None
    assert w.sensor.params.name == "xtion"  # the HSR's camera is an Xtion
    assert w.body.camera.capture().depth.dtype == np.float32


def test_an_arm_pushed_into_the_table_is_a_recorded_collision(hsr_world):
    w = hsr_world
    body = w.body
    down = run(w, body.arm.follow([{"arm_lift_joint": 0.0, "arm_flex_joint": -1.57, "wrist_flex_joint": 0.0}]))
    assert down.status is MotionStatus.FAILED and "blocked" in down.message  # the table stops the arm
    run(w, body.arm.follow([{"arm_lift_joint": 0.6}]))  # up from under the table top
    w.step(0.5)
    hits = [c for c in w.referee.report(left_arena=False)["collisions"] if c["with"] == "table"]
    assert hits, "the referee must see the arm hit the table"
    # driven into the table top by the lift, the arm presses with well over 100 N: a major collision (the 2018
    # rulebook's line is 40 N)
    assert all(c["severity"] == "major" and c["force"] > 100.0 and c["duration"] > 0 and c["link"] for c in hits)
    assert {c["link"] for c in hits} & {*w.spawned.link_index}


def test_scene_command_writes_views_and_ground_truth(tmp_path):
    from executive.cli import main

    code = main(["scene", "--robot", "justina", "--seed", "5", "--out", str(tmp_path)])
    assert code == 0  # Justina reaches her look_at_table pose (exit 1 would say she did not)
    for name in ("head_rgb.png", "head_depth.npy", "head_depth.png", "observer.png", "scene.json"):
        assert (tmp_path / name).is_file(), name
    scene = json.loads((tmp_path / "scene.json").read_text())
    assert scene["robot"] == "justina" and scene["seed"] == 5 and scene["scenario"] == "pgdc2018"
    assert scene["sensor"] == "realsense_d435" and scene["notes"] == []
    assert len(scene["objects"]) == 5
    for o in scene["objects"]:
        assert set(o) >= {"id", "class", "kind", "colour", "pose"}
    depth = np.load(tmp_path / "head_depth.npy")
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    assert 0.0 < np.isnan(depth).mean() < 0.5 and 0.3 < np.nanmedian(depth) < 3.0


def test_scene_command_reports_a_bad_scenario_with_its_line(tmp_path, capsys):
    from executive.cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nobjects:\n  - {kind: plate, colour: reddish}\n")
    assert main(["scene", "--scenario", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert f"{bad}:3:" in capsys.readouterr().err
