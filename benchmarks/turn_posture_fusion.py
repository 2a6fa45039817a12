"""Behaviour fusion of AMOS-WD02 with the turning-only posture variant (docs/robots-measurements.md, "Obstacle
avoidance").

    python benchmarks/turn_posture_fusion.py [--shift '{"1": -0.5, "3": -0.5}' | --shift none]
                                             [--seeds 0-7] [--starts] [--json]

Builds the WD02 modular controller with ``tasks/make_controllers.py build(..., turn_posture=SHIFT)`` (``none``: the
shipped wiring), not saved, and runs it in place of the shipped module in the `fusion` arena for 120 s — from the
arena's start pose with the given sensor seeds (as ``benchmarks/sound_behaviours.py fusion``), or with ``--starts``
from 8 start poses with seed 0. Per run: contact events, first time within 0.2 m of the source, final distance,
stopped (at rest within 0.3 m).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parent)]

from batteries import use_module  # noqa: E402

from tasks.make_controllers import wd02 as build_wd02  # noqa: E402

#: start poses (x, y, yaw in degrees) in free floor of the `fusion` arena; the first is the arena's own
STARTS = (
    (-0.9, -0.9, 45),
    (-1.0, 0.0, 0),
    (0.0, -1.0, 90),
    (1.0, -1.1, 135),
    (-0.5, 1.1, -45),
    (0.2, 0.1, 180),
    (-1.1, -0.9, 0),
    (-0.9, 0.3, -90),
)


def run(module, arena, seed: int) -> dict:
    from tasks.simulation import simulate

    undo = use_module(module)
    try:
        res = simulate("amos-wd02", "behavior-fusion", arena, seconds=120.0, seed=seed)
    finally:
        undo()
    s = res.summary()
    reach = np.flatnonzero(res.source_distance <= 0.2)
    return {
        "seed": seed,
        "collisions": s["collisions"],
        "reached_s": round(reach[0] / 75.0, 1) if len(reach) else None,
        "final_distance_m": round(s["final_source_distance_m"], 3),
        "stopped": s["stopped"],
        "fell": s["fell"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shift", default='{"1": -0.5, "3": -0.5}', help="turn_posture as JSON {motor: shift}, or none")
    ap.add_argument("--seeds", default="0-7", help="sensor seeds, a-b or comma-separated (default 0-7)")
    ap.add_argument("--starts", action="store_true", help="8 start poses with seed 0 instead of the seeds")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    shift = None if args.shift == "none" else {int(k): float(v) for k, v in json.loads(args.shift).items()}
    module = build_wd02(turn_posture=shift)
    runs = []
    if args.starts:
        from yars_compat.arenas import parse_arena

        base = json.loads((Path(__file__).resolve().parents[1] / "yars_compat" / "arenas" / "fusion.json").read_text())
        for x, y, yaw in STARTS:
            arena = parse_arena({**base, "start": {"position": [x, y], "yaw_deg": yaw}}, name="fusion")
            runs.append({"start": [x, y, yaw], **run(module, arena, 0)})
    else:
        a, _, b = args.seeds.partition("-")
        seeds = range(int(a), int(b) + 1) if b else [int(s) for s in args.seeds.split(",")]
        runs = [run(module, "fusion", seed) for seed in seeds]
    contacts = [r["collisions"] for r in runs]
    summary = {
        "shift": shift,
        "runs": runs,
        "stopped": sum(r["stopped"] for r in runs),
        "n": len(runs),
        "contacts_median": statistics.median(contacts),
        "contacts_mean": round(statistics.mean(contacts), 1),
    }
    if args.json:
        print(json.dumps(summary))
        return
    for r in runs:
        print(
            f"  {r.get('start', r['seed'])}: {r['collisions']} contact events, reached "
            f"{r['reached_s'] if r['reached_s'] is not None else '-'} s, final {r['final_distance_m']:.3f} m, "
            f"{'stopped' if r['stopped'] else 'not stopped'}{', fell' if r['fell'] else ''}"
        )
    print(
        f"shift {shift}: stopped {summary['stopped']} of {summary['n']}, contact events median "
        f"{summary['contacts_median']}, mean {summary['contacts_mean']}"
    )


if __name__ == "__main__":
    main()
