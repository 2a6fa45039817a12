"""A simulator run's candidates evaluated again on fixed seeds: which network is good, not lucky.

A simulator task meets new sensor noise (and, for obstacle avoidance, new start poses) every generation, and a
checkpoint's ``best`` is the highest single evaluation ever seen: the luckiest one, which it will not score again.
:func:`reevaluate` runs the best ever and every current parent the same ``evaluations`` times, with the episode
seeds 0…evaluations−1 for all of them (so they meet the same noise and starts), and ranks them by their mean system
fitness (``ens3 evaluate RUN``; the chosen one is exported with ``ens3 export RUN --individual id:N``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ens3.backends import Backend, SerialBackend
from ens3.checkpoint import Checkpoint
from ens3.errors import Ens3Error, is_whole
from ens3.params import Params
from ens3.population import Population, _system_fitness, concatenate
from ens3.task import Done, Task


@dataclass(frozen=True)
class Candidate:
    """One individual evaluated again: its id and age, whether it is the run's best ever, the system fitness it
    was kept for (its last evaluation in the run), and its system fitness on each fixed seed."""

    id: int
    age: int
    best_ever: bool
    recorded: float
    scores: np.ndarray

    @property
    def mean(self) -> float:
        return float(self.scores.mean())

    @property
    def sd(self) -> float:
        return float(self.scores.std())


def reevaluate(
    checkpoint: Checkpoint, task: Task, evaluations: int, backend: Backend | None = None, done: Done | None = None
) -> list[Candidate]:
    """The best ever and the current parents of ``checkpoint``'s run on ``task``, each evaluated ``evaluations``
    times with episode seeds 0…evaluations−1, best mean system fitness first (ties: the older, lower id).
    ``done(n)`` is called as evaluations finish."""
    if task.deterministic:
        raise Ens3Error(
            f"task {task.name!r} is deterministic: the fitness in its checkpoint is exact, evaluating "
            "again would give the same; choose with ens3 export --individual rank:K"
        )
    if not is_whole(evaluations, 1):
        raise Ens3Error(f"evaluations must be a whole number of at least 1, got {evaluations!r}")
    candidates = candidates_of(checkpoint)
    n = len(candidates)
    repeated = candidates.take(np.repeat(np.arange(n), evaluations))
    seeds = np.tile(np.arange(evaluations, dtype=np.int64), n)
    params = Params.from_dict(checkpoint.params, source="the checkpoint's parameters")
    with backend or SerialBackend() as evaluator:
        raw = evaluator.evaluate(task, repeated, seeds, params.evaluation_steps, done).fitness
    system, _, _ = _system_fitness(
        raw,
        repeated.alive,
        repeated.connected,
        repeated.n_inputs + repeated.n_outputs,
        params.cost_neuron,
        params.cost_synapse,
    )
    system = system.reshape(n, evaluations)
    best_id = None if checkpoint.best is None else int(checkpoint.best.ids[0])
    found = [
        Candidate(
            int(candidates.ids[k]),
            int(candidates.ages[k]),
            int(candidates.ids[k]) == best_id,
            float(candidates.system_fitness[k]),
            system[k],
        )
        for k in range(n)
    ]
    return sorted(found, key=lambda c: (-c.mean, c.id))


def candidates_of(checkpoint: Checkpoint) -> Population:
    """The best ever (unless it is a parent still) followed by the current parents."""
    parents, best = checkpoint.population, checkpoint.best
    parts = [parents] if best is None or best.ids[0] in parents.ids else [best, parents]
    capacity = max(part.capacity for part in parts)
    return concatenate([part.with_capacity(capacity) for part in parts])
