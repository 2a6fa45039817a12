"""Run configurations: what ``ens3 evolve TASK|CONFIG.toml`` starts from.

A configuration file is TOML::

    task = "auditory-lowpass"   # required: a task `ens3 tasks` lists
    seed = 1                    # optional (default 1)
    generations = 100           # optional (default: run until stopped)

    [params]                    # optional: any evolution parameter (docs/parameters.md)
    population = 50

Parameters are layered: ENS³'s defaults, then the task's own, then the file's ``[params]``, then the
command line (``--population``, ``--set``).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from ens3.errors import ParameterError, TaskError
from ens3.params import Params
from tasks import get_task
from tasks.buffer_task import BufferTask

DEFAULT_SEED = 1
_KEYS = {"task", "seed", "generations", "params"}


@dataclass(frozen=True)
class RunConfig:
    task: BufferTask
    params: Params
    seed: int
    generations: int | None
    text: str  # the configuration as TOML, kept in the checkpoint


def task_params(task: BufferTask, overrides: dict | None = None, source: str = "parameters") -> Params:
    """ENS³'s defaults under the task's own values, under ``overrides``."""
    base = Params.from_dict(dict(task.defaults), source=f"task {task.name!r} defaults")
    return Params.from_dict(overrides or {}, source=source, base=base)


def load_config(source: str) -> RunConfig:
    """A task name, or the path of a ``.toml`` run configuration."""
    if not source.endswith(".toml"):
        task = get_task(source)
        return RunConfig(task, task_params(task), DEFAULT_SEED, None, f'task = "{task.name}"\n')
    path = Path(source)
    try:
        text = path.read_text(encoding="utf-8")
        document = tomllib.loads(text)
    except FileNotFoundError:
        raise TaskError(f"{path}: no such run configuration") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskError(f"{path}: cannot read the run configuration ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise TaskError(f"{path}: invalid TOML: {exc}") from None
    unknown = sorted(set(document) - _KEYS)
    if unknown:
        raise TaskError(f"{path}: unknown key(s) {', '.join(unknown)}; a run configuration has {', '.join(sorted(_KEYS))}")
    if not isinstance(document.get("task"), str):
        raise TaskError(f'{path}: no task; add a line such as task = "auditory-lowpass"')
    task = get_task(document["task"])
    seed = _whole(document.get("seed", DEFAULT_SEED), "seed", path, minimum=0)
    generations = document.get("generations")
    if generations is not None:
        generations = _whole(generations, "generations", path, minimum=1)
    params = document.get("params", {})
    if not isinstance(params, dict):
        raise ParameterError(f"{path}: params must be a table ([params])")
    return RunConfig(task, task_params(task, params, f"{path} [params]"), seed, generations, text)


def _whole(value: object, key: str, path: Path, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise TaskError(f"{path}: {key} must be a whole number ≥ {minimum}, got {value!r}")
    return value
