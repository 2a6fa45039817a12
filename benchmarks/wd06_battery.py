"""AMOS-WD06's behaviour battery: one build of its obstacle avoidance among chair legs, obstacles and traps.

    python benchmarks/wd06_battery.py [--thoracic-gain G] [--basal B] [--distal D] [--head-angle DEG]
                                      [--leg-angles FRONT,MIDDLE]
                                      [--only TESTS] [--seeds 0-14] [--escape-seeds SEEDS] [--escape-seconds 150]
                                      [--jobs 2] [--json]

WD06's leg contacts among chair legs are chaotic in the details, as WD02's obstacle avoidance is: a variant is
judged on many seeds and on every behaviour at once (docs/robots-measurements.md, "AMOS-WD06 among chair legs").
The tests (each run independent and seeded, spread over ``--jobs`` processes):

- ``chair``: obstacle avoidance in `chair-legs`, 60 s, per sensor seed: contact events of a leg link with a chair or
  desk leg, and whether the head was pinned on one (body contact in more than 1500 steps);
- ``obstacles``: obstacle avoidance in `obstacles`, 120 s, per sensor seed: contact events;
- ``escape``: started inside `deadlock` (seeds 0–7), `corner` and `corridor` (0–3), and from the `deadlock` and
  `corner` arenas' starts (0–3), up to ``--escape-seconds``: escaped, and the escape times. ``--escape-seeds``
  runs each of the five with those seeds instead.

The variant (default: as shipped): ``--thoracic-gain G`` builds the modular controller with thoracic weights ±G
instead of ±0.4 (0.4 walks at the book's ≈ 0.07 m/s, 1 twice as fast), ``--basal B`` and ``--distal D`` with basal
and distal weights ±B and ±D instead of 0.45 and −0.2 (a negative D flexes the tibia while the leg is up);
``--head-angle DEG`` turns the head IR sensors DEG to either side instead of 15°; ``--leg-angles F,M`` points the
front and middle leg sensors F and M degrees outward instead of 45°. The build shipped until session 9 is
``--thoracic-gain 1 --basal 0.3 --distal 0.3 --head-angle 25 --leg-angles 30,30``. ``--seeds`` are the sensor seeds
of ``chair`` and ``obstacles``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]

from batteries import escape_lines, parse_seeds, parse_tests, run_battery, use_module  # noqa: E402

TESTS = ("chair", "obstacles", "escape")
TRAPS = (("deadlock", True), ("corner", True), ("corridor", True), ("deadlock", False), ("corner", False))
#: body contact steps beyond which the head counts as pinned on a post (a third of a 60 s run)
PINNED_STEPS = 1500


def apply_variant(variant: dict) -> None:
    """Make this process run the variant: patch the WD06 sensor mounts and the library's WD06 module."""
    from yars_compat import sensors

    head = variant.get("head_angle")
    front, middle = variant.get("leg_angles") or (None, None)
    if head is not None or front is not None:
        deg = sensors.WD06_HEAD_ANGLE_DEG if head is None else float(head)
        f = sensors.LEG_OUTWARD_DEG if front is None else float(front)
        m = sensors.LEG_OUTWARD_DEG if middle is None else float(middle)

        def head_mount(name, side):  # as yars_compat.sensors builds them, with other angles
            return sensors._head(name, sensors._WD06_HEAD_FRONT, sensors._WD06_HALF_WIDTH, side, deg, 0.20, 1.50)

        leg = sensors._leg
        sensors.IR_MOUNTS["amos-wd06"] = (
            head_mount("ir_head_r", -1),
            leg("ir_front_r", "fr", -1, f),
            leg("ir_middle_r", "mr", -1, m),
            head_mount("ir_head_l", 1),
            leg("ir_front_l", "fl", 1, f),
            leg("ir_middle_l", "ml", 1, m),
        )
    build = {k: float(variant[k]) for k in ("thoracic_gain", "basal", "distal") if variant.get(k) is not None}
    if build:
        from tasks.make_controllers import wd06

        use_module(wd06(**build))


def run(job: tuple) -> dict:
    """One run of the battery: (test, argument, escape seconds) -> its measurements."""
    import behaviours

    test, arg, escape_seconds = job
    if test == "chair":
        c = behaviours.chair_legs("amos-wd06", seconds=60.0, seed=arg)
        return {"seed": arg, "leg_events": c["leg_contact_events"], "pinned": c["body_contact_steps"] > PINNED_STEPS}
    if test == "obstacles":
        (row,) = behaviours.contact_over_seeds("amos-wd06", seeds=(arg,))
        return {"seed": arg, "collisions": row["collisions"], "falls": row["falls"]}
    arena, inside, seed = arg
    e = behaviours.escape("amos-wd06", arena, max_seconds=escape_seconds, seed=seed, inside=inside)
    return {"arena": arena, "inside": inside, "seed": seed, "trapped": e["trapped"], "escape_s": e["escape_s"]}


def escapes(seeds=None) -> list[tuple]:
    """The escape runs (arena, started inside, seed): ``seeds`` for each trap, or by default 0–7 from inside the
    dead end and 0–3 for the others."""
    return [
        (arena, inside, s)
        for arena, inside in TRAPS
        for s in (seeds if seeds is not None else range(8 if (arena, inside) == ("deadlock", True) else 4))
    ]


def jobs_for(test: str, seeds, escape_seconds: float = 150.0, escape_seeds=None) -> list[tuple]:
    args = escapes(escape_seeds) if test == "escape" else seeds
    return [(test, a, escape_seconds) for a in args]


def summarise(test: str, rows: list[dict], escape_seconds: float = 150.0) -> str:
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--thoracic-gain", type=float, help="the thoracic motor weights (shipped 0.4: the book's speed)")
    ap.add_argument("--basal", type=float, help="the basal motor weights (shipped 0.45)")
    ap.add_argument("--distal", type=float, help="the distal motor weights (shipped -0.2: < 0 flexes while up)")
    ap.add_argument("--head-angle", type=float, help="the head IR sensors' angle to either side (shipped 15°)")
    ap.add_argument("--leg-angles", help="front,middle leg sensors' outward angles in degrees (shipped 45,45)")
    ap.add_argument("--only", default=",".join(TESTS), help=f"comma-separated, of {', '.join(TESTS)}")
    ap.add_argument("--seeds", default="0-14", help="sensor seeds of chair and obstacles: a-b or a,b,c")
    ap.add_argument("--escape-seeds", help="sensor seeds of every escape run instead of the defaults: a-b or a,b,c")
    ap.add_argument("--escape-seconds", type=float, default=150.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    tests, seeds = parse_tests(ap, args.only, TESTS), parse_seeds(args.seeds)
    variant = {
        "thoracic_gain": args.thoracic_gain,
        "basal": args.basal,
        "distal": args.distal,
        "head_angle": args.head_angle,
        "leg_angles": None if args.leg_angles is None else [float(v) for v in args.leg_angles.split(",")],
    }
    escape_seeds = None if args.escape_seeds is None else parse_seeds(args.escape_seeds)
    jobs = [job for test in tests for job in jobs_for(test, seeds, args.escape_seconds, escape_seeds)]
    run_battery(
        "AMOS-WD06",
        tests,
        jobs,
        variant,
        apply_variant,
        run,
        lambda test, rows: summarise(test, rows, args.escape_seconds),
        args.jobs,
        args.json,
    )


if __name__ == "__main__":
    main()
