"""`ens3 evolve/resume/inspect/export/tasks/plot` as DESIGN.md fixes them, and stopping a run by signal."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ens3 import Ens3Error, NeuroModule
from ens3.checkpoint import load_checkpoint
from ens3.cli import main
from ens3.evolution import Evolution
from ens3.runner import _Stop
from ens3.selection import ranking
from tasks import get_task, task_names

FAST = ["--population", "12", "--set", "evaluation_steps=1200", "--quiet"]


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "lowpass"
    result = invoke("evolve", "auditory-lowpass", "--generations", "4", "--seed", "9", "--out", out, *FAST)
    assert result.exit_code == 0, result.stderr
    return out


def _copy_run(run_dir: Path, to: Path) -> Path:
    """A copy of the module's run directory that a test may continue or edit."""
    to.mkdir()
    for name in ("checkpoint.h5", "params.toml"):
        (to / name).write_bytes((run_dir / name).read_bytes())
    return to


def test_evolve_writes_a_run_directory(run_dir):
    assert sorted(p.name for p in run_dir.iterdir()) == ["best.json", "checkpoint.h5", "params.toml"]
    c = load_checkpoint(run_dir / "checkpoint.h5")
    assert (c.generation, c.seed, c.task, c.params["population"], c.params["evaluation_steps"]) == (
        4,
        9,
        "auditory-lowpass",
        12,
        1200,
    )
    assert all(len(v) == 4 for v in c.history.values())
    best = NeuroModule.load(run_dir / "best.json")
    assert best.meta["system_fitness"] == pytest.approx(float(c.best.system_fitness[0]))
    assert "population = 12" in (run_dir / "params.toml").read_text()


def test_best_json_is_rewritten_only_when_the_best_changes(tmp_path, monkeypatch):
    from ens3.runner import RunDirectory
    from ens3.task import task_params

    task = get_task("auditory-lowpass")
    run = Evolution(task, task_params(task, {"population": 12, "evaluation_steps": 1200}), seed=9)
    directory, writes = RunDirectory(tmp_path), []
    save = NeuroModule.save
    monkeypatch.setattr(NeuroModule, "save", lambda self, path: (writes.append(run.generation), save(self, path)))
    for _ in range(12):
        run.step()
        directory.save(run)
        assert NeuroModule.load(directory.best).meta["id"] == int(run.best.ids[0])
    best = run.history["best_system"]
    improved = [g for g in range(1, 13) if g == 1 or best[g - 1] > max(best[: g - 1])]
    assert writes == improved and len(writes) < 12, (writes, improved)
    directory.best.unlink()  # a best.json the user removed comes back with the next checkpoint
    run.step()
    directory.save(run)
    assert directory.best.exists()


def test_evolved_networks_carry_the_rate_they_were_evolved_at(run_dir, tmp_path):
    # so that `ens3 analyze` needs no --rate for them: the buffer's 48 kHz, kept in the checkpoint for export
    assert load_checkpoint(run_dir).network_rate_hz == 48000.0
    assert NeuroModule.load(run_dir / "best.json").meta["rate_hz"] == 48000.0
    for network in (run_dir / "best.json", run_dir, run_dir / "checkpoint.h5"):  # a run stands for its best network
        result = invoke("analyze", "freq-response", network, "--json")
        assert result.exit_code == 0, result.stderr
    exported = tmp_path / "rank2.json"
    assert invoke("export", run_dir, "--individual", "rank:2", "--format", "json", "-o", exported).exit_code == 0
    assert NeuroModule.load(exported).meta["rate_hz"] == 48000.0


def test_a_checkpoint_gives_any_of_its_individuals(run_dir):
    c = load_checkpoint(run_dir)
    assert c.network().meta["id"] == int(c.best.ids[0])
    first = int(ranking(c.population.system_fitness, c.population.ids)[0])  # ties go to the older
    assert c.network("rank:1").meta["id"] == int(c.population.ids[first])
    some = int(c.population.ids[-1])
    assert c.network(f"id:{some}").meta["id"] == some and c.network(f"id:{some}").name.endswith(f"-id{some}")
    for individual, message in (
        (f"rank:{len(c.population) + 1}", f"has ranks 1 to {len(c.population)}"),
        ("id:999999", "no individual with id 999999"),
        ("worst", "use best, rank:K or id:N"),
    ):
        result = invoke("export", run_dir, "--individual", individual, "-o", run_dir.parent / "x.json")
        assert result.exit_code == 2 and message in result.stderr, result.stderr


