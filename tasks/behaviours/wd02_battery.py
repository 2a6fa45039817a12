"""AMOS-WD02's behaviour battery: one build of the machine and its controller through every test it is judged by.

The tests (each run independent and seeded):

- ``obstacles``: obstacle avoidance in `obstacles`, 120 s, per sensor seed: seconds in contact, runs that turned
  upside down at least once;
- ``fusion``: behaviour fusion in `fusion` from the arena's start, 120 s, per seed: stopped at the source, contacts;
- ``fusion-random``: the same from 16 random free start poses (at least 0.35 m from walls and obstacles, 0.8 m from
  the source; seed 0);
- ``tropism``: sound tropism from 33 start poses (0.45, 0.55, 0.65 m × bearings 0, ±30 … ±150°), 60 s: stopped
  within 20 cm (body to source), stopped anywhere, reached 20 cm;
- ``escape``: obstacle avoidance started inside `deadlock` (seeds 0–15) and `corner` (0–7), and from their arenas'
  starts (0–7), 60 s: escaped, and the escape times.

:func:`variant` builds the machine to judge: as shipped, or with the tail held, another backbone weight or turning
posture of the modular controller, the head sensors tilted otherwise, or IR readings that fold back.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, cast

import numpy as np

from tasks.behaviours.battery import escape_lines
from tasks.behaviours.machine import Machine
from tasks.behaviours.obstacles import contact_over_seeds, escape
from tasks.behaviours.sound import pose, source_arena
from tasks.make_controllers import wd02
from yars_compat.arenas import BUILTIN_DIR, Arena, parse_arena
from yars_compat.sensors import ir_mounts


def variant(
    tail: float | None = None,
    backbone: float | None = None,
    turn_posture: Mapping[int, float] | None = None,
    head_tilt: float | None = None,
    fold_back: bool = False,
) -> Machine:
    """AMOS-WD02 with the tail's tilt held at ``tail`` (−1 = 45° down) from the first step, the modular controller
    built with backbone weight ``backbone`` (0: the backbone held still) or with ``turn_posture``
    (``tasks.make_controllers``), the head IR sensors tilted ``head_tilt`` degrees up instead of 6°, and readings
    that fall again nearer than the sensors' minimum range (``fold_back``); as shipped where left out."""
    build: dict[str, Any] = {k: v for k, v in (("backbone", backbone), ("turn_posture", turn_posture)) if v is not None}
    mounts = None
    if head_tilt is not None or fold_back:
        mounts = ir_mounts("amos-wd02", head_tilt_deg=head_tilt, fold_back=fold_back)
    return Machine(
        "amos-wd02",
        ir_mounts=mounts,
        modular=wd02(**build) if build else None,
        held={} if tail is None else {"tail_tilt": float(tail)},
    )


TESTS = ("obstacles", "fusion", "fusion-random", "tropism", "escape")
TROPISM_POSES = tuple((d, b) for d in (0.45, 0.55, 0.65) for b in (0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150))
ESCAPES = tuple(
    [("deadlock", True, s) for s in range(16)]
    + [("corner", True, s) for s in range(8)]
    + [(a, False, s) for a in ("deadlock", "corner") for s in range(8)]
)


def _fusion_doc() -> dict[str, Any]:
    return cast(dict[str, Any], json.loads((BUILTIN_DIR / "fusion.json").read_text(encoding="utf-8")))


def _fusion_arena(start: tuple[float, float, float] | None) -> str | Arena:
    """`fusion` as built in, or with the robot starting at ``start`` (x, y, yaw in degrees)."""
    if start is None:
        return "fusion"
    x, y, yaw = start
    return parse_arena({**_fusion_doc(), "start": {"position": [x, y], "yaw_deg": yaw}}, name="fusion")


