"""The book's behaviours measured in the simulator, on the shipped machines or on variants of them.

Every measurement is a deterministic (seeded) function of a :class:`Machine`, or of a machine's name for the shipped
build:

- :mod:`tasks.behaviours.locomotion`: speed against the VRN input (Fig. 5.33), the gait, turning and walking
  backward (Fig. 6.16), how much the trunk rocks;
- :mod:`tasks.behaviours.obstacles`: contact among obstacles over sensor seeds, escaping corners, dead ends and
  corridors, AMOS-WD06 among chair legs;
- :mod:`tasks.behaviours.sound`: detection against distance (Table 6.1), sound tropism, behaviour fusion;
- :mod:`tasks.behaviours.wd02_battery`, :mod:`tasks.behaviours.wd06_battery`: a machine judged on many seeded runs
  of several behaviours at once, spread over worker processes (:func:`tasks.behaviours.battery.run_battery`).

``python benchmarks/behaviours.py`` prints the measurements as tables, ``benchmarks/wd02_battery.py`` and
``benchmarks/wd06_battery.py`` run the batteries of a variant (docs/robots.md).
"""

from tasks.behaviours.machine import Machine, machine

__all__ = ["Machine", "machine"]
