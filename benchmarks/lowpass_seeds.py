"""The main job over several seeds: best fitness, network size, whether the filter works, and from when.

For each seed, ``auditory-lowpass`` runs for 100 generations with its defaults (or with ``--set`` changes, as
``ens3 evolve --set``); the best network is then driven with 48 kHz unit sines: it *passes* 100 Hz when its output
rises above 0.5 and *suppresses* 1000 Hz when its output stays below 0 (after a 0.1 s transient). "first" is the
first generation whose best network ever seen works (checked whenever that network changes).

    python benchmarks/lowpass_seeds.py [--seeds 1 2 3 4 5] [--generations 100] [--set key=value]…

docs/engine.md's table of variants comes from this, e.g. the former defaults on seeds 1–30:
``--seeds $(seq 1 30) --set p_insert_synapse=0.1 --set sigma_weight=1.0 --set selection_pressure=2.0``.

``--neat`` (``pip install -e '.[bench]'``) runs the peer instead (``neat_peer.py``): neat-python's
``Population`` of the same N from the empty genome, on the same buffer, evaluated by the same call; its best
genome (by raw fitness: neat has no size costs) is judged the same way.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ens3.errors import ParameterError
from ens3.evolution import Evolution
from ens3.params import parse_set
from ens3.task import task_params
from tasks import get_task
from tasks.auditory import filter_response, is_lowpass


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--set", dest="changes", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--neat", action="store_true", help="evolve with neat-python's engine instead")
    args = parser.parse_args()
    task = get_task("auditory-lowpass")
    try:
        params = parse_set(args.changes, task_params(task))
    except ParameterError as exc:
        parser.error(str(exc))
    if args.neat and (
        ignored := [c for c in args.changes if c.split("=")[0] not in ("population", "evaluation_steps")]
    ):
        parser.error(
            f"--neat runs neat-python's own rates (neat_peer.py): it takes only population and "
            f"evaluation_steps, not {', '.join(ignored)}"
        )
    if args.neat:
        neat_seeds(task, params, args)
        return
    print(
        f"auditory-lowpass, {args.generations} generations, task defaults"
        + (f" with {', '.join(args.changes)}" if args.changes else "")
    )
    print(
        f"{'seed':>4}  {'F (raw)':>8}  {'system':>8}  {'hidden':>6}  {'synapses':>8}  {'100 Hz max':>10}  "
        f"{'1000 Hz max':>11}  {'filter':>6}  {'first':>5}  {'time':>6}"
    )
    fitness, firsts, working = [], [], 0
    for seed in args.seeds:
        start = time.perf_counter()
        run = Evolution(task, params, seed)
        first, seen = None, -1
        while run.generation < args.generations:
            run.step()
            if first is None and run.best_generation != seen:
                seen = run.best_generation
                first = run.generation if is_lowpass(run.best_module()) else None
        best = run.best_module()
        low, high = filter_response(best)  # shown; is_lowpass judges them
        final = is_lowpass(best)
        working += final
        firsts.append(first)
        fitness.append(run.best.raw_fitness[0])
        print(
            f"{seed:>4}  {run.best.raw_fitness[0]:8.3f}  {run.best.system_fitness[0]:8.3f}  "
            f"{len(best.hidden):>6}  {len(best.synapses):>8}  {low:10.3f}  {high:11.3f}  "
            f"{'yes' if final else 'no':>6}  "
            f"{first or '-':>5}  {time.perf_counter() - start:5.1f}s"
        )
    _summary(fitness, firsts, working)


def neat_seeds(task, params, args) -> None:
    """The same table for neat-python: per seed the best genome's raw fitness, size, filter and first working
    generation."""
    import neat
    from neat_peer import check_agreement, evaluator, neat_config, neat_module

    config = neat_config(params.population, task.n_inputs, task.n_outputs)
    evaluate = evaluator(task, params.evaluation_steps)
    print(
        f"auditory-lowpass, {args.generations} generations, neat-python {neat.__version__}, "
        f"pop_size {params.population}"
    )
    print(f"{'seed':>4}  {'F (raw)':>8}  {'hidden':>6}  {'synapses':>8}  {'filter':>6}  {'first':>5}")
    fitness, firsts, working = [], [], 0
    for seed in args.seeds:
        population, first, seen = neat.Population(config, seed=seed), None, None
        for generation in range(1, args.generations + 1):
            population.run(evaluate, 1)
            if first is None and population.best_genome is not seen:
                seen = population.best_genome
                first = generation if is_lowpass(neat_module(seen, config)) else None
        check_agreement(population.best_genome, config, task.buffer.inputs[:500])
        best = neat_module(population.best_genome, config)
        final = is_lowpass(best)
        working += final
        firsts.append(first)
        fitness.append(population.best_genome.fitness)
        print(
            f"{seed:>4}  {fitness[-1]:8.3f}  {len(best.hidden):>6}  {len(best.synapses):>8}  "
            f"{'yes' if final else 'no':>6}  {first or '-':>5}"
        )
    _summary(fitness, firsts, working)


def _summary(fitness: list[float], firsts: list[int | None], working: int) -> None:
    found = [f for f in firsts if f]
    print(
        f"median best raw fitness {np.median(fitness):.3f}; a working filter in {working} of {len(firsts)} "
        f"seeds"
        + (
            f"; first working in generation {np.median(found):g} (median of the {len(found)} that found one)"
            if found
            else ""
        )
    )


if __name__ == "__main__":
    main()
