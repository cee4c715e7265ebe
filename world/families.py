"""Scenario families: distributions of tables instead of one table, so a claim is measured on many.

A family file (`world/scenarios/families/<name>.yaml`) keeps a base scenario's arena (dishwasher, sensor,
referee, places) and draws, per seed, what varies between real tables: how many objects of which classes and
kinds, their colours from palettes (white, black, clear and low-contrast pairs included), objects put against
each other, the table's colour, height and size, and the room's light. `draw(family, seed)` gives the same
`Scenario` for the same seed; `scenario_yaml` writes it as a scenario file, so any drawn trial can be run again
alone with `dishwasher run --scenario FILE --seed N`.

    family = load_family("everyday")
    scenario = draw(family, seed=7)
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from world import tableware
from world.scenario import SCENARIO_DIR, Scenario, ScenarioError, layout, load_scenario, load_yaml_model

FAMILY_DIR = SCENARIO_DIR / "families"
CLASSES = ("dish", "bowl", "glass", "cutlery")
Class = Literal["dish", "bowl", "glass", "cutlery"]
REDRAWS = 20  # draws tried for one seed before the family is said not to fit its table


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _range(v: tuple[float, float]) -> tuple[float, float]:
    if v[0] > v[1]:
        raise ValueError(f"a range is [low, high] with low <= high, not {list(v)}")
    return v


def _colour_names(v: list[str]) -> list[str]:
    unknown = [c for c in v if c not in tableware.COLOURS]
    if unknown:
        raise ValueError(f"unknown colour {unknown[0]!r}: choose from {', '.join(sorted(tableware.COLOURS))}")
    return v


class ObjectsDraw(_Strict):
    """How many objects, of which classes, kinds and colours."""

    count: tuple[int, int] = Field((5, 8), description="[fewest, most] objects on the table")
    classes: dict[Class, float] = Field(description="relative weight of each class in the mix")
    at_least: dict[Class, int] = Field(default_factory=dict, description="objects of a class every table has")
    kinds: dict[Class, dict[str, float]] = Field(description="per class, its kinds and their weights")
    colours: dict[Class, list[str]] = Field(description="per class, the palette its colours come from")
    touching: float = Field(0.0, ge=0.0, le=1.0, description="chance an object is put against an earlier one")

    @field_validator("count")
    @classmethod
    def _count(cls, v: tuple[int, int]) -> tuple[int, int]:
        if not 1 <= v[0] <= v[1] <= 24:
            raise ValueError("count is [fewest, most] with 1 <= fewest <= most <= 24")
        return v

    @field_validator("colours")
    @classmethod
    def _palettes(cls, v: dict[str, list[str]]) -> dict[str, list[str]]:
        for palette in v.values():
            if not palette:
                raise ValueError("a palette lists at least one colour")
            _colour_names(palette)
        return v

    @model_validator(mode="after")
    def _consistent(self) -> ObjectsDraw:
        for c, kinds in self.kinds.items():
            wrong = [k for k in kinds if tableware.KIND_CLASS.get(k) != c]
            if wrong:
                raise ValueError(f"kinds.{c}: {wrong[0]!r} is not a {c} (kinds: {', '.join(tableware.KIND_CLASS)})")
        for c in set(self.classes) | set(self.at_least):
            if c not in self.kinds or c not in self.colours:
                raise ValueError(f"class {c!r} needs its `kinds` and `colours`")
        if sum(self.at_least.values()) > self.count[0]:
            raise ValueError("`at_least` asks for more objects than the fewest of `count`")
        if not any(w > 0 for w in self.classes.values()):
            raise ValueError("`classes` gives no class a positive weight")
        return self


class TableDraw(_Strict):
    """The table's look and size."""

    colours: list[str] = Field(["light_wood"], min_length=1)
    height: tuple[float, float] = (0.75, 0.75)
    depth: tuple[float, float] = (0.8, 0.8)
    width: tuple[float, float] = (1.2, 1.2)

    @field_validator("colours")
    @classmethod
    def _colours(cls, v: list[str]) -> list[str]:
        return _colour_names(v)

    @field_validator("height", "depth", "width")
    @classmethod
    def _ranges(cls, v: tuple[float, float]) -> tuple[float, float]:
        return _range(v)


class LightDraw(_Strict):
    """The room's light, drawn once per table (the base scenario's per-trial variation still applies)."""

    intensity: tuple[float, float] = (0.75, 0.75)
    ambient: tuple[float, float] = (0.35, 0.35)
    colour_temperature: tuple[float, float] = (4500.0, 4500.0)

    @field_validator("intensity", "ambient", "colour_temperature")
    @classmethod
    def _ranges(cls, v: tuple[float, float]) -> tuple[float, float]:
        return _range(v)


