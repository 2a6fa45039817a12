"""The book's experiments: its neuro-modules (the library) and its evolution tasks."""

from tasks.library import is_unknown_name, load_module, module_names, resolve_network
from tasks.registry import get_task, task_names

__all__ = ["get_task", "is_unknown_name", "load_module", "module_names", "resolve_network", "task_names"]
