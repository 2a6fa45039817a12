"""Evolution tasks in the walking-machine simulator (``yars_compat``): episodes, measurements, penalties.

A :class:`SimTask` evolves one network of a :class:`tasks.controllers.ComposedController` (the
antenna preprocessing or the modular controller) while the rest of the controller stays the book's. Each
individual runs the task's episodes (an arena and a start pose each, a few simulated seconds); its raw
fitness is the mean of the episode scores (docs/tasks.md). Robots are built once per worker and kept in
the worker's ``resources``; between episodes they are reset by restoring their saved state.

An episode that blows up — a PyBullet error, a non-finite pose, or (when the task says so) the machine upside
down — scores the task's ``penalty`` and marks the individual as penalised. Any other exception is a bug and stops
the run. Every evaluation draws fresh sensor noise and start poses: the task is not deterministic, and its
individuals are evaluated one at a time (:class:`ens3.task.Task`).
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources as package_files
from typing import TYPE_CHECKING, Any, ClassVar, cast

import numpy as np

from ens3.errors import ParameterError
from ens3.evaluation import sub_seed
from ens3.neuromodule import NeuroModule
from ens3.params import Params
from ens3.population import Population
from ens3.task import DEFAULT_PENALTY, Done, Outcome, Resources

#: the start jitter's random stream: ``default_rng((episode seed, this))``, apart from the sensors'
#: ``default_rng(seed)``
_JITTER_STREAM = 1

if TYPE_CHECKING:  # yars_compat (and gymnasium with it) is imported only when an episode runs
    from tasks.controllers import ComposedController
    from yars_compat.arenas import Arena
    from yars_compat.recording import Recording
    from yars_compat.robot import Robot


@dataclass(frozen=True)
class Episode:
    """An arena (a built-in name, an ``ens3.arena/1`` dict, or None for bare ground) and a start pose
    (x m, y m, yaw degrees; None keeps the arena's); ``seconds`` and ``score``, when given, replace the
    task's episode length and score for this episode."""

    arena: str | Mapping[str, Any] | None
    start: tuple[float, float, float] | None = None
    seconds: float | None = None
    score: Callable[[Recording], float] | None = None

    @property
    def label(self) -> str:
        name = self.arena if isinstance(self.arena, str) else ("ground" if self.arena is None else "arena")
        return name if self.start is None else f"{name}@{self.start[0]:g},{self.start[1]:g},{self.start[2]:g}°"

    def build_arena(self) -> Arena | None:
        """The :class:`yars_compat.Arena` of this episode (None: bare ground at the origin)."""
        from yars_compat.arenas import parse_arena

        if self.arena is None and self.start is None:
            return None
        if self.arena is None:
            data: dict[str, Any] = {
                "format": "ens3.arena/1",
                "size": [20.0, 20.0],
                "walls": False,
                "obstacles": [],
                "sound_sources": [],
            }
        elif isinstance(self.arena, str):
            entry = package_files.files("yars_compat") / "arenas" / f"{self.arena}.json"
            data = json.loads(entry.read_text(encoding="utf-8"))
        else:
            data = dict(self.arena)
        if self.start is not None:
            data["start"] = {"position": [float(self.start[0]), float(self.start[1])], "yaw_deg": float(self.start[2])}
        return parse_arena(data, source=self.label, name=self.label)


@dataclass(frozen=True, eq=False)
class SimTask:
    """Evolve the ``evolve`` network ("preprocessing", "modular" or "hearing": the auditory signal processing)
    of the ``controller`` on ``robot`` (built with the stereo auditory sensor when ``auditory``).

    ``score`` turns an episode's :class:`yars_compat.recording.Recording` into a number; ``seconds`` is the
    episode length when ``evaluation_steps`` is 0 (otherwise every episode is that many 75 Hz control steps); an
    :class:`Episode` may have its own of either. ``start`` is the first generation's network, ``defaults`` the
    task's parameter values. ``start_jitter`` (metres, degrees) moves every episode's start by up to that much in x
    and y and turns it by up to that much, uniformly and afresh for every evaluation (:meth:`start_for`)."""

    deterministic: ClassVar[bool] = False
    per_individual: ClassVar[bool] = True
    #: the evolved networks run at the rate of the part they replace, which varies
    network_rate_hz: ClassVar[float | None] = None

    name: str
    summary: str
    robot: str
    controller: str
    evolve: str
    start: NeuroModule
    episodes: tuple[Episode, ...]
    score: Callable[[Recording], float]
    fitness: str
    seconds: float = 4.0
    penalty: float = DEFAULT_PENALTY
    penalise_upside_down: bool = True
    rate_hz: float = 75.0
    auditory: bool = False
    defaults: Mapping[str, Any] = field(default_factory=dict)
    start_jitter: tuple[float, float] = (0.0, 0.0)

    @property
    def n_inputs(self) -> int:
        return self.start.n_inputs

    @property
    def n_outputs(self) -> int:
        return self.start.n_outputs

    def check(self, params: Params) -> None:
        """Refuse parameters this task cannot run with."""
        if params.evaluation_steps > 75 * 600:
            raise ParameterError(
                f"evaluation_steps = {params.evaluation_steps} control steps is more than ten minutes "
                f"of simulated time per episode for task {self.name!r}; use fewer (0: "
                f"{self.seconds:g} s)"
            )

    def steps(self, evaluation_steps: int = 0, episode: Episode | None = None) -> int:
        """Control steps of ``episode`` (of the task's default length when None): ``evaluation_steps`` if given."""
        seconds = episode.seconds if episode is not None and episode.seconds is not None else self.seconds
        return evaluation_steps or int(round(seconds * self.rate_hz))

    # --- evaluation (runs in a worker) --------------------------------------------------------

    def evaluate(
        self, population: Population, seeds: np.ndarray, steps: int, resources: Resources, done: Done | None = None
    ) -> Outcome:
        """Raw fitness (mean episode score) and penalised flag of every individual."""
        outcome = Outcome.empty(len(population))
        for k in range(len(population)):
            scores, penalised = self.evaluate_network(population.to_module(k), int(seeds[k]), steps, resources)
            outcome.fitness[k] = float(np.mean(scores))
            outcome.penalised[k] = penalised
            if done is not None:
                done(1)
        return outcome

    def evaluate_network(
        self,
        network: NeuroModule,
        seed: int,
        steps: int,
        resources: Resources,
        episodes: tuple[Episode, ...] | None = None,
    ) -> tuple[list[float], bool]:
        """Every episode's score of ``network`` (episode e seeded with ``sub_seed(seed, e)``) and whether any
        was penalised. ``episodes`` replaces the task's (held-back arenas for a comparison)."""
        scores, penalised = [], False
        for e, episode in enumerate(episodes or self.episodes):
            score = self._episode(network, episode, sub_seed(seed, e), self.steps(steps, episode), resources)
            if score is None:
                scores.append(self.penalty)
                penalised = True
            else:
                scores.append(score)
        return scores, penalised

    def _episode(
        self, network: NeuroModule, episode: Episode, seed: int, steps: int, resources: Resources
    ) -> float | None:
        """One episode's score, or None when it blew up."""
        from yars_compat.recording import record
        from yars_compat.robot import physics_errors

        robot = self._robot(episode, resources)
        controller = self.controller_for(robot, network, resources)
        try:
            controller.reset(seed, self.start_for(robot, seed))
            measure = record(controller, robot, steps)
        except physics_errors():  # the world may be broken: build it again next time
            self._drop_robot(episode, resources)
            return None
        if not np.isfinite(measure.trajectory).all():  # the world may be broken too
            self._drop_robot(episode, resources)
        return self.score_of(measure, episode)

    def start_for(self, robot: Robot, seed: int) -> tuple[float, float, float] | None:
        """Where an episode seeded with ``seed`` starts: ``robot``'s own start (the episode's) moved and turned by
        :attr:`start_jitter`, drawn from a stream of ``seed`` apart from the sensors' (None without jitter). A new
        start every evaluation keeps evolution from fitting a few fixed trajectories (docs/tasks.md)."""
        metres, degrees = self.start_jitter
        if not (metres or degrees):
            return None
        dx, dy, turn = np.random.default_rng((seed, _JITTER_STREAM)).uniform(-1.0, 1.0, 3) * (metres, metres, degrees)
        x, y, yaw = robot.start
        return x + float(dx), y + float(dy), yaw + float(turn)

    def score_of(self, recording: Recording, episode: Episode | None = None) -> float | None:
        """The score of ``episode`` (the task's score when None or the episode has none), or None when it blew
        up: a non-finite pose or score, or the machine upside down when the task penalises that."""
        if not np.isfinite(recording.trajectory).all():
            return None
        if self.penalise_upside_down and recording.upside_down.any():
            return None
        scorer = episode.score if episode is not None and episode.score is not None else self.score
        score = float(scorer(recording))
        return score if math.isfinite(score) else None

    def controller_for(
        self, robot: Robot, network: NeuroModule, resources: Resources | None = None
    ) -> ComposedController:
        """The book's composed controller on ``robot`` with ``network`` in place of the evolved part."""
        from tasks.controllers import ComposedController

        resources = {} if resources is None else resources
        modular = self._library(resources, f"modular-controller-{self.robot.removeprefix('amos-')}")
        return ComposedController(
            robot,
            self.controller,
            **{"modular": modular, **self.parts(network)},  # type: ignore[arg-type]  # networks: modular and one part
        )

    def parts(self, network: NeuroModule) -> dict[str, NeuroModule]:
        """``network`` as the part of the book's controller it evolves, the keyword ``ComposedController`` (and
        :func:`tasks.simulation.simulate`) take it by: ``modular``, ``preprocessing`` or ``hearing``."""
        return {self.evolve: network}

    def _robot(self, episode: Episode, resources: Resources) -> Robot:
        key = ("robot", self.robot, episode.label, repr(episode.arena) if isinstance(episode.arena, Mapping) else "")
        robot: Robot | None = resources.get(key)
        if robot is None:
            from yars_compat.robot import Robot

            robot = resources[key] = Robot(
                self.robot, rate_hz=self.rate_hz, seed=0, arena=episode.build_arena(), auditory=self.auditory
            )
        return robot

    def _drop_robot(self, episode: Episode, resources: Resources) -> None:
        from yars_compat.robot import physics_errors

        for key in [k for k in resources if k[0] == "robot" and k[2] == episode.label]:
            # its physics server may have died with the world
            with contextlib.suppress(*physics_errors()):
                resources.pop(key).close()

    @staticmethod
    def _library(resources: Resources, name: str) -> NeuroModule:
        key = ("module", name)
        if key not in resources:
            from tasks.library import load_module

            resources[key] = load_module(name)
        return cast(NeuroModule, resources[key])
