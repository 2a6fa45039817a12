"""Hinton's population executor against neat-python's RecurrentNetwork, side by side in one process.

Both run the same networks with the same timing (inputs current, everything else previous) and a
plain tanh (neat-python the C library's, hinton its own within 2 ulp of it), so their outputs agree;
the script checks that before it prints a ratio.

    pip install -e '.[bench]'
    python benchmarks/bench_executor.py [--networks 100] [--steps 25000] [--seed 2007] [--json]
    python benchmarks/bench_executor.py            # 100 networks x 25 000 samples, the size the goal is set for
    python benchmarks/bench_executor.py --steps 5000 --networks 20   # a quicker look

Cases: (a) networks of the advanced-auditory size (1 input, 1 hidden, 1 output; 4 synapses),
(b) random recurrent networks of 10 neurons (2 inputs, 6 hidden, 2 outputs). Also reported: one
thread against all cores, the time ``pack_dense`` takes for a population as the ENS³ engine keeps
it, the cold start of ``ens3 run`` with the kernel cache, and peak memory. The goal: hinton at least
200× neat-python's speed on (a). ``--json`` prints one JSON object with the same figures instead of the table.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

import hinton
from ens3 import NeuroModule, Neuron, Synapse

ROOT = Path(__file__).resolve().parent.parent


def auditory_sized(rng: np.random.Generator) -> NeuroModule:
    """Fig. 5.5's shape with random parameters: I -> H, H self, H -> O, O self."""
    w = rng.normal(0, 1, 4)
    return NeuroModule(
        (
            Neuron(0, "input"),
            Neuron(1, "hidden", bias=rng.normal(0, 0.5)),
            Neuron(2, "output", bias=rng.normal(0, 0.5)),
        ),
        (Synapse(0, 1, w[0]), Synapse(1, 1, w[1]), Synapse(1, 2, w[2]), Synapse(2, 2, w[3])),
    )


def random_recurrent(
    rng: np.random.Generator, n_in: int = 2, n_hidden: int = 6, n_out: int = 2, p: float = 0.4
) -> NeuroModule:
    roles = ["input"] * n_in + ["hidden"] * n_hidden + ["output"] * n_out
    neurons = tuple(Neuron(k, r, bias=0.0 if r == "input" else rng.normal(0, 0.5)) for k, r in enumerate(roles))
    synapses = tuple(
        Synapse(s, t, rng.normal(0, 1))
        for t in range(len(roles))
        if roles[t] != "input"
        for s in range(len(roles))
        if rng.random() < p
    )
    return NeuroModule(neurons, synapses)


def to_neat(module: NeuroModule):
    """The same network as a neat-python RecurrentNetwork with plain tanh and sum aggregation."""
    from neat.nn import RecurrentNetwork

    ids = [n.id for n in module.neurons]
    links = {n.id: [] for n in module.neurons if n.role != "input"}
    for s in sorted(module.synapses, key=lambda s: ids.index(s.source)):
        links[s.target].append((s.source, s.weight))
    node_evals = [(n.id, math.tanh, sum, n.bias, 1.0, links[n.id]) for n in module.neurons if n.role != "input"]
    return RecurrentNetwork([n.id for n in module.inputs], [n.id for n in module.outputs], node_evals)


def run_neat(modules: list[NeuroModule], x: np.ndarray) -> tuple[np.ndarray, float]:
    nets = [to_neat(m) for m in modules]
    rows = x.tolist()
    out = np.empty((len(nets), len(rows), modules[0].n_outputs))
    start = time.perf_counter()
    for p, net in enumerate(nets):
        out[p] = [net.activate(row) for row in rows]
    return out, time.perf_counter() - start


def time_hinton(modules: list[NeuroModule], x: np.ndarray, threads: int, repeats: int = 10) -> tuple[np.ndarray, float]:
    numba.set_num_threads(threads)
    packed = hinton.pack(modules)
    out = hinton.execute_population(packed, x)  # warm: compiled (or loaded from cache) already
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        out = hinton.execute_population(packed, x)
        best = min(best, time.perf_counter() - start)
    return out, best


#: the goal: hinton (all threads) at least this many times neat-python's speed on case (a)
GOAL_RATIO = 200


def case(modules: list[NeuroModule], x: np.ndarray) -> dict:
    """Both executors on the same networks and inputs (outputs checked to agree), as figures."""
    ours_all, t_all = time_hinton(modules, x, numba.config.NUMBA_NUM_THREADS)
    ours_one, t_one = time_hinton(modules, x, 1)
    theirs, t_neat = run_neat(modules, x)
    diff = float(np.abs(ours_all - theirs).max())
    # hinton's tanh is within 2 ulp of libm's, which neat calls: recurrent loops may grow that a little
    assert diff <= 1e-9, f"outputs disagree by {diff}"
    assert np.array_equal(ours_all, ours_one)
    steps = len(modules) * len(x)
    return {
        "networks": len(modules),
        "samples": len(x),
        "max_abs_diff": diff,
        "neat_s": t_neat,
        "hinton_1_thread_s": t_one,
        "hinton_all_threads_s": t_all,
        "neat_m_network_steps_per_s": steps / t_neat / 1e6,
        "hinton_1_thread_m_network_steps_per_s": steps / t_one / 1e6,
        "hinton_all_threads_m_network_steps_per_s": steps / t_all / 1e6,
        "hinton_1_thread_ns_per_step": t_one / steps * 1e9,
        "hinton_all_threads_ns_per_step": t_all / steps * 1e9,
        "ratio": t_neat / t_all,
        "ratio_1_thread": t_neat / t_one,
        "threads_speedup": t_one / t_all,
    }


