"""yars_compat — the walking machines AMOS-WD02 and AMOS-WD06 in PyBullet (YARS's role).

``Robot("amos-wd02")`` is a :class:`hinton.Simulator` (motors in, sensors out, one control step at
a time); ``load_model(name)`` gives a machine's generated URDF and joint table. Importing the
package is cheap: PyBullet is loaded only when a robot is built (see docs/robots.md).
"""

from __future__ import annotations

__all__ = ["Robot", "load_model", "model_names"]


def __getattr__(name: str):
    if name == "Robot":
        from yars_compat.robot import Robot

        return Robot
    if name in ("load_model", "model_names"):
        from yars_compat import models

        return getattr(models, name)
    raise AttributeError(f"module 'yars_compat' has no attribute {name!r}")
