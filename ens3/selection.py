"""ENS³'s selection operator S (SPEC §3): expected offspring by ISEE's formula, Poisson counts, elitism.

:func:`select` is S on arrays of fitness. :func:`select_generation` is what the run loop calls once an
evaluated generation's raw fitness is known: the cost penalty, S (the counts written into the generation's
``offspring``) and the centers of the history row in one compiled call, since every Python operation between two
evaluations counts (issue 3: the rest of a generation must cost ≤ 5 % of it).

The Poisson counts of a generation come from one stream (:mod:`ens3.streams`) seeded by one draw from the
run's numpy Generator: the Generator stays the run's source of randomness (its state is in the checkpoint),
and the counts cost no call into numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ens3.jit import njit
from ens3.params import Params
from ens3.population import Population, _system_fitness
from ens3.streams import poisson


@njit(cache=True)
def expected_offspring(values: np.ndarray, target_size: int, pressure: float) -> np.ndarray:  # pragma: no cover
    """λ_i = N · exp(−γ (P_max − P_i)/σ) / Σ_j exp(−γ (P_max − P_j)/σ), σ the sample standard deviation.

    When σ is 0 (or undefined, one individual) every λ_i is N/n.
    """
    n = values.shape[0]
    sigma = np.std(values) * np.sqrt(n / (n - 1)) if n > 1 else 0.0
    if not sigma > 0.0 or not np.isfinite(sigma):
        return np.full(n, target_size / n)
    weights = np.exp(-pressure * (values.max() - values) / sigma)
    return target_size * weights / weights.sum()


@njit(cache=True)
def average_ranks(values: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Rank 0 for the best (largest) value, ties sharing the mean of their ranks; all NaN if any value is NaN."""
    n = values.shape[0]
    if np.isnan(values).any():
        return np.full(n, np.nan)
    order = np.argsort(-values, kind="mergesort")
    ranks = np.empty(n)
    first = 0
    while first < n:
        last = first
        while last + 1 < n and values[order[last + 1]] == values[order[first]]:
            last += 1
        for k in range(first, last + 1):
            ranks[order[k]] = 0.5 * (first + last)
        first = last + 1
    return ranks


