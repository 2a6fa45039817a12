"""Compiling neuro-modules to the flat arrays the kernels run, one network or a whole population."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from datareader.buffer import SignalBuffer
from ens3.errors import NetworkError, SignalError
from ens3.neuromodule import NeuroModule

_INT = np.int64


@dataclass(frozen=True, eq=False)
class CompiledNetwork:
    """A neuro-module as arrays: positions are indices in the module's neuron order.

    ``inp``/``outs`` are the positions of the input/output neurons (in file order), ``upd`` of
    the neurons that compute (hidden and output); ``row[r]:row[r+1]`` are the synapses into
    ``upd[r]``, as ``src`` positions (ascending) and weights ``w``.
    """

    inp: np.ndarray
    outs: np.ndarray
    upd: np.ndarray
    row: np.ndarray
    src: np.ndarray
    w: np.ndarray
    bias: np.ndarray
    decay: np.ndarray

    @property
    def n_neurons(self) -> int:
        return self.bias.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.inp.shape[0]

    @property
    def n_outputs(self) -> int:
        return self.outs.shape[0]

    @property
    def kernel_args(self) -> tuple[np.ndarray, ...]:
        """The arrays in the order the kernels take them (after the inputs)."""
        return (self.inp, self.upd, self.row, self.src, self.w, self.bias, self.decay)


def compile_module(module: NeuroModule | CompiledNetwork) -> CompiledNetwork:
    """Turn a module into arrays (a :class:`CompiledNetwork` passes through unchanged)."""
    if isinstance(module, CompiledNetwork):
        return module
    if not isinstance(module, NeuroModule):
        raise NetworkError(f"expected a NeuroModule, got {type(module).__name__}")
    position = {n.id: k for k, n in enumerate(module.neurons)}
    roles = [n.role for n in module.neurons]
    upd = [k for k, role in enumerate(roles) if role != "input"]
    incoming: dict[int, list[tuple[int, float]]] = {k: [] for k in upd}
    for s in module.synapses:
        incoming[position[s.target]].append((position[s.source], s.weight))
    row = [0]
    src: list[int] = []
    w: list[float] = []
    for k in upd:
        for source, weight in sorted(incoming[k]):
            src.append(source)
            w.append(weight)
        row.append(len(src))
    return CompiledNetwork(
        inp=np.array([k for k, role in enumerate(roles) if role == "input"], dtype=_INT),
        outs=np.array([k for k, role in enumerate(roles) if role == "output"], dtype=_INT),
        upd=np.array(upd, dtype=_INT),
        row=np.array(row, dtype=_INT),
        src=np.array(src, dtype=_INT),
        w=np.array(w, dtype=np.float64),
        bias=np.array([n.bias for n in module.neurons], dtype=np.float64),
        decay=np.array([n.decay for n in module.neurons], dtype=np.float64),
    )


@dataclass(frozen=True, eq=False)
class PackedPopulation:
    """P compiled networks concatenated; network p owns ``[*_ptr[p], *_ptr[p+1])`` of each array."""

    n_ptr: np.ndarray
    inp_ptr: np.ndarray
    inp: np.ndarray
    out_ptr: np.ndarray
    outs: np.ndarray
    upd_ptr: np.ndarray
    upd: np.ndarray
    row_ptr: np.ndarray
    row: np.ndarray
    syn_ptr: np.ndarray
    src: np.ndarray
    w: np.ndarray
    bias: np.ndarray
    decay: np.ndarray
    n_inputs: int
    n_outputs: int

    def __len__(self) -> int:
        return self.n_ptr.shape[0] - 1


def pack(networks: Sequence[NeuroModule | CompiledNetwork]) -> PackedPopulation:
    """Concatenate networks of one interface (same numbers of inputs and outputs)."""
    compiled = [compile_module(m) for m in networks]
    if not compiled:
        raise NetworkError("the population is empty; give at least one network")
    n_inputs, n_outputs = compiled[0].n_inputs, compiled[0].n_outputs
    for k, c in enumerate(compiled):
        if (c.n_inputs, c.n_outputs) != (n_inputs, n_outputs):
            raise NetworkError(
                f"network #{k} has {c.n_inputs} inputs and {c.n_outputs} outputs, network #0 has "
                f"{n_inputs} and {n_outputs}; a population shares one interface"
            )

    def ptr(sizes: list[int]) -> np.ndarray:
        out = np.zeros(len(sizes) + 1, dtype=_INT)
        np.cumsum(sizes, out=out[1:])
        return out

    def cat(name: str, dtype: type) -> np.ndarray:
        return np.concatenate([getattr(c, name) for c in compiled]).astype(dtype, copy=False)

    return PackedPopulation(
        n_ptr=ptr([c.n_neurons for c in compiled]),
        inp_ptr=ptr([c.n_inputs for c in compiled]),
        inp=cat("inp", _INT),
        out_ptr=ptr([c.n_outputs for c in compiled]),
        outs=cat("outs", _INT),
        upd_ptr=ptr([c.upd.shape[0] for c in compiled]),
        upd=cat("upd", _INT),
        row_ptr=ptr([c.row.shape[0] for c in compiled]),
        row=cat("row", _INT),
        syn_ptr=ptr([c.src.shape[0] for c in compiled]),
        src=cat("src", _INT),
        w=cat("w", np.float64),
        bias=cat("bias", np.float64),
        decay=cat("decay", np.float64),
        n_inputs=n_inputs,
        n_outputs=n_outputs,
    )


def as_input_array(inputs: object, n_inputs: int) -> np.ndarray:
    """Inputs as C-contiguous float64 (T, n_inputs), refusing wrong shapes and NaN/inf.

    ``inputs`` is an array of shape (T,) or (T, n_inputs), or a :class:`SignalBuffer`; a network
    without input neurons (an oscillator) takes an array of shape (T, 0).
    """
    if isinstance(inputs, SignalBuffer):
        array = inputs.inputs
    else:
        try:
            array = np.ascontiguousarray(inputs, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise SignalError(f"inputs are not numbers: {exc}") from None
        if array.ndim == 1:
            array = array[:, None]
    if array.ndim != 2:
        raise SignalError(f"inputs must have shape (T,) or (T, n_inputs), got {array.shape}")
    if array.shape[1] != n_inputs:
        hint = "an array of shape (T, 0), e.g. np.empty((T, 0))" if n_inputs == 0 else "one column per input neuron"
        raise SignalError(
            f"the inputs have {array.shape[1]} column(s) but the network has {n_inputs} input neuron(s); give {hint}"
        )
    if not np.isfinite(array).all():
        row, col = np.argwhere(~np.isfinite(array))[0]
        raise SignalError(f"the inputs contain NaN or inf (first at sample {row}, column {col}); clean the signal first")
    return array
