"""`dishwasher run TREE`: one trial, and `run_trial`, the function the evaluator and the pytest plugin call.

This is the composition root: it imports the project's skills, builds the world (`world.build_world`), hands
the skills a `SkillContext` (body, clock, robot model, arena map, artifact store, seeded rng) and runs the
tree in sim time. The referee is used here only, after the run, for the score; skills never see it.

A trial writes into its output folder:

- `result.json` (atomic; also on failure, time-out, error and Ctrl-C),
- `trace.jsonl` (written while the tree runs), `timeline.png`, `tree.txt` (final statuses),
- `artifacts/` (annotated camera frames saved by skills), `report.html`, and `video.mp4` with `--video`.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import time
import traceback
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import py_trees

from executive import display
from executive.artifacts import ArtifactStore
from executive.cli.common import (
    EXIT_INTERRUPTED,
    ROBOTS,
    add_perception_option,
    add_rulebook_options,
    add_tree_options,
    add_world_options,
    console,
    err_console,
    fail,
    is_tty,
    load_all_skills,
    report_tree_error,
    seed_problem,
    signals_as_interrupts,
    tree_options,
    warn,
)
from executive.clock import SimClock
from executive.errors import RunError, TreeError
from executive.loader import build_tree, load_tree
from executive.outdir import holds_run, out_dir_problem, prepare_out_dir
from executive.report import write_report
from executive.results import build_result, fell_short, write_json_atomic, write_text_atomic
from executive.runner import (
    DEFAULT_CONTROL_RATE,
    DEFAULT_TIME_LIMIT,
    EXIT_CODES,
    Outcome,
    Runner,
    interrupt_exit_code,
    interrupt_reason,
    signal_of,
)
from executive.skill import SkillContext, acting_skill
from executive.source import file_problem
from executive.trace import Tracer, read_trace, timeline_png

DETECTIONS_KEY = "/perception/objects"
LEFT_ARENA_KEY = "/task/left_arena"
STRATEGY_KEY = "/task/strategy"
TARGET_KEY = "/task/target"
VIDEO_FPS = 5.0


class TrialInputError(Exception):
    """Bad input to a trial that is not in the tree file: an unknown robot, a bad scenario or fault file."""


# --- helpers that watch the run (composition root only) ---------------------------------------------------


class _DetectionLog:
    """What perception called each real object: detections on the blackboard matched to the referee's truth.

    Each time the detections key is written, every detection is matched to the nearest ground-truth object
    within `radius` metres (in the map plane). A detection is either a map-frame record (a dict with `class`
    and `centroid`, as `perceive_table` writes) or an `ObjectInfo` (centroid in the robot frame, moved into
    the map with the odometry). The class most often given to an object is its `detected_as`; every call is
    kept as an (actual, predicted) pair for the evaluator's confusion matrix (actual None: nothing is there).
    """

    def __init__(self, world: Any, key: str = DETECTIONS_KEY, radius: float = 0.08, max_pairs: int = 5000):
        self.world = world
        self.key = key
        self.radius = radius
        self.max_pairs = max_pairs
        self.votes: dict[str, Counter] = {}
        self.pairs: list[dict] = []
        self._last: Any = None
        self.problem = ""

    def _detection(self, det: Any, pose: Any) -> tuple[str, Any] | None:
        if isinstance(det, dict):
            cls, xyz = det.get("class"), det.get("centroid")
            return (str(cls), xyz) if cls is not None and xyz is not None else None
        cls, centroid = getattr(det, "object_class", None), getattr(det, "centroid", None)
        if cls is None or centroid is None:
            return None
        return str(cls), pose.transform_point(centroid)

    def __call__(self, tick: int, t: float) -> None:
        value = py_trees.blackboard.Blackboard.storage.get(self.key)
        if value is None or value is self._last or self.problem:
            return
        self._last = value
        try:
            truth = self.world.referee.ground_truth()
            pose = self.world.body.odometry()
            for det in list(value):
                got = self._detection(det, pose)
                if got is None:
                    continue
                cls, p = got
                best, best_d, actual = None, self.radius, None
                for obj in truth:
                    xyz = obj["pose"]["xyz"]
                    d = math.hypot(float(xyz[0]) - float(p[0]), float(xyz[1]) - float(p[1]))
                    if d <= best_d:
                        best, best_d, actual = str(obj["id"]), d, obj.get("class")
                if best is not None:
                    self.votes.setdefault(best, Counter())[cls] += 1
                if len(self.pairs) < self.max_pairs:
                    self.pairs.append({"t": round(t, 3), "object": best, "actual": actual, "predicted": cls})
        except Exception as exc:  # watching must never break the run
            self.problem = f"detections could not be matched to objects: {type(exc).__name__}: {exc}"

    def detected_as(self) -> dict[str, str]:
        return {oid: c.most_common(1)[0][0] for oid, c in self.votes.items() if c}


class _Video:
    """Observer frames at VIDEO_FPS of sim time, written while running (MP4 through OpenCV, else GIF)."""

    def __init__(self, world: Any, path: Path, control_rate: float, size: tuple[int, int] = (480, 360)):
        self.world = world
        self.size = size
        self.every = max(1, round(control_rate / VIDEO_FPS))
        self.path = path
        self.writer: Any = None
        self.gif_frames: list = []
        self.problem = ""

    def __call__(self, tick: int, t: float) -> None:
        if self.problem or (tick - 1) % self.every:
            return
        try:
            frame = self.world.observer_image(width=self.size[0], height=self.size[1])
            self._write(frame)
        except Exception as exc:
            self.problem = f"video stopped: {type(exc).__name__}: {exc}"

    def _write(self, rgb: Any) -> None:
        import numpy as np

        rgb = np.ascontiguousarray(np.asarray(rgb)[..., :3], dtype=np.uint8)
        if self.writer is None and not self.gif_frames:
            try:
                import cv2

                w = cv2.VideoWriter(
                    str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), VIDEO_FPS, (rgb.shape[1], rgb.shape[0])
                )
                if w.isOpened():
                    self.writer = w
            except Exception:
                self.writer = None
            if self.writer is None:
                self.path = self.path.with_suffix(".gif")
        if self.writer is not None:
            import cv2

            self.writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        elif len(self.gif_frames) < 1500:
            self.gif_frames.append(rgb)

    def close(self) -> Path | None:
        if self.writer is not None:
            self.writer.release()
            return self.path
        if self.gif_frames:
            import imageio.v3 as iio

            iio.imwrite(self.path, self.gif_frames, duration=1000.0 / VIDEO_FPS, loop=0)
            return self.path
        return None


class _Progress:
    """A rich progress line: sim time against the limit, ticks, wall time."""

    def __init__(self, time_limit: float, label: str):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            TextColumn("{task.fields[sim]} / {task.total:.0f} s sim"),
            TextColumn("tick {task.fields[ticks]}"),
            TimeElapsedColumn(),
            console=err_console,
            transient=True,
        )
        self.task = self.progress.add_task(label, total=time_limit, sim="0.0", ticks=0)
        self.progress.start()

    def __call__(self, tick: int, t: float) -> None:
        if tick % 10 == 0:
            self.progress.update(self.task, completed=t, sim=f"{t:.1f}", ticks=tick)

    def close(self) -> None:
        self.progress.stop()


class _StrategyWatch:
    """Passes the strategy on the blackboard to the referee whenever the tree writes a new one."""

    def __init__(self, referee: Any, declared: str) -> None:
        self.referee = referee
        self.seen: Any = declared
        self.problem = ""

    def __call__(self, tick: int, t: float) -> None:
        value = py_trees.blackboard.Blackboard.storage.get(STRATEGY_KEY)
        if value is None or value == self.seen or self.problem:
            return
        self.seen = value
        try:
            self.referee.declare_strategy(str(value))
        except ValueError as exc:
            self.problem = f"{STRATEGY_KEY}: {exc}"


class _Doing:
    """Tells the referee what the tree is doing (the running skills, and the target they are for), so that what
    happens to an object can be told with its cause: "knocked off the table by the forearm while Reach (reach)
    for the blue cutlery"."""

    def __init__(self, referee: Any, root: Any) -> None:
        from executive.runner import preorder

        self.referee = referee
        self.leaves = [b for b in preorder(root) if not b.children]

    def __call__(self, tick: int, t: float) -> None:
        running = [b for b in self.leaves if b.status == py_trees.common.Status.RUNNING]
        doing = ", ".join(f"{b.name} ({getattr(b, 'skill_name', '') or type(b).__name__})" for b in running)
        target = py_trees.blackboard.Blackboard.storage.get(TARGET_KEY)
        if doing and isinstance(target, dict) and target.get("class"):
            doing += f" for the {target.get('colour') or ''} {target['class']}".replace("  ", " ")
        self.referee.doing = doing


