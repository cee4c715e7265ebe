"""Score sheets as data: `world/rulebooks/<year>.yaml`, validated, with file:line:column errors.

A rulebook lists the sheet's items. Each item names what a referee must see for it (`needs`, one of the judges
below), its points (negative for a penalty), how often it can count (`cap`), and, where the sheet has the team
choose a strategy, the strategy it belongs to. The referee (`world.referee`) gathers the facts of a trial; the
pure function `world.scoring.score_sheet` turns facts and a rulebook into the sheet.

Judges of one object (the item counts per object of `classes`, at most `cap` times):

- `placed`: put down by a placing skill, gently, inside one of `regions`, and resting there;
- `correct_placement`: placed, and lying as a person would put it (see `world.referee`);
- `picked`: grasped and lifted off its support; `first_pick`: the first object picked;
  `picked_from_floor`: picked while it lay on the floor;
- `dropped`: let go (by anything) higher than the referee's `max_drop_height` above where it came to rest;
- `drink_in_trash`: in the trash bin.

Judges of the trial (the item counts once, or up to `cap` times for a penalty):

- `left_arena`, `reached_table`; `door_opened`, `door_closed`, `rack_pulled`, `rack_pushed`;
  `tray_in_dishwasher`; `pod_in_compartment`, `pod_in_dishwasher`, `pod_picked`; `spot_cleaned`,
  `spot_smudged`, `wiped`; `human_help` (pointing, handover, a person placing: never in simulation);
- `all_placed`: every object `placed` in `regions` (and every judge of `also` seen);
- `any_picked`, `any_placed`: at least one object picked / placed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from world.scenario import ScenarioError, load_yaml_model, yaml_marks

RULEBOOK_DIR = Path(__file__).parent / "rulebooks"
DEFAULT_YEAR = 2018

OBJECT_JUDGES = (
    "placed",
    "correct_placement",
    "picked",
    "first_pick",
    "picked_from_floor",
    "dropped",
    "drink_in_trash",
)
TRIAL_JUDGES = (
    "left_arena",
    "reached_table",
    "door_opened",
    "door_closed",
    "rack_pulled",
    "rack_pushed",
    "tray_in_dishwasher",
    "pod_in_compartment",
    "pod_in_dishwasher",
    "pod_picked",
    "spot_cleaned",
    "spot_smudged",
    "wiped",
    "human_help",
    "all_placed",
    "any_picked",
    "any_placed",
)
EVENTS = tuple(j for j in TRIAL_JUDGES if j not in ("all_placed", "any_picked", "any_placed"))
CLASSES = ("dish", "bowl", "glass", "cutlery", "drink", "tab")
REGIONS = ("lower_rack", "upper_rack", "basket", "tray")
Judge = Literal[OBJECT_JUDGES + TRIAL_JUDGES]  # type: ignore[valid-type]


class RulebookError(ScenarioError):
    """A rulebook file is invalid, or the year asked for has none; the message names file:line:column."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Item(_Strict):
    """One row of a score sheet."""

    item: str = Field(min_length=1, description="the row's text on the sheet")
    points: int = Field(description="points each time it counts; negative for a penalty")
    needs: Judge = Field(description="what the referee must see (see the module doc)")
    cap: int | None = Field(None, ge=1, description="how many times it can count (trial items: once by default)")
    classes: tuple[Literal[CLASSES], ...] = Field((), description="object classes it is about (object judges)")  # type: ignore[valid-type]
    regions: tuple[Literal[REGIONS], ...] = Field((), description="where `placed` and `all_placed` count")  # type: ignore[valid-type]
    strategy: str | None = Field(None, description="counts only when the trial's strategy is this one")
    group: str | None = Field(None, description="items of one group are alternatives: the sheet's max takes one")
    also: tuple[Literal[EVENTS], ...] = Field((), description="trial events `all_placed` needs besides")  # type: ignore[valid-type]

    @property
    def per_object(self) -> bool:
        return self.needs in OBJECT_JUDGES

    @model_validator(mode="after")
    def _consistent(self) -> Item:
        if self.per_object and self.cap is None:
            raise ValueError(f"`{self.needs}` counts objects: give the sheet's `cap` (the n of 'n x points')")
        if self.per_object and not self.classes:
            raise ValueError(f"`{self.needs}` counts objects: list their `classes`, e.g. classes: [dish, bowl, glass]")
        if not self.per_object and self.classes:
            raise ValueError(f"`{self.needs}` is about the trial, not objects: drop `classes`")
        if self.needs in ("placed", "all_placed") and not self.regions:
            raise ValueError(
                f"`{self.needs}` needs the `regions` where it counts, e.g. regions: [lower_rack, upper_rack]"
            )
        if self.regions and self.needs not in ("placed", "all_placed", "correct_placement"):
            raise ValueError(f"`regions` applies to placed, correct_placement and all_placed, not `{self.needs}`")
        if self.also and self.needs != "all_placed":
            raise ValueError("`also` applies to `all_placed` only")
        return self


