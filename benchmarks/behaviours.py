"""The book's walking behaviours measured in the simulator (issue 5, "What to measure and report";
docs/robots-measurements.md).

    python benchmarks/behaviours.py                     # everything, both machines, as a table (≈ 5 min)
    python benchmarks/behaviours.py --json              # the same as one JSON object
    python benchmarks/behaviours.py --only speed,gait --robot amos-wd02

Sections (``--only``):

- ``speed``: Fig. 5.33, walking speed against the VRN y input. ``ComposedController(robot, "forward")`` with both
  inputs set to y (I1 = I2 = y feed the VRNs' y inputs directly, ``tasks/make_controllers.py``; y = −1 walks
  forward, +1 backward); speed = net displacement of the body's middle over ``--seconds`` (10) after a settling
  second, and its component along the heading at the end of that second (positive = forward).
- ``gait``: foot contacts (``robot.foot_contacts()``) every control step over 10 s of forward walking after a
  settling second: duty factor per foot (fraction of steps in contact) and each foot's phase against the first foot
  (front right): the phase of its contact signal's Fourier component at the gait frequency (from the upward zero
  crossings of the front right thoracic command).
- ``turning``: ``simulate`` with ``left``, ``right``, ``backward`` for 10 s on bare ground (Fig. 6.16): heading
  change, turning rate, net displacement, and for backward the speed along the start heading.
- ``obstacles``: ``simulate(robot, "obstacle-avoidance", arena="obstacles", seconds=120)``: contact events with
  walls and obstacles, path length, falls; with ``forward`` for comparison.
- ``contact``: obstacle avoidance in ``obstacles`` for 120 s over several sensor-noise seeds (``--obstacle-seeds``,
  0–5): seconds with a contact between the robot and a wall or obstacle, contact events, path, falls (upside-down
  onsets) and whether it is upside down at the end.
- ``pitch``: the trunk's pitch (nose up +, deg) every control step over 9 s after a settling second on bare ground,
  walking forward, backward and turning left and right: its largest nose-up and nose-down values and its standard
  deviation (how much the body rocks), with each foot's duty factor.
- ``escape``: obstacle avoidance in ``corner``, ``deadlock`` and ``corridor`` for up to 60 s, five sensor-noise
  seeds. The trap is a region of the floor: the corner's V (the triangle of its apex (1.0, 0) and its walls' open
  ends (0.134, ±0.5)), the dead end's inside (x = −0.3 … 0.6, |y| ≤ 0.35) and the corridor's (|y| ≤ 0.2). The
  machine **enters** the trap when the front of its head (14 cm ahead of the body's middle on both machines, along
  the heading) first comes inside the region, and has **escaped** at the first time after that when the front of its
  head is ``ESCAPE_M`` = 0.3 m or more outside the region. Time to escape = escaped − entered; a machine that never
  enters (it turned away at the mouth) is reported as not trapped. Also: how deep the head got (its largest
  distance inside the region's edge) and contact events with the walls until the escape. Each trap is run from the
  arena's start and from a start inside it facing in (:data:`INSIDE_STARTS`). How it gets out, from entering to
  escaping: the control steps in which exactly one of the antenna preprocessing's outputs is active (turning), both
  (walking backward), and how often the active one changed (the turning direction: the book's even loop keeps it).
- ``chair``: AMOS-WD06, obstacle avoidance in ``chair-legs`` for 60 s, the same five seeds: contact events (steps
  with a contact after a step without) and steps with a contact between a **leg link** (coxa, femur, tibia, foot)
  and a chair or desk leg, and the same for the body.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from tasks.controllers import ComposedController  # noqa: E402
from tasks.simulation import simulate  # noqa: E402
from yars_compat.arenas import load_arena, parse_arena  # noqa: E402
from yars_compat.recording import record  # noqa: E402
from yars_compat.robot import Robot  # noqa: E402

ROBOTS = ("amos-wd02", "amos-wd06")
Y_VALUES = (0.0, -0.2, -0.4, -0.6, -0.8, -1.0, 0.2, 0.4, 0.6, 0.8, 1.0)
#: the book's Fig. 5.33 (AMOS-WD02): forward speed (m/s) at |y|
BOOK_SPEED = {0.2: 0.027, 1.0: 0.127}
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
#: WD02 trot: diagonal pairs; WD06 tripods (right front, left middle, right hind) and (left front, right middle,
#: left hind), as foot names
PHASE_GROUPS = {"amos-wd02": (("fr", "hl"), ("hr", "fl")), "amos-wd06": (("fr", "ml", "hr"), ("fl", "mr", "hl"))}


def _heading(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw), math.sin(yaw)])


def speed_vs_y(robot: str, ys=Y_VALUES, seconds: float = 10.0, settle: float = 1.0, seed: int = 0) -> list[dict]:
    """Fig. 5.33: for each y, both VRN y inputs at y; net displacement over ``seconds`` after ``settle``."""
    rows = []
    with Robot(robot, seed=seed) as r:
        ctrl = ComposedController(r, "forward")
        for y in ys:
            ctrl.reset(seed)
            ctrl.inputs = np.array([y, y], dtype=float)
            for _ in range(int(round(settle * r.rate_hz))):
                ctrl.step()
            p0, yaw0 = r.base_position()[:2].copy(), r.base_yaw()
            for _ in range(int(round(seconds * r.rate_hz))):
                ctrl.step()
            d = r.base_position()[:2] - p0
            turn = (r.base_yaw() - yaw0 + math.pi) % (2 * math.pi) - math.pi
            rows.append(
                {
                    "y": float(y),
                    "speed_mps": float(np.linalg.norm(d)) / seconds,
                    "forward_mps": float(d @ _heading(yaw0)) / seconds,
                    "heading_change_deg": math.degrees(turn),
                }
            )
    return rows


def gait(robot: str, seconds: float = 10.0, settle: float = 1.0, seed: int = 0) -> dict:
    """Duty factor and relative phase (deg, against the first foot) of every foot walking forward."""
    with Robot(robot, seed=seed) as r:
        ctrl = ComposedController(r, "forward")
        ctrl.reset(seed)
        for _ in range(int(round(settle * r.rate_hz))):
            ctrl.step()
        n = int(round(seconds * r.rate_hz))
        contacts = np.empty((n, len(r.foot_links)))
        command = np.empty(n)
        p0 = r.base_position()[:2].copy()
        for t in range(n):
            ctrl.step()
            contacts[t] = r.foot_contacts()
            command[t] = ctrl.motors[0]
        speed = float(np.linalg.norm(r.base_position()[:2] - p0)) / seconds
        feet = [name.removeprefix("foot_") for name in r.model.feet]
        rate = r.rate_hz
    # the gait frequency from the upward zero crossings of the front right thoracic command
    up = np.flatnonzero((command[:-1] < 0.0) & (command[1:] >= 0.0))
    f0 = (len(up) - 1) * rate / float(up[-1] - up[0]) if len(up) > 1 else 0.0
    t = np.arange(n) / rate
    phase = np.angle(((contacts - contacts.mean(axis=0)) * np.exp(-2j * math.pi * f0 * t)[:, None]).sum(axis=0))
    relative = (phase - phase[0] + math.pi) % (2 * math.pi) - math.pi
    return {
        "feet": feet,
        "frequency_hz": f0,
        "cycle_s": 1.0 / f0 if f0 else math.inf,
        "duty_factor": [float(v) for v in contacts.mean(axis=0)],
        "phase_deg": [float(math.degrees(v)) for v in relative],
        "speed_mps": speed,
    }


def phase_difference(g: dict, a: str, b: str) -> float:
    """|phase(a) − phase(b)| in degrees, 0 … 180."""
    i, j = g["feet"].index(a), g["feet"].index(b)
    return abs((g["phase_deg"][i] - g["phase_deg"][j] + 180.0) % 360.0 - 180.0)


def group_difference(g: dict, a, b) -> float:
    """Phase difference (deg, 0 … 180) between the circular mean phases of two groups of feet."""

    def mean(group):
        return np.angle(sum(np.exp(1j * math.radians(g["phase_deg"][g["feet"].index(f)])) for f in group))

    return abs(math.degrees((mean(a) - mean(b) + math.pi) % (2 * math.pi) - math.pi))


def turning(robot: str, seconds: float = 10.0, seed: int = 0) -> dict:
    """Fig. 6.16: turning left, right and walking backward on bare ground."""
    out = {}
    for controller in ("left", "right", "backward", "forward"):
        res = simulate(robot, controller, seconds=seconds, seed=seed)
        s = res.summary()
        d = res.trajectory[-1, :2] - res.trajectory[0, :2]
        out[controller] = {
            "heading_change_deg": s["heading_change_deg"],
            "turn_rate_dps": s["heading_change_deg"] / s["seconds"],
            "displacement_m": s["displacement_m"],
            "along_start_heading_m": float(d @ _heading(res.trajectory[0, 2])),
            "speed_mps": s["mean_speed_mps"],
            "final_pose": s["final_pose"],
        }
    return out


def obstacles(robot: str, seconds: float = 120.0, seed: int = 0) -> dict:
    """Obstacle avoidance against walking straight in ``obstacles``: contact events, path, falls."""
    out = {}
    for controller in ("obstacle-avoidance", "forward"):
        s = simulate(robot, controller, arena="obstacles", seconds=seconds, seed=seed).summary()
        out[controller] = {k: s[k] for k in ("collisions", "path_length_m", "falls", "fell", "final_pose")}
    return out


def contact_over_seeds(robot: str, seeds=(0, 1, 2, 3, 4, 5), seconds: float = 120.0, preprocessing=None) -> list[dict]:
    """Obstacle avoidance in ``obstacles`` per sensor-noise seed: seconds in contact with a wall or obstacle, contact
    events, path, falls (the same runs as ``simulate``); ``preprocessing`` replaces the library's antenna network
    (an evolved one)."""
    arena = load_arena("obstacles")
    rows = []
    for seed in seeds:
        with Robot(robot, seed=seed, arena=arena) as r:
            ctrl = ComposedController(r, "obstacle-avoidance", preprocessing=preprocessing)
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


def body_pitch(robot: str, seconds: float = 9.0, settle: float = 1.0, seed: int = 0) -> dict:
    """The trunk's pitch (deg, nose up +) walking forward, backward, left, right on bare ground."""
    out = {}
    with Robot(robot, seed=seed) as r:
        p, c = r._p, r._client
        for controller in ("forward", "backward", "left", "right"):
            ctrl = ComposedController(r, controller)
            ctrl.reset(seed)
            for _ in range(int(round(settle * r.rate_hz))):
                ctrl.step()
            n = int(round(seconds * r.rate_hz))
            pitch, feet = np.empty(n), np.empty((n, len(r.foot_links)))
            for t in range(n):
                ctrl.step()
                m = p.getMatrixFromQuaternion(p.getBasePositionAndOrientation(r.body, physicsClientId=c)[1])
                pitch[t] = math.degrees(math.asin(max(-1.0, min(1.0, m[6]))))  # the trunk's x axis, upward part
                feet[t] = r.foot_contacts()
            out[controller] = {
                "nose_up_max_deg": float(pitch.max()),
                "nose_down_max_deg": float(-pitch.min()),
                "std_deg": float(pitch.std()),
                "duty_factor": [float(v) for v in feet.mean(axis=0)],
            }
    return out


