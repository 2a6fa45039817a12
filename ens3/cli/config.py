"""Run configurations: what ``ens3 evolve TASK|CONFIG.toml`` starts from.

A configuration file is TOML::

    task = "auditory-lowpass"   # required: a task `ens3 tasks` lists
    seed = 1                    # optional (default 1)
    generations = 100           # optional (default: run until stopped)

    backend = "process"         # optional: serial (default), process or ray (README, "Evaluation backends")
    workers = 2                 # optional: worker processes or Ray actors (default 2; serial has one)
    ray_address = "host:6379"   # optional, ray only: an existing cluster (default: a local Ray)
    max_retries = 3             # optional: times a batch is sent again after its worker died
    batch_timeout = 600         # optional: seconds without an answer before a worker counts as hung (default none)
    checkpoint_interval = 1     # optional: write the checkpoint at most every 1 s (default 0: every generation)

    [params]                    # optional: any evolution parameter (docs/parameters.md)
    population = 50

Parameters are layered: ENS³'s defaults, then the task's own, then the file's ``[params]``, then the
command line (``--population``, ``--set``). The backend keys and ``checkpoint_interval`` say how the run is
evaluated and saved, not what it is: they do not change its results, and the command line overrides them.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from ens3.backends import BACKENDS, DEFAULT_MAX_RETRIES
from ens3.errors import ParameterError, TaskError, is_whole
from ens3.params import Params
from ens3.task import Task, task_params
from tasks import get_task

DEFAULT_SEED = 1
_KEYS = {
    "task",
    "seed",
    "generations",
    "params",
    "backend",
    "workers",
    "ray_address",
    "max_retries",
    "batch_timeout",
    "checkpoint_interval",
}


@dataclass(frozen=True)
class BackendConfig:
    """How a run is evaluated (``ens3.backends.make_backend``); None: not given."""

    backend: str | None = None
    workers: int | None = None
    ray_address: str | None = None
    max_retries: int = DEFAULT_MAX_RETRIES
    batch_timeout: float | None = None


@dataclass(frozen=True)
class RunConfig:
    task: Task
    params: Params
    seed: int
    generations: int | None
    text: str  # the configuration as TOML, kept in the checkpoint
    backend: BackendConfig = BackendConfig()
    checkpoint_interval: float = 0.0  # seconds (``ens3 evolve --checkpoint-interval``)


def load_config(source: str) -> RunConfig:
    """A task name, or the path of a ``.toml`` run configuration."""
    if not source.endswith(".toml"):
        task = get_task(source)
        return RunConfig(task, task_params(task), DEFAULT_SEED, None, f'task = "{task.name}"\n')
    path = Path(source)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (some Windows editors) is not TOML
        document = tomllib.loads(text)
    except FileNotFoundError:
        raise TaskError(f"{path}: no such run configuration") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskError(f"{path}: cannot read the run configuration ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise TaskError(f"{path}: invalid TOML: {exc}") from None
    unknown = sorted(set(document) - _KEYS)
    if unknown:
        raise TaskError(
            f"{path}: unknown key(s) {', '.join(unknown)}; a run configuration has {', '.join(sorted(_KEYS))}"
        )
    if not isinstance(document.get("task"), str):
        what = "no task" if "task" not in document else f"task must be a task's name, got {document['task']!r}"
        raise TaskError(f'{path}: {what}; add a line such as task = "auditory-lowpass" (`ens3 tasks` lists them)')
    try:
        task = get_task(document["task"])
    except TaskError as exc:
        raise TaskError(f"{path}: {exc}") from None
    seed = _whole(document.get("seed", DEFAULT_SEED), "seed", path, minimum=0)
    generations = document.get("generations")
    if generations is not None:
        generations = _whole(generations, "generations", path, minimum=1)
    params = document.get("params", {})
    if not isinstance(params, dict):
        raise ParameterError(f"{path}: params must be a table ([params])")
    interval = document.get("checkpoint_interval", 0.0)
    if isinstance(interval, bool) or not isinstance(interval, (int, float)) or not interval >= 0:
        raise ParameterError(f"{path}: checkpoint_interval must be a number of seconds ≥ 0, got {interval!r}")
    return RunConfig(
        task,
        task_params(task, params, f"{path} [params]"),
        seed,
        generations,
        text,
        _backend_config(document, path),
        float(interval),
    )


def _backend_config(document: dict[str, Any], path: Path) -> BackendConfig:
    backend = document.get("backend")
    if backend is not None and backend not in BACKENDS:
        raise ParameterError(f"{path}: backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    workers = document.get("workers")
    if workers is not None:
        workers = _whole(workers, "workers", path, minimum=1)
    address = document.get("ray_address")
    if address is not None and not (isinstance(address, str) and address):
        raise ParameterError(f'{path}: ray_address must be a string such as "192.168.0.10:6379", got {address!r}')
    retries = _whole(document.get("max_retries", DEFAULT_MAX_RETRIES), "max_retries", path, minimum=0)
    timeout = document.get("batch_timeout")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0):
        raise ParameterError(f"{path}: batch_timeout must be a positive number of seconds, got {timeout!r}")
    return BackendConfig(backend, workers, address, retries, None if timeout is None else float(timeout))


def _whole(value: object, key: str, path: Path, minimum: int) -> int:
    if not is_whole(value, minimum):
        raise TaskError(f"{path}: {key} must be a whole number ≥ {minimum}, got {value!r}")
    return cast(int, value)  # an integer, as is_whole says (TOML's are Python ints)
