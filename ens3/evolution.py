"""The ENS³ run loop: p(t+1) = S(E(V(R p(t)))) (SPEC §3), with history, lineage and checkpoints.

One seed makes the whole run: selection draws from a numpy Generator seeded with it (one draw per
generation seeds that generation's stream), mutation from per-individual streams keyed by it (see
:mod:`ens3.streams`). The state between generations is
exactly what a checkpoint holds, so a run resumed at any generation boundary continues as if it had
never stopped.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from datetime import datetime

import numpy as np

from ens3._version import __version__
from ens3.backends import Backend, SerialBackend
from ens3.checkpoint import HISTORY_COLUMNS, INT_COLUMNS, Checkpoint, load_checkpoint, save_checkpoint
from ens3.errors import Ens3Error, TaskError, is_whole
from ens3.evaluation import episode_seeds
from ens3.neuromodule import NeuroModule
from ens3.params import Params, changes
from ens3.population import Population
from ens3.selection import select_generation
from ens3.streams import run_key
from ens3.task import Done, Outcome, Task
from ens3.variation import breed, check_mirrorable, symmetrize


class DiedOut(Ens3Error):
    """Selection gave nobody an offspring (possible only with ``keep_best = 0``): the run cannot go on."""


@dataclass(frozen=True)
class Generation:
    """What one generation did (the history row, as a record)."""

    generation: int
    row: dict[str, float | int]


class Evolution:
    """An ENS³ run on a task: ``step()`` one generation, ``run(n)`` up to n completed generations."""

    _parents: Population | None  # None from a step until :attr:`population` makes them

    def __init__(
        self, task: Task, params: Params, seed: int, *, task_config: str = "", backend: Backend | None = None
    ) -> None:
        if not isinstance(task, Task):
            raise TypeError(f"task must be an ens3.task.Task, e.g. tasks.get_task('auditory-lowpass'), got {task!r}")
        if not isinstance(params, Params):
            raise TypeError(f"params must be an ens3.params.Params, e.g. ens3.params.task_params(task), got {params!r}")
        if not is_whole(seed, 0):
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        task.check(params)
        self.task = task
        self.backend: Backend = backend or SerialBackend()
        #: called with how many more individuals of the current generation are evaluated (progress bars)
        self.on_evaluated: Done | None = None
        self.task_config = task_config
        self.params = params
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.generation = 0
        self._source = self._parents = Population.from_module(task.start, params.population, params.max_hidden)
        if params.symmetric:  # every network of the run, the first generation's too
            symmetrize(self._source)
        self.next_id = params.population
        self.history: dict[str, list[float | int]] = {column: [] for column in HISTORY_COLUMNS}
        self.best: Population | None = None
        self.best_generation = -1
        self.param_log: list[tuple[int, str, str, str]] = []
        self.created = datetime.now().astimezone().isoformat(timespec="seconds")
        self._key = run_key(self.seed)
        #: the generations in total the run is meant to reach (``ens3 evolve --generations``), None for no limit:
        #: kept in the checkpoint, so that ``ens3 resume`` without ``--generations`` stops where the run would have
        self.target_generations: int | None = None

    # --- one generation ----------------------------------------------------------------------

    def step(self) -> Generation:
        """R, V, E, S once; returns the generation's history row."""
        start = time.perf_counter()
        p = self.params
        everyone, n_parents = self._reproduce(self._room_for(self._source, p.max_hidden))
        evaluation_start = time.perf_counter()
        outcome, evaluated = self._evaluate(everyone, n_parents)
        raw = outcome.fitness
        evaluation_s = time.perf_counter() - evaluation_start
        selected = select_generation(everyone, raw, p, self.rng)
        if not selected.parents:  # only without elitism: nothing to continue from, so the generation does not count
            raise DiedOut(
                f"the population died out in generation {self.generation + 1}: selection gave no "
                f"individual an offspring, which keep_best = {p.keep_best} allows"
            )
        best = selected.best
        if self.best is None or everyone.system_fitness[best] > self.best.system_fitness[0]:
            self.best = everyone.take([best])
            self.best_generation = self.generation + 1
        self._source, self._parents = everyone, None
        self.generation += 1
        mean_system, median_system, mean_raw, median_raw = selected.centers
        row = {
            "best_system": float(everyone.system_fitness[best]),
            "mean_system": mean_system,
            "median_system": median_system,
            "best_raw": float(everyone.raw_fitness[best]),
            "mean_raw": mean_raw,
            "median_raw": median_raw,
            "best_hidden": int(selected.hidden[best]),
            "best_synapses": int(selected.synapses[best]),
            "population": len(everyone),
            "parents": selected.parents,
            "penalised": int(outcome.penalised.sum()),
            "evaluations_per_s": evaluated / evaluation_s if evaluation_s > 0 else 0.0,
            "evaluation_s": evaluation_s,
            "wall_s": time.perf_counter() - start,
        }
        for column, value in row.items():
            self.history[column].append(value)
        return Generation(self.generation, row)

    def run(self, generations: int) -> None:
        """Step until ``generations`` generations are complete (a total, as ``ens3 evolve --generations``)."""
        if not is_whole(generations, 0):
            raise ValueError(f"generations must be a non-negative integer (a total), got {generations!r}")
        while self.generation < generations:
            self.step()

    @property
    def population(self) -> Population:
        """The parents of the next generation, each with its offspring count (what a checkpoint holds)."""
        if self._parents is None:  # made when asked for: the run loop breeds from the selected generation itself,
            # and from these once they are made (the same next generation), so that edits to them count
            self._parents = self._source = self._source.survivors(self._source.offspring)
        return self._parents

    def _reproduce(self, source: Population) -> tuple[Population, int]:
        """R and V by ``source``'s offspring counts: the parents, one generation older, followed by their
        copies (new ids, the parent's id as parent id, age 0, not yet evaluated), the copies mutated; one
        compiled call. Returns them and how many parents lead."""
        everyone = breed(source, self.params, self._key, self.next_id)
        copies = int(source.offspring.sum())
        self.next_id += copies
        return everyone, len(everyone) - copies

    def _evaluate(self, everyone: Population, n: int) -> tuple[Outcome, int]:
        """E: the raw fitness of ``everyone`` (the ``n`` parents first), and how many networks were run for it.

        A Data Reader task's fitness is a pure function of the network, the buffer and ``evaluation_steps``
        (the executor gives the same bits whichever lane or block a network runs in), so a parent's raw
        fitness from the last generation *is* its re-evaluation, and only the copies are run; a parent whose
        value is unknown (NaN: first generation, or ``evaluation_steps`` changed) or may have been the
        penalty is run again. A simulator task seeds every episode anew each generation: everyone runs."""
        steps = self.params.evaluation_steps
        if not self.task.deterministic:
            seeds = episode_seeds(self.seed, self.generation, everyone.ids)
            return self.backend.evaluate(self.task, everyone, seeds, steps, self.on_evaluated), len(everyone)
        fitness = everyone.raw_fitness  # the parents' from the last generation, NaN for the copies
        penalty = self.task.penalty
        known = fitness[:n]
        todo: slice | np.ndarray
        if np.isfinite(known).all() and not (known == penalty).any():  # the usual case: the copies run, as views
            todo, batch = slice(n, None), everyone.rows_from(n)
        else:
            todo = np.flatnonzero(~np.isfinite(fitness) | (fitness == penalty))
            batch = everyone.take(todo)
        penalised = np.zeros(len(everyone), dtype=bool)
        if len(batch):
            # a population task is deterministic and takes no seeds (their SeedSequences would cost ~8 µs each)
            done = self.backend.evaluate(
                self.task, batch, np.zeros(len(batch), dtype=np.int64), steps, self.on_evaluated
            )
            fitness[todo], penalised[todo] = done.fitness, done.penalised
        return Outcome(fitness, penalised), len(batch)

    @staticmethod
    def _room_for(population: Population, max_hidden: int) -> Population:
        needed = population.n_inputs + population.n_outputs + max_hidden
        return population.with_capacity(needed) if needed > population.capacity else population

    # --- parameters during a run ---------------------------------------------------------------

    def set_params(self, params: Params) -> list[tuple[str, object, object]]:
        """Apply new parameters from the next generation on; the changes are logged (and returned)."""
        self.task.check(params)
        if params.symmetric and not self.params.symmetric:
            check_mirrorable(self.population)  # its offspring will be mirrored
        changed = changes(self.params, params)
        if any(key == "evaluation_steps" for key, _, _ in changed):
            # the parents' fitness was measured over other steps: unknown until they are run again
            self.population.raw_fitness = np.full(len(self.population), np.nan)
        for key, old, new in changed:
            self.param_log.append((self.generation, key, json.dumps(old), json.dumps(new)))
        self.params = params
        return changed

    # --- results -------------------------------------------------------------------------------

    def best_module(self) -> NeuroModule:
        """The best individual ever seen (by system fitness), as a neuro-module."""
        if self.best is None:
            raise Ens3Error("no generation has been evaluated yet")
        rate = self.task.network_rate_hz
        return self.best.to_module(0, name=f"{self.task.name}-best", meta={"rate_hz": rate} if rate else None)

    # --- checkpoints -----------------------------------------------------------------------------

    def checkpoint(self) -> Checkpoint:
        """Everything a resume needs, as of the last completed generation."""
        history = {
            column: np.asarray(values, dtype=np.int64 if column in INT_COLUMNS else np.float64)
            for column, values in self.history.items()
        }
        return Checkpoint(
            task=self.task.name,
            task_config=self.task_config,
            seed=self.seed,
            generation=self.generation,
            next_id=self.next_id,
            rng_state=self.rng.bit_generator.state,
            params=self.params.to_dict(),
            population=self.population,
            history=history,
            best=self.best,
            best_generation=self.best_generation,
            param_log=list(self.param_log),
            ens3_version=__version__,
            created=self.created,
            network_rate_hz=self.task.network_rate_hz,
            target_generations=self.target_generations,
        )

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the run's checkpoint (HDF5, atomically) to ``path``."""
        save_checkpoint(path, self.checkpoint())

    @classmethod
    def resume(cls, path: str | os.PathLike[str], task: Task, backend: Backend | None = None) -> Evolution:
        """The run the checkpoint (or run directory) at ``path`` holds, ready to continue on ``task``: the task the
        run was made with (the checkpoint keeps its name: ``tasks.get_task(load_checkpoint(path).task)``)."""
        return cls.from_checkpoint(load_checkpoint(path), task, backend)

    @classmethod
    def from_checkpoint(cls, checkpoint: Checkpoint, task: Task, backend: Backend | None = None) -> Evolution:
        """Continue a run exactly where its checkpoint left it (on any backend: it is not part of the run)."""
        if not isinstance(task, Task):
            raise TypeError(f"task must be an ens3.task.Task, e.g. tasks.get_task({checkpoint.task!r}), got {task!r}")
        if task.name != checkpoint.task:
            raise TaskError(
                f"the checkpoint holds a run of task {checkpoint.task!r}, not {task.name!r}; resume it with that task"
            )
        run = cls.__new__(cls)
        run.task = task
        run.backend = backend or SerialBackend()
        run.on_evaluated = None
        run.task_config = checkpoint.task_config
        run.params = Params.from_dict(checkpoint.params, source="the checkpoint's parameters")
        run.seed = checkpoint.seed
        run.rng = np.random.default_rng()
        run.rng.bit_generator.state = checkpoint.rng_state
        run.generation = checkpoint.generation
        run._source = run._parents = checkpoint.population
        run.next_id = checkpoint.next_id
        run.history = {column: checkpoint.history[column].tolist() for column in HISTORY_COLUMNS}
        run.best = checkpoint.best
        run.best_generation = checkpoint.best_generation
        run.param_log = list(checkpoint.param_log)
        run.created = checkpoint.created
        run._key = run_key(run.seed)
        run.target_generations = checkpoint.target_generations
        return run
