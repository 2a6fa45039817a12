"""Evolution tasks on a Data Reader buffer: inputs, targets, a fitness function of the book, a start network.

The whole population is evaluated in one ``hinton.execute_population`` call that returns each
network's mean squared error E against the targets (summed while the networks run, no outputs
stored); the fitness function is then a formula of E. No Python runs per individual or per time step.
A network's fitness depends on nothing but the network and the buffer: the task is deterministic
(:class:`ens3.task.Task`), and the engine keeps a parent's fitness instead of running it again.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, cast

import numpy as np

import hinton
from datareader import SignalBuffer
from ens3.errors import ParameterError
from ens3.neuromodule import NeuroModule
from ens3.params import Params
from ens3.population import Population
from ens3.task import DEFAULT_PENALTY, Done, Outcome, Resources
from hinton.compiled import PackedPopulation, pack_dense

#: the book's fitness functions (SPEC §4), by name
FITNESS = {
    "inverse-mse": "F = 10 / (1 + E), E = (1/N) Σ_t Σ_i (target_i − output_i)²   (5.1)–(5.3)",
    "tactile": "F = (1/N) Σ_t (1 − Σ_i (target_i − output_i)²)   (5.4)",
}


def fitness(kind: str, error: np.ndarray) -> np.ndarray:
    """Raw fitness per network for the fitness function ``kind`` (see :data:`FITNESS`) from its mean
    squared error E = (1/N) Σ_t Σ_i (target_i − output_i)²."""
    if kind == "inverse-mse":
        return cast(np.ndarray, 10.0 / (1.0 + error))
    if kind == "tactile":
        return cast(np.ndarray, 1.0 - error)
    raise ValueError(f"unknown fitness function {kind!r}")


@dataclass(frozen=True, eq=False)
class BufferTask:
    """Evolve networks whose outputs should follow ``buffer.targets`` over ``buffer.inputs``.

    ``start`` is the network every individual of the first generation carries (the empty network
    or a given one); ``defaults`` are the task's own parameter values (over ENS³'s defaults).
    """

    deterministic: ClassVar[bool] = True
    per_individual: ClassVar[bool] = False

    name: str
    summary: str
    buffer: SignalBuffer
    fitness: str
    start: NeuroModule
    defaults: Mapping[str, Any] = field(default_factory=dict)
    penalty: float = DEFAULT_PENALTY

    @property
    def n_inputs(self) -> int:
        return self.buffer.n_inputs

    @property
    def n_outputs(self) -> int:
        return self.buffer.n_targets

    @property
    def network_rate_hz(self) -> float | None:
        """The update rate the evolved networks run at: the buffer's sample rate (None when unknown)."""
        return self.buffer.rate_hz

    def check(self, params: Params) -> None:
        """Refuse parameters this task cannot run with."""
        if params.evaluation_steps > len(self.buffer):
            raise ParameterError(
                f"evaluation_steps = {params.evaluation_steps}, but task {self.name!r} has {len(self.buffer)} "
                "samples; use at most that many (0 means all)"
            )

    def evaluate(
        self, population: Population, seeds: np.ndarray, steps: int, resources: Resources, done: Done | None = None
    ) -> Outcome:
        """Raw fitness of every individual over the first ``steps`` samples (0: all of them), in one kernel call;
        ``seeds`` and ``resources`` are not needed."""
        p = population
        packed = pack_dense(p.alive, p.bias, p.decay, p.weights, p.connected, p.n_inputs, p.n_outputs)
        outcome = Outcome(self.fitness_of(packed, steps), np.zeros(len(p), dtype=bool))
        if done is not None:
            done(len(p))
        return outcome

    def fitness_of(self, population: PackedPopulation, steps: int = 0) -> np.ndarray:
        """Raw fitness of every packed network over the first ``steps`` samples (0: all of them)."""
        steps = steps or len(self.buffer)
        error = hinton.execute_population(
            population,
            self.buffer.inputs[:steps],
            self.buffer.targets[:steps],  # type: ignore[index]  # a task's buffer has targets: what its networks follow
        )
        return fitness(self.fitness, error)
