"""yars_compat — the walking machines AMOS-WD02 and AMOS-WD06 in PyBullet (YARS's role).

Robots, sensors and arenas arrive with the walking-machine issue; they will implement
:class:`hinton.Simulator` so that any network runs against them.
"""
