"""The score sheet of one trial from its facts: a pure function of a rulebook and what the referee saw.

`world.referee` gathers `TrialFacts` (per object: where it rests, how it was let go, whether it was picked;
per trial: the events a judge needs, such as leaving the arena) and `score_sheet` applies the rulebook
(`world.rulebook`): each item's judge, the trial's strategy, caps in the order things happened, groups of
alternatives. Nothing here reads the simulator, so every row of every sheet is testable from facts alone.

A row of the sheet: `item`, `points` (what it adds; 0 when it does not count), `object` (None for the trial),
`counted`, `why` (e.g. "placed in the lower_rack by place, let go 0.03 m above its rest", "dropped from 0.25 m",
"cap of 3 reached", "tray strategy: rack placements do not count", "not attempted: the world has no pod").
"""

from __future__ import annotations

from dataclasses import dataclass, field

from world.rulebook import Item, Rulebook, sheet_total


@dataclass(frozen=True)
class Release:
    """How an object last left the hand: who opened it (a skill's name, "slip" or "fault"), from how high."""

    by: str
    time: float
    height_m: float | None = None  # its lowest point at release above its lowest point at rest
    region: str | None = None  # the scoring region it was over and in at release

    def as_dict(self) -> dict:
        h = None if self.height_m is None else round(self.height_m, 4)
        return {"by": self.by, "time": round(self.time, 3), "height_m": h, "region": self.region}


@dataclass(frozen=True)
class ObjectFacts:
    """What the referee saw of one object.

    `placed_in`: the region it rests in after a placing release (a placing skill let it go gently inside that
    region); `rests_in`: the region it rests in whatever let it go; `state`: on_table, on_floor, in_gripper...
    `picked_at`: sim time it was first lifted off its support; `correct`: it rests as a person would put it;
    `drops`: how many releases fell further than the referee allows.
    """

    id: str
    object_class: str
    state: str = "on_table"
    placed_in: str | None = None
    rests_in: str | None = None
    release: Release | None = None
    picked_at: float | None = None
    from_floor: bool = False
    correct: bool = False
    drops: int = 0
    in_trash: bool = False
    attempts: int = 0
    knocked: str | None = None  # how the robot moved it off the table without holding it, when it did


@dataclass(frozen=True)
class TrialFacts:
    """The objects and the trial's events (judge name -> how many times), with a note for every judge that did
    not happen or cannot happen here (e.g. "door_opened": "not attempted: the door was open at the start")."""

    objects: tuple[ObjectFacts, ...]
    events: dict[str, int] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    strategy: str | None = None
    max_drop_height: float = 0.05
    placing_skills: tuple[str, ...] = ("place",)


def score_sheet(book: Rulebook, facts: TrialFacts) -> dict:
    """{rulebook, strategy, total, max, items: [rows]} for the trial (see the module doc)."""
    strategy = facts.strategy if facts.strategy in book.strategies else book.default_strategy()
    rows: list[dict] = []
    for it in book.items:
        if it.strategy is not None and it.strategy != strategy:
            rows.extend(_other_strategy_rows(it, facts, strategy))
        elif it.per_object:
            rows.extend(_object_rows(it, facts))
        else:
            rows.append(_trial_row(it, facts))
    counts: dict[str, int] = {}
    for o in facts.objects:
        counts[o.object_class] = counts.get(o.object_class, 0) + 1
    return {
        "rulebook": book.year,
        "strategy": strategy,
        "total": sum(r["points"] for r in rows),
        "max": _table_max(book, strategy, counts),
        "items": rows,
    }


def _table_max(book: Rulebook, strategy: str | None, counts: dict[str, int]) -> int:
    """The most this table could give under the trial's strategy (the sheet's best for other strategies)."""
    if strategy is None or not book.strategies:
        return sheet_total(book, counts)
    only = book.model_copy(update={"strategies": (strategy,)})
    return sheet_total(only, counts)


def _row(it: Item, obj: str | None, counted: bool, why: str) -> dict:
    return {"item": it.item, "points": it.points if counted else 0, "object": obj, "counted": counted, "why": why}


def _in_order(objs: list[ObjectFacts], when) -> list[ObjectFacts]:
    """Objects in the order their event happened (never-happened last, then by id: a stable order)."""
    return sorted(objs, key=lambda o: (when(o) is None, when(o) or 0.0, o.id))