def _contacts(p, client, body, others) -> list:
    return [cp for b in others for cp in p.getContactPoints(body, b, physicsClientId=client)]


def signed_distance(point, polygon) -> float:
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
    robot: str,
    arena: str,
    max_seconds: float = 60.0,
    seed: int = 0,
    controller="obstacle-avoidance",
    inside: bool = False,
) -> dict:
    """Entering and escaping ``corner`` or ``deadlock`` (definitions in the module docstring); ``escape_s`` (the
    time from entering to escaping) is ``None`` if the machine is still in the trap after ``max_seconds``.
    ``inside``: start in the trap (:data:`INSIDE_STARTS`) instead of at the arena's start."""
    region = TRAPS[arena]
    world = load_arena(arena)
    if inside:
        doc = world.to_dict()
        (x, y), yaw = INSIDE_STARTS[arena]
        doc["start"] = {"position": [x, y], "yaw_deg": yaw}
        world = parse_arena(doc, source=f"{arena} (started inside)", name=f"{arena}-inside")
    with Robot(robot, seed=seed, arena=world) as r:
        ctrl = ComposedController(r, controller)
        ctrl.reset(seed)
        p, c = r._p, r._client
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
            head = r.base_position()[:2] + HEAD_FRONT_M * _heading(r.base_yaw())
            d = signed_distance(head, region)
            nearest = min(nearest, d)
            now = bool(_contacts(p, c, r.body, r.obstacle_bodies))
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