def test_inspect_json_has_the_contract_fields(run_dir):
    result = invoke("inspect", run_dir, "--json")
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["generation"] == 4 and summary["seed"] == 9
    assert summary["population_size"] == len(load_checkpoint(run_dir / "checkpoint.h5").population)
    assert summary["params"]["population"] == 12 and summary["target_generations"] == 4
    assert set(summary["best"]) >= {"raw_fitness", "system_fitness", "hidden", "synapses"}
    assert len(summary["history"]["best_system"]) == 4
    assert summary["best"]["system_fitness"] == max(summary["history"]["best_system"])
    text = invoke("inspect", run_dir)
    assert "generation 4" in text.stdout and "best: system fitness" in text.stdout


def test_export_best_rank_and_id(run_dir, tmp_path):
    c = load_checkpoint(run_dir / "checkpoint.h5")
    for individual, expected_id in [
        ("best", int(c.best.ids[0])),
        ("rank:1", None),
        (f"id:{int(c.population.ids[-1])}", int(c.population.ids[-1])),
    ]:
        out = tmp_path / "net.json"
        result = invoke("export", run_dir, "--individual", individual, "--format", "json", "-o", out)
        assert result.exit_code == 0, result.stderr
        module = NeuroModule.load(out)
        if expected_id is not None:
            assert module.meta["id"] == expected_id
        else:
            assert module.meta["system_fitness"] == pytest.approx(float(np.max(c.population.system_fitness)))
    result = invoke("export", run_dir, "--individual", "rank:999", "-o", tmp_path / "x.json")
    assert result.exit_code == 2 and "ranks 1 to" in result.stderr
    result = invoke("export", "simple-auditory", "-o", tmp_path / "simple.json")
    assert result.exit_code == 0 and NeuroModule.load(tmp_path / "simple.json").name == "simple-auditory"


def test_resume_continues_to_the_total_and_equals_an_uninterrupted_run(run_dir, tmp_path):
    copy = _copy_run(run_dir, tmp_path / "copy")
    result = invoke("resume", copy, "--generations", "6", "--quiet")
    assert result.exit_code == 0, result.stderr
    whole = tmp_path / "whole"
    assert (
        invoke("evolve", "auditory-lowpass", "--generations", "6", "--seed", "9", "--out", whole, *FAST).exit_code == 0
    )
    a, b = load_checkpoint(copy / "checkpoint.h5"), load_checkpoint(whole / "checkpoint.h5")
    assert a.generation == b.generation == 6
    np.testing.assert_array_equal(a.population.weights, b.population.weights)
    np.testing.assert_array_equal(a.history["best_system"], b.history["best_system"])
    np.testing.assert_array_equal(a.history["population"], b.history["population"])


def test_resume_without_generations_goes_on_to_the_runs_own_total(run_dir, tmp_path):
    copy = _copy_run(run_dir, tmp_path / "copy")
    before = (copy / "params.toml").read_text()
    result = invoke("resume", copy, "--set", "p_weight=0.5")  # evolved with --generations 4: nothing to do
    assert result.exit_code == 0 and "already at generation 4" in result.stderr
    assert (copy / "params.toml").read_text() == before  # nothing changed for a resume that did not run
    run = Evolution.resume(copy, get_task("auditory-lowpass"))
    assert run.target_generations == 4
    run.target_generations = 6  # as if `--generations 6` had been stopped at generation 4
    run.save(copy / "checkpoint.h5")
    assert invoke("resume", copy, "--quiet").exit_code == 0
    c = load_checkpoint(copy / "checkpoint.h5")
    assert (c.generation, c.target_generations) == (6, 6)
    assert invoke("resume", copy, "--generations", "7", "--quiet").exit_code == 0
    assert load_checkpoint(copy / "checkpoint.h5").target_generations == 7


