"""Benchmark: our perception pipeline against a straightforward OpenCV pipeline, same frames, same run.

Three sets of frames: a seeded synthetic 640x480 RGB-D scene with 8 objects (tests/perception/synthetic.py, the
shipped `synthetic` model), and frames rendered by the world's sensor from where the challenge tree first looks
along the table (HSR, `perception-eval --view look`): the 2018 scenario with the shipped `pgdc2018` model, and
`world/scenarios/hard.yaml` (8 objects, two see-through, a white table, dim warm light) with a model trained for
it from 4 scenes (`--perception-model auto`, cached). The targets: <= 5 ms median per frame on the 2018
frames, <= 6 ms on the hard ones. The
straightforward pipeline follows reference baselines section 3: colour conversions (3x cvtColor) and a
full-frame depth pass; then, per object colour, inRange in HSV, HLS and BGR AND-ed, a 5x5 closing and a 3x3
dilation, findContours, the largest contour's hull, box and min-area rectangle, the filled hull AND the colour
mask, deprojection of those pixels into the base frame and a 3x3 PCA (eigh). Ours is `Perception.detect`,
which does more (table plane, white balance, classification, the full object message).

Both run on one core (cv2.setNumThreads(1)), interleaved, after a warm-up; the figures are medians of the
per-frame wall time and of the thread CPU time (the latter is less disturbed by other load on the machine).

    .venv/bin/python -m bench.perception [--repeats 200] [--frames 20] [--out bench/results/perception.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

from skills.perception import Perception, PerceptionModel
from tests.perception.synthetic import render_scene

SEED = 4242
MODEL = "synthetic"
BASELINE_NAIVE_MS = 19.0  # reference baselines section 3: the naive pipeline on an idle machine
ROOT = Path(__file__).resolve().parent


class NaivePipeline:
    """The straightforward per-colour OpenCV pipeline of the baselines (no LUT, no ROI, full resolution)."""

    def __init__(self, model: PerceptionModel):
        self.colours = []
        for entry in model.colours.colours:
            if entry.mode:
                continue
            self.colours.append(
                (
                    entry.name,
                    entry.ranges["hsv"],
                    entry.ranges["hls"],
                    entry.ranges["rgb"][::-1],  # BGR channel order
                )
            )
        self.close = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
        self.dilate = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))

    @staticmethod
    def _in_range(img: np.ndarray, r: np.ndarray, hue: bool) -> np.ndarray:
        lo, hi = r[:, 0].astype(np.uint8), r[:, 1].astype(np.uint8)
        if hue and lo[0] > hi[0]:  # a wrapping hue range needs two inRange calls
            a = cv2.inRange(img, np.array([lo[0], lo[1], lo[2]], np.uint8), np.array([179, hi[1], hi[2]], np.uint8))
            b = cv2.inRange(img, np.array([0, lo[1], lo[2]], np.uint8), np.array([hi[0], hi[1], hi[2]], np.uint8))
            return cv2.bitwise_or(a, b)
        return cv2.inRange(img, lo, hi)

    def run(self, frame) -> list[dict]:
        bgr = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)
        hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
        hls = cv2.cvtColor(bgr, cv2.COLOR_BGR2HLS)
        depth = np.nan_to_num(frame.depth.astype(np.float32), nan=0.0)
        k = frame.intrinsics
        rot, eye = frame.camera_pose[:3, :3], frame.camera_pose[:3, 3]
        out = []
        for name, r_hsv, r_hls, r_bgr in self.colours:
            mask = cv2.bitwise_and(self._in_range(hsv, r_hsv, True), self._in_range(hls, r_hls, True))
            mask = cv2.bitwise_and(mask, self._in_range(bgr, r_bgr, False))
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self.close)
            mask = cv2.dilate(mask, self.dilate)
            contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
            if not contours:
                continue
            big = max(contours, key=cv2.contourArea)
            hull = cv2.convexHull(big)
            box = cv2.boundingRect(hull)
            rect = cv2.minAreaRect(big)
            filled = np.zeros_like(mask)
            cv2.fillConvexPoly(filled, hull, 255)
            filled = cv2.bitwise_and(filled, mask)
            v, u = np.nonzero(filled)
            z = depth[v, u]
            ok = z > 0
            u, v, z = u[ok], v[ok], z[ok]
            cam = np.stack([(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z], axis=1)
            pts = cam @ rot.T + eye
            if pts.shape[0] < 3:
                continue
            centre = pts.mean(axis=0)
            evals, evecs = np.linalg.eigh(np.cov((pts - centre).T))
            out.append({"colour": name, "box": box, "rect": rect, "centre": centre, "eigenvalues": evals})
        return out


def _timed(fn, frame) -> tuple[float, float]:
    w0, c0 = time.perf_counter(), time.thread_time()
    fn(frame)
    return (time.perf_counter() - w0) * 1e3, (time.thread_time() - c0) * 1e3


def _summary(samples: list[float]) -> dict:
    s = sorted(samples)
    return {
        "median": round(statistics.median(s), 3),
        "p10": round(s[int(0.1 * (len(s) - 1))], 3),
        "p90": round(s[int(0.9 * (len(s) - 1))], 3),
        "n": len(s),
    }


def rendered_frames(scenario: str | None, n: int, first_seed: int = 0):
    """`n` labelled views of `scenario` from the tree's first look (HSR), and the table height."""
    import argparse as _argparse

    from executive.cli.perception import open_sampler

    sampler = open_sampler(
        _argparse.Namespace(scenario=scenario, robot="hsr", view="look", back_off=None, arm_pose="home", look_depth=0.3)
    )
    try:
        return [sampler.scene(first_seed + i).frame for i in range(n)], float(sampler.arena.table_height)
    finally:
        sampler.close()


