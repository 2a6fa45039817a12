"""The book's controllers composed from library modules and run against a :class:`yars_compat.Robot` (docs/robots.md).

:class:`ComposedController` steps its networks with :class:`hinton.Executor`, each at its own rate: the modular
controller (``modular-controller-wd02`` / ``-wd06``, 25.6 Hz in its meta) every ``hold`` robot steps (3 at the
robot's 75 Hz, i.e. 25 Hz; its outputs are held in between), the antenna preprocessing (``antenna-2`` on WD02's two
head IR sensors, ``antenna-6`` on WD06's six, 75 Hz) every step, its outputs O1 (right) and O2 (left) feeding the
modular controller's I1 and I2. Without preprocessing the inputs are constant (:data:`CONSTANT_INPUTS`). Joints the
controller has no output for (tail; WD06's backbone) are held in the middle. :func:`simulate` runs an episode and
measures it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ens3.errors import SimulatorError
from hinton.executor import Executor

#: the modular controller's (I1, I2) for the walking behaviours: I1 = +1 (an obstacle on the right) reverses the
#: left legs, so the machine turns left
CONSTANT_INPUTS = {"forward": (-1.0, -1.0), "backward": (1.0, 1.0), "left": (1.0, -1.0), "right": (-1.0, 1.0)}
CONTROLLERS = tuple(CONSTANT_INPUTS) + ("obstacle-avoidance",)
ROBOTS = ("amos-wd02", "amos-wd06")
_PREPROCESSING = {"amos-wd02": "antenna-2", "amos-wd06": "antenna-6"}


def _rate(module, default: float) -> float:
    rate = module.meta.get("rate_hz", default)
    return float(rate) if rate else default


class ComposedController:
    """``ComposedController(robot, "forward" | "backward" | "left" | "right" | "obstacle-avoidance")``.

    ``step()`` advances the robot one control step (reading its IR sensors for the preprocessing, stepping each
    network when its turn comes, sending the motors); ``reset(seed)`` puts robot and networks back to rest.
    ``modular`` and ``preprocessing`` replace the library's networks (e.g. an evolved one) with the same inputs
    and outputs; the modular controller's (I1, I2) of a walking behaviour can be changed through :attr:`inputs`."""

    def __init__(self, robot, controller: str, *, modular=None, preprocessing=None) -> None:
        from tasks import load_module

        if controller not in CONTROLLERS:
            raise SimulatorError(f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)}")
        name = robot.model.name
        if name not in _PREPROCESSING:
            raise SimulatorError(f"no modular controller for {name}")
        self.robot = robot
        self.controller = controller
        modular = modular or load_module(f"modular-controller-{name.removeprefix('amos-')}")
        self.modular = Executor(modular)
        self.hold = max(1, round(robot.rate_hz / _rate(modular, 25.6)))
        self.inputs = np.array(CONSTANT_INPUTS.get(controller, (-1.0, -1.0)))
        self.preprocessing = None
        if controller == "obstacle-avoidance":
            pre = preprocessing or load_module(_PREPROCESSING[name])
            if pre.n_inputs != robot.n_ir:
                raise SimulatorError(f"{pre.name} takes {pre.n_inputs} inputs but {name} has {robot.n_ir} IR sensors")
            self.preprocessing = Executor(pre)
            self.pre_every = max(1, round(robot.rate_hz / _rate(pre, 75.0)))
        self.motors = np.zeros(robot.n_motors)
        self._n_out = len(self.modular.network.outs)
        self._steps = 0
        self._sensors = None

    def reset(self, seed: int | None = None) -> None:
        self._sensors = self.robot.reset(seed)
        self.modular.reset()
        if self.preprocessing is not None:
            self.preprocessing.reset()
            self.inputs = np.array((-1.0, -1.0))
        self.motors[:] = 0.0
        self._steps = 0

    def step(self) -> np.ndarray:
        if self._sensors is None:
            self.reset()
        if self.preprocessing is not None and self._steps % self.pre_every == 0:
            out = self.preprocessing.step(self._sensors[: self.robot.n_ir])
            self.inputs = out[self.preprocessing.network.outs]
        if self._steps % self.hold == 0:
            self.motors[: self._n_out] = self.modular.step(self.inputs)[self.modular.network.outs]
        self._sensors = self.robot.step(self.motors)
        self._steps += 1
        return self._sensors