def pack_timing(rng: np.random.Generator, P: int = 100, C: int = 7, repeats: int = 200) -> dict:
    """Best time of ``hinton.pack_dense`` for P random networks in C slots (1 input, 1 output, 5 hidden)."""
    alive = np.ones((P, C), dtype=bool)
    alive[:, 2:] = rng.random((P, C - 2)) < 0.6
    connected = (rng.random((P, C, C)) < 0.4) & alive[:, :, None] & alive[:, None, :]
    connected[:, :1, :] = False
    weights = np.where(connected, rng.normal(0, 1, (P, C, C)), 0.0)
    bias = np.where(alive, rng.normal(0, 0.5, (P, C)), 0.0)
    decay = np.zeros((P, C))
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        hinton.pack_dense(alive, bias, decay, weights, connected, 1, 1)
        best = min(best, time.perf_counter() - start)
    return {"networks": P, "slots": C, "repeats": repeats, "best_us": best * 1e6}


def cold_start() -> dict:
    """Wall time of a fresh `ens3 run` process on the shipped example, the kernel cache already on disk."""
    example = ROOT / "examples" / "sine-100-1000hz-48k.wav"
    command = [sys.executable, "-m", "ens3.cli", "run", "simple-auditory", "--inputs", str(example)]
    subprocess.run(command, check=True, capture_output=True)  # fills the cache if it is empty
    times = []
    for _ in range(3):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    child_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {"task": "simple-auditory", "times_s": times, "best_s": min(times), "peak_memory_mib": child_kib / 1024}


def measure(args) -> dict:
    """Everything the table shows, as one dict."""
    rng = np.random.default_rng(args.seed)
    result = {
        "numba": numba.__version__,
        "numpy": np.__version__,
        "cores": numba.config.NUMBA_NUM_THREADS,
        "networks": args.networks,
        "steps": args.steps,
        "seed": args.seed,
    }
    x1 = rng.uniform(-1, 1, (args.steps, 1))
    x2 = rng.uniform(-1, 1, (args.steps, 2))
    cases = {"a": case([auditory_sized(rng) for _ in range(args.networks)], x1)}
    cases["b"] = case([random_recurrent(rng) for _ in range(args.networks)], x2)
    result["cases"] = cases
    result["goal_ratio_a"] = GOAL_RATIO
    result["pack_dense"] = pack_timing(rng)
    result["cold_start"] = cold_start()
    result["peak_memory_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return result


def print_table(r: dict) -> None:
    """The figures of :func:`measure` as text."""
    print(f"numba {r['numba']}, numpy {r['numpy']}, {r['cores']} cores")
    for name, c in r["cases"].items():
        print(
            f"\n({name}) {c['networks']} networks x {c['samples']} samples, "
            f"max |hinton - neat| = {c['max_abs_diff']:.1e}"
        )
        print(
            f"  neat-python RecurrentNetwork : {c['neat_s']:9.4f} s  "
            f"({c['neat_m_network_steps_per_s']:8.3f} M network-steps/s)"
        )
        print(
            f"  hinton, 1 thread             : {c['hinton_1_thread_s']:9.4f} s  "
            f"({c['hinton_1_thread_m_network_steps_per_s']:8.3f} M network-steps/s, "
            f"{c['hinton_1_thread_ns_per_step']:.2f} ns each)"
        )
        print(
            f"  hinton, {r['cores']} threads            : {c['hinton_all_threads_s']:9.4f} s  "
            f"({c['hinton_all_threads_m_network_steps_per_s']:8.3f} M network-steps/s, "
            f"{c['hinton_all_threads_ns_per_step']:.2f} ns each)"
        )
        print(
            f"  ratio neat / hinton          : {c['ratio']:9.0f}x (1 thread: {c['ratio_1_thread']:.0f}x); "
            f"threads speed-up {c['threads_speedup']:.2f}x"
        )
    print(f"\ngoal: >= {r['goal_ratio_a']}x for (a); measured {r['cases']['a']['ratio']:.0f}x")
    p = r["pack_dense"]
    print(
        f"\npack_dense of {p['networks']} networks in {p['slots']} slots: best {p['best_us']:.0f} µs of {p['repeats']}"
    )
    c = r["cold_start"]
    print(
        f"\ncold start of `ens3 run {c['task']}` (cached kernels): best {c['best_s']:.2f} s "
        f"of {', '.join(f'{t:.2f}' for t in c['times_s'])}; peak memory {c['peak_memory_mib']:.0f} MiB"
    )
    print(f"peak memory of this process: {r['peak_memory_mib']:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--networks", type=int, default=100)
    parser.add_argument("--steps", type=int, default=25_000)
    parser.add_argument("--seed", type=int, default=2007)
    parser.add_argument("--json", action="store_true", help="print one JSON object with the figures, no table")
    args = parser.parse_args()
    result = measure(args)
    if args.json:
        print(json.dumps(result))
    else:
        print_table(result)


if __name__ == "__main__":
    main()
