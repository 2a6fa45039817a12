"""Gymnasium environments ``ens3/AmosWD02-v0`` and ``ens3/AmosWD06-v0`` around :class:`yars_compat.Robot`.

Registered on ``import yars_compat`` by entry point string (this module, and PyBullet, load only on
``gymnasium.make``). Actions: one motor value per active joint in [−1, 1] (the robot's motor order); observations: the
robot's sensor vector in [−1, 1] (float32). Reward per step: the body middle's forward progress along the start
heading (m). Terminated when the machine is upside down; truncated after ``episode_steps`` control steps (default
750 = 10 s at 75 Hz). Options (``gymnasium.make`` keyword arguments): ``arena``, ``rate_hz``, ``substeps``,
``episode_steps``, ``ir_noise``, ``auditory``. See docs/robots.md.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from yars_compat.robot import Robot

if TYPE_CHECKING:
    from yars_compat.arenas import Arena

DEFAULT_EPISODE_STEPS = 750


class AmosEnv(gym.Env):
    """One walking machine as a Gymnasium environment (see the module docstring)."""

    # gymnasium.Env declares metadata an instance attribute, which __init__ sets for the robot's rate
    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        model: str = "amos-wd02",
        arena: str | Arena | None = None,
        rate_hz: float = 75.0,
        substeps: int = 4,
        episode_steps: int = DEFAULT_EPISODE_STEPS,
        ir_noise: float = 0.02,
        auditory: bool | dict[str, Any] = False,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (only None)")
        if (
            isinstance(episode_steps, bool)
            or not isinstance(episode_steps, (int, float))
            or not (1 <= episode_steps < 2**63 and int(episode_steps) == episode_steps)
        ):
            raise ValueError(f"episode_steps must be a positive integer, got {episode_steps!r}")
        self.render_mode = None
        self.episode_steps = int(episode_steps)
        self.robot = Robot(model, rate_hz=rate_hz, substeps=substeps, arena=arena, ir_noise=ir_noise, auditory=auditory)
        self.metadata = {"render_modes": [], "render_fps": self.robot.rate_hz}
        self.action_space = spaces.Box(-1.0, 1.0, (self.robot.n_motors,), dtype=np.float32)
        self.observation_space = spaces.Box(-1.0, 1.0, (self.robot.n_sensors,), dtype=np.float32)
        self._steps = 0
        self._position = np.zeros(2)
        self._heading = np.array([1.0, 0.0])

    def _observe(self, sensors: np.ndarray) -> np.ndarray:
        return cast(np.ndarray, np.clip(sensors, -1.0, 1.0).astype(np.float32))

    def _info(self) -> dict[str, Any]:
        info = {
            "time": self.robot.time,
            "position": self.robot.base_position()[:2].copy(),
            "yaw": self.robot.base_yaw(),
        }
        if self.robot.auditory is not None:
            info["auditory"] = self.robot.auditory_block.copy()
        return info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)} (set arena, rate and the rest in make())")
        sensors = self.robot.reset(int(self.np_random.integers(2**31 - 1)))
        self._steps = 0
        self._position = self.robot.base_position()[:2].copy()
        yaw = self.robot.base_yaw()
        self._heading = np.array([math.cos(yaw), math.sin(yaw)])
        return self._observe(sensors), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        sensors = self.robot.step(a)
        self._steps += 1
        position = self.robot.base_position()[:2].copy()
        reward = float(np.dot(position - self._position, self._heading))
        self._position = position
        terminated = bool(self.robot.upside_down())
        truncated = self._steps >= self.episode_steps
        return self._observe(sensors), reward, terminated, truncated, self._info()

    def close(self) -> None:
        robot = getattr(self, "robot", None)
        if robot is not None:
            robot.close()
