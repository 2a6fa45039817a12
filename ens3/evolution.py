"""The ENS³ run loop: p(t+1) = S(E(V(R p(t)))) (SPEC §3), with history, lineage and checkpoints.

One seed makes the whole run: selection draws from a numpy Generator seeded with it, mutation from
per-individual streams keyed by it (see :mod:`ens3.variation`). The state between generations is
exactly what a checkpoint holds, so a run resumed at any generation boundary continues as if it had
never stopped.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import ens3
from ens3.checkpoint import Checkpoint
from ens3.neuromodule import NeuroModule
from ens3.params import Params, changes
from ens3.population import Population, concatenate
from ens3.selection import offspring_counts, ranking
from ens3.variation import mutate, run_key
from hinton.compiled import pack_dense
from tasks.buffer_task import BufferTask

#: one value per completed generation; evaluated = parents ∪ offspring of that generation
HISTORY_COLUMNS = (
    "best_system", "mean_system", "median_system", "best_raw", "mean_raw", "median_raw",
    "best_hidden", "best_synapses", "population", "parents", "evaluations_per_s", "evaluation_s", "wall_s",
)  # fmt: skip
#: columns that measure the clock: the only ones a resumed run may differ in
CLOCK_COLUMNS = ("evaluations_per_s", "evaluation_s", "wall_s")
_INT_COLUMNS = ("best_hidden", "best_synapses", "population", "parents")


@dataclass(frozen=True)
class Generation:
    """What one generation did (the history row, as a record)."""

    generation: int
    row: dict[str, float | int]


class Evolution:
    """An ENS³ run on a task: ``step()`` one generation, ``run(n)`` up to n completed generations."""

    def __init__(self, task: BufferTask, params: Params, seed: int, *, task_config: str = "") -> None:
        self.task = task
        self.task_config = task_config
        self.params = params
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.generation = 0
        self.population = Population.from_module(task.start, params.population, params.max_hidden)
        self.next_id = params.population
        self.history: dict[str, list[float | int]] = {column: [] for column in HISTORY_COLUMNS}
        self.best: Population | None = None
        self.best_generation = -1
        self.param_log: list[tuple[int, str, str, str]] = []
        self._key = run_key(self.seed)

    # --- one generation ----------------------------------------------------------------------

    def step(self) -> Generation:
        """R, V, E, S once; returns the generation's history row."""
        start = time.perf_counter()
        p = self.params
        parents = self._room_for(self.population, p.max_hidden)
        parents.ages += 1
        children = self._reproduce(parents)
        mutate(children, p, self._key)
        everyone = concatenate([parents, children])
        packed = pack_dense(everyone.alive, everyone.bias, everyone.decay, everyone.weights, everyone.connected,
                            everyone.n_inputs, everyone.n_outputs)  # fmt: skip
        evaluation_start = time.perf_counter()
        raw = self.task.evaluate(packed, p.evaluation_steps)
        evaluation_s = time.perf_counter() - evaluation_start
        everyone.raw_fitness = raw
        everyone.system_fitness = raw - p.cost_neuron * everyone.n_hidden - p.cost_synapse * everyone.n_synapses
        counts = offspring_counts(
            everyone.system_fitness, everyone.ids, target_size=p.population, pressure=p.selection_pressure,
            keep_best=p.keep_best, mode=p.selection, rng=self.rng,
        )  # fmt: skip
        self._remember_best(everyone)
        survivors = np.flatnonzero(counts >= 1)
        self.population = everyone.take(survivors)
        self.population.offspring = counts[survivors]
        self.generation += 1
        row = self._record(everyone, len(survivors), evaluation_s, time.perf_counter() - start)
        return Generation(self.generation, row)

    def run(self, generations: int, on_generation: Callable[[Generation], bool | None] | None = None) -> None:
        """Step until ``generations`` generations are complete; ``on_generation`` may return True to stop."""
        while self.generation < generations:
            done = self.step()
            if on_generation is not None and on_generation(done):
                return

    def _reproduce(self, parents: Population) -> Population:
        """R: each parent's copies, with new ids, its id as parent id, age 0, not yet evaluated."""
        source = np.repeat(np.arange(len(parents)), parents.offspring)
        children = parents.take(source)
        children.ids = self.next_id + np.arange(len(source), dtype=np.int64)
        children.parent_ids = parents.ids[source]
        children.ages[:] = 0
        children.offspring[:] = 0
        children.raw_fitness[:] = np.nan
        children.system_fitness[:] = np.nan
        self.next_id += len(source)
        return children

    @staticmethod
    def _room_for(population: Population, max_hidden: int) -> Population:
        needed = population.n_inputs + population.n_outputs + max_hidden
        return population.with_capacity(needed) if needed > population.capacity else population

    def _remember_best(self, everyone: Population) -> None:
        k = int(ranking(everyone.system_fitness, everyone.ids)[0])
        if self.best is None or everyone.system_fitness[k] > self.best.system_fitness[0]:
            self.best = everyone.take([k])
            self.best_generation = self.generation + 1

    def _record(self, everyone: Population, parents: int, evaluation_s: float, wall_s: float) -> dict:
        k = int(ranking(everyone.system_fitness, everyone.ids)[0])
        row = {
            "best_system": float(everyone.system_fitness[k]),
            "mean_system": float(np.mean(everyone.system_fitness)),
            "median_system": float(np.median(everyone.system_fitness)),
            "best_raw": float(everyone.raw_fitness[k]),
            "mean_raw": float(np.mean(everyone.raw_fitness)),
            "median_raw": float(np.median(everyone.raw_fitness)),
            "best_hidden": int(everyone.n_hidden[k]),
            "best_synapses": int(everyone.n_synapses[k]),
            "population": len(everyone),
            "parents": parents,
            "evaluations_per_s": len(everyone) / evaluation_s if evaluation_s > 0 else 0.0,
            "evaluation_s": evaluation_s,
            "wall_s": wall_s,
        }
        for column, value in row.items():
            self.history[column].append(value)
        return row

    # --- parameters during a run ---------------------------------------------------------------

    def set_params(self, params: Params) -> list[tuple[str, object, object]]:
        """Apply new parameters from the next generation on; the changes are logged (and returned)."""
        changed = changes(self.params, params)
        for key, old, new in changed:
            self.param_log.append((self.generation, key, json.dumps(old), json.dumps(new)))
        self.params = params
        return changed

    # --- results -------------------------------------------------------------------------------

    def best_module(self) -> NeuroModule:
        """The best individual ever seen (by system fitness), as a neuro-module."""
        if self.best is None:
            raise ens3.Ens3Error("no generation has been evaluated yet")
        return self.best.to_module(0, name=f"{self.task.name}-best")

    # --- checkpoints -----------------------------------------------------------------------------

    def checkpoint(self) -> Checkpoint:
        """Everything a resume needs, as of the last completed generation."""
        history = {
            column: np.asarray(values, dtype=np.int64 if column in _INT_COLUMNS else np.float64)
            for column, values in self.history.items()
        }
        return Checkpoint(
            task=self.task.name, task_config=self.task_config, seed=self.seed, generation=self.generation,
            next_id=self.next_id, rng_state=self.rng.bit_generator.state, params=self.params.to_dict(),
            population=self.population, history=history, best=self.best, best_generation=self.best_generation,
            param_log=list(self.param_log), ens3_version=ens3.__version__,
        )  # fmt: skip

    @classmethod
    def from_checkpoint(cls, checkpoint: Checkpoint, task: BufferTask) -> Evolution:
        """Continue a run exactly where its checkpoint left it."""
        run = cls.__new__(cls)
        run.task = task
        run.task_config = checkpoint.task_config
        run.params = Params.from_dict(checkpoint.params, source="the checkpoint's parameters")
        run.seed = checkpoint.seed
        run.rng = np.random.default_rng()
        run.rng.bit_generator.state = checkpoint.rng_state
        run.generation = checkpoint.generation
        run.population = checkpoint.population
        run.next_id = checkpoint.next_id
        run.history = {column: list(checkpoint.history[column].tolist()) for column in HISTORY_COLUMNS}
        run.best = checkpoint.best
        run.best_generation = checkpoint.best_generation
        run.param_log = list(checkpoint.param_log)
        run._key = run_key(run.seed)
        return run
