"""ENS³'s selection operator S (SPEC §3): expected offspring by ISEE's formula, Poisson counts, elitism.

:func:`select` is S on arrays of fitness. :func:`select_generation` is what the run loop calls once an
evaluated generation's raw fitness is known: the cost penalty, S and the survivors in four compiled
calls and one Poisson draw, since every Python operation between two evaluations counts (issue 3: the
rest of a generation must cost ≤ 5 % of it). Compiled functions here call compiled functions of this
file only: numba caches a function per source file, and would not notice a change in another file's
function compiled into one of these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ens3.population import Population, _system_fitness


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


def ranking(system_fitness: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Indices from best to worst system fitness; ties go to the older individual (lower id)."""
    return np.lexsort((ids, -system_fitness))


def average_ranks(values: np.ndarray) -> np.ndarray:
    """Rank 0 for the best value, ties sharing the mean of their ranks."""
    from scipy.stats import rankdata

    return rankdata(-np.asarray(values, dtype=np.float64), method="average") - 1.0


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
    scale). Everyone with n_i ≥ 1 becomes a parent of the next generation.
    """
    values = -average_ranks(system_fitness) if mode == "rank" else system_fitness
    counts = rng.poisson(expected_offspring(np.asarray(values, dtype=np.float64), target_size, pressure))
    best = _keep_best(counts, system_fitness, ids, keep_best)
    return counts, best


@dataclass(frozen=True, eq=False)
class Selection:
    """What S made of an evaluated generation: the next ``parents`` (everyone with n_i ≥ 1, n_i as their
    offspring), the index of the ``best``, everyone's ``hidden`` neurons and ``synapses``, and
    ``centers``: mean and median of the system fitness, then of the raw fitness (the history row's)."""

    parents: Population
    best: int
    hidden: np.ndarray
    synapses: np.ndarray
    centers: tuple[float, float, float, float]


def select_generation(everyone: Population, raw: np.ndarray, params, rng: np.random.Generator) -> Selection:
    """Cost-penalise and select a generation whose raw fitness is ``raw`` (SPEC §3, E's end and S).

    Sets everyone's raw and system fitness (raw − ``cost_neuron`` · hidden − ``cost_synapse`` ·
    synapses); the counts are :func:`select`'s, drawn from ``rng`` in the same order.
    """
    p = params
    raw = np.asarray(raw, dtype=np.float64)
    system, hidden, synapses = _system_fitness(raw, everyone.alive, everyone.connected,
                                               everyone.n_inputs + everyone.n_outputs, float(p.cost_neuron),
                                               float(p.cost_synapse))  # fmt: skip
    values = -average_ranks(system) if p.selection == "rank" else system
    counts = rng.poisson(expected_offspring(values, p.population, float(p.selection_pressure)))
    best, n_parents, *centers = _elect(counts, system, raw, everyone.ids, p.keep_best)
    everyone.raw_fitness, everyone.system_fitness = raw, system
    return Selection(everyone.survivors(counts, n_parents), best, hidden, synapses, tuple(centers))


@njit(cache=True)
def _elect(counts, system, raw, ids, keep_best):  # pragma: no cover - compiled
    """Elitism on ``counts``; the best, how many become parents, and the centers of :class:`Selection`."""
    best = _keep_best(counts, system, ids, keep_best)
    parents = 0
    for n in counts:
        parents += n >= 1
    return best, parents, system.mean(), np.median(system), raw.mean(), np.median(raw)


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
