"""Table perception as a skill: camera frame -> the paper's perception (`skills.perception`) -> map-frame records.

`perceive_table` takes a frame from the head camera, runs the colour segmentation and geometric classification,
converts every detection to the map frame with the odometry of that moment (so it survives base motion, see
`skills.tabletop`), keeps the ones lying on the table and writes them to the blackboard. It also saves an
annotated frame (a mosaic of every view of a scan) for the report when the run has an artifact store.

Before segmenting, the robot's own links are masked out of the frame (`skills.self_filter`, from the measured
joint states), so the arm in a close-up frame is not taken for an object. A detection cut by the image border
or by the robot's own body is `truncated`: its area and shape are not the object's. A scan merges its views
by colour and overlap in the map frame and keeps, of one object, a view in which it is whole.

The perception library is loaded once per run and model name (kept in `SkillContext.shared`).
"""

from __future__ import annotations

import importlib
from collections.abc import Generator
from typing import Any

import cv2
import numpy as np
from pydantic import Field

from executive.registry import skill
from executive.skill import Out
from skills.action import Abort, ActionParams, ActionSkill, Wait
from skills.head import look_angles, table_look_point
from skills.kinematics import current_joints
from skills.self_filter import SelfFilter
from skills.tabletop import on_table, to_record

_PERCEPTION_KEY = "perception_models"
_SELF_FILTER_KEY = "self_filters"
MODEL_KEY = "perception_model"  # SkillContext.shared: the run's model (`dishwasher run --perception-model`)
UNKNOWN_KEY = "perception_unknown_colours"  # SkillContext.shared: objects seen in colours the model does not know
UNKNOWN = "unknown"  # the colour perception gives an object it found by its geometry only
_MOSAIC_WIDTH = 1920  # px: a scan's views side by side are scaled down to this width at most


def load_perception(shared: dict, model: str, table_height: float | None = None) -> Any:
    """The perception pipeline for `model` (loaded on first use, then shared by all skills of the run).

    `table_height` (from the arena map) lets perception narrow its table-plane search.
    """
    cache = shared.setdefault(_PERCEPTION_KEY, {})
    if model not in cache:
        lib = importlib.import_module("skills.perception")
        try:
            cache[model] = lib.Perception(model, table_height=table_height)
        except Exception as exc:  # a bad model name or file: a clear FAILURE, not a traceback
            raise Abort(f"cannot load perception model {model!r}: {exc}") from exc
    return cache[model]


def note_unknown(shared: dict, records: list[dict]) -> None:
    """Remember the objects of colours the model does not know that one look (all views of a scan) found: per
    hue, the most any one look saw (the objects of a table are seen again and again, and move when picked)."""
    hues: dict[str, int] = {}
    for rec in records:
        if rec["colour"] == UNKNOWN:
            hue = str(rec.get("hue") or "?")
            hues[hue] = hues.get(hue, 0) + 1
    most = shared.setdefault(UNKNOWN_KEY, {})
    for hue, n in hues.items():
        most[hue] = max(most.get(hue, 0), n)


def unknown_colour_warnings(shared: dict, model: str | None = None) -> list[str]:
    """The run's warning about objects of colours the perception model does not know ([] when there were none)."""
    most = shared.get(UNKNOWN_KEY) or {}
    if not most:
        return []
    which = ", ".join(f"{h} x{n}" if n > 1 else h for h, n in sorted(most.items()))
    name = f" {model}" if model else ""
    return [
        f"perception saw {sum(most.values())} object(s) in colours the model{name} does not know ({which}): "
        "found and classified by their shape alone; train a model for this object set (--perception-model "
        "auto, or dishwasher train-perception)"
    ]


def annotate(perception: Any, frame, detections: list) -> Any:
    """The frame's RGB image with the detections drawn on it (masks, boxes, PCA axes, labels)."""
    fn = getattr(perception, "annotate", None)
    if fn is None:
        return frame.rgb
    return fn(frame, detections)


