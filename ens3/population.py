"""The ENS³ population, stored densely: every individual's network in the same C neuron slots.

ENS³ networks are small (max_hidden 5 by default), so each individual keeps its network as fixed-size
arrays: slots ``0…k−1`` are the input neurons, ``k…k+m−1`` the output neurons, the remaining slots
hidden neurons that may or may not exist (``alive``). Weights are indexed ``[target, source]``. This
makes copying, mutating and packing a whole population a matter of array operations, and gives the
checkpoint plain rectangular datasets. A slot's index is the neuron's position: exported networks
list their neurons in slot order, so they run exactly as they were evaluated.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, cast

import numpy as np

from ens3.errors import NetworkError
from ens3.jit import njit
from ens3.neuromodule import NeuroModule, Neuron, Role, Synapse


@dataclass(eq=False)
class Population:
    """P individuals in C slots; ``labels`` (C) names the slots, ``n_inputs``/``n_outputs`` fix the layout.

    Per individual: ``ids``, ``parent_ids`` (−1 for the first generation), ``ages`` (generations
    survived), ``offspring`` (copies it makes at the next reproduction), ``raw_fitness`` and
    ``system_fitness`` (NaN until evaluated); per slot ``alive``, ``bias``, ``decay``, ``neuron_fixed``;
    per slot pair ``weights``, ``connected``, ``synapse_fixed``.
    """

    n_inputs: int
    n_outputs: int
    labels: list[str]
    ids: np.ndarray
    parent_ids: np.ndarray
    ages: np.ndarray
    offspring: np.ndarray
    raw_fitness: np.ndarray
    system_fitness: np.ndarray
    alive: np.ndarray
    bias: np.ndarray
    decay: np.ndarray
    neuron_fixed: np.ndarray
    weights: np.ndarray
    connected: np.ndarray
    synapse_fixed: np.ndarray

    def __len__(self) -> int:
        return cast(int, self.ids.shape[0])

    @property
    def capacity(self) -> int:
        return cast(int, self.alive.shape[1])

    def sizes(self) -> tuple[np.ndarray, np.ndarray]:
        """Hidden neurons and synapses per individual, each (P,). In numpy, not the engine's compiled
        ``_sizes``: ``ens3 inspect`` would otherwise spend 0.4 s loading a kernel to count a few slots."""
        first_hidden = self.n_inputs + self.n_outputs
        return (
            self.alive[:, first_hidden:].sum(axis=1, dtype=np.int64),
            self.connected.sum(axis=(1, 2), dtype=np.int64),
        )

    @property
    def n_hidden(self) -> np.ndarray:
        return self.sizes()[0]

    @property
    def n_synapses(self) -> np.ndarray:
        return self.sizes()[1]

    def rows_from(self, start: int) -> Population:
        """Individuals ``start`` … P−1 as views of this population's arrays (no copy)."""
        return Population(self.n_inputs, self.n_outputs, self.labels, *(a[start:] for a in self.arrays()))

    def take(self, index: np.ndarray | Sequence[int]) -> Population:
        """The individuals at ``index`` (copies), in that order."""
        index = np.asarray(index, dtype=np.int64)
        if index.size and (index.min() < -len(self) or index.max() >= len(self)):  # the compiled copy does not check
            raise IndexError(f"individual index out of range for a population of {len(self)}")
        taken = self.blank(index.shape[0])
        _take(index, *self.arrays(), *taken.arrays())
        return taken

    def survivors(self, counts: np.ndarray) -> Population:
        """The individuals with ``counts[i]`` ≥ 1 (copies, in order), each with ``counts[i]`` offspring."""
        counts = np.asarray(counts, dtype=np.int64)
        survivors = self.blank(int(np.count_nonzero(counts >= 1)))
        _survivors(counts, *self.arrays(), *survivors.arrays())
        return survivors

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The per-individual arrays, in :data:`ARRAYS` order (what the compiled operators take)."""
        return (
            self.ids,
            self.parent_ids,
            self.ages,
            self.offspring,
            self.raw_fitness,
            self.system_fitness,
            self.alive,
            self.bias,
            self.decay,
            self.neuron_fixed,
            self.weights,
            self.connected,
            self.synapse_fixed,
        )

    def blank(self, P: int) -> Population:
        """P uninitialised individuals of this layout (for the compiled operators to fill)."""
        e, i, f, b = np.empty, _INT, _FLOAT, _BOOL  # dtype objects: np.empty looks them up faster
        one, two, three = P, (P, self.capacity), (P, self.capacity, self.capacity)
        return Population(
            self.n_inputs,
            self.n_outputs,
            list(self.labels),
            e(one, i),
            e(one, i),
            e(one, i),
            e(one, i),
            e(one, f),
            e(one, f),
            e(two, b),
            e(two, f),
            e(two, f),
            e(two, b),
            e(three, f),
            e(three, b),
            e(three, b),
        )

    def to_module(self, k: int, name: str = "", meta: dict[str, Any] | None = None) -> NeuroModule:
        """Individual k as a neuro-module, neurons in slot order (ids are slot indices); ``meta`` is added to
        its own (id, parent id, age, fitness)."""
        roles = self._roles()
        neurons = tuple(
            Neuron(
                int(c),
                roles[c],
                bias=float(self.bias[k, c]),
                decay=float(self.decay[k, c]),
                label=self.labels[c],
                fixed=bool(self.neuron_fixed[k, c]),
            )
            for c in range(self.capacity)
            if self.alive[k, c]
        )
        synapses = tuple(
            Synapse(int(j), int(i), float(self.weights[k, i, j]), fixed=bool(self.synapse_fixed[k, i, j]))
            for i, j in zip(*np.nonzero(self.connected[k]))
        )
        own: dict[str, int | float] = {
            "id": int(self.ids[k]),
            "parent_id": int(self.parent_ids[k]),
            "age": int(self.ages[k]),
        }
        if np.isfinite(self.raw_fitness[k]):
            own |= {"raw_fitness": float(self.raw_fitness[k]), "system_fitness": float(self.system_fitness[k])}
        return NeuroModule(neurons, synapses, name=name, meta=own | (meta or {}))

    def _roles(self) -> list[Role]:
        k, m = self.n_inputs, self.n_outputs
        return cast(list[Role], ["input"] * k + ["output"] * m + ["hidden"] * (self.capacity - k - m))

    @classmethod
    def from_module(cls, module: NeuroModule, copies: int, max_hidden: int) -> Population:
        """``copies`` individuals carrying ``module``, with room for ``max_hidden`` hidden neurons
        (or as many as the module has, if more). Ids 0…copies−1, parents −1, one offspring each."""
        k, m = module.n_inputs, module.n_outputs
        hidden = module.hidden
        capacity = k + m + max(max_hidden, len(hidden))
        slots = {n.id: c for c, n in enumerate((*module.inputs, *module.outputs, *hidden))}
        labels = [f"I{c + 1}" for c in range(k)] + [f"O{c + 1}" for c in range(m)]
        labels += [f"H{c + 1}" for c in range(capacity - k - m)]
        one = _empty(1, capacity)
        for n in module.neurons:
            c = slots[n.id]
            labels[c] = n.label or labels[c]
            one["alive"][0, c] = True
            one["bias"][0, c], one["decay"][0, c], one["neuron_fixed"][0, c] = n.bias, n.decay, n.fixed
        for s in module.synapses:
            i, j = slots[s.target], slots[s.source]
            one["connected"][0, i, j] = True
            one["weights"][0, i, j], one["synapse_fixed"][0, i, j] = s.weight, s.fixed
        arrays = {name: np.repeat(value, copies, axis=0) for name, value in one.items()}
        arrays |= {
            "ids": np.arange(copies, dtype=np.int64),
            "parent_ids": np.full(copies, -1, dtype=np.int64),
            "offspring": np.ones(copies, dtype=np.int64),
        }
        return cls(k, m, labels, **arrays)

    def with_capacity(self, capacity: int) -> Population:
        """The same individuals with room for more (never fewer) slots."""
        if capacity < self.capacity:
            raise NetworkError(f"cannot shrink the population's capacity from {self.capacity} to {capacity}")
        grown = _empty(len(self), capacity)
        C = self.capacity
        for f in ("ids", "parent_ids", "ages", "offspring", "raw_fitness", "system_fitness"):
            grown[f] = getattr(self, f).copy()
        for f in ("alive", "bias", "decay", "neuron_fixed"):
            grown[f][:, :C] = getattr(self, f)
        for f in ("weights", "connected", "synapse_fixed"):
            grown[f][:, :C, :C] = getattr(self, f)
        hidden = self.n_inputs + self.n_outputs
        labels = list(self.labels) + [f"H{c - hidden + 1}" for c in range(C, capacity)]
        return Population(self.n_inputs, self.n_outputs, labels, **grown)


_INT, _FLOAT, _BOOL = np.dtype(np.int64), np.dtype(np.float64), np.dtype(np.bool_)

#: the per-individual arrays (every field after the layout), in checkpoint order
ARRAYS = tuple(f.name for f in fields(Population))[3:]


def concatenate(parts: Sequence[Population]) -> Population:
    """Individuals of several populations of one layout, in order."""
    first = parts[0]
    return Population(
        first.n_inputs,
        first.n_outputs,
        list(first.labels),
        **{name: np.concatenate([getattr(p, name) for p in parts]) for name in ARRAYS},
    )


@njit(cache=True)
def _copy(src, i, dst, k):  # pragma: no cover - compiled
    """Individual i of the 13 arrays ``src`` into place k of ``dst`` (tuples in :data:`ARRAYS` order)."""
    dst[0][k] = src[0][i]
    dst[1][k] = src[1][i]
    dst[2][k] = src[2][i]
    dst[3][k] = src[3][i]
    dst[4][k] = src[4][i]
    dst[5][k] = src[5][i]
    C = src[6].shape[1]
    for c in range(C):
        dst[6][k, c] = src[6][i, c]
        dst[7][k, c] = src[7][i, c]
        dst[8][k, c] = src[8][i, c]
        dst[9][k, c] = src[9][i, c]
        for d in range(C):
            dst[10][k, c, d] = src[10][i, c, d]
            dst[11][k, c, d] = src[11][i, c, d]
            dst[12][k, c, d] = src[12][i, c, d]


@njit(cache=True)
def _take(index, *arrays):  # pragma: no cover - compiled
    """Copy individual ``index[k]`` of the first 13 arrays to place k of the last 13."""
    src, dst = arrays[:13], arrays[13:]
    for k in range(index.shape[0]):
        _copy(src, index[k], dst, k)


@njit(cache=True)
def _survivors(counts, *arrays):  # pragma: no cover - compiled
    """Individuals with counts ≥ 1 of the first 13 arrays into the last 13, ``counts`` as their offspring."""
    src, dst = arrays[:13], arrays[13:]
    k = 0
    for i in range(counts.shape[0]):
        if counts[i] >= 1:
            _copy(src, i, dst, k)
            dst[3][k] = counts[i]
            k += 1


@njit(cache=True)
def _system_fitness(raw, alive, connected, first_hidden, cost_neuron, cost_synapse):  # pragma: no cover - compiled
    """System fitness raw − cost_neuron · hidden − cost_synapse · synapses (SPEC §3), hidden, synapses."""
    hidden, synapses = _sizes(alive, connected, first_hidden)
    system = np.empty(raw.shape[0])
    for p in range(raw.shape[0]):
        system[p] = raw[p] - cost_neuron * hidden[p] - cost_synapse * synapses[p]
    return system, hidden, synapses


@njit(cache=True)
def _brood(offspring):  # pragma: no cover - compiled
    """(parents, copies, lowest count) of a reproduction by ``offspring``: the individuals with a count
    of at least 1 are the parents, each adding that many copies."""
    parents = copies = 0
    lowest = offspring[0] if offspring.shape[0] else 0
    for n in offspring:
        parents += n >= 1
        copies += max(n, 0)
        lowest = min(lowest, n)
    return parents, copies, lowest


@njit(cache=True)
def _reproduce(first_id, *arrays):  # pragma: no cover - compiled
    """R from the first 13 arrays into the last 13 (see :func:`ens3.variation.breed`): the individuals
    with an offspring count ≥ 1, one generation older and keeping their fitness, then their copies
    (unevaluated). The caller sized the last 13 by :func:`_brood` and refused negative counts."""
    src, dst = arrays[:13], arrays[13:]
    ids, parent_ids, ages, offspring, raw, system = dst[:6]
    n = 0
    for i in range(src[0].shape[0]):
        if src[3][i] >= 1:
            _copy(src, i, dst, n)
            ages[n] += 1
            n += 1
    k = n
    for i in range(src[0].shape[0]):
        for _ in range(src[3][i]):
            _copy(src, i, dst, k)
            parent_ids[k] = src[0][i]
            ids[k] = first_id + k - n
            ages[k] = 0
            raw[k] = system[k] = np.nan
            k += 1
    offspring[:] = 0


@njit(cache=True)
def _sizes(alive, connected, first_hidden):  # pragma: no cover - compiled
    P, C = alive.shape
    hidden = np.zeros(P, dtype=np.int64)
    synapses = np.zeros(P, dtype=np.int64)
    for p in range(P):
        for c in range(first_hidden, C):
            hidden[p] += alive[p, c]
        for i in range(C):
            for j in range(C):
                synapses[p] += connected[p, i, j]
    return hidden, synapses


def _empty(P: int, C: int) -> dict[str, np.ndarray]:
    return {
        "ids": np.zeros(P, dtype=np.int64),
        "parent_ids": np.full(P, -1, dtype=np.int64),
        "ages": np.zeros(P, dtype=np.int64),
        "offspring": np.zeros(P, dtype=np.int64),
        "raw_fitness": np.full(P, np.nan),
        "system_fitness": np.full(P, np.nan),
        "alive": np.zeros((P, C), dtype=bool),
        "bias": np.zeros((P, C)),
        "decay": np.zeros((P, C)),
        "neuron_fixed": np.zeros((P, C), dtype=bool),
        "weights": np.zeros((P, C, C)),
        "connected": np.zeros((P, C, C), dtype=bool),
        "synapse_fixed": np.zeros((P, C, C), dtype=bool),
    }
