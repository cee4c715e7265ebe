"""Truncated detections (cut by the image border or an ignored region) and the pipeline's ignore mask."""

from __future__ import annotations

import numpy as np
import pytest

from robots.body import CameraFrame, CameraIntrinsics
from skills.perception import FrameError


def _touches_border(obj, k) -> bool:
    x, y, w, h = obj.bbox
    return x <= 0 or y <= 0 or x + w >= k.width - 1 or y + h >= k.height - 1


def _crop_left(frame, u0: int) -> CameraFrame:
    """The frame with its first `u0` columns cut off (a camera looking a little further right)."""
    k = frame.intrinsics
    k2 = CameraIntrinsics(k.width - u0, k.height, k.fx, k.fy, k.cx - u0, k.cy)
    return CameraFrame(
        np.ascontiguousarray(frame.rgb[:, u0:]), np.ascontiguousarray(frame.depth[:, u0:]), k2, frame.camera_pose, 0.0
    )


def _widest(objs):
    return max(objs, key=lambda o: o.bbox[2])


def test_whole_objects_are_not_truncated_and_one_cut_by_the_border_is(perception, scenes):
    frame = scenes[0].frame
    objs = perception.detect(frame)
    assert objs and all(o.truncated == _touches_border(o, frame.intrinsics) for o in objs)
    assert not any(o.truncated for o in objs if not _touches_border(o, frame.intrinsics))
    target = _widest([o for o in objs if not o.truncated])
    u0 = target.bbox[0] + target.bbox[2] // 2
    cropped = _crop_left(frame, u0)
    cut = perception.detect(cropped)
    same = [o for o in cut if o.colour == target.colour and o.bbox[0] == 0]
    assert same and all(o.truncated for o in same)
    assert same[0].to_dict()["truncated"] is True
    # the objects inside the cropped image are still whole
    inner = [o for o in cut if not _touches_border(o, cropped.intrinsics)]
    assert inner and not any(o.truncated for o in inner)


def test_an_ignored_object_is_not_detected_and_a_half_ignored_one_is_truncated(perception, scenes):
    frame = scenes[1].frame
    objs = perception.detect(frame)
    target = _widest([o for o in objs if not o.truncated])
    x, y, w, h = target.bbox
    mask = np.zeros(frame.rgb.shape[:2], dtype=bool)
    mask[max(y - 6, 0) : y + h + 6, max(x - 6, 0) : x + w + 6] = True
    hidden = perception.detect(frame, ignore_mask=mask)
    near = [o for o in hidden if o.colour == target.colour and np.linalg.norm(o.centroid - target.centroid) < 0.1]
    assert not near
    # the other objects are unaffected (those not touching the masked box)
    assert len(hidden) >= len(objs) - 2
    half = np.zeros_like(mask)
    half[max(y - 6, 0) : y + h + 6, max(x - 6, 0) : x + w // 2] = True
    part = [o for o in perception.detect(frame, ignore_mask=half) if o.colour == target.colour]
    assert part and any(o.truncated and o.bbox[0] >= x + w // 2 - 4 for o in part)
    # an empty mask changes nothing
    again = perception.detect(frame, ignore_mask=np.zeros_like(mask))
    assert [(o.colour, o.object_class, o.bbox) for o in again] == [(o.colour, o.object_class, o.bbox) for o in objs]


def test_an_ignore_mask_of_the_wrong_size_is_refused(perception, scenes):
    with pytest.raises(FrameError, match="ignore_mask must be HxW"):
        perception.detect(scenes[0].frame, ignore_mask=np.zeros((10, 10), dtype=bool))
