"""AMOS-WD02's behaviour battery: one build of its controller through every test its variants were judged by.

    python benchmarks/wd02_battery.py [--tail T] [--backbone W] [--turn-posture JSON] [--head-tilt DEG]
                                      [--fold-back] [--only TESTS] [--seeds 0-23] [--jobs 2] [--json]

WD02's obstacle avoidance is chaotic in the details: a change of a few per cent reorders which runs get stuck, so a
variant is judged on many seeds and on every behaviour at once (docs/robots-measurements.md, "Obstacle avoidance").
The tests (each run independent and seeded, spread over ``--jobs`` processes):

- ``obstacles``: obstacle avoidance in `obstacles`, 120 s, per sensor seed: seconds in contact, runs that turned
  upside down at least once;
- ``fusion``: behaviour fusion in `fusion` from the arena's start, 120 s, per seed: stopped at the source, contacts;
- ``fusion-random``: the same from 16 random free start poses (at least 0.35 m from walls and obstacles, 0.8 m from
  the source; seed 0);
- ``tropism``: sound tropism from 33 start poses (0.45, 0.55, 0.65 m × bearings 0, ±30 … ±150°), 60 s: stopped
  within 20 cm (body to source), stopped anywhere, reached 20 cm;
- ``escape``: obstacle avoidance started inside `deadlock` (seeds 0–15) and `corner` (0–7), and from their arenas'
  starts (0–7), 60 s: escaped, and the escape times.

The variant (default: the controller as shipped): ``--tail T`` has the controllers hold the tail's tilt at T
(−1 = 45° down) from the first step; ``--backbone W`` builds the modular controller with backbone weight W (0: the
backbone held still); ``--turn-posture JSON`` with ``tasks/make_controllers.py``'s turning posture, e.g.
'{"1": -0.5, "3": -0.5}'; ``--head-tilt DEG`` tilts the head IR sensors up by DEG instead of 6°; ``--fold-back``
makes an IR reading fall again nearer than the sensor's minimum range, linearly to −1 at 0 m, as a Sharp sensor's
output voltage does below its peak (the shipped model reads +1 there). ``--seeds`` are
the sensor seeds of ``obstacles`` and ``fusion``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]

from batteries import escape_lines, parse_seeds, parse_tests, run_battery, use_module  # noqa: E402

TESTS = ("obstacles", "fusion", "fusion-random", "tropism", "escape")
TROPISM_POSES = tuple((d, b) for d in (0.45, 0.55, 0.65) for b in (0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150))
ESCAPES = tuple(
    [("deadlock", True, s) for s in range(16)]
    + [("corner", True, s) for s in range(8)]
    + [(a, False, s) for a in ("deadlock", "corner") for s in range(8)]
)


def apply_variant(variant: dict) -> None:
    """Make this process run the variant: patch the controllers' tail command and the library's WD02 module."""
    from tasks import controllers

    if variant.get("tail") is not None:
        reset, tilt = controllers.ComposedController.reset, float(variant["tail"])

        def reset_holding_the_tail(self, seed=None):
            reset(self, seed)
            if self.robot.model.name == "amos-wd02":
                self.motors[[joint.name for joint in self.robot.model.joints].index("tail_tilt")] = tilt

        controllers.ComposedController.reset = reset_holding_the_tail
    if variant.get("head_tilt") is not None:
        from yars_compat import sensors

        sensors.IR_MOUNTS["amos-wd02"] = tuple(
            sensors._head(
                name,
                sensors._WD02_HEAD_FRONT,
                sensors._WD02_HALF_WIDTH,
                side,
                sensors.WD02_HEAD_ANGLE_DEG,
                0.10,
                0.80,
                float(variant["head_tilt"]),
            )
            for name, side in (("ir_head_r", -1), ("ir_head_l", 1))
        )  # as yars_compat.sensors builds them
    if variant.get("fold_back"):
        from yars_compat import sensors

        def read_folding_back(self, rng, frames=None):
            # as IRSensors.read, but nearer than the minimum range the reading falls again, linearly to -1 at 0 m,
            # as a Sharp triangulation sensor's output voltage does below the distance of its peak
            d = self.distances(frames)
            measured = d + rng.standard_normal(len(self.mounts)) * self._sigma
            reading = np.where(
                measured < self._lo, -1.0 + 2.0 * measured / self._lo, 1.0 - 2.0 * (measured - self._lo) / self._span
            )
            reading = np.where(np.isfinite(d) & (measured <= self._hi), reading, -1.0)
            return np.minimum(np.maximum(reading, -1.0), 1.0)

        sensors.IRSensors.read = read_folding_back
    build = {k: variant[k] for k in ("backbone", "turn_posture") if variant.get(k) is not None}
    if build:
        from tasks.make_controllers import wd02

        use_module(wd02(**build))


def _fusion_doc() -> dict:
    return json.loads((ROOT / "yars_compat" / "arenas" / "fusion.json").read_text())


def _fusion_arena(start):
    """`fusion` as built in, or with the robot starting at ``start`` (x, y, yaw in degrees)."""
    if start is None:
        return "fusion"
    from yars_compat.arenas import parse_arena

    x, y, yaw = start
    return parse_arena({**_fusion_doc(), "start": {"position": [x, y], "yaw_deg": yaw}}, name="fusion")


def random_fusion_starts(n: int = 16, seed: int = 2026) -> list[tuple[float, float, int]]:
    """``n`` start poses on free floor of `fusion`, drawn with ``seed``."""
    base = _fusion_doc()
    rng, poses = np.random.default_rng(seed), []

    def clear(x, y):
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


def run(job: tuple) -> dict:
    """One run of the battery: (test, argument) -> its measurements."""
    import behaviours
    import sound_behaviours

    from tasks.simulation import simulate

    test, arg = job
    if test == "obstacles":
        return behaviours.contact_over_seeds("amos-wd02", seeds=(arg,))[0]
    if test in ("fusion", "fusion-random"):
        start, seed = (None, arg) if test == "fusion" else (arg, 0)
        s = simulate("amos-wd02", "behavior-fusion", _fusion_arena(start), seconds=120.0, seed=seed).summary()
        return {"run": arg, "stopped": s["stopped"], "collisions": s["collisions"], "fell": s["fell"]}
    if test == "tropism":
        distance, bearing = TROPISM_POSES[arg]
        xy, yaw = sound_behaviours._pose(distance, bearing)
        s = simulate("amos-wd02", "sound-tropism", sound_behaviours._arena(xy, yaw), seconds=60.0, seed=arg).summary()
        return {
            "pose": [distance, bearing],
            "stopped": s["stopped"],
            "final_m": s["final_source_distance_m"],
            "min_m": s["min_source_distance_m"],
            "collisions": s["collisions"],
        }
    arena, inside, seed = arg
    e = behaviours.escape("amos-wd02", arena, max_seconds=60.0, seed=seed, inside=inside)
    return {
        "arena": arena,
        "inside": inside,
        "seed": seed,
        "trapped": e["trapped"],
        "escape_s": e["escape_s"],
        "collisions": e["collisions"],
    }


def jobs_for(test: str, seeds) -> list[tuple]:
    return {
        "obstacles": [(test, s) for s in seeds],
        "fusion": [(test, s) for s in seeds],
        "fusion-random": [(test, p) for p in random_fusion_starts()],
        "tropism": [(test, k) for k in range(len(TROPISM_POSES))],
        "escape": [(test, e) for e in ESCAPES],
    }[test]


def summarise(test: str, rows: list[dict]) -> str:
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tail", type=float, help="hold the tail's tilt at this from the first step (-1: 45° down)")
    ap.add_argument("--backbone", type=float, help="the modular controller's backbone weight (0.2; 0: held still)")
    ap.add_argument("--turn-posture", help="tasks/make_controllers.py's turn_posture, as JSON {motor: shift}")
    ap.add_argument("--head-tilt", type=float, help="the head IR sensors' upward tilt in degrees (shipped 6)")
    ap.add_argument(
        "--fold-back",
        action="store_true",
        help="IR readings fall again nearer than the minimum range (a Sharp sensor's voltage curve)",
    )
    ap.add_argument("--only", default=",".join(TESTS), help=f"comma-separated, of {', '.join(TESTS)}")
    ap.add_argument("--seeds", default="0-23", help="sensor seeds of obstacles and fusion: a-b or a,b,c")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    tests, seeds = parse_tests(ap, args.only, TESTS), parse_seeds(args.seeds)
    variant = {
        "tail": args.tail,
        "backbone": args.backbone,
        "head_tilt": args.head_tilt,
        "fold_back": args.fold_back or None,
        "turn_posture": None
        if args.turn_posture is None
        else {int(k): float(v) for k, v in json.loads(args.turn_posture).items()},
    }
    jobs = [job for test in tests for job in jobs_for(test, seeds)]
    run_battery("AMOS-WD02", tests, jobs, variant, apply_variant, run, summarise, args.jobs, args.json)


if __name__ == "__main__":
    main()
