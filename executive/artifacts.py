"""A small store for pictures that skills want in the report (annotated camera frames, masks, ...).

Skills reach it as `self.context.artifacts`:

    self.context.artifacts.save_image("perception", annotated_rgb, caption="3 objects: dish, cup, fork")

Images are written as JPEG under the store's folder with an `index.jsonl` (one line per image: file, tag,
caption, sim time, step), which `report.html` reads. Without a folder (`ArtifactStore(None)`, as in tests) the
images stay in memory. Saving never raises into a skill: a bad image is counted in `errors` and skipped. The
number of images per tag is capped (`max_per_tag`) so a long run cannot fill the disk.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

INDEX = "index.jsonl"
JPEG_QUALITY = 90  # annotated frames for people: small and quick to write


@dataclass(frozen=True)
class Artifact:
    file: str  # relative to the store's folder ("" when kept in memory)
    tag: str
    caption: str
    sim_time: float | None
    step: int


class ArtifactStore:
    """Saves images for the report (see the module docstring)."""

    def __init__(
        self,
        folder: str | os.PathLike | None,
        clock: Any = None,
        max_per_tag: int = 60,
        keep_in_memory: bool | None = None,
    ):
        self.folder = Path(folder) if folder is not None else None
        self.clock = clock
        self.max_per_tag = max_per_tag
        self.keep = keep_in_memory if keep_in_memory is not None else folder is None
        self.entries: list[Artifact] = []
        self.images: list[Any] = []  # the arrays, when kept in memory
        self.errors: list[str] = []
        self._per_tag: dict[str, int] = {}
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)

    def save_image(self, tag: str, rgb: Any, caption: str = "") -> Path | None:
        """Store an HxWx3 (or HxW) uint8 image under `tag`; its path (None in memory or when skipped)."""
        import numpy as np

        try:
            arr = np.asarray(rgb)
            if arr.ndim not in (2, 3) or (arr.ndim == 3 and arr.shape[2] not in (1, 3, 4)) or arr.size == 0:
                raise ValueError(f"expected an HxWx3 image, got shape {arr.shape}")
            if arr.dtype != np.uint8:
                if np.issubdtype(arr.dtype, np.floating) and np.nanmax(arr) <= 1.0:
                    arr = np.nan_to_num(arr * 255.0)
                arr = np.clip(np.nan_to_num(arr), 0, 255).astype(np.uint8)
        except Exception as exc:
            self.errors.append(f"{tag}: {exc}")
            return None
        tag = re.sub(r"[^A-Za-z0-9_.-]+", "_", tag or "image")[:40] or "image"
        count = self._per_tag.get(tag, 0)
        if count >= self.max_per_tag:
            return None
        self._per_tag[tag] = count + 1
        step = len(self.entries)
        t = None
        if self.clock is not None:
            try:
                t = float(self.clock.now())
            except Exception:
                t = None
        path = None
        rel = ""
        if self.folder is not None:
            rel = f"{step:04d}_{tag}.jpg"
            path = self.folder / rel
            try:
                import imageio.v3 as iio

                # JPEG: ~50x faster to encode than PNG for noisy camera frames, and a tenth of the size
                iio.imwrite(path, arr[..., :3] if arr.ndim == 3 else arr, quality=JPEG_QUALITY)
            except Exception as exc:
                self.errors.append(f"{tag}: cannot write {path}: {exc}")
                return None
        entry = Artifact(rel, tag, str(caption)[:500], t, step)
        self.entries.append(entry)
        if self.keep:
            self.images.append(arr)
        if self.folder is not None:
            with open(self.folder / INDEX, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(asdict(entry)) + "\n")
        return path

    def by_tag(self, tag: str) -> list[Artifact]:
        return [e for e in self.entries if e.tag == tag]


def read_index(folder: str | os.PathLike) -> list[Artifact]:
    """The artifacts listed in `folder/index.jsonl` whose files exist (bad lines are skipped)."""
    folder = Path(folder)
    out: list[Artifact] = []
    try:
        lines = (folder / INDEX).read_text(encoding="utf-8").splitlines()
    except OSError:
        return out
    for raw in lines:
        try:
            d = json.loads(raw)
            a = Artifact(
                str(d["file"]),
                str(d["tag"]),
                str(d.get("caption", "")),
                d.get("sim_time"),
                int(d.get("step", 0)),
            )
        except (ValueError, KeyError, TypeError):
            continue
        if a.file and (folder / a.file).is_file():
            out.append(a)
    return out
