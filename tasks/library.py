"""The book's neuro-modules, shipped as ``ens3.neuromodule/1`` files inside the package.

Every command that takes a network file also takes one of these names (``simple-auditory`` …): the command line
resolves them (``ens3.cli.networks``).
"""

from __future__ import annotations

from importlib import resources

from ens3.errors import NetworkError
from ens3.neuromodule import NeuroModule

_DIRECTORY = resources.files("tasks") / "modules"


def module_names() -> list[str]:
    """The names of the shipped modules, sorted."""
    return sorted(entry.name.removesuffix(".json") for entry in _DIRECTORY.iterdir() if entry.name.endswith(".json"))


def load_module(name: str) -> NeuroModule:
    """The shipped module called ``name``."""
    entry = _DIRECTORY / f"{name}.json"
    if not entry.is_file():
        raise NetworkError(f"no module named {name!r}; the library has: {', '.join(module_names())}")
    with resources.as_file(entry) as path:
        return NeuroModule.load(path)
