"""End to end: detect() on rendered scenes, the ObjectInfo message, annotation, bad frames, training."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from skills.perception import (
    PRIORITY,
    ColourModel,
    ColourRanges,
    FrameError,
    GroundTruthObject,
    ModelError,
    Perception,
    PerceptionModel,
    label_features,
    learn_thresholds,
    match_detections,
    train_colour_model,
    training_sample,
)

from .synthetic import render_scene, training_scenes


def truth_of(scene):
    return [GroundTruthObject(t.object_class, t.colour, t.position) for t in scene.truth]


@pytest.fixture(scope="module")
def detections(perception, scenes):
    return [perception.detect(sc.frame) for sc in scenes]


def test_every_object_found_and_classified(scenes, detections):
    for sc, objs in zip(scenes, detections, strict=True):
        m = match_detections(objs, truth_of(sc))
        assert not m.missed and not m.spurious
        for i, j in m.pairs:
            assert objs[i].object_class == sc.truth[j].object_class, (sc.objects[j], objs[i].to_dict())


def test_detect_is_deterministic(perception, scenes, detections):
    again = perception.detect(scenes[0].frame)
    assert [o.to_dict() for o in again] == [o.to_dict() for o in detections[0]]


def test_object_messages(scenes, detections):
    for sc, objs in zip(scenes, detections, strict=True):
        h, w = sc.frame.rgb.shape[:2]
        dists = [math.hypot(*o.nearest_point[:2]) for o in objs]
        assert dists == sorted(dists), "nearest first"
        m = match_detections(objs, truth_of(sc))
        for i, j in m.pairs:
            o = objs[i]
            assert o.priority == PRIORITY[o.object_class]
            assert 0.5 <= o.confidence <= 1.0
            x, y, bw, bh = o.bbox
            assert 0 <= x < x + bw <= w and 0 <= y < y + bh <= h
            assert o.mask.shape == (bh, bw) and o.mask.dtype == bool
            # the mask covers the object's visible pixels (its dilated border costs thin cutlery some IoU)
            gt = sc.instance[y : y + bh, x : x + bw] == j
            inter = np.count_nonzero(gt & o.mask)
            assert inter / np.count_nonzero(gt) > 0.9, o.to_dict()
            assert inter / np.count_nonzero(gt | o.mask) > 0.6, o.to_dict()
            assert (sc.instance == j).sum() - gt.sum() < 0.05 * (sc.instance == j).sum()
            assert o.point_count <= o.pixel_area and o.metric_area > 0
            if o.object_class == "glass":
                assert (o.roll, o.pitch, o.yaw) == (0.0, 0.0, math.pi / 2)
            elif o.object_class == "cutlery":
                e = o.eigenvectors[:, 0]
                a = math.atan2(e[1], e[0])
                assert o.roll == pytest.approx(a - math.pi * round(a / math.pi), abs=1e-9)
                assert o.pitch == o.yaw == 0.0
            else:
                assert (o.roll, o.pitch, o.yaw) == (0.0, 0.0, 0.0)
            json.dumps(o.to_dict())


def test_touching_objects(perception, touching_scene):
    objs = perception.detect(touching_scene.frame)
    m = match_detections(objs, truth_of(touching_scene))
    visible = [j for j, t in enumerate(touching_scene.truth) if t.visible > 0.6]
    found = {j for _, j in m.pairs}
    assert set(visible) <= found
    for i, j in m.pairs:
        if j in visible:
            assert objs[i].object_class == touching_scene.truth[j].object_class
    assert not m.spurious


def test_annotate(perception, scenes, detections):
    frame = scenes[0].frame
    img = perception.annotate(frame, detections[0])
    assert img.shape == frame.rgb.shape and img.dtype == np.uint8
    assert not np.array_equal(img, frame.rgb)
    assert np.array_equal(frame.rgb, scenes[0].frame.rgb), "the frame itself is not drawn on"


def test_bad_frames_are_refused(perception, scenes):
    f = scenes[0].frame
    kind = type(f)
    with pytest.raises(FrameError, match="HxWx3 uint8"):
        perception.detect(kind(f.rgb[:, :, 0], f.depth, f.intrinsics, f.camera_pose, 0.0))
    with pytest.raises(FrameError, match="depth must be HxW"):
        perception.detect(kind(f.rgb, f.depth[:10], f.intrinsics, f.camera_pose, 0.0))
    with pytest.raises(FrameError, match="float metres"):
        millimetres = (np.nan_to_num(f.depth) * 1000).astype(np.uint16)
        perception.detect(kind(f.rgb, millimetres, f.intrinsics, f.camera_pose, 0.0))
    with pytest.raises(FrameError, match="camera_pose must be 4x4"):
        perception.detect(kind(f.rgb, f.depth, f.intrinsics, np.eye(3), 0.0))
    with pytest.raises(FrameError, match="no 'rgb': pass a robots.body.CameraFrame"):
        perception.detect(object())


def test_no_table_no_objects(perception, scenes):
    f = scenes[0].frame
    blind = type(f)(f.rgb, np.full_like(f.depth, np.nan), f.intrinsics, f.camera_pose, 0.0)
    assert perception.detect(blind) == []
    assert perception.last_view.plane is None


def test_detect_needs_thresholds(model):
    with pytest.raises(ModelError, match="no thresholds"):
        Perception(PerceptionModel(model.colours, None, name="half")).detect(render_scene(1).frame)


def test_training_from_rendered_scenes(tmp_path):
    """The lead's train-perception flow on a small budget: colours, then thresholds, save, load, detect."""
    scenes = training_scenes(seed=5, n=4)
    samples = [training_sample(sc.frame, sc.colour_masks()) for sc in scenes]
    colours = train_colour_model(samples, max_pixels=400, percentiles=(1.0,), margins=(0.25, 0.5))
    model = PerceptionModel(colours, None, name="small")
    labelled = [pair for sc in scenes for pair in label_features(model, sc.frame, truth_of(sc))]
    assert len(labelled) >= 30
    model.thresholds = learn_thresholds(labelled)
    path = model.save(tmp_path / "small.yaml")
    perception = Perception(path)
    sc = render_scene(11)
    objs = perception.detect(sc.frame)
    m = match_detections(objs, truth_of(sc))
    right = sum(objs[i].object_class == sc.truth[j].object_class for i, j in m.pairs)
    assert right >= len(sc.truth) - 1


