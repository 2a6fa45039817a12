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
    """P compiled networks as one block-diagonal network of all their neurons.

    Positions are absolute (into the concatenated ``bias``/``decay``); network p owns the input
    entries ``[inp_ptr[p], inp_ptr[p+1])``, the computing neurons ``[upd_ptr[p], upd_ptr[p+1])``
    and the outputs ``[out_ptr[p], out_ptr[p+1])``. Input entry k reads input column
    ``inp_col[k]``; output entry q is column ``out_col[q]`` of network ``out_net[q]``.
    """

    inp: np.ndarray
    inp_col: np.ndarray
    inp_ptr: np.ndarray
    upd: np.ndarray
    upd_ptr: np.ndarray
    row: np.ndarray
    src: np.ndarray
    w: np.ndarray
    bias: np.ndarray
    decay: np.ndarray
    outs: np.ndarray
    out_net: np.ndarray
    out_col: np.ndarray
    out_ptr: np.ndarray
    n_inputs: int
    n_outputs: int

    def __len__(self) -> int:
        return self.inp_ptr.shape[0] - 1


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
    P = len(compiled)
    n_base = _offsets([c.n_neurons for c in compiled])
    syn_base = _offsets([c.src.shape[0] for c in compiled])
    return PackedPopulation(
        inp=np.concatenate([c.inp + n_base[p] for p, c in enumerate(compiled)]),
        inp_col=np.tile(np.arange(n_inputs, dtype=_INT), P),
        inp_ptr=np.arange(P + 1, dtype=_INT) * n_inputs,
        upd=np.concatenate([c.upd + n_base[p] for p, c in enumerate(compiled)]),
        upd_ptr=_offsets([c.upd.shape[0] for c in compiled]),
        row=np.concatenate([c.row[:-1] + syn_base[p] for p, c in enumerate(compiled)] + [syn_base[-1:]]),
        src=np.concatenate([c.src + n_base[p] for p, c in enumerate(compiled)]),
        w=np.concatenate([c.w for c in compiled]),
        bias=np.concatenate([c.bias for c in compiled]),
        decay=np.concatenate([c.decay for c in compiled]),
        outs=np.concatenate([c.outs + n_base[p] for p, c in enumerate(compiled)]),
        out_net=np.repeat(np.arange(P, dtype=_INT), n_outputs),
        out_col=np.tile(np.arange(n_outputs, dtype=_INT), P),
        out_ptr=np.arange(P + 1, dtype=_INT) * n_outputs,
        n_inputs=n_inputs,
        n_outputs=n_outputs,
    )


def pack_dense(
    alive: np.ndarray,
    bias: np.ndarray,
    decay: np.ndarray,
    weights: np.ndarray,
    connected: np.ndarray,
    n_inputs: int,
    n_outputs: int,
) -> PackedPopulation:
    """Pack P networks stored densely in C slots each (how the ENS³ engine keeps its population).

    Slots ``0…n_inputs−1`` are the input neurons, the next ``n_outputs`` the output neurons, the rest
    hidden; ``alive`` (P, C) says which slots hold a neuron, ``weights``/``connected`` (P, C, C) are
    indexed ``[network, target, source]``. A slot's position is its index, so results equal those
    of the same networks written with their neurons in slot order.
    """
    P, C = alive.shape
    computing = alive.copy()
    computing[:, :n_inputs] = False
    net, target, source = np.nonzero(connected & computing[:, :, None])
    base = np.arange(P, dtype=_INT) * C
    upd_net, upd_slot = np.nonzero(computing)
    counts = np.zeros((P, C), dtype=_INT)
    np.add.at(counts, (net, target), 1)
    row = np.zeros(upd_net.shape[0] + 1, dtype=_INT)
    np.cumsum(counts[upd_net, upd_slot], out=row[1:])
    return PackedPopulation(
        inp=(base[:, None] + np.arange(n_inputs, dtype=_INT)).reshape(-1),
        inp_col=np.tile(np.arange(n_inputs, dtype=_INT), P),
        inp_ptr=np.arange(P + 1, dtype=_INT) * n_inputs,
        upd=base[upd_net] + upd_slot,
        upd_ptr=np.searchsorted(upd_net, np.arange(P + 1)).astype(_INT),
        row=row,
        src=base[net] + source,
        w=weights[net, target, source].astype(np.float64),
        bias=np.ascontiguousarray(bias, dtype=np.float64).reshape(-1),
        decay=np.ascontiguousarray(decay, dtype=np.float64).reshape(-1),
        outs=(base[:, None] + n_inputs + np.arange(n_outputs, dtype=_INT)).reshape(-1),
        out_net=np.repeat(np.arange(P, dtype=_INT), n_outputs),
        out_col=np.tile(np.arange(n_outputs, dtype=_INT), P),
        out_ptr=np.arange(P + 1, dtype=_INT) * n_outputs,
        n_inputs=n_inputs,
        n_outputs=n_outputs,
    )


def _offsets(sizes: list[int]) -> np.ndarray:
    out = np.zeros(len(sizes) + 1, dtype=_INT)
    np.cumsum(sizes, out=out[1:])
    return out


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
