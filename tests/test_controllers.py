"""The book's sound-tropism and behaviour-fusion controllers, their fusion logic, and the block executor they use."""

from __future__ import annotations

import numpy as np
import pytest

from hinton.executor import Executor
from tasks import load_module


def test_running_a_block_is_stepping_row_by_row():
    module = load_module("auditory-signal-processing")
    rng = np.random.default_rng(3)
    block = rng.uniform(-1, 1, size=(57, 2))
    one, other = Executor(module), Executor(module)
    one.step(block[0])
    other.step(block[0])
    expected = np.array([one.step(row) for row in block[1:]])
    assert np.array_equal(other.run(block[1:]), expected)
    assert np.array_equal(other.outputs, one.outputs)


def test_a_block_of_the_wrong_width_is_refused():
    from ens3.errors import SignalError

    with pytest.raises(SignalError, match=r"shape \(k, 2\)"):
        Executor(load_module("auditory-signal-processing")).run(np.zeros((5, 3)))