def chair_legs(robot: str = "amos-wd06", seconds: float = 60.0, seed: int = 0, controller="obstacle-avoidance") -> dict:
    """Contacts of the machine's leg links and of its body with the chair and desk legs of ``chair-legs``."""
    with Robot(robot, seed=seed, arena="chair-legs") as r:
        ctrl = ComposedController(r, controller)
        ctrl.reset(seed)
        p, c = r._p, r._client
        n_walls = len(r.arena.wall_boxes())
        legs = r.obstacle_bodies[n_walls:]  # the arena's obstacles come after its four walls
        names = {index: name for name, index in r.link_index.items()}
        leg_steps = body_steps = leg_events = body_events = 0
        leg_touch = body_touch = False
        touched = set()
        for _ in range(int(round(seconds * r.rate_hz))):
            ctrl.step()
            points = _contacts(p, c, r.body, legs)
            leg_now = any(cp[3] in r.leg_links for cp in points)
            body_now = any(cp[3] not in r.leg_links for cp in points)
            touched |= {names.get(cp[3], "trunk") for cp in points}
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


SECTIONS = ("speed", "gait", "turning", "pitch", "obstacles", "contact", "escape", "chair")


def measure(
    robots=ROBOTS,
    only=SECTIONS,
    seconds: float = 10.0,
    obstacle_seconds: float = 120.0,
    seed: int = 0,
    trap_seeds=(0,),
    obstacle_seeds=(0, 1, 2, 3, 4, 5),
) -> dict:
    out: dict = {"seed": seed, "trap_seeds": list(trap_seeds), "obstacle_seeds": list(obstacle_seeds), "robots": {}}
    for robot in robots:
        res: dict = {}
        started = time.perf_counter()
        if "speed" in only:
            res["speed"] = speed_vs_y(robot, seconds=seconds, seed=seed)
        if "gait" in only:
            res["gait"] = gait(robot, seconds=seconds, seed=seed)
        if "turning" in only:
            res["turning"] = turning(robot, seconds=seconds, seed=seed)
        if "obstacles" in only:
            res["obstacles"] = obstacles(robot, seconds=obstacle_seconds, seed=seed)
        if "pitch" in only:
            res["pitch"] = body_pitch(robot, seconds=seconds - 1.0, seed=seed)
        if "contact" in only:
            res["contact"] = contact_over_seeds(robot, obstacle_seeds, obstacle_seconds)
        if "escape" in only:
            res["escape"] = [
                dict(escape(robot, arena, seed=s, inside=inside), seed=s)
                for inside in (False, True)
                for arena in TRAPS
                for s in trap_seeds
            ]
        if "chair" in only and robot == "amos-wd06":
            res["chair"] = [dict(chair_legs(robot, seed=s), seed=s) for s in trap_seeds]
        res["obstacle_seconds"] = obstacle_seconds
        res["wall_seconds"] = time.perf_counter() - started
        out["robots"][robot] = res
    return out


