"""The simulator evolution tasks of the walking machines (docs/tasks.md): obstacle avoidance and locomotion.

Both keep part of the book's controller fixed and evolve the rest: ``obstacle-avoidance-wd02`` the antenna
preprocessing of AMOS-WD02 (Fig. 5.20's network, tuned by hand in the book) with the modular controller
fixed; ``locomotion-wd06`` the oscillator and motor-neuron weights of AMOS-WD06's modular controller
(Fig. 5.35) on bare ground.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np

from ens3.neuromodule import NeuroModule, Neuron, Synapse, empty
from tasks.sim_task import Episode, SimTask
from tasks.summaries import SUMMARIES

if TYPE_CHECKING:
    from yars_compat.recording import Recording

#: the window over which the obstacle-avoidance score measures progress (s)
WINDOW_S = 1.0
#: a window with less displacement than this counts as stuck (m)
STUCK_M = 0.02
#: score lost per collision and per second stuck (m)
COLLISION_COST = 0.1
STUCK_COST = 0.1


def window_progress(m: Recording) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per 1-s window: forward progress (displacement along the heading at the window's start, never below 0),
    displacement, and whether the window was free of contact."""
    w = max(1, int(round(WINDOW_S * m.rate_hz)))
    n = len(m.contact) // w
    poses = m.trajectory[: n * w + 1 : w]
    step = np.diff(poses[:, :2], axis=0)
    heading = np.column_stack([np.cos(poses[:-1, 2]), np.sin(poses[:-1, 2])])
    forward = np.maximum(0.0, np.einsum("ij,ij->i", step, heading))
    clean = cast(np.ndarray, ~m.contact[: n * w].reshape(n, w).any(axis=1))
    return forward, np.linalg.norm(step, axis=1), clean


def obstacle_score(m: Recording) -> float:
    """Forward progress in 1-s windows without contact − 0.1 per collision − 0.1 per second stuck."""
    forward, moved, clean = window_progress(m)
    stuck_s = float(np.count_nonzero(moved < STUCK_M)) * WINDOW_S
    return float(forward[clean].sum()) - COLLISION_COST * m.collisions() - STUCK_COST * stuck_s


#: what :func:`locomotion_score` measures, as the tasks' fitness texts say it
LOCOMOTION_TEXT = "progress along the start heading (m) − 0.5 × sideways drift (m) − 0.1 × |heading change| (rad)"


def locomotion_score(m: Recording) -> float:
    """Progress along the start heading − 0.5 × sideways drift − 0.1 × |heading change| (rad)."""
    (x0, y0, yaw0), (x1, y1, yaw1) = m.trajectory[0], m.trajectory[-1]
    heading = np.array([math.cos(yaw0), math.sin(yaw0)])
    step = np.array([x1 - x0, y1 - y0])
    forward = float(step @ heading)
    sideways = abs(float(heading[0] * step[1] - heading[1] * step[0]))
    return forward - 0.5 * sideways - 0.1 * abs(float(yaw1 - yaw0))


#: the length of every obstacle-avoidance episode: 8 s rather than 4 sees more of what goes wrong over minutes
#: (docs/tasks.md, "Why 8-s episodes")
OBSTACLE_SECONDS = 8.0
#: below the lowest score an 8-s episode reaches without blowing up (≈ −1.6: standing and colliding all along)
OBSTACLE_PENALTY = -2.0
#: the arenas and start poses every obstacle-avoidance individual is evaluated on, scored by :func:`obstacle_score`
#: but for the last
OBSTACLE_EPISODES = (
    Episode("obstacles", (0.3, 0.0, 0.0)),  # a box 0.35 m ahead
    Episode("corner", (0.3, 0.0, 90.0)),  # a wall 0.18 m ahead, another 0.10 m behind
    Episode("obstacles", (0.9, -0.5, 0.0)),  # the arena wall 0.6 m ahead, a box 0.10 m to the left
    Episode("obstacles", (0.3, -0.35, 0.0)),  # the box ahead-left: punishes a network that reads one antenna
    Episode("obstacles", (0.3, 0.35, 0.0)),  # the box ahead-right
    # nothing in sight, scored as walking straight on: punishes a network that turns all the time, which the 1-s
    # windows of obstacle_score hardly see (turning at 15-20°/s at walking speed scores 0.6-0.9 less in 6 s than the
    # ≈ 0.75 of walking straight)
    Episode("open", score=locomotion_score),
)
#: held back for comparing evolved and hand-designed networks (benchmarks/compare_controllers.py)
OBSTACLE_HELD_BACK = (
    Episode("corridor"),  # a narrow dead end 1.2 m ahead
    Episode("chair-legs"),  # thin legs
    Episode("obstacles", (-0.3, 0.3, 180.0)),  # a box 0.6 m ahead
    Episode("obstacles", (0.0, -0.3, -60.0)),  # a rotated box to the right
)


