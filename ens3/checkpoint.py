"""Checkpoints: everything a resume needs, in one plain HDF5 file (``ens3.checkpoint``, version 1).

The file holds datasets and attributes only — no pickles, no object references — so h5py alone
reads it (``docs/checkpoint-format.md`` lists every name). :func:`save_checkpoint` writes a
temporary file beside the target, fsyncs it and renames it over the target, so a crash or
``kill -9`` at any moment leaves either the previous or the new checkpoint, never a mix.
:func:`load_checkpoint` opens the file read-only and refuses (with :class:`CheckpointError`)
anything that is not a complete checkpoint of this version.
"""

from __future__ import annotations

import functools
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ens3._version import __version__
from ens3.errors import CheckpointError, Ens3Error, ParameterError
from ens3.files import replacing
from ens3.neuromodule import NeuroModule
from ens3.params import NAMES, Params
from ens3.population import ARRAYS, Population, _empty

SCHEMA = "ens3.checkpoint"
VERSION = 2
#: the versions this ens3 reads: 2 added the parameter ``symmetric``, which a version-1 file lacks (it reads as false)
READABLE_VERSIONS = (1, 2)
#: the file a run directory keeps its checkpoint in
CHECKPOINT_NAME = "checkpoint.h5"

#: the history's columns, one value per completed generation (the run loop's measures: docs/engine.md)
HISTORY_COLUMNS = (
    "best_system",
    "mean_system",
    "median_system",
    "best_raw",
    "mean_raw",
    "median_raw",
    "best_hidden",
    "best_synapses",
    "population",
    "parents",
    "penalised",
    "evaluations_per_s",
    "evaluation_s",
    "wall_s",
)
#: the columns that measure the clock: the only ones a resumed run may differ in
CLOCK_COLUMNS = ("evaluations_per_s", "evaluation_s", "wall_s")
#: the int64 columns (the others are float64)
INT_COLUMNS = ("best_hidden", "best_synapses", "population", "parents", "penalised")
#: columns added after version 1 shipped: a checkpoint without them loads with the column all 0
_ADDED_COLUMNS = ("penalised",)

Param = str | int | float | bool

_STR = h5py.string_dtype("utf-8")
_INT64 = np.iinfo(np.int64)
# dtype and number of dimensions (1: per individual, 2: per slot, 3: per slot pair) of each array
_LAYOUT = {name: (a.dtype, a.ndim) for name, a in _empty(1, 1).items()}


@dataclass(eq=False)
class Checkpoint:
    """The state of a run after ``generation`` completed generations.

    ``rng_state`` is ``Generator.bit_generator.state`` (see :func:`restore_rng`); ``history`` has one
    1-D int64 or float64 column per measure, each ``generation`` long; ``param_log`` lists every
    parameter change as (generation, key, old, new) with TOML literals. ``created`` is kept across
    saves when set (pass on the loaded value when resuming); ``updated`` is set by every save.
    """

    task: str
    seed: int
    generation: int
    next_id: int
    rng_state: Mapping[str, Any]
    population: Population
    params: dict[str, Param] = field(default_factory=dict)
    history: dict[str, np.ndarray] = field(default_factory=dict)
    best: Population | None = None
    best_generation: int = -1
    param_log: list[tuple[int, str, str, str]] = field(default_factory=list)
    task_config: str = ""
    ens3_version: str = __version__
    created: str = ""
    updated: str = ""
    #: the update rate the networks were evaluated at (a Data Reader task's sample rate), None when not known
    network_rate_hz: float | None = None
    #: the generations in total the run was last started or resumed to reach (``--generations``), None for no limit
    target_generations: int | None = None

    def network(self, individual: str = "best") -> NeuroModule:
        """One individual as a neuro-module: ``best`` (ever seen), ``rank:K`` (K-th of the current parents by
        system fitness) or ``id:N`` (among the parents and the best); with ``network_rate_hz`` as its ``rate_hz``."""
        from ens3.selection import ranking  # late: selection imports the compiled kernels

        name = f"{self.task}-gen{self.generation}"
        meta = {"rate_hz": self.network_rate_hz} if self.network_rate_hz else None
        kind, _, value = individual.partition(":")
        if kind == "best" and not value:
            if self.best is None:
                raise Ens3Error(f"generation {self.generation} of the run has no evaluated individual yet")
            return self.best.to_module(0, name=f"{name}-best", meta=meta)
        if kind in ("rank", "id") and value.isdigit():
            number, pop = int(value), self.population
            if kind == "rank":
                if not 1 <= number <= len(pop):
                    raise Ens3Error(f"--individual rank:{number}: the population has ranks 1 to {len(pop)}")
                k = int(ranking(pop.system_fitness, pop.ids)[number - 1])
                return pop.to_module(k, name=f"{name}-rank{number}", meta=meta)
            for candidate in (pop, self.best):
                if candidate is not None and number in candidate.ids:
                    k = int(np.flatnonzero(candidate.ids == number)[0])
                    return candidate.to_module(k, name=f"{name}-id{number}", meta=meta)
            raise Ens3Error(
                f"--individual id:{number}: no individual with id {number} in the checkpoint "
                f"(the current parents and the best ever are kept)"
            )
        raise Ens3Error(f"--individual {individual!r}: use best, rank:K or id:N")


