"""The ENS³ run loop: lineage, parents kept, determinism, resume equivalence, live parameter changes."""

from __future__ import annotations

import numpy as np
import pytest
from run_checks import same_run

from ens3.backends import SerialBackend
from ens3.checkpoint import load_checkpoint, save_checkpoint
from ens3.evolution import Evolution
from ens3.runner import RunDirectory
from ens3.task import task_params
from hinton.compiled import pack_dense
from tasks import get_task
from tasks.auditory import is_lowpass

TASK = get_task("auditory-lowpass")


def short_run(seed: int = 3, backend=None, **params) -> Evolution:
    return Evolution(
        TASK, task_params(TASK, {"population": 20, "evaluation_steps": 2400, **params}), seed, backend=backend
    )


def test_a_generation_keeps_parents_unchanged_and_traces_lineage():
    run = short_run()
    run.step()
    parents = run.population.take(np.arange(len(run.population)))
    run.step()
    everyone_ids = set(range(run.next_id))
    survivors = run.population
    for k, ident in enumerate(survivors.ids):
        assert ident in everyone_ids
        if ident in parents.ids:  # a parent that survived is bit for bit what it was
            p = int(np.flatnonzero(parents.ids == ident)[0])
            np.testing.assert_array_equal(survivors.weights[k], parents.weights[p])
            np.testing.assert_array_equal(survivors.connected[k], parents.connected[p])
            assert survivors.ages[k] == parents.ages[p] + 1
        else:  # a new child: its parent was one of the previous parents
            assert survivors.parent_ids[k] in parents.ids and survivors.ages[k] == 0
    assert (survivors.offspring >= 1).all()
    assert len(run.history["best_system"]) == 2
    assert run.history["population"][1] == len(parents) + parents.offspring.sum()


class CountingBackend(SerialBackend):
    """The serial backend, counting the networks each generation runs."""

    def __init__(self) -> None:
        super().__init__()
        self.counts: list[int] = []

    def evaluate(self, task, population, seeds, steps, done=None):
        self.counts.append(len(population))
        return super().evaluate(task, population, seeds, steps, done)


def _fresh_fitness(run: Evolution, steps: int) -> np.ndarray:
    p = run.population
    return TASK.fitness_of(pack_dense(p.alive, p.bias, p.decay, p.weights, p.connected, p.n_inputs, p.n_outputs), steps)


def test_parents_keep_their_fitness_which_is_what_running_them_again_gives():
    backend = CountingBackend()
    run = short_run(backend=backend)
    run.step()
    for _ in range(5):
        parents = len(run.population)
        run.step()
        assert backend.counts[-1] == run.history["population"][-1] - parents  # only the copies ran
    # the kept values are bit for bit what running the parents again gives (in other lanes, other blocks)
    np.testing.assert_array_equal(run.population.raw_fitness, _fresh_fitness(run, 2400))
    # other evaluation steps make every parent run again, from the next generation on
    run.set_params(run.params.replace(evaluation_steps=1200))
    assert np.isnan(run.population.raw_fitness).all()
    run.step()
    assert backend.counts[-1] == run.history["population"][-1]
    np.testing.assert_array_equal(run.population.raw_fitness, _fresh_fitness(run, 1200))


def test_a_parent_that_may_have_got_the_penalty_runs_again():
    backend = CountingBackend()
    run = short_run(backend=backend)
    run.step()
    run.population.raw_fitness[[0, 2]] = [TASK.penalty, np.nan]
    parents = len(run.population)
    run.step()
    assert backend.counts[-1] == run.history["population"][-1] - parents + 2


def test_system_fitness_is_raw_fitness_minus_costs():
    run = short_run(cost_neuron=0.25, cost_synapse=0.125)
    run.run(4)
    p = run.population
    np.testing.assert_allclose(p.system_fitness, p.raw_fitness - 0.25 * p.n_hidden - 0.125 * p.n_synapses)


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    a, b, c = short_run(seed=5), short_run(seed=5), short_run(seed=6)
    for run in (a, b, c):
        run.run(6)
    same_run(a, b)
    assert a.history["mean_system"] != c.history["mean_system"]


