"""How much of an ENS³ generation is not evaluation, and where that time goes.

The goal for a Data Reader task at N = 50 and T = 6000: everything but the one ``hinton.execute_population``
call (reproduction, variation, packing, selection, bookkeeping) costs at most 5 % of the generation.

    python benchmarks/bench_engine.py [--generations 300] [--repeats 5] [--population 50] [--steps 6000] [--json]

Each phase is timed by wrapping the function ``Evolution.step`` calls for it (found by name where
``ens3.evolution`` and ``tasks.buffer_task`` look it up); "bookkeeping" is what is left of the
generation's wall time: the Python of ``step`` itself (history row, best-ever, ids). Timings are
per generation, medians over all generations of all repeats; the share of the rest is also given
per repeat (median generation), so that noise from other processes on the machine shows.

``--neat`` (``pip install -e '.[bench]'``) measures the peer the same way (``neat_peer.py``): neat-python's
``Population`` on the same task, N and T, each generation evaluated by the same one ``execute_population``
call, so that only the engines differ: neat's own time per generation (reproduction, speciation,
stagnation, statistics) and the conversion of its genomes into a packed population, against ENS³'s rest.

``--json`` prints one JSON object with the same figures (configuration, medians per phase in µs, the shares)
instead of the table.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict

import numba
import numpy as np

import ens3.evolution
import hinton
import tasks.buffer_task
from ens3.evolution import Evolution
from ens3.task import task_params
from tasks import get_task
from tasks.auditory import is_lowpass

#: phase -> (module, attribute) of the functions timed for it, where they exist
PHASES = {
    "evaluation": [(hinton, "execute_population")],
    "fitness": [(tasks.buffer_task, "fitness")],  # the formula of E (before 47c9e70: also a kernel summing E)
    "breeding": [(Evolution, "_reproduce")],  # R and V, one compiled call
    "packing": [(tasks.buffer_task, "pack_dense")],  # BufferTask.evaluate packs the population
    "selection": [(ens3.evolution, "select_generation")],  # S: the counts, in place
}

#: the goal: the rest (everything but evaluation) at most this share of the generation, in %
GOAL_PCT = 5.0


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


def measure(task, args) -> dict:
    """ENS³'s generation on ``task``, phase by phase: the figures of the table, as one dict."""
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
    rest_cpu = np.median([r["rest_cpu"] for r in rows])
    evaluation = np.array([r.get("evaluation", 0.0) for r in rows])
    low = np.percentile(evaluation, 10)
    return {
        "numba": numba.__version__,
        "threads": numba.get_num_threads(),
        "task": args.task,
        "population": args.population,
        "steps": args.steps,
        "repeats": args.repeats,
        "generations": args.generations,
        "individuals_per_generation": float(np.mean(individuals)),
        "networks_per_generation": float(np.mean(networks)),
        "wall_us": float(1e6 * median["wall"]),
        # the phases that were timed (a phase whose function does not exist is left out), median µs
        "phases_us": {p: float(1e6 * median[p]) for p in phases if any(p in r for r in rows)},
        "rest_us": float(1e6 * np.median(rest)),
        "rest_cpu_us": float(1e6 * rest_cpu),
        "rest_pct": float(100 * np.median(rest) / median["wall"]),
        "rest_pct_per_run": [float(s) for s in shares],
        "goal_pct": GOAL_PCT,
        "evaluation_p10_us": float(1e6 * low),
        "rest_cpu_pct_of_p10": float(100 * rest_cpu / (rest_cpu + low)),
        "throughput_m_network_steps_per_s": float(np.median(np.array(networks) * args.steps / evaluation) / 1e6),
    }


