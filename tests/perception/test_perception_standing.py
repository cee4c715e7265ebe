"""Objects found by geometry as well as colour (`skills.perception.standing`): what stands on the table plane."""

from __future__ import annotations

import numpy as np
import pytest

from skills.perception import GroundTruthObject, Perception, match_detections
from skills.perception.standing import UNKNOWN, hue_name

WHITE = (230, 226, 218)  # a white no colour of the synthetic model claims


def truth_of(scene):
    return [GroundTruthObject(t.object_class, t.colour, t.position) for t in scene.truth]


def with_frame(frame, rgb=None, depth=None):
    rgb = frame.rgb if rgb is None else rgb
    depth = frame.depth if depth is None else depth
    return type(frame)(rgb, depth, frame.intrinsics, frame.camera_pose, 0.0)


def repainted(perception: Perception, scene, j: int, albedo) -> object:
    """The scene's frame with object `j` in a colour (its shading kept) that no colour of the model claims."""
    m = scene.instance == j
    rgb = scene.frame.rgb.copy()
    shade = rgb[m].astype(float).max(axis=1, keepdims=True) / 255.0
    rgb[m] = np.clip(shade * np.asarray(albedo, float), 0, 255).astype(np.uint8)
    frame = with_frame(scene.frame, rgb=rgb)
    gains = perception.model.colours.gains(perception.table(frame).table_rgb)
    labels = perception.model.colours.label_image(rgb[m][None, :, :], gains)
    assert np.mean(labels > 0) < 0.01  # the model knows no such colour (its ranges keep off greys and whites)
    return frame


@pytest.mark.parametrize("kind", ["dish", "bowl", "cutlery"])
def test_an_object_of_a_colour_the_model_does_not_know_is_found_measured_and_classified(perception, scenes, kind):
    grey = WHITE
    seen = 0
    for sc in scenes:
        j = next((i for i, o in enumerate(sc.objects) if o.object_class == kind), None)
        if j is None:
            continue
        seen += 1
        objs = perception.detect(repainted(perception, sc, j, grey))
        target = sc.truth[j]
        near = [o for o in objs if np.hypot(*(o.centroid[:2] - target.position[:2])) < 0.05]
        assert len(near) == 1, [o.to_dict() for o in objs]
        found = near[0]
        assert found.colour == UNKNOWN and found.hue in ("white", "grey"), found.to_dict()
        assert found.object_class == kind, found.to_dict()
        others = [t for i, t in enumerate(truth_of(sc)) if i != j]  # the other objects keep their colours
        m = match_detections([o for o in objs if o is not found], others)
        assert not m.missed and not m.spurious
    assert seen >= 2


def test_an_unknown_colour_detection_matches_an_object_of_any_colour(perception, scenes):
    sc = scenes[0]
    j = next(i for i, o in enumerate(sc.objects) if o.object_class == "dish")
    objs = perception.detect(repainted(perception, sc, j, WHITE))
    m = match_detections(objs, truth_of(sc))
    assert j in {t for _, t in m.pairs}  # matched by its position, whatever its colour
    assert not m.spurious


def test_a_flat_patch_of_an_object_colour_on_the_table_is_not_an_object(perception, scenes):
    """A printed napkin (flat, no depth of its own) in a colour the model knows: colour alone would take it."""
    sc = scenes[1]
    free = sc.table_mask.copy()
    for i in range(len(sc.objects)):  # well away from every object
        free &= ~_grown(sc.instance == i, 40)
    ys, xs = np.nonzero(free)
    cy, cx = int(np.median(ys)), int(np.median(xs))
    patch = np.zeros_like(free)
    patch[cy - 12 : cy + 12, cx - 30 : cx + 30] = True
    patch &= free
    assert patch.sum() > 800
    red = model_colour(perception, "red")
    rgb = sc.frame.rgb.copy()
    rgb[patch] = red
    before = perception.detect(sc.frame)
    after = perception.detect(with_frame(sc.frame, rgb=rgb))
    assert [o.to_dict() for o in after] == [o.to_dict() for o in before]
    # the same patch given height (a real object) is found
    depth = sc.frame.depth.copy()
    depth[patch] -= 0.03
    found = perception.detect(with_frame(sc.frame, rgb=rgb, depth=depth))
    assert len(found) == len(before) + 1


def test_the_wall_beyond_the_table_is_not_an_object(perception, scenes):
    """A coloured poster on the wall behind the table: its depth is not over the table."""
    sc = scenes[2]
    wall = ~sc.table_mask & (sc.instance < 0)
    rows = np.flatnonzero(wall.all(axis=1))
    assert rows.size > 20  # the top rows show the wall
    poster = np.zeros_like(wall)
    poster[rows[2] : rows[2] + 16, 200:320] = True
    rgb = sc.frame.rgb.copy()
    rgb[poster] = model_colour(perception, "blue")
    before = perception.detect(sc.frame)
    after = perception.detect(with_frame(sc.frame, rgb=rgb))
    assert [o.to_dict() for o in after] == [o.to_dict() for o in before]


