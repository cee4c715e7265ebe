"""Images of whole worlds: the same seed gives the same images, and EGL and TinyRenderer give the same images.

Kept apart from test_sensor.py, whose module-wide worlds would hold the process's one EGL slot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.body import CameraIntrinsics
from world import build_world
from world.scenario import load_scenario
from world.sensor import look_at

VGA = CameraIntrinsics.from_fov(640, 480, math.radians(58))
QVGA = CameraIntrinsics.from_fov(320, 240, math.radians(58))
NEAR, FAR = 0.1, 10.0
TABLE_VIEW = look_at((0.75, 0.0, 1.45), (1.35, 0.0, 0.75))


def _scenario(noise: str):
    sc = load_scenario(None)
    return sc.model_copy(update={"sensor": sc.sensor.model_copy(update={"preset": "kinect_v1", "noise": noise})})


def test_same_seed_same_images_other_seed_other_images():
    sc = _scenario("model")
    frames = []
    for seed in (11, 11, 12):
        w = build_world(robot=None, seed=seed, scenario=sc)
        try:
            frames.append(w.sensor.render(TABLE_VIEW, QVGA, NEAR, FAR))
        finally:
            w.close()
    (rgb_a, d_a), (rgb_b, d_b), (rgb_c, d_c) = frames
    np.testing.assert_array_equal(rgb_a, rgb_b)
    np.testing.assert_array_equal(np.isnan(d_a), np.isnan(d_b))
    np.testing.assert_array_equal(np.nan_to_num(d_a), np.nan_to_num(d_b))
    assert np.abs(rgb_a.astype(int) - rgb_c).mean() > 1.0


def test_egl_and_tinyrenderer_give_the_same_images(monkeypatch):
    sc = _scenario("none")
    out = {}
    for renderer in ("auto", "tiny"):
        monkeypatch.setenv("DISHWASHER_RENDERER", renderer)
        w = build_world(robot=None, seed=2, scenario=sc)
        try:
            out[renderer] = (w.egl, *w.sensor.render(TABLE_VIEW, VGA, NEAR, FAR))
        finally:
            w.close()
    assert not out["tiny"][0]
    (egl, rgb_e, d_e), (_, rgb_t, d_t) = out["auto"], out["tiny"]
    if not egl:
        # the EGL plugin does not load here: "auto" must have fallen back to TinyRenderer, whose images are the
        # forced TinyRenderer's to the bit
        np.testing.assert_array_equal(rgb_e, rgb_t)
        np.testing.assert_array_equal(np.nan_to_num(d_e, nan=-1.0), np.nan_to_num(d_t, nan=-1.0))
    assert np.abs(rgb_e.astype(int) - rgb_t).mean() < 3.0
    both = np.isfinite(d_e) & np.isfinite(d_t)
    assert both.mean() > 0.95
    assert np.median(np.abs(d_e[both] - d_t[both])) < 0.002


def test_a_world_whose_egl_plugin_does_not_load_renders_with_tinyrenderer(monkeypatch):
    import pybullet as p

    import world.build as build

    monkeypatch.setenv("DISHWASHER_RENDERER", "auto")
    monkeypatch.setattr(build, "load_egl", lambda client: False)  # as on a machine without EGL
    w = build_world(robot=None, seed=2, scenario=_scenario("none"))
    try:
        assert not w.egl and w.sensor.renderer == p.ER_TINY_RENDERER
        rgb, depth = w.sensor.render(TABLE_VIEW, QVGA, NEAR, FAR)
    finally:
        w.close()
    assert rgb.shape == (240, 320, 3) and rgb.std() > 5.0  # a picture, not a blank
    finite = np.isfinite(depth)
    assert finite.mean() > 0.9 and 0.5 < float(np.median(depth[finite])) < 3.0  # the table 0.9 m below the camera
    monkeypatch.setenv("DISHWASHER_RENDERER", "egl")  # insisting on EGL where it does not load is an error
    with pytest.raises(RuntimeError, match="EGL renderer plugin does not load"):
        build_world(robot=None, seed=2, scenario=_scenario("none"))
