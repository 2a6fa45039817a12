"""yars_compat — the walking machines AMOS-WD02 and AMOS-WD06 in PyBullet (YARS's role).

``Robot("amos-wd02")`` is a :class:`hinton.Simulator` (motors in, sensors out, one control step at
a time); ``load_model(name)`` gives a machine's generated URDF and joint table; ``load_arena(name or
path)`` an ``ens3.arena/1`` arena (docs/arenas.md) for ``Robot(..., arena=...)``; ``record(controller, robot,
steps)`` steps any controller and records what the machine did (:class:`Recording`). The simulator knows no
experiment: the book's controllers that run on it are in :mod:`tasks`. Importing the package is cheap: PyBullet is
loaded only when a robot is built (see docs/robots.md). Importing it registers the Gymnasium environments
``ens3/AmosWD02-v0`` and ``ens3/AmosWD06-v0`` (yars_compat.gym_env) by entry point.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "GYM_ENVS",
    "AmosEnv",
    "Arena",
    "ArenaError",
    "Recording",
    "Robot",
    "arena_names",
    "load_arena",
    "load_model",
    "model_names",
    "parse_arena",
    "record",
]


GYM_ENVS = {"ens3/AmosWD02-v0": "amos-wd02", "ens3/AmosWD06-v0": "amos-wd06"}


def _register_gym_envs() -> None:
    """Register the Gymnasium environments (once) by entry point string; nothing happens without gymnasium."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # pragma: no cover - gymnasium is a core dependency
        return
    for env_id, model in GYM_ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point="yars_compat.gym_env:AmosEnv", kwargs={"model": model})


_register_gym_envs()


def __getattr__(name: str) -> Any:
    if name == "Robot":
        from yars_compat.robot import Robot

        return Robot
    if name in ("load_model", "model_names"):
        from yars_compat import models

        return getattr(models, name)
    if name in ("Recording", "record"):
        from yars_compat import recording

        return getattr(recording, name)
    if name == "AmosEnv":
        from yars_compat.gym_env import AmosEnv

        return AmosEnv
    if name in ("Arena", "ArenaError", "arena_names", "load_arena", "parse_arena"):
        from yars_compat import arenas

        return getattr(arenas, name)
    raise AttributeError(f"module 'yars_compat' has no attribute {name!r}")
