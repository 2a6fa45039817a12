"""Evaluation backends on obstacle-avoidance-wd02: throughput, scaling and per-generation overhead.

    python benchmarks/bench_backends.py [--population 16] [--generations 3] [--steps 0] [--no-ray] [--json]

For serial and for process and Ray with 1 and 2 workers, the same population (the task's start network
mutated for a few generations, so the networks differ) is evaluated ``--generations`` times, each time
with that generation's episode seeds, after one warm-up generation (workers started, robots built, numba
compiled). Reported per backend: episodes per second, simulated seconds per wall second, and the median
wall time of a generation. Scaling efficiency is rate(2 workers) / (2 × rate(1 worker)).

Overheads: *engine* is what an ``Evolution.step`` costs besides the evaluation (reproduction, variation,
selection, bookkeeping: ``wall_s − evaluation_s`` of the history); *backend* is the time a generation
with ``evaluation_steps = 1`` takes on each backend (dispatching one batch per individual, pickling,
collecting), i.e. the fixed cost of a generation that the backend adds to the episodes themselves.
"episodes/CPU s" divides by the CPU time the evaluating processes used (from /proc): it shows the cost of an
episode independent of other load on the machine, which the wall-clock columns include. Every backend's
fitness values are checked to equal the serial ones, bit for bit. ``--json`` prints one JSON object with the
same figures instead of the table.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numba
import numpy as np

from ens3.backends import make_backend
from ens3.evaluation import episode_seeds
from ens3.evolution import Evolution
from ens3.task import task_params
from tasks import get_task

TASK = get_task("obstacle-avoidance-wd02")


def _population(size: int):
    """A varied population: the evaluated individuals of a short serial run."""
    run = Evolution(TASK, task_params(TASK, {"population": size, "evaluation_steps": 1, "p_insert_synapse": 0.5}), 11)
    run.run(3)
    return run, run.population.take(np.arange(size) % len(run.population))


def _cpu_seconds(pids: list[int]) -> float:
    """User + system CPU time of processes so far (Linux /proc)."""
    total = 0
    for pid in pids:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def _pids(backend) -> list[int]:
    if hasattr(backend, "worker_pids"):
        return backend.worker_pids()
    if hasattr(backend, "actor_pids"):
        return backend.actor_pids()
    return [os.getpid()]


def _measure(backend, population, generations: int, steps: int) -> tuple[list[float], float, np.ndarray]:
    """Wall time of each generation, CPU seconds the evaluating processes used, the last fitness values."""
    backend.evaluate(TASK, population, episode_seeds(1, 0, population.ids), steps)  # warm-up
    pids = _pids(backend)
    cpu = _cpu_seconds(pids)
    times, fitness = [], None
    for g in range(1, generations + 1):
        start = time.perf_counter()
        fitness = backend.evaluate(TASK, population, episode_seeds(1, g, population.ids), steps).fitness
        times.append(time.perf_counter() - start)
    return times, _cpu_seconds(pids) - cpu, fitness


def measure(args) -> dict:
    """Every backend on the same population: the figures of the table, as one dict."""
    engine_run, population = _population(args.population)
    P = len(population)
    steps = TASK.steps(args.steps)
    episodes = P * len(TASK.episodes)
    sim_seconds = episodes * steps / TASK.rate_hz
    history = engine_run.history
    engine = [w - e for w, e in zip(history["wall_s"], history["evaluation_s"])]
    result = {
        "numba": numba.__version__,
        "threads": numba.get_num_threads(),
        "task": TASK.name,
        "population": P,
        "episodes_per_individual": len(TASK.episodes),
        "steps": steps,
        "episode_s": steps / TASK.rate_hz,
        "generations": args.generations,
        "engine_overhead_ms": 1e3 * statistics.median(engine),
        "cpus": os.cpu_count(),
        "load_before": list(os.getloadavg()),
    }

    configs = [("serial", None), ("process", 1), ("process", 2)]
    if not args.no_ray:
        configs += [("ray", 1), ("ray", 2)]
    rates: dict[tuple[str, int | None], float] = {}
    reference = None
    backends = []
    for name, workers in configs:
        with make_backend(name, workers) as backend:
            times, cpu, fitness = _measure(backend, population, args.generations, steps)
            idle, _, _ = _measure(backend, population, args.generations, 1)
        if reference is None:
            reference = fitness
        assert np.array_equal(fitness, reference), f"{name} {workers}: fitness differs from serial"
        t = statistics.median(times)
        rates[(name, workers)] = episodes / t
        backends.append(
            {
                "backend": name,
                "workers": workers or 1,
                "s_per_generation": t,
                "episodes_per_s": episodes / t,
                "sim_s_per_wall_s": sim_seconds / t,
                "episodes_per_cpu_s": episodes * args.generations / cpu,
                "one_step_generation_ms": 1e3 * statistics.median(idle),
            }
        )
    result["backends"] = backends
    scaling = {}
    for name in ("process", "ray"):
        if (name, 1) in rates:
            efficiency = rates[(name, 2)] / (2 * rates[(name, 1)])
            scaling[name] = {"efficiency": efficiency, "speedup": 2 * efficiency}
    result["scaling"] = scaling
    result["load_after"] = list(os.getloadavg())
    result["bit_identical"] = True  # the assertion above stops the script otherwise
    return result


def print_table(r: dict) -> None:
    """The figures of :func:`measure` as text."""
    print(
        f"{r['task']}: {r['population']} individuals × {r['episodes_per_individual']} episodes × "
        f"{r['episode_s']:g} s per generation, {r['generations']} generations after a warm-up"
    )
    print(f"engine overhead per generation (R, V, S, bookkeeping): {r['engine_overhead_ms']:.2f} ms")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in r['load_before'])} on {r['cpus']} CPUs")
    print(
        f"\n{'backend':<10} {'workers':>7} {'s/generation':>13} {'episodes/s':>11} {'sim s/wall s':>13} "
        f"{'episodes/CPU s':>15} {'1-step gen ms':>14}"
    )
    for b in r["backends"]:
        print(
            f"{b['backend']:<10} {b['workers']:>7} {b['s_per_generation']:>13.2f} {b['episodes_per_s']:>11.2f} "
            f"{b['sim_s_per_wall_s']:>13.1f} {b['episodes_per_cpu_s']:>15.2f} {b['one_step_generation_ms']:>14.1f}"
        )
    print()
    for name, s in r["scaling"].items():
        print(f"{name}: scaling efficiency 1 -> 2 workers {s['efficiency']:.2f} (speed-up {s['speedup']:.2f}×)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in r['load_after'])}")
    print("all backends gave the serial fitness values bit for bit")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--population", type=int, default=16)
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--steps", type=int, default=0, help="control steps per episode (0: the task's 4 s)")
    parser.add_argument("--no-ray", action="store_true")
    parser.add_argument("--json", action="store_true", help="print one JSON object with the figures, no table")
    args = parser.parse_args()
    result = measure(args)
    if args.json:
        print(json.dumps(result))
    else:
        print_table(result)


if __name__ == "__main__":
    main()
