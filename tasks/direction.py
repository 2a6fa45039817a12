"""The sound-direction task of the book (§5.1.1, Fig. 5.10–5.13): which side does a 200 Hz sound come from?"""

from __future__ import annotations

import numpy as np

import hinton
from datareader import SignalBuffer, synth
from ens3.neuromodule import Neuron, NeuroModule, Synapse
from tasks.buffer_task import BufferTask
from tasks.library import load_module

SEGMENT_S = 0.0375  # 75 samples at 2 kHz, as the side changes of Fig. 5.10b


def stereo_signal(seed: int = 260, rate_hz: float = 2000.0, samples: int = 7000) -> SignalBuffer:
    """A stand-in for Fig. 5.10b: the stereo sensor's channels (right, left) at 2 kHz, each filtered by
    the evolved advanced auditory network, as the sound-direction network receives them.

    Segments of 37.5 ms with the source on a random side (or silent, one in six); the near
    microphone hears 200 Hz at loudness 0.6–1.0 and leads; the far one hears it delayed by up to a
    quarter period and 0–100 % as loud (0: only the near one detects it, as when the machine is far).
    Then filtered (not quantised: the 7-bit ADC has no level at exactly 0, and the filter's critical
    integrator, self-weight 1, would integrate that offset through every silence). Targets (right,
    left): +1 for the side the source is on.
    """
    rng = np.random.default_rng(seed)
    k = -(-samples // int(round(SEGMENT_S * rate_hz)))
    sides = rng.choice([1, -1, 1, -1, 1, -1, 0], size=k)
    quarter = 1.0 / (4 * 200.0)
    raw = synth.stereo(200.0, rate_hz, segment_s=SEGMENT_S, sides=sides, delays_s=rng.uniform(0.2, 1.0, k) * quarter,
                       level_ratio=rng.choice([0.0, 0.5, 0.7, 0.9, 1.0], size=k), amplitude=rng.uniform(0.6, 1.0, k))
    filtered = _filter_each_channel(raw.inputs[:samples])
    side = raw.labels["side"][:samples]
    targets = np.column_stack([np.where(side > 0, 1.0, -1.0), np.where(side < 0, 1.0, -1.0)])
    return SignalBuffer(filtered, targets, rate_hz=rate_hz, labels={"side": side},
                        description=f"{raw.description}; filtered by the evolved advanced auditory network")


def _filter_each_channel(channels: np.ndarray) -> np.ndarray:
    """Each channel through the evolved advanced auditory network (Fig. 5.14's first stage)."""
    module = load_module("evolved-advanced-auditory")
    out = module.index_of(module.outputs[0].id)
    return np.column_stack([hinton.execute(module, channels[:, [c]])[:, out] for c in range(channels.shape[1])])


def mrc_start() -> NeuroModule:
    """The minimal recurrent controller structure the book starts from (Fig. 5.10a): straight and cross
    excitatory synapses from both inputs to both outputs, excitatory self-connections, and mutual
    inhibition between the outputs. The figure's weights are lost; these are a neutral start."""
    neurons = (Neuron(0, "input", label="I1"), Neuron(1, "input", label="I2"),
               Neuron(2, "output", label="O1"), Neuron(3, "output", label="O2"))  # fmt: skip
    synapses = (Synapse(0, 2, 1.0), Synapse(1, 3, 1.0), Synapse(1, 2, 0.5), Synapse(0, 3, 0.5),
                Synapse(2, 2, 1.5), Synapse(3, 3, 1.5), Synapse(3, 2, -1.0), Synapse(2, 3, -1.0))  # fmt: skip
    return NeuroModule(neurons, synapses, name="sound-direction")


def sound_direction() -> BufferTask:
    """Evolve the sound-direction detection network from the MRC structure (fitness 5.3, N = 7000)."""
    return BufferTask(
        name="sound-direction",
        summary="evolve the sound-direction network from the MRC structure on filtered 2 kHz stereo (Fig. 5.11, fitness 5.3)",
        buffer=stereo_signal(),
        fitness="inverse-mse",
        start=mrc_start(),
        defaults={"cost_neuron": 0.05, "cost_synapse": 0.02},
    )