def self_filter(shared: dict, robot, margin: float) -> SelfFilter:
    """The robot's self-filter (built once per run, robot and margin, then shared)."""
    cache = shared.setdefault(_SELF_FILTER_KEY, {})
    key = (robot.name, str(robot.urdf_path), float(margin))
    if key not in cache:
        cache[key] = SelfFilter(robot, margin=margin)
    return cache[key]


def is_truncated(info, frame) -> bool:
    """Whether a detection shows only part of its object: flagged by perception (the image border, the robot's
    own body), or its image box touches the frame's border (also for a perception that sets no flag)."""
    if bool(getattr(info, "truncated", False)):
        return True
    x, y, w, h = (int(v) for v in info.bbox)
    k = frame.intrinsics
    return x <= 0 or y <= 0 or x + w >= k.width or y + h >= k.height


def _inside(point, rec: dict, margin: float) -> bool:
    """Whether a map-frame point lies in a record's map-frame box grown by `margin`."""
    lo, hi = rec.get("box_min"), rec.get("box_max")
    if lo is None or hi is None:
        return False
    p = np.asarray(point, dtype=float)[:3]
    return bool(np.all(p >= np.asarray(lo) - margin) and np.all(p <= np.asarray(hi) + margin))


def same_object(a: dict, b: dict, distance: float, margin: float) -> bool:
    """Whether two records of different views show one object: the same colour (`unknown`, an object found by
    its geometry, goes with any), and centroids closer than `distance` (XY) or the centroid of one inside the
    other's box grown by `margin` (a part of an object seen cut by the image border lies inside the box of the
    whole object). The class is not compared: a cut view often has the wrong one."""
    if a["colour"] != b["colour"] and UNKNOWN not in (a["colour"], b["colour"]):
        return False
    if np.linalg.norm(np.asarray(a["centroid"][:2]) - np.asarray(b["centroid"][:2])) < distance:
        return True
    return _inside(a["centroid"], b, margin) or _inside(b["centroid"], a, margin)


def merge_views(kept: list[dict], new: list[dict], frame, distance: float, margin: float = 0.02) -> list[dict]:
    """Detections of several frames as one list. Records of one object (`same_object`) become the one seen best:
    whole rather than truncated, of a known colour rather than `unknown`, then nearer its image's centre.
    `views` counts the views that saw it."""
    k = frame.intrinsics
    centre = np.array([k.cx, k.cy])

    def off_centre(rec: dict) -> float:
        return float(np.linalg.norm(np.asarray(rec["centroid_px"]) - centre)) / max(k.width, 1)

    def rank(rec: dict) -> tuple[bool, bool, float]:
        return bool(rec.get("truncated", False)), rec["colour"] == UNKNOWN, float(rec.get("view_offset", np.inf))

    out = list(kept)
    for rec in new:
        rec = dict(rec, view_offset=off_centre(rec))
        same = [i for i, o in enumerate(out) if same_object(o, rec, distance, margin)]
        if not same:
            out.append(dict(rec, views=1))
            continue
        group = [out[i] for i in same] + [rec]
        best = dict(min(group, key=rank), views=sum(int(o.get("views", 1)) for o in group))
        out[same[0]] = best
        for i in reversed(same[1:]):
            del out[i]
    return out