def clear_glass_scene(scene):
    """The scene with its first glass made clear: its pixels take the table's colour (slightly brighter), so no
    colour range claims them; its depth stays mostly missing. Returns the frame and the glass's index."""
    j = next(i for i, o in enumerate(scene.objects) if o.object_class == "glass")
    rgb = scene.frame.rgb.copy()
    table = np.median(rgb[scene.table_mask], axis=0)
    rgb[scene.instance == j] = np.clip(table * 1.05, 0, 255).astype(np.uint8)
    return type(scene.frame)(rgb, scene.frame.depth, scene.frame.intrinsics, scene.frame.camera_pose, 0.0), j


@pytest.fixture(scope="module")
def with_clear(model):
    """The shipped model plus a see-through colour `clear` whose range matches no pixel of the scenes."""
    ranges = {"rgb": np.array([[0, 0], [255, 255], [0, 0]]), "hsv": np.zeros((3, 2), int), "hls": np.zeros((3, 2), int)}
    clear = ColourRanges("clear", ("rgb",), ranges, (220, 220, 200), mode="glass")
    colours = ColourModel([*model.colours.colours, clear], model.colours.lut_bits, model.colours.reference_rgb)
    return Perception(PerceptionModel(colours, model.thresholds, model.segmentation, model.geometry, name="clear"))


def test_a_clear_glass_is_found_by_its_missing_depth(with_clear, scenes):
    assert with_clear.model.colours.see_through_names == ["clear"]
    for sc in scenes:
        frame, j = clear_glass_scene(sc)
        objs = with_clear.detect(frame)
        truth = truth_of(sc)
        truth[j] = GroundTruthObject("glass", "clear", truth[j].position)
        m = match_detections(objs, truth)
        # no spurious glass either: a highlight on a glossy dish (scene 102) blinds the depth sensor too
        assert not m.missed and not m.spurious, [o.to_dict() for o in objs]
        glass = next(objs[i] for i, k in m.pairs if k == j)
        assert glass.object_class == "glass"
        assert np.hypot(*(glass.centroid[:2] - truth[j].position[:2])) < 0.03
        # with the table's depth where the glass stands, nothing is there to find
        d = frame.depth.copy()
        d[sc.instance == j] = np.nanmedian(frame.depth[sc.table_mask])
        full = type(frame)(frame.rgb, d, frame.intrinsics, frame.camera_pose, 0.0)
        assert all(o.colour != "clear" for o in with_clear.detect(full))