def test_a_checkpoint_file_resumes_with_files_of_its_own(run_dir, tmp_path):
    """Beside a checkpoint not named checkpoint.h5 (`run.save("a.h5")`, a copy), the folder's params.toml and
    best.json belong to something else: they are neither read nor overwritten."""
    folder = tmp_path / "two"
    folder.mkdir()
    (folder / "a.h5").write_bytes((run_dir / "checkpoint.h5").read_bytes())
    (folder / "params.toml").write_text("population = 99\n")
    (folder / "best.json").write_text("my notes")
    result = invoke("resume", folder / "a.h5", "--generations", "5", "--quiet")
    assert result.exit_code == 0, result.stderr
    c = load_checkpoint(folder / "a.h5")
    assert (c.generation, c.params["population"], c.param_log) == (5, 12, [])
    assert (folder / "params.toml").read_text() == "population = 99\n" and (
        folder / "best.json"
    ).read_text() == "my notes"
    assert "population = 12" in (folder / "a.params.toml").read_text()
    assert NeuroModule.load(folder / "a.best.json").meta["system_fitness"] == pytest.approx(
        float(c.best.system_fitness[0])
    )


def test_resume_applies_set_and_params_toml_edits_and_logs_them(run_dir, tmp_path):
    copy = _copy_run(run_dir, tmp_path / "edit")
    params = copy / "params.toml"
    params.write_text(params.read_text().replace("keep_best = 1", "keep_best = 2"))
    result = invoke("resume", copy, "--generations", "5", "--set", "p_weight=0.5", "--quiet")
    assert result.exit_code == 0, result.stderr
    c = load_checkpoint(copy / "checkpoint.h5")
    assert (c.params["keep_best"], c.params["p_weight"]) == (2, 0.5)
    assert [(g, k) for g, k, _, _ in c.param_log] == [(4, "keep_best"), (4, "p_weight")]
    assert "p_weight = 0.5" in params.read_text()


