"""Running networks: over a whole buffer (one network or a population) or step by step."""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numba
import numpy as np

from ens3.errors import SignalError
from ens3.neuromodule import NeuroModule
from hinton import _kernels
from hinton.compiled import (
    CompiledNetwork,
    PackedPopulation,
    as_input_array,
    as_target_array,
    compile_module,
    pack,
)


def execute(module: NeuroModule | CompiledNetwork, inputs: object) -> np.ndarray:
    """Run ``module`` from rest over ``inputs`` (T, n_inputs); every neuron's signal, (T, n_neurons).

    Columns follow the module's neuron order; input columns equal the inputs (the book monitors
    all neurons, Fig. 5.7, 5.18).
    """
    net = compile_module(module)
    x = as_input_array(inputs, net.n_inputs)
    return cast(np.ndarray, _kernels.run_traces(x, *net.kernel_args))


def execute_population(
    modules: Sequence[NeuroModule | CompiledNetwork] | PackedPopulation, inputs: object, targets: object = None
) -> np.ndarray:
    """Run P networks of one interface over the same inputs; their outputs, (P, T, n_outputs).

    The networks may differ in size and wiring. They run in SIMD lanes, ``hinton._kernels.LANES``
    networks per block, blocks in parallel on all threads (one or two networks, too few to fill a
    block, run alone, in parallel), with no Python loop over time; each network's signals are the
    same as :func:`execute` gives for it alone, bit for bit.

    With ``targets`` (T, n_outputs), what evolution needs instead: each network's mean squared error
    E = (1/T) Σ_t Σ_i (target_i(t) − output_i(t))², (P,), summed while the networks run (in float64,
    t then i, the same bits as summing the returned outputs in that order) so that no outputs are stored.
    """
    p = modules if isinstance(modules, PackedPopulation) else pack(modules)
    x = as_input_array(inputs, p.n_inputs)
    if targets is None:
        out, target_array, error = np.empty((len(p), x.shape[0], p.n_outputs)), _NO_TARGETS, _NO_ERROR
    else:
        target_array = as_target_array(targets, x.shape[0], p.n_outputs)
        if not x.shape[0]:
            return np.full(len(p), np.nan)  # the mean of nothing
        out, error = _NO_OUTPUTS, np.empty(len(p))
    threads = numba.get_num_threads()
    blocks = p.group_ptr.shape[0] - 1
    # a block costs about as much as two networks alone: a population too small to share blocks runs alone
    alone = -(-len(p) // threads) < 2 * -(-blocks // threads)
    _kernels.run_population(x, out, target_array, error, alone, *p.kernel_args)
    return out if targets is None else error


_NO_OUTPUTS = np.empty((0, 0, 0))
_NO_TARGETS = np.empty((0, 0))
_NO_ERROR = np.empty(0)


class Executor:
    """One network stepped by hand, for simulators that answer each motor command (robots).

    ``step(sensors)`` applies SPEC §2's update with the current sensor values and returns every
    neuron's output; ``outputs`` are the output neurons' values after the last step.
    """

    def __init__(self, module: NeuroModule | CompiledNetwork) -> None:
        self.network = compile_module(module)
        n = self.network.n_neurons
        self._o = np.zeros(n)
        self._act = np.zeros(n)
        self._new = np.zeros(self.network.upd.shape[0])
        self._row = np.zeros((1, self.network.n_inputs))
        self._all = np.arange(n, dtype=self.network.outs.dtype)

    def reset(self) -> None:
        """Put every neuron back to rest (activation and output 0)."""
        self._o[:] = 0.0
        self._act[:] = 0.0

    def step(self, sensors: object) -> np.ndarray:
        """Advance one step with the current sensor values; a copy of every neuron's output."""
        values = np.asarray(sensors, dtype=np.float64).reshape(-1)
        if values.shape[0] != self.network.n_inputs:
            raise SignalError(
                f"got {values.shape[0]} sensor value(s) for a network with {self.network.n_inputs} input neuron(s)"
            )
        if not np.isfinite(values).all():
            raise SignalError(f"sensor values contain NaN or inf: {values}")
        self._row[0] = values
        _kernels.step_state(self._row, *self.network.kernel_args, self._o, self._act, self._new)
        return self._o.copy()

    def run(self, block: object) -> np.ndarray:
        """Continue over a block of input rows (k, n_inputs), one step per row exactly as ``step`` would; every
        neuron's output after each step (k, n_neurons). For sensors sampled faster than the control loop."""
        x = as_input_array(block, self.network.n_inputs)
        out = np.empty((x.shape[0], self.network.n_neurons))
        _kernels.run_state(x, *self.network.kernel_args, self._o, self._act, self._new, self._all, out)
        return out

    @property
    def outputs(self) -> np.ndarray:
        return cast(np.ndarray, self._o[self.network.outs].copy())
