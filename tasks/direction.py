"""The sound-direction task of the book (§5.1.1, Fig. 5.10–5.13): which side does a 200 Hz sound come from?"""

from __future__ import annotations

import numpy as np

import hinton
from datareader import SignalBuffer, concatenate, synth
from ens3.neuromodule import NeuroModule, Neuron, Synapse
from tasks.buffer_task import BufferTask
from tasks.library import load_module
from tasks.summaries import SUMMARIES


def stereo_signal(seed: int = 260, rate_hz: float = 2000.0, samples: int = 7000) -> SignalBuffer:
    """A stand-in for Fig. 5.10b: the stereo sensor's channels (right, left) at 2 kHz, each filtered by
    the evolved advanced auditory network, as the sound-direction network receives them.

    Episodes as in the figure: when the source has moved to a side, at first only the near
    microphone hears it (40–75 samples), then both (75–150 samples), the far one later by up to a
    quarter period and 50–100 % as loud. The source is always somewhere, as in the figure (a latch
    that holds through the half periods of the tone also holds through silence). The near loudness
    is 0.6–1.0. The channels are filtered but not quantised: the 7-bit
    ADC has no level at exactly 0, and the filter's critical integrator (self-weight 1) would
    integrate that offset through every silence. Targets (right, left): +1 for the side the source
    is on, −1 for the other.
    """
    rng = np.random.default_rng(seed)
    quarter = 1.0 / (4 * 200.0)
    pieces, total, side = [], 0, int(rng.choice([1, -1]))
    while total < samples:
        loud = rng.uniform(0.6, 1.0)
        for n, ratio, delay in (
            (int(rng.integers(40, 76)), 0.0, quarter),
            (int(rng.integers(75, 151)), rng.uniform(0.5, 1.0), rng.uniform(0.2, 1.0) * quarter),
        ):
            pieces.append(
                synth.stereo(
                    200.0,
                    rate_hz,
                    segment_s=n / rate_hz,
                    sides=(side,),
                    delays_s=delay,
                    level_ratio=ratio,
                    amplitude=loud,
                )
            )
            total += n
        side = -side if rng.random() < 0.7 else side
    raw = concatenate(pieces)
    filtered = _filter_each_channel(raw.inputs[:samples])
    heard = raw.labels["side"][:samples]
    targets = np.column_stack([np.where(heard > 0, 1.0, -1.0), np.where(heard < 0, 1.0, -1.0)])
    return SignalBuffer(
        filtered,
        targets,
        rate_hz=rate_hz,
        labels={"side": heard},
        description="stereo 200 Hz episodes (right, left); filtered by the evolved advanced auditory network",
    )


def _filter_each_channel(channels: np.ndarray) -> np.ndarray:
    """Each channel through the evolved advanced auditory network (Fig. 5.14's first stage)."""
    module = load_module("evolved-advanced-auditory")
    out = module.index_of(module.outputs[0].id)
    return np.column_stack([hinton.execute(module, channels[:, [c]])[:, out] for c in range(channels.shape[1])])


def mrc_start() -> NeuroModule:
    """The minimal recurrent controller structure the book starts from (Fig. 5.10a): straight and cross
    excitatory synapses from both inputs to both outputs, excitatory self-connections, and mutual
    inhibition between the outputs. The figure's weights are lost; these are a neutral start."""
    neurons = (
        Neuron(0, "input", label="I1"),
        Neuron(1, "input", label="I2"),
        Neuron(2, "output", label="O1"),
        Neuron(3, "output", label="O2"),
    )
    synapses = (
        Synapse(0, 2, 1.0),
        Synapse(1, 3, 1.0),
        Synapse(1, 2, 0.5),
        Synapse(0, 3, 0.5),
        Synapse(2, 2, 1.5),
        Synapse(3, 3, 1.5),
        Synapse(3, 2, -1.0),
        Synapse(2, 3, -1.0),
    )
    return NeuroModule(neurons, synapses, name="sound-direction")


def sound_direction() -> BufferTask:
    """Evolve the sound-direction detection network from the MRC structure (fitness 5.3, N = 7000)."""
    return BufferTask(
        name="sound-direction",
        summary=SUMMARIES["sound-direction"],
        buffer=stereo_signal(),
        fitness="inverse-mse",
        start=mrc_start(),
        defaults={"cost_neuron": 0.05, "cost_synapse": 0.02},
    )
