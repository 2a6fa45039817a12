"""The project's numba cache (ens3.jit): every compiled function is stamped with all files that compile code."""

from __future__ import annotations

import numpy as np
from numba import njit as numba_njit

from ens3 import jit, selection


def _locator(dispatcher):
    return dispatcher._cache._impl._locator  # numba's: where and under which stamp a function is cached


def test_the_stamp_changes_with_any_file_that_compiles_code_and_only_those(tmp_path, monkeypatch):
    monkeypatch.setattr(jit, "_PACKAGES", (tmp_path,))
    kernel, other = tmp_path / "kernel.py", tmp_path / "other.py"
    kernel.write_text("@njit(cache=True)\ndef f(x):\n    return x\n")
    other.write_text("def g():\n    pass\n")

    def stamp() -> str:
        jit._project_stamp.cache_clear()
        return jit._project_stamp()

    try:
        first = stamp()
        other.write_text("def g():\n    return 1\n")
        assert stamp() == first
        kernel.write_text("@njit(cache=True)\ndef f(x):\n    return x + 1\n")
        assert stamp() != first
    finally:
        jit._project_stamp.cache_clear()


def test_project_functions_carry_the_project_stamp_and_others_keep_numbas_locators():
    locator = _locator(selection._select)
    assert type(locator).__name__.startswith("Project")
    own, project = locator.get_source_stamp()
    assert project == jit._project_stamp() and own  # a change in population.py (its callee) invalidates it

    @numba_njit(cache=True)
    def outside(x):
        return x

    assert not type(_locator(outside)).__name__.startswith("Project")
    assert outside(np.int64(3)) == 3
