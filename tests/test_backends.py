"""Evaluation backends: the same run bit for bit on serial, process and Ray with 1 or 2 workers; workers killed
mid-generation are replaced without changing the run; retries run out with a clear error and an intact checkpoint."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import signal
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from click.testing import CliRunner
from run_checks import same_run

from ens3.backends import EvaluationFailed, ProcessBackend, SerialBackend, make_backend
from ens3.checkpoint import CLOCK_COLUMNS, HISTORY_COLUMNS, load_checkpoint
from ens3.cli import main
from ens3.errors import ParameterError
from ens3.evaluation import episode_seeds
from ens3.evolution import Evolution
from ens3.population import ARRAYS
from ens3.runner import RunDirectory
from ens3.task import Outcome, task_params
from tasks import get_task
from tasks.walking import OBSTACLE_EPISODES

BUFFER = get_task("auditory-lowpass")
BUFFER_PARAMS = {"population": 20, "evaluation_steps": 2400}
#: obstacle avoidance cut down to one half-second episode, so a generation takes a second or two
SIM = dataclasses.replace(get_task("obstacle-avoidance-wd02"), episodes=OBSTACLE_EPISODES[:1])
SIM_PARAMS = {"population": 4, "evaluation_steps": 40}


def evolve(task: Any, params: dict, generations: int, backend=None, seed: int = 5) -> Evolution:
    run = Evolution(task, task_params(task, params), seed, backend=backend)
    run.run(generations)
    return run


@pytest.fixture(scope="module")
def serial_buffer() -> Evolution:
    return evolve(BUFFER, BUFFER_PARAMS, 3)


@pytest.fixture(scope="module")
def serial_sim() -> Evolution:
    return evolve(SIM, SIM_PARAMS, 2)


@pytest.fixture(scope="module")
def ray_session():
    ray = pytest.importorskip("ray")
    started = not ray.is_initialized()
    if started:
        here = str(Path(__file__).parent)  # so that Ray's workers can unpickle the tasks defined in this file
        path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH", "")) if p)
        ray.init(
            num_cpus=2,
            include_dashboard=False,
            log_to_driver=False,
            configure_logging=False,
            runtime_env={"env_vars": {"PYTHONPATH": path}},
        )
    yield ray
    if started:
        ray.shutdown()


def test_episode_seeds_depend_on_run_seed_generation_and_id_only():
    ids = np.array([3, 10, 11, 40])
    seeds = episode_seeds(7, 2, ids)
    np.testing.assert_array_equal(episode_seeds(7, 2, ids[::-1]), seeds[::-1])  # order or batch does not matter
    np.testing.assert_array_equal(episode_seeds(7, 2, ids[1:2]), seeds[1:2])
    assert len(set(seeds)) == 4 and (seeds >= 0).all()
    assert not set(episode_seeds(7, 3, ids)) & set(seeds) and not set(episode_seeds(8, 2, ids)) & set(seeds)


@pytest.mark.parametrize("workers", [1, 2])
def test_process_backend_gives_the_serial_run_on_a_datareader_task(serial_buffer, workers):
    with ProcessBackend(workers) as backend:
        same_run(evolve(BUFFER, BUFFER_PARAMS, 3, backend), serial_buffer)


@pytest.mark.parametrize("workers", [1, 2])
def test_process_backend_gives_the_serial_run_on_a_simulator_task(serial_sim, workers):
    with ProcessBackend(workers) as backend:
        run = evolve(SIM, SIM_PARAMS, 2, backend)
    same_run(run, serial_sim)
    assert len(run.history["best_raw"]) == 2 and max(run.history["best_raw"]) > -1


@pytest.mark.parametrize("workers", [1, 2])
def test_ray_backend_gives_the_serial_run(serial_buffer, serial_sim, ray_session, workers):
    with make_backend("ray", workers) as backend:
        same_run(evolve(BUFFER, BUFFER_PARAMS, 3, backend), serial_buffer)
        same_run(evolve(SIM, SIM_PARAMS, 2, backend), serial_sim)


def _killer(backend: Any, pids, generation_of: Any) -> Any:
    """An ``on_evaluated`` hook that kills every worker (SIGKILL) once, in the second generation, while
    they evaluate (the backend sends out new batches before it calls the hook)."""
    fired = []

    def hook(n: int) -> None:
        if not fired and generation_of() == 1:
            fired.extend(pids())
            for pid in fired:
                os.kill(pid, signal.SIGKILL)

    hook.fired = fired
    return hook


def test_killed_workers_are_replaced_and_the_run_is_the_undisturbed_one(serial_sim):
    with ProcessBackend(2) as backend:
        run = Evolution(SIM, task_params(SIM, SIM_PARAMS), 5, backend=backend)
        run.on_evaluated = hook = _killer(backend, backend.worker_pids, lambda: run.generation)
        run.run(2)
        assert len(hook.fired) == 2 and backend.restarts >= 2
        assert not set(hook.fired) & set(backend.worker_pids())
    same_run(run, serial_sim)


def test_a_killed_ray_actor_is_replaced_and_the_run_is_the_undisturbed_one(serial_sim, ray_session):
    with make_backend("ray", 2) as backend:
        run = Evolution(SIM, task_params(SIM, SIM_PARAMS), 5, backend=backend)
        run.on_evaluated = hook = _killer(backend, backend.actor_pids, lambda: run.generation)
        run.run(2)
        assert len(hook.fired) == 2 and backend.restarts >= 1
    same_run(run, serial_sim)


@dataclass(frozen=True, eq=False)
class PoisonedTask:
    """The buffer task, except that a worker process evaluating an individual with id ≥ ``poison`` dies
    (SIGKILL), every time: a simulator that always crashes on some network."""

    deterministic: ClassVar[bool] = False  # evaluated like a simulator task: one individual per batch, seeded
    per_individual: ClassVar[bool] = True

    inner: Any
    poison: int

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("inner", "poison"):  # unpickling looks for these before they exist
            raise AttributeError(name)
        return getattr(self.inner, name)

    def evaluate(self, population, seeds, steps, resources, done=None) -> Outcome:
        if multiprocessing.parent_process() is not None and (population.ids >= self.poison).any():
            os.kill(os.getpid(), signal.SIGKILL)
        return self.inner.evaluate(population, seeds, steps, resources, done)


def test_retries_exhausted_stop_the_run_with_a_clear_error_and_the_checkpoint_intact(tmp_path, capsys):
    reference = evolve(BUFFER, {"population": 6, "evaluation_steps": 600}, 2)
    task = PoisonedTask(BUFFER, poison=reference.next_id)  # the children of generation 3
    directory = RunDirectory(tmp_path / "run")
    directory.path.mkdir()
    run = Evolution(
        task,
        task_params(BUFFER, {"population": 6, "evaluation_steps": 600}),
        5,
        backend=ProcessBackend(2, max_retries=2),
    )
    from ens3.cli.main import _drive

    with pytest.raises(SystemExit) as stopped:
        _drive(run, directory, 4, quiet=True)
    assert stopped.value.code == 3
    message = capsys.readouterr().err
    assert "generation 3 could not be evaluated" in message and "died 3 times" in message
    assert "max_retries = 2" in message and f"ens3 resume {directory.path}" in message
    saved = load_checkpoint(directory.checkpoint)
    assert saved.generation == 2
    np.testing.assert_array_equal(saved.population.weights, reference.population.weights)
    assert run.backend.worker_pids() == []  # the workers were stopped


@dataclass(frozen=True, eq=False)
class BuggyTask:
    """The buffer task, except that evaluating an individual with id ≥ ``bug`` raises a TypeError: a bug in the
    task, wherever it runs."""

    inner: Any
    bug: int

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("inner", "bug"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def evaluate(self, population, seeds, steps, resources, done=None) -> Outcome:
        if (population.ids >= self.bug).any():
            raise TypeError("unsupported operand type(s) for +: 'int' and 'str'")
        return self.inner.evaluate(population, seeds, steps, resources, done)


@pytest.mark.parametrize("backend", ["serial", "process", "ray"])
def test_a_task_that_raises_stops_the_run_with_its_traceback_and_the_checkpoint_intact(
    tmp_path, capsys, backend, request
):
    """Every backend the same: the worker's traceback, one line naming the generation, exit 3, workers stopped."""
    if backend == "ray":
        request.getfixturevalue("ray_session")
    params = {"population": 6, "evaluation_steps": 600}
    reference = evolve(BUFFER, params, 2)
    directory = RunDirectory(tmp_path / "run")
    directory.path.mkdir()
    evaluator = make_backend(backend, None if backend == "serial" else 2)
    run = Evolution(BuggyTask(BUFFER, bug=reference.next_id), task_params(BUFFER, params), 5, backend=evaluator)
    from ens3.cli.main import _drive

    with pytest.raises(SystemExit) as stopped:
        _drive(run, directory, 4, quiet=True)
    assert stopped.value.code == 3
    *traceback, last = capsys.readouterr().err.strip().splitlines()
    assert "Traceback (most recent call last)" in traceback[0] and "in evaluate" in "\n".join(traceback)
    assert last == (
        "error: generation 3 could not be evaluated: task 'auditory-lowpass' raised TypeError: unsupported "
        "operand type(s) for +: 'int' and 'str'. The checkpoint of generation 2 is intact: "
        f"ens3 resume {directory.path}"
    )
    np.testing.assert_array_equal(
        load_checkpoint(directory.checkpoint).population.weights, reference.population.weights
    )
    if backend == "process":
        assert evaluator.worker_pids() == []