class _Moments:
    """Saves an observer picture when the hand lets an object go (or loses it) and when the robot knocks one off
    the table, for the report's account of what was not placed."""

    EVENTS = {"released": "let go", "lost": "lost from the hand", "slipped": "slipped (fault)"}

    def __init__(self, world: Any, artifacts: ArtifactStore) -> None:
        self.world = world
        self.artifacts = artifacts
        self.seen_log = 0
        self.seen_events = 0
        self.problem = ""

    def __call__(self, tick: int, t: float) -> None:
        if self.problem:
            return
        log = getattr(self.world.body, "grasp_log", [])
        events = getattr(self.world.referee, "events", [])
        captions = [
            f"{self._name(e.get('object'))} {self.EVENTS[e['event']]}" + (f" by {e['by']}" if e.get("by") else "")
            for e in log[self.seen_log :]
            if e.get("event") in self.EVENTS
        ]
        captions += [f"{e['object']}: {e['what']}" for e in events[self.seen_events :]]
        self.seen_log, self.seen_events = len(log), len(events)
        for caption in captions:
            try:
                self.artifacts.save_image("moment", self.world.observer_image(480, 360), caption)
            except Exception as exc:  # watching must never break the run
                self.problem = f"moment pictures stopped: {type(exc).__name__}: {exc}"

    def _name(self, body_id: Any) -> str:
        return next((o.id for o in self.world.objects if o.body_id == body_id), "an object")


