"""Simulator evolution tasks: fitness measures, the penalty path (simulator errors, non-finite states, falls), and
short runs of each task that improve on their first generation."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from ens3.backends import make_backend
from ens3.evaluation import TaskFailed, guard, sub_seed
from ens3.evolution import Evolution
from ens3.neuromodule import NeuroModule, Neuron
from ens3.task import Outcome, task_params
from ens3.variation import mirror_slots
from tasks import get_task, load_module
from tasks.sim_task import Episode
from tasks.walking import OBSTACLE_EPISODES, OBSTACLE_HELD_BACK, locomotion_score, obstacle_score
from yars_compat import Robot
from yars_compat.recording import Recording

OBSTACLE = get_task("obstacle-avoidance-wd02")
LOCOMOTION = get_task("locomotion-wd06")


def measure(xy, contact=None, yaw=None, rate_hz=75.0) -> Recording:
    xy = np.asarray(xy, dtype=float)
    T = len(xy) - 1
    yaw = np.zeros(T + 1) if yaw is None else np.asarray(yaw, dtype=float)
    contact = np.zeros(T, dtype=bool) if contact is None else np.asarray(contact, dtype=bool)
    return Recording(np.column_stack([xy, yaw]), contact, np.zeros(T, dtype=bool), rate_hz)


def test_obstacle_score_counts_forward_progress_without_contact_collisions_and_time_stuck():
    t = np.arange(4 * 75 + 1) / 75.0
    walking = measure(np.column_stack([0.1 * t, 0 * t]))  # 0.1 m/s for 4 s
    assert obstacle_score(walking) == pytest.approx(0.4)
    standing = measure(np.zeros((301, 2)))
    assert obstacle_score(standing) == pytest.approx(-0.4)  # 4 s stuck
    contact = np.zeros(300, dtype=bool)
    contact[80:90] = contact[200:210] = True  # two collisions, in the second and third windows
    bumping = measure(np.column_stack([0.1 * t, 0 * t]), contact)
    assert bumping.collisions() == 2
    assert obstacle_score(bumping) == pytest.approx(0.2 - 0.2)
    backwards = measure(np.column_stack([-0.1 * t, 0 * t]))  # walking away from what is ahead is no progress
    assert obstacle_score(backwards) == pytest.approx(0.0)
    turned = measure(np.column_stack([-0.1 * t, 0 * t]), yaw=np.full(301, np.pi))  # unless it faces that way
    assert obstacle_score(turned) == pytest.approx(0.4)


def test_locomotion_score_rewards_straight_progress():
    t = np.linspace(0, 1, 301)
    straight = measure(np.column_stack([0.5 * t, 0 * t]))
    drifting = measure(np.column_stack([0.5 * t, 0.2 * t]), yaw=0.5 * t)
    assert locomotion_score(straight) == pytest.approx(0.5)
    assert locomotion_score(drifting) == pytest.approx(0.5 - 0.1 - 0.05)


def test_an_episode_start_pose_overrides_the_arena_start():
    arena = Episode("obstacles", (0.3, -0.2, 90.0)).build_arena()
    assert arena.start.position == pytest.approx((0.3, -0.2)) and arena.start.yaw_deg == 90.0
    assert len(arena.obstacles) == 6
    assert Episode(None).build_arena() is None


def test_an_episode_may_have_its_own_length_and_score():
    episode = Episode("open", seconds=0.2, score=lambda m: m.seconds)
    task = dataclasses.replace(
        OBSTACLE, episodes=(episode, Episode("open")), seconds=0.1, score=lambda m: -len(m.contact)
    )
    assert task.steps(0, episode) == 15 and task.steps(0) == task.steps(0, Episode("open")) == 8
    scores, bad = task.evaluate_network(OBSTACLE.start, 1, 0, {})
    assert not bad and scores == [pytest.approx(0.2), -8]
    assert task.evaluate_network(OBSTACLE.start, 1, 6, {})[0] == [pytest.approx(6 / 75), -6]  # evaluation_steps: all


class _StandsAt:
    """A robot, as far as ``SimTask.start_for`` looks at one."""

    start = (0.3, -0.35, 10.0)


def test_every_evaluation_starts_from_a_pose_of_its_own_drawn_from_its_seed():
    """``start_jitter`` moves and turns every episode's start by up to (m, °), uniformly and afresh for every
    episode seed, and the episode starts there."""
    jitter = np.array((OBSTACLE.start_jitter[0], *OBSTACLE.start_jitter))
    assert (jitter > 0).all()
    starts = np.array([OBSTACLE.start_for(_StandsAt, seed) for seed in range(300)])
    offsets = np.abs(starts - _StandsAt.start)
    assert (offsets <= jitter).all() and (offsets.max(axis=0) > 0.9 * jitter).all()
    assert len({tuple(s) for s in starts}) == 300 and OBSTACLE.start_for(_StandsAt, 7) == tuple(starts[7])
    assert dataclasses.replace(OBSTACLE, start_jitter=(0.0, 0.0)).start_for(_StandsAt, 7) is None
    expected = OBSTACLE.start_for(_StandsAt, sub_seed(7, 0))  # the seed of an individual's first episode
    for column in range(3):
        task = dataclasses.replace(
            OBSTACLE, episodes=(Episode("obstacles", _StandsAt.start),), score=lambda m, c=column: m.trajectory[0, c]
        )
        (start,), _ = task.evaluate_network(OBSTACLE.start, 7, 1, {})
        assert (math.degrees(start) if column == 2 else start) == pytest.approx(expected[column], abs=1e-3)


@pytest.mark.parametrize("episode", OBSTACLE_EPISODES + OBSTACLE_HELD_BACK, ids=lambda e: e.label)
def test_no_obstacle_episode_starts_touching_an_obstacle_even_moved_as_far_as_the_jitter_goes(episode):
    metres, degrees = OBSTACLE.start_jitter
    with Robot(OBSTACLE.robot, arena=episode.build_arena(), seed=0) as robot:
        x, y, yaw = robot.start
        p, client = robot._p, robot._client
        for dx, dy, turn in itertools.product((-1, 0, 1), repeat=3):
            robot.reset(0, (x + dx * metres, y + dy * metres, yaw + turn * degrees))
            p.performCollisionDetection(physicsClientId=client)
            gaps = [
                point[8]
                for body in robot.obstacle_bodies
                for point in p.getClosestPoints(robot.body, body, 0.05, physicsClientId=client)
            ]
            assert min(gaps, default=1.0) > 0.005, (dx, dy, turn)


def _constant_outputs(o1: float, o2: float) -> NeuroModule:
    """A preprocessing network that ignores the antennas: outputs tanh(bias)."""
    inputs = (Neuron(0, "input"), Neuron(1, "input"))
    return NeuroModule((*inputs, Neuron(2, "output", bias=o1), Neuron(3, "output", bias=o2)), ())


def test_the_open_episode_tells_a_circler_from_a_straight_walker():
    """The open episode scores walking straight on: a network that turns with nothing in sight (here at 12°/s)
    scores much less than one that walks straight (docs/tasks.md, "Why the open episode")."""
    straight, circling = _constant_outputs(-3.0, -3.0), _constant_outputs(-3.0, -0.5)
    episode = OBSTACLE_EPISODES[-1]
    assert episode.arena == "open" and episode.score is locomotion_score
    task = dataclasses.replace(OBSTACLE, episodes=(episode,))
    (walker,), _ = task.evaluate_network(straight, 1, 0, {})
    (circler,), _ = task.evaluate_network(circling, 1, 0, {})
    assert walker > 0.6 and circler < walker - 0.4


def test_the_book_networks_score_as_expected():
    """The hand-designed antenna network walks and avoids the box ahead; the empty one (outputs 0: the thoracic
    motors stopped) shuffles on the spot, stuck most of the time (from the episode's own start pose)."""
    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:1], start_jitter=(0.0, 0.0))
    resources: dict = {}
    (book,), bad = task.evaluate_network(load_module("antenna-2"), 1, 0, resources)
    (still,), _ = task.evaluate_network(OBSTACLE.start, 1, 0, resources)
    assert not bad and book > 0.4 and -0.8 <= still < 0  # measured (8 s): 0.81 and −0.69; stuck costs 0.1 a second


