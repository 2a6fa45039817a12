"""Evolved against hand-designed controllers on held-back episodes and seeds (docs/tasks.md).

    python benchmarks/compare_controllers.py [--obstacle DIR… [--long 12]] [--locomotion DIR…] [--tropism DIR…]
                                             [--seeds 5] [--seconds 6]

For each run given, the best network ever found (its checkpoint's ``best``) and the book's hand-designed
network (once for all the runs of a task) are evaluated on episodes evolution never saw, with the same seeds
(1000, 1001, …) for both:

- ``obstacle-avoidance-wd02``: the evolved antenna preprocessing vs ``antenna-2`` (Fig. 5.20), on the held-back
  arenas and start poses ``tasks.walking.OBSTACLE_HELD_BACK``, and 20 s on open ground (how far from its start
  each ends, and how far it turned: a network that circles scores well on short episodes among obstacles); with
  ``--long N``, 120 s in ``obstacles`` with sensor seeds 0…N−1 (``tasks.behaviours.obstacles.contact_over_seeds``);
- ``locomotion-wd06``: the evolved modular controller vs ``modular-controller-wd06`` (Fig. 5.35), walking from
  start headings of 45°, 135° and −90° on bare ground;
- ``sound-tropism-wd02``: the evolved auditory signal processing vs the book's ``auditory-signal-processing``
  (its direction stage evolved offline, Fig. 5.10), on ``tasks.sound_tropism.TROPISM_HELD_BACK``.

Each row gives the mean score over episodes and seeds (the task's own score, docs/tasks.md), with the mean of its
parts: forward progress (m), collisions and seconds stuck, or forward progress, sideways drift (m) and heading
change (°).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from ens3.checkpoint import load_checkpoint
from tasks import get_task, load_module
from tasks.sim_task import Episode
from tasks.sound_tropism import TROPISM_HELD_BACK
from tasks.walking import OBSTACLE_HELD_BACK, STUCK_M, WINDOW_S, locomotion_score, window_progress
from yars_compat.recording import Recording, record

LOCOMOTION_HELD_BACK = (
    Episode(None, (0.0, 0.0, 45.0)),
    Episode(None, (0.0, 0.0, 135.0)),
    Episode(None, (0.0, 0.0, -90.0)),
)


def _obstacle_parts(m: Recording) -> dict[str, float]:
    forward, moved, clean = window_progress(m)
    return {
        "forward_m": float(forward[clean].sum()),
        "collisions": m.collisions(),
        "stuck_s": float(np.count_nonzero(moved < STUCK_M)) * WINDOW_S,
    }


def _locomotion_parts(m: Recording) -> dict[str, float]:
    (x0, y0, yaw0), (x1, y1, yaw1) = m.trajectory[0], m.trajectory[-1]
    h = np.array([math.cos(yaw0), math.sin(yaw0)])
    d = np.array([x1 - x0, y1 - y0])
    return {
        "forward_m": float(d @ h),
        "sideways_m": abs(float(h[0] * d[1] - h[1] * d[0])),
        "heading_deg": abs(math.degrees(float(yaw1 - yaw0))),
    }


#: open ground, scored as walking straight on, and for how long the obstacle networks walk there: to tell a network
#: that circles from one that walks straight
OPEN, OPEN_SECONDS = Episode("open", score=locomotion_score), 20.0


def _open_parts(m: Recording) -> dict[str, float]:
    (x0, y0, yaw0), (x1, y1, yaw1) = m.trajectory[0], m.trajectory[-1]
    return {"displacement_m": math.hypot(x1 - x0, y1 - y0), "turned_deg": math.degrees(float(yaw1 - yaw0))}


#: how long the obstacle networks walk in ``obstacles`` with ``--long`` (as ``contact_over_seeds``)
LONG_SECONDS = 120.0


def _long_parts(task, network, n_seeds: int) -> dict[str, float]:
    from tasks.behaviours.obstacles import contact_over_seeds

    rows = contact_over_seeds(task.robot, range(n_seeds), LONG_SECONDS, preprocessing=network)
    contact = np.array([r["contact_s"] for r in rows])
    return {
        "contact_median_s": float(np.median(contact)),
        "contact_mean_s": float(contact.mean()),
        "contact_max_s": float(contact.max()),
        "over_30_s": int((contact > 30).sum()),
        "upside_down": sum(r["fell"] for r in rows),
        "path_median_m": float(np.median([r["path_length_m"] for r in rows])),
    }


def _tropism_parts(m: Recording) -> dict[str, float]:
    d = np.linalg.norm(m.trajectory[:, :2] - np.asarray(m.source), axis=1)
    return {"start_m": float(d[0]), "closest_m": float(d.min()), "end_m": float(d[-1])}


def _evaluate(task, network, episodes, seeds, seconds, parts) -> dict[str, float]:
    """Mean score and mean parts of ``network`` over ``episodes`` × ``seeds``."""
    from yars_compat.robot import Robot

    steps = int(round(seconds * task.rate_hz))
    scores, rows, penalised = [], [], 0
    for episode in episodes:
        with Robot(
            task.robot, rate_hz=task.rate_hz, seed=0, arena=episode.build_arena(), auditory=task.auditory
        ) as robot:
            for seed in seeds:
                controller = task.controller_for(robot, network)
                controller.reset(seed)
                m = record(controller, robot, steps)
                score = task.score_of(m, episode)
                if score is None:
                    scores.append(task.penalty)
                    penalised += 1
                    continue
                scores.append(score)
                rows.append(parts(m))
    mean = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]} if rows else {}
    return {"score": float(np.mean(scores)), "penalised": penalised, **mean}


def _report(title: str, results: dict[str, dict[str, float]]) -> None:
    print(title)
    keys = list(next(iter(results.values())))
    width = {k: max(13, len(k) + 2) for k in keys}
    print(f"  {'network':<34}" + "".join(f"{k:>{width[k]}}" for k in keys))
    for name, r in results.items():
        print(
            f"  {name:<34}"
            + "".join(f"{r[k]:>{width[k]}.3f}" if isinstance(r[k], float) else f"{r[k]:>{width[k]}}" for k in keys)
        )


#: option -> (task, held-back episodes and what they are, the score's parts, the rivals of the evolved network: row
#: name -> library module, None for the task's start network)
COMPARISONS = {
    "obstacle": (
        "obstacle-avoidance-wd02",
        OBSTACLE_HELD_BACK,
        "held-back episodes",
        _obstacle_parts,
        {"antenna-2 (book, Fig. 5.20)": "antenna-2", "empty (start of evolution)": None},
    ),
    "locomotion": (
        "locomotion-wd06",
        LOCOMOTION_HELD_BACK,
        "held-back start headings",
        _locomotion_parts,
        {"modular-controller-wd06 (book)": "modular-controller-wd06"},
    ),
    "tropism": (
        "sound-tropism-wd02",
        TROPISM_HELD_BACK,
        "held-back start poses",
        _tropism_parts,
        {"auditory-signal-processing (book)": "auditory-signal-processing", "zero direction stage (start)": None},
    ),
}


def _compare(option: str, run_dirs: list[str], seeds: list[int], seconds: float, long_seeds: int = 0) -> None:
    name, episodes, what, parts, rivals = COMPARISONS[option]
    task = get_task(name)
    networks = {}
    for k, run_dir in enumerate(run_dirs, 1):
        row = f"evolved {k}" if len(run_dirs) > 1 else "evolved"
        c = load_checkpoint(run_dir)
        evolved = networks[row] = c.best.to_module(0, name=row)
        print(
            f"{row}: {run_dir}, generation {c.generation}, best found in generation {c.best_generation}"
            + (f", {len(evolved.hidden)} hidden, {len(evolved.synapses)} synapses:" if option == "obstacle" else "")
        )
        if option == "obstacle":
            for s in evolved.synapses:
                print(
                    f"    {evolved.labels()[evolved.index_of(s.source)]} -> "
                    f"{evolved.labels()[evolved.index_of(s.target)]}: {s.weight:+.3f}"
                )
    networks |= {row: load_module(m) if m else task.start for row, m in rivals.items()}
    _report(
        f"{name}, {what} × {len(seeds)} seeds, {seconds:g} s:",
        {row: _evaluate(task, network, episodes, seeds, seconds, parts) for row, network in networks.items()},
    )
    if option == "obstacle":  # a network that turns all the time can score well on short episodes among obstacles
        _report(
            f"{name}, open ground × {len(seeds)} seeds, {OPEN_SECONDS:g} s (a circler ends near its start):",
            {
                row: _evaluate(task, network, (OPEN,), seeds, OPEN_SECONDS, _open_parts)
                for row, network in networks.items()
            },
        )
        if long_seeds:
            _report(
                f"{name}, obstacles, {LONG_SECONDS:g} s × sensor seeds 0–{long_seeds - 1}: seconds in contact, "
                "runs over 30 s in contact, upside down at the end, path:",
                {row: _long_parts(task, network, long_seeds) for row, network in networks.items()},
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--obstacle", metavar="RUN_DIR", nargs="+", help="runs of obstacle-avoidance-wd02")
    parser.add_argument("--locomotion", metavar="RUN_DIR", nargs="+", help="runs of locomotion-wd06")
    parser.add_argument("--tropism", metavar="RUN_DIR", nargs="+", help="runs of sound-tropism-wd02")
    parser.add_argument("--seeds", type=int, default=5, help="seeds per episode (1000, 1001, …)")
    parser.add_argument(
        "--seconds",
        type=float,
        default=6.0,
        help="episode length (s); evolution uses 8 for obstacle avoidance, 4 for locomotion, 6 for sound tropism",
    )
    parser.add_argument(
        "--long",
        type=int,
        default=0,
        metavar="N",
        help="with --obstacle: also 120 s in `obstacles` with sensor seeds 0…N−1 (≈ 10 s a run)",
    )
    args = parser.parse_args()
    seeds = list(range(1000, 1000 + args.seeds))
    given = [option for option in COMPARISONS if getattr(args, option)]
    if not given:
        parser.error("give --obstacle, --locomotion and/or --tropism RUN_DIR")
    for option in given:
        _compare(option, getattr(args, option), seeds, args.seconds, args.long)


if __name__ == "__main__":
    main()
