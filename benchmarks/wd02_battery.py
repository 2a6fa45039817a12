"""AMOS-WD02's behaviour battery (``tasks.behaviours.wd02_battery``): one build of the machine through every test.

    python benchmarks/wd02_battery.py [--tail T] [--backbone W] [--turn-posture JSON] [--head-tilt DEG]
                                      [--fold-back] [--only TESTS] [--seeds 0-23] [--jobs 2] [--json]

Tests: ``obstacles``, ``fusion``, ``fusion-random``, ``tropism``, ``escape`` (what each runs: the module's
docstring). The variant (default: as shipped): ``--tail T`` holds the tail's tilt at T (−1 = 45° down) from the
first step; ``--backbone W`` builds the modular controller with backbone weight W (0: the backbone held still);
``--turn-posture JSON`` with ``tasks.make_controllers``' turning posture, e.g. '{"1": -0.5, "3": -0.5}';
``--head-tilt DEG`` tilts the head IR sensors up by DEG instead of 6°; ``--fold-back`` makes an IR reading fall
again nearer than the sensor's minimum range. ``--seeds`` are the sensor seeds of ``obstacles`` and ``fusion``.
"""

from __future__ import annotations

import argparse
import json

from tasks.behaviours import wd02_battery as battery
from tasks.behaviours.battery import parse_seeds, run_battery


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tail", type=float, help="hold the tail's tilt at this from the first step (-1: 45° down)")
    ap.add_argument("--backbone", type=float, help="the modular controller's backbone weight (0.2; 0: held still)")
    ap.add_argument("--turn-posture", help="tasks.make_controllers' turn_posture, as JSON {motor: shift}")
    ap.add_argument("--head-tilt", type=float, help="the head IR sensors' upward tilt in degrees (shipped 6)")
    ap.add_argument("--fold-back", action="store_true", help="IR readings fall again nearer than the minimum range")
    ap.add_argument("--only", default=",".join(battery.TESTS), help=f"comma-separated, of {', '.join(battery.TESTS)}")
    ap.add_argument("--seeds", default="0-23", help="sensor seeds of obstacles and fusion: a-b or a,b,c")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--json", action="store_true", help="one JSON object instead of the summary lines")
    args = ap.parse_args()
    tests = [t for t in args.only.split(",") if t]
    unknown = sorted(set(tests) - set(battery.TESTS))
    if unknown:
        ap.error(f"unknown test {', '.join(unknown)}; choose from {', '.join(battery.TESTS)}")
    posture = (
        None if args.turn_posture is None else {int(k): float(v) for k, v in json.loads(args.turn_posture).items()}
    )
    variant = {
        "tail": args.tail,
        "backbone": args.backbone,
        "turn_posture": posture,
        "head_tilt": args.head_tilt,
        "fold_back": args.fold_back,
    }
    machine = battery.variant(**variant)
    jobs = [job for test in tests for job in battery.jobs_for(test, parse_seeds(args.seeds))]
    rows = run_battery(machine, jobs, battery.run, args.jobs)
    results = {test: [r for job, r in zip(jobs, rows) if job[0] == test] for test in tests}
    changed = {k: v for k, v in variant.items() if v not in (None, False)}
    if args.json:
        print(json.dumps({"variant": changed, "results": results}, default=float))
        return
    print(f"AMOS-WD02, variant {json.dumps(changed) if changed else 'as shipped'}")
    for test in tests:
        print(battery.summarise(test, results[test]))


if __name__ == "__main__":
    main()
