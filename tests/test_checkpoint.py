"""HDF5 checkpoints: exact round trips, reading with h5py alone, every refusal, atomic writes."""

from __future__ import annotations

import contextlib
import errno
import io
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import ens3.checkpoint as ck
from ens3.checkpoint import (
    HISTORY_COLUMNS,
    INT_COLUMNS,
    Checkpoint,
    find_checkpoint,
    load_checkpoint,
    restore_rng,
    save_checkpoint,
)
from ens3.errors import CheckpointError
from ens3.params import Params
from ens3.population import ARRAYS, Population
from tasks import load_module

ROOT = Path(__file__).resolve().parents[1]


def make_population(copies: int = 12, seed: int = 1) -> Population:
    pop = Population.from_module(load_module("advanced-auditory"), copies, 5)
    rng = np.random.default_rng(seed)
    pop.ids[:] = rng.permutation(1000)[:copies]
    pop.parent_ids[:] = rng.integers(-1, 500, copies)
    pop.ages[:] = rng.integers(0, 30, copies)
    pop.offspring[:] = rng.integers(0, 4, copies)
    pop.raw_fitness[:] = rng.normal(size=copies)
    pop.raw_fitness[0] = np.nan  # not yet evaluated
    pop.system_fitness[:] = pop.raw_fitness - 0.01 * pop.n_hidden
    pop.alive[:, -1] = rng.random(copies) < 0.5
    pop.bias[:] = rng.normal(size=pop.bias.shape)
    pop.decay[:] = rng.random(pop.decay.shape)
    pop.neuron_fixed[:, 0] = True
    pop.weights[:] = rng.normal(size=pop.weights.shape)
    pop.connected[:] = rng.random(pop.connected.shape) < 0.3
    pop.synapse_fixed[:] = pop.connected & (rng.random(pop.connected.shape) < 0.2)
    return pop


def make_checkpoint(generation: int = 9, rng: np.random.Generator | None = None) -> Checkpoint:
    if rng is None:
        rng = np.random.default_rng(7)
        rng.normal(size=13)  # advanced a bit
    pop = make_population()
    history = {
        column: np.arange(40, 40 + generation, dtype=np.int64)
        if column in INT_COLUMNS
        else np.linspace(0.0, 1.0, generation) + k
        for k, column in enumerate(HISTORY_COLUMNS)
    }
    return Checkpoint(
        task="advanced-auditory",
        task_config='[task]\nname = "advanced-auditory"\n# σ_w 1.0\n',
        seed=7,
        generation=generation,
        next_id=1234,
        rng_state=rng.bit_generator.state,
        params=Params(selection_pressure=0.6, selection="rank", keep_best=2).to_dict(),
        population=pop,
        history=history,
        best=pop.take([3]),
        best_generation=4,
        param_log=[(2, "selection_pressure", "0.55", "0.6"), (5, "selection", '"poisson"', '"rank"')],
        network_rate_hz=48000.0,
    )


def assert_population_equal(a: Population, b: Population) -> None:
    assert (a.n_inputs, a.n_outputs, a.labels) == (b.n_inputs, b.n_outputs, b.labels)
    assert isinstance(b.n_inputs, int) and isinstance(b.labels[0], str)
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert type(y) is np.ndarray, name
        assert y.dtype == x.dtype and y.shape == x.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)


@pytest.fixture
def saved(tmp_path) -> tuple[Path, Checkpoint]:
    c = make_checkpoint()
    path = tmp_path / "checkpoint.h5"
    save_checkpoint(path, c)
    return path, c