class Rulebook(_Strict):
    """A whole score sheet."""

    year: int = Field(ge=2000, le=2100)
    title: str
    source: str = Field(min_length=1, description="where the sheet comes from (tag, file)")
    time_limit: float = Field(gt=0, description="s")
    total: int | None = Field(None, description="the sheet's printed maximum, when it prints one: checked")
    strategies: tuple[str, ...] = Field((), description="what the team chooses between (none: one way)")
    setup: str = ""
    items: tuple[Item, ...] = Field(min_length=1)

    def strategy_faults(self) -> list[tuple[int, str]]:
        """(item index, message) for each item whose strategy the sheet does not declare."""
        choose = ", ".join(self.strategies) or "none declared under `strategies:`"
        return [
            (i, f"{it.strategy!r} is not one of the sheet's strategies ({choose})")
            for i, it in enumerate(self.items)
            if it.strategy is not None and it.strategy not in self.strategies
        ]

    def default_strategy(self) -> str | None:
        """The first strategy of the sheet (None when the sheet has none)."""
        return self.strategies[0] if self.strategies else None


def available_years() -> list[int]:
    """The years that have a shipped rulebook."""
    return sorted(int(p.stem) for p in RULEBOOK_DIR.glob("*.yaml") if p.stem.isdigit())


def load_rulebook(source: int | str | Path | None = None) -> Rulebook:
    """The rulebook of a year (2018, "2024") or of a file path; None is the default year (2018).

    Raises `RulebookError` (file:line:column and what to change) for an unknown year or a bad file.
    """
    if source is None:
        source = DEFAULT_YEAR
    text = str(source)
    path = Path(text)
    if text.isdigit():
        path = RULEBOOK_DIR / f"{text}.yaml"
        if not path.is_file():
            years = ", ".join(str(y) for y in available_years())
            raise RulebookError(f"no rulebook for {text}: choose one of {years}, or give a rulebook file")
    elif not path.is_file():
        raise RulebookError(f"{path}: no such rulebook file (or give a year: {', '.join(map(str, available_years()))})")
    try:
        book = load_yaml_model(path, Rulebook)
    except ScenarioError as exc:
        raise RulebookError(str(exc)) from None
    marks = yaml_marks(path)
    faults = [
        f"{path}:{_at(marks, ('items', i, 'strategy'))}: items.{i}.strategy: {msg}" for i, msg in book.strategy_faults()
    ]
    expected = sheet_total(book)
    if book.total is not None and expected != book.total:
        faults.append(
            f"{path}:{_at(marks, ('total',))}: total: the items add up to {expected} (best strategy, one item per "
            f"group, caps), not {book.total}: fix `total` or the items"
        )
    if faults:
        raise RulebookError("\n".join(faults))
    return book


def _at(marks: dict, path: tuple) -> str:
    line, col = marks.get(path, (1, 1))
    return f"{line}:{col}"


def sheet_total(book: Rulebook, counts: dict[str, int] | None = None) -> int:
    """The most the sheet can give: the best strategy, the best item of each group, each item to its cap.

    `counts` (class -> number of such objects on the table) bounds the per-object items by what is there.
    """
    best = 0
    for strategy in book.strategies or (None,):
        groups: dict[str, int] = {}
        total = 0
        for it in book.items:
            if it.points <= 0 or (it.strategy is not None and it.strategy != strategy):
                continue
            n = it.cap or 1
            if it.per_object and counts is not None:
                n = min(n, sum(counts.get(c, 0) for c in it.classes))
            value = it.points * n
            if it.group is None:
                total += value
            else:
                groups[it.group] = max(groups.get(it.group, 0), value)
        best = max(best, total + sum(groups.values()))
    return best