def test_retries_exhausted_raise_evaluation_failed_in_python():
    task = PoisonedTask(BUFFER, poison=0)
    run = Evolution(
        task,
        task_params(BUFFER, {"population": 4, "evaluation_steps": 100}),
        1,
        backend=ProcessBackend(1, max_retries=0),
    )
    with pytest.raises(EvaluationFailed, match="died once"):
        run.step()
    assert run.generation == 0


def test_backend_choices_are_checked():
    with pytest.raises(ParameterError, match="serial backend has one worker"):
        make_backend("serial", 2)
    with pytest.raises(ParameterError, match="unknown backend"):
        make_backend("mpi")
    with pytest.raises(ParameterError, match="needs --backend ray"):
        make_backend("process", 2, ray_address="localhost:6379")
    assert isinstance(make_backend("serial"), SerialBackend)


def test_cli_backend_errors_exit_2_naming_the_problem(tmp_path):
    runner = CliRunner()
    result = runner.invoke(
        main,
        [
            "evolve",
            "tactile",
            "--backend",
            "serial",
            "--workers",
            "2",
            "--out",
            str(tmp_path / "a"),
            "--generations",
            "1",
        ],
    )
    assert result.exit_code == 2 and "serial backend has one worker" in result.output
    result = runner.invoke(main, ["evolve", "tactile", "--ray-address", "x:1", "--out", str(tmp_path / "b")])
    assert result.exit_code == 2 and "needs --backend ray" in result.output
    config = tmp_path / "bad.toml"
    config.write_text('task = "tactile"\nbackend = "gpu"\n')
    result = runner.invoke(main, ["evolve", str(config), "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "backend must be one of serial, process, ray" in result.output


def test_cli_process_run_from_toml_then_serial_resume_equals_a_serial_run(tmp_path):
    runner = CliRunner()
    config = tmp_path / "run.toml"
    config.write_text(
        'task = "auditory-lowpass"\nseed = 4\nbackend = "process"\nworkers = 2\n\n'
        "[params]\npopulation = 10\nevaluation_steps = 1200\n"
    )
    result = runner.invoke(main, ["evolve", str(config), "--generations", "2", "--out", str(tmp_path / "p")])
    assert result.exit_code == 0, result.output
    assert "process with 2 worker(s)" in result.output
    result = runner.invoke(main, ["resume", str(tmp_path / "p"), "--generations", "3", "--quiet"])
    assert result.exit_code == 0, result.output
    result = runner.invoke(
        main,
        ["evolve", str(config), "--generations", "3", "--backend", "serial", "--out", str(tmp_path / "s"), "--quiet"],
    )
    assert result.exit_code == 0, result.output
    a, b = load_checkpoint(tmp_path / "p"), load_checkpoint(tmp_path / "s")
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a.population, name), getattr(b.population, name), err_msg=name)
    for column in HISTORY_COLUMNS:
        if column not in CLOCK_COLUMNS:
            np.testing.assert_array_equal(a.history[column], b.history[column], err_msg=column)


