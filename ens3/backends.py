"""Evaluation backends: who evaluates a generation's individuals (``--backend serial|process|ray``).

- ``serial``: this process, the whole population at once (one kernel call for a Data Reader task);
- ``process``: K persistent worker processes (multiprocessing, ``spawn``), each keeping its own PyBullet
  worlds across generations, fed batches through pipes;
- ``ray``: the same worker code as Ray actors (:mod:`ens3.ray_backend`), on this machine or a cluster.

Results never depend on the backend or the number of workers: the seeds come from
:func:`ens3.evaluation.episode_seeds` and every result goes back to its individual's place.

A worker that dies while it evaluates (killed, segfault) is replaced and its batch sent again; so is one that
hangs — gives no answer within ``batch_timeout`` seconds, when one is set — after it has been killed. When one
batch has lost its worker more than ``max_retries`` times, :class:`EvaluationFailed` is raised and the generation
is abandoned (the run's last checkpoint is untouched).
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import signal
import time
import traceback
from collections import deque
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

import numpy as np

from ens3.errors import ParameterError
from ens3.evaluation import Done, Outcome, WorkerState, is_simulator_task
from ens3.population import Population

BACKENDS = ("serial", "process", "ray")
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


def split(task: Any, population: Population, seeds: np.ndarray, steps: int, workers: int) -> list[Job]:
    """Batches for ``workers`` workers: one individual each for a simulator task (episodes take long, so
    small batches balance the load), one contiguous chunk per worker for a population task."""
    n = len(population)
    if is_simulator_task(task):
        bounds = np.arange(n + 1)
    else:
        bounds = np.linspace(0, n, min(workers, n) + 1).round().astype(np.int64)
    jobs = []
    for a, b in itertools.pairwise(bounds):
        index = np.arange(a, b)
        jobs.append(Job(len(jobs), index, population.take(index), seeds[a:b], steps))
    return jobs


def failure_message(
    job: Job, attempts: int, max_retries: int, what: str = "worker", timeout: float | None = None
) -> str:
    ids = ", ".join(str(i) for i in job.population.ids[:5]) + (" …" if len(job.population) > 5 else "")
    times = "once" if attempts == 1 else f"{attempts} times"
    how = "died" if timeout is None else f"hung (no answer within batch_timeout = {timeout:g} s, then killed)"
    return (
        f"a {what} {how} {times} while evaluating individual(s) {ids}; giving up after "
        f"max_retries = {max_retries} (raise it with --max-retries, or look for what kills or stalls the "
        f"workers: memory, a simulator crash or deadlock)"
    )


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

    def _deadline_wait(self, sent: dict[Any, float]) -> float | None:
        """How long to wait for answers before the oldest batch in ``sent`` (key -> send time) is overdue."""
        if self.batch_timeout is None or not sent:
            return None
        return max(0.0, min(sent.values()) + self.batch_timeout - time.monotonic())

    def _count_loss(self, job: Job, attempts: list[int], what: str = "worker", hung: bool = False) -> None:
        """One more lost attempt at ``job``; raises :class:`EvaluationFailed` once it has had ``max_retries``."""
        attempts[job.number] += 1
        if attempts[job.number] > self.max_retries:
            raise EvaluationFailed(
                failure_message(
                    job, attempts[job.number], self.max_retries, what, timeout=self.batch_timeout if hung else None
                )
            )

    def _overdue(self, sent: dict[Any, float]) -> list[Any]:
        """The keys of ``sent`` whose batch has had its batch_timeout."""
        if self.batch_timeout is None:
            return []
        now = time.monotonic()
        return [key for key, at in sent.items() if now - at >= self.batch_timeout]

    def evaluate(
        self, task: Any, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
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


class SerialBackend(Backend):
    """Everything in this process: a population task in one call, a simulator task one individual after another."""

    name = "serial"

    def __init__(self, workers: int = 1, max_retries: int = DEFAULT_MAX_RETRIES) -> None:
        super().__init__(1, max_retries)
        self._state: WorkerState | None = None

    def evaluate(
        self, task: Any, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        if self._state is None or self._state.task is not task:
            self.close()
            self._state = WorkerState(task)
        return self._state.evaluate(population, seeds, steps, done)

    def close(self) -> None:
        if self._state is not None:
            self._state.close()
            self._state = None


def _worker_main(conn: Connection, task: Any) -> None:  # pragma: no cover - runs in the worker process
    """A worker process: evaluate the batches that arrive until ``None`` or the pipe closes."""
    import numba

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's to handle
    numba.set_num_threads(1)
    state = WorkerState(task)
    try:
        while True:
            try:
                message = conn.recv()
            except EOFError:
                break
            if message is None:
                break
            number, population, seeds, steps = message
            try:
                outcome = state.evaluate(population, seeds, steps)
                conn.send(("ok", number, outcome.fitness, outcome.penalised))
            except Exception:  # noqa: BLE001 - reported to the parent, which stops the run with it
                conn.send(("error", number, traceback.format_exc()))
    finally:
        state.close()


class _Worker:
    def __init__(self, context: Any, task: Any) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_worker_main, args=(child, task), daemon=True, name="ens3-worker")
        self.process.start()
        child.close()
        self.job: Job | None = None

    def send(self, job: Job) -> bool:
        self.job = job
        try:
            self.conn.send((job.number, job.population, job.seeds, job.steps))
            return True
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            return False

    def stop(self, timeout: float = 5.0) -> None:
        try:
            self.conn.send(None)
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass
        self.process.join(timeout)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout)
        self.conn.close()


class ProcessBackend(Backend):
    """K persistent worker processes (``spawn``); each keeps its task's simulators across generations."""

    name = "process"

    def __init__(
        self,
        workers: int = 2,
        max_retries: int = DEFAULT_MAX_RETRIES,
        start_method: str = "spawn",
        batch_timeout: float | None = None,
    ) -> None:
        super().__init__(workers, max_retries, batch_timeout)
        self._context = mp.get_context(start_method)
        self._task: Any = None
        self._workers: list[_Worker] = []
        self.restarts = 0

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers (for monitoring, and for tests that kill one)."""
        return [w.process.pid for w in self._workers if w.process.is_alive()]

    def _ensure(self, task: Any) -> None:
        if self._task is not task:
            self.close()
            self._task = task
        for k, w in enumerate(self._workers):
            if not w.process.is_alive():  # died between generations: replace quietly
                w.stop(0.1)
                self._workers[k] = _Worker(self._context, task)
                self.restarts += 1
        while len(self._workers) < self.workers:
            self._workers.append(_Worker(self._context, task))

    def evaluate(
        self, task: Any, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        self._ensure(task)
        jobs = split(task, population, seeds, steps, self.workers)
        outcome = Outcome.empty(len(population))
        queue = deque(jobs)
        attempts = [0] * len(jobs)
        idle = list(range(len(self._workers)))
        busy: set[int] = set()
        sent: dict[int, float] = {}  # busy worker -> when its batch went out

        def replace(k: int) -> None:
            self._workers[k].stop(0.1)
            self._workers[k] = _Worker(self._context, task)
            self.restarts += 1

        def lost(k: int, hung: bool = False) -> None:
            job = self._workers[k].job
            replace(k)
            self._count_loss(job, attempts, hung=hung)
            queue.appendleft(job)
            idle.append(k)

        def dispatch() -> None:
            while queue and idle:
                k = idle.pop()
                if not self._workers[k].process.is_alive():
                    replace(k)
                if self._workers[k].send(queue.popleft()):
                    busy.add(k)
                    sent[k] = time.monotonic()
                else:
                    lost(k)

        try:
            while queue or busy:
                dispatch()
                finished = 0
                handles = {self._workers[k].conn: k for k in busy} | {
                    self._workers[k].process.sentinel: k for k in busy
                }
                for handle in wait(list(handles), self._deadline_wait(sent)):
                    k = handles[handle]
                    if k not in busy:
                        continue
                    busy.discard(k)
                    sent.pop(k, None)
                    w = self._workers[k]
                    try:
                        if not w.conn.poll():
                            raise EOFError
                        message = w.conn.recv()
                    except (EOFError, OSError):
                        lost(k)
                        continue
                    idle.append(k)
                    if message[0] == "error":
                        raise RuntimeError(f"a worker failed while evaluating (a bug):\n{message[2]}")
                    _, number, fitness, penalised = message
                    index = jobs[number].index
                    outcome.fitness[index], outcome.penalised[index] = fitness, penalised
                    finished += len(index)
                for k in self._overdue(sent):  # hung: kill it, and its batch goes out again
                    busy.discard(k)
                    del sent[k]
                    self._workers[k].process.kill()
                    lost(k, hung=True)
                dispatch()  # new batches go out before the callback runs: workers are busy while it does
                if finished and done is not None:
                    done(finished)
        except BaseException:
            self.close()  # workers may hold stale batches; start afresh next time
            raise
        return outcome

    def close(self) -> None:
        for w in self._workers:
            w.stop()
        self._workers = []
        self._task = None


def make_backend(
    name: str,
    workers: int | None = None,
    *,
    ray_address: str | None = None,
    max_retries: int = DEFAULT_MAX_RETRIES,
    batch_timeout: float | None = None,
) -> Backend:
    """The backend called ``name`` with ``workers`` workers (default: 1 for serial, 2 otherwise); a worker that
    gives no answer within ``batch_timeout`` seconds (default: no limit) is killed and replaced (process and ray;
    the serial backend is this process and cannot be watched)."""
    if name not in BACKENDS:
        raise ParameterError(f"unknown backend {name!r}; choose one of {', '.join(BACKENDS)}")
    if ray_address is not None and name != "ray":
        raise ParameterError(f"--ray-address needs --backend ray (the backend is {name!r})")
    if name == "serial":
        if workers not in (None, 1):
            raise ParameterError(f"the serial backend has one worker, not {workers}; use --backend process or ray")
        return SerialBackend(max_retries=max_retries)
    if name == "process":
        return ProcessBackend(workers or 2, max_retries, batch_timeout=batch_timeout)
    from ens3.ray_backend import RayBackend

    return RayBackend(workers or 2, max_retries, address=ray_address, batch_timeout=batch_timeout)
