"""The status timeline drawn from a trace: bars where and as long as each node held each status."""

from __future__ import annotations

import json

import numpy as np
from PIL import Image

from executive.trace import FORMAT, VERSION, read_trace, timeline_png

RUNNING, SUCCESS_FADED = (59, 125, 216), (209, 234, 216)
NODES = [
    {"id": 0, "name": "Root", "kind": "sequence", "category": "composite", "parent": None},
    {"id": 1, "name": "grasp", "kind": "grasp", "category": "skill", "parent": 0},
    {"id": 2, "name": "never ticked", "kind": "place", "category": "skill", "parent": 0},
]


def _trace(tmp_path, records, end=50.0):
    header = {"type": "header", "format": FORMAT, "version": VERSION, "tree": "t", "nodes": NODES,
              "control_rate": 10, "meta": {}}  # fmt: skip
    path = tmp_path / "trace.jsonl"
    lines = [header, *records, {"type": "end", "tick": int(end * 10), "t": end, "status": "success", "reason": ""}]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return read_trace(path)


def _bands(pixels: np.ndarray, colour) -> list[np.ndarray]:
    """The image lines through the middle of each horizontal band that holds `colour`, top to bottom."""
    ys = np.flatnonzero(np.all(pixels == colour, axis=2).any(axis=1))
    groups = np.split(ys, np.flatnonzero(np.diff(ys) > 1) + 1)
    return [pixels[g[len(g) // 2]] for g in groups if len(g)]


def test_bars_follow_the_statuses_over_sim_time(tmp_path):
    trace = _trace(
        tmp_path, [{"tick": 0, "t": 0.0, "s": {"0": "R", "1": "R"}}, {"tick": 100, "t": 10.0, "s": {"1": "S"}}]
    )
    out = timeline_png(trace, tmp_path / "deep" / "timeline.png")
    pixels = np.asarray(Image.open(out).convert("RGB"))
    assert pixels.shape[1] == 1100
    _legend, root, grasp = _bands(pixels, RUNNING)  # the node that never ticked has no row
    width = np.all(root == RUNNING, axis=1).sum()  # the root runs the whole 50.1 s
    assert abs(np.all(grasp == RUNNING, axis=1).sum() / width - 10.1 / 50.1) < 0.01  # 10 s, then the finish tick
    assert abs(np.all(grasp == SUCCESS_FADED, axis=1).sum() / width - 40.0 / 50.1) < 0.01  # success it kept


def test_rows_grow_with_the_ticked_nodes_and_stop_at_max_rows(tmp_path):
    one = _trace(tmp_path, [{"tick": 0, "t": 0.0, "s": {"0": "R"}}])
    two = _trace(tmp_path, [{"tick": 0, "t": 0.0, "s": {"0": "R", "1": "R"}}])
    heights = [Image.open(timeline_png(t, tmp_path / f"{i}.png", max_rows=m)).height
               for i, (t, m) in enumerate([(one, 70), (two, 70), (two, 1)])]  # fmt: skip
    assert heights[0] < heights[1] and heights[2] == heights[0]