def _print(data: dict) -> None:
    for robot, res in data["robots"].items():
        print(f"== {robot} (seed {data['seed']}; {res['wall_seconds']:.0f} s wall)")
        if "speed" in res:
            print("Fig. 5.33: speed against the VRN y input (I1 = I2 = y; y < 0 forward)")
            print("     y   speed m/s  along heading  heading change   book (WD02)")
            for row in res["speed"]:
                book = BOOK_SPEED.get(round(abs(row["y"]), 1)) if row["y"] < 0 and robot == "amos-wd02" else None
                print(
                    f"  {row['y']:+.1f}   {row['speed_mps']:.3f}      {row['forward_mps']:+.3f}         "
                    f"{row['heading_change_deg']:+6.1f}°       {'' if book is None else f'{book:.3f}'}"
                )
        if "gait" in res:
            g = res["gait"]
            print(
                f"gait walking forward: {g['frequency_hz']:.2f} Hz (cycle {g['cycle_s']:.2f} s), "
                f"{g['speed_mps']:.3f} m/s"
            )
            print("  foot         " + "  ".join(f"{f:>6}" for f in g["feet"]))
            print("  duty factor  " + "  ".join(f"{v:6.2f}" for v in g["duty_factor"]))
            print("  phase (deg)  " + "  ".join(f"{v:+6.0f}" for v in g["phase_deg"]))
            for group in PHASE_GROUPS[robot]:
                spread = max(phase_difference(g, a, b) for a in group for b in group)
                print(f"  in-phase group {'+'.join(group)}: largest phase difference {spread:.0f}°")
            a, b = PHASE_GROUPS[robot]
            print(f"  {'+'.join(a)} against {'+'.join(b)}: {group_difference(g, a, b):.0f}° (180° = alternating)")
        if "turning" in res:
            print("Fig. 6.16: 10 s on bare ground")
            print("  controller  heading change  rate      displacement  along start heading  final pose")
            for name, t in res["turning"].items():
                x, y, yaw = t["final_pose"]
                print(
                    f"  {name:<10}  {t['heading_change_deg']:+7.0f}°       {t['turn_rate_dps']:+5.1f}°/s  "
                    f"{t['displacement_m']:.2f} m        {t['along_start_heading_m']:+.2f} m             "
                    f"({x:+.2f}, {y:+.2f}, {yaw:+.0f}°)"
                )
        if "obstacles" in res:
            print("obstacles arena, 120 s")
            for name, o in res["obstacles"].items():
                print(
                    f"  {name:<19} collisions {o['collisions']:4d}  path {o['path_length_m']:5.1f} m  "
                    f"falls {o['falls']}"
                )
        if "pitch" in res:
            print("trunk pitch on bare ground (nose up +)")
            for name, t in res["pitch"].items():
                duty = " ".join(f"{v:.2f}" for v in t["duty_factor"])
                print(
                    f"  {name:<10}  nose up max {t['nose_up_max_deg']:+5.1f}°  nose down max "
                    f"{t['nose_down_max_deg']:+5.1f}°  std {t['std_deg']:4.1f}°  duty factors {duty}"
                )
        if "contact" in res:
            print(f"obstacle avoidance in obstacles, {res.get('obstacle_seconds', 120.0):g} s, per seed")
            for row in res["contact"]:
                end = "  upside down at the end" if row["fell"] else ""
                print(
                    f"  seed {row['seed']:2d}  in contact {row['contact_s']:5.1f} s  events {row['collisions']:4d}  "
                    f"path {row['path_length_m']:5.1f} m  falls {row['falls']}{end}"
                )
        if "escape" in res:
            print(f"escaping traps (entered: the head's front inside the trap; escaped: {ESCAPE_M} m outside again)")
            for e in res["escape"]:
                if not e["trapped"]:
                    what = f"not trapped: turned away, head {e['nearest_m']:.2f} m from the trap at the nearest"
                elif e["escape_s"] is None:
                    what = (
                        f"entered at {e['entered_s']:4.1f} s, {e['deepest_m']:.2f} m deep, still in after "
                        f"{e['max_seconds']:g} s"
                    )
                else:
                    what = (
                        f"entered at {e['entered_s']:4.1f} s, {e['deepest_m']:.2f} m deep, escaped after "
                        f"{e['escape_s']:4.1f} s"
                    )
                where = e["arena"] + (" (started inside)" if e["inside"] else "")
                how = (
                    f"  turning {e['turning_steps']:4d} steps, backward {e['backward_steps']:4d}, turn switches "
                    f"{e['turn_switches']:2d}"
                    if e["trapped"]
                    else ""
                )
                print(f"  {where:<26} seed {e['seed']}  {what:<62} collisions {e['collisions']:3d}{how}")
        if "chair" in res:
            for ch in res["chair"]:
                print(
                    f"chair-legs, seed {ch['seed']}, {ch['seconds']:g} s: leg-link contacts "
                    f"{ch['leg_contact_events']} events ({ch['leg_contact_steps']} steps), body "
                    f"{ch['body_contact_events']} events ({ch['body_contact_steps']} steps); touching: "
                    f"{', '.join(ch['links_touching']) or 'nothing'}"
                )
        print()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", choices=ROBOTS, action="append", help="one machine (default: both)")
    ap.add_argument("--only", default=",".join(SECTIONS), help=f"comma-separated sections of {', '.join(SECTIONS)}")
    ap.add_argument("--seconds", type=float, default=10.0, help="walking time of speed, gait and turning (10)")
    ap.add_argument("--obstacle-seconds", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--trap-seeds",
        default="0,1,2,3,4",
        help="sensor-noise seeds of the escape and chair-legs runs: a,b,c or a-b (0,1,2,3,4)",
    )
    ap.add_argument(
        "--obstacle-seeds",
        default="0,1,2,3,4,5",
        help="sensor-noise seeds of the contact section: a,b,c or a-b (0,1,2,3,4,5)",
    )
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of the tables")
    args = ap.parse_args(argv)
    only = tuple(s.strip() for s in args.only.split(",") if s.strip())
    unknown = set(only) - set(SECTIONS)
    if unknown:
        ap.error(f"unknown sections {', '.join(sorted(unknown))}")
    if args.seconds < 4.0:  # pitch walks seconds − 1; a gait's frequency needs two of its ≈ 1.3-s cycles at least
        ap.error(f"--seconds {args.seconds:g}: speed, gait, turning and pitch need at least 4 s of walking")
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from batteries import parse_seeds

    trap_seeds, obstacle_seeds = tuple(parse_seeds(args.trap_seeds)), tuple(parse_seeds(args.obstacle_seeds))
    data = measure(
        tuple(args.robot or ROBOTS), only, args.seconds, args.obstacle_seconds, args.seed, trap_seeds, obstacle_seeds
    )
    if args.json:
        print(json.dumps(data, indent=1))
    else:
        _print(data)


if __name__ == "__main__":
    main()
