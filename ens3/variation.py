"""ENS³'s variation operator V (SPEC §3), applied to offspring in the dense population store.

Order (ISEE's): weight change, bias change, decay change, insert synapses, insert neurons, delete
synapses, delete neurons, clean up. Fixed neurons and synapses (ISEE's STATIC) are never changed or
deleted, and no synapse is inserted at or deleted from a fixed neuron. Where SPEC §3 leaves a detail open,
ISEE's ``EvoObject`` decides it (docs/engine.md). Parents are never passed in here.

Randomness: each offspring draws from its own stream, seeded by the run's key and the offspring's
id (SplitMix64, the way SeedSequence children are independent of one another), so a network's
mutations do not depend on which other networks exist, on their order or on the number of workers.
The whole offspring batch is mutated in one numba call; :func:`breed` makes it (R) and mutates it.

With ``symmetric`` (an extension, after NERD's symmetry constraint) every mutated network is then made
left–right symmetric (:func:`mirror_slots`): each neuron and synapse of the first side is copied onto its
mirror image, so a mutation counts on the first side only and its mirror follows.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from ens3.errors import ParameterError
from ens3.jit import njit
from ens3.params import Params
from ens3.population import Population, _brood, _reproduce
from ens3.streams import normal, stream_seed, uniform


@njit(cache=True, inline="always")
def _perturb(value, sigma, limit, state):  # pragma: no cover - compiled
    """value + δ, δ ~ N(0, σ); where |value + δ| would reach the limit, move toward zero by |δ| instead."""
    delta = sigma * normal(state)
    new = value + delta
    if abs(new) >= limit:
        new = value - math.copysign(abs(delta), value) if value != 0.0 else value
    return min(max(new, -limit), limit)


@njit(cache=True, inline="always")
def _perturb_decay(value, sigma, state):  # pragma: no cover - compiled
    """κ + δ kept in [0, 1]: a step that would leave the interval is taken the other way."""
    delta = sigma * normal(state)
    new = value + delta
    if new < 0.0 or new > 1.0:
        new = value - delta
    return min(max(new, 0.0), 1.0)


@njit(cache=True, inline="always")
def _only_self(i, alive, connected):  # pragma: no cover - compiled
    """True when neuron slot i has no synapse except perhaps a self-connection."""
    for j in range(alive.shape[0]):
        if j != i and (connected[i, j] or connected[j, i]):
            return False
    return True


@njit(cache=True, inline="always")
def _has_fixed_synapse(i, connected, synapse_fixed):  # pragma: no cover - compiled
    for j in range(connected.shape[0]):
        if (connected[i, j] and synapse_fixed[i, j]) or (connected[j, i] and synapse_fixed[j, i]):
            return True
    return False


@njit(cache=True, inline="always")
def _remove_neuron(i, alive, bias, decay, weights, connected):  # pragma: no cover - compiled
    alive[i] = False
    bias[i] = 0.0
    decay[i] = 0.0
    for j in range(alive.shape[0]):
        connected[i, j] = connected[j, i] = False
        weights[i, j] = weights[j, i] = 0.0


@njit(cache=True, inline="always")
def _mutate_one(alive, bias, decay, nfix, weights, connected, sfix, n_in, n_out, rates, state):  # pragma: no cover
    (p_w, s_w, lim_w, p_b, s_b, lim_b, decay_on, p_d, s_d, p_is, p_in, connectivity, max_hidden, p_ds, p_dn) = rates
    C = alive.shape[0]
    first_hidden = n_in + n_out
    # 1 weight change
    for i in range(C):
        for j in range(C):
            if connected[i, j] and not sfix[i, j] and uniform(state) < p_w:
                weights[i, j] = _perturb(weights[i, j], s_w, lim_w, state)
    # 2 bias change, 3 decay change: computing, non-fixed neurons
    for i in range(n_in, C):
        if alive[i] and not nfix[i] and uniform(state) < p_b:
            bias[i] = _perturb(bias[i], s_b, lim_b, state)
    if decay_on > 0.0:
        for i in range(n_in, C):
            if alive[i] and not nfix[i] and uniform(state) < p_d:
                decay[i] = _perturb_decay(decay[i], s_d, state)
    # 4 insert synapses: every absent ordered pair, target not an input, neither end fixed
    for i in range(n_in, C):
        if alive[i] and not nfix[i]:
            for j in range(C):
                if alive[j] and not nfix[j] and not connected[i, j] and uniform(state) < p_is:
                    connected[i, j] = True
                    weights[i, j] = s_w * normal(state)
    # 5 insert neurons: one trial per existing neuron while fewer than max_hidden; a new neuron is wired from and
    # to the neurons that existed before this step only (ISEE's insNeu): no self-connection, no other new neuron
    existed = alive.copy()
    existing = 0
    hidden = 0
    for i in range(C):
        if alive[i]:
            existing += 1
            if i >= first_hidden:
                hidden += 1
    for _ in range(existing):
        if uniform(state) >= p_in or hidden >= max_hidden:
            continue
        h = -1
        for i in range(first_hidden, C):
            if not alive[i]:
                h = i
                break
        if h < 0:
            break
        alive[h] = True
        for j in range(C):  # from each existing neuron
            if existed[j] and not nfix[j] and uniform(state) < connectivity:
                connected[h, j] = True
                weights[h, j] = s_w * normal(state)
        for i in range(n_in, C):  # to each existing non-input neuron
            if existed[i] and not nfix[i] and uniform(state) < connectivity:
                connected[i, h] = True
                weights[i, h] = s_w * normal(state)
        if _only_self(h, alive, connected):
            _remove_neuron(h, alive, bias, decay, weights, connected)
        else:
            hidden += 1
    # 6 delete synapses: non-fixed ones between non-fixed neurons (ISEE's delSyn), as synapses are inserted
    for i in range(C):
        for j in range(C):
            # (the draw before the neurons' flags: where nothing is deleted, the stream is as it was before them)
            if connected[i, j] and not sfix[i, j] and uniform(state) < p_ds and not nfix[i] and not nfix[j]:
                connected[i, j] = False
                weights[i, j] = 0.0
    # 7 delete neurons: non-fixed hidden neurons (with no fixed synapse)
    for i in range(first_hidden, C):
        if alive[i] and not nfix[i] and uniform(state) < p_dn and not _has_fixed_synapse(i, connected, sfix):
            _remove_neuron(i, alive, bias, decay, weights, connected)
    # 8 clean up: hidden neurons left with no synapse but self-connections
    for i in range(first_hidden, C):
        if alive[i] and not nfix[i] and _only_self(i, alive, connected) and not _has_fixed_synapse(i, connected, sfix):
            _remove_neuron(i, alive, bias, decay, weights, connected)


@njit(cache=True, inline="always")
def _mirror_one(alive, bias, decay, nfix, weights, connected, sfix, mirror):  # pragma: no cover - compiled
    """Copy every slot and slot pair of the first side onto its mirror image: the first side of a pair is the
    lower slot, of a synapse pair the one lower in (target, source) order. A synapse between the two sides
    (O1 ← H2) may then lead from or to a neuron the mirror removed; it goes with it."""
    C = alive.shape[0]
    for c in range(C):
        d = mirror[c]
        if d < c:
            alive[c], bias[c], decay[c], nfix[c] = alive[d], bias[d], decay[d], nfix[d]
    for i in range(C):
        for j in range(C):
            a, b = mirror[i], mirror[j]
            if a < i or (a == i and b < j):
                connected[i, j], weights[i, j], sfix[i, j] = connected[a, b], weights[a, b], sfix[a, b]
    for c in range(C):
        if not alive[c]:
            _remove_neuron(c, alive, bias, decay, weights, connected)


@njit(cache=True)
def _mutate_all(
    alive, bias, decay, nfix, weights, connected, sfix, n_in, n_out, rates, key, ids, mirror
):  # pragma: no cover - compiled
    # one thread: mutating ~50 small networks takes microseconds, less than waking a thread pool
    state = np.empty(1, dtype=np.uint64)
    for p in range(alive.shape[0]):
        state[0] = stream_seed(key, ids[p])
        _mutate_one(alive[p], bias[p], decay[p], nfix[p], weights[p], connected[p], sfix[p], n_in, n_out, rates, state)
        if mirror.shape[0]:
            _mirror_one(alive[p], bias[p], decay[p], nfix[p], weights[p], connected[p], sfix[p], mirror)


@njit(cache=True)
def _mirror_all(alive, bias, decay, nfix, weights, connected, sfix, mirror):  # pragma: no cover - compiled
    for p in range(alive.shape[0]):
        _mirror_one(alive[p], bias[p], decay[p], nfix[p], weights[p], connected[p], sfix[p], mirror)


@njit(cache=True)
def _breed(first_id, n_parents, n_in, n_out, rates, key, mirror, *arrays):  # pragma: no cover - compiled
    """R into the last 13 arrays from the first 13, then V on the copies (after the ``n_parents`` parents)."""
    _reproduce(first_id, *arrays)
    n = n_parents
    ids, alive, bias, decay, nfix, weights, connected, sfix = arrays[13], *arrays[19:]
    _mutate_all(
        alive[n:],
        bias[n:],
        decay[n:],
        nfix[n:],
        weights[n:],
        connected[n:],
        sfix[n:],
        n_in,
        n_out,
        rates,
        key,
        ids[n:],
        mirror,
    )


def mutate(offspring: Population, params: Params, key: np.uint64) -> None:
    """Apply V to every individual of ``offspring`` in place (their ids seed their streams)."""
    o = offspring
    _mutate_all(
        o.alive,
        o.bias,
        o.decay,
        o.neuron_fixed,
        o.weights,
        o.connected,
        o.synapse_fixed,
        o.n_inputs,
        o.n_outputs,
        _rates(params),
        np.uint64(key),
        o.ids,
        _mirror(o, params),
    )


def symmetrize(population: Population) -> None:
    """Make every network of ``population`` left–right symmetric in place (:func:`mirror_slots`); refused
    as :func:`check_mirrorable` refuses, with nothing changed."""
    check_mirrorable(population)
    o = population
    _mirror_all(
        o.alive,
        o.bias,
        o.decay,
        o.neuron_fixed,
        o.weights,
        o.connected,
        o.synapse_fixed,
        mirror_slots(o.n_inputs, o.n_outputs, o.labels),
    )


def check_mirrorable(population: Population) -> None:
    """Refuse (:class:`ParameterError`) networks whose fixed neurons or synapses are not mirror images of one
    another, fixed alike with the same values: mirroring would change a fixed part."""
    o = population
    m = mirror_slots(o.n_inputs, o.n_outputs, o.labels)
    for name, fixed, values, mirrored in (
        ("neuron", o.neuron_fixed, (o.alive, o.bias, o.decay), (slice(None), m)),
        ("synapse", o.synapse_fixed, (o.connected, o.weights), (slice(None), m[:, None], m[None, :])),
    ):
        differ = fixed != fixed[mirrored]
        for v in values:
            differ |= fixed & (v != v[mirrored])
        if differ.any():
            where = np.argwhere(differ)[0][1:]
            raise ParameterError(
                f"symmetric = true would change the fixed {name} {' ← '.join(o.labels[i] for i in where)}: its "
                f"mirror image {' ← '.join(o.labels[m[i]] for i in where)} is not fixed alike; make the fixed "
                "parts of the network mirror images of one another, or set symmetric = false"
            )


def mirror_slots(n_inputs: int, n_outputs: int, labels: Sequence[str]) -> np.ndarray:
    """Each slot's mirror image: the inputs in reverse order (I1 ↔ Ik, I2 ↔ Ik−1 …), the outputs likewise;
    hidden neurons named for their side, as the book names them (H1R ↔ H1L, O1R ↔ O1L: a label ending in R
    whose twin ending in L is hidden too), with each other; the other hidden slots in consecutive pairs (H1 ↔ H2,
    H3 ↔ H4 …, so that growing the capacity keeps them). The middle input or output of an odd number, and an odd
    last hidden slot, mirror themselves."""
    return _mirror_slots(n_inputs, n_outputs, tuple(labels))


@functools.lru_cache(maxsize=16)
def _mirror_slots(n_inputs: int, n_outputs: int, labels: tuple[str, ...]) -> np.ndarray:
    first_hidden = n_inputs + n_outputs
    hidden = range(first_hidden, len(labels))
    named = {labels[c]: c for c in hidden}
    twins = {
        c: named[labels[c][:-1] + "L"] for c in hidden if labels[c].endswith("R") and labels[c][:-1] + "L" in named
    }
    rest = [c for c in hidden if c not in twins and c not in twins.values()]
    pairs = [*twins.items(), *zip(rest[::2], rest[1::2])]
    slots = np.concatenate(
        [np.arange(n_inputs)[::-1], n_inputs + np.arange(n_outputs)[::-1], np.arange(first_hidden, len(labels))]
    )
    for a, b in pairs:
        slots[a], slots[b] = b, a
    slots.setflags(write=False)  # cached and shared
    return slots


_NO_MIRROR = np.empty(0, dtype=np.int64)
_NO_MIRROR.setflags(write=False)  # read-only like mirror_slots' arrays: numba compiles one version for both


def _mirror(population: Population, params: Params) -> np.ndarray:
    """The mirror :func:`_mutate_all` applies: none, or the slots' mirror images when ``params.symmetric``."""
    if not params.symmetric:
        return _NO_MIRROR
    return mirror_slots(population.n_inputs, population.n_outputs, population.labels)


