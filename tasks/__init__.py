"""The book's experiments: its neuro-modules (the library) and, later, its evolution set-ups."""

from tasks.library import load_module, module_names, resolve_network

__all__ = ["load_module", "module_names", "resolve_network"]
