"""Auditory tasks of the book (§5.1.1): evolving low-pass filters for sound."""

from __future__ import annotations

import numpy as np

import hinton
from datareader import SignalBuffer, mix, quantize, synth
from ens3.neuromodule import NeuroModule, empty
from tasks.buffer_task import BufferTask
from tasks.library import load_module
from tasks.summaries import SUMMARIES

#: frequencies of the auditory-lowpass signal's segments, in order: the book's 100 and 1000 Hz
#: (Fig. 5.1a) and frequencies between them (Fig. 5.3a)
LOWPASS_FREQUENCIES_HZ = (100.0, 1000.0, 200.0, 600.0, 150.0, 800.0, 250.0, 400.0)
#: frequencies up to this pass (the simple auditory network's cutoff is about 300 Hz at 48 kHz)
LOWPASS_CUTOFF_HZ = 300.0


def _schmitt_target(signal: SignalBuffer, cutoff_hz: float) -> np.ndarray:
    """+1/−1 with the sign of the input a quarter period earlier while the frequency is at most
    ``cutoff_hz``, −1 otherwise (see :func:`lowpass_signal`)."""
    frequency = signal.labels["frequency_hz"]
    n = np.arange(len(signal))
    earlier = signal.inputs[np.maximum(n - np.rint(signal.rate_hz / (4 * frequency)).astype(np.int64), 0), 0]
    return np.where(frequency <= cutoff_hz, np.where(earlier >= 0.0, 1.0, -1.0), -1.0)


def lowpass_signal(rate_hz: float = 48000.0, segment_s: float = 0.025) -> SignalBuffer:
    """Unit sines at :data:`LOWPASS_FREQUENCIES_HZ`, one segment each, with the target of SPEC §5.

    The target oscillates between −1 and +1 while a frequency at or below :data:`LOWPASS_CUTOFF_HZ`
    is present and stays at −1 otherwise (Fig. 5.8b–c). It oscillates as a hysteresis element (a
    neural Schmitt trigger, §3.2) does: with the sign of the input a quarter period earlier, since
    such a filter switches near the peaks of the sine. With this target the best single
    self-connected neuron is the book's simple auditory network (W1 = 1, W2 = 2.45, B = −0.1;
    F ≈ 7.8), while with the input's own sign it would be a plain feed-forward neuron.
    """
    signal = synth.alternating(
        LOWPASS_FREQUENCIES_HZ, segment_s=segment_s, duration_s=segment_s * len(LOWPASS_FREQUENCIES_HZ), rate_hz=rate_hz
    )
    return SignalBuffer(
        signal.inputs,
        _schmitt_target(signal, LOWPASS_CUTOFF_HZ),
        rate_hz=rate_hz,
        labels=signal.labels,
        description=(
            f"{signal.description}; target: the input's sign a quarter period late up to "
            f"{LOWPASS_CUTOFF_HZ:g} Hz, else -1"
        ),
    )


def filter_response(module: NeuroModule, rate_hz: float = 48000.0) -> tuple[float, float]:
    """The output's largest value for a unit sine of 100 Hz and of 1000 Hz (over the second half of 0.2 s, after
    the transient): what tells whether an evolved ``auditory-lowpass`` network filters (:func:`is_lowpass`)."""
    t = np.arange(int(0.2 * rate_hz)) / rate_hz
    out = module.index_of(module.outputs[0].id)
    low, high = (hinton.execute(module, np.sin(2 * np.pi * f * t))[len(t) // 2 :, out].max() for f in (100.0, 1000.0))
    return float(low), float(high)


def is_lowpass(module: NeuroModule) -> bool:
    """The main job's criterion (issue 3): it passes 100 Hz (output above 0.5) and suppresses 1000 Hz (below 0)."""
    low, high = filter_response(module)
    return low > 0.5 and high < 0.0


def auditory_lowpass() -> BufferTask:
    """The main job: a low-pass filter from the empty network (1 input, 1 output), fitness (5.1)."""
    return BufferTask(
        name="auditory-lowpass",
        summary=SUMMARIES["auditory-lowpass"],
        buffer=lowpass_signal(),
        fitness="inverse-mse",
        start=empty(1, 1, name="auditory-lowpass"),
        # costs keep the networks as small as the book's; denser, wider synapse insertion reaches the narrow filter
        # region (an input synapse with a self-connection strong enough for hysteresis) in 149 of seeds 1–150 within
        # 100 generations, against 34 of seeds 1–90 with ENS³'s 0.1 and 1.0 (and γ = 2): docs/engine.md
        defaults={"cost_neuron": 0.05, "cost_synapse": 0.02, "p_insert_synapse": 0.5, "sigma_weight": 2.5},
    )


#: the evolved advanced auditory network passes up to this frequency (§5.1.1, the spider's range)
MOBILE_CUTOFF_HZ = 400.0


def mobile_sensor_signal(seed: int = 58, rate_hz: float = 2000.0, seconds: float = 3.0) -> SignalBuffer:
    """A stand-in for Fig. 5.8b: the stereo auditory sensor's channel through the MBoard at ≈ 2 kHz.

    A 100 → 1000 Hz sweep in ten stages of 0.3 s (N = 6000 samples), its loudness varying between
    0.6 and 1.0, the walking machine's high-frequency motor noise (amplitude 0.1) added, read by the
    7-bit ADC (sums beyond full scale saturate). The target follows :func:`_schmitt_target` with the
    400 Hz cutoff of SPEC §5.
    """
    tone = synth.sweep(100.0, 1000.0, duration_s=seconds, rate_hz=rate_hz, steps=10)
    loud = synth.vary_amplitude(tone, seed=seed, low=0.6, high=1.0, segment_s=0.15)
    noise = synth.motor_noise(seconds, rate_hz, seed=seed + 1, amplitude=0.1, low_cut_hz=700.0)
    signal = quantize(mix(loud, noise), bits=7)
    target = _schmitt_target(SignalBuffer(loud.inputs, rate_hz=rate_hz, labels=tone.labels), MOBILE_CUTOFF_HZ)
    return SignalBuffer(
        signal.inputs,
        target,
        rate_hz=rate_hz,
        labels={"frequency_hz": tone.labels["frequency_hz"]},
        description=f"{signal.description}; target up to {MOBILE_CUTOFF_HZ:g} Hz",
    )


def evolved_advanced_auditory() -> BufferTask:
    """§5.1.1, Fig. 5.8–5.9: re-optimise the principal advanced network for the ≈ 2 kHz mobile system."""
    return BufferTask(
        name="evolved-advanced-auditory",
        summary=SUMMARIES["evolved-advanced-auditory"],
        buffer=mobile_sensor_signal(),
        fitness="inverse-mse",
        start=load_module("advanced-auditory").with_(name="evolved-advanced-auditory"),
        defaults={"cost_neuron": 0.05, "cost_synapse": 0.02},
    )
