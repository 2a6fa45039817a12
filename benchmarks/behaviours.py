"""The book's behaviours measured in the simulator, as tables (or one JSON object): ``tasks.behaviours``.

    python benchmarks/behaviours.py                     # everything, both machines (≈ 10 min on two cores)
    python benchmarks/behaviours.py --json              # the same as one JSON object
    python benchmarks/behaviours.py --only speed,gait --robot amos-wd02

Sections (``--only``): ``speed`` (Fig. 5.33), ``gait``, ``turning`` (Fig. 6.16), ``pitch``
(:mod:`tasks.behaviours.locomotion`); ``obstacles``, ``contact``, ``escape``, ``chair`` (AMOS-WD06 only)
(:mod:`tasks.behaviours.obstacles`); ``detection`` (Table 6.1), ``tropism``, ``fusion``
(:mod:`tasks.behaviours.sound`). Every run is seeded: the same command gives the same figures.
"""

from __future__ import annotations

import argparse
import json
import time

from tasks.behaviours.battery import parse_seeds
from tasks.behaviours.locomotion import (
    BOOK_SPEED,
    PHASE_GROUPS,
    body_pitch,
    gait,
    group_difference,
    phase_difference,
    speed_vs_y,
    turning,
)
from tasks.behaviours.obstacles import ESCAPE_M, TRAPS, chair_legs, contact_over_seeds, escape, obstacles
from tasks.behaviours.sound import detection, fusion, tropism

ROBOTS = ("amos-wd02", "amos-wd06")


SECTIONS = (
    "speed",
    "gait",
    "turning",
    "pitch",
    "obstacles",
    "contact",
    "escape",
    "chair",
    "detection",
    "tropism",
    "fusion",
)


def measure(
    robots: tuple[str, ...] = ROBOTS,
    only: tuple[str, ...] = SECTIONS,
    seconds: float = 10.0,
    obstacle_seconds: float = 120.0,
    seed: int = 0,
    trap_seeds: tuple[int, ...] = (0,),
    obstacle_seeds: tuple[int, ...] = (0, 1, 2, 3, 4, 5),
) -> dict:
    """Every section of ``only`` on every machine of ``robots`` (a section of one machine only on that one)."""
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
        if "chair" in only and robot == "amos-wd06":  # chair and desk legs: the book's test of WD06
            res["chair"] = [dict(chair_legs(robot, seed=s), seed=s) for s in trap_seeds]
        for name, sound in (("detection", detection), ("tropism", tropism), ("fusion", fusion)):
            if name in only:
                res[name] = sound(robot)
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
        if "detection" in res:
            d = res["detection"]
            print("Table 6.1: detection of a 200 Hz source, standing, six bearings")
            for key, rate in d["detection_rate"].items():
                print(
                    f"  {key}: {rate:.0%} (book {d['book'][key]:.0%}), "
                    f"of them on the right side {d['side_correct_rate'][key]:.0%}"
                )
        for name in ("tropism", "fusion"):
            if name in res:
                print(
                    f"{'sound tropism from 10 start poses' if name == 'tropism' else 'behaviour fusion'}, "
                    f"{res[name]['seconds']:g} s"
                )
                for run in res[name]["runs"]:
                    print("  " + ", ".join(f"{k} {v}" for k, v in run.items()))
        if "tropism" in res:
            t = res["tropism"]
            print(f"  reached {t['reached']}/10, stopped within 20 cm {t['stopped_within_20cm']}/10")
        print()


def main(argv: list[str] | None = None) -> None:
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