def test_evolve_from_a_config_file_and_default_run_directories(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = tmp_path / "lowpass.toml"
    config.write_text(
        'task = "auditory-lowpass"\nseed = 4\ngenerations = 2\n[params]\npopulation = 10\nevaluation_steps = 600\n'
    )
    for expected in ("auditory-lowpass", "auditory-lowpass-2"):
        result = invoke("evolve", config, "--quiet")
        assert result.exit_code == 0, result.stderr
        c = load_checkpoint(tmp_path / "runs" / expected / "checkpoint.h5")
        assert (c.seed, c.generation, c.params["population"]) == (4, 2, 10)
        assert 'task = "auditory-lowpass"' in c.task_config
    result = invoke("evolve", config, "--out", tmp_path / "runs" / "auditory-lowpass", "--quiet")
    assert result.exit_code == 2 and "already holds a run" in result.stderr


def test_resuming_a_checkpoint_of_an_unknown_task_names_the_file(run_dir, tmp_path):
    import h5py

    copy = _copy_run(run_dir, tmp_path / "copy")
    with h5py.File(copy / "checkpoint.h5", "a") as f:
        f.attrs["task"] = "nope"
    result = invoke("resume", copy, "--generations", "5")
    assert result.exit_code == 2 and f"error: {copy / 'checkpoint.h5'}: no task named 'nope'" in result.stderr


def test_evolve_prints_its_result_on_stdout_and_its_progress_on_stderr(tmp_path):
    out = tmp_path / "run"
    result = invoke("evolve", "auditory-lowpass", "--generations", "2", "--out", out, *FAST[:-1])  # not --quiet
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("generation 2: best system fitness ") and str(out / "best.json") in result.stdout
    assert f"evolving auditory-lowpass (seed 1, serial) in {out}" in result.stderr
    assert invoke("evolve", "auditory-lowpass", "--generations", "1", "--out", tmp_path / "q", *FAST).stdout == ""


def test_a_run_configuration_may_start_with_a_byte_order_mark(tmp_path):
    config = tmp_path / "bom.toml"
    config.write_bytes('\ufefftask = "auditory-lowpass"\n'.encode())
    params = tmp_path / "params.toml"
    params.write_bytes("\ufeffpopulation = 7\n".encode())
    from ens3.params import load_params

    assert load_params(params).population == 7
    result = invoke("evolve", config, "--generations", "1", "--out", tmp_path / "run", *FAST)
    assert result.exit_code == 0, result.stderr


def test_evolve_never_overwrites_what_out_holds(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "best.json").write_text("notes")
    (tmp_path / "afile").write_text("x")
    for out, message in (
        (mine, "holds best.json, which the run would overwrite"),
        ("", "--out is empty"),
        (tmp_path / "afile", "is a file, not a directory"),
    ):
        result = invoke("evolve", "auditory-lowpass", "--generations", "1", "--out", out, *FAST)
        assert result.exit_code == 2 and message in result.stderr, result.stderr
    assert [p.name for p in mine.iterdir()] == ["best.json"] and (mine / "best.json").read_text() == "notes"
    assert not (tmp_path / "checkpoint.h5").exists() and not Path("checkpoint.h5").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["evolve", "no-such-task"], "no task named 'no-such-task'"),
        (["evolve", "auditory-lowpass", "--set", "p_weight=2"], "p_weight must be a number in [0, 1], got 2"),
        (["evolve", "auditory-lowpass", "--set", "polulation=3"], "did you mean 'population'"),
        (["evolve", "auditory-lowpass", "--set", "novalue"], "novalue"),
        (["evolve", "auditory-lowpass", "--set", "evaluation_steps=99999"], "has 9600 samples"),
        (["evolve", "auditory-lowpass", "--set", "max_hidden=1000000"], "max_hidden must be an integer in [0, 100]"),
        (
            ["evolve", "auditory-lowpass", "--population", "99999999999999999999999"],
            "--population 99999999999999999999999: population must be an integer in [1, 10000]",
        ),
        (["evolve", "{tmp}/missing.toml"], "no such run configuration"),
        (["evolve", "{bad_toml}"], "unknown key(s) colour"),
        (["evolve", "{no_task}"], 'no task; add a line such as task = "auditory-lowpass"'),
        (["evolve", "{task_number}"], "task must be a task's name, got 5"),
        (["evolve", "{unknown_task}"], "unknown_task.toml: no task named 'nope'"),
        (["resume", "{tmp}"], "checkpoint"),
        (["inspect", "{garbage}"], "garbage.h5"),
        (["resume", "{garbage}"], "garbage.h5"),
        (["export", "{garbage}", "-o", "{tmp}/x.json"], "garbage.h5"),
        (["plot", "{garbage}"], "garbage.h5"),
        (["evolve", "auditory-lowpass", "--out", "{garbage}/run"], "cannot create the run directory"),
    ],
    ids=[
        "task",
        "range",
        "typo",
        "no-equals",
        "too-many-steps",
        "max-hidden-huge",
        "population-huge",
        "missing-config",
        "bad-config",
        "config-without-task",
        "config-task-not-a-name",
        "config-unknown-task",
        "empty-dir",
        "garbage",
        "resume-garbage",
        "export-garbage",
        "plot-garbage",
        "out-under-a-file",
    ],
)
def test_user_errors_exit_2_with_one_line(tmp_path, args, message, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_text('task = "auditory-lowpass"\ncolour = "red"\n')
    (tmp_path / "no_task.toml").write_text("seed = 3\n")
    (tmp_path / "task_number.toml").write_text("task = 5\n")
    (tmp_path / "unknown_task.toml").write_text('task = "nope"\n')
    garbage = tmp_path / "garbage.h5"
    garbage.write_bytes(b"not a checkpoint at all")
    names = {
        "tmp": tmp_path,
        "bad_toml": tmp_path / "bad.toml",
        "garbage": garbage,
        "no_task": tmp_path / "no_task.toml",
        "task_number": tmp_path / "task_number.toml",
        "unknown_task": tmp_path / "unknown_task.toml",
    }
    result = (
        invoke(*[a.format(**names) for a in args], "--quiet")
        if args[0] in ("evolve", "resume")
        else invoke(*[a.format(**names) for a in args])
    )
    assert result.exit_code == 2, (result.exit_code, result.stderr, result.exception)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert garbage.read_bytes() == b"not a checkpoint at all"
    assert not (tmp_path / "runs").exists()  # a refused run leaves no run directory behind


def test_tasks_and_plot(run_dir, tmp_path):
    result = invoke("tasks")
    assert result.exit_code == 0 and result.stdout.startswith("auditory-lowpass")
    listed = {line.split()[0]: line.split(maxsplit=1)[1] for line in result.stdout.splitlines()}
    assert listed == {name: get_task(name).summary for name in task_names()}  # what a built task says it is
    assert json.loads(invoke("tasks", "--json").stdout) == listed
    png = tmp_path / "history.png"
    result = invoke("plot", run_dir, "-o", png)
    assert result.exit_code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    for name in ("history.txt", "history"):
        result = invoke("plot", run_dir, "-o", tmp_path / name)
        assert result.exit_code == 2 and "a figure is written as png" in result.output


def _start(out: Path) -> subprocess.Popen:
    command = [sys.executable, "-m", "ens3.cli", "evolve", "auditory-lowpass", "--out", str(out), *FAST]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_generation(out: Path, proc: subprocess.Popen, generation: int = 2) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if load_checkpoint(out / "checkpoint.h5").generation >= generation:
                return
        except (OSError, Ens3Error):  # not written yet, or being replaced
            pass
        time.sleep(0.05)
    raise AssertionError(f"no checkpoint of generation {generation}: {proc.communicate()}")


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_at_the_generation_boundary_with_a_checkpoint(tmp_path, signum):
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for_generation(out, proc)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0, stderr
    c = load_checkpoint(out / "checkpoint.h5")
    assert f"stopped at generation {c.generation}; continue with: ens3 resume {out}" in stderr
    assert len(c.history["best_system"]) == c.generation >= 2


def test_a_second_ctrl_c_stops_at_once():
    stop = _Stop()
    stop(signal.SIGINT, None)
    assert stop.requested
    with pytest.raises(KeyboardInterrupt):
        stop(signal.SIGINT, None)


def test_stopping_at_once_leaves_the_last_checkpoint(tmp_path, monkeypatch):
    """What a second Ctrl-C does: KeyboardInterrupt mid-generation, exit 130, the last checkpoint intact."""
    real_step = Evolution.step

    def step(self):
        if self.generation == 2:
            raise KeyboardInterrupt
        return real_step(self)

    monkeypatch.setattr(Evolution, "step", step)
    out = tmp_path / "run"
    result = invoke("evolve", "auditory-lowpass", "--out", out, *FAST)
    assert result.exit_code == 130
    assert f"stopped at once; the checkpoint of generation 2 is intact: ens3 resume {out}" in result.stderr
    assert load_checkpoint(out / "checkpoint.h5").generation == 2
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]


