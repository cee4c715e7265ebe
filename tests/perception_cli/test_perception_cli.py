"""`dishwasher train-perception` and `perception-eval`: a small train gives a loadable model, an evaluation
writes its files with the documented structure, bad input exits 2 with a message naming what to change."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

from executive.cli import main
from skills.perception import CLASSES, PerceptionModel

SCENARIO_COLOURS = {"red", "green", "clear", "blue", "orange"}  # world/scenarios/pgdc2018.yaml


def test_training_on_rendered_scenes_writes_a_complete_loadable_model(trained):
    path, _, printed = trained
    model = PerceptionModel.load(path)
    assert model.name == "tiny"
    assert set(model.colours.colour_names) == SCENARIO_COLOURS
    assert "clear/glass" in model.colours.keys  # the see-through glass is its own entry
    th = model.thresholds
    assert th is not None and set(th.area) == set(CLASSES)
    assert th.cutlery_height.threshold > 0.02  # flat cutlery below, an upright glass above
    assert th.dish_height.low < th.dish_height.threshold < th.dish_height.high
    assert "colour model from" in printed and "thresholds from" in printed


def test_the_exported_training_folder_has_the_documented_layout(trained):
    _, folder, _ = trained
    images = sorted(p for p in folder.glob("*.png") if "." not in p.stem)
    assert len(images) >= 2
    for img in images:
        masks = list(folder.glob(f"{img.stem}.*.*.png"))
        assert masks, img
        for m in masks:
            colour, cls = m.name[len(img.stem) + 1 :].split(".")[:2]
            assert colour.split("~")[0] in SCENARIO_COLOURS and cls in CLASSES
        assert (folder / f"{img.stem}.depth.png").is_file()
        cam = json.loads((folder / f"{img.stem}.camera.json").read_text())
        assert np.shape(cam["camera_pose"]) == (4, 4) and cam["fx"] > 0


def test_training_from_an_image_folder(trained, tmp_path, capsys):
    _, folder, _ = trained
    out = tmp_path / "mine.yaml"
    assert main(["train-perception", "--images", str(folder), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    model = PerceptionModel.load(out)
    assert set(model.colours.colour_names) == SCENARIO_COLOURS
    assert model.thresholds is not None
    assert "thresholds" in printed


def test_colour_only_images_borrow_thresholds_from_another_model(trained, tmp_path, capsys):
    path, folder, _ = trained
    plain = tmp_path / "plain"
    plain.mkdir()
    for f in folder.glob("*.png"):  # images and masks only: no depth, camera or class in the names
        parts = f.name.split(".")
        if len(parts) == 4:  # <stem>.<colour>.<class>.png -> <stem>.<colour>.png
            (plain / f"{parts[0]}.{parts[1]}.png").write_bytes(f.read_bytes())
        elif len(parts) == 2:
            shutil.copy(f, plain / f.name)
    out = tmp_path / "borrowed.yaml"
    assert main(["train-perception", "--images", str(plain), "--thresholds-from", str(path), "--out", str(out)]) == 0
    assert "thresholds and stage parameters from the model" in capsys.readouterr().out
    model, donor = PerceptionModel.load(out), PerceptionModel.load(path)
    assert model.thresholds == donor.thresholds
    assert model.colours.reference_rgb is None  # no table mask, no depth: no white-balance reference


def test_evaluation_writes_the_confusion_matrix_examples_and_scene_log(trained, tmp_path, capsys):
    model, _, _ = trained
    out = tmp_path / "eval"
    code = main(["perception-eval", "--scenes", "3", "--seed", "7", "--model", str(model), "--out", str(out),
                 "--examples", "1"])  # fmt: skip
    assert code == 0
    printed = capsys.readouterr().out
    assert "paper" in printed and "glass" in printed
    doc = json.loads((out / "confusion.json").read_text())
    matrix = doc["confusion_matrix"]
    assert set(matrix) == {*CLASSES, "spurious"}
    for row in matrix.values():
        assert set(row) == {*CLASSES, "missed"} and all(isinstance(n, int) and n >= 0 for n in row.values())
    for c in CLASSES:
        if sum(matrix[c].values()):
            assert sum(doc["percent"][c].values()) == pytest.approx(100.0, abs=0.1)
    assert doc["metadata"]["scenes"] == 3 and doc["metadata"]["robot"] == "hsr"
    assert doc["paper"]["percent"]["glass"]["glass"] == 93
    # every counted object of the scene log is in the matrix once, every spurious detection too
    lines = [json.loads(x) for x in (out / "scenes.jsonl").read_text().splitlines()]
    assert [x["seed"] for x in lines] == [7, 8, 9]
    counted = [o for x in lines for o in x["objects"] if o["counted"]]
    assert sum(sum(matrix[c].values()) for c in CLASSES) == len(counted) > 0
    for c in CLASSES:
        for p in [*CLASSES, "missed"]:
            assert matrix[c][p] == sum(1 for o in counted if o["class"] == c and o["detected_as"] == p)
    assert sum(matrix["spurious"].values()) == sum(len(x["spurious"]) for x in lines)
    rows = list(csv.reader((out / "confusion.csv").read_text().splitlines()))
    assert rows[0] == ["actual", *CLASSES, "missed"] and len(rows) == 6
    assert (out / "confusion.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list((out / "examples").glob("scene_*.png"))


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["perception-eval", "--scenes", "0"], "--scenes 0"),
        (["perception-eval", "--scenes", "1", "--model", "no_such_model"], "no perception model named"),
        (["perception-eval", "--scenes", "1", "--min-in-view", "2"], "--min-in-view"),
        (["perception-eval", "--scenes", "1", "--scenario", "no/such.yaml"], "not found"),
        (["train-perception", "--out", "model.txt"], "must end in .yaml"),
        (["train-perception", "--images", "/no/such/dir", "--out", "m.yaml"], "not a directory"),
        (["train-perception", "--scenes", "0", "--out", "m.yaml"], "--scenes 0"),
    ],
)
def test_bad_input_exits_2_with_a_message(args, says, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    assert says in capsys.readouterr().err


def test_bad_arm_pose_and_bad_mask_names_exit_2(trained, tmp_path, capsys):
    model, folder, _ = trained
    args = ["perception-eval", "--scenes", "1", "--model", str(model), "--arm-pose", "dance", "--out", str(tmp_path)]
    assert main(args) == 2
    assert "no such named pose" in capsys.readouterr().err
    bad = tmp_path / "bad"
    shutil.copytree(folder, bad)
    stem = sorted(p.stem for p in bad.glob("*.png") if "." not in p.stem)[0]
    (bad / f"{stem}.red.saucer.png").write_bytes((bad / f"{stem}.png").read_bytes())
    assert main(["train-perception", "--images", str(bad), "--out", str(tmp_path / "m.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{stem}.red.saucer.png" in err and "class" in err


def test_the_default_view_is_the_trees_first_look_and_close_is_an_option(trained, tmp_path):
    model, _, _ = trained
    for extra, view, back in (([], "look (0.2 m behind the approach pose)", 0.2), (["--view", "close"], "close", 0.0)):
        out = tmp_path / f"eval{len(extra)}"
        args = ["perception-eval", "--scenes", "1", "--perception-model", str(model), "--out", str(out), *extra]
        assert main(args) == 0
        meta = json.loads((out / "confusion.json").read_text())["metadata"]
        assert meta["view"].startswith(view) and meta["back_off_m"] == back


def test_auto_models_are_trained_once_per_scenario_content_and_robot(tmp_path, monkeypatch):
    from executive.cli import perception as cli

    calls = []

    def fake_train(args, name):
        calls.append((args.scenario, args.robot, args.seed, args.scenes, args.threshold_scenes, cli.back_off(args)))
        return PerceptionModel.load("pgdc2018"), ["trained"]

    monkeypatch.setattr(cli, "train_from_scenes", fake_train)
    cache = tmp_path / "cache"
    scenario = tmp_path / "mine.yaml"
    scenario.write_text((cli.Path(cli.__file__).parents[2] / "world/scenarios/pgdc2018.yaml").read_text())
    path, note = cli.auto_model(scenario, "hsr", avoid=range(0, 20), cache=cache)
    assert path.is_file() and "trained" in note and PerceptionModel.load(path).thresholds is not None
    assert calls == [(str(scenario), "hsr", cli.TRAIN_SEED, 4, 4, 0.2)]  # 4 scenes from the tree's first look
    again, note = cli.auto_model(scenario, "hsr", avoid=range(5, 9), cache=cache)
    assert again == path and "earlier" in note and len(calls) == 1
    renamed = tmp_path / "other_name.yaml"  # the same table under another file name: the same model
    renamed.write_text(scenario.read_text().replace("name: pgdc2018", "name: renamed"))
    assert cli.auto_model(renamed, "hsr", cache=cache)[0] == path and len(calls) == 1
    other, _ = cli.auto_model(scenario, "tiago", cache=cache)  # another camera: another model
    changed = tmp_path / "changed.yaml"  # another table colour: another model
    changed.write_text(scenario.read_text().replace("colour: light_wood", "colour: dark_wood"))
    assert "colour: dark_wood" in changed.read_text()
    third, _ = cli.auto_model(changed, "hsr", cache=cache)
    assert len({path, other, third}) == 3 and len(calls) == 3


def test_auto_training_seeds_avoid_the_trials_seeds():
    from executive.cli import perception as cli

    assert cli.auto_seed(range(0, 100)) == cli.TRAIN_SEED
    seed = cli.auto_seed([cli.TRAIN_SEED + 3, 7])
    assert seed == cli.TRAIN_SEED + 4
    seed = cli.auto_seed(range(cli.TRAIN_SEED - 10, cli.TRAIN_SEED + 500))
    assert seed == cli.TRAIN_SEED + 500


def test_a_bad_perception_model_is_bad_input(capsys, tmp_path):
    from executive.cli.perception import InputError, resolve_model

    with pytest.raises(InputError, match="no perception model named"):
        resolve_model("no_such_model", None, "hsr")
    assert resolve_model(None, None, "hsr") == (None, "")
    assert resolve_model("pgdc2018", None, "hsr")[0] == "pgdc2018"
    code = main(["run", "trees/dishwasher_challenge.yaml", "--perception-model", "no_such_model", "--out",
                 str(tmp_path / "run")])  # fmt: skip
    assert code == 2 and "no perception model named" in capsys.readouterr().err
