"""The sound behaviours, measured: detection against distance (Table 6.1), sound tropism from 10 start poses, and
behaviour fusion in the `fusion` arena. Deterministic (seeded).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from tasks.behaviours.machine import Machine, machine
from tasks.controllers import Hearing
from yars_compat.arenas import Arena, parse_arena

SOURCE = (0.0, 0.0)


def source_arena(
    start_xy: Sequence[float], yaw_deg: float, on: Sequence[Sequence[float]] = ((0.0, 3600.0),), post: bool = True
) -> Arena:
    """Flat ground without walls, a 200 Hz source at the origin on a thin post, the robot at a start pose."""
    obstacles = [{"type": "cylinder", "center": list(SOURCE), "radius": 0.02, "height": 0.3}] if post else []
    return parse_arena(
        {
            "format": "ens3.arena/1",
            "size": [6.0, 6.0],
            "walls": False,
            "obstacles": obstacles,
            "sound_sources": [
                {"position": list(SOURCE), "frequency_hz": 200.0, "amplitude": 1.0, "on": [list(i) for i in on]}
            ],
            "start": {"position": list(start_xy), "yaw_deg": yaw_deg},
        },
        name="source",
    )


def pose(distance: float, bearing_deg: float) -> tuple[tuple[float, float], float]:
    """A start pose ``distance`` from the source with the source at ``bearing_deg`` (counter-clockwise from the
    heading; +90 = on the left)."""
    heading = 0.0
    angle = math.radians(heading + bearing_deg)
    return (SOURCE[0] - distance * math.cos(angle), SOURCE[1] - distance * math.sin(angle)), heading


def detection(robot: str | Machine = "amos-wd02", seconds: float = 2.0) -> dict[str, Any]:
    """Table 6.1: the machine standing at 40 / 60 / 80 cm (body middle to source) with the source at six bearings
    (±30°, ±90°, ±150°); a detection is the tone heard at the end of ``seconds``; ``side`` counts the detections
    that also tell the source's side (the diagonal microphones hear a source behind-left first on the right)."""
    m = machine(robot)
    rows, sides = {}, {}
    for distance in (0.4, 0.6, 0.8):
        correct = side = 0
        bearings = (30.0, -30.0, 90.0, -90.0, 150.0, -150.0)
        for k, bearing in enumerate(bearings):
            xy, yaw = pose(distance, bearing)
            with m.build(k, source_arena(xy, yaw, post=False), auditory=True) as r:
                hearing = Hearing()
                r.reset(k)
                for _ in range(int(seconds * r.rate_hz)):
                    r.step(np.zeros(r.n_motors))
                    hearing.listen(r.auditory_block)
                left = bearing > 0
                correct += hearing.detected
                side += hearing.detected and (hearing.al, hearing.ar) == ((1, -1) if left else (-1, 1))
        rows[f"{distance * 100:.0f} cm"] = correct / len(bearings)
        sides[f"{distance * 100:.0f} cm"] = side / len(bearings)
    return {
        "robot": m.robot,
        "detection_rate": rows,
        "side_correct_rate": sides,
        "book": {"40 cm": 1.0, "60 cm": 0.67, "80 cm": 0.0},
    }


def tropism(robot: str | Machine = "amos-wd02", seconds: float = 60.0) -> dict[str, Any]:
    """Sound tropism from 10 start poses (0.5–0.9 m from the source at bearings −135°…+135°): reached (nearest point
    of the body within 20 cm of the source) and stopped there (at rest, ≤ 20 cm at the end)."""
    poses = [
        (0.5, 0),
        (0.6, 45),
        (0.6, -45),
        (0.7, 90),
        (0.7, -90),
        (0.8, 20),
        (0.8, -20),
        (0.9, 0),
        (0.6, 135),
        (0.6, -135),
    ]
    m = machine(robot)
    runs = []
    for k, (distance, bearing) in enumerate(poses):
        xy, yaw = pose(distance, bearing)
        res = m.simulate("sound-tropism", source_arena(xy, yaw), seconds=seconds, seed=k)
        s = res.summary()
        assert res.source_distance is not None  # the arena has a sound source
        reach = np.flatnonzero(res.source_distance <= 0.2)
        runs.append(
            {
                "start_distance_m": distance,
                "bearing_deg": bearing,
                "min_distance_m": round(s["min_source_distance_m"], 3),
                "final_distance_m": round(s["final_source_distance_m"], 3),
                "reached_s": round(reach[0] / 75.0, 1) if len(reach) else None,
                "stopped_within_20cm": bool(s["stopped"] and s["final_source_distance_m"] <= 0.2),
                "collisions": s["collisions"],
            }
        )
    return {
        "robot": m.robot,
        "seconds": seconds,
        "runs": runs,
        "reached": sum(r["reached_s"] is not None for r in runs),
        "stopped_within_20cm": sum(r["stopped_within_20cm"] for r in runs),
    }


def fusion(
    robot: str | Machine = "amos-wd02", seconds: float = 120.0, seeds: Iterable[int] = (0, 1, 2)
) -> dict[str, Any]:
    """Behaviour fusion in the `fusion` arena (obstacles; the source switched on at 15 s)."""
    m = machine(robot)
    runs = []
    for seed in seeds:
        res = m.simulate("behavior-fusion", "fusion", seconds=seconds, seed=seed)
        s = res.summary()
        assert res.source_distance is not None  # the arena has a sound source
        reach = np.flatnonzero(res.source_distance <= 0.2)
        runs.append(
            {
                "seed": seed,
                "collisions": s["collisions"],
                "path_length_m": round(s["path_length_m"], 2),
                "reached_s": round(reach[0] / 75.0, 1) if len(reach) else None,
                "final_distance_m": round(s["final_source_distance_m"], 3),
                "stopped": s["stopped"],
            }
        )
    return {"robot": m.robot, "seconds": seconds, "runs": runs}
