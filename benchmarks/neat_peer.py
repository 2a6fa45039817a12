"""neat-python as the peer of the ENS³ engine: its configuration, and its genomes as networks hinton runs.

Used by ``bench_engine.py --neat`` (the cost of a generation) and ``lowpass_seeds.py --neat`` (how often
auditory-lowpass is solved). neat-python (``pip install -e '.[bench]'``) evolves recurrent networks from the empty
genome with its usual rates and tanh only; each generation's genomes are evaluated by the same one
``hinton.execute_population`` call as ENS³'s individuals (through ``BufferTask.fitness_of``), so that only the
engines differ. neat's ``tanh(2.5 z)`` is tanh of 2.5 × the weights and bias; :func:`check_agreement` makes sure
hinton runs a genome as neat's own ``RecurrentNetwork`` does.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

import hinton
from ens3 import NeuroModule, Neuron, Synapse

#: neat-python's configuration: its usual values, recurrent networks from the empty genome (as ENS³ starts),
#: tanh only; population and inputs/outputs filled in by :func:`neat_config`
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


def neat_config(population: int, n_inputs: int, n_outputs: int):
    """The ``neat.Config`` of :data:`NEAT_CONFIG` for this population size and interface."""
    import neat

    with tempfile.NamedTemporaryFile("w", suffix=".ini", delete=False) as fh:
        fh.write(NEAT_CONFIG.format(population=population, inputs=n_inputs, outputs=n_outputs))
    try:
        return neat.Config(
            neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet, neat.DefaultStagnation, fh.name
        )
    finally:
        Path(fh.name).unlink()


def neat_module(genome, config) -> NeuroModule:
    """A neat-python genome as the network its ``RecurrentNetwork.create`` makes, for hinton: only the nodes with
    an expressed incoming connection are computed (the rest stay 0), and neat's tanh(2.5 z) is tanh of 2.5 × the
    weights and bias."""
    from neat.graphs import required_for_output

    c = config.genome_config
    required = required_for_output(c.input_keys, c.output_keys, genome.connections)
    links = [
        key for key, gene in genome.connections.items() if gene.enabled and (key[0] in required or key[1] in required)
    ]
    computed = {b for _, b in links}
    ids = {key: k for k, key in enumerate([*c.input_keys, *c.output_keys])}
    ids |= {key: len(ids) + k for k, key in enumerate(sorted(set(genome.nodes) - set(c.output_keys)))}
    neurons = [Neuron(ids[key], "input") for key in c.input_keys]
    neurons += [
        Neuron(
            ids[key], "output" if key in c.output_keys else "hidden", bias=2.5 * node.bias if key in computed else 0.0
        )
        for key, node in genome.nodes.items()
    ]
    synapses = [Synapse(ids[a], ids[b], 2.5 * genome.connections[a, b].weight) for a, b in links]
    return NeuroModule(tuple(sorted(neurons, key=lambda n: n.id)), tuple(synapses))


def evaluator(task, steps: int, spent: dict[str, float] | None = None):
    """A neat fitness function: every genome's raw fitness on ``task`` from one ``task.fitness_of`` call;
    the seconds spent packing and evaluating go to ``spent``."""
    spent = {} if spent is None else spent

    def evaluate(genomes, config) -> None:
        start = time.perf_counter()
        packed = hinton.pack([neat_module(g, config) for _, g in genomes])
        middle = time.perf_counter()
        for (_, g), f in zip(genomes, task.fitness_of(packed, steps)):
            g.fitness = float(f)
        spent["packing"], spent["evaluation"] = middle - start, time.perf_counter() - middle

    return evaluate


def check_agreement(genome, config, inputs: np.ndarray) -> None:
    """Fail unless hinton runs ``genome`` over ``inputs`` as neat's ``RecurrentNetwork`` does, to 1e-6: hinton's
    tanh is within 2 ulp of libm's, which neat calls, and recurrent loops with strong weights grow that (seen:
    1.7e-9 after 500 steps)."""
    import neat

    net, module = neat.nn.RecurrentNetwork.create(genome, config), neat_module(genome, config)
    theirs = np.array([net.activate(row) for row in inputs.tolist()])
    ours = hinton.execute(module, inputs)[:, [module.index_of(n.id) for n in module.outputs]]
    assert np.abs(ours - theirs).max() < 1e-6, "hinton does not run neat's network as neat does"
