"""What one evaluation of a population is, whichever backend runs it (docs/tasks.md, DESIGN.md).

A backend (``ens3.backends``) hands a task individuals, each with its *episode seed*; the task answers
with raw fitness and a "penalised" flag per individual. The seed of an individual depends on the run's
seed, the generation and the individual's id only (:func:`episode_seeds`), never on which worker or in
which order it is evaluated, so every backend and every number of workers gives the same run bit for bit.

Two kinds of task plug in:

- a *population task* (``tasks.buffer_task.BufferTask``) evaluates any set of networks in one kernel
  call (``task.evaluate(packed, steps)``); a backend may cut the population into chunks;
- a *simulator task* (``tasks.sim_task.SimTask``) has ``evaluate_individuals(population, seeds, steps,
  resources, done)`` and evaluates one individual at a time in a world it keeps in ``resources``
  (robots built once per worker and reset between episodes).

Any non-finite fitness a task returns is replaced by the task's ``penalty`` (default
:data:`DEFAULT_PENALTY`) and counted as penalised, so a broken evaluation never crashes a run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ens3.population import Population
from hinton.compiled import pack_dense

#: the fitness a task without its own ``penalty`` gives an evaluation that produced no finite value
DEFAULT_PENALTY = -1.0

#: called after individuals are done: ``done(n)`` with how many more finished
Done = Callable[[int], None]


@dataclass
class Outcome:
    """Raw fitness (finite) and whether the individual's evaluation was penalised, one value per individual."""

    fitness: np.ndarray
    penalised: np.ndarray

    @classmethod
    def empty(cls, n: int) -> Outcome:
        return cls(np.full(n, np.nan), np.zeros(n, dtype=bool))


def episode_seeds(run_seed: int, generation: int, ids: np.ndarray) -> np.ndarray:
    """One 63-bit seed per individual from (run seed, generation, individual id), by ``SeedSequence``.

    ``generation`` is the number of generations completed before the one being evaluated. The seeds of
    a simulator task's episodes come from these (:func:`sub_seed`)."""
    out = np.empty(len(ids), dtype=np.int64)
    for k, ident in enumerate(np.asarray(ids, dtype=np.int64)):
        sequence = np.random.SeedSequence([int(run_seed), int(generation), int(ident)])
        out[k] = int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))
    return out


def sub_seed(seed: int, index: int) -> int:
    """The seed of episode ``index`` of an individual whose episode seed is ``seed``."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, np.uint64)[0] >> np.uint64(1))


def is_simulator_task(task: Any) -> bool:
    """Whether ``task`` evaluates one individual at a time (a simulator task) rather than a whole population."""
    return hasattr(task, "evaluate_individuals")


def penalty_of(task: Any) -> float:
    return float(getattr(task, "penalty", DEFAULT_PENALTY))


def evaluate_local(
    task: Any, population: Population, seeds: np.ndarray, steps: int, resources: dict, done: Done | None = None
) -> Outcome:
    """Evaluate ``population`` in this process (what a worker does with its batch)."""
    if is_simulator_task(task):
        outcome = task.evaluate_individuals(population, seeds, steps, resources, done)
    else:
        packed = pack_dense(
            population.alive,
            population.bias,
            population.decay,
            population.weights,
            population.connected,
            population.n_inputs,
            population.n_outputs,
        )
        outcome = Outcome(np.asarray(task.evaluate(packed, steps), dtype=np.float64), np.zeros(len(population), bool))
        if done is not None:
            done(len(population))
    return guard(task, outcome)


def guard(task: Any, outcome: Outcome) -> Outcome:
    """Replace non-finite fitness by the task's penalty and mark it penalised."""
    fitness, penalised = np.asarray(outcome.fitness, dtype=np.float64), np.asarray(outcome.penalised, dtype=bool)
    bad = ~np.isfinite(fitness)
    if not bad.any():  # every generation of a buffer task: no copies
        return Outcome(fitness, penalised)
    return Outcome(np.where(bad, penalty_of(task), fitness), penalised | bad)


class WorkerState:
    """What a worker keeps between batches: the task and its simulator resources (robots …)."""

    def __init__(self, task: Any) -> None:
        self.task = task
        self.resources: dict = {}

    def evaluate(self, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None) -> Outcome:
        return evaluate_local(self.task, population, seeds, steps, self.resources, done)

    def close(self) -> None:
        for resource in self.resources.values():
            close = getattr(resource, "close", None)
            if close is not None:
                close()
        self.resources.clear()
