"""``sound-tropism-wd02``: evolve the sound-direction stage of AMOS-WD02's auditory signal processing in the loop.

The book evolved the sound-direction network offline on recorded stereo signals (§5.1.1, Fig. 5.10–5.13) and then
drove the machine with it (§5.3.2, sound tropism). Here the direction stage is evolved with the machine walking
in the simulator: the controller is ``tasks.controllers.ComposedController(..., "sound-tropism")`` — the
stereo auditory sensor at ≈ 2 kHz, the auditory signal processing (the evolved advanced auditory filters on each
channel, then the direction stage), the fusion table's sound-tropism rows and the stop near the source, the modular
controller — and only the direction stage's weights and biases change (docs/tasks.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ens3.neuromodule import NeuroModule, Neuron, Synapse
from tasks.sim_task import Episode, SimTask
from tasks.summaries import SUMMARIES

if TYPE_CHECKING:
    from yars_compat.recording import Recording

#: within this distance of the source (m, from the body's middle) and at rest at the end counts as stopped there (the
#: book's stop threshold halts the machine about 0.5 m from the source)
NEAR_M = 0.6
REST_M = 0.02
REST_S = 1.0
STOP_BONUS = 0.2

#: the source of the ``sound-source`` arena is at (1.0, 0.3); start poses with it 45° to the left or right, where
#: walking straight on does not get there
TROPISM_EPISODES = (
    Episode("sound-source", (0.3, 0.3, 45.0)),  # source 0.7 m away, 45° to the right
    Episode("sound-source", (0.3, 0.3, -45.0)),  # 0.7 m, 45° to the left
    Episode("sound-source", (0.4, 0.9, 0.0)),  # 0.85 m, 45° to the right
)
TROPISM_HELD_BACK = (
    Episode("sound-source", (0.2, 0.6, 20.0)),  # 0.85 m, 41° to the right
    Episode("sound-source", (0.5, -0.2, 80.0)),  # 0.71 m, 35° to the right
    Episode("sound-source", (0.4, -0.3, 0.0)),  # 0.85 m, 45° to the left
    Episode("sound-source", (0.2, 0.3, -70.0)),  # 0.8 m, 70° to the left
    Episode("sound-source"),  # the arena's own start: 1.53 m, 11° to the left
)


def tropism_score(m: Recording) -> float:
    """Metres closer to the source at the end than at the start, + 0.2 when stopped near it."""
    xy = m.trajectory[:, :2]
    d = np.linalg.norm(xy - np.asarray(m.source), axis=1)
    return float(d[0] - d[-1]) + (STOP_BONUS if m.at_rest(REST_S, REST_M) and d[-1] < NEAR_M else 0.0)


def _start() -> NeuroModule:
    """``auditory-signal-processing`` with the filters fixed and the direction stage as an MRC-like structure of
    zero weights: both filter outputs into both direction outputs, self-connections, mutual connections."""
    from tasks.library import load_module

    book = load_module("auditory-signal-processing")
    label = {n.label: n.id for n in book.neurons}
    direction = {label["O1"], label["O2"]}
    neurons = tuple(
        Neuron(n.id, n.role, 0.0 if n.id in direction else n.bias, n.decay, n.label, fixed=n.role == "hidden")
        for n in book.neurons
    )
    filters = tuple(
        Synapse(s.source, s.target, s.weight, fixed=True) for s in book.synapses if s.target not in direction
    )
    sources = (label["O1R"], label["O1L"], label["O1"], label["O2"])
    stage = tuple(Synapse(j, i, 0.0) for i in sorted(direction) for j in sources)
    return NeuroModule(
        neurons,
        filters + stage,
        name="sound-direction-evolved",
        meta={"description": "auditory signal processing; direction stage evolved in the loop"},
    )


def sound_tropism_wd02() -> SimTask:
    return SimTask(
        name="sound-tropism-wd02",
        summary=SUMMARIES["sound-tropism-wd02"],
        robot="amos-wd02",
        controller="sound-tropism",
        evolve="hearing",
        start=_start(),
        episodes=TROPISM_EPISODES,
        score=tropism_score,
        auditory=True,
        fitness=(
            f"mean over {len(TROPISM_EPISODES)} episodes of 6 s: metres closer to the source + 0.2 when stopped "
            "within 0.6 m; "
            "fall or simulator failure: −1"
        ),
        seconds=6.0,
        defaults={
            "population": 10,
            "max_hidden": 4,
            "p_insert_neuron": 0.0,
            "p_delete_neuron": 0.0,
            "p_insert_synapse": 0.0,
            "p_delete_synapse": 0.0,
            "p_weight": 0.5,
        },
    )
