"""Score sheets as data: every row of every shipped rulebook, caps, strategies, groups, penalties, the table's
maximum, and bad rulebook files. Pure: facts in, sheet out (no simulator)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from world.rulebook import (
    OBJECT_JUDGES,
    RulebookError,
    available_years,
    load_rulebook,
    sheet_total,
)
from world.scoring import ObjectFacts, Release, TrialFacts, score_sheet

YEARS = (2018, 2019, 2023, 2024, 2025, 2026)
REGION_OF = {"dish": "lower_rack", "bowl": "lower_rack", "glass": "upper_rack", "cutlery": "basket"}


def placed(oid: str, cls: str, region: str | None = None, t: float = 10.0, height: float = 0.02, **kw) -> ObjectFacts:
    """An object the place skill let go gently in `region` (its class's rack or basket by default)."""
    region = region or REGION_OF[cls]
    rel = Release(by="place", time=t, height_m=height, region=region)
    return ObjectFacts(id=oid, object_class=cls, placed_in=region, rests_in=region, release=rel, picked_at=t - 5, **kw)


def on_table(oid: str, cls: str) -> ObjectFacts:
    return ObjectFacts(id=oid, object_class=cls)


def rows_of(sheet: dict, item: str) -> list[dict]:
    return [r for r in sheet["items"] if r["item"] == item]


def pgdc(**kw) -> tuple[ObjectFacts, ...]:
    """The 2018 table, every object placed where the direct strategy counts it."""
    return (
        placed("plate", "dish", t=1),
        placed("bowl", "bowl", t=2),
        placed("glass", "glass", t=3),
        placed("fork", "cutlery", t=4),
        placed("spoon", "cutlery", t=5),
    )


def test_shipped_years_load_and_2018_adds_up_to_its_printed_350():
    assert available_years() == list(YEARS)
    book = load_rulebook(2018)
    assert book.total == 350 and sheet_total(book) == 350 and book.time_limit == 600
    assert load_rulebook(2026).time_limit == 420


def test_2018_direct_all_placed_and_left_is_210_of_350():
    sheet = score_sheet(load_rulebook(2018), TrialFacts(pgdc(), events={"left_arena": 1}, strategy="direct"))
    assert sheet["total"] == 3 * 40 + 2 * 40 + 10
    assert sheet["max"] == 350 and sheet["strategy"] == "direct" and sheet["rulebook"] == 2018
    assert [r["counted"] for r in rows_of(sheet, "Direct: tableware into a rack")] == [True] * 3


def test_2018_caps_tableware_at_3_and_cutlery_at_2_in_the_order_they_were_placed():
    objs = (
        placed("plate", "dish", t=4),
        placed("bowl", "bowl", t=1),
        placed("glass", "glass", t=2),
        placed("cup", "glass", t=3),
        placed("fork", "cutlery", t=1),
        placed("spoon", "cutlery", t=2),
        placed("knife", "cutlery", t=3),
    )
    sheet = score_sheet(load_rulebook(2018), TrialFacts(objs, strategy="direct"))
    assert sheet["total"] == 3 * 40 + 2 * 40
    rack = {r["object"]: r for r in rows_of(sheet, "Direct: tableware into a rack")}
    assert not rack["plate"]["counted"] and rack["plate"]["why"] == "cap of 3 reached" and rack["plate"]["points"] == 0
    basket = {r["object"]: r for r in rows_of(sheet, "Direct: cutlery into the basket")}
    assert basket["knife"]["why"] == "cap of 2 reached"
    assert sheet["max"] == 350  # the caps bound the maximum too: 7 objects give no more than 5


def test_2018_tray_strategy_counts_the_tray_and_not_the_racks():
    objs = (
        placed("plate", "dish", region="tray"),
        placed("bowl", "bowl", region="lower_rack"),
        placed("fork", "cutlery", region="tray"),
    )
    sheet = score_sheet(load_rulebook(2018), TrialFacts(objs, strategy="tray"))
    assert sheet["total"] == 30 + 35
    rack = rows_of(sheet, "Direct: tableware into a rack")
    assert [(r["object"], r["counted"]) for r in rack] == [("bowl", False)]
    assert rack[0]["why"] == "tray strategy: rack and basket placements do not count"
    # this table holds 2 tableware and 1 cutlery: door 50, tray 2 x 30 + 35 + 40, pod 40, spot 50, leaving 10
    assert sheet["max"] == 50 + 2 * 30 + 35 + 40 + 40 + 50 + 10


def test_2018_direct_strategy_does_not_count_the_tray():
    sheet = score_sheet(load_rulebook(2018), TrialFacts((placed("plate", "dish", region="tray"),), strategy="direct"))
    assert sheet["total"] == 0
    (row,) = rows_of(sheet, "Tray: tableware into the tray")
    assert row["why"] == "direct strategy: tray placements do not count"


def test_tableware_in_the_basket_is_not_tableware_into_a_rack():
    sheet = score_sheet(load_rulebook(2018), TrialFacts((placed("plate", "dish", region="basket"),), strategy="direct"))
    (row,) = rows_of(sheet, "Direct: tableware into a rack")
    assert not row["counted"] and row["why"] == "placed in the basket: this item counts in the lower_rack or upper_rack"


@pytest.mark.parametrize(
    ("release", "why"),
    [
        (Release(by="place", time=5, height_m=0.25, region="tray"), "dropped from 0.25 m into the tray"),
        (Release(by="open_gripper", time=5, height_m=0.01, region="tray"), "let go by open_gripper, not by a placing"),
        (Release(by="slip", time=5, height_m=0.3, region=None), "slipped out of the hand; now in the tray"),
        (Release(by="fault", time=5, height_m=0.3, region=None), "slipped out of the hand (an injected fault)"),
    ],
)
def test_what_lands_in_a_region_without_a_gentle_placing_release_scores_nothing(release, why):
    fork = ObjectFacts(id="fork", object_class="cutlery", rests_in="tray", release=release, picked_at=1.0)
    sheet = score_sheet(load_rulebook(2018), TrialFacts((fork,), strategy="tray", max_drop_height=0.05))
    (row,) = rows_of(sheet, "Tray: cutlery into the tray")
    assert sheet["total"] == 0 and not row["counted"] and row["why"].startswith(why)


def test_no_strategy_declared_takes_the_sheets_first_and_a_sheet_without_strategies_has_none():
    assert score_sheet(load_rulebook(2018), TrialFacts(pgdc()))["strategy"] == "direct"
    assert score_sheet(load_rulebook(2026), TrialFacts(pgdc(), strategy="tray"))["strategy"] is None


def test_2019_main_goal_needs_every_object_and_the_tray_strategy_needs_the_tray_in_a_rack():
    book = load_rulebook(2019)
    full = score_sheet(book, TrialFacts(pgdc(), events={"left_arena": 1}, strategy="direct"))
    assert full["total"] == 1000 + 100
    one_short = score_sheet(book, TrialFacts(pgdc()[:4] + (on_table("spoon", "cutlery"),), strategy="direct"))
    goal = rows_of(one_short, "Main goal: all tableware and cutlery inside the dishwasher")[0]
    assert one_short["total"] == 0 and goal["why"] == "4 of 5 placed; not placed: spoon"
    in_tray = tuple(placed(o.id, o.object_class, region="tray") for o in pgdc())
    notes = {"tray_in_dishwasher": "not attempted: the tray stayed on top of the dishwasher"}
    without = score_sheet(book, TrialFacts(in_tray, strategy="tray", notes=notes))
    assert without["total"] == 0
    assert "the tray stayed on top" in rows_of(without, book.items[1].item)[0]["why"]
    assert score_sheet(book, TrialFacts(in_tray, strategy="tray", events={"tray_in_dishwasher": 1}))["total"] == 1000


def test_2023_picking_placing_and_correct_placement_count_per_object():
    objs = pgdc()[:4] + (placed("spoon", "cutlery", correct=True),)
    objs = (placed("plate", "dish", correct=True),) + objs[1:]
    sheet = score_sheet(load_rulebook(2023), TrialFacts(objs, strategy="direct"))
    assert sheet["total"] == 5 * 60 + 5 * 180 + 2 * 40
    correct = {r["object"]: r for r in rows_of(sheet, "Bonus: correct placement")}
    assert correct["bowl"]["why"].endswith("(a bowl lies upside down in a rack)")


def test_2024_pick_rows_per_class_and_navigation():
    sheet = score_sheet(load_rulebook(2024), TrialFacts(pgdc(), events={"reached_table": 1}, strategy="direct"))
    assert sheet["total"] == 15 + 40 * 2 + 50 + 80 * 2 + 5 * 50
    assert sheet["max"] == 1705


def test_2025_drinks_missing_from_the_table_are_not_attempted_and_leave_the_max():
    book = load_rulebook(2025)
    sheet = score_sheet(book, TrialFacts(pgdc(), events={"reached_table": 1}))
    (trash,) = rows_of(sheet, "Drink into the trash")
    assert trash["why"] == "not attempted: no drink on this table"
    assert sheet["total"] == 15 + 50 * 2 + 80 * 2 + 100 + 5 * 50 + 50 + 50
    assert sheet["max"] == sheet_total(book) - 2 * 50 - 2 * 50  # no drinks to pick or to throw away


def test_2026_first_pick_modifiers_and_the_drop_penalty():
    plate = placed("plate", "dish", t=20)
    fork = ObjectFacts(
        id="fork",
        object_class="cutlery",
        rests_in=None,
        state="on_floor",
        release=Release(by="open_gripper", time=30, height_m=0.7, region=None),
        picked_at=12.0,
        drops=1,
    )
    sheet = score_sheet(load_rulebook(2026), TrialFacts((plate, fork), max_drop_height=0.05))
    first = {r["object"]: r["counted"] for r in rows_of(sheet, "Pick: first pick")}
    assert first == {"fork": True, "plate": False}  # the fork was lifted at 12 s, the plate at 15 s
    assert sheet["total"] == 2 * 50 + 100 + 50 + 100 + 40 - 40
    (drop,) = [r for r in rows_of(sheet, "Penalty: object thrown or dropped") if r["counted"]]
    assert drop["object"] == "fork" and drop["points"] == -40


def test_trial_items_count_their_event_up_to_the_cap_else_say_why():
    book = load_rulebook(2025)
    notes = {"wiped": "not attempted: the world has no dirty spot yet"}
    none = score_sheet(book, TrialFacts((), notes=notes))
    assert rows_of(none, "Bonus: wiping")[0]["why"] == "not attempted: the world has no dirty spot yet"
    twice = score_sheet(book, TrialFacts((), events={"wiped": 3}))
    assert rows_of(twice, "Bonus: wiping")[0]["points"] == 2 * 50


def test_groups_are_alternatives_in_the_maximum():
    book = load_rulebook(2018)
    assert sheet_total(book) == 350  # the pod counts 40 (soap compartment) or 20 (elsewhere), not both
    sheet = score_sheet(book, TrialFacts((), events={"pod_in_compartment": 1}))
    assert sheet["total"] == 40


def satisfying(item, book) -> TrialFacts:
    """Facts under which `item` counts once, for one object of its first class where it is about objects."""
    strategy = item.strategy
    if not item.per_object:
        if item.needs == "all_placed":
            objs = tuple(placed(c, c, region=item.regions[0]) for c in ("dish", "cutlery"))
            return TrialFacts(objs, events={e: 1 for e in item.also}, strategy=strategy)
        if item.needs == "any_picked":
            return TrialFacts((ObjectFacts(id="o", object_class="dish", picked_at=3.0),))
        if item.needs == "any_placed":
            return TrialFacts((placed("o", "dish"),), strategy=strategy)
        return TrialFacts((), events={item.needs: 1}, strategy=strategy)
    cls = item.classes[0]
    region = item.regions[0] if item.regions else REGION_OF.get(cls, "lower_rack")
    obj = placed("o", cls, region=region, correct=True, from_floor=True, drops=1, in_trash=True)
    return TrialFacts((obj,), strategy=strategy)


ALL_ITEMS = [(year, i) for year in YEARS for i in range(len(load_rulebook(year).items))]


@pytest.mark.parametrize(("year", "index"), ALL_ITEMS, ids=[f"{y}-{i}" for y, i in ALL_ITEMS])
def test_every_row_of_every_sheet_counts_its_points_when_its_judge_is_satisfied_and_nothing_otherwise(year, index):
    book = load_rulebook(year)
    item = book.items[index]
    facts = satisfying(item, book)
    rows = [r for r in score_sheet(book, facts)["items"] if r["item"] == item.item]
    assert sum(r["points"] for r in rows) == item.points, rows
    assert any(r["counted"] for r in rows)
    empty = TrialFacts(
        tuple(on_table(o.id, o.object_class) for o in facts.objects), strategy=facts.strategy, notes={"x": "y"}
    )
    rows = [r for r in score_sheet(book, empty)["items"] if r["item"] == item.item]
    assert rows and all(r["points"] == 0 and not r["counted"] and r["why"] for r in rows), rows


# -- the property: the sheet's total is what an independent count of the per-object facts gives --------------


def recount(book, objects: list[dict], events: dict[str, int], strategy: str | None) -> int:
    """A referee's pencil: for each row, how many objects (or events) qualify, capped, times the points."""
    strategy = strategy if strategy in book.strategies else (book.strategies[0] if book.strategies else None)
    total = 0
    for it in book.items:
        if it.strategy is not None and it.strategy != strategy:
            continue
        if it.needs == "placed":
            n = sum(o["class"] in it.classes and o["placed_in"] in it.regions for o in objects)
        elif it.needs == "picked":
            n = sum(o["class"] in it.classes and o["picked"] for o in objects)
        elif it.needs == "first_pick":
            n = int(any(o["class"] in it.classes and o["picked"] for o in objects))
        elif it.needs == "dropped":
            n = sum(o["drops"] for o in objects if o["class"] in it.classes)
        elif it.needs == "all_placed":
            core = [o for o in objects if o["class"] in ("dish", "bowl", "glass", "cutlery")]
            n = int(
                bool(core) and all(o["placed_in"] in it.regions for o in core) and all(events.get(e) for e in it.also)
            )
        elif it.needs in OBJECT_JUDGES:
            continue  # not generated below
        else:
            n = events.get(it.needs, 0)
        total += it.points * min(n, it.cap or 1) if not it.per_object else it.points * min(n, it.cap)
    return total


object_facts = st.builds(
    lambda i, cls, region, by, height, picked, drops: dict(
        id=f"o{i}", cls=cls, region=region, by=by, height=height, picked=picked, drops=drops
    ),
    st.integers(0, 10**6),
    st.sampled_from(["dish", "bowl", "glass", "cutlery"]),
    st.sampled_from([None, "lower_rack", "upper_rack", "basket", "tray"]),
    st.sampled_from(["place", "open_gripper", "slip", "fault"]),
    st.floats(0.0, 0.4),
    st.booleans(),
    st.integers(0, 2),
)


@settings(max_examples=150, deadline=None)
@given(
    st.sampled_from([2018, 2019, 2023, 2024, 2026]),
    st.lists(object_facts, max_size=9, unique_by=lambda d: d["id"]),
    st.sampled_from(["direct", "tray", None]),
    st.fixed_dictionaries({"left_arena": st.integers(0, 1), "reached_table": st.integers(0, 1)}),
)
def test_the_total_is_what_a_recount_of_the_result_files_objects_gives(year, raw, strategy, events):
    book = load_rulebook(year)
    objs, rows = [], []
    for d in raw:
        gentle = d["by"] == "place" and d["height"] <= 0.05 and d["region"] is not None
        rel = Release(by=d["by"], time=1.0, height_m=d["height"], region=d["region"]) if d["picked"] else None
        where = d["region"] if gentle and d["picked"] else None
        objs.append(
            ObjectFacts(
                id=d["id"],
                object_class=d["cls"],
                placed_in=where,
                rests_in=d["region"],
                release=rel,
                picked_at=1.0 if d["picked"] else None,
                drops=d["drops"],
            )
        )
        rows.append({"class": d["cls"], "placed_in": where, "picked": d["picked"], "drops": d["drops"]})
    sheet = score_sheet(book, TrialFacts(tuple(objs), events=events, strategy=strategy))
    assert sheet["total"] == recount(book, rows, events, strategy)
    assert sum(r["points"] for r in sheet["items"]) == sheet["total"]


# -- bad rulebooks ---------------------------------------------------------------------------------------------


def test_an_unknown_year_names_the_years_there_are():
    with pytest.raises(RulebookError, match=r"no rulebook for 2017: choose one of 2018, 2019, 2023"):
        load_rulebook(2017)


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        (
            "year: 2018\ntitle: t\nsource: s\ntime_limit: 600\nitems:\n  - {item: x, points: 5, needs: flying}\n",
            ":6:26:",
            "items.0.needs: Input should be 'placed'",
        ),
        (
            "year: 2018\ntitle: t\nsource: s\ntime_limit: 600\nitems:\n  - {item: x, points: 5, needs: placed, cap: 2,"
            " classes: [dish]}\n",
            ":6:5:",
            "needs the `regions`",
        ),
        (
            "year: 2018\ntitle: t\nsource: s\ntime_limit: 600\nstrategies: [direct]\nitems:\n"
            "  - {item: x, points: 5, needs: left_arena, strategy: tray}\n",
            ":7:45:",
            "not one of the sheet's strategies",
        ),
        (
            "year: 2018\ntitle: t\nsource: s\ntime_limit: 600\ntotal: 20\nitems:\n  - {item: x, points: 5, "
            "needs: left_arena}\n",
            ":5:1:",
            "the items add up to 5",
        ),
        ("year: 2018\ntitle: t\n  source: [\n", ":3:", "not valid YAML"),
    ],
)
def test_a_malformed_rulebook_is_an_error_at_its_line_and_column(tmp_path: Path, text, where, what):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(RulebookError) as exc:
        load_rulebook(path)
    assert str(path) + where in str(exc.value) and what in str(exc.value)


