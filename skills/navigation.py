"""Base motion to the arena's named places (table, dishwasher, exit), leaving the arena, and small moves."""

from __future__ import annotations

import math

from pydantic import Field

from executive.registry import skill
from executive.skill import In
from skills.action import Abort, ActionParams, ActionSkill
from skills.tabletop import wrap_angle


class NavigateParams(ActionParams):
    timeout: float = Field(90.0, ge=0.0, description="sim seconds to get there")
    place: str = Field(description="a named place of the arena map (table, dishwasher, exit, ...)")
    tolerance: float = Field(0.02, ge=0.0, description="already there when this close (m; and 0.03 rad)")


def _drive_to_place(skill_: ActionSkill, place: str, tolerance: float):
    """Generator: drive to the named place; Abort when the arena has no such place."""
    places = skill_.arena.places
    if place not in places:
        raise Abort(f"the arena has no place {place!r}; known places: {', '.join(sorted(places))}")
    goal = places[place]
    odom = skill_.body.odometry()
    if math.hypot(goal.x - odom.x, goal.y - odom.y) <= tolerance and abs(wrap_angle(goal.yaw - odom.yaw)) <= 0.03:
        skill_.feedback_message = f"already at {place}"
        return
    skill_.feedback_message = f"driving to {place}"
    yield skill_.body.base.move_to(goal)
    skill_.feedback_message = f"at {place}"


@skill("navigate_to")
class NavigateTo(ActionSkill):
    """Drive to a named place of the arena map.

    Reads `to` (optional: a place name written by an earlier skill, e.g. where `approach_region` went; it
    replaces `place` when set). Writes nothing. RUNNING while the base moves; SUCCESS at the place; FAILURE when
    the place is unknown, the drive is blocked, or `timeout` passes. Halting stops the base where it is.
    """

    Params = NavigateParams
    ports = {"to": In(str, "/navigation/to", "a place name that replaces `place` when set", required=False)}

    def run(self):
        place = self.read("to", None) or self.params.place
        yield from _drive_to_place(self, place, self.params.tolerance)
        return True


@skill("leave_arena")
class LeaveArena(ActionSkill):
    """Leave the arena: drive to its exit place (the rulebook's last item).

    Reads nothing. Writes nothing. RUNNING while driving; SUCCESS at the exit; FAILURE when the map has no
    such place, the drive is blocked, or `timeout` passes.
    """

    class Params(ActionParams):
        timeout: float = Field(90.0, ge=0.0, description="sim seconds to get out")
        place: str = Field("exit", description="the named place outside the arena")
        tolerance: float = Field(0.05, ge=0.0, description="already out when this close (m)")

    def run(self):
        yield from _drive_to_place(self, self.params.place, self.params.tolerance)
        return True


@skill("move_base")
class MoveBase(ActionSkill):
    """Drive by an offset in the robot's own frame (e.g. back off from the table after a grasp).

    The move is cut short where the footprint would close in on one of the arena's keep-out areas (the
    dishwasher and its open door) nearer than `keep_out_clearance`. Reads nothing. Writes nothing. RUNNING while
    driving; SUCCESS when done; FAILURE when there is no room for any of the move, when blocked, or on
    `timeout`.
    """

    class Params(ActionParams):
        timeout: float = Field(20.0, ge=0.0, description="sim seconds for the move")
        dx: float = Field(0.0, description="forward (m; negative backs off)")
        dy: float = Field(0.0, description="to the left (m)")
        dyaw: float = Field(0.0, description="turn (rad, counter-clockwise)")
        keep_out_clearance: float = Field(
            0.05, ge=0.0, description="gap kept between the footprint circle and the arena's keep-out areas (m)"
        )

    def run(self):
        prm = self.params
        if not (prm.dx or prm.dy or prm.dyaw):
            return True
        share = self.room_for(prm.dx, prm.dy)
        if share <= 0.0:
            raise Abort(f"no room to move by ({prm.dx:.2f}, {prm.dy:.2f}) m: the dishwasher is in the way")
        if share < 1.0:
            self.feedback_message = f"moving {share:.0%} of the way: the dishwasher is in the way"
        yield self.body.base.move_relative(share * prm.dx, share * prm.dy, share * prm.dyaw)
        return True

    def room_for(self, dx: float, dy: float, samples: int = 20) -> float:
        """The share of the straight move by (dx, dy) (robot frame) that keeps the footprint clear of the
        keep-out areas; a base already too near one may still move away from it."""
        odom = self.body.odometry()
        limit = float(self.robot.profile.base.footprint_radius) + self.params.keep_out_clearance
        c, s = math.cos(odom.yaw), math.sin(odom.yaw)
        last = self.arena.keep_out_distance(odom.x, odom.y)
        for k in range(1, samples + 1):
            t = k / samples
            x, y = odom.x + t * (c * dx - s * dy), odom.y + t * (s * dx + c * dy)
            d = self.arena.keep_out_distance(x, y)
            if d < limit and d < last:
                return (k - 1) / samples
            last = d
        return 1.0
