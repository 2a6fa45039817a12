"""Evolution results against the book: best fitness and network size after the book's number of generations.

    python benchmarks/reproduce_evolution.py evolved-advanced-auditory --generations 55 --seeds 1 2 3
    python benchmarks/reproduce_evolution.py tactile --generations 800 --seeds 1 2 3
    python benchmarks/reproduce_evolution.py sound-direction --generations 260 --set symmetric=true

Each seed runs the task with its defaults and any ``--set key=value`` (``ens3 evolve TASK --generations G --seed S
--set …`` gives the same run); the median over the seeds is what docs/reproduction.md reports.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ens3.evolution import Evolution
from ens3.params import parse_set
from ens3.task import task_params
from tasks import get_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("task")
    parser.add_argument("--generations", type=int, required=True)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--save", help="write the median seed's best network to this JSON file")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="an evolution parameter")
    args = parser.parse_args()
    task = get_task(args.task)
    params = parse_set(args.set, task_params(task))
    rows = []
    for seed in args.seeds:
        start = time.perf_counter()
        run = Evolution(task, params, seed)
        run.run(args.generations)
        b = run.best
        rows.append((float(b.raw_fitness[0]), int(b.n_hidden[0]), int(b.n_synapses[0]), seed, run))
        print(
            f"seed {seed}: F = {b.raw_fitness[0]:.4f} (system {b.system_fitness[0]:.4f}), {int(b.n_hidden[0])} hidden, "
            f"{int(b.n_synapses[0])} synapses, found in generation {run.best_generation}; "
            f"{time.perf_counter() - start:.1f} s",
            flush=True,
        )
    rows.sort(key=lambda r: r[0])
    median = rows[(len(rows) - 1) // 2]  # the middle seed (of an even number, the lower of the two middle ones)
    print(
        f"{args.task} after {args.generations} generations: median seed {median[3]}, F = {median[0]:.4f} "
        f"({median[1]} hidden, {median[2]} synapses; the mean of all seeds {np.mean([r[0] for r in rows]):.4f})"
    )
    if args.save:
        median[4].best_module().with_(name=args.task).save(args.save)
        print(f"saved seed {median[3]}'s best network to {args.save}")


if __name__ == "__main__":
    main()