def _time_set(ours: Perception, naive: NaivePipeline, frames: list, repeats: int) -> tuple[dict, dict]:
    """Per-frame medians (over `repeats` interleaved runs) of both pipelines, then the median over the frames."""
    for f in frames[:3]:
        ours.detect(f)
        naive.run(f)
    ow, oc, nw, nc = [], [], [], []
    for f in frames:
        w1, c1, w2, c2 = [], [], [], []
        for _ in range(repeats):
            w, c = _timed(ours.detect, f)
            w1.append(w)
            c1.append(c)
            w, c = _timed(naive.run, f)
            w2.append(w)
            c2.append(c)
        ow.append(statistics.median(w1))
        oc.append(statistics.median(c1))
        nw.append(statistics.median(w2))
        nc.append(statistics.median(c2))
    return {"wall_ms": _summary(ow), "cpu_ms": _summary(oc)}, {"wall_ms": _summary(nw), "cpu_ms": _summary(nc)}


def rendered(name: str, scenario: str | None, model, n: int, repeats: int, target: float) -> dict:
    """The figures on `n` rendered frames of `scenario` (a model, a name or a path)."""
    frames, table_h = rendered_frames(scenario, n)
    m = model if isinstance(model, PerceptionModel) else PerceptionModel.load(model)
    ours, naive = _time_set(Perception(m, table_height=table_h), NaivePipeline(m), frames, repeats)
    return {
        "frames": {"source": f"{name}: {n} scenes from the tree's first look (HSR)", "count": n},
        "model": str(model),
        "ours": ours,
        "naive": naive,
        "ratio_cpu": round(ours["cpu_ms"]["median"] and naive["cpu_ms"]["median"] / ours["cpu_ms"]["median"], 2),
        "target_ms": target,
    }


