"""The runner: tick a tree at a control rate in sim time, advance the world between ticks, halt properly.

One run:

    runner = Runner(built, context, control_rate=10, time_limit=600, world_step=world.step, tracer=tracer)
    runner.setup()          # every behaviour gets setup(context=SkillContext(...))
    outcome = runner.run()  # tick, step the world by 1/rate, advance the clock, ... until done

The tree is ticked at t = 0, dt, 2 dt, ... (dt = 1 / control_rate) on the context's clock, which must be a
`SimClock` (or anything with `now()` and `advance(dt)`). Between two ticks the runner calls `world_step(dt)`
and then advances the clock by dt. The run ends when the root returns SUCCESS or FAILURE, when the next tick
would pass the time limit (status `timeout`), when `stop_when()` gives a reason after a world step (`stopped`:
the referee stops the robot after a major collision), on Ctrl-C (`interrupted`) or when a behaviour raises
(`error`). In the last four cases every running behaviour is halted with `root.stop(Status.INVALID)`, so each one's
`terminate(INVALID)` runs and cancels what it started; the outcome still comes back (nothing is re-raised).
"""

from __future__ import annotations

import contextlib
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from executive.clock import SimClock
from executive.errors import RunError
from executive.skill import SkillContext

DEFAULT_CONTROL_RATE = 10.0
DEFAULT_TIME_LIMIT = 600.0  # the rulebook's 10 minutes
_EPS = 1e-9

EXIT_CODES = {"success": 0, "failure": 1, "timeout": 1, "stopped": 1, "error": 1, "interrupted": 130}


class Interrupted(KeyboardInterrupt):
    """A signal that stops the run as Ctrl-C does (SIGTERM, SIGHUP); `signal_name` says which."""

    def __init__(self, signal_name: str = "SIGINT"):
        super().__init__(signal_name)
        self.signal_name = signal_name


def signal_of(exc: BaseException) -> str:
    """The name of the signal behind a KeyboardInterrupt (a plain one is Ctrl-C's SIGINT)."""
    return getattr(exc, "signal_name", "SIGINT")


def interrupt_reason(signal_name: str) -> str:
    """The `reason` of an interrupted run: `interrupted by SIGTERM`, `interrupted by SIGINT (Ctrl-C)`."""
    return f"interrupted by {signal_name}" + (" (Ctrl-C)" if signal_name == "SIGINT" else "")


def interrupt_exit_code(signal_name: str | None) -> int:
    """128 + the signal's number, as a shell reports a process a signal ended (SIGINT 130, SIGTERM 143)."""
    import signal as _signal

    try:
        return 128 + int(_signal.Signals[signal_name or "SIGINT"])
    except (KeyError, ValueError):
        return EXIT_CODES["interrupted"]


@dataclass
class Outcome:
    """How a run ended.

    `status`: success | failure (the root returned it), timeout (the time limit), stopped (`stop_when` said
    why, e.g. the referee after a major collision), interrupted (Ctrl-C, SIGTERM or SIGHUP: `signal`),
    error (a behaviour raised; `error` holds the traceback, `error_node` its name). `final_statuses` are the
    statuses of all nodes (parents first) just before any halt, i.e. what was running when the run stopped.
    """

    status: str
    sim_time: float
    wall_time: float
    ticks: int
    reason: str = ""
    error: str = ""
    error_node: str = ""
    error_type: str = ""
    error_message: str = ""
    final_statuses: list[str] = field(default_factory=list)
    signal: str = ""  # interrupted: the signal that stopped the run (SIGINT, SIGTERM, SIGHUP)

    @property
    def exit_code(self) -> int:
        return EXIT_CODES.get(self.status, 1)

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "sim_time_s": round(self.sim_time, 6),
            "wall_time_s": round(self.wall_time, 3),
            "ticks": self.ticks,
            "reason": self.reason,
            "error": self.error,
            "error_node": self.error_node,
        }


