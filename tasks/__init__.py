"""The book's experiments: its neuro-modules (the library), the controllers composed of them and the evolution tasks.

``load_module(name)`` gives a shipped module, ``get_task(name)`` an evolution task (:class:`BufferTask` on a signal
buffer, :class:`SimTask` in the walking-machine simulator), ``ComposedController`` runs a book controller on a
``yars_compat.Robot`` and ``simulate`` runs and measures one episode of it. Importing the package does not load the
simulator: ``ComposedController``, ``NetworkController`` and ``simulate`` are imported on first use.
"""

from typing import Any

from tasks.buffer_task import BufferTask
from tasks.library import load_module, module_names
from tasks.registry import get_task, task_names
from tasks.sim_task import SimTask

__all__ = [
    "BufferTask",
    "ComposedController",
    "NetworkController",
    "SimTask",
    "get_task",
    "load_module",
    "module_names",
    "simulate",
    "task_names",
]


def __getattr__(name: str) -> Any:
    if name in ("ComposedController", "NetworkController"):
        from tasks import controllers

        return getattr(controllers, name)
    if name == "simulate":
        from tasks.simulation import simulate

        return simulate
    raise AttributeError(f"module 'tasks' has no attribute {name!r}")
