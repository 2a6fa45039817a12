"""Compiling neuro-modules to the flat arrays the kernels run, one network or a whole population."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeAlias, cast

import numpy as np

from datareader.buffer import SignalBuffer
from ens3.errors import NetworkError, SignalError
from ens3.jit import njit
from ens3.neuromodule import NeuroModule
from hinton._kernels import LANES, _zeros64

_INT = np.int64

#: the nine group and entry fields of :class:`PackedPopulation`, ``group_ptr`` … ``decay``
_Groups: TypeAlias = tuple[
    np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray
]
#: the ten input and output fields of :class:`PackedPopulation`, ``in_ptr`` … ``lane_net``
_Interface: TypeAlias = tuple[
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
]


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
        return cast(int, self.bias.shape[0])

    @property
    def n_inputs(self) -> int:
        return cast(int, self.inp.shape[0])

    @property
    def n_outputs(self) -> int:
        return cast(int, self.outs.shape[0])

    @property
    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
    """P networks of one interface laid out for the SIMD population kernel (``hinton._kernels``).

    Networks go ``LANES`` to a block, network ``lane_net[b·LANES + l]`` in lane l of block b (−1:
    an empty lane); arrays with a last axis of LANES hold one value per lane. A network's neurons
    keep their positions (slots ``0…n_slots−1``). The rows of a block are the slots that compute
    in any of its lanes, in ascending order, taken two by two: block b has the groups
    ``[group_ptr[b], group_ptr[b+1])``, group g the ``group_rows[g]`` (2, or 1 for an odd last
    row) rows ``group_slot[g]`` with ``bias``/``decay`` (G, 2, LANES) and the entries
    ``[entry_ptr[g], entry_ptr[g+1])``: source slot ``entry_src[e]`` (ascending), weights ``w[e]``
    (E, 2, LANES), present where bit ``h·LANES + l`` of ``entry_lanes[e]`` is set (row h, lane l).
    Inputs: slot ``in_slot[j]`` of every lane reads column ``in_col[j]`` (entries
    ``[in_ptr[b], in_ptr[b+1])``), and slot ``lane_in_slot[j]`` of lane ``lane_in_lane[j]`` alone
    reads ``lane_in_col[j]`` (where lanes disagree about a slot). Output c of the network in lane l
    is slot ``out_slot[b·LANES + l, c]``; ``out_same[b]`` says all lanes of block b agree.
    """

    n_networks: int
    n_slots: int
    group_ptr: np.ndarray
    group_rows: np.ndarray
    group_slot: np.ndarray
    entry_ptr: np.ndarray
    entry_src: np.ndarray
    entry_lanes: np.ndarray
    w: np.ndarray
    bias: np.ndarray
    decay: np.ndarray
    in_ptr: np.ndarray
    in_slot: np.ndarray
    in_col: np.ndarray
    lane_in_ptr: np.ndarray
    lane_in_slot: np.ndarray
    lane_in_lane: np.ndarray
    lane_in_col: np.ndarray
    out_slot: np.ndarray
    out_same: np.ndarray
    lane_net: np.ndarray
    n_inputs: int
    n_outputs: int

    def __len__(self) -> int:
        return self.n_networks

    @property
    def kernel_args(self) -> tuple[np.ndarray | int, ...]:
        """The arrays in the order ``run_population`` takes them (after the inputs and the output array)."""
        return (
            self.group_ptr,
            self.group_rows,
            self.group_slot,
            self.entry_ptr,
            self.entry_src,
            self.entry_lanes,
            self.w,
            self.bias,
            self.decay,
            self.in_ptr,
            self.in_slot,
            self.in_col,
            self.lane_in_ptr,
            self.lane_in_slot,
            self.lane_in_lane,
            self.lane_in_col,
            self.out_slot,
            self.out_same,
            self.lane_net,
            self.n_slots,
        )


def pack(networks: Sequence[NeuroModule | CompiledNetwork]) -> PackedPopulation:
    """Pack networks of one interface (same numbers of inputs and outputs) for ``execute_population``."""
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
    C = max(c.n_neurons for c in compiled)
    net = np.arange(P, dtype=_INT)
    n_neurons = np.array([c.n_neurons for c in compiled], dtype=_INT)
    neuron_net = np.repeat(net, n_neurons)
    neuron_pos = np.arange(neuron_net.shape[0], dtype=_INT) - np.repeat(_offsets(n_neurons)[:-1], n_neurons)
    bias = np.zeros((P, C))
    decay = np.zeros((P, C))
    bias[neuron_net, neuron_pos] = np.concatenate([c.bias for c in compiled])
    decay[neuron_net, neuron_pos] = np.concatenate([c.decay for c in compiled])
    computing = np.zeros((P, C), dtype=bool)
    upd = np.concatenate([c.upd for c in compiled])
    upd_net = np.repeat(net, [c.upd.shape[0] for c in compiled])
    computing[upd_net, upd] = True
    in_col = np.full((P, C), -1, dtype=_INT)
    input_slots = np.concatenate([c.inp for c in compiled])
    in_col[np.repeat(net, n_inputs), input_slots] = np.tile(np.arange(n_inputs, dtype=_INT), P)
    targets = np.concatenate([np.repeat(c.upd, np.diff(c.row)) for c in compiled])
    synapse_net = np.repeat(net, [c.src.shape[0] for c in compiled])
    sources = np.concatenate([c.src for c in compiled])
    connected = np.zeros((P, C, C), dtype=bool)
    weights = np.zeros((P, C, C))
    connected[synapse_net, targets, sources] = True
    weights[synapse_net, targets, sources] = np.concatenate([c.w for c in compiled])
    out_slot = np.stack([c.outs for c in compiled]).reshape(P, n_outputs)
    return PackedPopulation(
        P,
        C,
        *cast(_Groups, _pack_groups(computing, 0, bias, decay, weights, connected, LANES)),
        *_lane_interface(computing, in_col, out_slot),
        n_inputs,
        n_outputs,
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
    alive, connected = np.ascontiguousarray(alive, dtype=bool), np.ascontiguousarray(connected, dtype=bool)
    bias, decay = np.ascontiguousarray(bias, dtype=np.float64), np.ascontiguousarray(decay, dtype=np.float64)
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    return PackedPopulation(
        P,
        C,
        *cast(_Groups, _pack_groups(alive, n_inputs, bias, decay, weights, connected, LANES)),
        *_ens3_interface(P, n_inputs, n_outputs),
        n_inputs,
        n_outputs,
    )


@functools.lru_cache(maxsize=64)
def _ens3_interface(P: int, n_inputs: int, n_outputs: int) -> _Interface:
    """The input and output fields of :class:`PackedPopulation` (``in_ptr`` … ``lane_net``) for P networks
    in ENS³'s layout: every lane reads column j into slot j, outputs are the slots after the inputs.
    They depend on nothing else, so they are made once and shared (read-only)."""
    L = LANES
    B = -(-P // L)
    fields = (
        np.arange(B + 1, dtype=_INT) * n_inputs,
        np.tile(np.arange(n_inputs, dtype=_INT), B),
        np.tile(np.arange(n_inputs, dtype=_INT), B),
        np.zeros(B + 1, dtype=_INT),
        np.zeros(0, dtype=_INT),
        np.zeros(0, dtype=_INT),
        np.zeros(0, dtype=_INT),
        np.tile(n_inputs + np.arange(n_outputs, dtype=_INT), (B * L, 1)),
        np.ones(B, dtype=bool),
        np.concatenate([np.arange(P, dtype=_INT), np.full(B * L - P, -1, dtype=_INT)]),
    )
    for a in fields:
        a.flags.writeable = False
    return fields


def _lane_interface(computing: np.ndarray, in_col: np.ndarray, out_slot: np.ndarray) -> _Interface:
    """The input and output fields of :class:`PackedPopulation` (``in_ptr`` … ``lane_net``) for networks
    whose neurons may come in any order: ``computing`` (P, C) the slots that compute, ``in_col`` (P, C)
    the input column a slot reads (−1 if none), ``out_slot`` (P, n_outputs)."""
    P = computing.shape[0]
    L = LANES
    B = -(-P // L)
    pad = B * L - P

    def blocks(a: np.ndarray, fill: bool | int) -> np.ndarray:
        """(P, …) as (B, L, …), the networks padded with empty ones to whole blocks."""
        if pad:
            a = np.concatenate([a, np.full((pad,) + a.shape[1:], fill, dtype=a.dtype)])
        return a.reshape((B, L) + a.shape[1:])

    rows = blocks(computing, False).any(axis=1)  # (B, C): the slots a block computes
    inputs = blocks(in_col, -1)  # (B, L, C)
    has_input = inputs >= 0
    col_max = inputs.max(axis=1)
    col_min = np.where(has_input, inputs, np.iinfo(_INT).max).min(axis=1)
    same = has_input.any(axis=1) & ~rows & (col_min == col_max)  # the same input in every lane that has one
    input_block, in_slot = np.nonzero(same)
    lane_block, lane_lane, lane_slot = np.nonzero(has_input & ~same[:, None, :])
    out_lanes = np.concatenate([out_slot, np.repeat(out_slot[-1:], pad, axis=0)]) if pad else out_slot
    out_blocks = out_lanes.reshape(B, L, out_slot.shape[1])
    lane_net = np.full(B * L, -1, dtype=_INT)
    lane_net[:P] = np.arange(P, dtype=_INT)
    return (
        np.searchsorted(input_block, np.arange(B + 1)).astype(_INT),
        in_slot.astype(_INT),
        col_max[input_block, in_slot].astype(_INT),
        np.searchsorted(lane_block, np.arange(B + 1)).astype(_INT),
        lane_slot.astype(_INT),
        lane_lane.astype(_INT),
        inputs[lane_block, lane_lane, lane_slot].astype(_INT),
        np.ascontiguousarray(out_lanes, dtype=_INT),
        (out_blocks == out_blocks[:, :1]).all(axis=(1, 2)),
        lane_net,
    )


@njit(cache=True)
def _pack_groups(alive, first, bias, decay, weights, connected, L):  # pragma: no cover - compiled
    """The group and entry fields of :class:`PackedPopulation` (``group_ptr`` … ``decay``) for P networks
    given densely by slot: slot c computes in network p where ``alive[p, c]`` and c ≥ ``first``;
    ``bias``/``decay`` (P, C), ``weights``/``connected`` (P, C, C) [network, target, source]."""
    P = alive.shape[0]
    B = (P + L - 1) // L
    G, E = _count_groups(alive, connected, first, L)
    group_ptr, group_rows = np.empty(B + 1, dtype=np.int64), np.empty(G, dtype=np.int64)
    group_slot, entry_ptr = np.empty((G, 2), dtype=np.int64), np.empty(G + 1, dtype=np.int64)
    entry_src, entry_lanes = np.empty(E, dtype=np.int64), np.empty(E, dtype=np.int64)
    w = _zeros64(E * 2 * L).reshape((E, 2, L))
    group_bias = _zeros64(G * 2 * L).reshape((G, 2, L))
    group_decay = _zeros64(G * 2 * L).reshape((G, 2, L))
    _fill_groups(
        alive,
        bias,
        decay,
        weights,
        connected,
        first,
        L,
        group_ptr,
        group_rows,
        group_slot,
        entry_ptr,
        entry_src,
        entry_lanes,
        w,
        group_bias,
        group_decay,
    )
    return group_ptr, group_rows, group_slot, entry_ptr, entry_src, entry_lanes, w, group_bias, group_decay


@njit(cache=True)
def _block_rows(alive, first, b, L):  # pragma: no cover - compiled
    """The slots that compute in any lane of block b (alive, from ``first`` on), ascending."""
    P, C = alive.shape
    rows = np.empty(C, dtype=np.int64)
    n = 0
    for c in range(first, C):
        for p in range(b * L, min(P, (b + 1) * L)):
            if alive[p, c]:
                rows[n] = c
                n += 1
                break
    return rows[:n]


@njit(cache=True)
def _group_has(connected, alive, P, b, L, r0, r1, j):  # pragma: no cover - compiled
    for p in range(b * L, min(P, (b + 1) * L)):
        if (alive[p, r0] and connected[p, r0, j]) or (r1 >= 0 and alive[p, r1] and connected[p, r1, j]):
            return True
    return False


@njit(cache=True)
def _count_groups(alive, connected, first, L):  # pragma: no cover - compiled
    """How many groups (row pairs) and entries (group, source) the packed population has."""
    P, C = alive.shape
    groups = entries = 0
    for b in range((P + L - 1) // L):
        rows = _block_rows(alive, first, b, L)
        for k in range(0, rows.shape[0], 2):
            groups += 1
            r1 = rows[k + 1] if k + 1 < rows.shape[0] else -1
            for j in range(C):
                entries += _group_has(connected, alive, P, b, L, rows[k], r1, j)
    return groups, entries


@njit(cache=True)
def _fill_groups(
    alive,
    bias,
    decay,
    weights,
    connected,
    first,
    L,
    group_ptr,
    group_rows,
    group_slot,
    entry_ptr,
    entry_src,
    entry_lanes,
    w,
    group_bias,
    group_decay,
):  # pragma: no cover - compiled
    """Fill the groups and entries of :class:`PackedPopulation` (see its docstring and :func:`_pack_groups`)."""
    P, C = alive.shape
    g = e = 0
    group_ptr[0] = 0
    entry_ptr[0] = 0
    for b in range((P + L - 1) // L):
        rows = _block_rows(alive, first, b, L)
        for k in range(0, rows.shape[0], 2):
            pair = k + 1 < rows.shape[0]
            slots = (rows[k], rows[k + 1] if pair else rows[k])
            group_rows[g] = 2 if pair else 1
            for h in range(2):
                group_slot[g, h] = slots[h]
                for l in range(L):
                    p = b * L + l
                    on = p < P and alive[p, slots[h]]
                    group_bias[g, h, l] = bias[p, slots[h]] if on else 0.0
                    group_decay[g, h, l] = decay[p, slots[h]] if on else 0.0
            for j in range(C):
                if not _group_has(connected, alive, P, b, L, slots[0], slots[1] if pair else -1, j):
                    continue
                bits = 0
                for h in range(2 if pair else 1):
                    for l in range(L):
                        p = b * L + l
                        if p < P and alive[p, slots[h]] and connected[p, slots[h], j]:
                            bits |= 1 << (h * L + l)
                for h in range(2):
                    for l in range(L):
                        p = b * L + l
                        w[e, h, l] = weights[p, slots[h], j] if p < P else 0.0
                entry_src[e] = j
                entry_lanes[e] = bits
                e += 1
            g += 1
            entry_ptr[g] = e
        group_ptr[b + 1] = g


def _offsets(sizes: Sequence[int] | np.ndarray) -> np.ndarray:
    out = np.zeros(len(sizes) + 1, dtype=_INT)
    np.cumsum(sizes, out=out[1:])
    return out


def as_input_array(inputs: object, n_inputs: int) -> np.ndarray:
    """Inputs as C-contiguous float64 (T, n_inputs), refusing wrong shapes and NaN/inf.

    ``inputs`` is an array of shape (T,) or (T, n_inputs), or a :class:`SignalBuffer`; a network
    without input neurons (an oscillator) takes an array of shape (T, 0).
    """
    array = inputs.inputs if isinstance(inputs, SignalBuffer) else _columns(inputs, "inputs")
    if array.ndim != 2:
        raise SignalError(f"inputs must have shape (T,) or (T, n_inputs), got {array.shape}")
    if array.shape[1] != n_inputs:
        hint = "an array of shape (T, 0), e.g. np.empty((T, 0))" if n_inputs == 0 else "one column per input neuron"
        raise SignalError(
            f"the inputs have {array.shape[1]} column(s) but the network has {n_inputs} input neuron(s); give {hint}"
        )
    if not np.isfinite(array).all():
        row, col = np.argwhere(~np.isfinite(array))[0]
        raise SignalError(
            f"the inputs contain NaN or inf (first at sample {row}, column {col}); clean the signal first"
        )
    return array


def _columns(values: object, what: str) -> np.ndarray:
    """``values`` as C-contiguous float64, a 1-D array as one column; ``what`` names them in the error."""
    # numpy would make NaN of None and drop imaginary parts; iscomplexobj takes any object (its stub says ArrayLike)
    if values is None or np.iscomplexobj(values):  # type: ignore[arg-type]
        raise SignalError(f"{what} must be real numbers, got {'None' if values is None else 'complex numbers'}")
    try:
        array = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise SignalError(f"{what} are not numbers: {exc}") from None
    return array[:, None] if array.ndim == 1 else array


def as_target_array(targets: object, steps: int, n_outputs: int) -> np.ndarray:
    """Targets as C-contiguous float64 (steps, n_outputs), refusing wrong shapes and NaN/inf."""
    array = _columns(targets, "targets")
    if array.shape != (steps, n_outputs):
        raise SignalError(
            f"targets must have shape ({steps}, {n_outputs}): one row per input sample, one column per output "
            f"neuron; got {array.shape}"
        )
    if not np.isfinite(array).all():
        raise SignalError("the targets contain NaN or inf")
    return array
