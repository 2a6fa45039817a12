"""The machine a behaviour is measured on: the shipped build of a walking machine, or a variant of it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ens3.neuromodule import NeuroModule
from tasks.controllers import ComposedController
from tasks.simulation import SimResult, simulate
from yars_compat.arenas import Arena
from yars_compat.robot import Robot
from yars_compat.sensors import IRMount


@dataclass(frozen=True)
class Machine:
    """``robot`` ("amos-wd02", "amos-wd06") as shipped, or with other IR sensors (``ir_mounts``, from
    :func:`yars_compat.sensors.ir_mounts`), another modular controller (``modular``, e.g. from
    ``tasks.make_controllers``) or idle joints held elsewhere (``held``, e.g. ``{"tail_tilt": -1.0}``).

    Every change is a parameter of the robot, sensor or controller that owns it, so a variant can be measured in any
    process (a battery's workers) without touching the shipped build."""

    robot: str = "amos-wd02"
    ir_mounts: tuple[IRMount, ...] | None = None
    modular: NeuroModule | None = None
    held: Mapping[str, float] = field(default_factory=dict)

    def build(self, seed: int = 0, arena: str | Arena | None = None, auditory: bool = False) -> Robot:
        """The robot, standing in ``arena``, its sensor noise seeded with ``seed``."""
        return Robot(self.robot, seed=seed, arena=arena, auditory=auditory, ir_mounts=self.ir_mounts)

    def controller(self, robot: Robot, name: str, preprocessing: NeuroModule | None = None) -> ComposedController:
        """The book's controller ``name`` on ``robot`` (built by :meth:`build`); ``preprocessing`` replaces the
        library's antenna network (an evolved one)."""
        return ComposedController(robot, name, modular=self.modular, preprocessing=preprocessing, held=self.held)

    def simulate(
        self,
        controller: str,
        arena: str | Path | Arena | dict[str, Any] | None = None,
        seconds: float = 10.0,
        seed: int = 0,
    ) -> SimResult:
        """One measured episode (:func:`tasks.simulation.simulate`) of this machine."""
        parts = {"modular": self.modular} if self.modular is not None else None
        return simulate(
            self.robot, controller, arena, seconds, seed, parts=parts, held=self.held, ir_mounts=self.ir_mounts
        )


def machine(robot: str | Machine) -> Machine:
    """``robot`` as a :class:`Machine` (a name: the shipped build)."""
    return robot if isinstance(robot, Machine) else Machine(robot)
