"""Geometry: RANSAC table plane, the table frame, the table view of a frame, per-object 3D features."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.perception import GeometryParams, GroundTruthObject, TablePlane, find_table, match_detections
from skills.perception.geometry import CameraTable, fit_plane_ransac, measure


def plane_points(rng, tilt_deg=2.0, height=0.75, n=3000):
    """Points on a slightly tilted table with 2 mm noise, plus clutter above it and a floor patch."""
    xy = rng.uniform([0.4, -0.5], [1.2, 0.5], (n, 2))
    t = math.tan(math.radians(tilt_deg))
    z = height + t * (xy[:, 0] - 0.8) + rng.normal(0, 0.002, n)
    table = np.column_stack([xy, z])
    clutter = rng.uniform([0.4, -0.5, height + 0.01], [1.2, 0.5, height + 0.15], (n // 3, 3))
    floor = np.column_stack([rng.uniform([0.2, -0.5], [0.4, 0.5], (n // 4, 2)), np.zeros(n // 4)])
    return np.concatenate([table, clutter, floor]).T, t


def test_ransac_finds_the_tilted_table():
    pts, t = plane_points(np.random.default_rng(1))
    normal, offset, inl = fit_plane_ransac(pts[:, pts[2] > 0.25], GeometryParams())
    expected = np.array([-t, 0.0, 1.0]) / math.hypot(t, 1.0)
    assert math.degrees(math.acos(min(1.0, float(normal @ expected)))) < 0.5
    plane = TablePlane(normal, offset)
    assert abs(plane.normal @ np.array([0.8, 0.0, 0.75]) + plane.offset) < 0.003
    assert inl.sum() > 0.9 * 3000


def test_ransac_refuses_a_wall():
    rng = np.random.default_rng(2)
    wall = np.column_stack([np.full(2000, 1.6), rng.uniform(-1, 1, 2000), rng.uniform(0.3, 1.5, 2000)]).T
    assert fit_plane_ransac(wall, GeometryParams()) is None


def test_table_frame_is_orthonormal_and_invertible():
    plane = TablePlane(np.array([0.03, -0.02, -1.0]), 0.76)  # a downward normal is flipped up
    r = plane.rotation
    assert plane.normal[2] > 0
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    assert np.allclose(r[:, 2], plane.normal)
    # table x is the base x axis projected on the plane
    assert abs(np.linalg.det(np.column_stack([r[:, 0], [1.0, 0.0, 0.0], plane.normal]))) < 1e-12
    assert r[0, 0] > 0.99
    p = np.array([[0.7, 0.1, 0.9], [1.0, -0.3, 0.76]])
    assert np.allclose(plane.to_base(plane.to_table(p)), p)
    assert np.allclose(plane.to_table(p)[:, 2], p @ plane.normal + plane.offset)


def test_find_table_on_a_rendered_scene(scenes):
    for sc in scenes:
        view = find_table(sc.frame)
        assert view.plane is not None
        assert abs(view.plane.height - sc.table_height) < 0.003
        assert view.plane.normal[2] > math.cos(math.radians(1.0))
        assert np.allclose(view.table_rgb, np.median(sc.frame.rgb[sc.table_mask], axis=0), atol=8)
        x0, y0, x1, y1 = view.roi
        ys, xs = np.nonzero(sc.instance >= 0)
        assert xs.min() >= x0 and xs.max() < x1 and ys.min() >= y0 and ys.max() < y1
        for t in sc.truth:
            assert view.on_table(t.position)
        assert not view.on_table(np.array([3.0, 0.0, sc.table_height]))


def test_no_table_without_depth(scenes):
    frame = scenes[0].frame
    blind = type(frame)(frame.rgb, np.full_like(frame.depth, np.nan), frame.intrinsics, frame.camera_pose, 0.0)
    assert find_table(blind).plane is None
    hinted = find_table(blind, table_height=0.75)
    assert hinted.plane is not None and abs(hinted.plane.height - 0.75) < 1e-9


@pytest.fixture(scope="module")
def matched(perception, scenes):
    """(features, scene object, ground truth) for every object of the evaluation scenes."""
    out = []
    for sc in scenes:
        feats = perception.features(sc.frame)
        truth = [GroundTruthObject(t.object_class, t.colour, t.position) for t in sc.truth]
        for i, j in match_detections(feats, truth).pairs:
            out.append((feats[i], sc.objects[j], sc.truth[j], sc))
    assert len(out) == sum(len(sc.objects) for sc in scenes)
    return out


def test_heights_and_centres(matched):
    for f, obj, truth, _ in matched:
        if obj.object_class == "glass":
            continue
        tol = 0.008 if obj.object_class == "bowl" else 0.006
        assert abs(f.height - obj.height) < tol, (obj, f.height)
        assert np.hypot(*(f.center_point[:2] - truth.position[:2])) < 0.02, obj
        assert not f.from_silhouette


def test_glasses_are_measured_from_the_silhouette(matched):
    glasses = [(f, obj, t) for f, obj, t, _ in matched if obj.object_class == "glass"]
    assert glasses
    for f, obj, truth in glasses:
        assert f.from_silhouette and f.depth_fraction < 0.4
        assert np.hypot(*(f.centroid[:2] - truth.position[:2])) < 0.03, obj
        assert abs(f.height - obj.height) < 0.03, (obj, f.height)
        assert abs(f.size[0] / 2 - obj.radius) < 0.012


def test_cutlery_principal_axis_follows_its_length(matched):
    for f, obj, _, _ in matched:
        if obj.object_class != "cutlery":
            continue
        angle = math.atan2(f.principal_axis[1], f.principal_axis[0])
        diff = (angle - obj.yaw + math.pi / 2) % math.pi - math.pi / 2
        assert abs(math.degrees(diff)) < 5, (obj, math.degrees(angle))
        assert f.xy_ratio < 0.3
        assert f.size[2] < 0.012


def test_pca_frame_and_nearest_point(matched):
    for f, _, _, sc in matched:
        ev, vecs = f.eigenvalues, f.eigenvectors
        assert np.all(np.diff(ev) <= 1e-12), "eigenvalues in descending order"
        assert np.allclose(vecs.T @ vecs, np.eye(3), atol=1e-9)
        # one eigenvector is the table normal; the two others lie in the table plane
        normal_col = np.argmax(np.abs(vecs[2]))
        assert abs(vecs[2, normal_col]) > 0.999
        assert np.hypot(*f.nearest_point[:2]) <= np.hypot(*f.centroid[:2]) + 1e-9
        # the pixel area scaled by depth is the metric area
        k = sc.frame.intrinsics
        assert np.isclose(f.metric_area, f.pixel_area * f.depth**2 / (k.fx * k.fy))
        assert np.isclose(f.point_area, f.metric_area * f.depth_fraction)


def glass_view(scene):
    """(index, its full-resolution mask, the frame's CameraTable) of the first glass of a scene."""
    j = next(i for i, o in enumerate(scene.objects) if o.object_class == "glass")
    view = find_table(scene.frame)
    return j, scene.instance == j, CameraTable(scene.frame, view.plane)


def measure_mask(mask, geo, **kw):
    """`measure` on a full-resolution mask (label scale 1), cropped to its box."""
    ys, xs = np.nonzero(mask)
    x0, y0 = int(xs.min()), int(ys.min())
    crop = mask[y0 : ys.max() + 1, x0 : xs.max() + 1]
    return measure("red", crop, (x0, y0), 1, geo, GeometryParams(), **kw)


def test_depth_seen_through_a_glass_does_not_move_it(scenes):
    sc = scenes[0]
    j, mask, geo = glass_view(sc)
    depth = np.full_like(sc.frame.depth, np.nan)
    ys, xs = np.nonzero(mask)
    rng = np.random.default_rng(3)
    for v, u in zip(ys, xs, strict=True):
        z = geo.table_depth(u, v, lift=0.02)  # something 2 cm high behind the glass, seen through it
        if math.isfinite(z) and z > sc.frame.depth[v, u] + 0.1 and rng.random() < 0.15:
            depth[v, u] = z
    frame = type(sc.frame)(sc.frame.rgb, depth, sc.frame.intrinsics, sc.frame.camera_pose, 0.0)
    f = measure_mask(mask, CameraTable(frame, geo.plane))
    assert f.from_silhouette and f.point_count >= 10  # enough to have moved it
    assert np.hypot(*(f.centroid[:2] - sc.truth[j].position[:2])) < 0.03


def test_a_glass_with_a_hidden_foot_is_placed_by_its_width(scenes):
    sc = scenes[0]
    j, mask, geo = glass_view(sc)
    rows = np.flatnonzero(mask.any(axis=1))
    top = mask.copy()
    top[rows[0] + (rows[-1] - rows[0]) // 2 :] = False  # the lower half hidden behind something in front
    blind = type(sc.frame)(
        sc.frame.rgb, np.full_like(sc.frame.depth, np.nan), sc.frame.intrinsics, sc.frame.camera_pose, 0.0
    )
    geo = CameraTable(blind, geo.plane)
    radius = sc.objects[j].radius
    by_width = measure_mask(top, geo, glass_radius=radius, foot_hidden=lambda: True)
    by_foot = measure_mask(top, geo, glass_radius=radius, foot_hidden=lambda: False)
    assert by_width.from_silhouette and by_width.size[0] == pytest.approx(2 * radius)
    error = [float(np.hypot(*(f.centroid[:2] - sc.truth[j].position[:2]))) for f in (by_width, by_foot)]
    assert error[0] < 0.03 < error[1]
