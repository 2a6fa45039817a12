"""Trace obstacle avoidance: every contact onset of a link with an obstacle or wall, with what the machine was doing.

    python benchmarks/trace_contacts.py --robot amos-wd06 --arena chair-legs --seed 2 [--seconds 60] [--every 0]

Each line: the time, the body's middle (x, y) and heading, what the antenna preprocessing commands (forward, back,
turn-left, turn-right: from its two outputs), the IR readings in sensor order, and the links that started touching
(``link@obstacle``: the obstacle's index in the arena file, or ``wall``). ``--every S`` also prints a line every S
seconds while nothing new touches. This is how the traced explanations in docs/robots-measurements.md ("What gets
WD02 stuck", "Why the legs touch", the dead end's back and forth) were made.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from tasks.controllers import ComposedController  # noqa: E402
from yars_compat.robot import Robot  # noqa: E402


def mode(outputs) -> str:
    """What the preprocessing's outputs O1 (right), O2 (left) command: both off forward, both on back, else a turn
    away from the side whose output is on."""
    right, left = (float(v) > 0.0 for v in outputs[:2])
    return {(False, False): "forward", (True, True): "back", (True, False): "turn-left"}.get(
        (right, left), "turn-right"
    )


def trace(robot: str, arena: str, seed: int = 0, seconds: float = 60.0, every: float = 0.0):
    """Yield one line per contact onset (and every ``every`` seconds, if > 0)."""
    with Robot(robot, seed=seed, arena=arena) as r:
        ctrl = ComposedController(r, "obstacle-avoidance")
        ctrl.reset(seed)
        p, c = r._p, r._client
        names = {index: name for name, index in r.link_index.items()}
        n_walls = len(r.arena.wall_boxes())
        place = {body: ("wall" if k < n_walls else str(k - n_walls)) for k, body in enumerate(r.obstacle_bodies)}
        touching: set[str] = set()
        period = int(round(every * r.rate_hz)) if every > 0 else 0
        for step in range(int(round(seconds * r.rate_hz))):
            sensors = ctrl.step()
            now = {
                f"{names.get(cp[3], 'trunk')}@{place[cp[2]]}"
                for cp in p.getContactPoints(bodyA=r.body, physicsClientId=c)
                if cp[2] in place
            }
            new = now - touching
            touching = now
            if new or (period and step % period == 0):
                x, y = r.base_position()[:2]
                ir = " ".join(f"{v:+.1f}" for v in sensors[: len(r.ir.mounts)])
                yield (
                    f"{r.time:6.2f} s  x {x:+.2f} y {y:+.2f} yaw {math.degrees(r.base_yaw()):+5.0f}  "
                    f"{mode(ctrl.ir_outputs):10s} ir {ir}  " + (" ".join(sorted(new)) if new else "-")
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="amos-wd06", choices=("amos-wd02", "amos-wd06"))
    ap.add_argument("--arena", default="chair-legs", help="a built-in arena or an arena file")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--every", type=float, default=0.0, help="also a line every this many seconds (0: only contacts)")
    args = ap.parse_args()
    for line in trace(args.robot, args.arena, args.seed, args.seconds, args.every):
        print(line, flush=True)


if __name__ == "__main__":
    main()
