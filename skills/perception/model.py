"""A perception model: the colour model, the learnt thresholds and the stage parameters, in one YAML file.

`PerceptionModel.load("synthetic")` reads `skills/perception/models/synthetic.yaml`; a path loads that file.
Every problem in a file is reported as `file:line: key: what is wrong (what to write instead)`. The format is
described in the package docstring (`skills/perception/__init__.py`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from skills.perception.classify import Split, Thresholds
from skills.perception.colour import SPACES, ColourError, ColourModel, ColourRanges
from skills.perception.geometry import GeometryParams
from skills.perception.objects import CLASSES
from skills.perception.segmentation import SegmentationParams

FORMAT = "dishwasher-perception-model/1"
MODELS_DIR = Path(__file__).resolve().parent / "models"


class ModelError(ValueError):
    """A model file that cannot be read (the message names the file, the line and what to change)."""


@dataclasses.dataclass
class PerceptionModel:
    """Colours + thresholds (+ stage parameters). Thresholds may be None while they are being trained."""

    colours: ColourModel
    thresholds: Thresholds | None = None
    segmentation: SegmentationParams = dataclasses.field(default_factory=SegmentationParams)
    geometry: GeometryParams = dataclasses.field(default_factory=GeometryParams)
    name: str = "model"

    # --- writing ------------------------------------------------------------------------------------------------

    def to_dict(self) -> dict:
        """The YAML document as plain data."""
        entries = []
        for c in self.colours.colours:
            e: dict[str, Any] = {"colour": c.name}
            if c.mode:
                e["mode"] = c.mode
            e["spaces"] = list(c.spaces)
            e["display_rgb"] = [int(v) for v in c.display_rgb]
            e["ranges"] = {s: np.asarray(c.ranges[s]).astype(int).tolist() for s in SPACES if s in c.ranges}
            if c.mean_rgb is not None and c.cov_rgb is not None:
                e["mean_rgb"] = [round(float(v), 2) for v in c.mean_rgb]
                e["cov_rgb"] = [[round(float(v), 2) for v in row] for row in np.asarray(c.cov_rgb)]
            entries.append(e)
        ref = self.colours.reference_rgb
        doc: dict[str, Any] = {
            "format": FORMAT,
            "name": self.name,
            "colour": {
                "lut_bits": self.colours.lut_bits,
                "reference_rgb": None if ref is None else [round(float(v), 2) for v in ref],
                "entries": entries,
            },
            "thresholds": None,
            "segmentation": _plain(dataclasses.asdict(self.segmentation)),
            "geometry": _plain(dataclasses.asdict(self.geometry)),
        }
        th = self.thresholds
        if th is not None:

            def split(s: Split | None):
                if s is None:
                    return None
                return {"threshold": _r(s.threshold), "low": _r(s.low), "high": _r(s.high), "errors": s.errors}

            doc["thresholds"] = {
                "area": {c: [_r(lo), _r(hi)] for c, (lo, hi) in th.area.items()},
                "point_area": split(th.point_area),
                "cutlery_height": split(th.cutlery_height),
                "cutlery_ratio": split(th.cutlery_ratio),
                "dish_height": split(th.dish_height),
                "glass_depth_fraction": split(th.glass_depth_fraction),
                "glass_radius": None if th.glass_radius is None else _r(th.glass_radius),
                "glass_radii": {c: _r(r) for c, r in th.glass_radii.items()},
            }
        return doc

    def save(self, path: str | Path) -> Path:
        """Write the model as YAML (atomically) and return the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        text = "# Perception model: colour ranges (OpenCV 8-bit RGB/HSV/HLS, hue 0-179), thresholds in metres.\n"
        text += yaml.dump(self.to_dict(), Dumper=_Dumper, sort_keys=False, width=110)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(text)
        tmp.replace(path)
        return path

    # --- reading ------------------------------------------------------------------------------------------------

    @classmethod
    def load(cls, name_or_path: str | Path) -> PerceptionModel:
        """Load `models/<name>.yaml` by name, or a YAML file by path."""
        p = Path(name_or_path)
        if p.suffix not in (".yaml", ".yml") and len(p.parts) == 1:
            p = MODELS_DIR / f"{name_or_path}.yaml"
            if not p.is_file():
                known = ", ".join(sorted(f.stem for f in MODELS_DIR.glob("*.yaml"))) or "none"
                raise ModelError(f"no perception model named {str(name_or_path)!r} (known: {known})")
        if not p.is_file():
            raise ModelError(f"{p}: model file not found")
        text = p.read_text()
        try:
            root = yaml.compose(text, Loader=_SafeLoader)
            data = yaml.load(text, Loader=_SafeLoader)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line = f":{mark.line + 1}" if mark is not None else ""
            raise ModelError(f"{p}{line}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
        return cls.from_dict(data, _Where(str(p), root))

    @classmethod
    def from_dict(cls, data: Any, where: _Where | None = None) -> PerceptionModel:
        """Build a model from the YAML document's data (errors name the key, and the line when known)."""
        w = where or _Where("<model>", None)
        _mapping(data, (), w)
        fmt = data.get("format")
        if fmt != FORMAT:
            w.fail(("format",), f"expected format {FORMAT!r}, got {fmt!r}")
        col = _mapping(_get(data, ("colour",), w), ("colour",), w)
        bits = _int(col.get("lut_bits", 6), ("colour", "lut_bits"), w, 4, 8)
        ref = col.get("reference_rgb")
        if ref is not None:
            ref = tuple(_numbers(ref, ("colour", "reference_rgb"), w, 3, 0, 255))
        entries_data = _get(col, ("colour", "entries"), w)
        if not isinstance(entries_data, list) or not entries_data:
            w.fail(("colour", "entries"), "expected a non-empty list of colour entries")
        entries = [_entry(e, ("colour", "entries", i), w) for i, e in enumerate(entries_data)]
        try:
            colours = ColourModel(entries, lut_bits=bits, reference_rgb=ref)
        except ColourError as exc:
            w.fail(("colour", "entries"), str(exc))
        th_data = data.get("thresholds")
        thresholds = None if th_data is None else _thresholds(th_data, ("thresholds",), w)
        seg = _params(SegmentationParams, data.get("segmentation") or {}, ("segmentation",), w)
        geo = _params(GeometryParams, data.get("geometry") or {}, ("geometry",), w)
        name = str(data.get("name", "model"))
        return cls(colours, thresholds, seg, geo, name)


_SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # the C emitter when libyaml is there
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Dumper(_SafeDumper):
    """Writes numeric lists (ranges, vectors, matrices) on one line."""


def _represent_list(dumper: yaml.SafeDumper, data: list):
    def flat(x) -> bool:
        return not isinstance(x, dict | list)

    flow = all(flat(x) or (isinstance(x, list) and all(flat(y) for y in x)) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


# --- validation helpers ----------------------------------------------------------------------------------------


def _r(x: float) -> float:
    return float(f"{float(x):.6g}")


def _plain(d: dict) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


class _Where:
    """The file name and composed YAML tree, to turn a key path into a line number."""

    def __init__(self, filename: str, root):
        self.filename = filename
        self.root = root

    def line(self, path: tuple) -> int | None:
        node = self.root
        best = node.start_mark.line + 1 if node is not None else None
        for key in path:
            if isinstance(node, yaml.MappingNode):
                nxt = next((v for k, v in node.value if k.value == str(key)), None)
                if nxt is None:
                    return best
                node = nxt
            elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
                node = node.value[key]
            else:
                return best
            best = node.start_mark.line + 1
        return best

    def fail(self, path: tuple, message: str):
        line = self.line(path)
        loc = f"{self.filename}:{line}" if line is not None else self.filename
        key = ".".join(str(k) for k in path) or "(top level)"
        raise ModelError(f"{loc}: {key}: {message}")


def _get(d: dict, path: tuple, w: _Where):
    key = path[-1]
    if key not in d:
        w.fail(path[:-1], f"missing key {key!r}")
    return d[key]


def _mapping(x, path, w: _Where) -> dict:
    if not isinstance(x, dict):
        w.fail(path, f"expected a mapping, got {type(x).__name__}")
    return x


def _number(x, path, w: _Where, lo=-math.inf, hi=math.inf) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        w.fail(path, f"expected a number, got {x!r}")
    if not lo <= x <= hi:
        w.fail(path, f"{x} is outside [{lo}, {hi}]")
    return float(x)


def _int(x, path, w: _Where, lo=-math.inf, hi=math.inf) -> int:
    if isinstance(x, bool) or not isinstance(x, int):
        w.fail(path, f"expected an integer, got {x!r}")
    if not lo <= x <= hi:
        w.fail(path, f"{x} is outside [{lo}, {hi}]")
    return int(x)


def _numbers(x, path, w: _Where, n: int, lo=-math.inf, hi=math.inf) -> list[float]:
    if not isinstance(x, list) or len(x) != n:
        w.fail(path, f"expected a list of {n} numbers, got {x!r}")
    return [_number(v, path + (i,), w, lo, hi) for i, v in enumerate(x)]


def _entry(e, path, w: _Where) -> ColourRanges:
    _mapping(e, path, w)
    name = _get(e, path + ("colour",), w)
    if not isinstance(name, str) or not name or "/" in name:
        w.fail(path + ("colour",), f"expected a colour name without '/', got {name!r}")
    mode = e.get("mode", "") or ""
    spaces = _get(e, path + ("spaces",), w)
    if not isinstance(spaces, list) or not spaces or any(s not in SPACES for s in spaces):
        w.fail(path + ("spaces",), f"expected a non-empty list of {', '.join(SPACES)}, got {spaces!r}")
    ranges_data = _mapping(_get(e, path + ("ranges",), w), path + ("ranges",), w)
    ranges = {}
    for space, r in ranges_data.items():
        rp = path + ("ranges", space)
        if space not in SPACES:
            w.fail(rp, f"unknown colour space; use {', '.join(SPACES)}")
        if not (isinstance(r, list) and len(r) == 3 and all(isinstance(c, list) and len(c) == 2 for c in r)):
            w.fail(rp, "expected three [lo, hi] pairs, one per channel")
        arr = np.zeros((3, 2), dtype=np.int32)
        for c in range(3):
            top = 179 if space != "rgb" and c == 0 else 255
            lo = _int(r[c][0], rp + (c,), w, 0, top)
            hi = _int(r[c][1], rp + (c,), w, 0, top)
            if lo > hi and not (space != "rgb" and c == 0):
                w.fail(rp + (c,), f"lo {lo} > hi {hi} (only a hue range may wrap around)")
            arr[c] = (lo, hi)
        ranges[space] = arr
    for s in spaces:
        if s not in ranges:
            w.fail(path + ("ranges",), f"space {s!r} is selected but has no ranges")
    disp = tuple(int(v) for v in _numbers(e.get("display_rgb", [255, 255, 255]), path + ("display_rgb",), w, 3, 0, 255))
    mean = cov = None
    if "mean_rgb" in e or "cov_rgb" in e:
        mean = np.array(_numbers(e.get("mean_rgb"), path + ("mean_rgb",), w, 3, 0, 255))
        cov_d = e.get("cov_rgb")
        if not (isinstance(cov_d, list) and len(cov_d) == 3):
            w.fail(path + ("cov_rgb",), "expected a 3x3 list of numbers")
        cov = np.array([_numbers(row, path + ("cov_rgb", i), w, 3) for i, row in enumerate(cov_d)])
        if not np.allclose(cov, cov.T, atol=1e-3) or np.linalg.eigvalsh(cov + np.eye(3) * 4.0).min() <= 0:
            w.fail(path + ("cov_rgb",), "the covariance must be symmetric and positive semi-definite")
    return ColourRanges(name, tuple(spaces), ranges, disp, str(mode), mean, cov)


def _split(d, path, w: _Where) -> Split:
    _mapping(d, path, w)
    return Split(
        _number(_get(d, path + ("threshold",), w), path + ("threshold",), w),
        _number(_get(d, path + ("low",), w), path + ("low",), w),
        _number(_get(d, path + ("high",), w), path + ("high",), w),
        _int(d.get("errors", 0), path + ("errors",), w, 0),
    )


def _thresholds(d, path, w: _Where) -> Thresholds:
    _mapping(d, path, w)
    area_d = _mapping(_get(d, path + ("area",), w), path + ("area",), w)
    area = {}
    for c in CLASSES:
        ap = path + ("area", c)
        lo, hi = _numbers(_get(area_d, ap, w), ap, w, 2, 0.0)
        if lo > hi:
            w.fail(ap, f"min {lo} > max {hi}")
        area[c] = (lo, hi)
    extra = set(area_d) - set(CLASSES)
    if extra:
        w.fail(path + ("area",), f"unknown classes {sorted(extra)}; the classes are {', '.join(CLASSES)}")
    gdf = d.get("glass_depth_fraction")
    radius = d.get("glass_radius")
    radii_d = _mapping(d.get("glass_radii") or {}, path + ("glass_radii",), w)
    radii = {str(c): _number(r, path + ("glass_radii", c), w, 0.001, 1.0) for c, r in radii_d.items()}
    return Thresholds(
        area,
        _split(_get(d, path + ("point_area",), w), path + ("point_area",), w),
        _split(_get(d, path + ("cutlery_height",), w), path + ("cutlery_height",), w),
        _split(_get(d, path + ("cutlery_ratio",), w), path + ("cutlery_ratio",), w),
        _split(_get(d, path + ("dish_height",), w), path + ("dish_height",), w),
        None if gdf is None else _split(gdf, path + ("glass_depth_fraction",), w),
        None if radius is None else _number(radius, path + ("glass_radius",), w, 0.001, 1.0),
        radii,
    )


def _params(cls, d, path, w: _Where):
    _mapping(d, path, w)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in d.items():
        if key not in fields:
            w.fail(path + (key,), f"unknown parameter; known: {', '.join(fields)}")
        default = fields[key].default
        if isinstance(default, tuple):
            kwargs[key] = tuple(_numbers(value, path + (key,), w, len(default)))
        elif isinstance(default, int) and not isinstance(default, bool):
            kwargs[key] = _int(value, path + (key,), w, 0)
        else:
            kwargs[key] = _number(value, path + (key,), w)
    return cls(**kwargs)
