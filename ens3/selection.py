"""ENS³'s selection operator S (SPEC §3): expected offspring by ISEE's formula, Poisson counts, elitism."""

from __future__ import annotations

import numpy as np
from numba import njit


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


def offspring_counts(
    system_fitness: np.ndarray,
    ids: np.ndarray,
    *,
    target_size: int,
    pressure: float,
    keep_best: int,
    mode: str,
    rng: np.random.Generator,
) -> np.ndarray:
    """n_i ~ Poisson(λ_i) over parents ∪ offspring; the ``keep_best`` best get at least one.

    ``mode`` "poisson" applies the formula to system fitness, "rank" to −rank (invariant to fitness
    scale). Everyone with n_i ≥ 1 becomes a parent of the next generation.
    """
    values = -average_ranks(system_fitness) if mode == "rank" else system_fitness
    counts = rng.poisson(expected_offspring(np.asarray(values, dtype=np.float64), target_size, pressure))
    elite = ranking(system_fitness, ids)[:keep_best]
    counts[elite] = np.maximum(counts[elite], 1)
    return counts
