"""Evolution tasks on a Data Reader buffer: inputs, targets, a fitness function of the book, a start network.

The whole population is evaluated in one ``hinton.execute_population`` call and one fitness kernel;
no Python runs per individual or per time step.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, prange

import hinton
from datareader import SignalBuffer
from ens3.errors import ParameterError
from ens3.neuromodule import NeuroModule
from hinton.compiled import PackedPopulation

#: the book's fitness functions (SPEC §4), by name
FITNESS = {
    "inverse-mse": "F = 10 / (1 + E), E = (1/N) Σ_t Σ_i (target_i − output_i)²   (5.1)–(5.3)",
    "tactile": "F = (1/N) Σ_t (1 − Σ_i (target_i − output_i)²)   (5.4)",
}


@njit(cache=True, parallel=True)
def _mean_squared_error(outputs, targets):  # pragma: no cover - compiled
    """E per network: (1/T) Σ_t Σ_i (target_i(t) − output_i(t))², outputs (P, T, m), targets (T, m)."""
    P, T, m = outputs.shape
    error = np.empty(P)
    for p in prange(P):
        total = 0.0
        for t in range(T):
            for i in range(m):
                d = targets[t, i] - outputs[p, t, i]
                total += d * d
        error[p] = total / T
    return error


def fitness(kind: str, outputs: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Raw fitness per network for the fitness function ``kind`` (see :data:`FITNESS`)."""
    error = _mean_squared_error(outputs, targets)
    if kind == "inverse-mse":
        return 10.0 / (1.0 + error)
    if kind == "tactile":
        return 1.0 - error
    raise ValueError(f"unknown fitness function {kind!r}")


@dataclass(frozen=True, eq=False)
class BufferTask:
    """Evolve networks whose outputs should follow ``buffer.targets`` over ``buffer.inputs``.

    ``start`` is the network every individual of the first generation carries (the empty network
    or a given one); ``defaults`` are the task's own parameter values (over ENS³'s defaults).
    """

    name: str
    summary: str
    buffer: SignalBuffer
    fitness: str
    start: NeuroModule
    defaults: Mapping[str, Any] = field(default_factory=dict)

    @property
    def n_inputs(self) -> int:
        return self.buffer.n_inputs

    @property
    def n_outputs(self) -> int:
        return self.buffer.n_targets

    def check(self, params: Any) -> None:
        """Refuse parameters this task cannot run with."""
        if params.evaluation_steps > len(self.buffer):
            raise ParameterError(
                f"evaluation_steps = {params.evaluation_steps}, but task {self.name!r} has {len(self.buffer)} "
                "samples; use at most that many (0 means all)"
            )

    def evaluate(self, population: PackedPopulation, steps: int = 0) -> np.ndarray:
        """Raw fitness of every packed network over the first ``steps`` samples (0: all of them)."""
        steps = steps or len(self.buffer)
        outputs = hinton.execute_population(population, self.buffer.inputs[:steps])
        return fitness(self.fitness, outputs, self.buffer.targets[:steps])
