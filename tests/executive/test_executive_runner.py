"""The runner: sim-time ticking, halting (terminate on Ctrl-C, time limit, preemption), errors, timeouts."""

from __future__ import annotations

import textwrap

import pytest
from exec_fakes import EVENTS, FakeWorld
from py_trees.common import Status

from executive.clock import SimClock
from executive.loader import build_tree, load_tree_text
from executive.runner import Runner
from executive.skill import SkillContext


def make(text: str, rate: float = 10.0, limit: float = 600.0, world: FakeWorld | None = None, **kw):
    built = build_tree(load_tree_text(textwrap.dedent(text).lstrip("\n")))
    world = world or FakeWorld()
    ctx = SkillContext(body=world.body, clock=SimClock(), shared={})
    runner = Runner(built, ctx, control_rate=rate, time_limit=limit, world_step=world.step, **kw)
    return runner, world


def terminations(name: str) -> list[str]:
    return [d for n, e, d in EVENTS if n == name and e == "terminate"]


def test_ticks_at_the_control_rate_and_steps_the_world_between_ticks():
    runner, world = make("root: {t_move: {duration: 1.0}}\n", rate=20)
    out = runner.run()
    assert out.status == "success" and out.exit_code == 0
    # ticks at t = 0, 0.05, ..., 1.0: 21 ticks, 20 world steps in between
    assert out.ticks == 21 and world.steps == 20 and out.sim_time == pytest.approx(1.0)
    assert terminations("t_move") == ["SUCCESS"]


def test_failure_is_exit_code_1():
    runner, _ = make("root: {t_move: {duration: 0.3, fail: true}}\n")
    out = runner.run()
    assert out.status == "failure" and out.exit_code == 1 and out.sim_time == pytest.approx(0.3)


def test_time_limit_halts_running_behaviours_with_invalid():
    runner, world = make("root: {sequence: {children: [{t_move: {name: long, duration: 100}}]}}\n", limit=2.0)
    out = runner.run()
    assert out.status == "timeout" and out.exit_code == 1
    assert out.sim_time == pytest.approx(2.0) and out.ticks == 21
    assert terminations("long") == ["INVALID"] and world.body.cancelled == ["long"]
    assert runner.root.status == Status.INVALID
    assert out.final_statuses[:2] == ["RUNNING", "RUNNING"]  # what was running when it stopped


def test_ctrl_c_halts_and_still_returns_an_outcome():
    runner, world = make("""
        root:
          parallel:
            policy: success_on_all
            children:
              - t_move: {name: arm, duration: 50}
              - t_interrupt: {after: 1.5}
        """)
    out = runner.run()
    assert out.status == "interrupted" and out.exit_code == 130
    assert out.sim_time == pytest.approx(1.5)
    assert terminations("arm") == ["INVALID"] and world.body.cancelled == ["arm"]


def test_a_skill_that_raises_is_named_and_the_tree_halted():
    runner, world = make("""
        root:
          parallel:
            children:
              - t_move: {name: base, duration: 50}
              - t_boom: {name: Exploder}
        """)
    out = runner.run()
    assert out.status == "error" and out.exit_code == 1
    assert out.error_node == "Exploder" and "ZeroDivisionError" in out.reason and "<text>:5" in out.reason
    assert "Traceback" in out.error
    assert terminations("base") == ["INVALID"]


def test_preemption_by_a_higher_priority_branch_terminates_the_lower_one():
    # a reactive selector: once the guard key appears, the first branch wins and the running move is halted
    runner, world = make("""
        root:
          selector:
            memory: false
            children:
              - check_blackboard: {key: /go}
              - parallel:
                  policy: success_on_one
                  children:
                    - t_move: {name: slow, duration: 30}
                    - sequence:
                        children:
                          - t_move: {name: pause, duration: 0.5}
                          - set_blackboard: {key: /go, value: true}
                          - always_running: {}
        """)
    out = runner.run()
    assert out.status == "success" and out.sim_time == pytest.approx(0.6)
    assert terminations("slow") == ["INVALID"] and "slow" in world.body.cancelled