def _short_run(task, generations=1):
    run = Evolution(task, task_params(task, {"population": 3, "evaluation_steps": 20}), 2)
    run.run(generations)
    return run


@pytest.mark.parametrize("fault", ["exception", "nan", "upside-down"])
def test_episodes_that_blow_up_get_the_penalty_and_are_counted(monkeypatch, capsys, fault):
    from yars_compat.robot import Robot, physics_errors

    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:1])
    if fault == "exception":

        def step(self, motors):
            raise physics_errors()[0]("the physics server went away")

        monkeypatch.setattr(Robot, "step", step)
    elif fault == "nan":
        monkeypatch.setattr(Robot, "base_position", lambda self: np.full(3, np.nan))
    else:
        monkeypatch.setattr(Robot, "upside_down", lambda self: True)
    run = _short_run(task)
    n = run.history["population"][0]
    assert run.history["penalised"] == [n]
    from ens3.cli.progress import Progress
    from ens3.evolution import Generation

    Progress(1, quiet=True).generation(run, Generation(1, {k: v[0] for k, v in run.history.items()}))
    assert "warning: every individual of generation 1 blew up" in capsys.readouterr().err
    assert run.history["best_raw"] == [task.penalty] and np.isfinite(run.population.raw_fitness).all()
    monkeypatch.undo()
    run.run(2)  # the robots rebuilt, the run goes on normally
    assert run.history["penalised"][1] == 0 and run.history["best_raw"][1] > task.penalty


