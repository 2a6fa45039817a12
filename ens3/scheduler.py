"""Evaluation backends' common part: who evaluates a generation, and the one scheduler of the pooled backends.

A :class:`Backend` evaluates a task's individuals. A :class:`PooledBackend` keeps ``workers`` long-lived workers
(processes, Ray actors) and feeds them batches (:func:`split`); its scheduler, written once here, hands out the
batches, collects the answers in any order and puts every result back at its individual's place, so results never
depend on the backend or the number of workers. Subclasses are only the transport: starting, feeding and replacing
a worker (:mod:`ens3.backends`, :mod:`ens3.ray_backend`).

- A worker that dies while it evaluates (killed, out of memory, a simulator segfault) is replaced and its batch
  sent again; so is one that hangs — no answer within ``batch_timeout`` seconds, when one is set — after it has
  been killed. When one batch has lost its worker more than ``max_retries`` times, :class:`EvaluationFailed` is
  raised.
- A task that raises in a worker is a bug: the worker answers with the error, and :class:`ens3.evaluation.TaskFailed`
  is raised here with the worker's traceback.
- On any error, and on Ctrl-C, every worker is stopped (they may hold stale batches): the next evaluation starts
  afresh. The generation is abandoned; the run's last checkpoint is untouched.
"""

from __future__ import annotations

import itertools
import time
import traceback
from collections import deque
from dataclasses import dataclass

import numpy as np

from ens3.errors import ParameterError
from ens3.evaluation import TaskFailed, WorkerState
from ens3.population import Population
from ens3.task import Done, Outcome, Task

#: how many times one batch may be sent again after its worker died
DEFAULT_MAX_RETRIES = 3


class EvaluationFailed(RuntimeError):
    """Workers kept dying on the same individuals; the generation could not be evaluated."""


@dataclass(frozen=True)
class Job:
    """A batch: the individuals at positions ``index`` of the generation, with their episode seeds."""

    number: int
    index: np.ndarray
    population: Population
    seeds: np.ndarray
    steps: int


@dataclass(frozen=True)
class Failure:
    """A worker's answer when the task raised: the error in one line and its traceback."""

    message: str
    details: str


#: a worker's answer to a batch: its raw fitness and penalised flags, or the task's failure
Answer = tuple[np.ndarray, np.ndarray] | Failure


def split(task: Task, population: Population, seeds: np.ndarray, steps: int, workers: int) -> list[Job]:
    """Batches for ``workers`` workers: one individual each for a task evaluated per individual (episodes take
    long, so small batches balance the load), one contiguous chunk per worker for one evaluated as a population."""
    n = len(population)
    if task.per_individual:
        bounds = np.arange(n + 1)
    else:
        bounds = np.linspace(0, n, min(workers, n) + 1).round().astype(np.int64)
    jobs: list[Job] = []
    for a, b in itertools.pairwise(bounds):
        index = np.arange(a, b)
        jobs.append(Job(len(jobs), index, population.take(index), seeds[a:b], steps))
    return jobs


def answer(state: WorkerState, population: Population, seeds: np.ndarray, steps: int) -> Answer:
    """What a worker sends back for a batch (in the worker's process)."""
    try:
        outcome = state.evaluate(population, seeds, steps)
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which stops the run with it
        details = exc.details if isinstance(exc, TaskFailed) else traceback.format_exc()
        message = str(exc) if isinstance(exc, TaskFailed) else f"{type(exc).__name__}: {exc}"
        return Failure(message, details)
    return outcome.fitness, outcome.penalised


