"""The book's controllers composed from library modules and run against a :class:`yars_compat.Robot` (docs/robots.md,
docs/controllers.md).

:class:`ComposedController` steps its networks with :class:`hinton.Executor`, each at its own rate: the modular
controller (``modular-controller-wd02`` / ``-wd06``, 25.6 Hz in its meta) every ``hold`` robot steps (3 at the
robot's 75 Hz, i.e. 25 Hz; its outputs are held in between); the antenna preprocessing (``antenna-2`` on WD02's two
head IR sensors, ``antenna-6`` on WD06's six) every robot step (75 Hz); the auditory signal processing
(``auditory-signal-processing``: the evolved advanced auditory network on each microphone feeding the sound-direction
network) on every ≈ 2 kHz sample of the stereo auditory sensor. What reaches the modular controller's inputs I1, I2:

- ``forward`` / ``backward`` / ``left`` / ``right``: constants (:data:`CONSTANT_INPUTS`);
- ``obstacle-avoidance``: the antenna preprocessing's outputs O1 (right), O2 (left);
- ``sound-tropism``: the action of :mod:`yars_compat.fusion` for the auditory channel alone, or Stop;
- ``behavior-fusion``: the action of table 5.1 over both channels under the Om/Cm schedule, or Stop.

Joints the controller has no output for (tail; WD06's backbone) are held in the middle. :class:`NetworkController`
runs any network on the raw sensors instead. :func:`simulate` runs an episode and measures it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ens3.errors import SimulatorError
from ens3.files import save_figure
from hinton.executor import Executor
from yars_compat import fusion

#: the modular controller's (I1, I2) for the walking behaviours: I1 = +1 (an obstacle on the right) reverses the
#: left legs, so the machine turns left
CONSTANT_INPUTS = {"forward": (-1.0, -1.0), "backward": (1.0, 1.0), "left": (1.0, -1.0), "right": (-1.0, 1.0)}
CONTROLLERS = tuple(CONSTANT_INPUTS) + ("obstacle-avoidance", "sound-tropism", "behavior-fusion")
ROBOTS = ("amos-wd02", "amos-wd06")
PREPROCESSING = {"amos-wd02": "antenna-2", "amos-wd06": "antenna-6"}
_USES_IR = ("obstacle-avoidance", "behavior-fusion")
_HEARS = ("sound-tropism", "behavior-fusion")
#: a filtered auditory channel counts as hearing the tone when its output went above this in the control period
#: (the evolved network's output swings up to ≈ +1 while a low-frequency tone is present, stays ≈ −1 otherwise)
DETECTION_THRESHOLD = 0.5
#: the longest episode :func:`simulate` runs, in simulated seconds (a day: ≈ 40 bytes of record per control step)
MAX_SECONDS = 86_400.0


def steps_per_update(module, robot_rate_hz: float, default_hz: float) -> int:
    """Robot steps per update of ``module``: round(robot rate / the module's ``rate_hz`` meta, else ``default_hz``);
    its outputs are held in between."""
    rate = module.meta.get("rate_hz") or default_hz
    return max(1, round(robot_rate_hz / float(rate)))


class Hearing:
    """The auditory signal processing on the stereo sensor's samples (columns right, left).

    :meth:`listen` runs one control period's block through ``auditory-signal-processing`` sample by sample and sets
    :attr:`detected` (either filtered channel above :data:`DETECTION_THRESHOLD` in the block), :attr:`ar` and
    :attr:`al` (the table's ±1: the sound-direction output of that side positive while the tone is heard) and
    :attr:`amplitude` (each channel's amplitude on the book's scale, :func:`yars_compat.fusion.book_amplitude`)."""

    def __init__(self, module=None) -> None:
        from tasks import load_module

        module = module or load_module("auditory-signal-processing")
        labels = module.labels()
        try:
            self._filters = [labels.index("O1R"), labels.index("O1L")]
            self._direction = [labels.index("O1"), labels.index("O2")]
        except ValueError:
            raise SimulatorError(
                f"{module.name}: the auditory network needs neurons O1R, O1L (filters) and O1, O2 (direction)"
            ) from None
        self.network = Executor(module)
        self.reset()

    def reset(self) -> None:
        self.network.reset()
        self.detected = False
        self.ar = self.al = -1
        self.amplitude = np.full(2, -1.0)

    def listen(self, block: np.ndarray) -> None:
        if len(block) == 0:
            return
        out = self.network.run(block)
        self.detected = bool(out[:, self._filters].max() > DETECTION_THRESHOLD)
        right, left = out[-1, self._direction]
        self.ar = fusion.binary(right) if self.detected else -1
        self.al = fusion.binary(left) if self.detected else -1
        self.amplitude = fusion.book_amplitude(block)


class ComposedController:
    """``ComposedController(robot, "forward" | … | "behavior-fusion")`` (:data:`CONTROLLERS`).

    ``step()`` advances the robot one control step (reading its sensors for the preprocessing, stepping each
    network when its turn comes, sending the motors); ``reset(seed)`` puts robot and networks back to rest.
    ``modular``, ``preprocessing`` and ``hearing`` (the auditory signal processing) replace the library's networks
    (e.g. an evolved one) with the same inputs and outputs; the modular controller's (I1, I2) of a walking behaviour
    can be changed through :attr:`inputs`.
    The hearing controllers need a robot built with ``auditory=True``; ``schedule`` (behavior-fusion) and
    ``stop_threshold`` default to the book's. After each step :attr:`action` (sound-tropism, behavior-fusion),
    :attr:`mode` ("Om"/"Cm", behavior-fusion) and :attr:`stopping` tell what the fusion decided."""

    def __init__(
        self,
        robot,
        controller: str,
        *,
        modular=None,
        preprocessing=None,
        hearing=None,
        schedule: fusion.Schedule | None = None,
        stop_threshold: float = fusion.STOP_THRESHOLD,
    ) -> None:
        from tasks import load_module

        if controller not in CONTROLLERS:
            raise SimulatorError(f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)}")
        name = robot.model.name
        if name not in PREPROCESSING:
            raise SimulatorError(f"no modular controller for {name}")
        self.robot = robot
        self.controller = controller
        modular = modular or load_module(f"modular-controller-{name.removeprefix('amos-')}")
        self.modular = Executor(modular)
        self.hold = steps_per_update(modular, robot.rate_hz, 25.6)
        self.inputs = np.array(CONSTANT_INPUTS.get(controller, (-1.0, -1.0)))
        self.preprocessing = None
        if controller in _USES_IR:
            pre = preprocessing or load_module(PREPROCESSING[name])
            if pre.n_inputs != robot.n_ir:
                raise SimulatorError(f"{pre.name} takes {pre.n_inputs} inputs but {name} has {robot.n_ir} IR sensors")
            self.preprocessing = Executor(pre)
            self.pre_every = steps_per_update(pre, robot.rate_hz, 75.0)
        self.hearing = None
        if controller in _HEARS:
            if robot.auditory is None:
                raise SimulatorError(
                    f"the {controller} controller needs the stereo auditory sensor: build the robot with auditory=True"
                )
            self.hearing = Hearing(hearing)
        self.schedule = schedule or fusion.Schedule()
        self.stop_threshold = float(stop_threshold)
        self.motors = np.zeros(robot.n_motors)
        self._n_out = len(self.modular.network.outs)
        self._ir = np.array((-1.0, -1.0))
        self._steps = 0
        self._sensors = None
        self.action, self.mode, self.stopping = None, None, False

    def reset(self, seed: int | None = None, start: tuple[float, float, float] | None = None) -> None:
        self._sensors = self.robot.reset(seed, start)
        self.modular.reset()
        if self.preprocessing is not None:
            self.preprocessing.reset()
            self._ir = np.array((-1.0, -1.0))
        if self.hearing is not None:
            self.hearing.reset()
        self.motors[:] = 0.0
        self._steps = 0
        self.action, self.mode, self.stopping = None, None, False

    def step(self) -> np.ndarray:
        if self._sensors is None:
            self.reset()
        if self.preprocessing is not None and self._steps % self.pre_every == 0:
            out = self.preprocessing.step(self._sensors[: self.robot.n_ir])
            self._ir = out[self.preprocessing.network.outs]
        if self.hearing is not None:
            self.hearing.listen(self.robot.auditory_block)
        if self._steps % self.hold == 0:
            self.motors[: self._n_out] = self.modular.step(self._fused_inputs())[self.modular.network.outs]
        self._sensors = self.robot.step(self.motors)
        self._steps += 1
        return self._sensors

    @property
    def ir_outputs(self) -> np.ndarray:
        """The antenna preprocessing's outputs (O1 right, O2 left; > 0: turn away from that side) as of its last
        update; (−1, −1) for a controller without it."""
        return self._ir.copy()

    def _fused_inputs(self) -> np.ndarray:
        """I1, I2 for the modular controller's next step."""
        if self.hearing is None:
            return self._ir if self.preprocessing is not None else self.inputs
        h = self.hearing
        self.stopping = bool(h.amplitude.max() > self.stop_threshold)
        irr, irl = (fusion.binary(v) for v in self._ir)
        self.mode = self.schedule.mode(self.robot.time) if self.controller == "behavior-fusion" else "Cm"
        self.action = fusion.fuse(irr, irl, h.ar, h.al, self.mode, self.stopping)
        return np.array(fusion.ACTIONS[self.action])


class NetworkController:
    """Any network on the robot: its k inputs read the first k sensors (robot.sensor_names: IR, joint angles,
    upside-down), its m outputs drive the first m motors (the rest held in the middle); stepped every
    round(robot rate / the network's ``rate_hz`` meta) robot steps, outputs held in between."""

    def __init__(self, robot, module) -> None:
        n_in, n_out = module.n_inputs, module.n_outputs
        if n_in > robot.n_sensors:
            raise SimulatorError(
                f"{module.name or 'the network'} has {n_in} inputs but {robot.model.name} has only "
                f"{robot.n_sensors} sensors"
            )
        if n_out > robot.n_motors:
            raise SimulatorError(
                f"{module.name or 'the network'} has {n_out} outputs but {robot.model.name} has only "
                f"{robot.n_motors} motors"
            )
        self.robot = robot
        self.network = Executor(module)
        self.hold = steps_per_update(module, robot.rate_hz, robot.rate_hz)
        self.motors = np.zeros(robot.n_motors)
        self._n_in, self._n_out = n_in, n_out
        self._steps = 0
        self._sensors = None
        self.action, self.mode, self.stopping = None, None, False

    def reset(self, seed: int | None = None, start: tuple[float, float, float] | None = None) -> None:
        self._sensors = self.robot.reset(seed, start)
        self.network.reset()
        self.motors[:] = 0.0
        self._steps = 0

    def step(self) -> np.ndarray:
        if self._sensors is None:
            self.reset()
        if self._steps % self.hold == 0:
            self.motors[: self._n_out] = self.network.step(self._sensors[: self._n_in])[self.network.network.outs]
        self._sensors = self.robot.step(self.motors)
        self._steps += 1
        return self._sensors


#: ``stopped`` means: within NEAR_M of a sound source at the end, and at rest: the body middle's mean position over
#: the last REST_SECONDS and over the REST_SECONDS before differ by less than REST_M (means, because a stopped machine
#: still sways with its basal joints)
NEAR_M = 0.3
REST_M = 0.02
REST_SECONDS = 1.0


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


def record(controller, robot, steps: int, each_step=None) -> Recording:
    """Step ``controller`` (already reset) ``steps`` times and record what happened; ``each_step(t)`` is called
    after step t (for measurements of one's own, a video, real-time pacing)."""
    p, client = robot._p, robot._client
    obstacles = set(robot.obstacle_bodies)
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
        if obstacles:
            links = [c[3] for c in p.getContactPoints(bodyA=robot.body, physicsClientId=client) if c[2] in obstacles]
            contact[t] = bool(links)
            leg_contact[t] = any(link in robot.leg_links for link in links)
        upside[t] = robot.upside_down()
        if each_step is not None:
            each_step(t)
    sources = robot.arena.sound_sources if robot.arena is not None else ()
    return Recording(
        trajectory, contact, upside, robot.rate_hz, tuple(sources[0].position) if sources else None, leg_contact
    )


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
    source_distance: np.ndarray | None = None  # (T + 1,): nearest source to the robot's nearest point (m)
    arena_obj: object = field(default=None, repr=False)
    leg_collisions: int = 0  # the contact events of the legs alone (a part of ``collisions``'s contacts)

    def summary(self) -> dict:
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
    controller,
    arena=None,
    seconds: float = 10.0,
    seed: int = 0,
    rate_hz: float = 75.0,
    *,
    parts: dict | None = None,
    gui: bool = False,
    video=None,
) -> SimResult:
    """One episode of ``controller`` (a name in :data:`CONTROLLERS` or a NeuroModule run by
    :class:`NetworkController`) on ``robot`` in ``arena`` (a built-in name, a file, an Arena, or None for bare
    ground). ``parts`` replaces networks of a named controller (``modular``, ``preprocessing``, ``hearing``: see
    :class:`ComposedController`), e.g. by an evolved one. ``gui`` shows it in PyBullet's window in real time (needs
    a display); ``video`` (.mp4 or .gif) renders it headless.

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
    hears = named and controller in _HEARS
    with Robot(robot, rate_hz=rate_hz, seed=seed, arena=arena_obj, auditory=hears, gui=gui) as r:
        steps = round(seconds * r.rate_hz) if 0 < seconds <= MAX_SECONDS else 0  # whole control steps
        if steps < 1:
            raise SimulatorError(
                f"seconds must be at least one control step ({1 / r.rate_hz:.4g} s at "
                f"{r.rate_hz:g} Hz) and at most {MAX_SECONDS:g} (a day), got {seconds}"
            )
        ctrl = ComposedController(r, controller, **(parts or {})) if named else NetworkController(r, controller)
        ctrl.reset(seed)
        p, c = r._p, r._client
        sources = arena_obj.sound_sources if arena_obj is not None else ()
        ear = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.001, height=2.0, physicsClientId=c) if sources else None

        def source_distance() -> float:  # 0, not PyBullet's negative penetration, with the source under the body
            return max(
                0.0,
                min(
                    min(
                        point[8]
                        for point in p.getClosestPoints(
                            bodyA=r.body,
                            bodyB=-1,
                            distance=100.0,
                            collisionShapeB=ear,
                            collisionShapePositionB=[s.position[0], s.position[1], 1.0],
                            physicsClientId=c,
                        )
                    )
                    for s in sources
                ),
            )

        recorder = VideoRecorder(r, video) if video is not None else None
        distance = np.full(steps + 1, np.nan) if sources else None
        if sources:
            distance[0] = source_distance()
        started = time.perf_counter()

        def each_step(t: int) -> None:
            if sources:
                distance[t + 1] = source_distance()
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
        label = controller if named else (getattr(controller, "name", "") or "network")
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


def plot_trajectory(result: SimResult, path) -> None:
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