def _count_saves(monkeypatch) -> list[int]:
    """The generations whose checkpoints ``ens3 evolve`` writes from now on."""
    import ens3.runner

    saved: list[int] = []
    real_save = ens3.runner.save_checkpoint

    def save(path, checkpoint):
        saved.append(checkpoint.generation)
        real_save(path, checkpoint)

    monkeypatch.setattr(ens3.runner, "save_checkpoint", save)
    return saved


def _same_run(a, b) -> bool:
    clock = ("wall_s", "evaluation_s", "evaluations_per_s")
    return (
        a.generation == b.generation
        and all(np.array_equal(a.history[k], b.history[k]) for k in a.history if k not in clock)
        and all(
            np.array_equal(getattr(a.population, k), getattr(b.population, k), equal_nan=True)
            for k in ("ids", "ages", "offspring", "raw_fitness", "weights", "connected")
        )
    )


def test_a_checkpoint_interval_writes_only_the_last_generation_and_the_same_run(tmp_path, monkeypatch):
    saved = _count_saves(monkeypatch)
    every = invoke("evolve", "auditory-lowpass", "--out", tmp_path / "every", "--generations", "4", *FAST)
    assert every.exit_code == 0 and saved == [1, 2, 3, 4]
    saved.clear()
    rare = invoke(
        "evolve",
        "auditory-lowpass",
        "--out",
        tmp_path / "rare",
        "--generations",
        "4",
        "--checkpoint-interval",
        "3600",
        *FAST,
    )
    assert rare.exit_code == 0 and saved == [4]
    assert _same_run(
        load_checkpoint(tmp_path / "rare" / "checkpoint.h5"), load_checkpoint(tmp_path / "every" / "checkpoint.h5")
    )
    saved.clear()
    resumed = invoke("resume", tmp_path / "rare", "--generations", "7", "--checkpoint-interval", "3600", "--quiet")
    assert resumed.exit_code == 0 and saved == [7]