class Backend:
    """Evaluates individuals of a task; a context manager that releases its workers on exit."""

    name = "backend"

    def __init__(
        self, workers: int = 1, max_retries: int = DEFAULT_MAX_RETRIES, batch_timeout: float | None = None
    ) -> None:
        if workers < 1:
            raise ParameterError(f"workers must be at least 1, got {workers}")
        if max_retries < 0:
            raise ParameterError(f"max_retries must be 0 or more, got {max_retries}")
        if batch_timeout is not None and not batch_timeout > 0:
            raise ParameterError(f"batch_timeout must be a positive number of seconds, got {batch_timeout}")
        self.workers = int(workers)
        self.max_retries = int(max_retries)
        self.batch_timeout = None if batch_timeout is None else float(batch_timeout)

    def evaluate(
        self, task: Task, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        """Raw fitness and penalised flags of ``population`` (individual k with episode seed ``seeds[k]``,
        ``steps`` the evaluation_steps parameter); ``done(n)`` after each n more individuals."""
        raise NotImplementedError

    def close(self) -> None:
        """Stop the workers (a closed backend starts new ones if used again)."""

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def describe(self) -> str:
        return self.name if self.name == "serial" else f"{self.name} with {self.workers} worker(s)"


class PooledBackend(Backend):
    """``workers`` long-lived workers in slots 0…workers−1, fed batches by one scheduler (the module docstring).

    A subclass is the transport: :meth:`_start` (workers for a task), :meth:`_send`, :meth:`_receive` and
    :meth:`_replace` (kill a slot's worker, if it lives, and start a new one there)."""

    #: what a worker is called in messages
    what = "worker"

    def __init__(
        self, workers: int = 2, max_retries: int = DEFAULT_MAX_RETRIES, batch_timeout: float | None = None
    ) -> None:
        super().__init__(workers, max_retries, batch_timeout)
        #: workers started in place of one that died or hung
        self.restarts = 0

    # --- the transport ---------------------------------------------------------------------------------------------

    def _start(self, task: Task) -> None:
        """Have ``workers`` live workers for ``task`` (new ones if the task changed)."""
        raise NotImplementedError

    def _send(self, slot: int, job: Job) -> bool:
        """Hand ``job`` to the worker in ``slot``; False if it is gone."""
        raise NotImplementedError

    def _receive(self, slots: list[int], timeout: float | None) -> list[tuple[int, Answer | None]]:
        """Wait up to ``timeout`` seconds (None: for ever) until one of the busy ``slots`` answers; the answers,
        None for a worker that died."""
        raise NotImplementedError

    def _replace(self, slot: int) -> None:
        """Kill the worker in ``slot`` (if it still lives) and start a new one there."""
        raise NotImplementedError

    # --- the scheduler ---------------------------------------------------------------------------------------------

    def evaluate(
        self, task: Task, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        try:
            self._start(task)
            return self._schedule(split(task, population, seeds, steps, self.workers), len(population), done)
        except BaseException:
            self.close()  # workers may hold stale batches: start afresh next time
            raise

    def _schedule(self, jobs: list[Job], n: int, done: Done | None) -> Outcome:
        outcome = Outcome.empty(n)
        queue = deque(jobs)
        attempts = [0] * len(jobs)
        idle = list(range(self.workers))
        running: dict[int, tuple[Job, float]] = {}  # busy slot -> its batch and when it went out

        def lost(slot: int, job: Job, hung: bool = False) -> None:
            self._replace(slot)
            self.restarts += 1
            attempts[job.number] += 1
            if attempts[job.number] > self.max_retries:
                timeout = self.batch_timeout if hung else None
                raise EvaluationFailed(
                    _failure_message(job, attempts[job.number], self.max_retries, self.what, timeout)
                )
            queue.appendleft(job)
            idle.append(slot)

        def dispatch() -> None:
            while queue and idle:
                slot, job = idle.pop(), queue.popleft()
                if self._send(slot, job):
                    running[slot] = job, time.monotonic()
                else:
                    lost(slot, job)

        while queue or running:
            dispatch()
            finished = 0
            for slot, reply in self._receive(list(running), self._wait(running)):
                job, _ = running.pop(slot)
                if reply is None:
                    lost(slot, job)
                    continue
                idle.append(slot)
                if isinstance(reply, Failure):
                    raise TaskFailed(reply.message, reply.details)
                outcome.fitness[job.index], outcome.penalised[job.index] = reply
                finished += len(job.index)
            for slot in self._overdue(running):  # hung: kill it, and its batch goes out again
                job, _ = running.pop(slot)
                lost(slot, job, hung=True)
            dispatch()  # new batches go out before the callback runs: workers are busy while it does
            if finished and done is not None:
                done(finished)
        return outcome

    def _wait(self, running: dict[int, tuple[Job, float]]) -> float | None:
        """How long to wait for answers before the oldest running batch is overdue (None: no limit)."""
        if self.batch_timeout is None or not running:
            return None
        oldest = min(sent for _, sent in running.values())
        return max(0.0, oldest + self.batch_timeout - time.monotonic())

    def _overdue(self, running: dict[int, tuple[Job, float]]) -> list[int]:
        """The busy slots whose batch has had its batch_timeout."""
        if self.batch_timeout is None:
            return []
        now = time.monotonic()
        return [slot for slot, (_, sent) in running.items() if now - sent >= self.batch_timeout]


def _failure_message(job: Job, attempts: int, max_retries: int, what: str, timeout: float | None) -> str:
    ids = ", ".join(str(i) for i in job.population.ids[:5]) + (" …" if len(job.population) > 5 else "")
    times = "once" if attempts == 1 else f"{attempts} times"
    how = "died" if timeout is None else f"hung (no answer within batch_timeout = {timeout:g} s, then killed)"
    return (
        f"a {what} {how} {times} while evaluating individual(s) {ids}; giving up after "
        f"max_retries = {max_retries} (raise it with --max-retries, or look for what kills or stalls the "
        f"workers: memory, a simulator crash or deadlock)"
    )
