"""The book's neuro-modules, shipped as ``ens3.neuromodule/1`` files inside the package.

Every command that takes a network file also takes one of these names (``simple-auditory`` …).
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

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


def is_unknown_name(source: str | os.PathLike[str]) -> bool:
    """Whether :func:`resolve_network` takes ``source`` for a library module name (no such file, no suffix, no
    folder) and the library has none of that name: a word a caller offering other names too may answer itself."""
    path = Path(source)
    return not (path.exists() or path.suffix or os.sep in str(source)) and str(source) not in module_names()


def resolve_network(source: str | os.PathLike[str], individual: str = "best") -> NeuroModule:
    """A network from a file path or, when no such file exists, a library module name.

    Files may be ens3 JSON, EvoSun XML (ISEE ``<Net>``, or an individual of an ``<Evolution>``) or NERD
    ``.onn`` (see :func:`ens3.formats.load_network`); a run directory or its checkpoint (``.h5``) gives one of
    the run's individuals (:meth:`ens3.checkpoint.Checkpoint.network`). ``individual`` (best, rank:K, id:N)
    must be ``best`` for anything but a run or an ``<Evolution>`` file.
    """
    from ens3.checkpoint import find_checkpoint, load_checkpoint
    from ens3.formats import load_network

    path = Path(source)
    if path.is_dir() or path.suffix == ".h5":
        return load_checkpoint(find_checkpoint(path)).network(individual)
    if path.exists() or path.suffix or os.sep in str(source):
        if not path.exists():
            raise NetworkError(f"{path}: no such network file (nor a library module; see `ens3 modules`)")
        return load_network(path, individual)
    if individual != "best":
        raise NetworkError(
            f"--individual {individual} needs a checkpoint, a run directory or an ISEE <Evolution> file, not {source}"
        )
    if is_unknown_name(source):
        raise NetworkError(
            f"{source!r} is neither a network file nor a library module; the library has: {', '.join(module_names())}"
        )
    return load_module(str(source))