def _broken_score(recording: Recording) -> float:
    return recording.nope  # a bug: Recording has no such attribute


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_a_bug_in_an_episode_stops_the_run_instead_of_scoring_the_penalty(monkeypatch, backend):
    """Only the simulator's own failures are penalties: a TypeError is a bug, and says so wherever it ran."""
    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:1], score=_broken_score)
    with make_backend(backend, None if backend == "serial" else 2) as evaluator:
        run = Evolution(task, task_params(task, {"population": 3, "evaluation_steps": 20}), 2, backend=evaluator)
        with pytest.raises(TaskFailed, match=r"task 'obstacle-avoidance-wd02' raised AttributeError: .*'nope'") as info:
            run.run(1)
    assert "Traceback" in info.value.details and run.generation == 0


def test_a_fall_is_not_penalised_when_the_task_allows_it(monkeypatch):
    from yars_compat.robot import Robot

    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:1], penalise_upside_down=False)
    monkeypatch.setattr(Robot, "upside_down", lambda self: True)
    assert _short_run(task).history["penalised"] == [0]


def test_non_finite_fitness_from_any_task_becomes_the_penalty():
    outcome = guard(OBSTACLE, Outcome(np.array([1.0, np.nan, np.inf]), np.array([False, False, False])))
    np.testing.assert_array_equal(outcome.fitness, [1.0, OBSTACLE.penalty, OBSTACLE.penalty])
    np.testing.assert_array_equal(outcome.penalised, [False, True, True])


def test_locomotion_evolves_only_the_oscillator_and_motor_weights():
    start = LOCOMOTION.start
    labels = {n.id: n.label for n in start.neurons}
    free = {(labels[s.source], labels[s.target]) for s in start.synapses if not s.fixed}
    assert all(n.fixed for n in start.neurons if n.role != "input")
    assert {t for _, t in free} == {"O1", "O2"} | {f"M{k}" for k in range(18)}
    run = Evolution(LOCOMOTION, task_params(LOCOMOTION, {"population": 4, "evaluation_steps": 10}), 1)
    run.run(1)
    p = run.population
    assert (p.n_hidden == 12).all() and (p.n_synapses == len(start.synapses)).all()
    np.testing.assert_array_equal(p.bias, np.repeat(p.bias[:1], len(p), axis=0))


@pytest.mark.slow
def test_obstacle_avoidance_improves_on_its_first_generation():
    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:2])
    # seeds 1–8 improve by 0.01, 0.16, 0.05, 0.15, 0.06, 0.20, 0.02, 0.06 in 4 generations of 6 (every episode is
    # new; symmetric networks, the task's default: without, seeds 1–6 gave 0.10, −0.01, 0.05, 0.10, 0.12, 0.06)
    run = Evolution(task, task_params(task, {"population": 6, "evaluation_steps": 150}), 2)
    run.run(4)
    best = run.history["best_raw"]
    assert best[-1] > best[0] + 0.05 and run.history["penalised"] == [0] * 4
    assert run.params.symmetric  # the task's default: every network its own mirror image (I1 ↔ I2, O1 ↔ O2)
    p, m = run.population, mirror_slots(2, 2, run.population.labels)
    np.testing.assert_array_equal(p.weights, p.weights[:, m[:, None], m[None, :]])
    assert p.connected.any()