#: how far an obstacle-avoidance episode's start is moved (m) and turned (°) at most, afresh every evaluation
OBSTACLE_JITTER = (0.05, 15.0)


def obstacle_avoidance_wd02() -> SimTask:
    metres, degrees = OBSTACLE_JITTER
    among_obstacles = sum(episode.score is None for episode in OBSTACLE_EPISODES)
    return SimTask(
        name="obstacle-avoidance-wd02",
        summary=SUMMARIES["obstacle-avoidance-wd02"],
        robot="amos-wd02",
        controller="obstacle-avoidance",
        evolve="preprocessing",
        start=empty(2, 2, name="antenna-2-evolved"),
        episodes=OBSTACLE_EPISODES,
        score=obstacle_score,
        fitness=(
            f"mean over {len(OBSTACLE_EPISODES)} episodes of {OBSTACLE_SECONDS:g} s: {among_obstacles} "
            "among obstacles, forward progress in 1-s windows without contact (m) − 0.1 per collision − 0.1 "
            f"per second stuck, and one on open ground, {LOCOMOTION_TEXT}; every start moved by up to "
            f"{metres * 100:g} cm and turned by up to {degrees:g}°, afresh every evaluation; fall or simulator "
            f"failure: −{-OBSTACLE_PENALTY:g}"
        ),
        seconds=OBSTACLE_SECONDS,
        penalty=OBSTACLE_PENALTY,
        start_jitter=OBSTACLE_JITTER,
        # symmetric: I1 (right) mirrors I2 (left), O1 O2, as in the book's antenna-2 (docs/tasks.md, "Why symmetric")
        defaults={
            "population": 16,
            "max_hidden": 2,
            "p_insert_neuron": 0.05,
            "p_delete_neuron": 0.05,
            "symmetric": True,
        },
    )


def _locomotion_start() -> NeuroModule:
    """WD06's modular controller with everything fixed but the synapses into O1, O2 (the oscillator) and into
    the motor neurons."""
    from tasks.library import load_module

    module = load_module("modular-controller-wd06")
    by_id = {n.id: n for n in module.neurons}
    mutable = {n.id for n in module.neurons if n.role == "output" or n.label in ("O1", "O2")}
    neurons = tuple(Neuron(n.id, n.role, n.bias, n.decay, n.label, fixed=n.role != "input") for n in module.neurons)
    synapses = tuple(Synapse(s.source, s.target, s.weight, fixed=s.target not in mutable) for s in module.synapses)
    assert all(by_id[s.target].role != "input" for s in synapses)
    return NeuroModule(neurons, synapses, name="modular-controller-wd06-evolved", meta=dict(module.meta))


def locomotion_wd06() -> SimTask:
    return SimTask(
        name="locomotion-wd06",
        summary=SUMMARIES["locomotion-wd06"],
        robot="amos-wd06",
        controller="forward",
        evolve="modular",
        start=_locomotion_start(),
        episodes=(Episode(None),),
        score=locomotion_score,
        fitness=f"4 s on bare ground: {LOCOMOTION_TEXT}; upside down or simulator failure: −1",
        seconds=4.0,
        defaults={
            "population": 12,
            "max_hidden": 12,
            "p_insert_neuron": 0.0,
            "p_delete_neuron": 0.0,
            "p_insert_synapse": 0.0,
            "p_delete_synapse": 0.0,
            "p_weight": 0.2,
            "sigma_weight": 0.1,
        },
    )