def test_each_years_scenario_names_its_rulebook_and_keeps_its_time():
    from world.scenario import SCENARIO_DIR, load_scenario

    years = {}
    for path in sorted(SCENARIO_DIR.glob("*.yaml")):
        sc = load_scenario(path)
        book = load_rulebook(sc.rulebook)
        years[book.year] = sc
        assert sc.time_limit == book.time_limit, path.name
    assert set(years) == set(YEARS)
    assert years[2026].dishwasher.door == "closed" and len(years[2026].objects) == 6


# -- the referee's words, exactly: each reason an object is not placed, and the rows' texts -----------------


def _facts(*objs, **kw) -> TrialFacts:
    return TrialFacts(tuple(objs), max_drop_height=0.05, placing_skills=("place",), **kw)


@pytest.mark.parametrize(
    ("obj", "why"),
    [
        (ObjectFacts("o", "dish", state="in_gripper", picked_at=1.0), "still in the hand"),
        (ObjectFacts("o", "dish"), "left on the table (never attempted)"),
        (ObjectFacts("o", "dish", attempts=1), "left on the table (after 1 attempt)"),
        (ObjectFacts("o", "dish", attempts=3), "left on the table (after 3 attempts)"),
        (ObjectFacts("o", "dish", state="on_floor"), "never picked"),
        (ObjectFacts("o", "dish", state="on_floor", picked_at=2.0), "left on the floor"),
        (ObjectFacts("o", "dish", state="elsewhere", picked_at=2.0), "left elsewhere (not in a scoring region)"),
        (
            ObjectFacts("o", "dish", state="on_floor", knocked="knocked off the table by the wrist at 3.0 s"),
            "knocked off the table by the wrist at 3.0 s; now on the floor",
        ),
        (
            ObjectFacts("o", "bowl", state="tray", rests_in="tray", knocked="fell off the table at 9.0 s"),
            "fell off the table at 9.0 s; now in the tray",
        ),
        (
            ObjectFacts("o", "dish", state="on_floor", release=Release("slip", 4.0, 0.3, None), picked_at=1.0),
            "slipped out of the hand; now on the floor",
        ),
        (
            ObjectFacts("o", "dish", state="on_table", release=Release("fault", 4.0, 0.0, None), picked_at=1.0),
            "slipped out of the hand (an injected fault); now on the table",
        ),
        (
            ObjectFacts("o", "dish", state="on_floor", release=Release("place", 4.0, 0.9, "tray"), picked_at=1.0),
            "dropped from 0.90 m; now on the floor",
        ),
        (
            ObjectFacts("o", "dish", rests_in="basket", release=Release("place", 4.0, 0.0501, "basket")),
            "dropped from 0.05 m into the basket",
        ),
        (
            ObjectFacts("o", "dish", state="on_floor", release=Release("open_gripper", 4.0, 0.01, None)),
            "let go by open_gripper, not by a placing skill, now on the floor",
        ),
        (
            ObjectFacts("o", "dish", rests_in="tray", release=Release("open_gripper", 4.0, 0.01, "tray")),
            "let go by open_gripper, not by a placing skill, into the tray",
        ),
        (
            ObjectFacts("o", "dish", state="elsewhere", release=Release("place", 4.0, 0.01, None)),
            "let go by place over no scoring region; now elsewhere (not in a scoring region)",
        ),
        (
            ObjectFacts("o", "dish", rests_in="lower_rack", release=Release("place", 4.0, 0.01, "upper_rack")),
            "let go by place over the upper_rack; now in the lower_rack",
        ),
        (ObjectFacts("o", "cutlery", placed_in="tray", rests_in="tray"), None),
    ],
)
def test_why_an_object_is_not_placed_in_a_referees_words(obj, why):
    from world.scoring import why_not_placed

    expected = why or "placed in the tray, where the direct strategy does not count a cutlery"
    assert why_not_placed(obj, "direct", _facts(obj)) == expected


