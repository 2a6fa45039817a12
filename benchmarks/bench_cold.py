"""Why the rest of a generation costs more in the run loop than alone: what runs after milliseconds of anything
runs cold.

The rest of a generation (R + V, packing, S: ``breed``, ``pack_dense``, ``select_generation``) is timed
warm — called again and again — and right after each of: the real evaluation kernel, a scalar loop of the same
duration that touches no memory, and a sleep of the same duration. If only the kernel slowed the rest down, its
memory traffic or vector units would be to blame; when the spin and the sleep do too, it is the machine (timer
ticks, the hypervisor) that leaves caches and branch predictors cold after a few milliseconds.

    NUMBA_NUM_THREADS=1 taskset -c 0 python benchmarks/bench_cold.py [--repeats 400] [--steps 6000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

import hinton
from ens3.evolution import Evolution
from ens3.selection import select_generation
from ens3.task import task_params
from ens3.variation import breed
from tasks import get_task


@njit(cache=True)
def _spin(n: int) -> float:
    s = 0.0
    for i in range(n):
        s = s * 0.999 + i
    return s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=400)
    parser.add_argument("--steps", type=int, default=6000)
    args = parser.parse_args()
    task = get_task("auditory-lowpass")
    params = task_params(task, {"population": 50, "evaluation_steps": args.steps})
    run = Evolution(task, params, seed=1)
    run.run(30)
    parents = run.population
    x, targets = task.buffer.inputs[: args.steps], task.buffer.targets[: args.steps]
    everyone = breed(parents, params, run._key, run.next_id)
    packed = hinton.pack_dense(
        everyone.alive,
        everyone.bias,
        everyone.decay,
        everyone.weights,
        everyone.connected,
        everyone.n_inputs,
        everyone.n_outputs,
    )
    raw = task.evaluate(packed, args.steps)

    rng = np.random.default_rng(0)

    def rest() -> None:
        e = breed(parents, params, run._key, run.next_id)
        hinton.pack_dense(e.alive, e.bias, e.decay, e.weights, e.connected, e.n_inputs, e.n_outputs)
        select_generation(everyone, raw, params, rng)

    def kernel() -> None:
        hinton.execute_population(packed, x, targets)

    start = time.perf_counter()
    for _ in range(20):
        kernel()
    duration = (time.perf_counter() - start) / 20
    start, n = time.perf_counter(), 1_000_000
    _spin(n)
    spin_n = max(1, int(n * duration / (time.perf_counter() - start)))
    before = {
        "nothing (warm)": lambda: None,
        "the evaluation kernel": kernel,
        "a scalar loop as long": lambda: _spin(spin_n),
        "a sleep as long": lambda: time.sleep(duration),
    }
    print(f"auditory-lowpass, T = {args.steps}, {len(everyone)} individuals; the kernel takes {1e6 * duration:.0f} us")
    for name, first in before.items():
        times = []
        for _ in range(args.repeats):
            first()
            t = time.perf_counter()
            rest()
            times.append(time.perf_counter() - t)
        print(f"  R + V, packing and S after {name:22s} {1e6 * np.median(times):7.1f} us (median)")


if __name__ == "__main__":
    main()