def test_round_trip_is_exact(saved):
    path, c = saved
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    r = load_checkpoint(path)
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before  # read-only
    assert (r.task, r.task_config, r.seed, r.generation, r.next_id) == (c.task, c.task_config, 7, 9, 1234)
    assert (r.best_generation, r.ens3_version) == (4, c.ens3_version)
    assert r.created and r.updated
    assert_population_equal(c.population, r.population)
    assert r.population.ids.dtype == np.int64 and r.population.raw_fitness.dtype == np.float64
    assert r.population.alive.dtype == bool and r.population.weights.flags.writeable
    assert_population_equal(c.best, r.best)
    assert list(r.history) == list(c.history)
    for name, column in c.history.items():
        assert r.history[name].dtype == column.dtype
        np.testing.assert_array_equal(r.history[name], column)
    assert r.params == c.params and list(r.params) == list(c.params)
    assert {k: type(v) for k, v in r.params.items()} == {k: type(v) for k, v in c.params.items()}
    assert type(r.params["decay"]) is bool and type(r.params["population"]) is int
    assert type(r.params["limit_weight"]) is float and type(r.params["selection"]) is str
    assert r.param_log == c.param_log
    assert all(type(g) is int for g, *_ in r.param_log)
    assert r.rng_state == c.rng_state
    assert r.network_rate_hz == 48000.0 and type(r.network_rate_hz) is float


def test_restored_rng_continues_identically(tmp_path):
    original = np.random.default_rng(7)
    original.normal(size=101)
    original.integers(0, 10, size=3)
    path = tmp_path / "checkpoint.h5"
    save_checkpoint(path, make_checkpoint(rng=original))
    state = load_checkpoint(path).rng_state
    assert state["state"]["state"] > 2**64  # a 128-bit PCG64 state survives exactly
    restored = np.random.Generator(np.random.PCG64())
    restored.bit_generator.state = state
    helper = restore_rng(state)  # builds the bit generator the state names
    expected = original.normal(size=50)
    np.testing.assert_array_equal(restored.normal(size=50), expected)
    np.testing.assert_array_equal(helper.normal(size=50), expected)
    np.testing.assert_array_equal(restored.poisson(3.0, size=20), original.poisson(3.0, size=20))


def test_other_bit_generators_survive(tmp_path):
    for bit_generator in (np.random.MT19937, np.random.Philox, np.random.SFC64):
        original = np.random.Generator(bit_generator(3))
        original.random(7)
        path = tmp_path / f"{bit_generator.__name__}.h5"
        save_checkpoint(path, make_checkpoint(rng=original))
        restored = restore_rng(load_checkpoint(path).rng_state)
        np.testing.assert_array_equal(original.random(20), restored.random(20))


def test_edge_cases_round_trip(tmp_path):
    c = make_checkpoint(generation=0)
    c.history = {name: column[:0] for name, column in c.history.items()}
    c.best, c.best_generation, c.param_log, c.task_config = None, -1, [], ""
    c.network_rate_hz = None  # a simulator task's, or a checkpoint written before the attribute existed
    c.population = c.population.take([])
    c.seed = 2**100 + 5  # numpy accepts seeds of any size
    c.created = "2024-01-02T03:04:05+00:00"
    path = tmp_path / "checkpoint.h5"
    save_checkpoint(path, c)
    r = load_checkpoint(path)
    assert r.best is None and r.best_generation == -1 and r.param_log == [] and r.params == c.params
    assert r.network_rate_hz is None
    with h5py.File(path) as f:
        assert "network_rate_hz" not in f.attrs
    assert len(r.population) == 0 and r.population.weights.shape == (0, 7, 7)
    assert r.seed == 2**100 + 5 and r.created == "2024-01-02T03:04:05+00:00"
    assert list(r.history) == list(c.history) and all(len(v) == 0 for v in r.history.values())
    big = make_checkpoint()
    big.task_config = "x = 1\n" * 100_000  # a large configuration is still one attribute
    save_checkpoint(path, big)
    assert load_checkpoint(path).task_config == big.task_config