def mosaic(images: list[np.ndarray], labels: list[str]) -> np.ndarray:
    """The views of a scan side by side (scaled to at most `_MOSAIC_WIDTH` px wide), each with its label."""
    h = max(im.shape[0] for im in images)
    tiles = []
    for im, label in zip(images, labels, strict=True):
        tile = np.zeros((h, im.shape[1], 3), dtype=np.uint8)
        tile[: im.shape[0]] = im
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
        cv2.rectangle(tile, (0, h - th - 14), (min(tw + 16, tile.shape[1]), h), (0, 0, 0), -1)
        cv2.putText(tile, label, (8, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
        tiles.append(tile)
        tiles.append(np.full((h, 4, 3), 255, dtype=np.uint8))
    out = np.hstack(tiles[:-1])
    if out.shape[1] > _MOSAIC_WIDTH:
        f = _MOSAIC_WIDTH / out.shape[1]
        out = cv2.resize(out, (_MOSAIC_WIDTH, max(1, round(out.shape[0] * f))), interpolation=cv2.INTER_AREA)
    return out


class PerceptionParams(ActionParams):
    """Parameters shared by the skills that look at the table."""

    timeout: float = Field(10.0, ge=0.0, description="sim seconds before giving up (e.g. no frames)")
    model: str | None = Field(
        None,
        description="perception model: a name in skills/perception/models or a path (default: the one the "
        "robot profile names for its camera)",
    )
    settle: float = Field(0.1, ge=0.0, description="sim seconds to wait before taking the frame")
    table_margin: float = Field(0.03, description="keep detections whose centroid is this far past the table edge")
    min_confidence: float = Field(0.0, ge=0.0, le=1.0, description="drop detections below this confidence")
    save_image: bool = Field(True, description="save the annotated frame for the report")
    self_filter: bool = Field(True, description="mask the robot's own links (from its joint states) out of the frame")
    self_filter_margin: float = Field(0.01, ge=0.0, description="grow the robot's shapes by this much when masking (m)")


class LooksAtTable(ActionSkill):
    """Shared steps of perceiving: take a frame (waiting out dropped frames), detect, convert, save."""

    Params = PerceptionParams

    def model_name(self) -> str:
        """The perception model to use: the `model` parameter, else the run's (`--perception-model`, in
        `SkillContext.shared`), else the robot camera's (its profile)."""
        return (
            self.params.model or self.context.shared.get(MODEL_KEY) or str(self.robot.profile.camera.perception_model)
        )

    def take_frame(self) -> Generator[Any, Any, Any]:
        """Yield until the camera delivers a frame; returns (frame, odometry at capture)."""
        if self.params.settle > 0:
            yield Wait(self.params.settle)
        while True:
            odom = self.body.odometry()
            frame = self.body.camera.capture()
            if frame is not None:
                self._frame_joints = current_joints(self.robot, self.body)
                return frame, odom
            self.feedback_message = "dropped camera frame; trying again"
            yield None

    def held_box(self, q: dict) -> tuple[np.ndarray, np.ndarray] | None:
        """(pose, half extents) in the base frame of a box around what the hand holds at joints `q`, for the
        self-filter; None here (skills that know they hold something say what)."""
        return None

    def own_body(self, frame) -> np.ndarray | None:
        """The pixels of `frame` showing the robot itself, and what it holds (`held_box`), from the joint states
        measured at capture; None when there are none, the filter is off, or the frame's camera pose is not the
        one the robot's kinematics gives for those joints (then the model does not describe this camera and
        masking would be wrong)."""
        q = getattr(self, "_frame_joints", None)
        if not self.params.self_filter or q is None:
            return None
        pose = np.asarray(frame.camera_pose, dtype=float)
        expected = self.robot.camera_pose(q)
        if np.abs(pose[:3, 3] - expected[:3, 3]).max() > 0.02 or np.abs(pose[:3, :3] - expected[:3, :3]).max() > 0.03:
            return None
        mask = self_filter(self.context.shared, self.robot, self.params.self_filter_margin).mask(
            q, pose, frame.intrinsics, held=self.held_box(q)
        )
        return mask if mask.any() else None

    def detect(self, frame, odom) -> tuple[list, list[dict]]:
        """(all detections, map-frame records of those on the table), each record with its `truncated` flag."""
        perception = load_perception(self.context.shared, self.model_name(), float(self.arena.table_height))
        mask = self.own_body(frame)
        try:
            found = list(perception.detect(frame) if mask is None else perception.detect(frame, ignore_mask=mask))
        except Exception as exc:
            raise Abort(f"perception failed on the frame: {type(exc).__name__}: {exc}") from exc
        records = []
        for info in found:
            if float(info.confidence) < self.params.min_confidence:
                continue
            rec = to_record(info, odom, stamp=float(frame.stamp))
            rec["truncated"] = is_truncated(info, frame)
            if on_table(self.arena, rec["centroid"][:2], self.params.table_margin):
                records.append(rec)
        return found, records

    def annotated(self, frame, found: list) -> np.ndarray:
        """The frame with its detections drawn (the bare image if drawing fails: it must never fail a skill)."""
        try:
            perception = load_perception(self.context.shared, self.model_name(), float(self.arena.table_height))
            return annotate(perception, frame, found)
        except Exception:
            return frame.rgb

    def save(self, frame, found: list, records: list[dict], tag: str, caption: str) -> None:
        """Store the annotated frame for the report (when the run keeps artifacts)."""
        store = self.context.artifacts
        if store is None or not self.params.save_image:
            return
        store.save_image(tag, self.annotated(frame, found), caption)


@skill("perceive_table")
class PerceiveTable(LooksAtTable):
    """Detect the objects on the table in a camera frame (the paper's colour + geometry perception).

    Reads nothing from the blackboard. Writes `objects`: a list of map-frame object records (see
    `skills.tabletop`), only those over the table, each with `truncated` (seen only in part in every view; its
    confidence is then scaled by `truncated_confidence`) and `views` (how many views of a scan saw it).
    SUCCESS when a frame was processed (also when it shows no object, an empty list); `min_objects` > 0 turns an
    emptier result into FAILURE. RUNNING while waiting for the camera; FAILURE on `timeout` or when perception
    cannot run.
    """

    class Params(PerceptionParams):
        min_objects: int = Field(0, ge=0, description="FAILURE when fewer objects are found")
        tag: str = Field("perceive_table", description="tag of the saved frame")
        scan: list[float] | None = Field(
            None,
            description="look along the table: lateral offsets (m, left "
            "positive) of the points looked at, one frame each; default: one frame "
            "where the head points now",
        )
        scan_depth: float = Field(0.3, ge=0.0, description="with scan: how far in from the near edge (m)")
        merge_distance: float = Field(
            0.08,
            gt=0.0,
            description="with scan: detections of one colour whose centroids are closer than this are one object (m)",
        )
        merge_margin: float = Field(
            0.02,
            ge=0.0,
            description="with scan: ... or when one's centroid lies in the other's box grown by this (m)",
        )
        truncated_confidence: float = Field(
            0.5, ge=0.0, le=1.0, description="confidence factor of an object seen only in part in every view"
        )

    ports = {"objects": Out(list, "/perception/objects", "map-frame records of the objects on the table")}

    def run(self):
        prm = self.params
        views = prm.scan if prm.scan else [None]
        records: list[dict] = []
        shown = []  # per view: the annotated frame and its label, for the report
        for k, lateral in enumerate(views):
            if lateral is not None:
                odom = self.body.odometry()
                point = odom.inverse_transform_point(table_look_point(self.arena, odom, prm.scan_depth, lateral))
                pan, tilt = look_angles(self.robot, point, current_joints(self.robot, self.body))
                yield self.body.head.look(pan, tilt)
            frame, odom = yield from self.take_frame()
            found, view = self.detect(frame, odom)
            records = merge_views(records, view, frame, prm.merge_distance, prm.merge_margin)
            if prm.save_image and self.context.artifacts is not None:
                where = "" if lateral is None else f"view {k + 1}/{len(views)} ({lateral:+.2f} m): "
                cut = ", ".join(f"{r['colour']} {r['class']}{' (cut)' if r['truncated'] else ''}" for r in view)
                shown.append((self.annotated(frame, found), where + (cut or "nothing")))
        records = [
            dict(r, confidence=float(r["confidence"]) * prm.truncated_confidence) if r.get("truncated") else r
            for r in records
        ]
        note_unknown(self.context.shared, records)
        summary = ", ".join(f"{r['colour']} {r['class']}" for r in records) or "nothing"
        if shown:
            image = shown[0][0] if len(shown) == 1 else mosaic([im for im, _ in shown], [t for _, t in shown])
            self.context.artifacts.save_image(prm.tag, image, f"{self.name} at t={frame.stamp:.1f} s: {summary}")
        self.write("objects", records)
        self.feedback_message = f"{len(records)} object(s) on the table: {summary}"
        if len(records) < self.params.min_objects:
            raise Abort(f"found {len(records)} object(s), fewer than {self.params.min_objects}")
        return True