def restore_rng(state: Mapping[str, Any]) -> np.random.Generator:
    """A generator continuing exactly where the one whose ``bit_generator.state`` this is stopped."""
    bit_generator = getattr(np.random, str(state.get("bit_generator", "")), None)
    if not (isinstance(bit_generator, type) and issubclass(bit_generator, np.random.BitGenerator)):
        raise ValueError(f"unknown bit generator {state.get('bit_generator')!r}")
    bg = bit_generator()
    bg.state = dict(state)
    return np.random.Generator(bg)


def find_checkpoint(dir_or_file: str | os.PathLike[str]) -> Path:
    """The checkpoint of a run directory (``DIR/checkpoint.h5``), or the given file as it is."""
    path = Path(dir_or_file)
    if not path.is_dir():
        return path
    candidate = path / CHECKPOINT_NAME
    if not candidate.is_file():
        raise CheckpointError(
            f"{path}: no {CHECKPOINT_NAME} in this directory; give a run directory written by "
            f"`ens3 evolve --out DIR` or the path of a checkpoint file"
        )
    return candidate


# --- saving ----------------------------------------------------------------------------------------


def save_checkpoint(path: str | os.PathLike[str], checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically (:func:`ens3.files.replacing`: a temporary file beside it,
    fsync, rename over ``path``, fsync the folder). On any error the temporary file is removed and an
    existing ``path`` is left as it was. Invalid contents (a bug of the caller) raise ValueError.

    HDF5 builds the file in memory and Python writes it out: HDF5 writing to a full disk itself fails in its
    object destructors, where h5py can only print tracebacks, and has been seen to crash the process."""
    _check(checkpoint)
    now = datetime.now().astimezone().isoformat(timespec="seconds")
    with h5py.File(
        f"ens3-checkpoint-{id(checkpoint)}", "w", driver="core", backing_store=False, track_order=True, locking=False
    ) as f:
        _write(f, checkpoint, created=checkpoint.created or now, updated=now)
        f.flush()
        image = f.id.get_file_image()
    with replacing(path) as tmp, open(tmp, "xb") as out:
        out.write(image)


def _check(c: Checkpoint) -> None:
    if c.generation < 0:
        raise ValueError(f"generation must be >= 0, got {c.generation}")
    for name, column in c.history.items():
        if not name or "/" in name or name == ".":
            raise ValueError(f"history column name {name!r} is not usable as an HDF5 dataset name")
        column = np.asarray(column)
        if column.ndim != 1 or column.dtype.kind not in "iuf":
            raise ValueError(f"history column {name!r} must be 1-D int or float, got {column.dtype} {column.shape}")
        if len(column) != c.generation:
            raise ValueError(f"history column {name!r} has {len(column)} rows, expected generation = {c.generation}")
    if (c.best is None) != (c.best_generation < 0):
        state = "absent" if c.best is None else "given"
        raise ValueError(f"best is {state} but best_generation is {c.best_generation}")
    if c.best is not None and len(c.best) != 1:
        raise ValueError(f"best must hold exactly one individual, got {len(c.best)}")
    if c.network_rate_hz is not None and not (math.isfinite(c.network_rate_hz) and c.network_rate_hz > 0):
        raise ValueError(f"network_rate_hz must be a positive number of Hz or None, got {c.network_rate_hz!r}")
    if c.target_generations is not None and not c.target_generations >= 1:
        raise ValueError(f"target_generations must be a positive number or None, got {c.target_generations!r}")


def _write(f: h5py.File, c: Checkpoint, *, created: str, updated: str) -> None:
    seed = int(c.seed)
    root: dict[str, str | np.generic] = {
        "schema": SCHEMA,
        "version": np.int64(VERSION),
        "ens3_version": str(c.ens3_version),
        "task": str(c.task),
        "seed": np.int64(seed) if _INT64.min <= seed <= _INT64.max else str(seed),
        "generation": np.int64(c.generation),
        "next_id": np.int64(c.next_id),
        "best_generation": np.int64(c.best_generation),
        "created": created,
        "updated": updated,
        "task_config": str(c.task_config),
    }
    if c.network_rate_hz is not None:
        root["network_rate_hz"] = np.float64(c.network_rate_hz)
    if c.target_generations is not None:
        root["target_generations"] = np.int64(c.target_generations)
    for name, value in root.items():
        _put_attr(f, name, value)
    _write_population(f.create_group("population", track_order=True), c.population)
    if c.best is not None:
        _write_population(f.create_group("best", track_order=True), c.best)
    _write_history(f.create_group("history", track_order=True), c.history)
    _write_params(f.create_group("params", track_order=True), c.params)
    _write_param_log(f.create_group("param_log", track_order=True), c.param_log)
    rng = f.create_group("rng")
    _put_attr(rng, "state", json.dumps(c.rng_state, default=_json_default))


def _put_attr(obj: h5py.Group, name: str, value: str | np.generic | np.ndarray) -> None:
    """``obj.attrs[name] = value`` by HDF5's own calls: h5py's ``attrs`` writes each attribute under a
    temporary name and renames it, which made attributes half of a checkpoint's cost (72 against 29 µs each)."""
    data = np.asarray(value, dtype=_STR if isinstance(value, str) else None)
    h5py.h5a.create(obj.id, name.encode(), _h5_type(data.dtype), _h5_space(data.shape)).write(data)


def _put_dataset(group: h5py.Group, name: str, data: np.ndarray) -> None:
    """``group.create_dataset(name, data=data)`` (contiguous, no filters) by HDF5's own calls: h5py's own
    checks and guesses chunking, filters and fill values for every dataset (47 against 78 µs each)."""
    dataset = h5py.h5d.create(group.id, name.encode(), _h5_type(data.dtype), _h5_space(data.shape))
    if data.size:
        dataset.write(h5py.h5s.ALL, h5py.h5s.ALL, np.ascontiguousarray(data))


@functools.cache
def _h5_type(dtype: np.dtype) -> h5py.h5t.TypeID:
    """HDF5's type for ``dtype``, made once: a checkpoint has five dtypes and ~100 objects (saves ~5 µs each)."""
    return h5py.h5t.py_create(dtype, logical=True)


@functools.lru_cache(maxsize=256)
def _h5_space(shape: tuple[int, ...]) -> h5py.h5s.SpaceID:
    """HDF5's dataspace of ``shape`` (scalar for ``()``), made once per shape (~3 µs each)."""
    return h5py.h5s.create(h5py.h5s.SCALAR) if not shape else h5py.h5s.create_simple(shape)


def _write_population(g: h5py.Group, pop: Population) -> None:
    _put_attr(g, "n_inputs", np.int64(pop.n_inputs))
    _put_attr(g, "n_outputs", np.int64(pop.n_outputs))
    _put_dataset(g, "labels", np.array(list(pop.labels), dtype=_STR))
    for name in ARRAYS:
        dtype, _ = _LAYOUT[name]
        _put_dataset(g, name, np.asarray(getattr(pop, name), dtype=dtype))


def _write_history(g: h5py.Group, history: Mapping[str, np.ndarray]) -> None:
    _put_attr(g, "columns", np.array(list(history), dtype=_STR))
    for name, column in history.items():
        column = np.asarray(column)
        _put_dataset(g, name, column.astype(np.float64 if column.dtype.kind == "f" else np.int64))


def _write_params(g: h5py.Group, params: Mapping[str, Param]) -> None:
    for key, value in params.items():
        if isinstance(value, bool | np.bool_):
            _put_attr(g, key, np.bool_(value))
        elif isinstance(value, int | np.integer):
            if not _INT64.min <= int(value) <= _INT64.max:
                raise ValueError(f"parameter {key!r} = {value} does not fit in 64 bits")
            _put_attr(g, key, np.int64(value))
        elif isinstance(value, float | np.floating):
            _put_attr(g, key, np.float64(value))
        elif isinstance(value, str):
            _put_attr(g, key, value)
        else:
            raise ValueError(f"parameter {key!r} must be a str, int, float or bool, got {type(value).__name__}")


def _write_param_log(g: h5py.Group, log: list[tuple[int, str, str, str]]) -> None:
    _put_dataset(g, "generation", np.array([int(e[0]) for e in log], dtype=np.int64))
    for k, name in enumerate(("key", "old", "new"), start=1):
        _put_dataset(g, name, np.array([str(e[k]) for e in log], dtype=_STR))


def _json_default(value: Any) -> Any:
    # bit generators other than PCG64 keep numpy arrays (MT19937's key, Philox's counter …)
    if isinstance(value, np.ndarray):
        return {"__ndarray__": value.tolist(), "dtype": value.dtype.str}
    if isinstance(value, np.integer):
        return int(value)
    raise TypeError(f"rng_state holds a {type(value).__name__}, which a checkpoint cannot store")


def _json_object(obj: dict[str, Any]) -> Any:
    if set(obj) == {"__ndarray__", "dtype"}:
        return np.array(obj["__ndarray__"], dtype=np.dtype(obj["dtype"]))
    return obj


# --- loading ---------------------------------------------------------------------------------------


class _Damaged(Exception):
    """Internal: what is wrong with a checkpoint; becomes a CheckpointError naming the file."""


_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def load_checkpoint(path: str | os.PathLike[str]) -> Checkpoint:
    """Read a checkpoint (read-only; the file is never modified), refusing anything that is not a
    complete ``ens3.checkpoint`` of version 1 with a :class:`CheckpointError` naming the file."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(
            f"{path}: no such checkpoint file; give the {CHECKPOINT_NAME} of a run directory (or the directory)"
        )
    if path.is_dir():
        return load_checkpoint(find_checkpoint(path))
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(_HDF5_SIGNATURE))
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read the checkpoint ({exc.strerror or exc})") from None
    try:
        f = h5py.File(path, "r", locking=False)
    except OSError:
        if not head:
            raise CheckpointError(
                f"{path}: an empty file, not a checkpoint; use an intact copy (e.g. a backup) or start a new run"
            ) from None
        if head != _HDF5_SIGNATURE:
            raise CheckpointError(
                f"{path}: not an HDF5 file, so not an ens3 checkpoint; give the {CHECKPOINT_NAME} written by ens3"
            ) from None
        raise CheckpointError(
            f"{path}: a damaged or truncated HDF5 file, not a loadable checkpoint; "
            f"use an intact copy (e.g. a backup) or start a new run"
        ) from None
    try:
        with f:
            _check_schema(f, path)
            return _read(f)
    except _Damaged as exc:
        raise CheckpointError(
            f"{path}: damaged checkpoint: {exc}; the file is incomplete or was altered — "
            f"use an intact copy (e.g. a backup) or start a new run"
        ) from None
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:  # h5py failing inside the file
        raise CheckpointError(
            f"{path}: damaged checkpoint: cannot read it ({exc}); use an intact copy (e.g. a backup) or start a new run"
        ) from None


def _check_schema(f: h5py.File, path: Path) -> None:
    schema = _text(f.attrs.get("schema"))
    if schema != SCHEMA:
        found = "no schema attribute" if schema is None else f"schema {schema!r}"
        raise CheckpointError(
            f"{path}: an HDF5 file but not an ens3 checkpoint ({found}, expected {SCHEMA!r}); "
            f"give the {CHECKPOINT_NAME} written by `ens3 evolve`"
        )
    version = f.attrs.get("version")
    if not isinstance(version, np.integer | int) or isinstance(version, bool | np.bool_):
        raise _Damaged(f"the root attribute 'version' is {version!r}, not an integer")
    if int(version) not in READABLE_VERSIONS:
        writer = _text(f.attrs.get("ens3_version")) or "unknown"
        age = "an older" if int(version) < VERSION else "a newer"
        raise CheckpointError(
            f"{path}: checkpoint format version {int(version)} (written by {age} ens3, {writer}), but this ens3 "
            f"({__version__}) reads versions {READABLE_VERSIONS[0]} to {VERSION} only; resume it with the ens3 that "
            "wrote it"
        )


def _read(f: h5py.File) -> Checkpoint:
    generation = _int_attr(f, "generation")
    if generation < 0:
        raise _Damaged(f"generation is {generation}")
    best_generation = _int_attr(f, "best_generation")
    best = _read_population(_group(f, "best")) if "best" in f else None
    if best is not None and len(best) != 1:
        raise _Damaged(f"'best' holds {len(best)} individuals instead of 1")
    if (best is None) != (best_generation < 0):
        state = "absent" if best is None else "present"
        raise _Damaged(f"best_generation is {best_generation} but the 'best' group is {state}")
    return Checkpoint(
        task=_str_attr(f, "task"),
        seed=_seed(f),
        generation=generation,
        next_id=_int_attr(f, "next_id"),
        rng_state=_read_rng(_group(f, "rng")),
        population=_read_population(_group(f, "population")),
        params=_read_params(_group(f, "params"), int(f.attrs["version"])),
        history=_read_history(_group(f, "history"), generation),
        best=best,
        best_generation=best_generation,
        param_log=_read_param_log(_group(f, "param_log")),
        task_config=_str_attr(f, "task_config"),
        ens3_version=_str_attr(f, "ens3_version"),
        created=_str_attr(f, "created"),
        updated=_str_attr(f, "updated"),
        network_rate_hz=_rate_attr(f),
        target_generations=_target_attr(f),
    )


def _group(parent: h5py.Group, name: str) -> h5py.Group:
    obj = parent.get(name)
    if not isinstance(obj, h5py.Group):
        raise _Damaged(f"no group '{_where(parent, name)}'")
    return obj


def _dataset(g: h5py.Group, name: str, ndim: int) -> h5py.Dataset:
    obj = g.get(name)
    if not isinstance(obj, h5py.Dataset):
        raise _Damaged(f"no dataset '{_where(g, name)}'")
    if obj.ndim != ndim:
        raise _Damaged(f"dataset '{_where(g, name)}' has shape {obj.shape}, expected {ndim} dimension(s)")
    return obj


def _where(g: h5py.Group, name: str) -> str:
    return f"{g.name.strip('/')}/{name}".lstrip("/")


def _attr(obj: h5py.Group, name: str) -> Any:
    if name not in obj.attrs:
        raise _Damaged(f"no attribute '{name}' on {'the root' if obj.name == '/' else repr(obj.name.strip('/'))}")
    return obj.attrs[name]


def _int_attr(obj: h5py.Group, name: str) -> int:
    value = _attr(obj, name)
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise _Damaged(f"attribute '{name}' is {value!r}, not an integer")
    return int(value)


def _str_attr(obj: h5py.Group, name: str) -> str:
    value = _text(_attr(obj, name))
    if value is None:
        raise _Damaged(f"attribute '{name}' is not a string")
    return value


def _text(value: Any) -> str | None:
    if isinstance(value, bytes | np.bytes_):
        return bytes(value).decode("utf-8", errors="replace")
    return value if isinstance(value, str) else None


def _strings(ds: h5py.Dataset) -> list[str]:
    if ds.dtype.kind not in "OS":
        raise _Damaged(f"dataset '{ds.name.strip('/')}' holds {ds.dtype}, not strings")
    return [str(s) for s in ds.asstr()[()]]


def _rate_attr(f: h5py.File) -> float | None:
    """The optional root attribute ``network_rate_hz`` (absent in checkpoints written before it existed)."""
    if "network_rate_hz" not in f.attrs:
        return None
    value = f.attrs["network_rate_hz"]
    if isinstance(value, bool | np.bool_) or not isinstance(value, float | int | np.floating | np.integer):
        raise _Damaged(f"attribute 'network_rate_hz' is {_text(value) or value!r}, not a number")
    rate = float(value)
    if not (math.isfinite(rate) and rate > 0):
        raise _Damaged(f"attribute 'network_rate_hz' is {rate!r}, not a positive number of Hz")
    return rate


def _target_attr(f: h5py.File) -> int | None:
    """The optional root attribute ``target_generations`` (absent: no limit, or written before it existed)."""
    if "target_generations" not in f.attrs:
        return None
    target = _int_attr(f, "target_generations")
    if target < 1:
        raise _Damaged(f"attribute 'target_generations' is {target}, not a positive number of generations")
    return target


def _seed(f: h5py.File) -> int:
    value = _attr(f, "seed")
    text = _text(value)
    if text is not None and text.isdigit():
        return int(text)
    return _int_attr(f, "seed")


def _read_population(g: h5py.Group) -> Population:
    n_inputs, n_outputs = _int_attr(g, "n_inputs"), _int_attr(g, "n_outputs")
    labels = _strings(_dataset(g, "labels", 1))
    capacity = len(labels)
    if n_inputs < 0 or n_outputs < 0 or n_inputs + n_outputs > capacity:
        raise _Damaged(f"'{g.name.strip('/')}' has {n_inputs} inputs and {n_outputs} outputs but {capacity} slots")
    arrays: dict[str, np.ndarray] = {}
    size: tuple[str, int] | None = None
    for name in ARRAYS:
        dtype, ndim = _LAYOUT[name]
        ds = _dataset(g, name, ndim)
        where = _where(g, name)
        if size is None:
            size = (where, ds.shape[0])
        if ds.shape[0] != size[1]:
            raise _Damaged(f"'{size[0]}' has {size[1]} individuals but '{where}' has {ds.shape[0]}")
        if ds.shape[1:] != (capacity,) * (ndim - 1):
            raise _Damaged(
                f"'{where}' has shape {ds.shape}, expected {(size[1], *(capacity,) * (ndim - 1))} "
                f"({capacity} slots, one per label)"
            )
        if not _compatible(ds.dtype, dtype):
            raise _Damaged(f"'{where}' holds {ds.dtype}, expected {dtype}")
        arrays[name] = np.ascontiguousarray(ds[()], dtype=dtype)
    return Population(n_inputs, n_outputs, labels, **arrays)


def _compatible(stored: np.dtype, expected: np.dtype) -> bool:
    if expected.kind == "b":
        return stored.kind == "b"
    if expected.kind == "i":
        return stored.kind in "iu"
    return stored.kind == "f"


def _read_history(g: h5py.Group, generation: int) -> dict[str, np.ndarray]:
    columns = _attr(g, "columns")
    if not isinstance(columns, np.ndarray) or columns.ndim != 1:
        raise _Damaged("attribute 'columns' of 'history' is not a list of names")
    names = [_text(c) for c in columns]
    if any(n is None for n in names):
        raise _Damaged("attribute 'columns' of 'history' is not a list of names")
    stored = set(g.keys())
    if extra := sorted(stored - set(names)):
        raise _Damaged(f"'history' has dataset(s) {', '.join(extra)} missing from its 'columns' attribute")
    if missing := [c for c in HISTORY_COLUMNS if c not in names and c not in _ADDED_COLUMNS]:
        raise _Damaged(f"'history' has no column {', '.join(missing)}")
    history: dict[str, np.ndarray] = {}
    for name in names:
        assert name is not None  # checked above
        ds = _dataset(g, name, 1)
        if ds.dtype.kind not in "iuf":
            raise _Damaged(f"'history/{name}' holds {ds.dtype}, expected int64 or float64")
        if ds.shape[0] != generation:
            raise _Damaged(f"'history/{name}' has {ds.shape[0]} rows but the checkpoint is at generation {generation}")
        history[name] = np.ascontiguousarray(ds[()], dtype=np.float64 if ds.dtype.kind == "f" else np.int64)
    for name in _ADDED_COLUMNS:
        history.setdefault(name, np.zeros(generation, dtype=np.int64))
    return history


def _read_params(g: h5py.Group, version: int) -> dict[str, Param]:
    params: dict[str, Param] = {"symmetric": False} if version == 1 else {}
    for key, value in g.attrs.items():
        if isinstance(value, bool | np.bool_):
            params[key] = bool(value)
        elif isinstance(value, int | np.integer):
            params[key] = int(value)
        elif isinstance(value, float | np.floating):
            params[key] = float(value)
        elif (text := _text(value)) is not None:
            params[key] = text
        else:
            raise _Damaged(f"parameter '{key}' is {value!r}, not a str, int, float or bool")
    if missing := [name for name in NAMES if name not in params]:
        raise _Damaged(f"'params' has no attribute {', '.join(missing)}")
    try:
        Params.from_dict(params, source="its parameters")
    except ParameterError as exc:
        raise _Damaged(str(exc)) from None
    return params


def _read_param_log(g: h5py.Group) -> list[tuple[int, str, str, str]]:
    ds = _dataset(g, "generation", 1)
    if ds.dtype.kind not in "iu":
        raise _Damaged(f"'param_log/generation' holds {ds.dtype}, expected int64")
    generations = [int(x) for x in ds[()]]
    texts = [_strings(_dataset(g, name, 1)) for name in ("key", "old", "new")]
    for name, values in zip(("key", "old", "new"), texts, strict=True):
        if len(values) != len(generations):
            raise _Damaged(
                f"'param_log/{name}' has {len(values)} entries but 'param_log/generation' has {len(generations)}"
            )
    return list(zip(generations, *texts, strict=True))


def _read_rng(g: h5py.Group) -> dict[str, Any]:
    text = _str_attr(g, "state")
    try:
        state = json.loads(text, object_hook=_json_object)
        if not isinstance(state, dict):
            raise TypeError(f"a JSON {type(state).__name__}, not an object")
        restore_rng(state)  # proves numpy accepts it
    except (ValueError, TypeError, KeyError) as exc:
        raise _Damaged(f"'rng' attribute 'state' is not a usable generator state ({exc})") from None
    return state
