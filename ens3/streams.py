"""The run's random streams inside compiled code: SplitMix64 sequences and the variates drawn from them.

A stream is a 1-element uint64 array (its state), seeded by :func:`stream_seed` from a 64-bit key and a
number: variation gives every offspring the stream of (run key, its id), selection every generation the stream
of one draw from the run's numpy Generator. A stream costs nanoseconds to make, where a numpy Generator costs
≈ 20 µs, and what it draws depends on nothing but its seed (not on threads, workers or other individuals).
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from ens3.jit import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
#: Poisson variates are drawn in parts of at most this mean (exp(−30) is far from underflow)
_POISSON_PART = 30.0


def run_key(seed: int) -> np.uint64:
    """The run's 64-bit key for the mutation streams, derived from its seed by numpy's SeedSequence."""
    return cast(np.uint64, np.random.SeedSequence(seed).generate_state(1, np.uint64)[0])


@njit(cache=True, inline="always")
def mix(z):  # pragma: no cover - compiled
    """SplitMix64's finaliser: a bijection of 64-bit words that scrambles every bit."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True, inline="always")
def stream_seed(key, number):  # pragma: no cover - compiled
    """The seed of stream ``number`` of the key ``key`` (independent streams for different numbers)."""
    return mix(key ^ mix(np.uint64(number) + _GOLDEN))


@njit(cache=True, inline="always")
def uniform(state):  # pragma: no cover - compiled
    """The next double in [0, 1) from the stream ``state``."""
    state[0] += _GOLDEN
    return float(mix(state[0]) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always")
def normal(state):  # pragma: no cover - compiled
    """A standard normal variate (Box–Muller, one of the pair)."""
    u = 1.0 - uniform(state)  # (0, 1]
    return math.sqrt(-2.0 * math.log(u)) * math.cos(2.0 * math.pi * uniform(state))


@njit(cache=True, inline="always")
def poisson(lam, state):  # pragma: no cover - compiled
    """A Poisson variate of mean ``lam`` ≥ 0: Knuth's product of uniforms, for a large mean as a sum of
    variates of means ≤ 30 (a sum of independent Poisson variates is Poisson with the summed mean)."""
    n = 0
    while lam > 0.0:
        part = min(lam, _POISSON_PART)
        lam -= part
        limit = math.exp(-part)
        product = uniform(state)
        while product > limit:
            n += 1
            product *= uniform(state)
    return n
