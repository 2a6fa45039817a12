"""A network from a command-line argument: a file in any format ens3 reads, a run, or a library module's name."""

from __future__ import annotations

import os
from pathlib import Path

from ens3.checkpoint import find_checkpoint, load_checkpoint
from ens3.errors import NetworkError
from ens3.formats import load_network
from ens3.neuromodule import NeuroModule
from tasks.library import load_module, module_names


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
