"""Scenario families: the same seed draws the same table, every draw keeps the family's rules, a drawn
scenario file runs again alone, bad family files are located errors, and `evaluate --family` hands each seed
its drawn scenario."""

from __future__ import annotations

from pathlib import Path

import pytest

from world import tableware
from world.families import draw, load_family, scenario_yaml, shipped_families
from world.scenario import ScenarioError, layout, load_scenario


@pytest.fixture(scope="module")
def everyday():
    return load_family("everyday")


def test_the_same_seed_draws_the_same_table_and_other_seeds_others(everyday):
    assert draw(everyday, 3) == draw(everyday, 3)
    tables = {scenario_yaml(draw(everyday, s)) for s in range(12)}
    assert len(tables) == 12


@pytest.mark.parametrize("seed", range(25))
def test_every_draw_keeps_the_familys_rules_and_fits_its_table(everyday, seed):
    sc = draw(everyday, seed)
    spec = everyday.objects
    assert spec.count[0] <= len(sc.objects) <= spec.count[1]
    classes = [o.cls for o in sc.objects]
    assert all(classes.count(c) >= n for c, n in spec.at_least.items())
    for o in sc.objects:
        assert o.colour in spec.colours[o.cls] and o.kind in spec.kinds[o.cls]
    ids = sc.object_ids()
    assert all(o.touching in ids for o in sc.objects if o.touching)
    assert sc.table.colour in everyday.table.colours
    assert everyday.table.height[0] <= sc.table.height <= everyday.table.height[1]
    assert len(layout(sc, seed)) == len(sc.objects)
    base = load_scenario(everyday.base)
    assert sc.dishwasher == base.dishwasher and sc.referee == base.referee and sc.rulebook == base.rulebook


def test_a_drawn_scenario_written_as_a_file_loads_back_the_same(everyday, tmp_path: Path):
    sc = draw(everyday, 7)
    path = tmp_path / "drawn.yaml"
    path.write_text(scenario_yaml(sc))
    assert load_scenario(path) == sc


def test_the_everyday_family_has_the_hard_cases_it_promises(everyday):
    objects = [o for s in range(30) for o in draw(everyday, s).objects]
    assert {"white", "black", "clear"} <= {o.colour for o in objects}
    assert {o.kind for o in objects} == set(tableware.KIND_CLASS)
    assert any(o.touching for o in objects)
    assert "everyday" in shipped_families()


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        (
            "name: f\nobjects:\n  classes: {dish: 1}\n  kinds: {dish: {bowl: 1}}\n  colours: {dish: [red]}\n",
            ":4:11:",
            "'bowl' is not a dish",
        ),
        (
            "name: f\nobjects:\n  classes: {dish: 1}\n  kinds: {dish: {plate: 1}}\n  colours: {dish: [mauve]}\n",
            ":5:3:",
            "objects.colours: unknown colour 'mauve'",
        ),
        (
            "name: f\nobjects:\n  count: [6, 3]\n  classes: {dish: 1}\n  kinds: {dish: {plate: 1}}\n"
            "  colours: {dish: [red]}\n",
            ":3:3:",
            "objects.count: count is [fewest, most]",
        ),
    ],
)
def test_a_bad_family_file_is_an_error_at_its_line(tmp_path: Path, text, where, what):
    path = tmp_path / "f.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_family(path)
    assert f"{path}{where}" in str(exc.value) and what in str(exc.value)


def test_a_family_that_cannot_fill_its_table_says_so(tmp_path: Path):
    path = tmp_path / "crowded.yaml"
    path.write_text(
        "name: crowded\nobjects:\n  count: [24, 24]\n  classes: {dish: 1}\n  kinds: {dish: {plate: 1}}\n"
        "  colours: {dish: [red]}\ntable: {depth: [0.4, 0.4], width: [0.5, 0.5]}\n"
    )
    with pytest.raises(ScenarioError, match="no draw of seed 0 fits the table"):
        draw(load_family(path), 0)


def test_evaluate_with_a_family_runs_each_seed_on_its_drawn_scenario(tmp_path: Path):
    from executive.cli.evaluate import main_for_tests
    from tests.evaluate.fakes import fake_trial

    seen: list[tuple[str, int, str]] = []

    def trial(spec):
        seen.append((spec.robot, spec.seed, spec.scenario))
        return fake_trial(spec)

    tree = tmp_path / "t.yaml"
    tree.write_text("name: fake\n")
    out = tmp_path / "ev"
    args = [str(tree), "--robots", "hsr,tiago", "--seeds", "0:2", "--workers", "0", "--out", str(out), "--no-plots"]
    assert main_for_tests([*args, "--family", "everyday"], trial) == 0
    assert sorted(seen) == sorted(
        (r, s, str(out / "scenarios" / f"everyday_seed{s}.yaml")) for r in ("hsr", "tiago") for s in (0, 1)
    )
    assert load_scenario(out / "scenarios" / "everyday_seed1.yaml") == draw(load_family("everyday"), 1)
    assert main_for_tests([*args, "--family", "everyday", "--scenario", "x.yaml"], trial) == 2
