"""The evolution tasks ``ens3 evolve NAME`` knows, by name."""

from __future__ import annotations

from collections.abc import Callable

from ens3.errors import TaskError
from tasks.auditory import auditory_lowpass, evolved_advanced_auditory
from tasks.buffer_task import BufferTask
from tasks.direction import sound_direction
from tasks.sim_task import SimTask
from tasks.sound_tropism import sound_tropism_wd02
from tasks.summaries import SUMMARIES
from tasks.tactile import tactile
from tasks.walking import locomotion_wd06, obstacle_avoidance_wd02

#: a Data Reader task (the whole population in one kernel call) or a simulator task (docs/tasks.md)
BookTask = BufferTask | SimTask

_TASKS: dict[str, Callable[[], BookTask]] = {
    "auditory-lowpass": auditory_lowpass,
    "evolved-advanced-auditory": evolved_advanced_auditory,
    "locomotion-wd06": locomotion_wd06,
    "obstacle-avoidance-wd02": obstacle_avoidance_wd02,
    "sound-direction": sound_direction,
    "sound-tropism-wd02": sound_tropism_wd02,
    "tactile": tactile,
}


def task_names() -> list[str]:
    return sorted(_TASKS)


def task_summary(name: str) -> str:
    """What the task called ``name`` evolves, in one line, without building it."""
    return SUMMARIES[name]


def get_task(name: str) -> BookTask:
    """The task called ``name``, built afresh (its signals are synthesised deterministically)."""
    if name not in _TASKS:
        raise TaskError(f"no task named {name!r}; `ens3 tasks` lists them: {', '.join(task_names())}")
    return _TASKS[name]()