def test_a_checkpoint_without_the_penalised_column_still_resumes(tmp_path):
    from ens3.checkpoint import save_checkpoint

    run = evolve(BUFFER, {"population": 6, "evaluation_steps": 300}, 2)
    old = run.checkpoint()
    del old.history["penalised"]  # as written before the column existed
    save_checkpoint(tmp_path / "old.h5", old)
    resumed = Evolution.from_checkpoint(load_checkpoint(tmp_path / "old.h5"), BUFFER)
    assert resumed.history["penalised"] == [0, 0]
    resumed.run(3)
    assert len(resumed.history["penalised"]) == 3


def test_an_unreachable_ray_cluster_is_refused_at_once(tmp_path):
    pytest.importorskip("ray")
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    result = CliRunner().invoke(
        main,
        [
            "evolve",
            "tactile",
            "--backend",
            "ray",
            "--ray-address",
            f"127.0.0.1:{port}",
            "--generations",
            "1",
            "--out",
            str(tmp_path / "r"),
        ],
    )
    assert result.exit_code == 2 and f"cannot reach a Ray cluster at 127.0.0.1:{port}" in result.output
    result = CliRunner().invoke(
        main,
        [
            "evolve",
            "tactile",
            "--backend",
            "ray",
            "--ray-address",
            "nowhere",
            "--generations",
            "1",
            "--out",
            str(tmp_path / "r"),
        ],
    )
    assert result.exit_code == 2 and "give HOST:PORT" in result.output