def preorder(root: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """All behaviours below `root`, parents before children, in child order."""
    out = []
    stack = [root]
    while stack:
        b = stack.pop()
        out.append(b)
        stack.extend(reversed(b.children))
    return out


class Runner:
    """Tick a tree in sim time (see the module docstring)."""

    def __init__(
        self,
        tree: Any,
        context: SkillContext | None = None,
        *,
        control_rate: float = DEFAULT_CONTROL_RATE,
        time_limit: float = DEFAULT_TIME_LIMIT,
        world_step: Callable[[float], None] | None = None,
        tracer: Any = None,
        on_tick: Callable[[int, float], None] | None = None,
        stop_when: Callable[[], str | None] | None = None,
        realtime: bool = False,
    ):
        if control_rate <= 0:
            raise ValueError("control_rate must be positive")
        if time_limit <= 0:
            raise ValueError("time_limit must be positive")
        self.built = tree if hasattr(tree, "nodes") and hasattr(tree, "root") else None
        self.root: py_trees.behaviour.Behaviour = tree.root if self.built is not None else tree
        self.nodes = [b for b, _ in self.built.nodes] if self.built is not None else preorder(self.root)
        self.context = context if context is not None else SkillContext(body=None, clock=SimClock())
        if self.context.clock is None:
            self.context.clock = SimClock()
        self.clock = self.context.clock
        if not hasattr(self.clock, "advance"):
            raise TypeError("the runner needs a clock it can advance (executive.clock.SimClock)")
        self.dt = 1.0 / control_rate
        self.control_rate = control_rate
        self.time_limit = time_limit
        self.world_step = world_step
        self.tracer = tracer
        self.on_tick = on_tick
        self.stop_when = stop_when
        self.realtime = realtime
        self.ticks = 0
        self._is_setup = False
        self.context.time_limit = time_limit  # skills read the trial's time limit and what is left of it
        self.context.start_time = self.clock.now()

    def _mark_of(self, behaviour: Any) -> Any:
        if self.built is None:
            return None
        spec = self.built.spec_of(behaviour)
        return spec.mark if spec is not None else None

    def setup(self) -> None:
        """Call `setup(context=...)` on every behaviour, parents first; `RunError` names the culprit."""
        for b in self.nodes:
            try:
                b.setup(context=self.context)
            except Exception as exc:
                raise RunError(f"setup raised {type(exc).__name__}: {exc}", b.name, self._mark_of(b)) from exc
        self._is_setup = True
        if self.tracer is not None:
            self.tracer.start(self)

    def statuses(self) -> list[str]:
        return [b.status.name for b in self.nodes]

    def halt(self) -> None:
        """Stop every behaviour that is not INVALID, so that each `terminate(INVALID)` runs."""
        self.root.stop(Status.INVALID)

    def run(self, max_ticks: int | None = None) -> Outcome:
        """Tick until the tree finishes, the time limit, Ctrl-C or an error (see the module docstring)."""
        if not self._is_setup:
            self.setup()
        wall0 = time.perf_counter()
        sim0 = self.clock.now()
        self.context.start_time = sim0
        status, reason, err, err_node, err_type, err_msg, sig = "", "", "", "", "", "", ""
        final: list[str] = []
        root, clock, tracer, on_tick, dt = self.root, self.clock, self.tracer, self.on_tick, self.dt
        limit = sim0 + self.time_limit + _EPS
        try:
            while True:
                visited = list(root.tick())  # what tick_once does, keeping the nodes ticked
                self.ticks += 1
                now = clock.now()
                if tracer is not None:
                    tracer.record(self.ticks, now, visited=visited)
                if on_tick is not None:
                    on_tick(self.ticks, now)
                rs = root.status
                if rs == Status.SUCCESS or rs == Status.FAILURE:
                    status, reason = rs.name.lower(), f"the root returned {rs.name}"
                    final = self.statuses()
                    self._stop_dangling()
                    break
                if rs == Status.INVALID:
                    status, reason = "error", "the root returned INVALID"
                    final = self.statuses()
                    break
                if now + dt > limit:
                    status, reason = "timeout", f"time limit of {self.time_limit:g} s sim time reached"
                    final = self.statuses()
                    self._halt_and_trace("time limit")
                    break
                if max_ticks is not None and self.ticks >= max_ticks:
                    status, reason = "timeout", f"tick limit of {max_ticks} reached"
                    final = self.statuses()
                    self._halt_and_trace("tick limit")
                    break
                if self.world_step is not None:
                    self.world_step(dt)
                clock.advance(dt)
                stop = self.stop_when() if self.stop_when is not None else None
                if stop:
                    status, reason = "stopped", stop
                    final = self.statuses()
                    self._halt_and_trace(stop)
                    break
                if self.realtime:
                    ahead = (clock.now() - sim0) - (time.perf_counter() - wall0)
                    if ahead > 0:
                        time.sleep(ahead)
        except KeyboardInterrupt as exc:
            sig = signal_of(exc)
            status, reason = "interrupted", interrupt_reason(sig)
            final = self.statuses()
            self._halt_and_trace(f"interrupted by {sig}")
        except Exception as exc:
            status = "error"
            culprit = _culprit(exc)
            err_node = culprit.name if culprit is not None else ""
            mark = self._mark_of(culprit) if culprit is not None else None
            where = f"`{err_node}`" + (f" ({mark})" if mark else "") if err_node else "the tree"
            reason = f"{where} raised {type(exc).__name__}: {exc}"
            err = "".join(traceback.format_exception(exc))
            err_type, err_msg = type(exc).__name__, str(exc)
            final = self.statuses()
            try:
                self._halt_and_trace("error")
            except Exception as exc2:  # a terminate() that raises while we halt after an error
                err += f"\nwhile halting: {type(exc2).__name__}: {exc2}"
        outcome = Outcome(
            status=status,
            sim_time=clock.now() - sim0,
            wall_time=time.perf_counter() - wall0,
            ticks=self.ticks,
            reason=reason,
            error=err,
            error_node=err_node,
            error_type=err_type,
            error_message=err_msg,
            final_statuses=final,
            signal=sig if status == "interrupted" else "",
        )
        if tracer is not None:
            tracer.finish(outcome)
        self._shutdown()
        return outcome

    def _halt_and_trace(self, why: str) -> None:
        self.halt()
        if self.tracer is not None:
            self.tracer.record(self.ticks, self.clock.now(), note=f"halted: {why}")

    def _stop_dangling(self) -> None:
        """After the root finished, stop anything a composite left RUNNING (e.g. under a parallel)."""
        dangling = [b for b in self.nodes if b.status == Status.RUNNING]
        for b in dangling:
            if b.status == Status.RUNNING:
                b.stop(Status.INVALID)
        if dangling and self.tracer is not None:
            self.tracer.record(self.ticks, self.clock.now(), note="stopped dangling behaviours")

    def _shutdown(self) -> None:
        for b in self.nodes:
            with contextlib.suppress(Exception):  # best effort: the run's outcome is already decided
                b.shutdown()


def _culprit(exc: BaseException) -> py_trees.behaviour.Behaviour | None:
    """The innermost behaviour whose method raised `exc` (from the traceback's `self`)."""
    found = None
    tb = exc.__traceback__
    while tb is not None:
        obj = tb.tb_frame.f_locals.get("self")
        if isinstance(obj, py_trees.behaviour.Behaviour):
            found = obj
        tb = tb.tb_next
    return found


def run_tree(tree: Any, context: SkillContext | None = None, **kwargs: Any) -> Outcome:
    """Set up and run `tree` (a `BuiltTree` or a py_trees root) with a fresh `Runner`; see `Runner`."""
    max_ticks = kwargs.pop("max_ticks", None)
    runner = Runner(tree, context, **kwargs)
    runner.setup()
    return runner.run(max_ticks=max_ticks)