class Family(_Strict):
    """A whole family file."""

    name: str
    description: str = ""
    base: str = Field("pgdc2018", description="the scenario whose arena every draw keeps (a name or a path)")
    objects: ObjectsDraw
    table: TableDraw = TableDraw()
    lighting: LightDraw = LightDraw()


def shipped_families() -> list[str]:
    """The names of the families that come with the package."""
    return sorted(p.stem for p in FAMILY_DIR.glob("*.yaml"))


def load_family(source: str | Path) -> Family:
    """A family by name (`everyday`) or path; ScenarioError (file:line:column) for a bad one."""
    path = Path(source)
    if not path.is_file() and not path.suffix:
        path = FAMILY_DIR / f"{path.name}.yaml"
    if not path.is_file():
        raise ScenarioError(f"{source}: no such family (shipped: {', '.join(shipped_families()) or 'none'})")
    family = load_yaml_model(path, Family)
    base = Path(family.base)
    resolved = base if base.is_file() else (path.parent / base if (path.parent / base).is_file() else family.base)
    load_scenario(resolved)  # a base that does not load is this file's error
    return family.model_copy(update={"base": str(resolved)})


def draw(family: Family, seed: int) -> Scenario:
    """The family's table for `seed` (the same every time); ScenarioError when no draw fits the table."""
    base = load_scenario(family.base)
    rng = np.random.default_rng([int(seed), 0xFA511])
    problem = ""
    for _ in range(REDRAWS):
        data = base.model_dump(by_alias=True, exclude_none=True)
        data["name"] = f"{family.name}_seed{seed}"
        data["description"] = f"{family.name} family, seed {seed}: {family.description}".strip()
        data["objects"] = _objects(family.objects, rng)
        data["table"] = {**data["table"], **_table(family.table, rng)}
        data["lighting"] = {**data["lighting"], **_light(family.lighting, rng)}
        scenario = Scenario.model_validate(data)
        try:
            layout(scenario, seed)
        except ScenarioError as exc:
            problem = str(exc)
            continue
        return scenario
    raise ScenarioError(f"family {family.name}: no draw of seed {seed} fits the table in {REDRAWS} tries ({problem})")


def scenario_yaml(scenario: Scenario) -> str:
    """The scenario as a scenario file that loads back to the same scenario."""
    data = scenario.model_dump(mode="json", by_alias=True, exclude_none=True)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def _pick(rng: np.random.Generator, weights: dict[str, float]) -> str:
    names = sorted(weights)
    w = np.array([max(weights[n], 0.0) for n in names], dtype=float)
    return names[int(rng.choice(len(names), p=w / w.sum()))]


def _objects(spec: ObjectsDraw, rng: np.random.Generator) -> list[dict]:
    """Object entries for a scenario: `at_least` first, the rest by the class weights; colours differ within a
    kind while its palette allows; some put against an earlier object."""
    n = int(rng.integers(spec.count[0], spec.count[1] + 1))
    classes = [c for c, k in sorted(spec.at_least.items()) for _ in range(k)]
    classes += [_pick(rng, spec.classes) for _ in range(n - len(classes))]
    out: list[dict] = []
    used: set[tuple[str, str]] = set()
    for i, c in enumerate(classes):
        kind = _pick(rng, spec.kinds[c])
        palette = list(spec.colours[c])
        fresh = [col for col in palette if (kind, col) not in used] or palette
        colour = fresh[int(rng.integers(len(fresh)))]
        used.add((kind, colour))
        entry = {"id": f"{kind}_{colour}_{i}", "kind": kind, "colour": colour}
        if out and rng.random() < spec.touching:
            entry["touching"] = out[int(rng.integers(len(out)))]["id"]
        out.append(entry)
    return out


def _uniform(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return round(float(rng.uniform(r[0], r[1])), 4) if r[1] > r[0] else float(r[0])


def _table(spec: TableDraw, rng: np.random.Generator) -> dict:
    colour = spec.colours[int(rng.integers(len(spec.colours)))]
    return {
        "colour": colour,
        "height": _uniform(rng, spec.height),
        "size": [_uniform(rng, spec.depth), _uniform(rng, spec.width)],
    }


def _light(spec: LightDraw, rng: np.random.Generator) -> dict:
    return {
        "intensity": _uniform(rng, spec.intensity),
        "ambient": _uniform(rng, spec.ambient),
        "colour_temperature": _uniform(rng, spec.colour_temperature),
    }
