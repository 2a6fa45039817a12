"""The problem interface of the ENS³ engine: what a task is, as the engine sees it.

The engine breeds networks and asks a :class:`Task` for their raw fitness; it never knows what a task does
(:mod:`tasks` holds the book's). A task declares how it wants to be evaluated instead of being probed:

- :attr:`Task.deterministic`: a network's fitness depends on the network and the parameters alone (a Data Reader
  buffer). The engine then keeps a parent's fitness from the last generation instead of evaluating it again, and
  passes no episode seeds. Otherwise every evaluation is a fresh sample (simulator episodes with sensor noise and
  start poses), seeded by (run seed, generation, individual id) and run for parents and offspring alike.
- :attr:`Task.per_individual`: individuals take long (seconds of simulation each), so backends hand them out one
  at a time to balance the load; otherwise a whole population is evaluated in one call (one kernel over all
  networks) and backends cut it into one chunk per worker.

A task's :meth:`Task.evaluate` may keep state between calls in ``resources`` (a worker's robots, built once and
reset between episodes); the engine closes what has a ``close`` method when the worker stops. A fitness that is
not finite becomes the task's :attr:`Task.penalty` and counts as penalised.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from ens3.params import Params

if TYPE_CHECKING:
    from ens3.neuromodule import NeuroModule
    from ens3.population import Population

#: the fitness an evaluation that produced no finite value gets, unless the task says otherwise
DEFAULT_PENALTY = -1.0

#: called after individuals are done: ``done(n)`` with how many more finished (progress bars)
Done = Callable[[int], None]

#: what a worker keeps between a task's evaluations (robots, loaded modules), by the task's own keys
Resources = dict[Any, Any]


@runtime_checkable
class Closable(Protocol):
    """A resource that holds something to release (a robot's PyBullet world)."""

    def close(self) -> None: ...


@dataclass
class Outcome:
    """Raw fitness and whether the individual's evaluation was penalised, one value per individual."""

    fitness: np.ndarray
    penalised: np.ndarray

    @classmethod
    def empty(cls, n: int) -> Outcome:
        return cls(np.full(n, np.nan), np.zeros(n, dtype=bool))


@runtime_checkable
class Task(Protocol):
    """What the engine needs of a task. Frozen dataclasses with these fields (``tasks.BufferTask``,
    ``tasks.SimTask``) are tasks; so is any object that has them."""

    @property
    def name(self) -> str:
        """The task's name, kept in the checkpoint (``ens3 resume`` builds the task again by it)."""
        ...

    @property
    def start(self) -> NeuroModule:
        """The network every individual of the first generation carries."""
        ...

    @property
    def defaults(self) -> Mapping[str, Any]:
        """The task's own parameter values, over ENS³'s defaults (``ens3.params.task_params``)."""
        ...

    @property
    def penalty(self) -> float:
        """The raw fitness of an evaluation that blew up (see the module docstring)."""
        ...

    @property
    def deterministic(self) -> bool:
        """Whether a network's fitness is a function of the network and the parameters alone."""
        ...

    @property
    def per_individual(self) -> bool:
        """Whether individuals are evaluated one at a time (slow) rather than a population in one call."""
        ...

    @property
    def network_rate_hz(self) -> float | None:
        """The update rate the evolved networks run at, kept with them (None where they vary or it is unknown)."""
        ...

    def check(self, params: Params) -> None:
        """Raise an :class:`ens3.errors.Ens3Error` for parameters this task cannot run with."""
        ...

    def evaluate(
        self, population: Population, seeds: np.ndarray, steps: int, resources: Resources, done: Done | None = None
    ) -> Outcome:
        """The raw fitness of every individual of ``population`` (individual k with episode seed ``seeds[k]``;
        zeros for a deterministic task), ``steps`` the ``evaluation_steps`` parameter (0: the task's own length);
        ``done(n)`` after every n more individuals."""
        ...


def task_params(task: Task, overrides: Mapping[str, Any] | None = None, source: str = "parameters") -> Params:
    """The parameters of a run of ``task``: ENS³'s defaults, under the task's own values, under ``overrides``
    (``source`` names them in error messages)."""
    base = Params.from_dict(dict(task.defaults), source=f"task {task.name!r} defaults")
    return Params.from_dict(overrides or {}, source=source, base=base)
