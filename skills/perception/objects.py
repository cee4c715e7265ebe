"""The per-object message of the paper: what perception tells the task planner about one detected object.

Fields follow the paper's ROS message: point-cloud features (eigenvalues, eigenvectors, size, nearest point and
centre point in the robot frame), image features (the 2D box), and object features (centroid, grasp roll, pitch
and yaw, and a priority constant), plus the colour, the class and a confidence.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CLASSES = ("glass", "dish", "bowl", "cutlery")

# The paper's priority constants, in increasing order: dish, cutlery, bowl, glass
# (the Pumas 2018 rates: dish 1.0, cutlery 0.8, bowl 0.6, glass 0.4; smaller is picked first).
PRIORITY = {"dish": 1.0, "cutlery": 0.8, "bowl": 0.6, "glass": 0.4}


@dataclass
class ObjectInfo:
    """One detected object, in the robot's base frame (metres, radians).

    - `eigenvalues` (3,) descending and `eigenvectors` (3, 3) as columns, from PCA of the object's points
      expressed in the table frame (x, y in the table plane, z along its normal);
    - `size` (3,) extent of the points along x, y, z of the table frame; `height` above the table top;
    - `nearest_point` the object point closest to the robot, `center_point` the centre of its points;
    - `bbox` (x, y, w, h) in pixels, `centroid_px` (u, v), `pixel_area`, `metric_area` (m^2, area normalised by
      depth), `point_count`;
    - `roll`, `pitch`, `yaw`: the class-specific gripper orientation for the grasp;
    - `priority`: the class's priority constant; `confidence` in [0, 1];
    - `mask` (optional): the instance mask cropped to `bbox` (bool, h x w);
    - `truncated`: the mask touches the image border, the edge of the searched table region or an ignored
      region (e.g. the robot's own arm), so area, extent and PCA describe only the visible part;
    - `colour` is `unknown` for an object found by its geometry whose colour the model does not know; `hue`
      then names its colour roughly (red, yellow, ..., white, grey, black).
    """

    object_class: str
    colour: str
    centroid: np.ndarray
    center_point: np.ndarray
    nearest_point: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    size: np.ndarray
    height: float
    bbox: tuple[int, int, int, int]
    centroid_px: tuple[float, float]
    pixel_area: int
    metric_area: float
    point_count: int
    roll: float
    pitch: float
    yaw: float
    priority: float
    confidence: float
    mask: np.ndarray | None = field(default=None, repr=False, compare=False)
    truncated: bool = False
    hue: str = ""  # colour `unknown` (found by its geometry, of a colour the model does not know): a basic name

    def to_dict(self) -> dict:
        """A JSON-friendly summary (no mask)."""
        return {
            "class": self.object_class,
            "colour": self.colour,
            "centroid": [round(float(v), 4) for v in self.centroid],
            "center_point": [round(float(v), 4) for v in self.center_point],
            "nearest_point": [round(float(v), 4) for v in self.nearest_point],
            "eigenvalues": [float(v) for v in self.eigenvalues],
            "eigenvectors": np.asarray(self.eigenvectors, dtype=float).round(4).tolist(),
            "size": [round(float(v), 4) for v in self.size],
            "height": round(float(self.height), 4),
            "bbox": [int(v) for v in self.bbox],
            "centroid_px": [round(float(v), 1) for v in self.centroid_px],
            "pixel_area": int(self.pixel_area),
            "metric_area": float(self.metric_area),
            "point_count": int(self.point_count),
            "roll": float(self.roll),
            "pitch": float(self.pitch),
            "yaw": float(self.yaw),
            "priority": float(self.priority),
            "confidence": float(self.confidence),
            "truncated": bool(self.truncated),
            "hue": self.hue,
        }