@dataclass(frozen=True, eq=False)
class HangingTask:
    """The buffer task, except that a worker (a process other than the one that made the task) given an individual
    with id ≥ ``hang`` stalls (sleeps for an hour) — once, if ``marker`` is a path (the first to stall creates it),
    else every time."""

    deterministic: ClassVar[bool] = False
    per_individual: ClassVar[bool] = True

    inner: Any
    hang: int
    marker: str | None = None
    owner: int = dataclasses.field(default_factory=os.getpid)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("inner", "hang", "marker", "owner"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def evaluate(self, population, seeds, steps, resources, done=None) -> Outcome:
        import time

        if os.getpid() != self.owner and (population.ids >= self.hang).any():
            if self.marker is None or not os.path.exists(self.marker):
                if self.marker is not None:
                    Path(self.marker).touch()
                time.sleep(3600)
        return self.inner.evaluate(population, seeds, steps, resources, done)


def _hanging_run(backend, task, params) -> Evolution:
    """Two generations with ``backend``; the batch timeout is set after the first (the workers' start-up and
    first compilation may take long on a loaded machine), so the hang in the second is what it catches."""
    run = Evolution(task, task_params(BUFFER, params), 5, backend=backend)
    run.step()
    backend.batch_timeout = 3.0
    run.step()
    return run


HANG_PARAMS = {"population": 6, "evaluation_steps": 600}


@pytest.mark.slow
def test_a_hung_worker_is_killed_and_its_batch_evaluated_again(tmp_path):
    reference = evolve(BUFFER, HANG_PARAMS, 1)
    task = HangingTask(BUFFER, hang=reference.next_id, marker=str(tmp_path / "hung-once"))
    with ProcessBackend(2) as backend:
        run = _hanging_run(backend, task, HANG_PARAMS)
        assert (tmp_path / "hung-once").exists() and backend.restarts >= 1
    same_run(run, evolve(BUFFER, HANG_PARAMS, 2))


def test_a_worker_that_always_hangs_stops_the_run_naming_the_timeout():
    reference = evolve(BUFFER, HANG_PARAMS, 1)
    with ProcessBackend(1, max_retries=1) as backend:
        with pytest.raises(EvaluationFailed, match=r"hung \(no answer within batch_timeout = 3 s.*2 times"):
            _hanging_run(backend, HangingTask(BUFFER, hang=reference.next_id), HANG_PARAMS)


@pytest.mark.slow
def test_a_hung_ray_actor_is_killed_and_its_batch_evaluated_again(tmp_path, ray_session):
    reference = evolve(BUFFER, HANG_PARAMS, 1)
    task = HangingTask(BUFFER, hang=reference.next_id, marker=str(tmp_path / "hung-once"))
    with make_backend("ray", 2) as backend:
        run = _hanging_run(backend, task, HANG_PARAMS)
        assert (tmp_path / "hung-once").exists() and backend.restarts >= 1
    same_run(run, evolve(BUFFER, HANG_PARAMS, 2))


def test_batch_timeout_is_checked_on_the_command_line_and_in_the_configuration(tmp_path):
    result = CliRunner().invoke(main, ["evolve", "tactile", "--batch-timeout", "0", "--out", str(tmp_path / "a")])
    assert result.exit_code == 2 and "--batch-timeout" in result.output
    config = tmp_path / "run.toml"
    config.write_text('task = "tactile"\nbatch_timeout = -5\n')
    result = CliRunner().invoke(main, ["evolve", str(config), "--out", str(tmp_path / "b")])
    assert result.exit_code == 2 and "batch_timeout must be a positive number" in result.output
    with pytest.raises(ParameterError, match="batch_timeout"):
        ProcessBackend(1, batch_timeout=0.0)