@pytest.mark.slow
def test_locomotion_improves_on_its_first_generation():
    run = Evolution(LOCOMOTION, task_params(LOCOMOTION, {"population": 6, "evaluation_steps": 150}), 3)
    run.run(4)
    best = run.history["best_raw"]
    assert best[-1] > best[0] and run.history["penalised"] == [0] * 4


def test_sound_tropism_evolves_only_the_direction_stage():
    from tasks.sound_tropism import TROPISM_EPISODES

    task = get_task("sound-tropism-wd02")
    start = task.start
    labels = {n.id: n.label for n in start.neurons}
    assert {labels[s.target] for s in start.synapses if not s.fixed} == {"O1", "O2"}
    assert all(s.weight == 0.0 for s in start.synapses if not s.fixed)
    assert {labels[n.id] for n in start.neurons if n.fixed} == {"O1R", "H1R", "O1L", "H1L"}
    one = dataclasses.replace(task, episodes=TROPISM_EPISODES[:1])
    (book,), bad = one.evaluate_network(load_module("auditory-signal-processing"), 1, 150, {})
    assert not bad and book > 0  # the book's network turns towards the source on the right and gets closer


@pytest.mark.slow
def test_sound_tropism_improves_on_its_first_generation():
    from tasks.sound_tropism import TROPISM_EPISODES

    # the source 45° to the right: walking straight on (the first generation) gets no closer
    task = dataclasses.replace(get_task("sound-tropism-wd02"), episodes=TROPISM_EPISODES[:1])
    run = Evolution(task, task_params(task, {"population": 6}), 3)
    run.run(4)
    best, mean = run.history["best_raw"], run.history["mean_raw"]
    assert best[-1] > best[0] and mean[-1] > mean[0] + 0.1 and run.history["penalised"] == [0] * 4


def test_the_progress_bar_counts_the_individuals_of_a_simulator_generation(monkeypatch, capsys):
    import sys

    from ens3.cli.progress import Progress

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    task = dataclasses.replace(OBSTACLE, episodes=OBSTACLE_EPISODES[:1])
    run = Evolution(task, task_params(task, {"population": 3, "evaluation_steps": 5}), 2)
    progress = Progress(2)
    calls = []
    progress.begin_generation(run)
    run.on_evaluated = lambda n: (calls.append(n), progress.evaluated(n))
    done = run.step()
    progress.generation(run, done)
    inner = progress._bar.tasks[progress._inner]
    assert calls == [1] * done.row["population"] and inner.completed == inner.total == done.row["population"]
    assert "episodes/s" in inner.description
    progress.close()
    quiet = Progress(2, quiet=True)
    quiet.begin_generation(run)
    quiet.evaluated(1)  # nothing shown, nothing fails


@pytest.mark.slow
@pytest.mark.parametrize("name", ["obstacle-avoidance-wd02", "locomotion-wd06", "sound-tropism-wd02"])
def test_the_shipped_run_configuration_evolves_from_the_command_line(tmp_path, name):
    from pathlib import Path

    from click.testing import CliRunner

    from ens3.checkpoint import load_checkpoint
    from ens3.cli import main

    config = Path(__file__).resolve().parent.parent / "runs" / f"{name}.toml"
    result = CliRunner().invoke(
        main,
        [
            "evolve",
            str(config),
            "--generations",
            "1",
            "--population",
            "2",
            "--set",
            "evaluation_steps=6",
            "--out",
            str(tmp_path / "run"),
        ],
    )
    assert result.exit_code == 0, result.output
    assert "process with 2 worker(s)" in result.output  # as the configuration says
    c = load_checkpoint(tmp_path / "run")
    assert c.task == name and c.generation == 1 and c.history["penalised"].tolist() == [0]
