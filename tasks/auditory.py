"""Auditory tasks of the book (§5.1.1): evolving low-pass filters for sound."""

from __future__ import annotations

import numpy as np

from datareader import SignalBuffer, synth
from ens3.neuromodule import empty
from tasks.buffer_task import BufferTask

#: frequencies of the auditory-lowpass signal's segments, in order: the book's 100 and 1000 Hz
#: (Fig. 5.1a) and frequencies between them (Fig. 5.3a)
LOWPASS_FREQUENCIES_HZ = (100.0, 1000.0, 200.0, 600.0, 150.0, 800.0, 250.0, 400.0)
#: frequencies up to this pass (the simple auditory network's cutoff is about 300 Hz at 48 kHz)
LOWPASS_CUTOFF_HZ = 300.0


def lowpass_signal(rate_hz: float = 48000.0, segment_s: float = 0.025) -> SignalBuffer:
    """Unit sines at :data:`LOWPASS_FREQUENCIES_HZ`, one segment each, with the target of SPEC §5.

    The target oscillates between −1 and +1 while a frequency at or below :data:`LOWPASS_CUTOFF_HZ`
    is present and stays at −1 otherwise (Fig. 5.8b–c). It oscillates as a hysteresis element (a
    neural Schmitt trigger, §3.2) does: with the sign of the input a quarter period earlier, since
    such a filter switches near the peaks of the sine. With this target the best single
    self-connected neuron is the book's simple auditory network (W1 = 1, W2 = 2.45, B = −0.1;
    F ≈ 7.8), while with the input's own sign it would be a plain feed-forward neuron.
    """
    signal = synth.alternating(LOWPASS_FREQUENCIES_HZ, segment_s=segment_s,
                               duration_s=segment_s * len(LOWPASS_FREQUENCIES_HZ), rate_hz=rate_hz)  # fmt: skip
    frequency = signal.labels["frequency_hz"]
    n = np.arange(len(signal))
    earlier = signal.inputs[np.maximum(n - np.rint(rate_hz / (4 * frequency)).astype(np.int64), 0), 0]
    target = np.where(frequency <= LOWPASS_CUTOFF_HZ, np.where(earlier >= 0.0, 1.0, -1.0), -1.0)
    return SignalBuffer(signal.inputs, target, rate_hz=rate_hz, labels=signal.labels,
                        description=f"{signal.description}; target: the input's sign a quarter period late up to "
                        f"{LOWPASS_CUTOFF_HZ:g} Hz, else -1")


def auditory_lowpass() -> BufferTask:
    """The main job: a low-pass filter from the empty network (1 input, 1 output), fitness (5.1)."""
    return BufferTask(
        name="auditory-lowpass",
        summary="evolve a low-pass filter for 48 kHz sound from the empty network (Fig. 5.1-5.3, fitness 5.1)",
        buffer=lowpass_signal(),
        fitness="inverse-mse",
        start=empty(1, 1, name="auditory-lowpass"),
        defaults={"cost_neuron": 0.05, "cost_synapse": 0.02, "selection_pressure": 2.0},
    )