@dataclass
class SimResult:
    robot: str
    controller: str
    arena: str
    seconds: float
    seed: int
    trajectory: np.ndarray  # (T + 1, 3): x, y, unwrapped yaw (rad)
    collisions: int
    falls: int
    fell: bool
    arena_obj: object = field(default=None, repr=False)

    def summary(self) -> dict:
        xy = self.trajectory[:, :2]
        steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        displacement = float(np.linalg.norm(xy[-1] - xy[0]))
        x, y, yaw = self.trajectory[-1]
        return {
            "robot": self.robot, "controller": self.controller, "arena": self.arena, "seconds": self.seconds,
            "seed": self.seed, "path_length_m": float(steps.sum()), "displacement_m": displacement,
            "mean_speed_mps": displacement / self.seconds if self.seconds else 0.0,
            "final_pose": [float(x), float(y), math.degrees(float(yaw))],
            "heading_change_deg": math.degrees(float(yaw - self.trajectory[0, 2])),
            "collisions": self.collisions, "falls": self.falls, "fell": self.fell,
        }  # fmt: skip


def simulate(robot: str, controller: str, arena=None, seconds: float = 10.0, seed: int = 0,
             rate_hz: float = 75.0) -> SimResult:
    """One episode of ``controller`` on ``robot`` (in ``arena``: a built-in name, a file or None for bare ground).

    Collisions count contact events (a step with a contact between the robot and an obstacle or wall after a step
    without); falls count the times the machine turned upside down. The heading is unwrapped (turning twice around
    gives 720°)."""
    from yars_compat.arenas import load_arena
    from yars_compat.robot import Robot

    if robot not in ROBOTS:
        raise SimulatorError(f"unknown robot {robot!r}; choose one of {', '.join(ROBOTS)}")
    if controller not in CONTROLLERS:
        raise SimulatorError(f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)}")
    if not (seconds > 0 and math.isfinite(seconds)):
        raise SimulatorError(f"seconds must be a positive number, got {seconds}")
    arena_obj = None if arena is None else load_arena(arena)
    with Robot(robot, rate_hz=rate_hz, seed=seed, arena=arena_obj) as r:
        ctrl = ComposedController(r, controller)
        ctrl.reset(seed)
        p, c = r._p, r._client
        steps = int(round(seconds * r.rate_hz))
        traj = np.empty((steps + 1, 3))
        pos, yaw = r.base_position(), r.base_yaw()
        traj[0] = pos[0], pos[1], yaw
        collisions = falls = 0
        touching = upside = False
        for t in range(steps):
            ctrl.step()
            pos, new_yaw = r.base_position(), r.base_yaw()
            yaw += (new_yaw - yaw + math.pi) % (2 * math.pi) - math.pi
            traj[t + 1] = pos[0], pos[1], yaw
            now = any(p.getContactPoints(r.body, b, physicsClientId=c) for b in r.obstacle_bodies)
            collisions += now and not touching
            touching = now
            down = r.upside_down()
            falls += down and not upside
            upside = down
        name = arena if isinstance(arena, str) or arena is None else getattr(arena, "name", "arena")
        return SimResult(robot, controller, str(name or "none"), steps / r.rate_hz, seed, traj, int(collisions),
                         int(falls), bool(upside), arena_obj)


def plot_trajectory(result: SimResult, path) -> None:
    """Top view: the arena's walls and obstacles, the trajectory, start and end."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    from yars_compat.arenas import Box

    fig, ax = plt.subplots(figsize=(6, 6))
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
    ax.legend(loc="best", fontsize=8)
    fig.savefig(path, dpi=100)
    plt.close(fig)
