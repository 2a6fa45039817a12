"""``njit`` for this project's compiled functions: numba's, with an on-disk cache that sees calls between files.

numba caches a compiled function under a stamp of its own source file only, so a cached function of
``selection.py`` that calls one of ``population.py`` would go on running its old copy of it after
``population.py`` changed. Importing ``njit`` from here puts locators in front of numba's own that stamp every
function of ``ens3`` and ``hinton`` with all of their files that hold compiled code: an edit to any of them
recompiles them all (once), and compiled functions may call each other across files. Functions of other
packages keep numba's locators.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from numba import njit
from numba.core import caching

__all__ = ["njit"]

_PACKAGES = tuple(Path(__file__).resolve().parent.parent / name for name in ("ens3", "hinton"))


@functools.cache
def _project_stamp() -> str:
    """A digest of every file of the packages that compiles code (read once per process)."""
    digest = hashlib.sha256()
    for package in _PACKAGES:
        for path in sorted(package.glob("*.py")):
            text = path.read_bytes()
            if b"@njit" in text:
                digest.update(path.name.encode() + b"\0" + text)
    return digest.hexdigest()


def _in_project(py_file: str) -> bool:
    return Path(py_file).resolve().parent in _PACKAGES


def _project_locator(base: type) -> type:
    """``base`` (one of numba's locators) for this project's files only, stamped with the whole project."""

    class ProjectLocator(base):
        def get_source_stamp(self) -> tuple[object, str]:
            return super().get_source_stamp(), _project_stamp()

        @classmethod
        def from_function(cls, py_func: Callable[..., object], py_file: str) -> ProjectLocator | None:
            return super().from_function(py_func, py_file) if _in_project(py_file) else None

    ProjectLocator.__name__ = ProjectLocator.__qualname__ = f"Project{base.__name__}"
    return ProjectLocator


def _numba(name: str) -> Any:
    """One of numba's caching classes (older numba releases name them with a leading underscore)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name)


def _install() -> None:
    locators = _numba("CacheImpl")._locator_classes
    if not any(c.__name__.startswith("Project") for c in locators):
        bases = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
        locators[:0] = [_project_locator(_numba(base)) for base in bases]


_install()