def _chain(*hooks: Callable[[int, float], None] | None) -> Callable[[int, float], None] | None:
    active = [h for h in hooks if h is not None]
    if not active:
        return None
    if len(active) == 1:
        return active[0]

    def call(tick: int, t: float) -> None:
        for h in active:
            h(tick, t)

    return call


def _left_arena(world: Any) -> bool:
    """Whether the robot ended outside: a skill said so on the blackboard, or its odometry is at the exit."""
    flag = py_trees.blackboard.Blackboard.storage.get(LEFT_ARENA_KEY)
    if flag is not None:
        return bool(flag)
    try:
        exit_pose = world.arena.places.get("exit")
        pose = world.body.odometry()
        return exit_pose is not None and math.hypot(pose.x - exit_pose.x, pose.y - exit_pose.y) < 0.6
    except Exception:
        return False


def _rulebook(source: Any) -> Any:
    """The rulebook of a year or file (None: 2018); a bad one is a `TrialInputError`."""
    from world.rulebook import RulebookError, load_rulebook

    if source is not None and not str(source).isdigit() and file_problem(source):
        raise TrialInputError(f"{source}: rulebook file: {file_problem(source)} (or give a year)")
    try:
        return load_rulebook(source)
    except RulebookError as exc:
        raise TrialInputError(str(exc)) from exc


def _strategy(declared: str | None, world: Any) -> str:
    """The trial's strategy: the tree's `strategy:`, else (or for `profile`) the robot profile's, else direct."""
    if declared in ("direct", "tray"):
        return declared
    profile = getattr(getattr(world, "robot", None), "profile", None)
    return str(getattr(profile, "strategy", None) or "direct")


