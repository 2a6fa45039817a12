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


# Cephes' rational approximation of tanh for |x| <= 0.625 (relative error below 3e-16), the
# exponential form above it: within 2 ulp of the C library's tanh, at about half its cost.
_P0, _P1, _P2 = -9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3
_Q0, _Q1, _Q2 = 1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3


@njit(cache=True, inline="always")
def tanh(x):  # pragma: no cover - compiled
    """tanh(x) to within 2 ulp of libm's, faster; the transfer function of every neuron."""
    z = abs(x)
    if z > 0.625:
        e = math.exp(-2.0 * z)
        r = (1.0 - e) / (1.0 + e)
        return r if x > 0.0 else -r
    s = x * x
    return x + x * s * (((_P0 * s + _P1) * s + _P2) / (((s + _Q0) * s + _Q1) * s + _Q2))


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
        new[r] = tanh(a)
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
    x, chunks, inp, inp_col, inp_ptr, upd, upd_ptr, row, src, w, bias, decay, outs, out_net, out_col, out_ptr, n_out
):  # pragma: no cover - compiled
    """Outputs of a packed population over the same inputs: (P, T, n_out).

    Networks ``[chunks[k], chunks[k+1])`` run on one thread, stepped together (one block-diagonal
    network), so the processor overlaps their independent dependency chains; each network's
    arithmetic is the same as alone, so results do not depend on the chunking.
    """
    P = inp_ptr.shape[0] - 1
    out = np.empty((P, x.shape[0], n_out))
    prev_all = np.zeros(bias.shape[0])
    next_all = np.zeros(bias.shape[0])
    act = np.zeros(bias.shape[0])
    for k in prange(chunks.shape[0] - 1):
        i0, i1 = inp_ptr[chunks[k]], inp_ptr[chunks[k + 1]]
        u0, u1 = upd_ptr[chunks[k]], upd_ptr[chunks[k + 1]]
        q0, q1 = out_ptr[chunks[k]], out_ptr[chunks[k + 1]]
        prev, nxt = prev_all, next_all  # double buffer: read the previous outputs, write the new ones
        for t in range(x.shape[0]):
            for j in range(i0, i1):
                prev[inp[j]] = x[t, inp_col[j]]
            for r in range(u0, u1):
                i = upd[r]
                a = decay[i] * act[i]
                for s in range(row[r], row[r + 1]):
                    a += w[s] * prev[src[s]]
                a += bias[i]
                act[i] = a
                nxt[i] = tanh(a)
            for q in range(q0, q1):
                out[out_net[q], t, out_col[q]] = nxt[outs[q]]
            prev, nxt = nxt, prev
    return out


@njit(cache=True)
def step_state(x, inp, upd, row, src, w, bias, decay, o, act, new):  # pragma: no cover - compiled
    """One step of one network in place, for simulators driven step by step (x has one row)."""
    _step(x, 0, inp, upd, row, src, w, bias, decay, o, act, new)
