"""Evaluation: match detections to ground truth, confusion matrices (counts, percent, JSON, CSV, PNG).

Pure functions over data: the ground truth is given by the caller (class, colour and base-frame position of
every object, e.g. from the world's referee at evaluation time only). A detection matches the nearest
unmatched ground-truth object of the same colour (any colour for a detection of colour `unknown`) within
`max_distance` in the table plane (XY); a detection
without a partner is "spurious", an object without one is "missed".
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skills.perception.geometry import ObjectFeatures
from skills.perception.objects import CLASSES
from skills.perception.standing import UNKNOWN

MISSED = "missed"
SPURIOUS = "spurious"

# The paper's confusion matrix in percent (1500 tests; rows actual, columns predicted).
PAPER_CONFUSION = {
    "glass": {"glass": 93, "dish": 2, "bowl": 3, "cutlery": 2},
    "dish": {"glass": 2, "dish": 90, "bowl": 6, "cutlery": 2},
    "bowl": {"glass": 3, "dish": 5, "bowl": 91, "cutlery": 1},
    "cutlery": {"glass": 2, "dish": 1, "bowl": 2, "cutlery": 95},
}


@dataclass
class GroundTruthObject:
    """One true object: class, colour and position in the robot base frame (m)."""

    object_class: str
    colour: str
    position: Sequence[float]
    id: str | None = None


@dataclass
class Match:
    """The outcome of matching one frame."""

    pairs: list[tuple[int, int]]  # (detection index, truth index)
    missed: list[int]  # truth indices
    spurious: list[int]  # detection indices


def match_detections(detections: Sequence, truth: Sequence[GroundTruthObject], max_distance: float = 0.08) -> Match:
    """Greedy nearest-first matching by XY distance of `centroid` to `position`, same colour only.

    `detections` are ObjectInfo or ObjectFeatures (anything with `colour` and `centroid`). A detection of colour
    `unknown` (found by its geometry, of a colour the model does not know) may match an object of any colour.
    """
    cands = []
    for i, d in enumerate(detections):
        c = np.asarray(d.centroid, dtype=float)
        for j, t in enumerate(truth):
            if d.colour != t.colour and d.colour != UNKNOWN:
                continue
            dist = float(np.hypot(c[0] - t.position[0], c[1] - t.position[1]))
            if dist <= max_distance:
                cands.append((dist, i, j))
    cands.sort()
    used_d, used_t, pairs = set(), set(), []
    for _, i, j in cands:
        if i in used_d or j in used_t:
            continue
        used_d.add(i)
        used_t.add(j)
        pairs.append((i, j))
    missed = [j for j in range(len(truth)) if j not in used_t]
    spurious = [i for i in range(len(detections)) if i not in used_d]
    return Match(sorted(pairs), missed, spurious)


def label_features(
    model_or_perception, frame, truth: Sequence[GroundTruthObject], max_distance: float = 0.08
) -> list[tuple[ObjectFeatures, str]]:
    """(ObjectFeatures, true class) pairs of one training frame, for `learn_thresholds`."""
    from skills.perception.pipeline import Perception

    perception = model_or_perception if isinstance(model_or_perception, Perception) else Perception(model_or_perception)
    feats = perception.features(frame)
    m = match_detections(feats, truth, max_distance)
    return [(feats[i], truth[j].object_class) for i, j in m.pairs]


@dataclass
class ConfusionMatrix:
    """Counts with rows actual (the classes and "spurious") and columns predicted (the classes and "missed")."""

    classes: tuple[str, ...] = CLASSES
    counts: dict[str, dict[str, int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        rows = list(self.classes) + [SPURIOUS]
        cols = list(self.classes) + [MISSED]
        for r in rows:
            self.counts.setdefault(r, {})
            for c in cols:
                self.counts[r].setdefault(c, 0)

    def add(self, actual: str, predicted: str, n: int = 1) -> None:
        if actual not in self.counts or predicted not in self.counts[actual]:
            raise ValueError(f"unknown cell ({actual!r}, {predicted!r})")
        self.counts[actual][predicted] += n

    def add_frame(self, detections: Sequence, truth: Sequence[GroundTruthObject], max_distance: float = 0.08) -> Match:
        """Match one frame's detections (ObjectInfo) to its ground truth and count the outcome."""
        m = match_detections(detections, truth, max_distance)
        for i, j in m.pairs:
            self.add(truth[j].object_class, detections[i].object_class)
        for j in m.missed:
            self.add(truth[j].object_class, MISSED)
        for i in m.spurious:
            self.add(SPURIOUS, detections[i].object_class)
        return m

    def merge(self, other: ConfusionMatrix) -> None:
        for r, row in other.counts.items():
            for c, n in row.items():
                self.add(r, c, n)

    def percent(self) -> dict[str, dict[str, float]]:
        """Each actual class's row in percent of its objects (the spurious row stays in counts)."""
        out = {}
        for r in self.classes:
            total = sum(self.counts[r].values())
            out[r] = {c: (100.0 * n / total if total else 0.0) for c, n in self.counts[r].items()}
        return out

    def accuracy(self) -> dict[str, float | None]:
        """Per class: share of its objects detected with the right class (None without objects)."""
        out: dict[str, float | None] = {}
        for r in self.classes:
            total = sum(self.counts[r].values())
            out[r] = self.counts[r][r] / total if total else None
        return out

    def to_json(self) -> dict:
        """`{"confusion_matrix": {actual: {predicted: count}}, "percent": ..., "accuracy": ...}`."""
        return {
            "confusion_matrix": {r: dict(row) for r, row in self.counts.items()},
            "percent": {r: {c: round(v, 2) for c, v in row.items()} for r, row in self.percent().items()},
            "accuracy": {c: (None if v is None else round(v, 4)) for c, v in self.accuracy().items()},
        }

    @classmethod
    def from_json(cls, data: dict) -> ConfusionMatrix:
        cm = cls()
        for r, row in data["confusion_matrix"].items():
            for c, n in row.items():
                cm.add(r, c, int(n))
        return cm

    def to_csv(self) -> str:
        """Counts as CSV: header `actual,<predicted...>`, one row per actual class and `spurious`."""
        cols = list(self.classes) + [MISSED]
        buf = io.StringIO()
        wr = csv.writer(buf, lineterminator="\n")
        wr.writerow(["actual"] + cols)
        for r, row in self.counts.items():
            wr.writerow([r] + [row[c] for c in cols])
        return buf.getvalue()

    def comparison_table(self) -> str:
        """Text table of our per-class percent beside the paper's (diagonal = correct)."""
        pct = self.percent()
        cols = list(self.classes) + [MISSED]
        lines = ["actual \\ predicted  " + "  ".join(f"{c:>8}" for c in cols) + "   paper (correct %)"]
        for r in self.classes:
            n = sum(self.counts[r].values())
            cells = "  ".join(f"{pct[r][c]:7.1f}%" for c in cols)
            lines.append(f"{r:>8} (n={n:5d})  {cells}   {PAPER_CONFUSION[r][r]:>5d}%")
        sp = self.counts[SPURIOUS]
        lines.append(f"{SPURIOUS:>8} (count)    " + "  ".join(f"{sp[c]:8d}" for c in cols))
        return "\n".join(lines)

    def save(self, out_dir: str | Path, stem: str = "confusion") -> dict[str, Path]:
        """Write `<stem>.json`, `<stem>.csv` and `<stem>.png` into `out_dir`; return their paths."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"json": out / f"{stem}.json", "csv": out / f"{stem}.csv", "png": out / f"{stem}.png"}
        paths["json"].write_text(json.dumps(self.to_json(), indent=2) + "\n")
        paths["csv"].write_text(self.to_csv())
        self.plot(paths["png"])
        return paths

    def plot(self, path: str | Path, title: str = "Perception confusion matrix (% of actual)") -> Path:
        """A matplotlib heat map of the percentages with the counts, written as PNG."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        cols = list(self.classes) + [MISSED]
        pct = self.percent()
        data = np.array([[pct[r][c] for c in cols] for r in self.classes])
        fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
        ax.imshow(data, cmap="Blues", vmin=0, vmax=100)
        ax.set_xticks(range(len(cols)), cols)
        ax.set_yticks(range(len(self.classes)), self.classes)
        ax.set_xlabel("predicted")
        ax.set_ylabel("actual")
        for i, r in enumerate(self.classes):
            for j, c in enumerate(cols):
                colour = "white" if data[i, j] > 60 else "black"
                ax.text(
                    j,
                    i,
                    f"{data[i, j]:.1f}%\n({self.counts[r][c]})",
                    ha="center",
                    va="center",
                    fontsize=8,
                    color=colour,
                )
        sp = sum(self.counts[SPURIOUS].values())
        ax.set_title(f"{title}\nspurious detections: {sp}", fontsize=9)
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)
        return Path(path)


def evaluate(
    perception, frames: Iterable[tuple[object, Sequence[GroundTruthObject]]], max_distance: float = 0.08
) -> ConfusionMatrix:
    """Run `perception.detect` on every (frame, ground truth) pair and accumulate the confusion matrix."""
    cm = ConfusionMatrix()
    for frame, truth in frames:
        cm.add_frame(perception.detect(frame), truth, max_distance)
    return cm
