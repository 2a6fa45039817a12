"""Obstacle avoidance, measured: contacts among obstacles, escaping traps, and AMOS-WD06 among chair legs.

- :func:`obstacles`: obstacle avoidance against walking straight on, in ``obstacles``: contact events, path, falls.
- :func:`contact_over_seeds`: obstacle avoidance in ``obstacles`` over several sensor-noise seeds: seconds with a
  contact between the robot and a wall or obstacle, contact events, path, falls (upside-down onsets) and whether it
  is upside down at the end.
- :func:`escape`: obstacle avoidance in ``corner``, ``deadlock`` or ``corridor``. The trap is a region of the floor
  (:data:`TRAPS`): the corner's V (the triangle of its apex (1.0, 0) and its walls' open ends (0.134, ±0.5)), the
  dead end's inside (x = −0.3 … 0.6, |y| ≤ 0.35) and the corridor's (|y| ≤ 0.2). The machine **enters** the trap
  when the front of its head (14 cm ahead of the body's middle on both machines, along the heading) first comes
  inside the region, and has **escaped** at the first time after that when the front of its head is
  :data:`ESCAPE_M` = 0.3 m or more outside the region. Time to escape = escaped − entered; a machine that never
  enters (it turned away at the mouth) is not trapped. Also: how deep the head got, contact events with the walls
  until the escape, and how it got out: the control steps in which exactly one of the antenna preprocessing's
  outputs is active (turning), both (walking backward), and how often the active one changed (the turning
  direction: the book's even loop keeps it). A run may start at the arena's start or inside the trap facing in
  (:data:`INSIDE_STARTS`).
- :func:`chair_legs`: AMOS-WD06 in ``chair-legs``: contact events and steps of a **leg link** (coxa, femur, tibia,
  foot) with a chair or desk leg, and the same for the body.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ens3.neuromodule import NeuroModule
from tasks.behaviours.locomotion import heading
from tasks.behaviours.machine import Machine, machine
from yars_compat.arenas import load_arena, parse_arena
from yars_compat.recording import record

#: the traps as convex floor regions, counter-clockwise (m), and how far (m) outside the front of the head must be to
#: have escaped (see the module docstring)
TRAPS = {
    "corner": ((1.0, 0.0), (0.134, 0.5), (0.134, -0.5)),
    "deadlock": ((-0.3, -0.35), (0.6, -0.35), (0.6, 0.35), (-0.3, 0.35)),
    "corridor": ((-0.3, -0.2), (0.6, -0.2), (0.6, 0.2), (-0.3, 0.2)),
}
ESCAPE_M = 0.3
HEAD_FRONT_M = 0.14
#: starts in the traps, facing in: 45 cm in front of the corner's apex (the V 64 cm wide there), and in the middle of
#: the dead end and of the corridor, 60 cm from their end walls
INSIDE_STARTS = {"corner": ((0.55, 0.0), 0.0), "deadlock": ((0.0, 0.0), 0.0), "corridor": ((0.0, 0.0), 0.0)}


def obstacles(robot: str | Machine, seconds: float = 120.0, seed: int = 0) -> dict[str, dict[str, Any]]:
    """Obstacle avoidance against walking straight in ``obstacles``: contact events, path, falls."""
    m = machine(robot)
    out = {}
    for controller in ("obstacle-avoidance", "forward"):
        s = m.simulate(controller, arena="obstacles", seconds=seconds, seed=seed).summary()
        out[controller] = {k: s[k] for k in ("collisions", "path_length_m", "falls", "fell", "final_pose")}
    return out


def contact_over_seeds(
    robot: str | Machine,
    seeds: Iterable[int] = (0, 1, 2, 3, 4, 5),
    seconds: float = 120.0,
    preprocessing: NeuroModule | None = None,
) -> list[dict[str, Any]]:
    """Obstacle avoidance in ``obstacles`` per sensor-noise seed: seconds in contact with a wall or obstacle, contact
    events, path, falls (the same runs as ``simulate``); ``preprocessing`` replaces the library's antenna network
    (an evolved one)."""
    m = machine(robot)
    arena = load_arena("obstacles")
    rows = []
    for seed in seeds:
        with m.build(seed, arena) as r:
            ctrl = m.controller(r, "obstacle-avoidance", preprocessing)
            ctrl.reset(seed)
            rec = record(ctrl, r, int(round(seconds * r.rate_hz)))
            xy = rec.trajectory[:, :2]
            rows.append(
                {
                    "seed": seed,
                    "contact_s": float(rec.contact.sum()) / r.rate_hz,
                    "collisions": rec.collisions(),
                    "falls": rec.falls(),
                    "fell": bool(rec.upside_down[-1]),
                    "path_length_m": float(np.nansum(np.linalg.norm(np.diff(xy, axis=0), axis=1))),
                }
            )
    return rows


def signed_distance(point: Sequence[float], polygon: Sequence[Sequence[float]]) -> float:
    """Distance (m) of ``point`` from a convex counter-clockwise ``polygon``'s boundary: negative inside."""
    q = np.asarray(polygon, dtype=float)
    x = np.asarray(point, dtype=float)
    edges = np.roll(q, -1, axis=0) - q
    rel = x - q
    cross = edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0]
    t = np.clip(np.einsum("ij,ij->i", rel, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0)
    nearest = float(np.min(np.linalg.norm(rel - t[:, None] * edges, axis=1)))
    return -nearest if np.all(cross >= 0.0) else nearest


def escape(
    robot: str | Machine,
    arena: str,
    max_seconds: float = 60.0,
    seed: int = 0,
    controller: str = "obstacle-avoidance",
    inside: bool = False,
) -> dict[str, Any]:
    """Entering and escaping ``corner`` or ``deadlock`` (definitions in the module docstring); ``escape_s`` (the
    time from entering to escaping) is ``None`` if the machine is still in the trap after ``max_seconds``.
    ``inside``: start in the trap (:data:`INSIDE_STARTS`) instead of at the arena's start."""
    m = machine(robot)
    region = TRAPS[arena]
    world = load_arena(arena)
    if inside:
        doc = world.to_dict()
        (x, y), yaw = INSIDE_STARTS[arena]
        doc["start"] = {"position": [x, y], "yaw_deg": yaw}
        world = parse_arena(doc, source=f"{arena} (started inside)", name=f"{arena}-inside")
    with m.build(seed, world) as r:
        ctrl = m.controller(r, controller)
        ctrl.reset(seed)
        entered = escaped = None
        deepest, nearest, events, touching = 0.0, math.inf, 0, False
        turning = backward = switches = 0
        side = None  # the last active output while turning
        for _ in range(int(round(max_seconds * r.rate_hz))):
            ctrl.step()
            if entered is not None:
                active = ctrl.ir_outputs > 0.0
                backward += bool(active.all())
                if active.sum() == 1:
                    now_side = int(active.argmax())
                    turning += 1
                    switches += side is not None and side != now_side
                    side = now_side
            head = r.base_position()[:2] + HEAD_FRONT_M * heading(r.base_yaw())
            d = signed_distance(head, region)
            nearest = min(nearest, d)
            now = bool(r.obstacle_contacts())
            events += now and not touching
            touching = now
            if entered is None and d < 0.0:
                entered = r.time
            if entered is not None:
                deepest = max(deepest, -d)
                if d >= ESCAPE_M:
                    escaped = r.time
                    break
        return {
            "arena": arena,
            "inside": inside,
            "trapped": entered is not None,
            "entered_s": entered,
            "escaped_at_s": escaped,
            "escape_s": None if entered is None or escaped is None else escaped - entered,
            "deepest_m": deepest,
            "nearest_m": nearest,
            "collisions": int(events),
            "max_seconds": max_seconds,
            "turning_steps": turning,
            "backward_steps": backward,
            "turn_switches": switches,
            "final_position": [float(v) for v in r.base_position()[:2]],
        }


def chair_legs(
    robot: str | Machine = "amos-wd06", seconds: float = 60.0, seed: int = 0, controller: str = "obstacle-avoidance"
) -> dict[str, Any]:
    """Contacts of the machine's leg links and of its body with the chair and desk legs of ``chair-legs``."""
    m = machine(robot)
    with m.build(seed, "chair-legs") as r:
        ctrl = m.controller(r, controller)
        ctrl.reset(seed)
        assert r.arena is not None  # built in chair-legs
        n_walls = len(r.arena.wall_boxes())
        legs = r.obstacle_bodies[n_walls:]  # the arena's obstacles come after its four walls
        names = {index: name for name, index in r.link_index.items()}
        leg_steps = body_steps = leg_events = body_events = 0
        leg_touch = body_touch = False
        touched = set()
        for _ in range(int(round(seconds * r.rate_hz))):
            ctrl.step()
            links = r.obstacle_contacts(legs)
            leg_now = any(link in r.leg_links for link in links)
            body_now = any(link not in r.leg_links for link in links)
            touched |= {names.get(link, "trunk") for link in links}
            leg_steps += leg_now
            body_steps += body_now
            leg_events += leg_now and not leg_touch
            body_events += body_now and not body_touch
            leg_touch, body_touch = leg_now, body_now
        return {
            "seconds": seconds,
            "leg_contact_events": int(leg_events),
            "leg_contact_steps": int(leg_steps),
            "body_contact_events": int(body_events),
            "body_contact_steps": int(body_steps),
            "links_touching": sorted(touched),
        }
