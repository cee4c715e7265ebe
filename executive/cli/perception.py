"""`dishwasher train-perception` and `dishwasher perception-eval`: train a perception model, measure it.

    dishwasher train-perception --scenes 4 --seed 100000 --out skills/perception/models/mine.yaml
    dishwasher train-perception --images DIR --out mine.yaml          # a team's own camera images
    dishwasher perception-eval --scenes 1500 --seed 0 --perception-model mine --out runs/perception
    dishwasher perception-eval --scenario hard --perception-model auto --scenes 300   # a model for that table

Both render the robot's head camera through the world's noisy RGB-D sensor (`world.labelling`) from where the
challenge tree first looks along the table (`--view look`, the default: 0.2 m behind the table's approach pose,
the tree's `Step back to look`; `--view close`: at the approach pose, as after an approach; `--back-off M`: M
metres behind it), the torso and arm at the `home` pose (`--arm-pose`) and the head looking at the table 0.3 m
in from its near edge (`--look-depth`), the middle view of the tree's scan. Scene `i` is the world of seed
`S + i`: its own layout, lighting, exposure, white balance and noise. Ground truth (labels from pybullet's
segmentation buffer, classes, colours and poses from the referee) is used to train and to score, never by a
skill.

Training (rendered scenes): the colour model from the first N scenes (more are rendered, up to 10 N, while
some colour of the scenario has not been seen yet), then the class thresholds from the features of the
objects wholly in view in those and further scenes (`--threshold-scenes`, default 16).

`--perception-model auto` (here, and on `run` and `evaluate`) trains a model the same way from 4 scenes of the
scenario (colours and thresholds) at seeds the trials do not use (100000 on), from the tree's first look, and
keeps it in $DISHWASHER_CACHE/perception (default ~/.cache/dishwasher/perception) under a hash of the
scenario's content, the robot and the perception code: every trial of one table trains it once.

Training from a folder of images (`--images DIR`), one set of files per picture `<stem>`:

    <stem>.png                      the RGB image (8-bit PNG)
    <stem>.<colour>.png             a mask (any non-zero pixel) of every pixel of that colour; a colour name
                                    without dots, e.g. red.png; <colour>~glass.png for a see-through object of
                                    that colour (a separate entry of the colour)
    <stem>.<colour>.<class>.png     the same, also naming the class (glass, dish, bowl, cutlery) of the objects
                                    in the mask: needed to learn thresholds, optional otherwise
    <stem>.table.png                optional: the table top (the white-balance reference; all images or none)
    <stem>.background.png           optional: the pixels to reject (default: everything not in a mask)
    <stem>.depth.png | .depth.npy   optional: depth, uint16 millimetres (0 = none) or float32 metres (NaN)
    <stem>.camera.json              optional: {"fx", "fy", "cx", "cy", "camera_pose": 4x4 optical frame in the
                                    robot base frame, "table_height": m (optional)}

With depth, camera and class masks for every image (and every class present), thresholds are learnt from the
images too; otherwise they, and the stage parameters, come from `--thresholds-from MODEL`. `train-perception
--scenes N --export DIR` writes rendered training scenes in this layout (an example, and a test).

Evaluation output in DIR: `confusion.json` (`{"confusion_matrix": {actual: {predicted: count}}, "percent",
"accuracy", "paper", "metadata"}`: rows are the classes plus `spurious`, columns the classes plus `missed`),
`confusion.csv`, `confusion.png`, `scenes.jsonl` (one line per scene: lighting, every object with its
outcome), and `examples/` (annotated frames: masks, boxes, PCA axes, labels; the first scenes and scenes with
an error). An object counts when at least `--min-in-view` of it lies inside the image and at least
`--min-unoccluded` of that is not hidden; detections of the other objects are ignored (neither right nor
spurious). Exit codes: 0 done, 2 bad input, 130 interrupted (the partial matrix is written).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from executive.cli.common import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    ROBOTS,
    console,
    err_console,
    fail,
    warn,
)

LOOK_DEPTH = 0.3  # m in from the table's near edge: where perceive_table's scan looks (its scan_depth)
TRAIN_SEED = 100_000  # training scenes start here, evaluation scenes at 0: the two never share a scene
TARGET_PERCENT = 98.0
MIN_PER_CLASS = 2  # wholly seen training objects of every class, at least
# Where the robot stands: the challenge tree looks along the table after stepping 0.2 m back from the table's
# approach pose (its `Step back to look`), and again close up, at the approach pose, after an approach.
VIEWS = {"look": 0.2, "close": 0.0}
AUTO = "auto"  # --perception-model auto: a model trained for the trial's own scenario (`auto_model`)
AUTO_SCENES = 4  # scenes an auto model's colours and thresholds are learnt from (the paper's "couple of images")


class InputError(Exception):
    """Bad input: the message says what to change (exit 2)."""


# --------------------------------------------------------------------------------------------------------------
# parsers


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register `train-perception` and `perception-eval`."""
    t = subparsers.add_parser(
        "train-perception",
        help="train a perception model (colour ranges and class thresholds) from rendered scenes or images",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _view_options(t)
    t.add_argument("--scenes", type=int, default=4, metavar="N", help="scenes for the colour model (default 4)")
    t.add_argument(
        "--threshold-scenes",
        type=int,
        default=16,
        metavar="M",
        help="scenes whose objects teach the class thresholds (at least N; default 16)",
    )
    t.add_argument("--seed", type=int, default=TRAIN_SEED, metavar="S", help=f"first scene seed (default {TRAIN_SEED})")
    t.add_argument("--images", metavar="DIR", help="train from a folder of images and masks instead (see above)")
    t.add_argument(
        "--thresholds-from",
        metavar="MODEL",
        default=None,
        help="with --images: take thresholds and stage parameters from this model when the images cannot teach "
        "them (default: synthetic)",
    )
    t.add_argument("--export", metavar="DIR", help="also write the rendered training scenes as an image folder")
    t.add_argument("--name", help="model name inside the file (default: the file's stem)")
    t.add_argument("--out", metavar="MODEL.yaml", required=True, help="where to write the model")
    t.set_defaults(func=run_train)

    e = subparsers.add_parser(
        "perception-eval",
        help="render random scenes, run perception on the head camera, write a confusion matrix",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _view_options(e)
    e.add_argument("--scenes", type=int, default=100, metavar="N", help="number of scenes (default 100)")
    e.add_argument("--seed", type=int, default=0, metavar="S", help="scene i is the world of seed S + i (default 0)")
    e.add_argument(
        "--perception-model",
        "--model",
        dest="model",
        default=None,
        metavar="PATH|NAME|auto",
        help="model name or YAML path (default: the robot camera's); auto: train one from "
        f"{AUTO_SCENES} scenes of the scenario at seeds the evaluation does not use (cached by the scenario)",
    )
    e.add_argument("--out", metavar="DIR", default="runs/perception", help="output folder (default runs/perception)")
    e.add_argument(
        "--examples",
        type=int,
        default=6,
        metavar="K",
        help="annotated frames of the first K scenes and of up to 2K scenes with an error (default 6)",
    )
    e.add_argument(
        "--min-in-view",
        type=float,
        default=0.97,
        metavar="F",
        help="an object counts when this share of it lies inside the image (default 0.97)",
    )
    e.add_argument(
        "--min-unoccluded",
        type=float,
        default=0.5,
        metavar="F",
        help="... and this share of that is not hidden by something nearer (default 0.5)",
    )
    e.add_argument(
        "--max-distance",
        type=float,
        default=0.08,
        metavar="M",
        help="a detection matches an object of its colour within this XY distance (default 0.08 m)",
    )
    e.set_defaults(func=run_eval)


def _view_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", choices=ROBOTS, default="hsr", help="robot model (default: hsr)")
    p.add_argument("--scenario", metavar="FILE", default=None, help="scenario YAML or name (default: pgdc2018)")
    p.add_argument(
        "--arm-pose",
        default="home",
        metavar="POSE",
        help="named pose of the profile for the torso and arm while looking (default: home, as the challenge "
        "tree perceives; e.g. look_at_table)",
    )
    p.add_argument(
        "--view",
        choices=tuple(VIEWS),
        default="look",
        help="where the robot stands: look (default), 0.2 m behind the table's approach pose, where the challenge "
        "tree first looks along the table; close, at the approach pose (the close-up look after an approach)",
    )
    p.add_argument(
        "--back-off",
        type=float,
        default=None,
        metavar="M",
        help="stand this far behind the table's approach pose instead (overrides --view)",
    )
    p.add_argument(
        "--look-depth",
        type=float,
        default=LOOK_DEPTH,
        metavar="M",
        help=f"the head looks at the table this far in from its near edge (default {LOOK_DEPTH} m)",
    )


def back_off(args: argparse.Namespace) -> float:
    """How far behind the table's approach pose the robot stands: --back-off, else the --view's distance."""
    explicit = getattr(args, "back_off", None)
    if explicit is not None:
        return float(explicit)
    return VIEWS[getattr(args, "view", None) or "look"]


def view_name(args: argparse.Namespace) -> str:
    """The view in words, for the outputs: `look (0.2 m back)`, `close (at the approach pose)`, or the distance."""
    d = back_off(args)
    named = [k for k, v in VIEWS.items() if abs(v - d) < 1e-9]
    where = "at the approach pose" if d == 0 else f"{d:g} m behind the approach pose"
    return f"{named[0]} ({where})" if named else where


def default_model_name(robot: str | None = None) -> str:
    """The model `perceive_table` loads on `robot` when a tree does not name one: the one its profile names for
    its camera (`synthetic` without a robot)."""
    if robot is None:
        return "synthetic"
    from robots import RobotError, load_robot

    try:
        return str(load_robot(robot).profile.camera.perception_model)
    except RobotError:
        return "synthetic"


# --------------------------------------------------------------------------------------------------------------
# rendering labelled scenes


def open_sampler(args: argparse.Namespace):
    """The scene sampler with the robot at the table, arm at `home`, head on the table (InputError if bad)."""
    import cv2

    from skills.head import look_angles, table_look_point
    from world import ScenarioError
    from world.labelling import SceneSampler

    cv2.setNumThreads(1)  # the machine is shared: one core for OpenCV
    if args.scenario is not None and not Path(args.scenario).exists() and "/" in args.scenario:
        raise InputError(f"{args.scenario}: scenario file not found")
    try:
        sampler = SceneSampler(args.scenario, args.robot, place="table")
    except ScenarioError as exc:
        raise InputError(
            f"{exc}\n  hint: fix the scenario (see world/scenarios/pgdc2018.yaml for every field)"
        ) from None
    try:
        w = sampler.world
        robot = w.robot
        back = back_off(args)
        if not -0.5 <= back <= 1.5:
            raise InputError(f"--back-off {back}: give a distance between -0.5 and 1.5 m")
        note = sampler.back_off(back)
        if note:
            raise InputError(f"--back-off {back}: the base could not drive there ({note})")
        poses = robot.profile.named_poses
        if args.arm_pose not in poses:
            raise InputError(
                f"--arm-pose {args.arm_pose}: {robot.name} has no such named pose; known: {', '.join(sorted(poses))}"
            )
        joints = dict(robot.named_pose(args.arm_pose))
        odom = w.body.odometry()
        point = odom.inverse_transform_point(table_look_point(w.arena, odom, args.look_depth))
        q = {**w.body.joint_positions(), **joints}
        pan, tilt = look_angles(robot, point, q)
        joints[robot.profile.head.pan_joint], joints[robot.profile.head.tilt_joint] = pan, tilt
        note = sampler.pose(joints)
        if note:
            warn(f"the robot did not reach its viewing pose: {note}")
    except BaseException:
        sampler.close()
        raise
    return sampler


def truth_objects(view, keep=None) -> list:
    """The view's objects as `GroundTruthObject`s (base-frame centre of mass), those with `keep(obj)` only."""
    from skills.perception import GroundTruthObject

    return [
        GroundTruthObject(o.object_class, o.colour, tuple(float(v) for v in o.position), o.id)
        for o in view.objects
        if keep is None or keep(o)
    ]


def wholly_seen(obj, min_in_view: float = 0.97, min_unoccluded: float = 0.9) -> bool:
    """Whether an object is (nearly) all in the frame and unhidden: a clean training example."""
    return obj.in_view >= min_in_view and obj.unoccluded >= min_unoccluded


def labelled_features(perception, frame, truth_all: Sequence, clean: Sequence[bool], max_distance: float = 0.08):
    """(features, class) of the detections that match a clean ground-truth object (training input)."""
    from skills.perception import match_detections

    feats = perception.features(frame)
    m = match_detections(feats, truth_all, max_distance)
    return [(feats[i], truth_all[j].object_class) for i, j in m.pairs if clean[j]]


# --------------------------------------------------------------------------------------------------------------
# train-perception


def run_train(args: argparse.Namespace) -> int:
    """Train a model from rendered scenes or from an image folder and write it."""
    from skills.perception import ColourError, ModelError, ThresholdError

    out = Path(args.out)
    if out.suffix not in (".yaml", ".yml"):
        return fail(
            f"--out {args.out}: a model file must end in .yaml", "e.g. --out skills/perception/models/mine.yaml"
        )
    name = args.name or out.stem
    try:
        if args.images:
            if args.export:
                raise InputError("--export writes rendered scenes: it does not go with --images")
            model, notes = train_from_images(Path(args.images), name, args.thresholds_from)
        else:
            if args.scenes < 1:
                raise InputError(f"--scenes {args.scenes}: give at least 1 scene")
            if args.threshold_scenes < 0:
                raise InputError(f"--threshold-scenes {args.threshold_scenes}: must be >= 0")
            model, notes = train_from_scenes(args, name)
    except InputError as exc:
        return fail(str(exc))
    except (ColourError, ThresholdError, ModelError) as exc:
        return fail(str(exc), "give more or better labelled scenes/images (every colour and class must appear)")
    path = model.save(out)
    for n in notes:
        console.print(n)
    console.print(f"wrote {path} ({len(model.colours.colour_names)} colours: {', '.join(model.colours.colour_names)})")
    return EXIT_OK


def train_from_scenes(args: argparse.Namespace, name: str):
    """Colour model from the first scenes, thresholds from the clean objects of all rendered scenes."""
    from skills.perception import Perception, PerceptionModel, learn_thresholds, train_colour_model, training_sample

    notes: list[str] = []
    sampler = open_sampler(args)
    try:
        colours_wanted = {
            f"{o.colour}/glass" if o.material.transparency > 0 else o.colour for o in sampler.world.objects
        }
        classes = {o.object_class: 0 for o in sampler.world.objects}  # wholly seen objects per class
        n_colour = args.scenes
        n_thresh = max(args.threshold_scenes, n_colour)
        views, colour_views, seen = [], [], {k: 0 for k in colours_wanted}
        seed = args.seed
        cap = 10 * n_thresh + 10

        def lacking() -> bool:
            return any(v == 0 for v in seen.values()) or any(v < MIN_PER_CLASS for v in classes.values())

        with _progress("rendering training scenes", n_thresh, quiet=getattr(args, "quiet", False)) as bar:
            while len(views) < n_thresh or (lacking() and len(views) < cap):
                view = sampler.scene(seed)
                seed += 1
                views.append(view)
                for o in view.objects:
                    classes[o.object_class] += wholly_seen(o)
                masks = view.colour_masks(min_pixels=150)
                if len(colour_views) < n_colour or any(seen.get(k) == 0 for k in masks):
                    colour_views.append((view, masks))
                    for k in masks:
                        seen[k] = seen.get(k, 0) + 1
                bar(len(views), f"{len(colour_views)} colour images")
        unseen = sorted(k for k, v in seen.items() if v == 0) + sorted(
            f"a whole {c}" for c, v in classes.items() if v < MIN_PER_CLASS
        )
        if unseen and not getattr(args, "lenient", False):
            raise InputError(
                f"in {len(views)} scenes {', '.join(unseen)} never came into view; check the scenario's layout, "
                "--look-depth or --back-off"
            )
        if unseen:  # an auto model does with what it saw: an unseen colour is found by geometry at run time
            notes.append(f"in {len(views)} scenes {', '.join(unseen)} never came into view")
        table_h = float(sampler.arena.table_height)
        samples = [training_sample(v.frame, masks, table_height=table_h) for v, masks in colour_views]
        if args.export:
            export_views(Path(args.export), [v for v, _ in colour_views])
            notes.append(f"exported {len(colour_views)} training scenes to {args.export}/")
        colours = train_colour_model(samples)
        model = PerceptionModel(colours, None, name=name)
        perception = Perception(model, table_height=table_h)
        labelled = []
        for v in views:
            truth = truth_objects(v)
            clean = [wholly_seen(o) for o in v.objects]
            labelled += labelled_features(perception, v.frame, truth, clean)
        seen_classes = {lab for _, lab in labelled}
        absent = [c for c in ("glass", "dish", "bowl", "cutlery") if c not in seen_classes]
        fallback = None
        if absent:  # a table without, say, a glass: that class's thresholds come from the robot's own model
            donor = default_model_name(args.robot)
            fallback = PerceptionModel.load(donor).thresholds
            notes.append(f"no training {', '.join(absent)} in view: those thresholds come from the model {donor!r}")
        model.thresholds = learn_thresholds(labelled, fallback=fallback)
        counts = {c: sum(1 for _, lab in labelled if lab == c) for c in ("glass", "dish", "bowl", "cutlery")}
        used = [v.seed for v, _ in colour_views]
        notes.append(
            f"colour model from {len(colour_views)} scenes (seeds {_seed_list(used)}), thresholds from "
            f"{len(labelled)} objects in {len(views)} scenes ({', '.join(f'{c} {n}' for c, n in counts.items())})"
        )
        if any(s.errors for s in _splits(model.thresholds)):
            bad = [n for n, s in zip(_SPLIT_NAMES, _splits(model.thresholds), strict=True) if s and s.errors]
            notes.append(f"note: the training objects overlap on {', '.join(bad)} (see the model's `errors`)")
    finally:
        sampler.close()
    return model, notes


_SPLIT_NAMES = ("point_area", "cutlery_height", "cutlery_ratio", "dish_height")


def _splits(th) -> list:
    return [th.point_area, th.cutlery_height, th.cutlery_ratio, th.dish_height]


def _seed_list(seeds: Sequence[int]) -> str:
    if len(seeds) > 2 and list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


# --- auto: a model for the scenario at hand -----------------------------------------------------------------


def cache_dir() -> Path:
    """Where auto models are kept: $DISHWASHER_CACHE/perception, else ~/.cache/dishwasher/perception."""
    import os

    root = os.environ.get("DISHWASHER_CACHE") or str(Path.home() / ".cache" / "dishwasher")
    return Path(root) / "perception"


def _content_key(scenario, robot: str, first_seed: int) -> str:
    """A hash of what an auto model depends on: the scenario's content (not its file name), the robot, the
    training recipe (scenes, seeds, view) and the perception code that learns and applies it."""
    import hashlib

    from world.scenario import load_scenario

    sc = load_scenario(scenario)
    h = hashlib.sha256()
    doc = sc.model_dump(mode="json", by_alias=True, exclude_none=True)
    doc.pop("name", None)
    doc.pop("description", None)
    h.update(json.dumps(doc, sort_keys=True).encode())
    h.update(f"|{robot}|{AUTO_SCENES}|{first_seed}|{VIEWS['look']}|{LOOK_DEPTH}|".encode())
    for f in sorted((Path(__file__).resolve().parents[2] / "skills" / "perception").glob("*.py")):
        h.update(f.read_bytes())
    return h.hexdigest()[:20]


def auto_seed(avoid: Sequence[int] | range) -> int:
    """The first training seed: TRAIN_SEED, moved past the seeds the trials use when they reach that far."""
    avoid = set(avoid)
    cap = 10 * AUTO_SCENES + 10  # the most scenes a training renders (`train_from_scenes`)
    seed = TRAIN_SEED
    while any(s in avoid for s in range(seed, seed + cap)):
        seed = max(s for s in avoid if seed <= s < seed + cap) + 1
    return seed


def auto_model(
    scenario, robot: str, avoid: Sequence[int] | range = (), progress: bool = False, cache: Path | None = None
) -> tuple[Path, str]:
    """The model `--perception-model auto` stands for: trained from AUTO_SCENES rendered scenes of `scenario` (its
    colours and class thresholds) from the challenge tree's first look, at seeds none of `avoid` (the trials'
    seeds), and cached by the scenario's content, so every trial of one table trains it once. Returns the model's
    path and a note saying whether it was trained or found. Bad input raises InputError."""
    import fcntl

    from world import ScenarioError

    try:
        seed = auto_seed(avoid)
        key = _content_key(scenario, robot, seed)
    except (ScenarioError, OSError) as exc:
        raise InputError(f"--perception-model auto: {exc}") from None
    folder = cache or cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"auto_{robot}_{key}.yaml"
    with open(folder / f".{path.stem}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # trials of one table in parallel train it once
        if path.is_file():
            return path, f"perception model: {path} (auto, trained earlier for this scenario)"
        args = argparse.Namespace(
            scenario=None if scenario is None else str(scenario),
            robot=robot,
            view="look",
            back_off=None,
            arm_pose="home",
            look_depth=LOOK_DEPTH,
            scenes=AUTO_SCENES,
            threshold_scenes=AUTO_SCENES,
            seed=seed,
            export=None,
            quiet=not progress,
            lenient=True,
        )
        from skills.perception import ColourError, ThresholdError
        from skills.perception.model import MODELS_DIR

        try:
            model, notes = train_from_scenes(args, f"auto_{key}")
        except (ThresholdError, ColourError, InputError) as exc:  # the robot's own model rather than no trial
            donor = default_model_name(robot)
            return MODELS_DIR / f"{donor}.yaml", f"perception model: {donor} (auto could not train one: {exc})"
        model.save(path)
    return path, f"perception model: {path} (auto: " + "; ".join(notes) + ")"


def resolve_model(spec: str | None, scenario, robot: str, seeds: Sequence[int] | range = ()) -> tuple[str | None, str]:
    """What `--perception-model SPEC` names for a run: None (the profile's model), a model name or file (checked
    to load), or, for `auto`, the path of the model trained for `scenario` (`auto_model`, avoiding `seeds`).
    Returns it and a note for the log; InputError (naming what to change) when it cannot be used."""
    from skills.perception import ModelError, PerceptionModel

    if spec is None:
        return None, ""
    if spec == AUTO:
        path, note = auto_model(scenario, robot, avoid=seeds)
        return str(path), note
    try:
        model = PerceptionModel.load(spec)
    except ModelError as exc:
        raise InputError(f"--perception-model: {exc}") from None
    if model.thresholds is None:
        raise InputError(f"--perception-model {spec}: the model has no thresholds (train it with train-perception)")
    return str(spec), f"perception model: {spec}"


# --- image folders --------------------------------------------------------------------------------------------


@dataclass
class FolderImage:
    """One picture of a training folder: the image, its masks and, when given, depth and camera."""

    stem: str
    image: Path
    masks: dict[str, list[Path]]  # colour key (`red`, `clear/glass`) -> its mask files (merged)
    class_masks: list[tuple[str, str, Path]]  # (colour key, class, file)
    table: Path | None = None
    background: Path | None = None
    depth: Path | None = None
    camera: Path | None = None


def scan_folder(directory: Path) -> list[FolderImage]:
    """Group the files of a training folder by picture (see the module docstring for the layout)."""
    from skills.perception import CLASSES

    if not directory.is_dir():
        raise InputError(f"--images {directory}: not a directory")
    files = sorted(directory.iterdir())
    images = [f for f in files if f.suffix == ".png" and "." not in f.stem]
    if not images:
        raise InputError(f"{directory}: no images named <stem>.png (masks are <stem>.<colour>.png)")
    out = []
    stems = {f.stem for f in images}
    for img in images:
        item = FolderImage(img.stem, img, {}, [])
        for f in files:
            if f == img or not f.name.startswith(img.stem + "."):
                continue
            rest = f.name[len(img.stem) + 1 :]
            parts = rest.split(".")
            if rest == "camera.json":
                item.camera = f
                continue
            if rest in ("depth.png", "depth.npy"):
                item.depth = f
                continue
            if f.suffix != ".png":
                raise InputError(f"{f}: unexpected file (masks are <stem>.<colour>[.<class>].png)")
            if len(parts) == 2 and parts[0] in ("table", "background"):
                setattr(item, parts[0], f)
                continue
            key = parts[0].replace("~", "/")
            if len(parts) == 2:
                item.masks.setdefault(key, [])
                item.masks[key].append(f)
            elif len(parts) == 3 and parts[1] in CLASSES:
                item.masks.setdefault(key, [])
                item.masks[key].append(f)
                item.class_masks.append((key, parts[1], f))
            elif len(parts) == 3 and img.stem + "." + parts[0] in stems:
                continue  # a file of another picture whose stem extends this one's
            else:
                raise InputError(
                    f"{f}: cannot tell what this mask is: name it <stem>.<colour>.png or "
                    f"<stem>.<colour>.<class>.png with a class of {', '.join(CLASSES)}"
                )
        if not item.masks:
            raise InputError(f"{img}: no masks beside it (<stem>.<colour>.png)")
        out.append(item)
    return out


def _read_mask(path: Path, shape: tuple[int, int]) -> np.ndarray:
    import cv2

    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if m is None:
        raise InputError(f"{path}: cannot read this mask (is it a PNG image?)")
    m = m if m.ndim == 2 else m[:, :, :3].max(axis=2)
    if m.shape != shape:
        raise InputError(f"{path}: mask is {m.shape[1]}x{m.shape[0]}, its image is {shape[1]}x{shape[0]}")
    return m > 0


def _read_frame(item: FolderImage, rgb: np.ndarray):
    """A CameraFrame from the picture's depth and camera files, or None when it has none."""
    import cv2

    from robots.body import CameraFrame, CameraIntrinsics

    if item.depth is None or item.camera is None:
        return None, None
    h, w = rgb.shape[:2]
    if item.depth.suffix == ".npy":
        try:
            depth = np.load(item.depth).astype(np.float32)
        except (OSError, ValueError) as exc:
            raise InputError(f"{item.depth}: cannot read ({exc})") from None
    else:
        raw = cv2.imread(str(item.depth), cv2.IMREAD_UNCHANGED)
        if raw is None or raw.ndim != 2 or raw.dtype != np.uint16:
            raise InputError(f"{item.depth}: expected a 16-bit one-channel PNG of millimetres (0 = no reading)")
        depth = raw.astype(np.float32) / 1000.0
        depth[raw == 0] = np.nan
    if depth.shape != (h, w):
        raise InputError(f"{item.depth}: depth is {depth.shape[1]}x{depth.shape[0]}, the image {w}x{h}")
    try:
        cam = json.loads(item.camera.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{item.camera}: not valid JSON ({exc})") from None
    try:
        k = CameraIntrinsics(w, h, float(cam["fx"]), float(cam["fy"]), float(cam["cx"]), float(cam["cy"]))
        pose = np.asarray(cam["camera_pose"], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{item.camera}: needs fx, fy, cx, cy and camera_pose (4x4): {exc}") from None
    if pose.shape != (4, 4):
        raise InputError(f"{item.camera}: camera_pose must be a 4x4 matrix, got shape {pose.shape}")
    th = cam.get("table_height")
    return CameraFrame(rgb=rgb, depth=depth, intrinsics=k, camera_pose=pose, stamp=0.0), th


def train_from_images(directory: Path, name: str, thresholds_from: str | None):
    """Colour model from a folder of images and masks; thresholds from its depth frames or another model."""
    import cv2

    from skills.perception import (
        ColourSample,
        ModelError,
        Perception,
        PerceptionModel,
        ThresholdError,
        learn_thresholds,
        train_colour_model,
        training_sample,
    )

    items = scan_folder(directory)
    samples, frames = [], []
    for item in items:
        bgr = cv2.imread(str(item.image), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(f"{item.image}: cannot read this image (is it a PNG?)")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        shape = rgb.shape[:2]
        masks = {}
        for key, paths in item.masks.items():
            m = np.zeros(shape, dtype=bool)
            for path in paths:
                m |= _read_mask(path, shape)
            masks[key] = m
        frame, table_h = _read_frame(item, rgb)
        bg = _read_mask(item.background, shape) if item.background else None
        if item.table is not None:
            samples.append(ColourSample(rgb, masks, bg, _read_mask(item.table, shape), source=str(item.image)))
        elif frame is not None:
            s = training_sample(frame, masks, table_height=table_h)
            s.background, s.source = bg, str(item.image)
            samples.append(s)
        else:
            samples.append(ColourSample(rgb, masks, bg, None, source=str(item.image)))
        classes = [(key, cls, _read_mask(path, shape)) for key, cls, path in item.class_masks]
        frames.append((item, frame, table_h, classes))
    with_table = [s.table is not None for s in samples]
    if any(with_table) and not all(with_table):
        missing = [str(i.image) for i, ok in zip(items, with_table, strict=True) if not ok]
        warn(f"no table mask (or depth and camera) for {', '.join(missing)}: training without white balance")
        for s in samples:
            s.table = None
    colours = train_colour_model(samples)
    notes = [f"colour model from {len(samples)} images in {directory}/"]
    learnt = None
    if all(f is not None and classes for _, f, _, classes in frames):
        base = PerceptionModel(colours, None, name=name)
        labelled = []
        for _item, frame, table_h, classes in frames:
            perception = Perception(base, table_height=table_h)
            for feat in perception.features(frame):
                label = _class_by_overlap(feat, classes)
                if label is not None:
                    labelled.append((feat, label))
        try:
            learnt = learn_thresholds(labelled)
            notes.append(f"thresholds from {len(labelled)} labelled objects of the images")
        except ThresholdError as exc:
            notes.append(f"the images cannot teach thresholds ({exc})")
    if learnt is not None:
        return PerceptionModel(colours, learnt, name=name), notes
    source = thresholds_from or default_model_name()
    try:
        donor = PerceptionModel.load(source)
    except ModelError as exc:
        raise InputError(f"--thresholds-from: {exc}") from None
    if donor.thresholds is None:
        raise InputError(f"--thresholds-from {source}: that model has no thresholds either")
    notes.append(
        f"thresholds and stage parameters from the model {source!r} (give depth, camera.json and "
        "<stem>.<colour>.<class>.png masks to learn them from the images)"
    )
    return PerceptionModel(colours, donor.thresholds, donor.segmentation, donor.geometry, name=name), notes


def _class_by_overlap(feat, classes: Sequence[tuple[str, str, np.ndarray]], min_share: float = 0.5) -> str | None:
    """The class of the labelled mask (same colour) covering most of a detection, if it covers enough."""
    x, y, w, h = feat.bbox
    m = feat.mask
    if m is None or not m.any():
        return None
    best, share = None, 0.0
    for key, cls, mask in classes:
        if key.split("/")[0] != feat.colour:
            continue
        crop = mask[y : y + m.shape[0], x : x + m.shape[1]]
        mm = m[: crop.shape[0], : crop.shape[1]]
        s = float(np.count_nonzero(crop & mm)) / max(int(np.count_nonzero(m)), 1)
        if s > share:
            best, share = cls, s
    return best if share >= min_share else None


def export_views(directory: Path, views: Sequence) -> None:
    """Write labelled views as a training folder (image, colour/class masks, table, depth, camera)."""
    import cv2

    directory.mkdir(parents=True, exist_ok=True)
    for v in views:
        stem = f"scene_{v.seed}"
        cv2.imwrite(str(directory / f"{stem}.png"), cv2.cvtColor(v.frame.rgb, cv2.COLOR_RGB2BGR))
        groups: dict[tuple[str, str], np.ndarray] = {}
        for i, o in enumerate(v.objects):
            if o.pixels == 0:
                continue
            key = (f"{o.colour}~glass" if o.transparency > 0 else o.colour, o.object_class)
            groups[key] = groups.get(key, np.zeros(v.labels.shape, bool)) | (v.labels == i)
        for (colour, cls), m in groups.items():
            cv2.imwrite(str(directory / f"{stem}.{colour}.{cls}.png"), m.astype(np.uint8) * 255)
        mm = np.nan_to_num(v.frame.depth * 1000.0, nan=0.0)
        cv2.imwrite(str(directory / f"{stem}.depth.png"), np.clip(np.round(mm), 0, 65535).astype(np.uint16))
        k = v.frame.intrinsics
        cam = {"fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy, "camera_pose": np.round(v.frame.camera_pose, 6).tolist()}
        (directory / f"{stem}.camera.json").write_text(json.dumps(cam, indent=1) + "\n")


# --------------------------------------------------------------------------------------------------------------
# perception-eval


@dataclass
class Outcome:
    """One scene's matching, for the log and the examples."""

    seed: int
    objects: list[dict]
    spurious: list[dict]
    errors: int
    ms: float


def run_eval(args: argparse.Namespace) -> int:
    """Render scenes, detect, match, accumulate; print and save the matrix and the examples."""
    from skills.perception import ConfusionMatrix, ModelError, Perception

    if args.scenes < 1:
        return fail(f"--scenes {args.scenes}: give at least 1 scene")
    for opt in ("min_in_view", "min_unoccluded"):
        v = getattr(args, opt)
        if not 0.0 <= v <= 1.0:
            return fail(f"--{opt.replace('_', '-')} {v}: give a share between 0 and 1")
    if args.max_distance <= 0:
        return fail(f"--max-distance {args.max_distance}: must be > 0")
    model_name = args.model or default_model_name(args.robot)
    try:
        from skills.perception import PerceptionModel

        if model_name == AUTO:
            seeds = range(args.seed, args.seed + args.scenes)
            path, note = auto_model(args.scenario, args.robot, avoid=seeds, progress=True)
            console.print(note)
            model_name = str(path)
        model = PerceptionModel.load(model_name)
    except InputError as exc:
        return fail(str(exc))
    except ModelError as exc:
        return fail(str(exc), "train one with `dishwasher train-perception --out skills/perception/models/<name>.yaml`")
    if model.thresholds is None:
        return fail(f"model {model_name!r} has no thresholds", "train it with `dishwasher train-perception`")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return fail(f"--out {out}: exists and is not a folder")
    try:
        sampler = open_sampler(args)
    except InputError as exc:
        return fail(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    (out / "examples").mkdir(exist_ok=True)
    cm = ConfusionMatrix()
    scoring = Scoring(args.min_in_view, args.min_unoccluded, args.max_distance)
    perception = Perception(model, table_height=float(sampler.arena.table_height))
    outcomes: list[Outcome] = []
    excluded = {"partly_out_of_view": 0, "occluded": 0, "out_of_view": 0, "ignored_detections": 0}
    ex_first, ex_fail = 0, 0
    interrupted = False
    t0 = time.perf_counter()
    log = (out / "scenes.jsonl").open("w")
    try:
        with _progress(f"perception-eval {args.robot}", args.scenes) as bar:
            for i in range(args.scenes):
                seed = args.seed + i
                view = sampler.scene(seed)
                c0 = time.thread_time()
                found = perception.detect(view.frame)
                ms = 1000.0 * (time.thread_time() - c0)
                outcome = score_scene(cm, view, found, scoring, excluded, ms)
                outcomes.append(outcome)
                log.write(json.dumps(_scene_record(view, outcome)) + "\n")
                if ex_first < args.examples or (outcome.errors and ex_fail < 2 * args.examples):
                    tag = "scene" if ex_first < args.examples else "error"
                    save_example(out / "examples" / f"{tag}_{seed:05d}.png", perception, view, found, outcome)
                    if tag == "scene":
                        ex_first += 1
                    else:
                        ex_fail += 1
                bar(i + 1, _running(cm))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        log.close()
        sampler.close()
    wall = time.perf_counter() - t0
    meta = {
        "robot": args.robot,
        "scenario": sampler.scenario.name,
        "model": model_name,
        "scenes": len(outcomes),
        "scenes_requested": args.scenes,
        "first_seed": args.seed,
        "view": view_name(args),
        "back_off_m": back_off(args),
        "look_depth": args.look_depth,
        "min_in_view": args.min_in_view,
        "min_unoccluded": args.min_unoccluded,
        "max_distance": args.max_distance,
        "excluded_objects": excluded,
        "wall_time_s": round(wall, 1),
        "perception_ms": _ms_stats([o.ms for o in outcomes]),
        "interrupted": interrupted,
    }
    save_results(out, cm, meta)
    print_matrix(cm, meta)
    console.print(f"wrote {out}/confusion.json, confusion.csv, confusion.png, scenes.jsonl, examples/")
    return EXIT_INTERRUPTED if interrupted else EXIT_OK


@dataclass(frozen=True)
class Scoring:
    """What counts: objects this much in view and unhidden; detections matched within `max_distance`."""

    min_in_view: float = 0.97
    min_unoccluded: float = 0.5
    max_distance: float = 0.08

    def counts(self, obj) -> bool:
        return obj.in_view >= self.min_in_view and obj.unoccluded >= self.min_unoccluded


def _owner(view, det, min_share: float = 0.3) -> int | None:
    """The object (index) whose labelled pixels cover most of a detection's mask, if they cover enough."""
    if det.mask is None:
        return None
    x, y, _, _ = det.bbox
    lab = view.labels[y : y + det.mask.shape[0], x : x + det.mask.shape[1]]
    m = det.mask[: lab.shape[0], : lab.shape[1]]
    ids = lab[m]
    ids = ids[ids >= 0]
    if ids.size == 0:
        return None
    best = np.bincount(ids).argmax()
    return int(best) if np.count_nonzero(ids == best) >= min_share * max(int(np.count_nonzero(m)), 1) else None


def score_scene(cm, view, found: list, scoring: Scoring, excluded: dict, ms: float = 0.0) -> Outcome:
    """Match one scene's detections to its objects (C's `match_detections`: same colour, nearest in XY) and add
    the counted objects to the matrix. An unmatched detection lying mostly on an object that does not count
    (cut by the image border, hidden) is ignored; any other unmatched detection is spurious."""
    from skills.perception import match_detections

    truth = truth_objects(view)
    m = match_detections(found, truth, scoring.max_distance)
    by_truth = {j: i for i, j in m.pairs}
    counted = [scoring.counts(o) for o in view.objects]
    objects, errors = [], 0
    for j, o in enumerate(view.objects):
        if not counted[j]:
            key = "partly_out_of_view" if o.in_view < scoring.min_in_view else "occluded"
            excluded["out_of_view" if o.pixels == 0 else key] += 1
        rec = {**o.to_dict(), "counted": counted[j]}
        i = by_truth.get(j)
        if i is not None:
            d = found[i]
            rec["detected_as"] = d.object_class
            rec["confidence"] = round(float(d.confidence), 3)
            rec["distance"] = round(float(np.hypot(*(np.asarray(d.centroid[:2]) - np.asarray(o.position[:2])))), 4)
        else:
            rec["detected_as"] = "missed"
        if counted[j]:
            cm.add(o.object_class, rec["detected_as"])
            errors += rec["detected_as"] != o.object_class
        objects.append(rec)
    spurious, ignored = [], 0
    for i in m.spurious:
        d = found[i]
        owner = _owner(view, d)
        if owner is not None and not counted[owner]:
            ignored += 1
            continue
        cm.add("spurious", d.object_class)
        spurious.append(
            {
                "class": d.object_class,
                "colour": d.colour,
                "centroid": [round(float(v), 3) for v in d.centroid],
                "pixel_area": int(d.pixel_area),
                "confidence": round(float(d.confidence), 3),
                "on": None if owner is None else view.objects[owner].id,
            }
        )
    excluded["ignored_detections"] = excluded.get("ignored_detections", 0) + ignored
    return Outcome(view.seed, objects, spurious, errors + len(spurious), ms)


def _scene_record(view, outcome: Outcome) -> dict:
    return {
        "seed": outcome.seed,
        "lighting": view.lighting,
        "objects": outcome.objects,
        "spurious": outcome.spurious,
        "perception_ms": round(outcome.ms, 2),
    }


def _ms_stats(values: list[float]) -> dict:
    if not values:
        return {}
    a = np.asarray(values)
    return {
        "median": round(float(np.median(a)), 2),
        "mean": round(float(a.mean()), 2),
        "p95": round(float(np.percentile(a, 95)), 2),
        "clock": "thread CPU time",
    }


def _running(cm) -> str:
    acc = cm.accuracy()
    cells = " ".join(f"{c} {'–' if v is None else f'{100 * v:.1f}'}" for c, v in acc.items())
    missed = sum(cm.counts[c]["missed"] for c in cm.classes)
    spurious = sum(cm.counts["spurious"].values())
    return f"{cells} | missed {missed} spurious {spurious}"


def save_results(out: Path, cm, meta: dict) -> None:
    """confusion.json (C's document + paper + metadata), confusion.csv and confusion.png."""
    from skills.perception import PAPER_CONFUSION

    paths = cm.save(out)
    doc = cm.to_json()
    doc["paper"] = {"percent": PAPER_CONFUSION, "tests": 1500}
    doc["target_percent"] = TARGET_PERCENT
    doc["metadata"] = meta
    tmp = paths["json"].with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=2) + "\n")
    tmp.replace(paths["json"])


def print_matrix(cm, meta: dict) -> None:
    """Our matrix in percent (rows actual, columns predicted) beside the paper's, as a table."""
    from rich import box
    from rich.table import Table

    from skills.perception import PAPER_CONFUSION

    pct = cm.percent()
    cols = [*cm.classes, "missed"]
    t = Table(
        title=f"perception-eval: {meta['robot']} on {meta['scenario']}, {meta['scenes']} scenes, model "
        f"{meta['model']}, view {meta.get('view', '?')}\n"
        "% of each actual class (rows) by predicted class (columns); the paper: 1500 real tests",
        box=box.SIMPLE_HEAD,
    )
    t.add_column("actual", style="bold", no_wrap=True)
    t.add_column("n", justify="right", no_wrap=True)
    for c in cols:
        t.add_column(c, justify="right", no_wrap=True)
    t.add_column("paper " + " ".join(c[:3] for c in cm.classes), justify="right", style="dim", no_wrap=True)
    for r in cm.classes:
        n = sum(cm.counts[r].values())
        cells = []
        for c in cols:
            v = pct[r][c]
            style = ("green" if v >= TARGET_PERCENT else "red") if c == r and n else ""
            cells.append(f"[{style}]{v:.1f}[/]" if style else (f"{v:.1f}" if v else "·"))
        paper = PAPER_CONFUSION[r]
        t.add_row(r, str(n), *cells, " ".join(f"{paper[c]:>3d}" for c in cm.classes))
    sp = cm.counts["spurious"]
    t.add_row("spurious", str(sum(sp.values())), *[str(sp[c]) if sp[c] else "·" for c in cols], "(count)")
    from rich.console import Console

    wide = Console(highlight=False, width=max(console.width, 100), force_terminal=console.is_terminal)
    wide.print(t)
    ms = meta.get("perception_ms") or {}
    if ms:
        console.print(
            f"perception per frame: median {ms['median']} ms, p95 {ms['p95']} ms ({ms['clock']}); "
            f"{meta['scenes']} scenes in {meta['wall_time_s']} s; not counted: "
            + ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in meta["excluded_objects"].items())
        )


def save_example(path: Path, perception, view, found: list, outcome: Outcome) -> None:
    """The annotated frame with a banner naming the truth and every error."""
    import cv2

    img = perception.annotate(view.frame, found)
    lines = [
        f"seed {outcome.seed}: "
        + ", ".join(
            f"{o['colour']} {o['class']}->{o['detected_as']}" + ("" if o["counted"] else " (not counted)")
            for o in outcome.objects
            if o["pixels"] > 0
        )
    ]
    if outcome.spurious:
        lines.append("spurious: " + ", ".join(f"{s['colour']} {s['class']}" for s in outcome.spurious))
    banner = np.full((16 * len(lines) + 6, img.shape[1], 3), 30, dtype=np.uint8)
    for k, text in enumerate(lines):
        cv2.putText(
            banner, text[:110], (4, 15 + 16 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (240, 240, 240), 1, cv2.LINE_AA
        )
    cv2.imwrite(str(path), cv2.cvtColor(np.concatenate([img, banner], axis=0), cv2.COLOR_RGB2BGR))


# --------------------------------------------------------------------------------------------------------------
# progress


class _progress:
    """A rich progress bar on a terminal (with a live status text); a line every 10 % elsewhere."""

    def __init__(self, title: str, total: int, quiet: bool = False) -> None:
        self.title, self.total = title, max(int(total), 1)
        self.quiet = quiet
        self._bar = None
        self._task = None
        self._next = 0.1
        self._t0 = time.perf_counter()

    def __enter__(self):
        if err_console.is_terminal and not self.quiet:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                SpinnerColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                SpinnerColumn(),
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("eta"),
                TimeRemainingColumn(),
                TextColumn("{task.fields[status]}"),
                console=err_console,
                refresh_per_second=4,
            )
            self._bar.__enter__()
            self._task = self._bar.add_task(self.title, total=self.total, status="")
        return self

    def __call__(self, done: int, status: str = "") -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=min(done, self.total), status=status)
        elif not self.quiet and (done / self.total >= self._next or done == self.total):
            self._next = math.floor(done / self.total * 10 + 1) / 10
            el = time.perf_counter() - self._t0
            err_console.print(f"{self.title}: {done}/{self.total} ({el:.0f} s) {status}")

    def __exit__(self, *exc: Any) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
