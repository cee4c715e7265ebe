"""Skills read the trial's time limit and what is left of it from their context."""

from __future__ import annotations

from py_trees.common import Status

from executive.clock import SimClock
from executive.loader import build_tree, load_tree_text
from executive.registry import skill
from executive.runner import Runner
from executive.skill import Skill, SkillContext


@skill("t_time_probe")
class TimeProbe(Skill):
    """Record the context's time limit, elapsed and left time on every tick; SUCCESS after 3 ticks."""

    seen: list[tuple] = []

    def update(self) -> Status:
        c = self.context
        TimeProbe.seen.append((c.time_limit, round(c.time_elapsed(), 6), round(c.time_left(), 6)))
        return Status.SUCCESS if len(TimeProbe.seen) >= 3 else Status.RUNNING


def test_the_runner_hands_skills_the_time_limit_and_the_time_left():
    TimeProbe.seen = []
    built = build_tree(load_tree_text("root: {t_time_probe: {}}\n"))
    context = SkillContext(body=None, clock=SimClock(start=100.0))
    assert context.time_limit is None and context.time_left() is None  # outside a run: no limit
    outcome = Runner(built, context, control_rate=10, time_limit=42.0).run()
    assert outcome.status == "success"
    assert TimeProbe.seen == [(42.0, 0.0, 42.0), (42.0, 0.1, 41.9), (42.0, 0.2, 41.8)]
    assert context.start_time == 100.0


def test_time_left_never_goes_below_zero():
    context = SkillContext(body=None, clock=SimClock(start=0.0), time_limit=1.0)
    context.clock.advance(5.0)
    assert context.time_elapsed() == 5.0 and context.time_left() == 0.0
