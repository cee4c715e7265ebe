"""Scenario files: validation with file:line:column errors, and seeded random layouts (pure geometry)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from world.scenario import (
    DEFAULT_SCENARIO,
    Scenario,
    ScenarioError,
    TableFrame,
    layout,
    load_scenario,
    shipped_scenarios,
)
from world.sensor import PRESETS, preset_for_sensor


def write(tmp_path, text: str):
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return path


MINIMAL = """
name: t
objects:
  - {kind: plate, colour: red}
  - {kind: fork, colour: blue}
"""


def test_shipped_scenarios_load_and_pgdc2018_is_the_2018_setup():
    names = {p.stem for p in shipped_scenarios()}
    assert {"pgdc2018", "hard"} <= names
    sc = load_scenario(None)
    assert sc.name == "pgdc2018" and load_scenario(DEFAULT_SCENARIO) == sc
    classes = [o.cls for o in sc.objects]
    assert classes.count("cutlery") == 2 and len(classes) - classes.count("cutlery") == 3
    assert "dish" in classes
    assert sc.dishwasher.door == "open" and sc.dishwasher.lower == "out" and sc.dishwasher.upper == "out"
    assert sc.time_limit == 600
    hard = load_scenario("hard")
    assert len(hard.objects) > len(sc.objects)
    assert any(o.touching for o in hard.objects)
    assert hard.lighting.intensity < sc.lighting.intensity and hard.lighting.ambient < sc.lighting.ambient


@pytest.mark.parametrize(
    "body, where, says",
    [
        ("name: t\nobjects:\n  - {kind: saucer, colour: red}\n", ":3:", "objects.0.kind"),
        ("name: t\nobjects:\n  - {kind: plate, colour: red}\ntabel: {}\n", ":4:1:", "did you mean 'table'"),
        ("name: t\nobjects:\n  - {kind: plate, colour: mauve}\n", ":3:", "unknown colour 'mauve'"),
        ("name: t\nobjects:\n  - {kind: plate, colour: red, class: cutlery}\n", ":3:", "is of class 'dish'"),
        (
            "name: t\nobjects:\n  - {kind: plate, colour: red}\n  - {kind: fork, colour: red, touching: plat}\n",
            ":4:31:",
            "no object with id 'plat'",
        ),
        (
            "name: t\ndishwasher:\n  pose: [0, 0, 45]\nobjects:\n  - {kind: plate, colour: red}\n",
            ":3:",
            "multiple of 90",
        ),
        (
            "name: t\ndishwasher:\n  door: closed\nobjects:\n  - {kind: plate, colour: red}\n",
            ":2:",
            "racks can be out only with the door open",
        ),
        ("name: t\n", ":1:1:", "missing required field 'objects'"),
        ("name: t\nobjects: [\n", ":", "not valid YAML"),
        ("name: t\nsensor: {preset: kinect_v2}\nobjects:\n  - {kind: plate, colour: red}\n", ":2:", "sensor.preset"),
    ],
)
def test_errors_name_file_line_column_and_what_to_change(tmp_path, body, where, says):
    path = write(tmp_path, body)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)), msg
    assert where in msg and says in msg, msg


def test_missing_file_lists_the_shipped_scenarios(tmp_path):
    with pytest.raises(ScenarioError, match="pgdc2018"):
        load_scenario(tmp_path / "nope.yaml")


def test_default_ids_are_unique_and_readable(tmp_path):
    sc = load_scenario(write(tmp_path, MINIMAL + "  - {kind: plate, colour: red}\n"))
    assert sc.object_ids() == ["plate_red", "fork_blue", "plate_red_2"]


def _check_layout(sc: Scenario, seed: int) -> None:
    frame = TableFrame(sc.table)
    placements = layout(sc, seed)
    fps = [pl.footprint() for pl in placements]
    touching = {(o_id, o.touching) for o_id, o in zip(sc.object_ids(), sc.objects, strict=True) if o.touching}
    for i, a in enumerate(placements):
        assert frame.contains(fps[i]), (seed, a.id)
        assert frame.reach_distance(a.x, a.y) <= sc.table.reach_for(a.object_class) + 1e-9, (seed, a.id)
        for j in range(i + 1, len(placements)):
            d = fps[i].distance(fps[j])
            pair = (a.id, placements[j].id)
            if pair in touching or pair[::-1] in touching:
                assert 0.0 < d <= sc.layout.touching_gap + 1e-6, (seed, pair, d)
            else:
                assert d >= sc.layout.min_gap - 1e-9, (seed, pair, d)


@pytest.mark.parametrize("name", ["pgdc2018", "hard"])
def test_200_seeded_layouts_keep_apart_on_the_table_and_within_reach(name):
    sc = load_scenario(name)
    for seed in range(200 if name == "pgdc2018" else 25):
        _check_layout(sc, seed)


def test_same_seed_same_layout_other_seed_other_layout():
    sc = load_scenario(None)
    a, b, c = layout(sc, 7), layout(sc, 7), layout(sc, 8)
    assert a == b
    assert [(p.x, p.y) for p in a] != [(p.x, p.y) for p in c]


def test_access_sides_decide_where_objects_may_go(tmp_path):
    sc = load_scenario(write(tmp_path, MINIMAL + "table: {access_sides: [back], reach_depth: 0.25}\n"))
    for seed in range(30):
        for pl in layout(sc, seed):
            assert pl.x >= sc.table.size[0] / 2 - 0.25 - 1e-9  # near the back edge


def test_unreachable_object_goes_beyond_reach_of_every_usable_side():
    sc = load_scenario(None)
    frame = TableFrame(sc.table)
    for seed in range(20):
        placed = {p.id: p for p in layout(sc, seed, unreachable=("bowl_green", 0.55))}
        bowl = placed["bowl_green"]
        assert frame.reach_distance(bowl.x, bowl.y) >= 0.55
        others = [p for p in placed.values() if p.id != "bowl_green"]
        assert all(frame.reach_distance(p.x, p.y) <= sc.table.reach_for(p.object_class) for p in others)


def test_a_crowded_table_fails_with_a_hint(tmp_path):
    objs = "".join("  - {kind: plate, colour: red}\n" for _ in range(12))
    sc = load_scenario(write(tmp_path, "name: t\nlayout: {max_attempts: 50}\nobjects:\n" + objs))
    with pytest.raises(ScenarioError, match="no free place found.*reach_depth"):
        layout(sc, 0)


def test_explicit_pose_off_the_table_is_an_error(tmp_path):
    sc = load_scenario(write(tmp_path, "name: t\nobjects:\n  - {kind: plate, colour: red, pose: [0.5, 0, 0]}\n"))
    with pytest.raises(ScenarioError, match="off the table"):
        layout(sc, 0)


def test_sensor_presets_name_their_sensor_and_resolve_per_robot():
    assert preset_for_sensor("ASUS Xtion PRO LIVE") == "xtion"
    assert preset_for_sensor("Intel RealSense (realsense2_camera rs_rgbd)") == "realsense_d435"
    assert preset_for_sensor("something else") == "kinect_v1"
    for name, prm in PRESETS.items():
        assert prm.name == name and prm.imitates
    kin = PRESETS["kinect_v1"]
    assert kin.sigma(0.4) == pytest.approx(0.0012) and kin.sigma(1.4) == pytest.approx(0.0012 + 0.0019)
    sc = load_scenario(None)
    xt = sc.sensor.resolve("ASUS Xtion PRO LIVE", (0.5, 9.2))
    assert xt.name == "xtion" and xt.enabled and xt.max_range == 3.5 and xt.min_range == 0.5
    rs = sc.sensor.resolve("Intel RealSense", (0.3, 3.5))
    assert rs.name == "realsense_d435" and rs.min_range == 0.3 and math.isclose(rs.max_range, 3.5)


def test_sensor_overrides_and_noise_none(tmp_path):
    sc = load_scenario(write(tmp_path, MINIMAL + "sensor: {preset: kinect_v1, noise: none, rgb_read_noise: 9}\n"))
    prm = sc.sensor.resolve("whatever")
    assert prm.name == "kinect_v1" and not prm.enabled and prm.rgb_read_noise == 9


def test_layout_footprints_are_real_sizes():
    sc = load_scenario(None)
    plate = next(p for p in layout(sc, 0) if p.kind == "plate")
    fp = plate.footprint()
    assert fp.radius == pytest.approx(0.12)
    fork = next(p for p in layout(sc, 0) if p.kind == "fork")
    pts = fork.footprint().points()
    extent = np.ptp(pts @ np.array([math.cos(fork.yaw), math.sin(fork.yaw)]))
    assert extent == pytest.approx(0.18, abs=1e-6)


def test_build_world_reports_bad_input_as_scenario_errors():
    from world import build_world

    with pytest.raises(ScenarioError, match="r2d2"):
        build_world(robot="r2d2")
    with pytest.raises(ScenarioError, match="no place 'kitchen'"):
        build_world(robot="hsr", start="kitchen")
    with pytest.raises(ScenarioError, match="no such scenario"):
        build_world("no_such_scenario", robot=None)