def test_readable_with_h5py_alone(saved):
    path, c = saved
    with h5py.File(path, "r") as f:
        assert f.attrs["schema"] == "ens3.checkpoint" and f.attrs["version"] == 2
        assert f.attrs["task"] == "advanced-auditory" and f.attrs["generation"] == 9
        assert f.attrs["best_generation"] == 4 and f.attrs["next_id"] == 1234
        np.testing.assert_array_equal(f["best/weights"][0], c.best.weights[0])
        np.testing.assert_array_equal(f["population/raw_fitness"][()], c.population.raw_fitness)
        assert list(f["population/labels"].asstr()[()]) == c.population.labels
        assert list(f["history"].attrs["columns"]) == list(c.history)
        np.testing.assert_array_equal(f["history/best_system"][()], c.history["best_system"])
        assert f["history/population"].dtype == np.int64
        assert f["params"].attrs["selection_pressure"] == 0.6 and bool(f["params"].attrs["decay"]) is False
        assert list(f["param_log/key"].asstr()[()]) == ["selection_pressure", "selection"]
        assert '"bit_generator": "PCG64"' in f["rng"].attrs["state"]
        seen: list[h5py.Dataset] = []
        f.visititems(lambda name, obj: seen.append(obj) if isinstance(obj, h5py.Dataset) else None)
        assert seen and all(d.dtype.kind in "biufO" for d in seen)  # plain numbers and strings only
        # the HDF5 types h5py itself writes: variable-length UTF-8 strings, 64-bit numbers, booleans as h5py's enum
        for obj, name in ((f, "task"), (f["rng"], "state"), (f["history"], "columns"), (f["params"], "selection")):
            info = h5py.check_string_dtype(obj.attrs.get_id(name).dtype)
            assert info is not None and (info.encoding, info.length) == ("utf-8", None), name
        assert f["population/labels"].dtype == h5py.string_dtype("utf-8")
        assert (
            f.attrs.get_id("generation").dtype == np.int64
            and f["params"].attrs.get_id("selection_pressure").dtype == np.float64
        )
        assert f["params"].attrs.get_id("decay").dtype == np.bool_ and f["population/connected"].dtype == np.bool_
        assert f["population/weights"].chunks is None and f["population/weights"].compression is None


def test_documented_h5py_example_runs(saved, capsys):
    path, c = saved
    doc = (ROOT / "docs" / "checkpoint-format.md").read_text(encoding="utf-8")
    example = doc.split("```python\n")[-1].split("```")[0]
    scope: dict = {}
    exec(example.replace("runs/demo/checkpoint.h5", str(path)), scope)
    assert list(scope["history"]) == list(c.history)
    assert scope["params"] == c.params and type(scope["params"]["decay"]) is bool
    assert scope["rng"].bit_generator.state == c.rng_state
    assert "generation 9" in capsys.readouterr().out


def test_find_checkpoint(saved, tmp_path):
    path, _ = saved
    assert find_checkpoint(tmp_path) == path
    assert find_checkpoint(path) == path
    assert find_checkpoint(tmp_path / "other.h5") == tmp_path / "other.h5"  # a file path is taken as it is
    empty = tmp_path / "empty-run"
    empty.mkdir()
    with pytest.raises(CheckpointError, match=r"empty-run: no checkpoint\.h5 in this directory"):
        find_checkpoint(empty)
    assert load_checkpoint(tmp_path).generation == 9  # a run directory also loads


# --- refusals ---------------------------------------------------------------------------------------


def refused(path: Path, pattern: str) -> str:
    before = path.read_bytes()
    with pytest.raises(CheckpointError, match=pattern) as info:
        load_checkpoint(path)
    assert path.read_bytes() == before  # never modified
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    return message


def test_refuses_missing_file(tmp_path):
    path = tmp_path / "nope.h5"
    with pytest.raises(CheckpointError, match=r"nope\.h5: no such checkpoint file"):
        load_checkpoint(path)
    assert not path.exists()  # not created


def test_refuses_garbage(tmp_path):
    path = tmp_path / "garbage.h5"
    path.write_bytes(b"this is not HDF5 at all\x00\x01\x02" * 40)
    refused(path, r"garbage\.h5: not an HDF5 file, so not an ens3 checkpoint")
    path.write_bytes(b"")
    refused(path, r"garbage\.h5: an empty file, not a checkpoint")