@pytest.mark.parametrize("symmetric", [False, True])
def test_a_resumed_run_equals_an_uninterrupted_one(tmp_path, symmetric):
    whole = short_run(symmetric=symmetric)
    whole.run(7)
    first = short_run(symmetric=symmetric)
    first.run(3)
    save_checkpoint(tmp_path / "checkpoint.h5", first.checkpoint())
    resumed = Evolution.from_checkpoint(load_checkpoint(tmp_path / "checkpoint.h5"), TASK)
    resumed.run(7)
    same_run(whole, resumed)
    assert len(resumed.history["wall_s"]) == 7
    assert resumed.checkpoint().created == first.created  # the run keeps its birth date across resumes


def test_parameter_changes_apply_from_the_next_generation_and_are_logged(tmp_path):
    run = short_run()
    run.run(2)
    changed = run.set_params(run.params.replace(population=35, p_weight=0.5))
    assert changed == [("population", 20, 35), ("p_weight", 0.3, 0.5)]
    assert run.param_log == [(2, "population", "20", "35"), (2, "p_weight", "0.3", "0.5")]
    run.run(6)
    assert np.mean(run.history["parents"][3:]) > 20 * 0.9  # the population now fluctuates around 35
    save_checkpoint(tmp_path / "c.h5", run.checkpoint())
    assert load_checkpoint(tmp_path / "c.h5").param_log == run.param_log


def test_an_edited_params_toml_is_applied_and_a_bad_edit_ignored(tmp_path):
    run = short_run()
    directory = RunDirectory(tmp_path)
    directory.write_params(run)
    said: list[str] = []
    directory.reload_params(run, said.append)
    assert said == [] and run.param_log == []  # untouched: nothing to do
    text = directory.params.read_text()
    directory.params.write_text(text.replace("selection_pressure = 0.55", "selection_pressure = 1.5"))
    directory.reload_params(run, said.append)
    assert run.params.selection_pressure == 1.5
    assert said == ["params.toml: selection_pressure 0.55 -> 1.5 from generation 1"]
    directory.params.write_text(text.replace("p_weight = 0.3", "p_weight = 7"))
    directory.reload_params(run, said.append)
    assert (
        said[-1].startswith("warning: ")
        and "p_weight" in said[-1]
        and said[-1].endswith("keeping the current parameters")
    )
    assert run.params.p_weight == 0.3 and run.params.selection_pressure == 1.5
    directory.params.write_text(text.replace("evaluation_steps = 2400", "evaluation_steps = 99999"))
    directory.reload_params(run, said.append)
    assert "evaluation_steps = 99999, but task 'auditory-lowpass' has 9600 samples" in said[-1]
    assert run.params.evaluation_steps == 2400 and len(run.param_log) == 1


def test_auditory_lowpass_improves_on_its_first_generation():
    run = Evolution(TASK, task_params(TASK), seed=1)
    run.run(25)
    assert run.history["best_system"][-1] > run.history["best_system"][0]
    assert run.best.system_fitness[0] == max(run.history["best_system"])


def test_the_main_job_evolves_a_working_lowpass_filter_in_nine_of_ten_seeds():
    # with ENS³'s own synapse insertion (p 0.1, sigma 1.0) it was 3 of these 10, 34 of seeds 1-90 (docs/engine.md)
    working = 0
    for seed in range(1, 11):
        run = Evolution(TASK, task_params(TASK), seed)
        run.run(100)
        working += is_lowpass(run.best_module())
    assert working >= 9


def test_save_and_resume_through_the_public_api(tmp_path):
    import ens3

    run = ens3.Evolution(TASK, task_params(TASK, {"population": 10, "evaluation_steps": 600}), seed=2)
    run.run(2)
    run.save(tmp_path / "run.h5")
    again = ens3.Evolution.resume(tmp_path / "run.h5", TASK)
    assert again.generation == 2 and again.task.name == "auditory-lowpass"
    run.run(4)
    again.run(4)
    same_run(run, again)


def test_the_python_api_refuses_what_is_not_a_run_naming_it():
    params = task_params(TASK)
    for args, error, message in (
        (("auditory-lowpass", params, 1), TypeError, "task must be an ens3.task.Task, e.g. tasks.get_task"),
        ((TASK, {"population": 10}, 1), TypeError, "params must be an ens3.params.Params"),
        ((TASK, params, -1), ValueError, "seed must be a non-negative integer, got -1"),
        ((TASK, params, 1.5), ValueError, "seed must be a non-negative integer, got 1.5"),
    ):
        with pytest.raises(error, match=message):
            Evolution(*args)
    run = Evolution(TASK, params, 1)
    for generations in (-1, 2.5, "5", True):
        with pytest.raises(ValueError, match="generations must be a non-negative integer"):
            run.run(generations)


