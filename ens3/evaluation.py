"""Evaluating individuals, whichever backend runs it: episode seeds, the penalty guard and a worker's state.

A backend (``ens3.backends``) hands a task (:class:`ens3.task.Task`) individuals, each with its *episode seed*;
the task answers with raw fitness and a "penalised" flag per individual. The seed of an individual depends on the
run's seed, the generation and the individual's id only (:func:`episode_seeds`), never on which worker or in which
order it is evaluated, so every backend and every number of workers gives the same run bit for bit.

Any non-finite fitness a task returns is replaced by the task's ``penalty`` and counted as penalised
(:func:`guard`), so an evaluation that blew up never stops a run. A task that *raises*, though, has a bug (a
simulator failure is the task's to turn into its penalty): :class:`TaskFailed` stops the run, whose last checkpoint
stays as it was.
"""

from __future__ import annotations

import traceback

import numpy as np

from ens3.errors import Ens3Error
from ens3.population import Population
from ens3.task import Closable, Done, Outcome, Resources, Task


class TaskFailed(RuntimeError):
    """The task raised while evaluating: a bug in the task, not a failure of the simulator. ``details`` is the
    traceback, from whichever process the task ran in."""

    def __init__(self, message: str, details: str = "") -> None:
        super().__init__(message)
        self.details = details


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


def evaluate_local(
    task: Task, population: Population, seeds: np.ndarray, steps: int, resources: Resources, done: Done | None = None
) -> Outcome:
    """Evaluate ``population`` in this process (what a worker does with its batch), guarded."""
    return guard(task, task.evaluate(population, seeds, steps, resources, done))


def guard(task: Task, outcome: Outcome) -> Outcome:
    """Replace non-finite fitness by the task's penalty and mark it penalised."""
    fitness, penalised = np.asarray(outcome.fitness, dtype=np.float64), np.asarray(outcome.penalised, dtype=bool)
    bad = ~np.isfinite(fitness)
    if not bad.any():  # every generation of a buffer task: no copies
        return Outcome(fitness, penalised)
    return Outcome(np.where(bad, task.penalty, fitness), penalised | bad)


class WorkerState:
    """What a worker keeps between batches: the task and its simulator resources (robots …)."""

    def __init__(self, task: Task) -> None:
        self.task = task
        self.resources: Resources = {}

    def evaluate(self, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None) -> Outcome:
        """The guarded outcome of ``population``; anything the task raises but a user error (an
        :class:`ens3.errors.Ens3Error`) becomes :class:`TaskFailed`."""
        try:
            return evaluate_local(self.task, population, seeds, steps, self.resources, done)
        except Ens3Error:
            raise
        except Exception as exc:
            raise TaskFailed(
                f"task {self.task.name!r} raised {type(exc).__name__}: {exc}", traceback.format_exc()
            ) from exc

    def close(self) -> None:
        for resource in self.resources.values():
            if isinstance(resource, Closable):
                resource.close()
        self.resources.clear()
