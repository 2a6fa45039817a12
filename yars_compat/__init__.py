"""yars_compat — the walking machines AMOS-WD02 and AMOS-WD06 in PyBullet (YARS's role).

``Robot("amos-wd02")`` is a :class:`hinton.Simulator` (motors in, sensors out, one control step at
a time); ``load_model(name)`` gives a machine's generated URDF and joint table; ``load_arena(name or
path)`` an ``ens3.arena/1`` arena (docs/arenas.md) for ``Robot(..., arena=...)``. Importing the
package is cheap: PyBullet is loaded only when a robot is built (see docs/robots.md).
"""

from __future__ import annotations

__all__ = ["Arena", "ArenaError", "Robot", "arena_names", "load_arena", "load_model", "model_names", "parse_arena"]


def __getattr__(name: str):
    if name == "Robot":
        from yars_compat.robot import Robot

        return Robot
    if name in ("load_model", "model_names"):
        from yars_compat import models

        return getattr(models, name)
    if name in ("Arena", "ArenaError", "arena_names", "load_arena", "parse_arena"):
        from yars_compat import arenas

        return getattr(arenas, name)
    raise AttributeError(f"module 'yars_compat' has no attribute {name!r}")