def test_a_release_as_result_json_writes_it():
    assert Release("place", 12.34567, 0.0123456, "tray").as_dict() == {
        "by": "place",
        "time": 12.346,
        "height_m": 0.0123,
        "region": "tray",
    }
    assert Release("slip", 1.0).as_dict() == {"by": "slip", "time": 1.0, "height_m": None, "region": None}


def test_the_drop_penalty_counts_every_drop_up_to_its_cap_and_says_so():
    book = load_rulebook(2026)
    twice = ObjectFacts("a", "dish", drops=2, release=Release("slip", 5.0, 0.2, None), picked_at=1.0)
    once = ObjectFacts("b", "bowl", drops=1, release=Release("slip", 6.0, 0.2, None), picked_at=2.0)
    never = ObjectFacts("c", "glass")
    rows = {
        r["object"]: r
        for r in rows_of(score_sheet(book, _facts(twice, once, never)), "Penalty: object thrown or dropped")
    }
    assert rows["a"] == {
        "item": "Penalty: object thrown or dropped",
        "points": -80,
        "object": "a",
        "counted": True,
        "why": "dropped 2 times (more than 0.05 m)",
    }
    assert rows["b"]["points"] == -40 and rows["b"]["why"] == "dropped 1 time (more than 0.05 m)"
    assert rows["c"] == {
        "item": "Penalty: object thrown or dropped",
        "points": 0,
        "object": "c",
        "counted": False,
        "why": "never dropped",
    }
    capped = book.model_copy(
        update={"items": tuple(i.model_copy(update={"cap": 2}) if i.needs == "dropped" else i for i in book.items)}
    )
    rows = {
        r["object"]: r for r in rows_of(score_sheet(capped, _facts(twice, once)), "Penalty: object thrown or dropped")
    }
    assert rows["a"]["points"] == -80 and rows["b"] == {
        "item": "Penalty: object thrown or dropped",
        "points": 0,
        "object": "b",
        "counted": False,
        "why": "cap of 2 reached",
    }


