"""How much of an ENS³ generation is not evaluation (selection, variation, packing, bookkeeping).

Issue 3 asks that, for a DataReader task at N = 50 and T = 6000, everything but the one
``hinton.execute_population`` call costs at most 5 % of the generation.

    python benchmarks/bench_engine.py [--generations 200] [--population 50] [--steps 6000]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from ens3.config import task_params
from ens3.evolution import Evolution
from tasks import get_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=200)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    task = get_task("auditory-lowpass")
    params = task_params(task, {"population": args.population, "evaluation_steps": args.steps})
    run = Evolution(task, params, args.seed)
    run.run(3)  # compile / load every kernel first
    start = time.perf_counter()
    run.run(3 + args.generations)
    elapsed = time.perf_counter() - start
    wall = np.array(run.history["wall_s"][3:])
    evaluation = np.array(run.history["evaluation_s"][3:])
    rest = wall - evaluation
    evaluated = np.array(run.history["population"][3:])
    print(f"numba {numba.__version__}, {numba.get_num_threads()} threads; auditory-lowpass, N = {args.population}, "
          f"T = {args.steps}, {args.generations} generations in {elapsed:.2f} s")
    print(f"  individuals evaluated per generation: mean {evaluated.mean():.1f}")
    print(f"  per generation: {1e3 * wall.mean():.3f} ms, of which evaluation {1e3 * evaluation.mean():.3f} ms and "
          f"the rest {1e3 * rest.mean():.3f} ms (median {1e3 * np.median(rest):.3f} ms)")
    print(f"  the rest is {100 * rest.sum() / wall.sum():.2f} % of the generation time (goal <= 5 %)")
    print(f"  evaluation throughput: {evaluated.sum() * args.steps / evaluation.sum() / 1e6:.1f} M network-steps/s")


if __name__ == "__main__":
    main()
