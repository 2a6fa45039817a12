"""The hot path: numba kernels that step compiled networks over time (SPEC §2).

A compiled network is plain arrays (see :mod:`hinton.compiled`): ``inp`` (positions of the input
neurons), ``upd`` (positions of the neurons that compute), ``row`` (CSR offsets, one row per
computing neuron into ``src``/``w``, sources in ascending position), ``bias``, ``decay``.

Timing (normative): at step t the input samples x(t) are written into the input neurons; every
other neuron computes a(t) = κ·a(t−1) + Σ w·o(t−1) + b from the previous outputs of non-input
neurons and the current inputs; all outputs change at once. All state starts at 0. The sum is
taken in that order (decay term, synapses by ascending source position, bias) so that results
are reproducible to the last bit.

Every kernel is ``cache=True``: compiled once per machine, then loaded from disk.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _step(x, t, inp, upd, row, src, w, bias, decay, o, act, new):  # pragma: no cover - compiled
    """Advance the state (o, act) of one network by one step with input row ``x[t]``."""
    for j in range(inp.shape[0]):
        o[inp[j]] = x[t, j]
    for r in range(upd.shape[0]):
        i = upd[r]
        a = decay[i] * act[i]
        for s in range(row[r], row[r + 1]):
            a += w[s] * o[src[s]]
        a += bias[i]
        act[i] = a
        new[r] = math.tanh(a)
    for r in range(upd.shape[0]):
        o[upd[r]] = new[r]


@njit(cache=True)
def _run(x, inp, upd, row, src, w, bias, decay, rec, out):  # pragma: no cover - compiled
    """Run one network from rest over all of ``x``; ``out[t, c]`` = output of neuron ``rec[c]``."""
    n = bias.shape[0]
    o = np.zeros(n)
    act = np.zeros(n)
    new = np.zeros(upd.shape[0])
    for t in range(x.shape[0]):
        _step(x, t, inp, upd, row, src, w, bias, decay, o, act, new)
        for c in range(rec.shape[0]):
            out[t, c] = o[rec[c]]


@njit(cache=True)
def run_traces(x, inp, upd, row, src, w, bias, decay):  # pragma: no cover - compiled
    """Every neuron's output at every step: (T, n_neurons)."""
    n = bias.shape[0]
    out = np.empty((x.shape[0], n))
    _run(x, inp, upd, row, src, w, bias, decay, np.arange(n), out)
    return out


@njit(cache=True, parallel=True)
def run_population(
    x, n_ptr, inp_ptr, inp, out_ptr, outs, upd_ptr, upd, row_ptr, row, syn_ptr, src, w, bias, decay, n_out
):  # pragma: no cover - compiled
    """Output neurons of P packed networks over the same inputs: (P, T, n_out), one thread per network.

    Network p owns slices ``[*_ptr[p], *_ptr[p+1])`` of each packed array; positions inside a
    slice are local to the network, and ``row`` offsets are local to its synapse slice.
    """
    P = n_ptr.shape[0] - 1
    out = np.empty((P, x.shape[0], n_out))
    for p in prange(P):
        _run(
            x,
            inp[inp_ptr[p] : inp_ptr[p + 1]],
            upd[upd_ptr[p] : upd_ptr[p + 1]],
            row[row_ptr[p] : row_ptr[p + 1]],
            src[syn_ptr[p] : syn_ptr[p + 1]],
            w[syn_ptr[p] : syn_ptr[p + 1]],
            bias[n_ptr[p] : n_ptr[p + 1]],
            decay[n_ptr[p] : n_ptr[p + 1]],
            outs[out_ptr[p] : out_ptr[p + 1]],
            out[p],
        )
    return out


@njit(cache=True)
def step_state(x, inp, upd, row, src, w, bias, decay, o, act, new):  # pragma: no cover - compiled
    """One step of one network in place, for simulators driven step by step (x has one row)."""
    _step(x, 0, inp, upd, row, src, w, bias, decay, o, act, new)