def test_something_held_above_the_table_is_not_an_object(perception, scenes):
    """A hand (of no colour the model knows) hovering 15 cm over the table: it does not stand on it."""
    sc = scenes[3]
    free = sc.table_mask.copy()
    for i in range(len(sc.objects)):
        free &= ~_grown(sc.instance == i, 40)
    ys, xs = np.nonzero(free)
    cy, cx = int(np.median(ys)), int(np.median(xs))
    hand = np.zeros_like(free)
    hand[cy - 10 : cy + 10, cx - 20 : cx + 20] = True
    hand &= free
    rgb, depth = sc.frame.rgb.copy(), sc.frame.depth.copy()
    rgb[hand] = (90, 90, 96)
    # 15 cm above the table along the view ray: nearer by 15 cm over the sine of the ray's angle to the table
    k = sc.frame.intrinsics
    vs, us = np.nonzero(hand)
    rays = np.stack([(us - k.cx) / k.fx, (vs - k.cy) / k.fy, np.ones(us.size)])
    down = -(sc.frame.camera_pose[:3, :3] @ rays)[2] / np.linalg.norm(rays, axis=0)
    depth[hand] -= (0.15 / down) / np.linalg.norm(rays, axis=0)
    before = perception.detect(sc.frame)
    after = perception.detect(with_frame(sc.frame, rgb=rgb, depth=depth))
    assert len(after) == len(before)
    # standing on the table (a box 15 cm tall there) it is an object
    depth2 = sc.frame.depth.copy()
    depth2[hand] -= 0.05
    assert len(perception.detect(with_frame(sc.frame, rgb=rgb, depth=depth2))) == len(before) + 1


def test_hue_names():
    assert hue_name([200, 30, 30]) == "red"
    assert hue_name([232, 200, 36]) == "yellow"
    assert hue_name([32, 78, 200]) == "blue"
    assert hue_name([122, 52, 168]) == "purple"
    assert hue_name([28, 172, 190]) == "cyan"
    assert hue_name([240, 240, 236]) == "white"
    assert hue_name([20, 18, 22]) == "black"
    assert hue_name([120, 120, 124]) == "grey"


def test_touching_objects_one_of_a_colour_the_model_does_not_know_stay_apart(perception, touching_scene):
    sc = touching_scene
    known = perception.detect(sc.frame)
    m0 = match_detections(known, truth_of(sc))
    j = next(j for i, j in m0.pairs if sc.objects[j].object_class in ("dish", "bowl"))
    objs = perception.detect(repainted(perception, sc, j, WHITE))
    m = match_detections(objs, truth_of(sc))
    assert {t for _, t in m.pairs} == {t for _, t in m0.pairs}
    assert not m.spurious


def model_colour(perception: Perception, name: str) -> np.ndarray:
    entry = next(c for c in perception.model.colours.colours if c.name == name and not c.mode)
    return np.asarray(entry.display_rgb, dtype=np.uint8)


def _grown(mask: np.ndarray, px: int) -> np.ndarray:
    import cv2

    return cv2.dilate(mask.astype(np.uint8), np.ones((2 * px + 1, 2 * px + 1), np.uint8)).astype(bool)


def _rim_scene(top: int = 5, edge: int = 20):
    """Label-resolution arrays: a dark wall above row `edge`, the table below; a clear glass in columns 30-45
    whose top is at row `top`, paler than the wall where seen against it, and whose mask stops at the edge."""
    h, w = 60, 80
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[:edge] = (40, 30, 25)
    rgb[edge:] = (190, 170, 140)
    rgb[top:edge, 30:46] = (72, 64, 60)
    in_image = np.zeros((h, w), bool)
    in_image[edge:] = True
    mask = np.zeros((h, w), bool)
    mask[edge : edge + 22, 30:46] = True
    box = (28, edge - 1, 20, 25)
    return rgb, in_image, mask[box[1] : box[1] + box[3], box[0] : box[0] + box[2]], box


def test_a_glass_seen_against_the_wall_above_the_far_edge_keeps_its_top():
    from skills.perception.standing import StandingParams, extend_up

    rgb, in_image, mask, box = _rim_scene(top=5)
    grown, nbox = extend_up(mask, box, rgb, in_image, StandingParams())
    x, y, w, h = nbox
    rows = np.flatnonzero(grown.any(axis=1)) + y
    assert rows[0] == 5 and rows[-1] == box[1] + np.flatnonzero(mask.any(axis=1))[-1]  # top found, foot kept
    assert grown[5 - y, 30 - x : 46 - x].all() and not grown[5 - y, : 30 - x].any()
    # no glass above the edge: nothing added; the wall differing on its two sides (something beside it): neither
    plain = rgb.copy()
    plain[:20] = (40, 30, 25)
    assert extend_up(mask, box, plain, in_image, StandingParams())[1] == box
    beside = rgb.copy()
    beside[:20, 46:60] = (120, 40, 40)
    assert extend_up(mask, box, beside, in_image, StandingParams())[1] == box
    # a top seen over the table (below the far edge) is left alone
    rgb2, in_image2, _, _ = _rim_scene(top=5, edge=8)
    low = np.zeros((60, 80), bool)
    low[25:45, 30:46] = True
    assert extend_up(low[20:50, 28:48], (28, 20, 20, 30), rgb2, in_image2, StandingParams())[1] == (28, 20, 20, 30)