def test_the_book_experiments_improve_on_their_first_generation():
    for name, generations in (("evolved-advanced-auditory", 12), ("tactile", 12), ("sound-direction", 30)):
        task = get_task(name)
        run = Evolution(task, task_params(task, {"population": 20}), seed=1)
        run.run(generations)
        assert run.history["best_raw"][-1] > run.history["best_raw"][0], name


@pytest.mark.slow
def test_tactile_reaches_the_books_fitness_in_its_800_generations():
    # Fig. 5.17: F = 0.6; with ENS³'s own synapse insertion seed 2 stayed at 0.535 (docs/engine.md)
    task = get_task("tactile")
    for seed in (1, 2, 3):
        run = Evolution(task, task_params(task), seed)
        run.run(800)
        assert run.best.raw_fitness[0] >= 0.6, seed


def test_task_signals_carry_the_book_set_up():
    eaa, tactile = get_task("evolved-advanced-auditory"), get_task("tactile")
    assert (len(eaa.buffer), eaa.buffer.rate_hz, eaa.fitness) == (6000, 2000.0, "inverse-mse")
    assert len(eaa.start.hidden) == 1 and len(eaa.start.synapses) == 4  # the principal advanced network
    levels = np.unique(eaa.buffer.inputs)
    assert len(levels) <= 128  # read by the 7-bit ADC
    f = eaa.buffer.labels["frequency_hz"]
    assert (eaa.buffer.targets[f > 400] == -1).all() and (eaa.buffer.targets[f <= 400] == 1).any()
    assert (len(tactile.buffer), tactile.buffer.rate_hz, tactile.fitness) == (25000, 48000.0, "tactile")
    touch = tactile.buffer.labels["touch"]
    np.testing.assert_array_equal(tactile.buffer.targets[:, 0], np.where(touch, 1.0, -1.0))
    assert 0.05 < touch.mean() < 0.4


def test_sound_direction_targets_follow_the_source_side():
    task = get_task("sound-direction")
    side = task.buffer.labels["side"]
    assert (len(task.buffer), task.n_inputs, task.n_outputs) == (7000, 2, 2)
    np.testing.assert_array_equal(
        task.buffer.targets, np.column_stack([np.where(side > 0, 1.0, -1.0), np.where(side < 0, 1.0, -1.0)])
    )
    assert set(side.tolist()) == {-1, 1}  # the source is always somewhere, as in Fig. 5.10b
    changes = np.flatnonzero(np.diff(side) != 0) + 1
    assert len(changes) > 10
    for c in changes:  # the channel on the new side is active right after the change
        near = 0 if side[c] > 0 else 1
        assert task.buffer.inputs[c + 10 : c + 40, near].max() > 0.9


def test_a_population_that_dies_out_stops_the_run_with_a_clear_error_and_the_generation_before_intact(tmp_path):
    """keep_best = 0 lets selection give nobody an offspring; the run stops there instead of failing later."""
    from click.testing import CliRunner

    from ens3.checkpoint import load_checkpoint
    from ens3.cli import main

    out = tmp_path / "run"
    result = CliRunner().invoke(
        main,
        [
            "evolve",
            "auditory-lowpass",
            "--out",
            str(out),
            "--population",
            "2",
            "--set",
            "keep_best=0",
            "--set",
            "evaluation_steps=500",
            "--generations",
            "60",
            "--seed",
            "1",
            "--quiet",
        ],
    )
    assert result.exit_code == 2, result.output
    line = (
        "error: the population died out in generation 9: selection gave no individual an offspring, which "
        f"keep_best = 0 allows. The checkpoint of generation 8 is intact: continue with elitism, ens3 resume {out} "
        "--set keep_best=1\n"
    )
    assert result.stderr == line
    saved = load_checkpoint(out / "checkpoint.h5")
    assert saved.generation == 8 and len(saved.population) >= 1
    resumed = CliRunner().invoke(main, ["resume", str(out), "--set", "keep_best=1", "--generations", "12", "--quiet"])
    assert resumed.exit_code == 0 and load_checkpoint(out / "checkpoint.h5").generation == 12
