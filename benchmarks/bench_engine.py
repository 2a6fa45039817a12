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

``--neat`` (``pip install -e '.[bench]'``) measures the peer the same way: neat-python's ``Population``
evolving networks for the same task, N and T, each generation's genomes evaluated by the same one
``execute_population`` call (neat's tanh(2.5 z) as weights and biases × 2.5), so that only the
engines differ: neat's own time per generation (reproduction, speciation, stagnation, statistics) and
the conversion of its genomes into a packed population, against ENS³'s rest.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from pathlib import Path

import numba
import numpy as np

import ens3.evaluation
import ens3.evolution
import hinton
import tasks.buffer_task
from ens3.config import task_params
from ens3 import Neuron, NeuroModule, Synapse
from ens3.evolution import Evolution
from tasks import get_task
from tasks.auditory import is_lowpass

#: phase -> (module, attribute) of the functions timed for it, where they exist
PHASES = {
    "evaluation": [(hinton, "execute_population")],
    "fitness": [(tasks.buffer_task, "fitness")],  # the formula of E (before 47c9e70: also a kernel summing E)
    "breeding": [(Evolution, "_reproduce")],  # R and V, one compiled call
    "packing": [(ens3.evaluation, "pack_dense")],
    "selection": [(ens3.evolution, "select_generation")],  # S and the survivors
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

            setattr(owner, name, timed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--task", default="auditory-lowpass")
    parser.add_argument("--neat", action="store_true", help="also measure neat-python's engine on the same task")
    args = parser.parse_args()
    task = get_task(args.task)
    params = task_params(task, {"population": args.population, "evaluation_steps": args.steps})
    spent: dict[str, float] = defaultdict(float)
    instrument(spent)
    rows: list[dict[str, float]] = []
    shares, evaluated = [], []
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
            row["bookkeeping"] = wall - sum(v for k, v in spent.items() if k != "evaluation_cpu")
            rows.append(row)
            evaluated.append(run.history["population"][-1])
        wall = np.array([r["wall"] for r in rows[first:]])
        rest = wall - np.array([r.get("evaluation", 0.0) for r in rows[first:]])
        shares.append(100 * np.median(rest) / np.median(wall))
    phases = ["evaluation", *[p for p in PHASES if p != "evaluation"], "bookkeeping"]
    median = {p: np.median([r.get(p, 0.0) for r in rows]) for p in ["wall", *phases]}
    rest = np.array([r["wall"] - r.get("evaluation", 0.0) for r in rows])
    print(f"numba {numba.__version__}, {numba.get_num_threads()} threads; {args.task}, N = {args.population}, "
          f"T = {args.steps}; {args.repeats} runs x {args.generations} generations, "
          f"{np.mean(evaluated):.1f} individuals evaluated per generation")
    print(f"  median per generation (us): wall {1e6 * median['wall']:.1f}")
    for p in phases:
        if any(p in r for r in rows):
            print(f"    {p:13s} {1e6 * median[p]:8.1f}")
    print(f"    {'rest':13s} {1e6 * np.median(rest):8.1f}  (everything but evaluation)")
    rest_cpu = np.median([r["rest_cpu"] for r in rows])
    print(f"    {'rest, CPU':13s} {1e6 * rest_cpu:8.1f}  (this thread's CPU time: less disturbed by other processes)")
    print(f"  the rest is {100 * np.median(rest) / median['wall']:.2f} % of the median generation "
          f"(per run: {', '.join(f'{s:.2f}' for s in shares)} %; goal <= 5 %)")
    evaluation = np.array([r.get("evaluation", 0.0) for r in rows])
    low = np.percentile(evaluation, 10)
    print(f"  with the least disturbed evaluations (10th percentile, {1e6 * low:.0f} us) and the rest's CPU time: "
          f"{100 * rest_cpu / (rest_cpu + low):.2f} %")
    print(f"  evaluation throughput: {np.median(np.array(evaluated) * args.steps / evaluation) / 1e6:.0f} "
          "M network-steps/s (median)")
    if args.neat:
        neat_peer(task, args)


#: neat-python's configuration for the peer: its usual values, recurrent networks from the empty genome
#: (as ENS³ starts), tanh only, population and inputs/outputs filled in by :func:`neat_peer`
NEAT_CONFIG = """
[NEAT]
fitness_criterion = max
fitness_threshold = 1e9
pop_size = {population}
reset_on_extinction = True
no_fitness_termination = True

[DefaultGenome]
num_inputs = {inputs}
num_outputs = {outputs}
num_hidden = 0
feed_forward = False
initial_connection = unconnected
activation_default = tanh
activation_mutate_rate = 0.0
activation_options = tanh
aggregation_default = sum
aggregation_mutate_rate = 0.0
aggregation_options = sum
bias_init_mean = 0.0
bias_init_stdev = 1.0
bias_max_value = 30.0
bias_min_value = -30.0
bias_mutate_power = 0.5
bias_mutate_rate = 0.7
bias_replace_rate = 0.1
response_init_mean = 1.0
response_init_stdev = 0.0
response_max_value = 30.0
response_min_value = -30.0
response_mutate_power = 0.0
response_mutate_rate = 0.0
response_replace_rate = 0.0
weight_init_mean = 0.0
weight_init_stdev = 1.0
weight_max_value = 30
weight_min_value = -30
weight_mutate_power = 0.5
weight_mutate_rate = 0.8
weight_replace_rate = 0.1
enabled_default = True
enabled_mutate_rate = 0.01
conn_add_prob = 0.5
conn_delete_prob = 0.5
node_add_prob = 0.2
node_delete_prob = 0.2
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient = 0.5

[DefaultSpeciesSet]
compatibility_threshold = 3.0

[DefaultStagnation]
species_fitness_func = max
max_stagnation = 20
species_elitism = 2

[DefaultReproduction]
elitism = 2
survival_threshold = 0.2
"""


def neat_module(genome, config) -> NeuroModule:
    """A neat-python genome as the network its ``RecurrentNetwork.create`` makes, for hinton: only the nodes with
    an expressed incoming connection are computed (the rest stay 0), and neat's tanh(2.5 z) is tanh of 2.5 × the
    weights and bias."""
    from neat.graphs import required_for_output

    c = config.genome_config
    required = required_for_output(c.input_keys, c.output_keys, genome.connections)
    links = [key for key, gene in genome.connections.items()
             if gene.enabled and (key[0] in required or key[1] in required)]  # fmt: skip
    computed = {b for _, b in links}
    ids = {key: k for k, key in enumerate([*c.input_keys, *c.output_keys])}
    ids |= {key: len(ids) + k for k, key in enumerate(sorted(set(genome.nodes) - set(c.output_keys)))}
    neurons = [Neuron(ids[key], "input") for key in c.input_keys]
    neurons += [Neuron(ids[key], "output" if key in c.output_keys else "hidden",
                       bias=2.5 * node.bias if key in computed else 0.0) for key, node in genome.nodes.items()]  # fmt: skip
    synapses = [Synapse(ids[a], ids[b], 2.5 * genome.connections[a, b].weight) for a, b in links]
    return NeuroModule(tuple(sorted(neurons, key=lambda n: n.id)), tuple(synapses))


def neat_peer(task, args) -> None:
    """neat-python's generation on ``task`` as :func:`main` measures ENS³'s (median over the generations)."""
    import tempfile

    import neat

    with tempfile.NamedTemporaryFile("w", suffix=".ini", delete=False) as fh:
        fh.write(NEAT_CONFIG.format(population=args.population, inputs=task.n_inputs, outputs=task.n_outputs))
    config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, fh.name)  # fmt: skip
    Path(fh.name).unlink()
    rows: list[dict[str, float]] = []
    for repeat in range(args.repeats):
        spent: dict[str, float] = {}

        def evaluate(genomes, config, spent=spent) -> None:
            start = time.perf_counter()
            packed = hinton.pack([neat_module(g, config) for _, g in genomes])
            middle = time.perf_counter()
            fitness = task.evaluate(packed, args.steps)
            for (_, g), f in zip(genomes, fitness):
                g.fitness = float(f)
            spent["packing"], spent["evaluation"] = middle - start, time.perf_counter() - middle

        population = neat.Population(config, seed=1 + repeat)
        population.run(evaluate, 3)  # as for ENS³: warm first
        for _ in range(args.generations):
            start = time.perf_counter()
            population.run(evaluate, 1)
            rows.append({"wall": time.perf_counter() - start, **spent})
        best = neat_module(population.best_genome, config)
        net, x = neat.nn.RecurrentNetwork.create(population.best_genome, config), task.buffer.inputs[:500]
        theirs = np.array([net.activate(row) for row in x.tolist()])
        ours = hinton.execute(best, x)[:, [best.index_of(n.id) for n in best.outputs]]
        assert np.abs(ours - theirs).max() < 1e-9, "hinton does not run neat's network as neat does"
        works = f", a working low-pass filter: {is_lowpass(best)}" if task.name == "auditory-lowpass" else ""
        print(f"  neat-python run {repeat + 1}: best raw fitness {population.best_genome.fitness:.4f}, "
              f"{len(best.hidden)} hidden, {len(best.synapses)} synapses{works}")
    median = {k: np.median([r[k] for r in rows]) for k in ("wall", "evaluation", "packing")}
    rest = np.median([r["wall"] - r["evaluation"] for r in rows])
    print(f"neat-python {neat.__version__}, the same task, N and T, "
          f"{args.repeats} runs x {args.generations} generations; median per generation (us):")
    print(f"    wall          {1e6 * median['wall']:8.1f}")
    print(f"    evaluation    {1e6 * median['evaluation']:8.1f}  (the same execute_population call)")
    print(f"    packing       {1e6 * median['packing']:8.1f}  (genomes into neuro-modules, hinton.pack)")
    print(f"    rest          {1e6 * rest:8.1f}  (everything but evaluation; neat's own: "
          f"{1e6 * (rest - median['packing']):.1f})")
    print(f"  the rest is {100 * rest / median['wall']:.2f} % of the median generation")


if __name__ == "__main__":
    main()
