"""Evaluation backends: who evaluates a generation's individuals (``--backend serial|process|ray``).

- ``serial``: this process, the whole population at once (one kernel call for a Data Reader task);
- ``process``: K persistent worker processes (multiprocessing, ``spawn``), each keeping its own PyBullet
  worlds across generations, fed batches through pipes;
- ``ray``: the same worker code as Ray actors (:mod:`ens3.ray_backend`), on this machine or a cluster.

Results never depend on the backend or the number of workers: the seeds come from
:func:`ens3.evaluation.episode_seeds` and every result goes back to its individual's place. The process and Ray
backends share one scheduler (:class:`ens3.scheduler.PooledBackend`: retries, timeouts, replacing workers); here
are the serial backend, the process backend's transport, and :func:`make_backend`.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from multiprocessing.connection import Connection, wait
from typing import Any, cast

import numpy as np

from ens3.errors import ParameterError
from ens3.evaluation import WorkerState
from ens3.population import Population
from ens3.scheduler import DEFAULT_MAX_RETRIES, Answer, Backend, EvaluationFailed, Job, PooledBackend, answer
from ens3.task import Done, Outcome, Task

__all__ = [
    "BACKENDS",
    "DEFAULT_MAX_RETRIES",
    "Backend",
    "EvaluationFailed",
    "ProcessBackend",
    "SerialBackend",
    "make_backend",
]

BACKENDS = ("serial", "process", "ray")


class SerialBackend(Backend):
    """Everything in this process: a population task in one call, a simulator task one individual after another."""

    name = "serial"

    def __init__(self, workers: int = 1, max_retries: int = DEFAULT_MAX_RETRIES) -> None:
        super().__init__(1, max_retries)
        self._state: WorkerState | None = None

    def evaluate(
        self, task: Task, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        if self._state is None or self._state.task is not task:
            self.close()
            self._state = WorkerState(task)
        return self._state.evaluate(population, seeds, steps, done)

    def close(self) -> None:
        if self._state is not None:
            self._state.close()
            self._state = None


def _worker_main(conn: Connection, task: Task) -> None:  # pragma: no cover - runs in the worker process
    """A worker process: answer the batches that arrive until ``None`` or the pipe closes."""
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
            conn.send(answer(state, *message))
    finally:
        state.close()


class _Worker:
    """One worker process and the pipe to it."""

    def __init__(self, context: Any, task: Task) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_worker_main, args=(child, task), daemon=True, name="ens3-worker")
        self.process.start()
        child.close()

    def send(self, job: Job) -> bool:
        try:
            self.conn.send((job.population, job.seeds, job.steps))
            return True
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            return False

    def receive(self) -> Answer | None:
        """The answer waiting in the pipe, or None if the worker died without one."""
        try:
            if not self.conn.poll():
                return None
            return cast(Answer, self.conn.recv())
        except (EOFError, OSError):
            return None

    def stop(self, timeout: float = 5.0) -> None:
        """Ask the worker to finish and wait for it; kill it if it does not."""
        try:
            self.conn.send(None)
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass
        self.process.join(timeout)
        self.kill()

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
            self.process.join(5.0)
        self.conn.close()


class ProcessBackend(PooledBackend):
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
        self._task: Task | None = None
        self._workers: list[_Worker] = []

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers (for monitoring, and for tests that kill one)."""
        return [w.process.pid for w in self._workers if w.process.is_alive() and w.process.pid is not None]

    def _start(self, task: Task) -> None:
        if self._task is not task:
            self.close()
            self._task = task
        for slot, w in enumerate(self._workers):
            if not w.process.is_alive():  # died between generations: replace quietly
                self._replace(slot)
                self.restarts += 1
        while len(self._workers) < self.workers:
            self._workers.append(_Worker(self._context, task))

    def _send(self, slot: int, job: Job) -> bool:
        if not self._workers[slot].process.is_alive():  # died while idle: its replacement takes the batch
            self._replace(slot)
            self.restarts += 1
        return self._workers[slot].send(job)

    def _receive(self, slots: list[int], timeout: float | None) -> list[tuple[int, Answer | None]]:
        handles: dict[Any, int] = {}
        for slot in slots:
            worker = self._workers[slot]
            handles[worker.conn] = handles[worker.process.sentinel] = slot
        ready = {handles[handle] for handle in wait(list(handles), timeout)}
        return [(slot, self._workers[slot].receive()) for slot in sorted(ready)]

    def _replace(self, slot: int) -> None:
        assert self._task is not None  # there are workers to replace only once _start has set the task
        self._workers[slot].kill()
        self._workers[slot] = _Worker(self._context, self._task)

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