def test_the_rows_say_what_was_done_and_what_was_not():
    picked = ObjectFacts("p", "dish", picked_at=3.25, from_floor=True)
    later = ObjectFacts("q", "cutlery", picked_at=7.5)
    idle = ObjectFacts("r", "bowl")
    sheet = score_sheet(load_rulebook(2026), _facts(picked, later, idle, events={"door_opened": 1}))
    first = {r["object"]: r["why"] for r in rows_of(sheet, "Pick: first pick")}
    assert first == {"p": "the first object lifted (3.2 s)", "q": "not the first object lifted",
                     "r": "never lifted off the table"}  # fmt: skip
    pick = {r["object"]: r["why"] for r in rows_of(sheet, "Pick")}
    assert pick == {"p": "lifted at 3.2 s", "q": "lifted at 7.5 s", "r": "never lifted off the table"}
    floor = {r["object"]: r["why"] for r in rows_of(sheet, "Pick: from the floor")}
    assert floor["p"] == "lifted from the floor at 3.2 s" and floor["q"] == "not picked from the floor"
    assert rows_of(sheet, "Door open without help")[0]["why"] == "opened the door"
    assert rows_of(sheet, "Door close without help")[0]["why"] == "not done"
    assert rows_of(sheet, "Pick: tab")[0]["why"] == "not attempted: no tab on this table"
    placed_rows = {r["object"]: r["why"] for r in rows_of(sheet, "Place")}
    assert placed_rows["r"] == "left on the table (never attempted)"


