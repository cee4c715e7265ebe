"""The self-filter: the robot's links projected into its camera image from the joint states."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from robots import load_robot
from skills.head import look_angles
from skills.self_filter import SelfFilter, box_polytope, mesh_bounds, prism_polytope


def _project(point, pose, k):
    p = np.linalg.inv(pose) @ np.r_[point, 1.0]
    return k.fx * p[0] / p[2] + k.cx, k.fy * p[1] / p[2] + k.cy


def test_the_prism_contains_its_cylinder_and_the_box_has_twelve_edges():
    verts, edges = prism_polytope(0.05, 0.1, sides=8)
    assert verts.shape == (16, 3) and edges.shape == (24, 2)
    # every point of the circle lies inside the polygon: its edges' distance from the axis is the radius
    ring = verts[:8, :2]
    mids = (ring + np.roll(ring, -1, axis=0)) / 2.0
    assert np.allclose(np.linalg.norm(mids, axis=1), 0.05)
    bv, be = box_polytope(np.array([0.1, 0.2, 0.3]))
    assert be.shape == (12, 2)
    assert np.allclose(np.abs(bv).max(axis=0), [0.1, 0.2, 0.3])
    # each edge joins corners that differ in one coordinate only
    assert all(np.count_nonzero(bv[i] != bv[j]) == 1 for i, j in be)


def test_mesh_bounds_read_binary_and_ascii_stl_and_collada(tmp_path):
    tri = [(0.0, 0.0, 0.0), (0.2, -0.1, 0.0), (0.0, 0.3, 0.05)]
    data = bytearray(80) + struct.pack("<I", 1) + struct.pack("<3f", 0, 0, 1)
    for v in tri:
        data += struct.pack("<3f", *v)
    data += struct.pack("<H", 0)
    (tmp_path / "a.stl").write_bytes(bytes(data))
    lo, hi = mesh_bounds(tmp_path / "a.stl")
    assert np.allclose(lo, [0, -0.1, 0]) and np.allclose(hi, [0.2, 0.3, 0.05], atol=1e-6)
    text = "solid t\nfacet normal 0 0 1\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in tri)
    (tmp_path / "b.stl").write_text(text + "endloop\nendfacet\nendsolid t\n")
    lo2, hi2 = mesh_bounds(tmp_path / "b.stl")
    assert np.allclose(lo2, lo) and np.allclose(hi2, hi, atol=1e-6)
    dae = (
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema"><asset><unit meter="0.001"/></asset>'
        '<library_geometries><geometry><mesh><source id="m-positions"><float_array id="m-positions-array" count="6">'
        "0 0 0 100 -50 20</float_array></source></mesh></geometry></library_geometries></COLLADA>"
    )
    (tmp_path / "c.dae").write_text(dae)
    lo3, hi3 = mesh_bounds(tmp_path / "c.dae")
    assert np.allclose(lo3, [0, -0.05, 0]) and np.allclose(hi3, [0.1, 0, 0.02])
    assert mesh_bounds(tmp_path / "missing.stl") is None


def test_hsr_hand_in_front_of_the_camera_is_masked_and_the_rest_of_the_image_is_not():
    robot = load_robot("hsr")
    filt = SelfFilter(robot, margin=0.01)
    assert not any(link.startswith("head_tilt") for link in filt.links)  # the head holds the camera
    q = robot.named_pose("home")
    q.update({"arm_lift_joint": 0.1, "arm_flex_joint": -0.8, "wrist_flex_joint": -0.7})
    hand = robot.frame_pose("hand_palm_link", q)[:3, 3]
    pan, tilt = look_angles(robot, hand, q)
    q[robot.profile.head.pan_joint], q[robot.profile.head.tilt_joint] = pan, tilt
    pose, k = robot.camera_pose(q), robot.camera_intrinsics()
    mask = filt.mask(q, pose, k)
    assert mask.shape == (k.height, k.width) and mask.dtype == bool
    u, v = _project(hand, pose, k)
    assert mask[int(v), int(u)]
    # the table far beyond the hand: ahead of the robot, 1.3 m away, at table height, left of the arm
    u2, v2 = _project(np.array([1.4, 0.5, 0.75]), pose, k)
    if 0 <= u2 < k.width and 0 <= v2 < k.height:
        assert not mask[int(v2), int(u2)]
    assert 0.01 < mask.mean() < 0.7


@pytest.mark.parametrize("name", ["hsr", "justina", "tiago"])
def test_looking_up_away_from_the_body_masks_nothing_and_shapes_behind_are_cut(name):
    robot = load_robot(name)
    filt = SelfFilter(robot)
    assert filt.links  # every robot's URDF gives shapes (TIAGo's as mesh bounding boxes)
    q = robot.named_pose("home")
    k = robot.camera_intrinsics()
    # a camera 3 m up looking at the sky sees nothing of the robot
    sky = np.eye(4)  # optical z along the base's +z: looking up
    sky[:3, 3] = [0.0, 0.0, 3.0]
    assert not filt.mask(q, sky, k).any()
    # a camera inside the base, looking up through it: the shapes straddling the near plane are cut, not lost
    inside = np.eye(4)
    inside[:3, 3] = [0.0, 0.0, 0.05]
    assert filt.mask(q, inside, k).mean() > 0.5


def test_an_object_held_in_front_of_the_camera_is_masked_with_the_body():
    robot = load_robot("tiago")
    filt = SelfFilter(robot, margin=0.01)
    q = robot.named_pose("look_at_table")
    pose, k = robot.camera_pose(q), robot.camera_intrinsics()
    # a glass 0.6 m ahead at 0.9 m, where the tucked arm is not: masked only when the hand is said to hold it
    glass = np.eye(4)
    glass[:3, 3] = (0.6, 0.0, 0.9)
    u, v = _project(glass[:3, 3], pose, k)
    assert 0 <= u < k.width and 0 <= v < k.height
    assert not filt.mask(q, pose, k)[int(v), int(u)]
    with_glass = filt.mask(q, pose, k, held=(glass, np.array([0.06, 0.06, 0.06])))
    assert with_glass[int(v), int(u)]
    # 12 cm across at 0.6 m: a patch, not the whole frame
    assert 0.005 < with_glass.mean() - filt.mask(q, pose, k).mean() < 0.2