def test_a_run_configuration_sets_the_checkpoint_interval_and_the_command_line_overrides_it(tmp_path, monkeypatch):
    config = tmp_path / "run.toml"
    config.write_text('task = "auditory-lowpass"\ngenerations = 3\ncheckpoint_interval = 3600\n')
    saved = _count_saves(monkeypatch)
    assert invoke("evolve", config, "--out", tmp_path / "a", *FAST).exit_code == 0 and saved == [3]
    saved.clear()
    assert invoke("evolve", config, "--out", tmp_path / "b", "--checkpoint-interval", "0", *FAST).exit_code == 0
    assert saved == [1, 2, 3]
    for bad in ("-1", '"often"', "nan", "true"):
        config.write_text(f'task = "auditory-lowpass"\ncheckpoint_interval = {bad}\n')
        result = invoke("evolve", config, "--out", tmp_path / "c", "--quiet")
        assert result.exit_code == 2 and "checkpoint_interval must be a number of seconds" in result.stderr, bad


def test_the_note_on_checkpoint_time_comes_once_after_twenty_generations_when_saving_takes_longer():
    from ens3.runner import _Clock

    said: list[str] = []
    clock = _Clock(hint=True)
    clock.add(5.0, 0.001, said.append)  # the first generation (kernels loading) does not count
    for _ in range(19):
        clock.add(0.001, 0.004, said.append)
    assert said == []
    clock.add(0.001, 0.004, said.append)
    assert len(said) == 1 and "takes 80% of this run's time; --checkpoint-interval 1" in said[0]
    for _ in range(30):
        clock.add(0.001, 0.004, said.append)
    assert len(said) == 1
    quiet, cheap = _Clock(hint=False), _Clock(hint=True)
    for _ in range(40):
        quiet.add(0.001, 0.004, said.append)
        cheap.add(0.004, 0.001, said.append)
    assert len(said) == 1


def test_ens3_evolve_suggests_the_checkpoint_interval_when_saving_dominates(tmp_path, monkeypatch):
    import ens3.runner

    real_save = ens3.runner.save_checkpoint

    def slow_save(path, checkpoint):  # a slow disk: saving certainly takes longer than the fast generations
        time.sleep(0.02)
        real_save(path, checkpoint)

    monkeypatch.setattr(ens3.runner, "save_checkpoint", slow_save)
    loud = [a for a in FAST if a != "--quiet"]
    every = invoke("evolve", "auditory-lowpass", "--out", tmp_path / "a", "--generations", "24", *loud)
    assert every.exit_code == 0 and every.stderr.count("--checkpoint-interval 1 writes it") == 1
    rare = invoke(
        "evolve",
        "auditory-lowpass",
        "--out",
        tmp_path / "b",
        "--generations",
        "24",
        "--checkpoint-interval",
        "3600",
        *loud,
    )
    assert rare.exit_code == 0 and "--checkpoint-interval 1" not in rare.stderr


def test_a_checkpoint_interval_still_writes_the_generation_a_stop_or_a_failure_ends_at(tmp_path, monkeypatch):
    from ens3.backends import EvaluationFailed

    real_step = Evolution.step

    def step(self):
        if self.generation == 2 and self.seed == 1:
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C during generation 3: the run stops after it
        if self.generation == 3 and self.seed == 2:
            raise EvaluationFailed("a worker died")
        return real_step(self)

    monkeypatch.setattr(Evolution, "step", step)
    saved = _count_saves(monkeypatch)
    stopped = invoke(
        "evolve",
        "auditory-lowpass",
        "--out",
        tmp_path / "stopped",
        "--seed",
        "1",
        "--checkpoint-interval",
        "3600",
        *FAST,
    )
    assert stopped.exit_code == 0 and saved == [3], stopped.stderr
    assert f"stopped at generation 3; continue with: ens3 resume {tmp_path / 'stopped'}" in stopped.stderr
    saved.clear()
    failed = invoke(
        "evolve",
        "auditory-lowpass",
        "--out",
        tmp_path / "failed",
        "--seed",
        "2",
        "--checkpoint-interval",
        "3600",
        *FAST,
    )
    assert failed.exit_code == 3 and saved == [3]
    assert "generation 4 could not be evaluated" in failed.stderr
    assert "checkpoint of generation 3 is intact" in failed.stderr


