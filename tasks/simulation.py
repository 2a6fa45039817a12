"""One episode of a book controller (or any network) on a walking machine, measured: what ``ens3 sim`` runs.

:func:`simulate` builds the robot and its arena, runs the controller for a number of simulated seconds (in
PyBullet's window, or rendered headless to a video, if asked) and returns a :class:`SimResult`: the path, contact
events, falls and, with a sound source in the arena, the distance to it. :func:`plot_trajectory` draws the path
over the arena from above.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ens3.errors import SimulatorError
from ens3.files import save_figure
from ens3.neuromodule import NeuroModule
from tasks.controllers import CONTROLLERS, HEARS, ROBOTS, ComposedController, NetworkController
from yars_compat.recording import at_rest, record

if TYPE_CHECKING:
    from yars_compat.arenas import Arena
    from yars_compat.sensors import IRMount

#: the longest episode :func:`simulate` runs, in simulated seconds (a day: ≈ 40 bytes of record per control step)
MAX_SECONDS = 86_400.0
#: ``stopped`` means: within NEAR_M of a sound source at the end, and at rest (:func:`yars_compat.recording.at_rest`)
NEAR_M = 0.3


@dataclass
class SimResult:
    """One episode of :func:`simulate`, measured; :meth:`summary` is what ``ens3 sim --json`` prints."""

    robot: str
    controller: str
    arena: str
    seconds: float
    seed: int
    trajectory: np.ndarray  # (T + 1, 3): x, y, unwrapped yaw (rad)
    collisions: int
    falls: int
    fell: bool
    source_distance: np.ndarray | None = None  # (T + 1,): nearest source to the robot's nearest point (m)
    arena_obj: Arena | None = field(default=None, repr=False)
    leg_collisions: int = 0  # the contact events of the legs alone (a part of ``collisions``'s contacts)

    def summary(self) -> dict[str, Any]:
        xy = self.trajectory[:, :2]
        steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        displacement = float(np.linalg.norm(xy[-1] - xy[0]))
        x, y, yaw = self.trajectory[-1]
        out = {
            "robot": self.robot,
            "controller": self.controller,
            "arena": self.arena,
            "seconds": self.seconds,
            "seed": self.seed,
            "path_length_m": float(steps.sum()),
            "displacement_m": displacement,
            "mean_speed_mps": displacement / self.seconds if self.seconds else 0.0,
            "final_pose": [float(x), float(y), math.degrees(float(yaw))],
            "heading_change_deg": math.degrees(float(yaw - self.trajectory[0, 2])),
            "collisions": self.collisions,
            "leg_collisions": self.leg_collisions,
            "falls": self.falls,
            "fell": self.fell,
        }
        if self.source_distance is not None:
            resting = at_rest(self.trajectory, (len(xy) - 1) / self.seconds)
            out["min_source_distance_m"] = float(self.source_distance.min())
            out["final_source_distance_m"] = float(self.source_distance[-1])
            out["stopped"] = bool(resting and self.source_distance[-1] < NEAR_M)
        return out


def simulate(
    robot: str,
    controller: str | NeuroModule,
    arena: str | Path | Arena | dict[str, Any] | None = None,
    seconds: float = 10.0,
    seed: int = 0,
    rate_hz: float = 75.0,
    *,
    parts: Mapping[str, NeuroModule] | None = None,
    held: Mapping[str, float] | None = None,
    ir_mounts: Sequence[IRMount] | None = None,
    gui: bool = False,
    video: str | os.PathLike[str] | None = None,
) -> SimResult:
    """One episode of ``controller`` (a name in :data:`CONTROLLERS` or a NeuroModule run by
    :class:`NetworkController`) on ``robot`` in ``arena`` (a built-in name, a file, an Arena, or None for bare
    ground). ``parts`` replaces networks of a named controller (``modular``, ``preprocessing``, ``hearing``: see
    :class:`ComposedController`), e.g. by an evolved one, and ``held`` holds its idle joints elsewhere;
    ``ir_mounts`` gives the machine other IR sensors (:class:`yars_compat.Robot`). ``gui`` shows it in PyBullet's
    window in real time (needs a display); ``video`` (.mp4 or .gif) renders it headless.

    Collisions count contact events (a step with a contact between the robot and an obstacle or wall after a step
    without), leg collisions those of the leg links alone; falls count the times the machine turned upside down.
    The heading is unwrapped (turning twice around gives 720°). With sound sources in the arena, the distance from
    the nearest source to the nearest point of the robot's body is recorded each step."""
    from yars_compat.arenas import load_arena
    from yars_compat.robot import Robot
    from yars_compat.video import VideoRecorder, check_video_path

    if robot not in ROBOTS:
        raise SimulatorError(f"unknown robot {robot!r}; choose one of {', '.join(ROBOTS)}")
    named = isinstance(controller, str)
    if named and controller not in CONTROLLERS:
        raise SimulatorError(
            f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)} or give a network"
        )
    if video is not None:
        check_video_path(video)
    arena_obj = None if arena is None else load_arena(arena)
    hears = named and controller in HEARS
    with Robot(robot, rate_hz=rate_hz, seed=seed, arena=arena_obj, auditory=hears, gui=gui, ir_mounts=ir_mounts) as r:
        steps = round(seconds * r.rate_hz) if 0 < seconds <= MAX_SECONDS else 0  # whole control steps
        if steps < 1:
            raise SimulatorError(
                f"seconds must be at least one control step ({1 / r.rate_hz:.4g} s at "
                f"{r.rate_hz:g} Hz) and at most {MAX_SECONDS:g} (a day), got {seconds}"
            )
        if named:
            ctrl: ComposedController | NetworkController = ComposedController(
                r,
                cast(str, controller),
                held=held,
                **(parts or {}),  # type: ignore[arg-type]  # parts holds networks: modular, preprocessing, hearing
            )
        else:
            ctrl = NetworkController(r, cast(NeuroModule, controller))
        ctrl.reset(seed)
        sources = arena_obj.sound_sources if arena_obj is not None else ()

        def source_distance() -> float:
            return min(r.distance_to_vertical(s.position[0], s.position[1]) for s in sources)

        recorder = VideoRecorder(r, video) if video is not None else None
        distance = np.full(steps + 1, np.nan) if sources else None
        if sources:
            distance[0] = source_distance()  # type: ignore[index]  # an array whenever there are sources
        started = time.perf_counter()

        def each_step(t: int) -> None:
            if sources:
                distance[t + 1] = source_distance()  # type: ignore[index]  # an array whenever there are sources
            if recorder is not None:
                recorder.capture()
            if gui:
                time.sleep(max(0.0, started + r.time - time.perf_counter()))

        try:
            rec = record(ctrl, r, steps, each_step)
        except BaseException:
            if recorder is not None:
                recorder.abort()
            raise
        if recorder is not None:
            recorder.close()
        name = arena if isinstance(arena, str) or arena is None else getattr(arena, "name", "arena")
        label = cast(str, controller) if named else (getattr(controller, "name", "") or "network")
        if parts:
            label += f" ({', '.join(f'{part}: {network.name or part}' for part, network in parts.items())})"
        return SimResult(
            robot,
            label,
            str(name or "none"),
            steps / r.rate_hz,
            seed,
            rec.trajectory,
            rec.collisions(),
            rec.falls(),
            bool(rec.upside_down[-1]),
            distance,
            arena_obj,
            rec.leg_collisions(),
        )


def plot_trajectory(result: SimResult, path: str | os.PathLike[str]) -> None:
    """Top view: the arena's walls and obstacles, the trajectory, start and end."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    from yars_compat.arenas import Box

    fig, ax = plt.subplots(figsize=(6, 6.4), layout="constrained")
    arena = result.arena_obj
    if arena is not None:
        for ob in arena.wall_boxes() + tuple(arena.obstacles):
            if isinstance(ob, Box):
                ax.add_patch(Polygon(ob.footprint(), closed=True, color="0.6"))
            else:
                ax.add_patch(Circle(ob.center, ob.radius, color="saddlebrown"))
        for source in arena.sound_sources:
            ax.plot(*source.position, "r*", markersize=12)
    xy = result.trajectory[:, :2]
    ax.plot(xy[:, 0], xy[:, 1], "b-", lw=1.5, label="trajectory")
    ax.plot(*xy[0], "go", label="start")
    ax.plot(*xy[-1], "rs", label="end")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{result.robot}, {result.controller}, {result.arena}, {result.seconds:g} s")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8, frameon=False)
    save_figure(fig, path, dpi=100)