def _object_rows(it: Item, facts: TrialFacts) -> list[dict]:
    """One row per object of the item's classes; caps are taken in the order things happened."""
    objs = [o for o in facts.objects if o.object_class in it.classes]
    if not objs:
        names = ", ".join(it.classes)
        return [_row(it, None, False, f"not attempted: no {names} on this table")]
    judge = _JUDGES[it.needs]
    cap = it.cap or len(objs)
    rows, taken = [], 0
    for o in _in_order(objs, _WHEN[it.needs]):
        ok, why = judge(it, o, facts)
        if ok and it.needs == "dropped":
            n = min(o.drops, cap - taken)
            rows.append(
                {"item": it.item, "points": it.points * n, "object": o.id, "counted": n > 0, "why": why}
                if n > 0
                else _row(it, o.id, False, f"cap of {cap} reached")
            )
            taken += n
            continue
        if ok and taken >= cap:
            ok, why = False, f"cap of {cap} reached"
        taken += ok
        rows.append(_row(it, o.id, ok, why))
    return rows


def _trial_row(it: Item, facts: TrialFacts) -> dict:
    """The row of a trial item: its event happened (as often as the cap allows), or the note why not."""
    if it.needs in _TRIAL_DERIVED:
        ok, why = _TRIAL_DERIVED[it.needs](it, facts)
        return _row(it, None, ok, why)
    n = min(facts.events.get(it.needs, 0), it.cap or 1)
    if n > 0:
        return {"item": it.item, "points": it.points * n, "object": None, "counted": True, "why": _DONE[it.needs]}
    return _row(it, None, False, facts.notes.get(it.needs, "not done"))


def _other_strategy_rows(it: Item, facts: TrialFacts, strategy: str | None) -> list[dict]:
    """Rows of an item of the strategy not chosen: what would have counted there is named, for 0 points."""
    rows = []
    if it.needs == "placed":
        for o in facts.objects:
            if o.object_class in it.classes and o.placed_in in it.regions:
                where = "tray" if o.placed_in == "tray" else "rack and basket"
                rows.append(_row(it, o.id, False, f"{strategy} strategy: {where} placements do not count"))
    return rows or [_row(it, None, False, f"not this trial's strategy ({strategy})")]


# -- judges of one object: (counted, why) -------------------------------------------------------------------


