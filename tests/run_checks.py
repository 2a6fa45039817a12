"""Checks shared by the test modules: two evolution runs are the same run."""

from __future__ import annotations

import numpy as np

from ens3.checkpoint import CLOCK_COLUMNS, HISTORY_COLUMNS
from ens3.evolution import Evolution
from ens3.population import ARRAYS


def same_run(a: Evolution, b: Evolution) -> None:
    """Populations, history (but the clock), ids, generator state and the best ever are bit for bit equal."""
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a.population, name), getattr(b.population, name), err_msg=name)
    for column in HISTORY_COLUMNS:
        if column not in CLOCK_COLUMNS:
            assert a.history[column] == b.history[column], column
    assert a.next_id == b.next_id and a.generation == b.generation
    assert a.rng.bit_generator.state == b.rng.bit_generator.state
    np.testing.assert_array_equal(a.best.weights, b.best.weights)