def _build_world(world_factory: Callable | None, **kwargs: Any) -> Any:
    if world_factory is not None:
        return world_factory(**kwargs)
    try:
        import world as world_pkg
    except ImportError as exc:
        raise RuntimeError(f"the `world` package cannot be imported: {exc}") from exc
    bad_input: tuple = ()
    for mod, name in (("world", "ScenarioError"), ("robots", "RobotError")):
        with contextlib.suppress(ImportError, AttributeError):
            bad_input += (getattr(__import__(mod), name),)
    try:
        return world_pkg.build_world(**kwargs)
    except bad_input as exc:  # type: ignore[misc]
        raise TrialInputError(str(exc)) from exc
    except FileNotFoundError as exc:
        raise TrialInputError(f"{exc.filename or exc}: file not found") from exc


# --- the trial ----------------------------------------------------------------------------------------------


def run_trial(
    tree_path: str | os.PathLike,
    robot: str = "hsr",
    scenario: str | os.PathLike | None = None,
    seed: int = 0,
    out_dir: str | os.PathLike = "runs/latest",
    *,
    faults: str | os.PathLike | None = None,
    control_rate: float | None = None,
    time_limit: float | None = None,
    rulebook: int | str | None = None,
    video: bool = False,
    gui: bool = False,
    realtime: bool | None = None,
    progress: bool = False,
    world_factory: Callable[..., Any] | None = None,
    load_project_skills: bool = True,
    report: bool | str = True,
    search_path: Any = None,
    local_imports: bool | None = None,
    perception_model: str | None = None,
) -> dict:
    """Run one trial of `tree_path` and write its files into `out_dir`; returns the result dict (result.json).

    `result["status"]` is success | failure | timeout | interrupted | error (`exit_code_for` maps it to the
    CLI's exit code). A Ctrl-C during the run halts the tree and returns a result with status `interrupted`.
    Bad input raises: `TreeError` (the tree file, with every diagnostic) or `TrialInputError` (robot,
    scenario, faults). `world_factory` replaces `world.build_world` (same keyword arguments: scenario, robot,
    seed, faults, gui), e.g. with a fake world in tests; `load_project_skills=False` skips importing the
    `skills` package (the tree's `imports:` and the plugins still load). `report`: write tree.txt, timeline.png
    and report.html (True), not (False), or only for a trial that fell short ("failed", `results.fell_short`).
    `rulebook` is a year or a rulebook file (None: the scenario's `rulebook:`, else 2018); `time_limit` None
    takes the rulebook's. A major collision stops the trial (status `stopped`), as the referees do.
    `search_path` and `local_imports` go to `load_tree`. Nothing is written before the inputs are checked; an
    `out_dir` holding an earlier run has that run's files moved into `previous_run/` first.
    `perception_model` (a model name, a file, or `auto`: trained for the scenario, `executive.cli.perception`)
    replaces the robot profile's for every skill whose tree node names none.
    """
    if seed_problem(seed):
        raise TrialInputError(seed_problem(seed))
    if out_dir_problem(out_dir):
        raise TrialInputError(out_dir_problem(out_dir))
    if robot not in ROBOTS and world_factory is None:
        raise TrialInputError(f"unknown robot {robot!r}: choose one of {', '.join(ROBOTS)}")
    book = _rulebook(rulebook) if rulebook is not None else None
    if time_limit is not None and not time_limit > 0:
        raise TrialInputError(f"time limit {time_limit}: give a positive number of seconds")
    if report not in (True, False, "failed"):
        raise TrialInputError(f"report={report!r}: give True, False or 'failed'")
    if control_rate is not None and not control_rate > 0:
        raise TrialInputError(f"control rate {control_rate}: give a positive number of ticks per second")
    for label, path in (("scenario", scenario), ("faults", faults)):
        problem = file_problem(path) if path is not None else ""
        if problem:
            raise TrialInputError(f"{path}: {label} file: {problem}")
    model = None
    if perception_model is not None:
        from executive.cli.perception import InputError, resolve_model

        try:
            model, _ = resolve_model(perception_model, scenario, robot, seeds=[int(seed)])
        except InputError as exc:
            raise TrialInputError(str(exc)) from exc
    wall0 = time.perf_counter()
    out = Path(out_dir)
    problems = load_all_skills() if load_project_skills else []
    spec = load_tree(tree_path, search_path=search_path, local_imports=local_imports)  # TreeError: bad input
    if spec.inputs:
        raise TrialInputError(
            f"{spec.path}: the tree declares `inputs:` ({', '.join(spec.inputs)}), keys that only a tree "
            "including it can write; run the main tree instead"
        )
    py_trees.blackboard.Blackboard.clear()
    built = build_tree(spec)
    rate = float(control_rate or spec.control_rate or DEFAULT_CONTROL_RATE)
    files = {
        "result": "result.json",
        "trace": "trace.jsonl",
        "timeline": "timeline.png",
        "tree": "tree.txt",
        "report": "report.html",
        "artifacts": "artifacts/",
    }
    base = {
        "tree": str(tree_path),
        "tree_name": spec.name,
        "robot": robot,
        "scenario": str(scenario) if scenario is not None else None,
        "seed": int(seed),
    }
    extra: dict[str, Any] = {
        "control_rate_hz": rate,
        "time_limit_s": float(time_limit or (book.time_limit if book is not None else DEFAULT_TIME_LIMIT)),
        "faults_file": str(faults) if faults is not None else None,
        "warnings": list(problems),
    }
    world = None
    outcome: Outcome | None = None
    referee: dict | None = None
    watchers: list[Any] = []
    tracer: Tracer | None = None
    artifacts: ArtifactStore | None = None
    try:
        world = _build_world(
            world_factory,
            scenario=str(scenario) if scenario is not None else None,
            robot=robot,
            seed=int(seed),
            faults=str(faults) if faults is not None else None,
            gui=gui,
        )
        if book is None:
            book = _rulebook(getattr(getattr(world, "scenario", None), "rulebook", None))
        limit = float(time_limit or book.time_limit)
        extra.update(time_limit_s=limit, rulebook=book.year)
        strategy = _strategy(spec.strategy, world)
        py_trees.blackboard.Blackboard.storage[STRATEGY_KEY] = strategy
        referee_live = getattr(world, "referee", None)
        if referee_live is not None:
            referee_live.declare_strategy(strategy)
        if hasattr(world.body, "acting"):
            world.body.acting = acting_skill  # the referee learns which skill let go of an object
        clock = SimClock(start=float(getattr(world, "time", 0.0) or 0.0))
        prepare_out_dir(out)
        artifacts = ArtifactStore(out / "artifacts", clock=clock)
        import numpy as np

        context = SkillContext(
            body=world.body,
            clock=clock,
            robot=getattr(world, "robot", None),
            arena=getattr(world, "arena", None),
            artifacts=artifacts,
            rng=np.random.default_rng(int(seed)),
        )
        if model is not None:
            from skills.perceive import MODEL_KEY

            context.shared[MODEL_KEY] = model
        tracer = Tracer(out / files["trace"], meta={"robot": robot, "seed": int(seed), "scenario": base["scenario"]})
        detections = _DetectionLog(world) if hasattr(world, "referee") else None
        vid = _Video(world, out / "video.mp4", rate) if video else None
        bar = _Progress(limit, f"{spec.name} on {robot}") if progress and is_tty() else None
        declared = _StrategyWatch(referee_live, strategy) if referee_live is not None else None
        doing = _Doing(referee_live, built.root) if hasattr(referee_live, "doing") else None
        moments = _Moments(world, artifacts) if report is not False and hasattr(world, "observer_image") else None
        watchers = [w for w in (detections, vid, bar, declared, doing, moments) if w is not None]
        runner = Runner(
            built,
            context,
            control_rate=rate,
            time_limit=limit,
            world_step=world.step,
            tracer=tracer,
            on_tick=_chain(*watchers),
            stop_when=referee_live.stop_reason if referee_live is not None else None,
            realtime=gui if realtime is None else realtime,
        )
        try:
            runner.setup()
        except RunError as exc:
            outcome = Outcome(
                status="error",
                sim_time=0.0,
                wall_time=0.0,
                ticks=0,
                reason=f"setup failed: {exc}",
                error="".join(traceback.format_exception(exc)),
                error_node=exc.node,
                error_type=type(exc.__cause__ or exc).__name__,
                error_message=str(exc),
            )
        if outcome is None:
            outcome = runner.run()
        perceive = sys.modules.get("skills.perceive")  # loaded when a skill looked at the table
        if perceive is not None:
            extra["warnings"] += perceive.unknown_colour_warnings(context.shared, model)
        if bar is not None:
            bar.close()
        if vid is not None:
            path = vid.close()
            if path is not None:
                files["video"] = path.name
            if vid.problem:
                extra["warnings"].append(vid.problem)
        for watcher in (detections, declared, moments):
            if watcher is not None and watcher.problem:
                extra["warnings"].append(watcher.problem)
        try:
            referee = world.referee.report(left_arena=_left_arena(world), rulebook=book)
        except Exception as exc:
            extra["warnings"].append(f"the referee's report failed: {type(exc).__name__}: {exc}")
        if isinstance(referee, dict) and "faults" in referee:
            extra["faults"] = referee["faults"]  # injected faults and whether the tree noticed / recovered
        if detections is not None:
            extra["detected"] = detections.detected_as()
            extra["perception"] = detections.pairs
    except KeyboardInterrupt as exc:
        outcome = outcome or Outcome(
            status="interrupted",
            sim_time=0.0,
            wall_time=0.0,
            ticks=0,
            reason=f"{interrupt_reason(signal_of(exc))} before the tree ran",
            signal=signal_of(exc),
        )
        if outcome.status != "interrupted":
            outcome.reason += " (then interrupted while finishing)"
    except TrialInputError:
        raise
    except Exception as exc:  # the world (or a watcher) crashed: still record the trial, as an error
        where = "building the world" if world is None else "the trial"
        outcome = outcome or Outcome(
            status="error",
            sim_time=0.0,
            wall_time=0.0,
            ticks=0,
            reason=f"{where} raised {type(exc).__name__}: {exc}",
            error="".join(traceback.format_exception(exc)),
            error_type=type(exc).__name__,
            error_message=str(exc),
        )
        if outcome.status != "error":
            extra["warnings"].append(f"after the run: {type(exc).__name__}: {exc}")
    finally:
        for w in watchers:
            if isinstance(w, _Progress):
                with contextlib.suppress(Exception):
                    w.close()
        if tracer is not None:
            tracer.close()
        if world is not None:
            with contextlib.suppress(Exception):
                world.close()
    assert outcome is not None
    if artifacts is None:  # the world never came up: the folder still holds only this run's result
        prepare_out_dir(out)
    if outcome.signal:
        extra["signal"] = outcome.signal
    detected = extra.pop("detected", None)
    result = build_result(
        **base,
        status=outcome.status,
        sim_time=outcome.sim_time,
        wall_time=time.perf_counter() - wall0,
        referee_report=referee,
        detected=detected,
        ticks=outcome.ticks,
        reason=outcome.reason,
        **extra,
        files=files,
    )
    if outcome.status == "error":
        result["error"] = {
            "type": outcome.error_type,
            "message": outcome.error_message or outcome.reason,
            "node": outcome.error_node,
            "traceback": outcome.error,
        }
    with_report = report is True or (report == "failed" and fell_short(result))
    if not with_report:
        for key in ("tree", "timeline", "report"):
            files.pop(key)
    write_json_atomic(out / files["result"], result)
    if with_report:
        _write_extras(result, built, outcome, out, files, artifacts)
    return result


