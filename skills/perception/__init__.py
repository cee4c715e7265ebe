"""Perception as in the paper: colour segmentation, geometric classification, object messages, evaluation.

A pure library (numpy, OpenCV, PyYAML for the model files, matplotlib only for the confusion plot); it imports
no py_trees, no pybullet and no robot or world code:

    from skills.perception import Perception
    perception = Perception("synthetic")            # models/<name>.yaml, a path, or a PerceptionModel
    objects = perception.detect(frame)               # frame: robots.body.CameraFrame -> list[ObjectInfo]
    image = perception.annotate(frame, objects)      # masks, boxes, PCA axes, labels

Training (the lead's `dishwasher train-perception`):

    samples = [training_sample(frame, {"red": mask, "red/glass": mask2, ...}), ...]   # rendered frames
    #   or colour.samples_from_directory(dir) / load_sample(png, {colour: mask_png}) for a team's own images
    colours = train_colour_model(samples)                       # -> ColourModel
    model = PerceptionModel(colours, None, name="mine")
    labelled = [pair for frame, truth in scenes for pair in label_features(model, frame, truth)]
    model.thresholds = learn_thresholds(labelled)               # -> Thresholds
    model.save("skills/perception/models/mine.yaml")

Conventions of the ObjectInfo message: everything in the robot base frame (m, rad). Eigenvectors are the columns
of a 3x3 matrix, table-aligned (two in the table plane from a 2D PCA, the third the table normal), sorted by
descending eigenvalue; `nearest_point` is the object point nearest the base origin in the table plane;
`center_point` the centre of the object's extent at half its height; `centroid` the mean of its points. Grasp
angles: glass (0, 0, pi/2), approached parallel to the table; dish and bowl (0, 0, 0) from above at a rim point
(use `nearest_point`); cutlery (atan2(e_y, e_x), 0, 0) of the principal in-plane axis, folded to (-pi/2, pi/2]:
the paper's sign (the Pumas code used -atan2). `mask` is cropped to `bbox`. Detections come nearest first.
A transparent glass with almost no depth is measured from its outline and the table plane (`from_silhouette`).

Objects are found by geometry as well as colour (`standing`): colour labels the depth contradicts (off the table,
the table's own colour on its flat cells) are cleared, raised cells and depth holes no colour claims join the
object they touch or are objects of their own: of the model's see-through colour (found by missing depth), or of
colour `unknown` with a basic colour name in `hue` (found by their height), classified by their geometry.

Evaluation (`dishwasher perception-eval`): `evaluate(perception, [(frame, truth), ...]) -> ConfusionMatrix`,
then `.save(out_dir)` (confusion.json / .csv / .png) and `.comparison_table()` beside the paper's figures.

Model YAML (`format: dishwasher-perception-model/1`):

    name: synthetic
    colour:
      lut_bits: 6                       # LUT over RGB quantised to 6 bits per channel
      reference_rgb: [159.0, 149.5, 143.5]   # table colour at training (white balance); null = none
      entries:                          # one or more per colour; `mode` tells entries of one colour apart
        - {colour: red, spaces: [hls], display_rgb: [..], ranges: {rgb: [[lo,hi]x3], hsv: .., hls: ..},
           mean_rgb: [..], cov_rgb: [[..]x3]}
        - {colour: red, mode: glass, ...}
    thresholds:                         # null until learnt
      area: {glass: [lo, hi], dish: .., bowl: .., cutlery: ..}     # m^2
      point_area: {threshold, low, high, errors}    # {cutlery, glass} below, {dish, bowl} above (m^2)
      cutlery_height: {...}                         # cutlery below, glass above (m)
      cutlery_ratio: {...}                          # cutlery below, glass above (minor/major XY)
      dish_height: {...}                            # dish below, bowl above (m)
      glass_depth_fraction: {...} | null            # transparent glass below
      glass_radius: 0.034 | null                    # m, training glasses (places a glass whose foot is hidden)
      glass_radii: {clear: 0.037, cyan: 0.040}      # the same per see-through colour (optional)
    segmentation: {scale, close_kernel, dilate_kernel, min_pixels, join_gap, enclosed_fraction, blend_fraction,
                   see_through_open, roi_margin, min_area, max_area}
    geometry: {grid_step, table_z_range, max_tilt_deg, ransac_iterations, inlier_distance, ...,
               see_through_holes, see_through_raised, raised_height}
"""

from skills.perception.annotate import annotate
from skills.perception.classify import Split, ThresholdError, Thresholds, classify, grasp_angles, learn_thresholds
from skills.perception.colour import (
    ColourError,
    ColourModel,
    ColourRanges,
    ColourSample,
    colour_report,
    load_sample,
    samples_from_directory,
    train_colour_model,
)
from skills.perception.evaluation import (
    PAPER_CONFUSION,
    ConfusionMatrix,
    GroundTruthObject,
    Match,
    evaluate,
    label_features,
    match_detections,
)
from skills.perception.geometry import GeometryParams, ObjectFeatures, TablePlane
from skills.perception.model import ModelError, PerceptionModel
from skills.perception.objects import CLASSES, PRIORITY, ObjectInfo
from skills.perception.pipeline import FrameError, Perception, TableView, find_table, training_sample
from skills.perception.segmentation import SegmentationParams

__all__ = [
    "CLASSES",
    "PAPER_CONFUSION",
    "PRIORITY",
    "ColourError",
    "ColourModel",
    "ColourRanges",
    "ColourSample",
    "ConfusionMatrix",
    "FrameError",
    "GeometryParams",
    "GroundTruthObject",
    "Match",
    "ModelError",
    "ObjectFeatures",
    "ObjectInfo",
    "Perception",
    "PerceptionModel",
    "SegmentationParams",
    "Split",
    "TablePlane",
    "TableView",
    "ThresholdError",
    "Thresholds",
    "annotate",
    "classify",
    "colour_report",
    "evaluate",
    "find_table",
    "grasp_angles",
    "label_features",
    "learn_thresholds",
    "load_sample",
    "match_detections",
    "samples_from_directory",
    "train_colour_model",
    "training_sample",
]