def test_the_2025_bonuses_and_the_trash_name_what_they_saw():
    book = load_rulebook(2025)
    none = score_sheet(book, _facts(ObjectFacts("d", "dish")))
    assert rows_of(none, "Bonus: autonomous pick of any object")[0]["why"] == "nothing was picked"
    assert rows_of(none, "Bonus: autonomous place of any object")[0]["why"] == "nothing was placed"
    some = score_sheet(book, _facts(placed("d", "dish", t=9.0)))
    assert rows_of(some, "Bonus: autonomous pick of any object")[0]["why"] == "d lifted at 4.0 s"
    assert rows_of(some, "Bonus: autonomous place of any object")[0]["why"] == "d placed"
    drinks = score_sheet(book, _facts(ObjectFacts("can", "drink", in_trash=True), ObjectFacts("cup", "drink")))
    trash = {r["object"]: (r["counted"], r["why"]) for r in rows_of(drinks, "Drink into the trash")}
    assert trash == {"can": (True, "in the trash bin"), "cup": (False, "not in the trash bin")}


def test_the_main_goal_and_placing_rows_explain_themselves():
    book = load_rulebook(2019)
    done = score_sheet(book, _facts(*pgdc(), strategy="direct"))
    assert rows_of(done, book.items[0].item)[0]["why"] == "all 5 placed in the lower_rack or upper_rack or basket"
    empty = score_sheet(book, _facts(ObjectFacts("tab", "tab"), strategy="direct"))
    assert rows_of(empty, book.items[0].item)[0]["why"] == "no tableware or cutlery on this table"
    tray = tuple(placed(o.id, o.object_class, region="tray") for o in pgdc())
    lacking = score_sheet(book, _facts(*tray, strategy="tray"))
    assert rows_of(lacking, book.items[1].item)[0]["why"] == "tray_in_dishwasher: not done"
    sheet = score_sheet(load_rulebook(2018), _facts(placed("g", "glass", region="upper_rack", height=0.031)))
    assert rows_of(sheet, "Direct: tableware into a rack")[0]["why"] == (
        "placed in the upper_rack by place, let go 0.03 m above its rest"
    )


def test_the_maximum_without_a_strategy_is_the_sheets_for_this_table():
    counts_table = _facts(ObjectFacts("d", "dish"), ObjectFacts("f", "cutlery"))
    sheet = score_sheet(load_rulebook(2026), counts_table)
    assert sheet["max"] == sheet_total(load_rulebook(2026), {"dish": 1, "cutlery": 1})
    assert sheet["max"] == 50 * 2 + 100 + 50 + 100 + 30 * 2 + 40 * 2 + 70 * 2 + 160 + 200 + 400


def test_objects_count_towards_a_cap_in_the_order_they_were_placed_not_as_listed():
    late = placed("late", "cutlery", t=50.0)
    early = [placed(f"e{i}", "cutlery", t=float(i)) for i in range(2)]
    rows = rows_of(
        score_sheet(load_rulebook(2018), _facts(late, *early, strategy="direct")), "Direct: cutlery into the basket"
    )
    assert [(r["object"], r["counted"]) for r in rows] == [("e0", True), ("e1", True), ("late", False)]
