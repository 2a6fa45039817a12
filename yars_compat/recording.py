"""What an episode of a walking machine did, step by step: its path, its contacts, whether it turned over.

:func:`record` steps any :class:`Controller` on a :class:`yars_compat.Robot` and returns a :class:`Recording`:
the body middle's pose every control step (the heading unwrapped, so that turning twice around gives 4π), the steps
touching a wall or an obstacle (and those of the legs alone) and the steps upside down. Tasks score episodes from
it; ``ens3 sim`` summarises it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, cast

import numpy as np

if TYPE_CHECKING:
    from yars_compat.robot import Robot

#: at rest means: the body middle's mean position over the last REST_SECONDS and over the REST_SECONDS before differ
#: by less than REST_M (means, because a stopped machine still sways with its basal joints)
REST_M = 0.02
REST_SECONDS = 1.0


class Controller(Protocol):
    """Anything that drives a robot one control step at a time (``tasks.ComposedController``, a policy of one's
    own): it reads the robot's sensors, sends its motors and steps it."""

    def step(self) -> np.ndarray: ...


@dataclass
class Recording:
    """What an episode did, per control step: poses (T+1, 3: x, y, unwrapped yaw), contact with an obstacle or wall
    (T), upside down (T); ``source`` is the (x, y) of the arena's first sound source, if it has one; ``leg_contact``
    (T) the contacts of a leg link (coxa, femur, tibia, foot) with an obstacle or wall. A non-finite pose ends the
    recording: the rest of the trajectory is NaN."""

    trajectory: np.ndarray
    contact: np.ndarray
    upside_down: np.ndarray
    rate_hz: float
    source: tuple[float, float] | None = None
    leg_contact: np.ndarray | None = None

    @property
    def seconds(self) -> float:
        return len(self.contact) / self.rate_hz

    def collisions(self) -> int:
        """Contact onsets: steps touching an obstacle or wall after a step that did not."""
        return _onsets(self.contact)

    def leg_collisions(self) -> int:
        """Contact onsets of the legs alone (a leg link touching an obstacle or wall after a step it did not)."""
        return 0 if self.leg_contact is None else _onsets(self.leg_contact)

    def falls(self) -> int:
        """Times the machine turned upside down."""
        return _onsets(self.upside_down)

    def at_rest(self, seconds: float | None = None, within: float | None = None) -> bool:
        """Whether the machine is at rest at the end (:func:`at_rest`)."""
        return at_rest(self.trajectory, self.rate_hz, seconds, within)


def at_rest(trajectory: np.ndarray, rate_hz: float, seconds: float | None = None, within: float | None = None) -> bool:
    """Whether the body middle's mean positions over the last ``seconds`` (REST_SECONDS) and the ``seconds`` before
    are less than ``within`` (REST_M) apart: means, because a stopped machine still sways with its basal joints."""
    seconds = REST_SECONDS if seconds is None else seconds
    within = REST_M if within is None else within
    xy = trajectory[:, :2]
    n = int(round(seconds * rate_hz))
    return len(xy) > 2 * n and float(np.linalg.norm(xy[-n:].mean(0) - xy[-2 * n : -n].mean(0))) < within


def _onsets(flags: np.ndarray) -> int:
    return int(np.count_nonzero(np.diff(np.concatenate([[0], flags.astype(np.int8)])) == 1))


def record(
    controller: Controller, robot: Robot, steps: int, each_step: Callable[[int], None] | None = None
) -> Recording:
    """Step ``controller`` (already reset) ``steps`` times and record what happened; ``each_step(t)`` is called
    after step t (for measurements of one's own, a video, real-time pacing)."""
    in_arena = bool(robot.obstacle_bodies)
    trajectory = np.full((steps + 1, 3), np.nan)
    contact = np.zeros(steps, dtype=bool)
    leg_contact = np.zeros(steps, dtype=bool)
    upside = np.zeros(steps, dtype=bool)
    pos, yaw = robot.base_position(), robot.base_yaw()
    trajectory[0] = pos[0], pos[1], yaw
    for t in range(steps):
        controller.step()
        pos, new_yaw = robot.base_position(), robot.base_yaw()
        yaw += (new_yaw - yaw + math.pi) % (2 * math.pi) - math.pi
        if not (math.isfinite(yaw) and np.isfinite(pos).all()):
            break
        trajectory[t + 1] = pos[0], pos[1], yaw
        if in_arena:
            links = robot.obstacle_contacts()
            contact[t] = bool(links)
            leg_contact[t] = not robot.leg_links.isdisjoint(links)
        upside[t] = robot.upside_down()
        if each_step is not None:
            each_step(t)
    sources = robot.arena.sound_sources if robot.arena is not None else ()
    return Recording(
        trajectory,
        contact,
        upside,
        robot.rate_hz,
        cast(tuple[float, float], tuple(sources[0].position)) if sources else None,
        leg_contact,
    )
