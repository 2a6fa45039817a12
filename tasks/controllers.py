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
- ``sound-tropism``: the action of :mod:`tasks.fusion` for the auditory channel alone, or Stop;
- ``behavior-fusion``: the action of table 5.1 over both channels under the Om/Cm schedule, or Stop.

Joints the controller has no output for (tail; WD06's backbone) are held in the middle. :class:`NetworkController`
runs any network on the raw sensors instead. :func:`tasks.simulation.simulate` runs an episode and measures it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ens3.errors import SimulatorError
from ens3.neuromodule import NeuroModule
from hinton.executor import Executor
from tasks import fusion
from tasks.library import load_module

if TYPE_CHECKING:  # the simulator is loaded on first use
    from yars_compat.robot import Robot

#: the modular controller's (I1, I2) for the walking behaviours: I1 = +1 (an obstacle on the right) reverses the
#: left legs, so the machine turns left
CONSTANT_INPUTS = {"forward": (-1.0, -1.0), "backward": (1.0, 1.0), "left": (1.0, -1.0), "right": (-1.0, 1.0)}
CONTROLLERS = tuple(CONSTANT_INPUTS) + ("obstacle-avoidance", "sound-tropism", "behavior-fusion")
ROBOTS = ("amos-wd02", "amos-wd06")
PREPROCESSING = {"amos-wd02": "antenna-2", "amos-wd06": "antenna-6"}
_USES_IR = ("obstacle-avoidance", "behavior-fusion")
#: the controllers that need the stereo auditory sensor
HEARS = ("sound-tropism", "behavior-fusion")
#: a filtered auditory channel counts as hearing the tone when its output went above this in the control period
#: (the evolved network's output swings up to ≈ +1 while a low-frequency tone is present, stays ≈ −1 otherwise)
DETECTION_THRESHOLD = 0.5


def steps_per_update(module: NeuroModule, robot_rate_hz: float, default_hz: float) -> int:
    """Robot steps per update of ``module``: round(robot rate / the module's ``rate_hz`` meta, else ``default_hz``);
    its outputs are held in between."""
    rate = module.meta.get("rate_hz") or default_hz
    return max(1, round(robot_rate_hz / float(rate)))


class Hearing:
    """The auditory signal processing on the stereo sensor's samples (columns right, left).

    :meth:`listen` runs one control period's block through ``auditory-signal-processing`` sample by sample and sets
    :attr:`detected` (either filtered channel above :data:`DETECTION_THRESHOLD` in the block), :attr:`ar` and
    :attr:`al` (the table's ±1: the sound-direction output of that side positive while the tone is heard) and
    :attr:`amplitude` (each channel's amplitude on the book's scale, :func:`tasks.fusion.book_amplitude`)."""

    def __init__(self, module: NeuroModule | None = None) -> None:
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
    ``stop_threshold`` default to the book's. ``held`` (joint name → motor command in [−1, 1]) holds joints the
    modular controller has no output for (tail, WD06's backbone) elsewhere than in the middle of their range, from
    the first step (e.g. ``{"tail_tilt": -1.0}``: the tail 45° down). After each step :attr:`action`
    (sound-tropism, behavior-fusion), :attr:`mode` ("Om"/"Cm", behavior-fusion) and :attr:`stopping` tell what the
    fusion decided."""

    preprocessing: Executor | None
    hearing: Hearing | None
    action: str | None
    mode: str | None
    _sensors: np.ndarray | None  # None until the first reset

    def __init__(
        self,
        robot: Robot,
        controller: str,
        *,
        modular: NeuroModule | None = None,
        preprocessing: NeuroModule | None = None,
        hearing: NeuroModule | None = None,
        schedule: fusion.Schedule | None = None,
        stop_threshold: float = fusion.STOP_THRESHOLD,
        held: Mapping[str, float] | None = None,
    ) -> None:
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
        if controller in HEARS:
            if robot.auditory is None:
                raise SimulatorError(
                    f"the {controller} controller needs the stereo auditory sensor: build the robot with auditory=True"
                )
            self.hearing = Hearing(hearing)
        self.schedule = schedule or fusion.Schedule()
        self.stop_threshold = float(stop_threshold)
        self._n_out = len(self.modular.network.outs)
        self._rest = _rest_commands(robot, self._n_out, held or {})
        self.motors = self._rest.copy()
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
        self.motors[:] = self._rest
        self._steps = 0
        self.action, self.mode, self.stopping = None, None, False

    def step(self) -> np.ndarray:
        if self._sensors is None:
            self.reset()
        assert self._sensors is not None  # reset() read them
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


def _rest_commands(robot: Robot, driven: int, held: Mapping[str, float]) -> np.ndarray:
    """Every motor's command while the controller does not drive it: 0 (the middle of its range), or ``held``'s."""
    rest = np.zeros(robot.n_motors)
    names = [joint.name for joint in robot.model.joints]
    for name, command in held.items():
        if name not in names:
            raise SimulatorError(f"{robot.model.name} has no joint {name!r} to hold; its joints: {', '.join(names)}")
        k = names.index(name)
        if k < driven:
            raise SimulatorError(f"joint {name!r} is driven by the modular controller (motor M{k}): it cannot be held")
        if not -1.0 <= float(command) <= 1.0:
            raise SimulatorError(f"a held motor command is in [-1, 1], got {command!r} for {name!r}")
        rest[k] = float(command)
    return rest


class NetworkController:
    """Any network on the robot: its k inputs read the first k sensors (robot.sensor_names: IR, joint angles,
    upside-down), its m outputs drive the first m motors (the rest held in the middle); stepped every
    round(robot rate / the network's ``rate_hz`` meta) robot steps, outputs held in between."""

    _sensors: np.ndarray | None  # None until the first reset

    def __init__(self, robot: Robot, module: NeuroModule) -> None:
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
        assert self._sensors is not None  # reset() read them
        if self._steps % self.hold == 0:
            self.motors[: self._n_out] = self.network.step(self._sensors[: self._n_in])[self.network.network.outs]
        self._sensors = self.robot.step(self.motors)
        self._steps += 1
        return self._sensors
