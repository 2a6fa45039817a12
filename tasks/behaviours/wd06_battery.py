"""AMOS-WD06's behaviour battery: one build of its obstacle avoidance among chair legs, obstacles and traps.

The tests (each run independent and seeded):

- ``chair``: obstacle avoidance in `chair-legs`, 60 s, per sensor seed: contact events of a leg link with a chair or
  desk leg, and whether the head was pinned on one (body contact in more than 1500 steps);
- ``obstacles``: obstacle avoidance in `obstacles`, 120 s, per sensor seed: contact events;
- ``escape``: started inside `deadlock` (seeds 0–7), `corner` and `corridor` (0–3), and from the `deadlock` and
  `corner` arenas' starts (0–3), up to the escape seconds: escaped, and the escape times.

:func:`variant` builds the machine to judge: as shipped, or with other weights of the modular controller or other
angles of the IR sensors.
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from tasks.behaviours.battery import escape_lines
from tasks.behaviours.machine import Machine
from tasks.behaviours.obstacles import chair_legs, contact_over_seeds, escape
from tasks.make_controllers import wd06
from yars_compat.sensors import ir_mounts


def variant(
    thoracic_gain: float | None = None,
    basal: float | None = None,
    distal: float | None = None,
    head_angle: float | None = None,
    leg_angles: Sequence[float] | None = None,
) -> Machine:
    """AMOS-WD06 with the modular controller's thoracic weights ±``thoracic_gain`` instead of ±0.4 (0.4 walks at the
    book's ≈ 0.07 m/s, 1 twice as fast), basal and distal weights ±``basal`` and ±``distal`` instead of 0.45 and −0.2
    (a negative distal weight flexes the tibia while the leg is up), the head IR sensors ``head_angle`` degrees to
    either side instead of 15°, and the front and middle leg sensors ``leg_angles`` (front, middle) degrees outward
    instead of 45°; as shipped where left out. The build before the shipped one was
    ``variant(1.0, 0.3, 0.3, 25.0, (30.0, 30.0))``."""
    weights = (("thoracic_gain", thoracic_gain), ("basal", basal), ("distal", distal))
    build: dict[str, Any] = {k: float(v) for k, v in weights if v is not None}
    mounts = None
    if head_angle is not None or leg_angles is not None:
        legs = None if leg_angles is None else (float(leg_angles[0]), float(leg_angles[1]))
        mounts = ir_mounts("amos-wd06", head_angle_deg=head_angle, leg_angles_deg=legs)
    return Machine("amos-wd06", ir_mounts=mounts, modular=wd06(**build) if build else None)


TESTS = ("chair", "obstacles", "escape")
TRAPS = (("deadlock", True), ("corner", True), ("corridor", True), ("deadlock", False), ("corner", False))
#: body contact steps beyond which the head counts as pinned on a post (a third of a 60 s run)
PINNED_STEPS = 1500


def run(machine: Machine, job: tuple[Any, ...]) -> dict[str, Any]:
    """One run of the battery: (test, argument, escape seconds) -> its measurements."""
    test, arg, escape_seconds = job
    if test == "chair":
        c = chair_legs(machine, seconds=60.0, seed=arg)
        return {"seed": arg, "leg_events": c["leg_contact_events"], "pinned": c["body_contact_steps"] > PINNED_STEPS}
    if test == "obstacles":
        (row,) = contact_over_seeds(machine, seeds=(arg,))
        return {"seed": arg, "collisions": row["collisions"], "falls": row["falls"]}
    arena, inside, seed = arg
    e = escape(machine, arena, max_seconds=escape_seconds, seed=seed, inside=inside)
    return {"arena": arena, "inside": inside, "seed": seed, "trapped": e["trapped"], "escape_s": e["escape_s"]}


def escapes(seeds: Iterable[int] | None = None) -> list[tuple[str, bool, int]]:
    """The escape runs (arena, started inside, seed): ``seeds`` for each trap, or by default 0–7 from inside the
    dead end and 0–3 for the others."""
    return [
        (arena, inside, s)
        for arena, inside in TRAPS
        for s in (seeds if seeds is not None else range(8 if (arena, inside) == ("deadlock", True) else 4))
    ]


def jobs_for(
    test: str, seeds: Iterable[int], escape_seconds: float = 150.0, escape_seeds: Iterable[int] | None = None
) -> list[tuple[Any, ...]]:
    """The runs of ``test``: ``seeds`` are the sensor seeds of ``chair`` and ``obstacles``, ``escape_seeds`` those
    of every escape run instead of the defaults (:func:`escapes`)."""
    args = escapes(escape_seeds) if test == "escape" else seeds
    return [(test, a, escape_seconds) for a in args]


def summarise(test: str, rows: Sequence[Mapping[str, Any]], escape_seconds: float = 150.0) -> str:
    """The runs of ``test`` in one line (escapes: one per trap)."""
    if test == "chair":
        events = [r["leg_events"] for r in rows]
        return (
            f"chair, {len(rows)} seeds: leg contact events median {statistics.median(events):g}, most "
            f"{max(events)}; runs without {sum(e == 0 for e in events)}; "
            f"head pinned {sum(r['pinned'] for r in rows)}"
        )
    if test == "obstacles":
        c = [r["collisions"] for r in rows]
        return (
            f"obstacles, {len(rows)} seeds: contact events {sum(c)} in all, most {max(c)}; "
            f"turned over {sum(r['falls'] > 0 for r in rows)}"
        )
    return "\n".join(escape_lines(rows, TRAPS, escape_seconds))