def _write_extras(result: dict, built: Any, outcome: Outcome, out: Path, files: dict, artifacts: Any) -> None:
    """tree.txt, timeline.png and report.html; a failure here is noted in result.json, never fatal."""
    problems = []
    statuses = outcome.final_statuses or None
    tree_root = display.from_built(built, statuses)
    try:
        write_text_atomic(out / files["tree"], display.render_text(tree_root) + "\n")
    except OSError as exc:
        problems.append(f"tree.txt: {exc}")
    timeline = out / files["timeline"]
    try:
        if (out / files["trace"]).is_file():
            timeline_png(read_trace(out / files["trace"]), timeline)
    except Exception as exc:
        problems.append(f"timeline.png: {type(exc).__name__}: {exc}")
    try:
        write_report(
            result,
            out,
            tree_html=display.render_html(tree_root),
            timeline=timeline,
            artifacts_dir=out / "artifacts",
            video=(out / files["video"]) if "video" in files else None,
        )
    except Exception as exc:
        problems.append(f"report.html: {type(exc).__name__}: {exc}")
    if problems:
        result.setdefault("warnings", []).extend(problems)
        write_json_atomic(out / files["result"], result)


def exit_code_for(result: dict) -> int:
    """The CLI exit code of a trial result: 0 success, 1 failure/timeout/error, 128 + the signal interrupted
    (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP)."""
    if result.get("status") == "interrupted":
        return interrupt_exit_code(result.get("signal"))
    return EXIT_CODES.get(str(result.get("status", "")), 1)


