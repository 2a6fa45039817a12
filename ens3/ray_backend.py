"""The ``ray`` backend: the process backend's worker code as Ray actors, on this machine or a cluster.

Ray is an optional extra (``pip install -e '.[ray]'``). ``RayBackend(workers, address=None)`` connects
to the cluster at ``address`` (``ray start --head`` prints it; README, "Evaluation backends") or
starts a private local Ray. Each actor keeps a :class:`ens3.evaluation.WorkerState` (its PyBullet
worlds) across generations. An actor that dies is replaced and its batch sent again, as in
:class:`ens3.backends.ProcessBackend`.
"""

from __future__ import annotations

import contextlib
import os
import socket
import time
from collections import deque
from typing import Any

import numpy as np

from ens3.backends import DEFAULT_MAX_RETRIES, Backend, split
from ens3.errors import ParameterError
from ens3.evaluation import Done, Outcome, WorkerState
from ens3.population import Population


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ParameterError("the ray backend needs Ray: pip install -e '.[ray]' (or pip install ray)") from None
    return ray


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Refuse a cluster address nothing listens on at once (Ray itself retries for minutes)."""
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ParameterError(f"--ray-address {address!r}: give HOST:PORT, as `ray start --head` prints it")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise ParameterError(
            f"cannot reach a Ray cluster at {address} ({exc.strerror or exc}); start one with "
            '`ray start --head` (README, "Evaluation backends") or check the address'
        ) from None


class _Actor:
    """The body of one Ray actor: a worker state fed batches."""

    def __init__(self, task: Any) -> None:
        import numba

        numba.set_num_threads(1)
        self.state = WorkerState(task)

    def evaluate(self, population: Population, seeds: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
        outcome = self.state.evaluate(population, seeds, steps)
        return outcome.fitness, outcome.penalised

    def pid(self) -> int:
        return os.getpid()


class RayBackend(Backend):
    """K Ray actors (one CPU each) evaluating batches; ``address`` None starts a local Ray."""

    name = "ray"

    def __init__(
        self,
        workers: int = 2,
        max_retries: int = DEFAULT_MAX_RETRIES,
        *,
        address: str | None = None,
        batch_timeout: float | None = None,
    ) -> None:
        super().__init__(workers, max_retries, batch_timeout)
        self.address = address
        self._ray = _ray()
        self._started_ray = False
        self._task: Any = None
        self._task_ref: Any = None
        self._actors: list[Any] = []
        self._remote: Any = None
        self.restarts = 0

    def _connect(self) -> None:
        ray = self._ray
        if self.address:
            check_reachable(self.address)
        if ray.is_initialized():  # a Ray this process already joined (ray.init by the caller) is used as it is
            return
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
        try:
            if self.address:
                ray.init(address=self.address, **options)
            else:
                ray.init(num_cpus=max(self.workers, os.cpu_count() or 1), **options)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            where = f"the Ray cluster at {self.address}" if self.address else "a local Ray"
            raise ParameterError(f"cannot start or reach {where}: {exc}") from None
        self._started_ray = True

    def _new_actor(self) -> Any:
        return self._remote.remote(self._task_ref)

    def _ensure(self, task: Any) -> None:
        self._connect()
        if self._task is not task:
            self._kill_actors()
            self._task = task
            self._task_ref = self._ray.put(task)
        if self._remote is None:
            self._remote = self._ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(_Actor)
        while len(self._actors) < self.workers:
            self._actors.append(self._new_actor())

    def actor_pids(self) -> list[int]:
        """The process ids of the actors (for monitoring, and for tests that kill one)."""
        return self._ray.get([a.pid.remote() for a in self._actors])

    def evaluate(
        self, task: Any, population: Population, seeds: np.ndarray, steps: int, done: Done | None = None
    ) -> Outcome:
        ray = self._ray
        self._ensure(task)
        jobs = split(task, population, seeds, steps, self.workers)
        outcome = Outcome.empty(len(population))
        queue = deque(jobs)
        attempts = [0] * len(jobs)
        idle = list(range(len(self._actors)))
        running: dict[Any, tuple[int, Any]] = {}  # object ref -> (actor slot, job)
        sent: dict[Any, float] = {}  # object ref -> when it went out

        def dispatch() -> None:
            while queue and idle:
                k = idle.pop()
                job = queue.popleft()
                ref = self._actors[k].evaluate.remote(job.population, job.seeds, job.steps)
                running[ref], sent[ref] = (k, job), time.monotonic()

        def lost(k: int, job: Any, hung: bool = False) -> None:
            ray.kill(self._actors[k], no_restart=True)
            self._actors[k] = self._new_actor()
            self.restarts += 1
            self._count_loss(job, attempts, "Ray actor", hung)
            queue.appendleft(job)
            idle.append(k)

        while queue or running:
            dispatch()
            ready, _ = ray.wait(list(running), num_returns=1, timeout=self._deadline_wait(sent))
            finished = 0
            for ref in ready:
                k, job = running.pop(ref)
                del sent[ref]
                try:
                    fitness, penalised = ray.get(ref)
                except ray.exceptions.RayActorError:
                    lost(k, job)
                    continue
                except ray.exceptions.RayTaskError as exc:
                    raise RuntimeError(f"a Ray actor failed while evaluating (a bug):\n{exc}") from None
                idle.append(k)
                outcome.fitness[job.index], outcome.penalised[job.index] = fitness, penalised
                finished += len(job.index)
            for ref in self._overdue(sent):  # hung: kill the actor, and its batch goes out again
                k, job = running.pop(ref)
                del sent[ref]
                lost(k, job, hung=True)
            dispatch()
            if finished and done is not None:
                done(finished)
        return outcome

    def _kill_actors(self) -> None:
        for actor in self._actors:
            with contextlib.suppress(ValueError, self._ray.exceptions.RayError):  # an actor already gone
                self._ray.kill(actor, no_restart=True)
        self._actors = []

    def close(self) -> None:
        if self._ray.is_initialized():
            self._kill_actors()
            if self._started_ray:
                self._ray.shutdown()
                self._started_ray = False
        self._task = self._task_ref = self._remote = None
