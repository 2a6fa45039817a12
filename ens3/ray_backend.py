"""The ``ray`` backend: the process backend's worker code as Ray actors, on this machine or a cluster.

Ray is an optional extra (``pip install -e '.[ray]'``). ``RayBackend(workers, address=None)`` connects
to the cluster at ``address`` (``ray start --head`` prints it; README, "Evaluation backends") or
starts a private local Ray. Each actor keeps a :class:`ens3.evaluation.WorkerState` (its PyBullet
worlds) across generations. The scheduling — retries, timeouts, replacing an actor that died — is the process
backend's (:class:`ens3.scheduler.PooledBackend`); this module is the transport.
"""

from __future__ import annotations

import contextlib
import os
import socket
from typing import Any, cast

import numpy as np

from ens3.errors import ParameterError
from ens3.evaluation import WorkerState
from ens3.population import Population
from ens3.scheduler import DEFAULT_MAX_RETRIES, Answer, Failure, Job, PooledBackend, answer
from ens3.task import Task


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

    def __init__(self, task: Task) -> None:
        import numba

        numba.set_num_threads(1)
        self.state = WorkerState(task)

    def evaluate(self, population: Population, seeds: np.ndarray, steps: int) -> Answer:
        return answer(self.state, population, seeds, steps)

    def pid(self) -> int:
        return os.getpid()


class RayBackend(PooledBackend):
    """K Ray actors (one CPU each) evaluating batches; ``address`` None starts a local Ray."""

    name = "ray"
    what = "Ray actor"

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
        self._task: Task | None = None
        self._task_ref: Any = None
        self._actors: list[Any] = []
        self._pending: dict[int, Any] = {}  # busy slot -> the object ref of its answer
        self._remote: Any = None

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

    def actor_pids(self) -> list[int]:
        """The process ids of the actors (for monitoring, and for tests that kill one)."""
        return cast(list[int], self._ray.get([a.pid.remote() for a in self._actors]))

    def _start(self, task: Task) -> None:
        self._connect()
        if self._task is not task:
            self._kill_actors()
            self._task = task
            self._task_ref = self._ray.put(task)
        if self._remote is None:
            self._remote = self._ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(_Actor)
        while len(self._actors) < self.workers:
            self._actors.append(self._remote.remote(self._task_ref))

    def _send(self, slot: int, job: Job) -> bool:
        self._pending[slot] = self._actors[slot].evaluate.remote(job.population, job.seeds, job.steps)
        return True  # an actor that is gone shows when its answer is awaited

    def _receive(self, slots: list[int], timeout: float | None) -> list[tuple[int, Answer | None]]:
        ray = self._ray
        refs = {self._pending[slot]: slot for slot in slots}
        ready, _ = ray.wait(list(refs), num_returns=1, timeout=timeout)
        answers: list[tuple[int, Answer | None]] = []
        for ref in ready:
            slot = refs[ref]
            del self._pending[slot]
            try:
                answers.append((slot, ray.get(ref)))
            except ray.exceptions.RayActorError:
                answers.append((slot, None))
            except ray.exceptions.RayTaskError as exc:  # the actor's own code failed, not the task
                answers.append((slot, Failure(f"a Ray actor failed while evaluating: {exc}", str(exc))))
        return answers

    def _replace(self, slot: int) -> None:
        self._pending.pop(slot, None)
        self._ray.kill(self._actors[slot], no_restart=True)
        self._actors[slot] = self._remote.remote(self._task_ref)

    def _kill_actors(self) -> None:
        for actor in self._actors:
            with contextlib.suppress(ValueError, self._ray.exceptions.RayError):  # an actor already gone
                self._ray.kill(actor, no_restart=True)
        self._actors = []
        self._pending.clear()

    def close(self) -> None:
        if self._ray.is_initialized():
            self._kill_actors()
            if self._started_ray:
                self._ray.shutdown()
                self._started_ray = False
        self._task = self._task_ref = self._remote = None
