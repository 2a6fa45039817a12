"""AMOS-WD06's behaviour battery (``tasks.behaviours.wd06_battery``): its obstacle avoidance among chair legs,
obstacles and traps.

    python benchmarks/wd06_battery.py [--thoracic-gain G] [--basal B] [--distal D] [--head-angle DEG]
                                      [--leg-angles FRONT,MIDDLE]
                                      [--only TESTS] [--seeds 0-14] [--escape-seeds SEEDS] [--escape-seconds 150]
                                      [--jobs 2] [--json]

Tests: ``chair``, ``obstacles``, ``escape`` (what each runs: the module's docstring). The variant (default: as
shipped): ``--thoracic-gain G`` builds the modular controller with thoracic weights ±G instead of ±0.4, ``--basal
B`` and ``--distal D`` with basal and distal weights ±B and ±D instead of 0.45 and −0.2; ``--head-angle DEG`` turns
the head IR sensors DEG to either side instead of 15°; ``--leg-angles F,M`` points the front and middle leg sensors
F and M degrees outward instead of 45°. ``--seeds`` are the sensor seeds of ``chair`` and ``obstacles``.
"""

from __future__ import annotations

import argparse
import json

from tasks.behaviours import wd06_battery as battery
from tasks.behaviours.battery import parse_seeds, run_battery


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--thoracic-gain", type=float, help="the thoracic motor weights (shipped 0.4: the book's speed)")
    ap.add_argument("--basal", type=float, help="the basal motor weights (shipped 0.45)")
    ap.add_argument("--distal", type=float, help="the distal motor weights (shipped -0.2: < 0 flexes while up)")
    ap.add_argument("--head-angle", type=float, help="the head IR sensors' angle to either side (shipped 15°)")
    ap.add_argument("--leg-angles", help="front,middle leg sensors' outward angles in degrees (shipped 45,45)")
    ap.add_argument("--only", default=",".join(battery.TESTS), help=f"comma-separated, of {', '.join(battery.TESTS)}")
    ap.add_argument("--seeds", default="0-14", help="sensor seeds of chair and obstacles: a-b or a,b,c")
    ap.add_argument("--escape-seeds", help="sensor seeds of every escape run instead of the defaults: a-b or a,b,c")
    ap.add_argument("--escape-seconds", type=float, default=150.0)
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--json", action="store_true", help="one JSON object instead of the summary lines")
    args = ap.parse_args()
    tests = [t for t in args.only.split(",") if t]
    unknown = sorted(set(tests) - set(battery.TESTS))
    if unknown:
        ap.error(f"unknown test {', '.join(unknown)}; choose from {', '.join(battery.TESTS)}")
    variant = {
        "thoracic_gain": args.thoracic_gain,
        "basal": args.basal,
        "distal": args.distal,
        "head_angle": args.head_angle,
        "leg_angles": None if args.leg_angles is None else [float(v) for v in args.leg_angles.split(",")],
    }
    machine = battery.variant(**variant)
    escape_seeds = None if args.escape_seeds is None else parse_seeds(args.escape_seeds)
    seeds = parse_seeds(args.seeds)
    jobs = [job for test in tests for job in battery.jobs_for(test, seeds, args.escape_seconds, escape_seeds)]
    rows = run_battery(machine, jobs, battery.run, args.jobs)
    results = {test: [r for job, r in zip(jobs, rows) if job[0] == test] for test in tests}
    changed = {k: v for k, v in variant.items() if v is not None}
    if args.json:
        print(json.dumps({"variant": changed, "results": results}, default=float))
        return
    print(f"AMOS-WD06, variant {json.dumps(changed) if changed else 'as shipped'}")
    for test in tests:
        print(battery.summarise(test, results[test], args.escape_seconds))


if __name__ == "__main__":
    main()