def main(argv: list[str] | None = None, quick: bool = False) -> dict:
    """Run the benchmark, print the figures beside the baseline's and write the JSON result.

    Called by `python -m bench` with `quick` (its own command line is not ours to parse), or on its own
    as `python -m bench.perception [--repeats N]`.
    """
    parser = argparse.ArgumentParser(description="perception benchmark: ours vs a straightforward OpenCV pipeline")
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--frames", type=int, default=20, help="rendered frames per scenario (0: none)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "perception.json")
    args = parser.parse_args(argv if argv is not None else ["--repeats", "30", "--frames", "5"] if quick else [])
    cv2.setNumThreads(1)
    scene = render_scene(SEED)
    frame = scene.frame
    model = PerceptionModel.load(MODEL)
    ours = Perception(model)
    naive = NaivePipeline(model)
    detected = ours.detect(frame)
    naive_found = naive.run(frame)
    for _ in range(10):
        ours.detect(frame)
        naive.run(frame)
    ow, oc, nw, nc = [], [], [], []
    for _ in range(args.repeats):
        w, c = _timed(ours.detect, frame)
        ow.append(w)
        oc.append(c)
        w, c = _timed(naive.run, frame)
        nw.append(w)
        nc.append(c)
    truth = sorted((t.object_class, t.colour) for t in scene.truth)
    result = {
        "benchmark": "perception",
        "frame": {
            "source": f"tests/perception/synthetic.py render_scene({SEED})",
            "width": 640,
            "height": 480,
            "objects": len(scene.truth),
        },
        "threads": 1,
        "ours": {
            "wall_ms": _summary(ow),
            "cpu_ms": _summary(oc),
            "objects_found": len(detected),
            "correct": sorted((o.object_class, o.colour) for o in detected) == truth,
        },
        "naive": {"wall_ms": _summary(nw), "cpu_ms": _summary(nc), "objects_found": len(naive_found)},
        "ratio_wall": round(statistics.median(nw) / statistics.median(ow), 2),
        "ratio_cpu": round(statistics.median(nc) / statistics.median(oc), 2),
        "target_ms": 5.0,
        # the baselines measured the naive pipeline at ~19 ms on an idle machine: our time at that speed
        "ours_ms_at_baseline_speed": round(BASELINE_NAIVE_MS * statistics.median(oc) / statistics.median(nc), 2),
        "machine": {
            "python": platform.python_version(),
            "opencv": cv2.__version__,
            "numpy": np.__version__,
            "cpu": platform.processor() or platform.machine(),
        },
    }
    if args.frames > 0:
        from executive.cli.perception import auto_model

        per_frame = max(3, args.repeats // 20)
        result["rendered"] = {
            "pgdc2018": rendered("pgdc2018", None, "pgdc2018", args.frames, per_frame, 5.0),
            "hard": rendered(
                "hard",
                "world/scenarios/hard.yaml",
                str(auto_model("world/scenarios/hard.yaml", "hsr")[0]),
                args.frames,
                per_frame,
                6.0,
            ),
        }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"perception, 640x480, {len(scene.truth)} objects, 1 thread, {args.repeats} interleaved repeats")
    print(
        f"  ours  : median {result['ours']['wall_ms']['median']:7.2f} ms wall, "
        f"{result['ours']['cpu_ms']['median']:7.2f} ms cpu  ({len(detected)} objects, classified)"
    )
    print(
        f"  naive : median {result['naive']['wall_ms']['median']:7.2f} ms wall, "
        f"{result['naive']['cpu_ms']['median']:7.2f} ms cpu  ({len(naive_found)} colour blobs)"
    )
    print(f"  ratio : {result['ratio_wall']:.2f}x wall, {result['ratio_cpu']:.2f}x cpu")
    print(
        f"  ours at the baseline's speed (naive = {BASELINE_NAIVE_MS:.0f} ms): "
        f"{result['ours_ms_at_baseline_speed']:.2f} ms  (target: <= 5 ms)"
    )
    for name, r in result.get("rendered", {}).items():
        o, nv = r["ours"]["cpu_ms"]["median"], r["naive"]["cpu_ms"]["median"]
        print(
            f"  {name:8s}: {r['frames']['count']} rendered frames: ours median {o:6.2f} ms cpu (target <= "
            f"{r['target_ms']:g}), naive {nv:6.2f} ms cpu, {r['ratio_cpu']:.2f}x"
        )
    print(f"  wrote {args.out}")
    return result


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
