"""The main job over several seeds: best fitness, network size, and whether the filter works.

For each seed, ``auditory-lowpass`` runs for 100 generations with its defaults; the best network is
then driven with 48 kHz unit sines: it *passes* 100 Hz when its output rises above 0.5 and
*suppresses* 1000 Hz when its output stays below 0 (after a 0.1 s transient).

    python benchmarks/lowpass_seeds.py [--seeds 1 2 3 4 5] [--generations 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import hinton
from ens3.config import task_params
from ens3.evolution import Evolution
from tasks import get_task


def steady_output(module, frequency_hz: float, rate_hz: float = 48000.0, seconds: float = 0.2) -> np.ndarray:
    x = np.sin(2 * np.pi * frequency_hz * np.arange(int(rate_hz * seconds)) / rate_hz)
    out = hinton.execute(module, x)[:, module.index_of(module.outputs[0].id)]
    return out[len(out) // 2 :]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--generations", type=int, default=100)
    args = parser.parse_args()
    task = get_task("auditory-lowpass")
    print(f"auditory-lowpass, {args.generations} generations, task defaults")
    print(f"{'seed':>4}  {'F (raw)':>8}  {'system':>8}  {'hidden':>6}  {'synapses':>8}  {'100 Hz max':>10}  "
          f"{'1000 Hz max':>11}  {'filter':>6}  {'time':>6}")
    fitness, working = [], 0
    for seed in args.seeds:
        start = time.perf_counter()
        run = Evolution(task, task_params(task), seed)
        run.run(args.generations)
        best = run.best_module()
        low, high = steady_output(best, 100.0).max(), steady_output(best, 1000.0).max()
        works = low > 0.5 and high < 0.0
        working += works
        fitness.append(run.best.raw_fitness[0])
        print(f"{seed:>4}  {run.best.raw_fitness[0]:8.3f}  {run.best.system_fitness[0]:8.3f}  "
              f"{len(best.hidden):>6}  {len(best.synapses):>8}  {low:10.3f}  {high:11.3f}  "
              f"{'yes' if works else 'no':>6}  {time.perf_counter() - start:5.1f}s")
    print(f"median best raw fitness {np.median(fitness):.3f}; a working filter in {working} of {len(args.seeds)} seeds")


if __name__ == "__main__":
    main()