def _placed(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    if o.placed_in in it.regions:
        rel = o.release
        how = f" by {rel.by}, let go {rel.height_m:.2f} m above its rest" if rel and rel.height_m is not None else ""
        return True, f"placed in the {o.placed_in}{how}"
    if o.placed_in is not None:
        return False, f"placed in the {o.placed_in}: this item counts in the {_names(it.regions)}"
    return False, _not_placed_why(o, facts)


def why_not_placed(o: ObjectFacts, strategy: str | None, facts: TrialFacts) -> str:
    """Why an object does not count as placed, in a referee's words."""
    if o.placed_in is not None:
        return f"placed in the {o.placed_in}, where the {strategy} strategy does not count a {o.object_class}"
    return _not_placed_why(o, facts)


def _not_placed_why(o: ObjectFacts, facts: TrialFacts) -> str:
    """Why an object that rests somewhere (or nowhere yet) was not placed, from its last release."""
    rel = o.release
    if o.state == "in_gripper":
        return "still in the hand"
    if rel is None:
        if o.knocked:
            return f"{o.knocked}; now {_where(o.state, o.rests_in)}"
        if o.picked_at is None and o.state == "on_table":
            tries = f"after {o.attempts} attempt{'s' if o.attempts != 1 else ''}" if o.attempts else "never attempted"
            return f"left on the table ({tries})"
        return "never picked" if o.picked_at is None else f"left {_where(o.state)}"
    if rel.by == "slip":
        return f"slipped out of the hand; now {_where(o.state, o.rests_in)}"
    if rel.by == "fault":
        return f"slipped out of the hand (an injected fault); now {_where(o.state, o.rests_in)}"
    if rel.height_m is not None and rel.height_m > facts.max_drop_height + 1e-9:
        landed = f" into the {o.rests_in}" if o.rests_in else f"; now {_where(o.state)}"
        return f"dropped from {rel.height_m:.2f} m{landed}"
    if rel.by not in facts.placing_skills:
        return f"let go by {rel.by}, not by a placing skill, {_into(o)}"
    if rel.region is None:
        return f"let go by {rel.by} over no scoring region; now {_where(o.state, o.rests_in)}"
    return f"let go by {rel.by} over the {rel.region}; now {_where(o.state, o.rests_in)}"


def _into(o: ObjectFacts) -> str:
    return f"into the {o.rests_in}" if o.rests_in else f"now {_where(o.state)}"


def _where(state: str, region: str | None = None) -> str:
    if region is not None:
        return f"in the {region}"
    return {"on_table": "on the table", "on_floor": "on the floor", "in_gripper": "in the hand"}.get(
        state, "elsewhere (not in a scoring region)"
    )


def _correct(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    placed, why = _placed(it, o, facts)
    if not placed:
        return False, why
    if o.correct:
        return True, f"in the {o.placed_in} as a person would put it"
    return False, f"in the {o.placed_in}, but not as a person would put it ({_CORRECT_RULE[o.object_class]})"


def _picked(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    if o.picked_at is not None:
        return True, f"lifted at {o.picked_at:.1f} s"
    return False, "never lifted off the table"


def _from_floor(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    if o.picked_at is not None and o.from_floor:
        return True, f"lifted from the floor at {o.picked_at:.1f} s"
    return False, "not picked from the floor"


def _dropped(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    if o.drops > 0:
        return True, f"dropped {o.drops} time{'s' if o.drops > 1 else ''} (more than {facts.max_drop_height:.2f} m)"
    return False, "never dropped"


def _trash(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    return (True, "in the trash bin") if o.in_trash else (False, "not in the trash bin")


def _first_picked(objs: tuple[ObjectFacts, ...]) -> ObjectFacts | None:
    picked = [o for o in objs if o.picked_at is not None]
    return min(picked, key=lambda o: (o.picked_at, o.id)) if picked else None


def _first_pick(it: Item, o: ObjectFacts, facts: TrialFacts) -> tuple[bool, str]:
    first = _first_picked(facts.objects)
    if first is not None and first.id == o.id:
        return True, f"the first object lifted ({o.picked_at:.1f} s)"
    return False, "not the first object lifted" if o.picked_at is not None else "never lifted off the table"


_JUDGES = {
    "placed": _placed,
    "correct_placement": _correct,
    "picked": _picked,
    "first_pick": _first_pick,
    "picked_from_floor": _from_floor,
    "dropped": _dropped,
    "drink_in_trash": _trash,
}
_WHEN = {
    "placed": lambda o: o.release.time if o.release is not None and o.placed_in else None,
    "correct_placement": lambda o: o.release.time if o.release is not None and o.placed_in else None,
    "picked": lambda o: o.picked_at,
    "first_pick": lambda o: o.picked_at,
    "picked_from_floor": lambda o: o.picked_at,
    "dropped": lambda o: o.release.time if o.release is not None else None,
    "drink_in_trash": lambda o: None,
}
_CORRECT_RULE = {
    "dish": "a plate stands on its edge in a rack",
    "bowl": "a bowl lies upside down in a rack",
    "glass": "a glass or cup stands upside down in a rack",
    "cutlery": "cutlery goes into the basket",
    "drink": "a drink goes into the trash",
    "tab": "the tab goes into its hatch",
}


# -- judges of the trial ------------------------------------------------------------------------------------


def _all_placed(it: Item, facts: TrialFacts) -> tuple[bool, str]:
    objs = [o for o in facts.objects if o.object_class in ("dish", "bowl", "glass", "cutlery")]
    missing = [o.id for o in objs if o.placed_in not in it.regions]
    lacking = [e for e in it.also if facts.events.get(e, 0) <= 0]
    if objs and not missing and not lacking:
        return True, f"all {len(objs)} placed in the {_names(it.regions)}"
    if missing:
        return False, f"{len(objs) - len(missing)} of {len(objs)} placed; not placed: {', '.join(missing)}"
    if not objs:
        return False, "no tableware or cutlery on this table"
    return False, "; ".join(facts.notes.get(e, f"{e}: not done") for e in lacking)


def _any_picked(it: Item, facts: TrialFacts) -> tuple[bool, str]:
    first = _first_picked(facts.objects)
    return (True, f"{first.id} lifted at {first.picked_at:.1f} s") if first else (False, "nothing was picked")


def _any_placed(it: Item, facts: TrialFacts) -> tuple[bool, str]:
    placed = [o.id for o in facts.objects if o.placed_in is not None]
    return (True, f"{placed[0]} placed") if placed else (False, "nothing was placed")


_TRIAL_DERIVED = {"all_placed": _all_placed, "any_picked": _any_picked, "any_placed": _any_placed}
_DONE = {
    "left_arena": "left the arena before the time ran out",
    "reached_table": "drove to the table",
    "door_opened": "opened the door",
    "door_closed": "closed the door",
    "rack_pulled": "pulled a rack out",
    "rack_pushed": "pushed a rack in",
    "tray_in_dishwasher": "the tray is in a rack",
    "pod_in_compartment": "the pod is in the soap compartment",
    "pod_in_dishwasher": "the pod is in the dishwasher",
    "pod_picked": "picked the pod",
    "spot_cleaned": "cleaned the spot",
    "spot_smudged": "smudged the spot",
    "wiped": "wiped a spot",
    "human_help": "a person helped",
}


def _names(regions: tuple[str, ...]) -> str:
    return " or ".join(regions) if regions else "no region"