# --- the command --------------------------------------------------------------------------------------------


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a tree against the simulated world and write result.json and report.html",
        description="Tick TREE in sim time against the pybullet world; write result.json, trace.jsonl, "
        "timeline.png, report.html into --out. Exit 0 success, 1 failed or timed out, 2 bad input, "
        "130 interrupted.",
    )
    p.add_argument("tree", metavar="TREE", help="tree YAML file")
    add_world_options(p)
    p.add_argument("--faults", metavar="FILE", default=None, help="fault-injection file for the world")
    p.add_argument(
        "--control-rate",
        type=float,
        metavar="HZ",
        default=None,
        help=f"ticks per sim second (default: the tree's control_rate, else {DEFAULT_CONTROL_RATE:g})",
    )
    add_rulebook_options(p)
    p.add_argument("--video", action="store_true", help="record an observer video (video.mp4)")
    p.add_argument("--gui", action="store_true", help="show the pybullet GUI and run in real time")
    p.add_argument("--no-report", action="store_true", help="skip report.html and timeline.png")
    add_perception_option(p)
    add_tree_options(p)
    p.set_defaults(func=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    # Command-line values first, before anything is loaded, built or written: one line and exit 2.
    problem = seed_problem(args.seed) or out_dir_problem(args.out)
    if problem:
        return fail(problem)
    if holds_run(args.out):
        warn(f"{args.out} holds an earlier run: its files move to {Path(args.out) / 'previous_run'}/")
    try:
        with signals_as_interrupts():  # SIGTERM and SIGHUP halt the tree as Ctrl-C does (main() does it too)
            result = run_trial(
                args.tree,
                args.robot,
                args.scenario,
                args.seed,
                args.out,
                faults=args.faults,
                control_rate=args.control_rate,
                time_limit=args.time_limit,
                rulebook=args.rulebook,
                video=args.video,
                gui=args.gui,
                progress=True,
                report=not args.no_report,
                perception_model=args.perception_model,
                **tree_options(args),
            )
    except TreeError as exc:
        return report_tree_error(exc, load_all_skills())
    except TrialInputError as exc:
        return fail(str(exc))
    for w in result.get("warnings", []):
        warn(w)
    status = result["status"]
    style = {"success": "bold green", "interrupted": "yellow"}.get(status, "bold red")
    score, out = result["score"], result["outcome"]
    console.print(f"[{style}]{status}[/]: {result.get('reason', '')}")
    console.print(
        f"{out['placed']} of {out['total']} placed, score {score['total']} of {score['max']} "
        f"({score.get('rulebook')} sheet, {score.get('strategy') or 'no'} strategy), sim {result['sim_time_s']:.1f} s, "
        f"wall {result['wall_time_s']:.1f} s, {result.get('ticks', 0)} ticks"
    )
    console.print(
        f"wrote {Path(args.out) / 'result.json'}" + ("" if args.no_report else f" and {Path(args.out) / 'report.html'}")
    )
    if status == "error" and isinstance(result.get("error"), dict):
        err_console.print(str(result["error"].get("traceback", "")).rstrip())
    return exit_code_for(result)


__all__ = ["TrialInputError", "exit_code_for", "run_trial", "EXIT_INTERRUPTED"]