def ranking(system_fitness: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Indices from best to worst system fitness; ties go to the older individual (lower id)."""
    return np.lexsort((ids, -system_fitness))


def select(
    system_fitness: np.ndarray,
    ids: np.ndarray,
    *,
    target_size: int,
    pressure: float,
    keep_best: int,
    mode: str,
    rng: np.random.Generator,
) -> tuple[np.ndarray, int]:
    """S over parents ∪ offspring: the offspring counts n_i ~ Poisson(λ_i), the ``keep_best`` best given
    at least one, and the index of the best individual (first in :func:`ranking`).

    ``mode`` "poisson" applies the formula to system fitness, "rank" to −rank (invariant to fitness
    scale). Everyone with n_i ≥ 1 becomes a parent of the next generation. One draw from ``rng`` seeds
    the counts' stream.
    """
    system_fitness = np.asarray(system_fitness, dtype=np.float64)
    counts = np.empty(system_fitness.shape[0], dtype=np.int64)
    best = _select(
        system_fitness,
        np.asarray(ids, dtype=np.int64),
        mode == "rank",
        target_size,
        float(pressure),
        keep_best,
        _seed(rng),
        counts,
    )
    return counts, best


@dataclass(frozen=True, eq=False)
class Selection:
    """What S made of an evaluated generation: the index of the ``best``, how many individuals become
    ``parents`` (n_i ≥ 1), everyone's ``hidden`` neurons and ``synapses``, and ``centers``: mean and median
    of the system fitness, then of the raw fitness (the history row's)."""

    best: int
    parents: int
    hidden: np.ndarray
    synapses: np.ndarray
    centers: tuple[float, float, float, float]


def select_generation(everyone: Population, raw: np.ndarray, params: Params, rng: np.random.Generator) -> Selection:
    """Cost-penalise and select a generation whose raw fitness is ``raw`` (SPEC §3, E's end and S), in place.

    Sets everyone's raw and system fitness (raw − ``cost_neuron`` · hidden − ``cost_synapse`` ·
    synapses) and offspring counts n_i, which are what :func:`select` draws from ``rng`` in the same state:
    ``everyone`` is then what :func:`ens3.variation.breed` makes the next generation of, and
    ``everyone.survivors(everyone.offspring)`` the parents it keeps.
    """
    p = params
    raw = np.asarray(raw, dtype=np.float64)
    system, hidden, synapses, best, n_parents, *centers = _penalise_and_select(
        raw,
        everyone.alive,
        everyone.connected,
        everyone.ids,
        everyone.n_inputs + everyone.n_outputs,
        float(p.cost_neuron),
        float(p.cost_synapse),
        p.selection == "rank",
        p.population,
        float(p.selection_pressure),
        p.keep_best,
        _seed(rng),
        everyone.offspring,
    )
    everyone.raw_fitness, everyone.system_fitness = raw, system
    return Selection(best, n_parents, hidden, synapses, tuple(centers))


def _seed(rng: np.random.Generator) -> np.uint64:
    """One draw from the run's Generator: the seed of a generation's Poisson counts."""
    return np.uint64(rng.bit_generator.random_raw())


@njit(cache=True)
def _penalise_and_select(
    raw,
    alive,
    connected,
    ids,
    first_hidden,
    cost_neuron,
    cost_synapse,
    rank,
    target_size,
    pressure,
    keep_best,
    seed,
    counts,
):  # pragma: no cover - compiled
    """System fitness, sizes, :func:`_select` into ``counts``, how many become parents, and the centers."""
    system, hidden, synapses = _system_fitness(raw, alive, connected, first_hidden, cost_neuron, cost_synapse)
    best = _select(system, ids, rank, target_size, pressure, keep_best, seed, counts)
    parents = 0
    for n in counts:
        parents += n >= 1
    return system, hidden, synapses, best, parents, system.mean(), np.median(system), raw.mean(), np.median(raw)


@njit(cache=True)
def _select(system, ids, rank, target_size, pressure, keep_best, seed, counts):  # pragma: no cover - compiled
    """S into ``counts``: λ of the system fitness (or of −rank), Poisson counts from the stream of ``seed``,
    elitism; returns the index of the best."""
    values = -average_ranks(system) if rank else system
    state = np.full(1, seed, dtype=np.uint64)
    for i, lam in enumerate(expected_offspring(values, target_size, pressure)):
        counts[i] = poisson(lam, state)
    return _keep_best(counts, system, ids, keep_best)


@njit(cache=True)
def _keep_best(counts, system_fitness, ids, keep_best):  # pragma: no cover - compiled
    """Give the ``keep_best`` first of :func:`ranking` at least one offspring; return the first.

    A partial selection (``keep_best`` passes over the population) instead of a sort: ``keep_best``
    is small, and this runs every generation."""
    n = counts.shape[0]
    chosen = np.zeros(n, dtype=np.bool_)
    best = -1
    for r in range(max(min(keep_best, n), 1)):
        k = -1
        for i in range(n):
            if not chosen[i] and (k < 0 or _ranks_before(system_fitness[i], ids[i], system_fitness[k], ids[k])):
                k = i
        chosen[k] = True
        if r < keep_best:
            counts[k] = max(counts[k], 1)
        if r == 0:
            best = k
    return best


@njit(cache=True, inline="always")
def _ranks_before(fa, ia, fb, ib):  # pragma: no cover - compiled
    """Whether (fitness fa, id ia) comes before (fb, ib) in :func:`ranking`: higher fitness first, NaN
    after every number, ties (two NaN too) to the lower id — the order ``np.lexsort`` gives."""
    if fa > fb:
        return True
    if fa < fb:
        return False
    if fa == fb or (fa != fa and fb != fb):
        return ia < ib
    return fb != fb