def measure_neat(task, args) -> dict:
    """neat-python's generation on ``task`` as :func:`measure` measures ENS³'s (median over the generations)."""
    import neat
    from neat_peer import check_agreement, evaluator, neat_config, neat_module

    config = neat_config(args.population, task.n_inputs, task.n_outputs)
    rows: list[dict[str, float]] = []
    runs = []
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
        runs.append(
            {
                "best_fitness": float(population.best_genome.fitness),
                "hidden": len(best.hidden),
                "synapses": len(best.synapses),
                # a working low-pass filter (auditory-lowpass only; None for other tasks)
                "lowpass": bool(is_lowpass(best)) if task.name == "auditory-lowpass" else None,
            }
        )
    median = {k: np.median([r[k] for r in rows]) for k in ("wall", "evaluation", "packing")}
    rest = np.median([r["wall"] - r["evaluation"] for r in rows])
    return {
        "neat": neat.__version__,
        "runs": runs,
        "wall_us": float(1e6 * median["wall"]),
        "evaluation_us": float(1e6 * median["evaluation"]),
        "packing_us": float(1e6 * median["packing"]),
        "rest_us": float(1e6 * rest),
        "neat_own_us": float(1e6 * (rest - median["packing"])),
        "rest_pct": float(100 * rest / median["wall"]),
    }


def print_table(result: dict) -> None:
    """The figures of :func:`measure` (and :func:`measure_neat`, under ``"neat_peer"``) as text."""
    r = result
    print(
        f"numba {r['numba']}, {r['threads']} threads; {r['task']}, N = {r['population']}, "
        f"T = {r['steps']}; {r['repeats']} runs x {r['generations']} generations, "
        f"{r['individuals_per_generation']:.1f} individuals per generation, {r['networks_per_generation']:.1f} "
        "of them run (the parents keep their fitness)"
    )
    print(f"  median per generation (us): wall {r['wall_us']:.1f}")
    for p, us in r["phases_us"].items():
        print(f"    {p:13s} {us:8.1f}")
    print(f"    {'rest':13s} {r['rest_us']:8.1f}  (everything but evaluation)")
    print(f"    {'rest, CPU':13s} {r['rest_cpu_us']:8.1f}  (this thread's CPU time: less disturbed by other processes)")
    print(
        f"  the rest is {r['rest_pct']:.2f} % of the median generation "
        f"(per run: {', '.join(f'{s:.2f}' for s in r['rest_pct_per_run'])} %; goal <= {r['goal_pct']:g} %)"
    )
    print(
        f"  with the least disturbed evaluations (10th percentile, {r['evaluation_p10_us']:.0f} us) and the rest's "
        f"CPU time: {r['rest_cpu_pct_of_p10']:.2f} %"
    )
    print(f"  evaluation throughput: {r['throughput_m_network_steps_per_s']:.0f} M network-steps/s (median)")
    n = r.get("neat_peer")
    if n is None:
        return
    for k, run in enumerate(n["runs"], 1):
        works = f", a working low-pass filter: {run['lowpass']}" if run["lowpass"] is not None else ""
        print(
            f"  neat-python run {k}: best raw fitness {run['best_fitness']:.4f}, "
            f"{run['hidden']} hidden, {run['synapses']} synapses{works}"
        )
    print(
        f"neat-python {n['neat']}, the same task, N and T, "
        f"{r['repeats']} runs x {r['generations']} generations; median per generation (us):"
    )
    print(f"    wall          {n['wall_us']:8.1f}")
    print(f"    evaluation    {n['evaluation_us']:8.1f}  (the same execute_population call)")
    print(f"    packing       {n['packing_us']:8.1f}  (genomes into neuro-modules, hinton.pack)")
    print(f"    rest          {n['rest_us']:8.1f}  (everything but evaluation; neat's own: {n['neat_own_us']:.1f})")
    print(f"  the rest is {n['rest_pct']:.2f} % of the median generation")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--task", default="auditory-lowpass", help="a Data Reader task (`ens3 tasks`)")
    parser.add_argument("--neat", action="store_true", help="also measure neat-python's engine on the same task")
    parser.add_argument("--json", action="store_true", help="print one JSON object with the figures, no table")
    args = parser.parse_args()
    task = get_task(args.task)
    if task.per_individual:  # its evaluation is not the one execute_population call this times
        parser.error(f"{args.task} is a simulator task; the engine's rest is measured on Data Reader tasks")
    result = measure(task, args)
    if args.neat:
        result["neat_peer"] = measure_neat(task, args)
    if args.json:
        print(json.dumps(result))
    else:
        print_table(result)


if __name__ == "__main__":
    main()