def random_fusion_starts(n: int = 16, seed: int = 2026) -> list[tuple[float, float, int]]:
    """``n`` start poses on free floor of `fusion`, drawn with ``seed``."""
    base = _fusion_doc()
    poses: list[tuple[float, float, int]]
    rng, poses = np.random.default_rng(seed), []

    def clear(x: float, y: float) -> bool:
        if abs(x) > 1.15 or abs(y) > 1.15:
            return False
        for o in base["obstacles"]:
            cx, cy = o["center"]
            if o["type"] == "cylinder":
                if math.hypot(x - cx, y - cy) < o["radius"] + 0.35:
                    return False
                continue
            a = math.radians(o["yaw_deg"])
            u = (x - cx) * math.cos(a) + (y - cy) * math.sin(a)
            v = -(x - cx) * math.sin(a) + (y - cy) * math.cos(a)
            if math.hypot(max(abs(u) - o["size"][0] / 2, 0), max(abs(v) - o["size"][1] / 2, 0)) < 0.35:
                return False
        sx, sy = base["sound_sources"][0]["position"]
        return math.hypot(x - sx, y - sy) > 0.8

    while len(poses) < n:
        x, y = rng.uniform(-1.15, 1.15, 2)
        if clear(x, y):
            poses.append((round(float(x), 2), round(float(y), 2), int(rng.integers(-180, 180))))
    return poses


def run(machine: Machine, job: tuple[Any, ...]) -> dict[str, Any]:
    """One run of the battery: (test, argument) -> its measurements."""
    test, arg = job
    if test == "obstacles":
        return contact_over_seeds(machine, seeds=(arg,))[0]
    if test in ("fusion", "fusion-random"):
        start, seed = (None, arg) if test == "fusion" else (arg, 0)
        s = machine.simulate("behavior-fusion", _fusion_arena(start), seconds=120.0, seed=seed).summary()
        return {"run": arg, "stopped": s["stopped"], "collisions": s["collisions"], "fell": s["fell"]}
    if test == "tropism":
        distance, bearing = TROPISM_POSES[arg]
        xy, yaw = pose(distance, bearing)
        s = machine.simulate("sound-tropism", source_arena(xy, yaw), seconds=60.0, seed=arg).summary()
        return {
            "pose": [distance, bearing],
            "stopped": s["stopped"],
            "final_m": s["final_source_distance_m"],
            "min_m": s["min_source_distance_m"],
            "collisions": s["collisions"],
        }
    arena, inside, seed = arg
    e = escape(machine, arena, max_seconds=60.0, seed=seed, inside=inside)
    return {
        "arena": arena,
        "inside": inside,
        "seed": seed,
        "trapped": e["trapped"],
        "escape_s": e["escape_s"],
        "collisions": e["collisions"],
    }


def jobs_for(test: str, seeds: Iterable[int]) -> list[tuple[Any, ...]]:
    """The runs of ``test``; ``seeds`` are the sensor seeds of ``obstacles`` and ``fusion``."""
    return {  # type: ignore[return-value]  # each entry is a list of (test, argument) tuples
        "obstacles": [(test, s) for s in seeds],
        "fusion": [(test, s) for s in seeds],
        "fusion-random": [(test, p) for p in random_fusion_starts()],
        "tropism": [(test, k) for k in range(len(TROPISM_POSES))],
        "escape": [(test, e) for e in ESCAPES],
    }[test]


def summarise(test: str, rows: Sequence[Mapping[str, Any]]) -> str:
    """The runs of ``test`` in one line (escapes: one per trap)."""
    if test == "obstacles":
        c, over = [r["contact_s"] for r in rows], sum(r["falls"] > 0 for r in rows)
        return (
            f"obstacles, {len(rows)} seeds: in contact median {statistics.median(c):.1f} s, mean "
            f"{statistics.mean(c):.1f} s; over 30 s: {sum(x > 30 for x in c)}; turned over: {over}"
        )
    if test in ("fusion", "fusion-random"):
        c = [r["collisions"] for r in rows]
        return (
            f"{test}, {len(rows)} runs: stopped at the source {sum(r['stopped'] for r in rows)}; contact events "
            f"median {statistics.median(c)}, mean {statistics.mean(c):.1f}; fell {sum(r['fell'] for r in rows)}"
        )
    if test == "tropism":
        within, stopped = sum(r["stopped"] and r["final_m"] <= 0.2 for r in rows), sum(r["stopped"] for r in rows)
        return (
            f"tropism, {len(rows)} poses: stopped within 20 cm {within}; stopped {stopped}; "
            f"reached 20 cm {sum(r['min_m'] <= 0.2 for r in rows)}"
        )
    traps = [(arena, inside) for arena in ("deadlock", "corner") for inside in (True, False)]
    return "\n".join(escape_lines(rows, traps, 60.0))
