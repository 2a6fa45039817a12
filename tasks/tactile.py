"""The tactile task of the book (§5.1.2, Fig. 5.15–5.18): telling touch from sound on one whisker microphone."""

from __future__ import annotations

import numpy as np

from datareader import SignalBuffer, mix, synth
from ens3.neuromodule import empty
from tasks.buffer_task import BufferTask
from tasks.summaries import SUMMARIES


def whisker_signal(seed: int = 800, rate_hz: float = 48000.0, seconds: float = 25000 / 48000) -> SignalBuffer:
    """A stand-in for Fig. 5.16a: whisker bursts (resonances near 1400 and 5200 Hz) mixed with a 100 Hz
    tone of varying amplitude, 48 kHz, N = 25 000 samples; target +1 while the whisker touches, −1 otherwise."""
    touch = synth.whisker_bursts(seconds, rate_hz, seed=seed, touches_per_s=6.0)
    tone = synth.vary_amplitude(synth.tone(100.0, seconds, rate_hz), seed=seed + 1, low=0.2, high=0.8, segment_s=0.06)
    signal = mix(touch, tone, gains=(0.6, 0.5))
    target = np.where(touch.labels["touch"], 1.0, -1.0)
    return SignalBuffer(
        signal.inputs,
        target,
        rate_hz=rate_hz,
        labels={"touch": touch.labels["touch"]},
        description=f"{signal.description}; target: +1 while touching",
    )


def tactile() -> BufferTask:
    """Evolve the tactile signal processing network from the empty network (fitness 5.4)."""
    return BufferTask(
        name="tactile",
        summary=SUMMARIES["tactile"],
        buffer=whisker_signal(),
        fitness="tactile",
        start=empty(1, 1, name="tactile"),
        # as for auditory-lowpass, denser, wider synapse insertion from the empty network: F = 0.6 (the book's, to three
        # digits) after 800 generations in 17 of seeds 1–18, against 7 with ENS³'s 0.1 and 1.0 (docs/engine.md)
        defaults={"cost_neuron": 0.002, "cost_synapse": 0.001, "p_insert_synapse": 0.5, "sigma_weight": 2.5},
    )