def test_refuses_truncated_checkpoint(saved, tmp_path):
    path, _ = saved
    data = path.read_bytes()
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(data[: len(data) // 2])
    message = refused(truncated, r"truncated\.h5: a damaged or truncated HDF5 file")
    assert "intact copy" in message


def test_refuses_foreign_hdf5(tmp_path):
    path = tmp_path / "foreign.h5"
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(5)
    refused(path, r"foreign\.h5: an HDF5 file but not an ens3 checkpoint \(no schema attribute")
    with h5py.File(path, "a") as f:
        f.attrs["schema"] = "other.tool"
    refused(path, r"not an ens3 checkpoint \(schema 'other\.tool'")


@pytest.mark.parametrize(("version", "age"), [(0, "older"), (3, "newer")])
def test_refuses_other_versions(saved, version, age):
    path, _ = saved
    with h5py.File(path, "a") as f:
        f.attrs["version"] = np.int64(version)
    message = refused(path, rf"checkpoint format version {version} \(written by an? {age} ens3")
    assert "reads versions 1 to 2 only" in message


def test_reads_version_1_which_has_no_symmetric_parameter(saved):
    path, c = saved
    with h5py.File(path, "a") as f:
        f.attrs["version"] = np.int64(1)
        del f["params"].attrs["symmetric"]
    assert load_checkpoint(path).params == {**c.params, "symmetric": False}
    with h5py.File(path, "a") as f:  # version 2 needs it
        f.attrs["version"] = np.int64(2)
    refused(path, r"damaged checkpoint: 'params' has no attribute symmetric")


@pytest.mark.parametrize(
    ("damage", "pattern"),
    [
        (lambda f: f.__delitem__("population/weights"), r"no dataset 'population/weights'"),
        (lambda f: f.__delitem__("history/population"), r"no dataset 'history/population'"),
        (lambda f: f.__delitem__("rng"), r"no group 'rng'"),
        (lambda f: f.attrs.__delitem__("next_id"), r"no attribute 'next_id' on the root"),
        (lambda f: f["population"].attrs.__delitem__("n_inputs"), r"no attribute 'n_inputs' on 'population'"),
        (lambda f: _replace(f, "history/mean_raw", np.zeros(3)), r"'history/mean_raw' has 3 rows but .* generation 9"),
        (
            lambda f: (
                f.__delitem__("history/best_system"),
                f["history"].attrs.__setitem__("columns", [c for c in HISTORY_COLUMNS if c != "best_system"]),
            ),
            r"'history' has no column best_system",
        ),
        (lambda f: f["params"].attrs.__delitem__("population"), r"'params' has no attribute population"),
        (lambda f: f["params"].attrs.__setitem__("population", -5), r"its parameters: population must be an integer"),
        (
            lambda f: _replace(f, "population/ages", np.zeros(5, np.int64)),
            r"'population/ids' has 12 individuals but 'population/ages' has 5",
        ),
        (lambda f: _replace(f, "population/bias", np.zeros((12, 4))), r"'population/bias' has shape \(12, 4\)"),
        (
            lambda f: _replace(f, "population/alive", np.zeros((12, 7))),
            r"'population/alive' holds float64, expected bool",
        ),
        (
            lambda f: _replace(f, "best/ids", np.zeros(2, np.int64)),
            r"'best/ids' has 2 individuals but 'best/parent_ids' has 1",
        ),
        (
            lambda f: f["rng"].attrs.__setitem__("state", "{not json"),
            r"'rng' attribute 'state' is not a usable generator state",
        ),
        (
            lambda f: f.attrs.__setitem__("network_rate_hz", -1.0),
            r"attribute 'network_rate_hz' is -1.0, not a positive number of Hz",
        ),
        (
            lambda f: f.attrs.__setitem__("network_rate_hz", "fast"),
            r"attribute 'network_rate_hz' is 'fast', not a number",
        ),
    ],
)
def test_refuses_damaged_checkpoints(saved, damage, pattern):
    path, _ = saved
    with h5py.File(path, "a") as f:
        damage(f)
    message = refused(path, rf"damaged checkpoint: .*{pattern}")
    assert "intact copy" in message


def _replace(f: h5py.File, name: str, data: np.ndarray) -> None:
    del f[name]
    f[name] = data


# --- atomic writes ----------------------------------------------------------------------------------


def test_failed_save_leaves_previous_checkpoint(saved, monkeypatch):
    path, _ = saved
    before = path.read_bytes()

    def broken(group, history):
        group.create_dataset("half", data=np.zeros(3))
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(ck, "_write_history", broken)
    with pytest.raises(RuntimeError, match="disk on fire"):
        save_checkpoint(path, make_checkpoint(generation=10))
    assert path.read_bytes() == before
    assert load_checkpoint(path).generation == 9
    assert sorted(p.name for p in path.parent.iterdir()) == ["checkpoint.h5"]  # no temporary file left


def test_failed_first_save_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(ck, "_write_param_log", lambda g, log: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        save_checkpoint(tmp_path / "checkpoint.h5", make_checkpoint())
    assert list(tmp_path.iterdir()) == []


def test_invalid_contents_are_refused_before_writing(saved):
    path, _ = saved
    before = path.read_bytes()
    bad = make_checkpoint()
    bad.history["short"] = np.zeros(3)
    with pytest.raises(ValueError, match="'short' has 3 rows, expected generation = 9"):
        save_checkpoint(path, bad)
    bad = make_checkpoint()
    bad.params["weird"] = [1, 2]
    with pytest.raises(ValueError, match="parameter 'weird'"):
        save_checkpoint(path, bad)
    bad = make_checkpoint()
    bad.network_rate_hz = 0.0
    with pytest.raises(ValueError, match=r"network_rate_hz must be a positive number of Hz or None, got 0.0"):
        save_checkpoint(path, bad)
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["checkpoint.h5"]


def test_temporary_file_name(saved, monkeypatch):
    path, _ = saved
    names: list[str] = []
    real = ck.replacing

    @contextlib.contextmanager
    def spy(target):
        with real(target) as tmp:
            names.append(tmp.name)
            yield tmp

    monkeypatch.setattr(ck, "replacing", spy)
    save_checkpoint(path, make_checkpoint())
    assert names[0].startswith(".checkpoint.h5.") and names[0].endswith(".tmp")


def test_a_full_disk_fails_in_python_and_leaves_the_checkpoint(saved, monkeypatch):
    """HDF5 builds the file in memory; only Python's write meets the disk, and a full one is a plain OSError."""
    path, _ = saved
    before = path.read_bytes()

    class Full(io.FileIO):
        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(ck, "open", lambda name, mode: Full(name, mode), raising=False)
    with pytest.raises(OSError, match="No space left on device") as info:
        save_checkpoint(path, make_checkpoint(generation=9))
    assert info.value.filename == str(path)
    assert path.read_bytes() == before and not list(path.parent.glob(".*.tmp"))


LOOP = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    from test_checkpoint import make_checkpoint
    from ens3.checkpoint import save_checkpoint
    path = sys.argv[1]
    g = 1
    while True:
        save_checkpoint(path, make_checkpoint(generation=g))
        print(g, flush=True)
        g += 1
    """
)


def test_kill_9_leaves_a_loadable_checkpoint(tmp_path):
    path = tmp_path / "checkpoint.h5"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-c", LOOP.format(tests=str(ROOT / "tests")), str(path)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        first = proc.stdout.readline()  # the first save is complete: start the clock
        assert first.strip() == "1", "the saving subprocess failed to start"
        time.sleep(0.5)
        proc.send_signal(signal.SIGKILL)
        rest = proc.communicate(timeout=10)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    done = [int(line) for line in (first + rest).split()]
    assert proc.returncode == -signal.SIGKILL
    assert len(done) > 3  # it did save in a loop
    c = load_checkpoint(path)
    # the last completed save, or the one in progress if it was renamed into place before its print
    assert c.generation in (done[-1], done[-1] + 1)
    assert all(len(column) == c.generation for column in c.history.values())
    assert len(c.population) == 12
    # a killed writer may leave its temporary file behind, never a damaged checkpoint.h5
    assert {p.name for p in tmp_path.iterdir()} - {"checkpoint.h5"} <= {
        p.name for p in tmp_path.glob(".checkpoint.h5.*.tmp")
    }