def breed(source: Population, params: Params, key: np.uint64, first_id: int) -> Population:
    """R then V (SPEC §3) by ``source.offspring``: the parents — the individuals with a count of at least
    1, in order — one generation older and keeping their fitness, followed by their copies — ``offspring[i]``
    of individual i, in order — with new ids from ``first_id`` on, their parent's id and age 0, unevaluated
    (fitness NaN) and mutated by :func:`mutate`'s rules. Nobody has offspring yet."""
    n_parents, n_copies, lowest = _brood(source.offspring)
    if lowest < 0:
        raise ValueError(f"offspring counts must not be negative: {lowest}")
    everyone = source.blank(n_parents + n_copies)
    _breed(
        first_id,
        n_parents,
        source.n_inputs,
        source.n_outputs,
        _rates(params),
        np.uint64(key),
        _mirror(source, params),
        *source.arrays(),
        *everyone.arrays(),
    )
    return everyone


@functools.lru_cache(maxsize=16)
def _rates(params: Params) -> tuple[float, ...]:
    """The parameters of V as the tuple ``_mutate_one`` unpacks (made once per parameter set)."""
    return tuple(
        float(r)
        for r in (
            params.p_weight,
            params.sigma_weight,
            params.limit_weight,
            params.p_bias,
            params.sigma_bias,
            params.limit_bias,
            1.0 if params.decay else 0.0,
            params.p_decay,
            params.sigma_decay,
            params.p_insert_synapse,
            params.p_insert_neuron,
            params.connectivity,
            float(params.max_hidden),
            params.p_delete_synapse,
            params.p_delete_neuron,
        )
    )
