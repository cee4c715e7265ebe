"""Benchmark of the per-trial status timeline (`executive.trace.timeline_png`), which every evaluated trial draws.

A seeded synthetic trace the size of a challenge run (56 nodes up to 7 deep, 300 s at 10 Hz, each node running
and finishing about once every 10-60 s) is drawn by our Pillow timeline and by a straightforward matplotlib one
(`broken_barh` per node and status, tick labels, `savefig`), interleaved; the median seconds of each and their
ratio. Target: ours at most 0.25x the baseline.

Writes bench/results/timeline.json.
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from bench import RESULTS
from executive.trace import FORMAT, VERSION, Trace, intervals, read_trace, timeline_png

NODES, DEPTH, DURATION, RATE = 56, 7, 300.0, 10.0
COLOURS = {"RUNNING": "#3b7dd8", "SUCCESS": "#2e9e4f", "FAILURE": "#d64541"}


def synthetic_trace(folder: Path, seed: int = 0) -> Trace:
    """A trace with a challenge run's shape: nodes parents first, each alternating RUNNING and a finish."""
    rng = np.random.default_rng(seed)
    nodes = [{"id": 0, "name": "Dishwasher challenge", "kind": "sequence", "parent": None}]
    depth = [0]
    for i in range(1, NODES):
        parent = int(rng.choice([j for j in range(i) if depth[j] < DEPTH - 1]))
        depth.append(depth[parent] + 1)
        nodes.append({"id": i, "name": f"node {i} of the pick and place", "kind": "action", "parent": parent})
    changes: dict[int, dict[str, str]] = {}
    for i in range(NODES):
        t = float(rng.uniform(0.0, 10.0))
        while t < DURATION:
            changes.setdefault(int(t * RATE), {})[str(i)] = "R"
            t += float(rng.uniform(2.0, 20.0))
            changes.setdefault(int(t * RATE), {})[str(i)] = "S" if rng.random() < 0.9 else "F"
            t += float(rng.uniform(8.0, 40.0))
    header = {"type": "header", "format": FORMAT, "version": VERSION, "tree": "synthetic", "nodes": nodes,
              "control_rate": RATE, "meta": {}}  # fmt: skip
    lines = [header] + [{"tick": k, "t": k / RATE, "s": changes[k]} for k in sorted(changes) if k / RATE < DURATION]
    lines.append({"type": "end", "tick": int(DURATION * RATE), "t": DURATION, "status": "success", "reason": ""})
    path = folder / "trace.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return read_trace(path)


def matplotlib_timeline(trace: Trace, path: Path) -> None:
    """The baseline: the same bars drawn the usual matplotlib way."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    spans = intervals(trace)
    rows = [i for i in range(len(trace.nodes)) if spans[i]]
    fig = Figure(figsize=(11, 0.28 * len(rows) + 1.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    for row, i in enumerate(rows):
        for status, colour in COLOURS.items():
            bars = [(s, e - s) for s, e, st in spans[i] if st == status]
            if bars:
                ax.broken_barh(bars, (row - 0.38, 0.76), facecolors=colour, alpha=1.0 if status == "RUNNING" else 0.3)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([trace.nodes[i]["name"] for i in rows], fontsize=7, family="monospace")
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(0.0, trace.duration)
    ax.set_xlabel("sim time (s)")
    ax.set_title(f"{trace.header['tree']}: {trace.end['status']}", fontsize=10, loc="left")
    fig.savefig(path)


def main(quick: bool = False) -> dict:
    quick = quick or os.environ.get("BENCH_QUICK") == "1"
    repeats = 3 if quick else 15
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        trace = synthetic_trace(folder)
        draws = {"pillow (ours)": lambda: timeline_png(trace, folder / "ours.png"),
                 "matplotlib (baseline)": lambda: matplotlib_timeline(trace, folder / "baseline.png")}  # fmt: skip
        times: dict[str, list[float]] = {name: [] for name in draws}
        for draw in draws.values():  # warm up: imports, fonts
            draw()
        for _ in range(repeats):  # interleaved, so drifts of the machine hit both alike
            for name, draw in draws.items():
                t0 = time.perf_counter()
                draw()
                times[name].append(time.perf_counter() - t0)
    med = {name: statistics.median(v) for name, v in times.items()}
    ratio = med["pillow (ours)"] / med["matplotlib (baseline)"]
    result = {
        "nodes": NODES,
        "sim_seconds": DURATION,
        "repeats": repeats,
        "median_s": {k: round(v, 4) for k, v in med.items()},
        "ratio": round(ratio, 3),
        "target_ratio": 0.25,
        "met": ratio <= 0.25,
    }
    for name, value in med.items():
        print(f"{name:24s} {value * 1000:8.1f} ms (median of {repeats})")
    print(f"{'ratio':24s} {ratio:8.3f}x the baseline (target <= 0.25x): {'met' if result['met'] else 'NOT met'}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "timeline.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {RESULTS / 'timeline.json'}")
    return result


if __name__ == "__main__":
    main()