def _evolve_failing_at_save(tmp_path, monkeypatch, failure: BaseException, generation: int = 3):
    """``ens3 evolve`` whose save of ``generation`` raises ``failure`` (as a full disk or a Ctrl-C there would)."""
    import ens3.runner

    real_save = ens3.runner.save_checkpoint

    def save(path, checkpoint):
        if checkpoint.generation == generation:
            raise failure
        real_save(path, checkpoint)

    monkeypatch.setattr(ens3.runner, "save_checkpoint", save)
    out = tmp_path / "run"
    return out, invoke("evolve", "auditory-lowpass", "--out", out, *FAST)


SLOW_START = """
import sys, time
import ens3.cli.config
from ens3.cli import main

def load_config(source):
    print("loading", flush=True)
    time.sleep(60)

ens3.cli.config.load_config = load_config
main(["evolve", "auditory-lowpass", "--out", sys.argv[1]])
"""


def test_sigterm_while_the_run_starts_is_one_line_and_leaves_nothing(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-c", SLOW_START, str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline() == "loading\n"
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and stderr.strip().endswith(
        "interrupted; files are written only when complete, so none was left half-written"
    ), stderr
    assert not out.exists()


def test_a_run_stopped_before_its_first_checkpoint_leaves_nothing_behind(tmp_path, monkeypatch):
    """Nothing to resume: the run directory it made goes again, so that the same command can be given again."""
    out, result = _evolve_failing_at_save(tmp_path, monkeypatch, OSError(28, "No space left on device"), generation=1)
    assert result.exit_code == 3 and "No checkpoint was written" in result.stderr
    assert not out.exists()
    monkeypatch.undo()
    result = invoke("evolve", "auditory-lowpass", "--generations", "1", "--out", out, *FAST)
    assert result.exit_code == 0 and load_checkpoint(out).generation == 1


def test_stopping_at_once_while_saving_names_the_checkpoint_on_disk(tmp_path, monkeypatch):
    """A second Ctrl-C during the save of generation 3: generation 3 was evolved but the file holds 2."""
    out, result = _evolve_failing_at_save(tmp_path, monkeypatch, KeyboardInterrupt())
    assert result.exit_code == 130
    assert f"stopped at once; the checkpoint of generation 2 is intact: ens3 resume {out}" in result.stderr
    assert load_checkpoint(out / "checkpoint.h5").generation == 2


@pytest.mark.parametrize(
    "failure",
    [
        OSError(28, "No space left on device"),
        RuntimeError(
            "Disable slist on flush dest failure failed (file write failed: time = …, filename = 'x', file "
            "descriptor = 3, errno = 28, error message = 'No space left on device', buf = 0x5, total write "
            "size = 109)"
        ),  # how h5py reports a full disk while it closes the file
    ],
    ids=["oserror", "h5py"],
)
def test_a_full_disk_stops_the_run_with_the_last_checkpoint_intact(tmp_path, monkeypatch, failure):
    """The checkpoint of generation 3 cannot be written: exit 3, one line naming the file, the reason and the
    checkpoint that is on disk; the run resumes from it once the disk has room."""
    out, result = _evolve_failing_at_save(tmp_path, monkeypatch, failure)
    assert result.exit_code == 3, (result.stderr, result.exception)
    assert result.stderr.strip() == (
        f"error: could not write {out / 'checkpoint.h5'}: No space left on device. The "
        f"checkpoint of generation 2 is intact: once the disk has room, ens3 resume {out}"
    )
    assert load_checkpoint(out / "checkpoint.h5").generation == 2
    monkeypatch.undo()  # the disk has room again
    assert invoke("resume", out, "--generations", "4", "--quiet").exit_code == 0
    assert load_checkpoint(out / "checkpoint.h5").generation == 4


@pytest.mark.parametrize(
    "command", [["export", "{run}", "--format", "json", "-o", "{out}"], ["plot", "{run}"]], ids=["export", "plot"]
)
def test_a_file_that_cannot_be_written_is_one_line_and_the_old_one_stays(run_dir, tmp_path, monkeypatch, command):
    import ens3.files

    run = _copy_run(run_dir, tmp_path / "run")
    out = tmp_path / "best.json" if command[0] == "export" else run / "history.png"
    out.write_text("what the user had")

    def full(tmp, path):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(ens3.files, "move_into_place", full)
    result = invoke(*[a.format(run=run, out=out) for a in command])
    assert result.exit_code == 2, (result.stderr, result.exception)
    assert result.stderr.strip() == f"error: {out}: No space left on device"
    assert out.read_text() == "what the user had"
    assert not [p for p in os.listdir(out.parent) if ".tmp" in p]


def test_a_run_that_is_being_evolved_cannot_be_resumed_beside_it(run_dir, tmp_path):
    from ens3.runner import exclusive

    run = _copy_run(run_dir, tmp_path / "run")
    before = (run / "checkpoint.h5").read_bytes()
    with exclusive(run):  # as the process evolving it holds it
        result = invoke("resume", run, "--generations", "6", "--quiet")
        assert result.exit_code == 2
        assert result.stderr.strip() == (
            f"error: {run} is being evolved by another process (ens3 evolve or resume); "
            "stop that one first (Ctrl-C), or wait for it to finish"
        )
    assert (run / "checkpoint.h5").read_bytes() == before
    assert invoke("resume", run, "--generations", "6", "--quiet").exit_code == 0  # released with its holder


def test_every_shipped_run_configuration_loads():
    from ens3.cli.config import load_config

    configs = sorted((Path(__file__).resolve().parent.parent / "runs").glob("*.toml"))
    assert configs
    for path in configs:
        config = load_config(str(path))
        assert config.task.name == path.stem and config.generations


@pytest.mark.slow
def test_kill_9_leaves_a_run_that_resumes(tmp_path):
    """SIGKILL at any moment leaves the last checkpoint loadable, and the run continues from it."""
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for_generation(out, proc, 3)
    racing = invoke("resume", out, "--quiet")  # while it runs: refused, not raced
    assert racing.exit_code == 2 and "is being evolved by another process" in racing.stderr, racing.stderr
    proc.kill()
    proc.communicate(timeout=60)
    killed_at = load_checkpoint(out / "checkpoint.h5").generation
    assert killed_at >= 3
    (out / f".checkpoint.h5.{proc.pid}.0123abcd.tmp").write_bytes(b"\x89HDF half")  # as if killed mid-save
    result = invoke("resume", out, "--generations", str(killed_at + 2))
    assert result.exit_code == 0, result.stderr
    assert f"removed .checkpoint.h5.{proc.pid}.0123abcd.tmp" in result.stderr
    c = load_checkpoint(out / "checkpoint.h5")
    assert c.generation == killed_at + 2 and len(c.history["best_system"]) == killed_at + 2
    assert sorted(p.name for p in out.iterdir()) == ["best.json", "checkpoint.h5", "params.toml"]


def test_resume_keeps_an_invalid_params_edit_for_the_user_to_fix(run_dir, tmp_path):
    copy = _copy_run(run_dir, tmp_path / "bad-edit")
    params = copy / "params.toml"
    params.write_text(params.read_text().replace("p_weight = 0.3", "p_weight = 3"))
    edited = params.read_text()
    result = invoke("resume", copy, "--generations", "5", "--quiet")
    assert result.exit_code == 0
    assert "warning: " in result.stderr and "keeping the current parameters" in result.stderr
    assert params.read_text() == edited  # not overwritten
    assert load_checkpoint(copy / "checkpoint.h5").params["p_weight"] == 0.3
