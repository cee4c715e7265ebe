"""The model YAML: round trip, loading by name, and errors that name the file, line and key."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from skills.perception import ModelError, PerceptionModel


def test_round_trip(model, tmp_path):
    path = model.save(tmp_path / "copy.yaml")
    again = PerceptionModel.load(path)
    assert again.to_dict() == model.to_dict()
    assert np.array_equal(again.colours.lut(), model.colours.lut())
    assert again.segmentation == model.segmentation and again.geometry == model.geometry


def test_shipped_model_is_complete(model):
    assert model.name == "synthetic" and model.thresholds is not None
    assert {"red", "green", "blue", "yellow", "orange", "purple"} <= set(model.colours.colour_names)
    assert model.colours.reference_rgb is not None


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(ModelError, match=r"no perception model named 'nope' \(known: .*synthetic"):
        PerceptionModel.load("nope")
    with pytest.raises(ModelError, match="model file not found"):
        PerceptionModel.load("/nonexistent/dir/m.yaml")


def _write(tmp_path, text: str):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    return p


def test_bad_range_names_line_and_key(model, tmp_path):
    doc = model.to_dict()
    doc["colour"]["entries"][1]["ranges"]["rgb"][2] = [300, 10]
    text = yaml.safe_dump(doc, sort_keys=False)
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "300" in ln)
    with pytest.raises(ModelError) as err:
        PerceptionModel.load(_write(tmp_path, text))
    msg = str(err.value)
    assert f"bad.yaml:{line}:" in msg and "colour.entries.1.ranges.rgb.2" in msg and "outside [0, 255]" in msg


def test_reversed_rgb_range_is_refused(model, tmp_path):
    doc = model.to_dict()
    doc["colour"]["entries"][0]["ranges"]["rgb"][0] = [200, 10]
    with pytest.raises(ModelError, match="only a hue range may wrap"):
        PerceptionModel.load(_write(tmp_path, yaml.safe_dump(doc, sort_keys=False)))


def test_format_syntax_and_parameters(model, tmp_path):
    with pytest.raises(ModelError, match="expected format"):
        PerceptionModel.load(_write(tmp_path, "format: other/9\n"))
    with pytest.raises(ModelError, match=r"bad\.yaml:3: not valid YAML"):
        PerceptionModel.load(_write(tmp_path, "format: x\ncolour: [1, 2\n"))
    doc = model.to_dict()
    doc["segmentation"]["kernel"] = 3
    with pytest.raises(ModelError, match="segmentation.kernel: unknown parameter; known: scale"):
        PerceptionModel.load(_write(tmp_path, yaml.safe_dump(doc, sort_keys=False)))
    doc = model.to_dict()
    del doc["thresholds"]["area"]["bowl"]
    with pytest.raises(ModelError, match="thresholds.area: missing key 'bowl'"):
        PerceptionModel.load(_write(tmp_path, yaml.safe_dump(doc, sort_keys=False)))


def test_model_without_thresholds_loads(model, tmp_path):
    doc = model.to_dict()
    doc["thresholds"] = None
    loaded = PerceptionModel.load(_write(tmp_path, yaml.safe_dump(doc, sort_keys=False)))
    assert loaded.thresholds is None


def test_glass_radius_round_trip(model, tmp_path):
    m = PerceptionModel(
        model.colours, dataclasses.replace(model.thresholds, glass_radius=0.0365), model.segmentation, model.geometry
    )
    again = PerceptionModel.load(m.save(tmp_path / "r.yaml"))
    assert again.thresholds.glass_radius == pytest.approx(0.0365)
    assert again.thresholds == m.thresholds