def test_memory_false_sequence_re_checks_its_guard_and_halts_the_action():
    runner, world = make("""
        root:
          sequence:
            children:
              - set_blackboard: {name: set, key: /ok, value: true}
              - parallel:
                  policy: success_on_one
                  children:
                    - sequence:
                        memory: false
                        children:
                          - check_blackboard: {key: /ok}
                          - t_move: {name: action, duration: 30}
                    - sequence:
                        children:
                          - wait: {seconds: 1}
                          - set_blackboard: {name: clear, key: /ok, value: false}
                          - always_running: {}
        """)
    out = runner.run()
    # `clear` runs at t = 1.0 after the guard was checked; the guard sees it on the next tick
    assert out.status == "failure" and out.sim_time == pytest.approx(1.1)
    assert terminations("action") == ["INVALID"] and world.body.cancelled == ["action"]


def test_sim_time_timeout_is_deterministic_and_cancels_the_child():
    text = "root: {timeout: {seconds: 1.25, child: {t_move: {name: stuck, duration: 10}}}}\n"
    results = []
    for rate in (10, 10, 40):
        EVENTS.clear()
        runner, world = make(text, rate=rate)
        out = runner.run()
        results.append((out.status, round(out.sim_time, 6), out.ticks))
        assert terminations("stuck") == ["INVALID"] and world.body.cancelled == ["stuck"]
    # 10 Hz: the first tick at or after 1.25 s is t = 1.3; 40 Hz: exactly 1.25
    assert results == [("failure", 1.3, 14), ("failure", 1.3, 14), ("failure", 1.25, 51)]


def test_timeout_lets_a_child_finishing_on_the_deadline_succeed():
    runner, _ = make("root: {timeout: {seconds: 1.0, child: {t_move: {duration: 1.0}}}}\n")
    assert runner.run().status == "success"


def test_timeouts_do_not_read_the_wall_clock(monkeypatch):
    import time as time_mod

    monkeypatch.setattr(time_mod, "monotonic", lambda: 1e9)  # wall time is irrelevant
    runner, _ = make("root: {timeout: {seconds: 0.5, child: {always_running: {}}}}\n")
    out = runner.run()
    assert out.status == "failure" and out.sim_time == pytest.approx(0.5)


def test_delay_and_wait_use_sim_time():
    runner, _ = make("root: {sequence: {children: [{delay: {seconds: 0.5, child: {wait: {seconds: 0.3}}}}]}}\n")
    out = runner.run()
    assert out.status == "success" and out.sim_time == pytest.approx(0.8)


def test_retry_re_runs_the_child():
    runner, _ = make("root: {retry: {attempts: 3, child: {t_count: {name: c, failures: 2}}}}\n")
    out = runner.run()
    assert out.status == "success" and [d for n, e, d in EVENTS if n == "c"] == ["0", "1", "2"]
    runner, _ = make("root: {retry: {attempts: 2, child: {t_count: {name: d, failures: 5}}}}\n")
    assert runner.run().status == "failure"


def test_setup_hands_the_context_to_every_behaviour():
    runner, world = make(
        "root: {sequence: {children: [{t_move: {duration: 0}}, {timeout: {seconds: 1, child: "
        "{always_success: {}}}}]}}\n"
    )
    runner.setup()
    skills = [b for b in runner.nodes if hasattr(b, "context")]
    assert skills and all(b.context is runner.context for b in skills)
    assert runner.nodes[2].clock is runner.clock  # the sim-time timeout got the runner's clock


def test_setup_errors_name_the_behaviour():
    from executive.errors import RunError

    runner, _ = make("root: {t_move: {}}\n")
    runner.nodes[0].setup = lambda **kw: (_ for _ in ()).throw(OSError("camera missing"))
    with pytest.raises(RunError) as info:
        runner.setup()
    err = info.value
    assert err.node == "t_move" and "camera missing" in str(err) and "OSError" in str(err)
    assert isinstance(err.__cause__, OSError)  # the skill's own error is kept as the cause
    assert err.mark is not None and err.mark.line == 1  # and where the node is in the tree file


def test_runner_rejects_bad_rates():
    with pytest.raises(ValueError):
        make("root: {always_success: {}}\n", rate=0)
