"""How much of an ENS³ generation is not evaluation, and where that time goes.

Issue 3 asks that, for a DataReader task at N = 50 and T = 6000, everything but the one
``hinton.execute_population`` call (reproduction, variation, packing, selection, bookkeeping) costs
at most 5 % of the generation.

    python benchmarks/bench_engine.py [--generations 300] [--repeats 5] [--population 50] [--steps 6000]

Each phase is timed by wrapping the function ``Evolution.step`` calls for it (found by name where
``ens3.evolution`` and ``ens3.evaluation`` look it up); "bookkeeping" is what is left of the
generation's wall time: the Python of ``step`` itself (history row, best-ever, ids). Timings are
per generation, medians over all generations of all repeats; the share of the rest is also given
per repeat (median generation), so that noise from other processes on the machine shows.

``--neat`` (``pip install -e '.[bench]'``) measures the peer the same way (``neat_peer.py``): neat-python's
``Population`` on the same task, N and T, each generation evaluated by the same one ``execute_population``
call, so that only the engines differ: neat's own time per generation (reproduction, speciation,
stagnation, statistics) and the conversion of its genomes into a packed population, against ENS³'s rest.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numba
import numpy as np

import ens3.evaluation
import ens3.evolution
import hinton
import tasks.buffer_task
from ens3.evaluation import is_simulator_task
from ens3.evolution import Evolution
from ens3.task import task_params
from tasks import get_task
from tasks.auditory import is_lowpass

#: phase -> (module, attribute) of the functions timed for it, where they exist
PHASES = {
    "evaluation": [(hinton, "execute_population")],
    "fitness": [(tasks.buffer_task, "fitness")],  # the formula of E (before 47c9e70: also a kernel summing E)
    "breeding": [(Evolution, "_reproduce")],  # R and V, one compiled call
    "packing": [(ens3.evaluation, "pack_dense")],
    "selection": [(ens3.evolution, "select_generation")],  # S: the counts, in place
}


def instrument(spent: dict[str, float]) -> None:
    """Wrap every function of :data:`PHASES` so that it adds its time to ``spent[phase]`` (and, for the
    evaluation, the CPU time of this thread to ``spent["evaluation_cpu"]``)."""
    clock, cpu = time.perf_counter, time.thread_time
    for phase, places in PHASES.items():
        for owner, name in places:
            original = owner.__dict__.get(name) if isinstance(owner, type) else getattr(owner, name, None)
            if original is None:
                continue

            def timed(*args, _f=original, _phase=phase, **kwargs):
                start, start_cpu = clock(), cpu()
                try:
                    return _f(*args, **kwargs)
                finally:
                    spent[_phase] += clock() - start
                    if _phase == "evaluation":
                        spent["evaluation_cpu"] += cpu() - start_cpu
                        spent["networks"] += len(args[0])

            setattr(owner, name, timed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--task", default="auditory-lowpass", help="a Data Reader task (`ens3 tasks`)")
    parser.add_argument("--neat", action="store_true", help="also measure neat-python's engine on the same task")
    args = parser.parse_args()
    task = get_task(args.task)
    if is_simulator_task(task):  # its evaluation is not the one execute_population call this times
        parser.error(f"{args.task} is a simulator task; the engine's rest is measured on Data Reader tasks")
    params = task_params(task, {"population": args.population, "evaluation_steps": args.steps})
    spent: dict[str, float] = defaultdict(float)
    instrument(spent)
    rows: list[dict[str, float]] = []
    shares, individuals, networks = [], [], []
    for repeat in range(args.repeats):
        run = Evolution(task, params, seed=1 + repeat)
        run.run(3)  # compile / load every kernel first
        first = len(rows)
        for _ in range(args.generations):
            spent.clear()
            start, start_cpu = time.perf_counter(), time.thread_time()
            run.step()
            wall, cpu = time.perf_counter() - start, time.thread_time() - start_cpu
            row = {"wall": wall, **spent}
            row["rest_cpu"] = cpu - row.pop("evaluation_cpu", 0.0)
            networks.append(row.pop("networks", 0))
            row["bookkeeping"] = wall - sum(v for k, v in spent.items() if k not in ("evaluation_cpu", "networks"))
            rows.append(row)
            individuals.append(run.history["population"][-1])
        wall = np.array([r["wall"] for r in rows[first:]])
        rest = wall - np.array([r.get("evaluation", 0.0) for r in rows[first:]])
        shares.append(100 * np.median(rest) / np.median(wall))
    phases = ["evaluation", *[p for p in PHASES if p != "evaluation"], "bookkeeping"]
    median = {p: np.median([r.get(p, 0.0) for r in rows]) for p in ["wall", *phases]}
    rest = np.array([r["wall"] - r.get("evaluation", 0.0) for r in rows])
    print(
        f"numba {numba.__version__}, {numba.get_num_threads()} threads; {args.task}, N = {args.population}, "
        f"T = {args.steps}; {args.repeats} runs x {args.generations} generations, "
        f"{np.mean(individuals):.1f} individuals per generation, {np.mean(networks):.1f} of them run "
        "(the parents keep their fitness)"
    )
    print(f"  median per generation (us): wall {1e6 * median['wall']:.1f}")
    for p in phases:
        if any(p in r for r in rows):
            print(f"    {p:13s} {1e6 * median[p]:8.1f}")
    print(f"    {'rest':13s} {1e6 * np.median(rest):8.1f}  (everything but evaluation)")
    rest_cpu = np.median([r["rest_cpu"] for r in rows])
    print(f"    {'rest, CPU':13s} {1e6 * rest_cpu:8.1f}  (this thread's CPU time: less disturbed by other processes)")
    print(
        f"  the rest is {100 * np.median(rest) / median['wall']:.2f} % of the median generation "
        f"(per run: {', '.join(f'{s:.2f}' for s in shares)} %; goal <= 5 %)"
    )
    evaluation = np.array([r.get("evaluation", 0.0) for r in rows])
    low = np.percentile(evaluation, 10)
    print(
        f"  with the least disturbed evaluations (10th percentile, {1e6 * low:.0f} us) and the rest's CPU time: "
        f"{100 * rest_cpu / (rest_cpu + low):.2f} %"
    )
    print(
        f"  evaluation throughput: {np.median(np.array(networks) * args.steps / evaluation) / 1e6:.0f} "
        "M network-steps/s (median)"
    )
    if args.neat:
        neat_peer(task, args)


def neat_peer(task, args) -> None:
    """neat-python's generation on ``task`` as :func:`main` measures ENS³'s (median over the generations)."""
    import neat
    from neat_peer import check_agreement, evaluator, neat_config, neat_module

    config = neat_config(args.population, task.n_inputs, task.n_outputs)
    rows: list[dict[str, float]] = []
    for repeat in range(args.repeats):
        spent: dict[str, float] = {}
        evaluate = evaluator(task, args.steps, spent)
        population = neat.Population(config, seed=1 + repeat)
        population.run(evaluate, 3)  # as for ENS³: warm first
        for _ in range(args.generations):
            start = time.perf_counter()
            population.run(evaluate, 1)
            rows.append({"wall": time.perf_counter() - start, **spent})
        check_agreement(population.best_genome, config, task.buffer.inputs[:500])
        best = neat_module(population.best_genome, config)
        works = f", a working low-pass filter: {is_lowpass(best)}" if task.name == "auditory-lowpass" else ""
        print(
            f"  neat-python run {repeat + 1}: best raw fitness {population.best_genome.fitness:.4f}, "
            f"{len(best.hidden)} hidden, {len(best.synapses)} synapses{works}"
        )
    median = {k: np.median([r[k] for r in rows]) for k in ("wall", "evaluation", "packing")}
    rest = np.median([r["wall"] - r["evaluation"] for r in rows])
    print(
        f"neat-python {neat.__version__}, the same task, N and T, "
        f"{args.repeats} runs x {args.generations} generations; median per generation (us):"
    )
    print(f"    wall          {1e6 * median['wall']:8.1f}")
    print(f"    evaluation    {1e6 * median['evaluation']:8.1f}  (the same execute_population call)")
    print(f"    packing       {1e6 * median['packing']:8.1f}  (genomes into neuro-modules, hinton.pack)")
    print(
        f"    rest          {1e6 * rest:8.1f}  (everything but evaluation; neat's own: "
        f"{1e6 * (rest - median['packing']):.1f})"
    )
    print(f"  the rest is {100 * rest / median['wall']:.2f} % of the median generation")


if __name__ == "__main__":
    main()
