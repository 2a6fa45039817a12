"""Driving a run in its directory: checkpoints, live parameters, stopping, progress.

The run directory holds ``checkpoint.h5`` (everything a resume needs, written atomically after every
generation, or every few seconds: :func:`drive`), ``params.toml`` (re-read at every generation
boundary: edit it to change a running evolution, as EvoSun allowed) and ``best.json`` (the best network
so far). Ctrl-C or SIGTERM ends the run at the next generation boundary with a checkpoint; a second
Ctrl-C stops at once, leaving the last checkpoint intact.
"""

from __future__ import annotations

import os
import re
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from ens3.checkpoint import save_checkpoint
from ens3.errors import Ens3Error, ParameterError
from ens3.evolution import Evolution, Generation
from ens3.params import load_params, write_params

if TYPE_CHECKING:

    class _Progress(Protocol):
        """What :func:`drive` reports to: :class:`ens3.cli.progress.Progress` (a layer above, not imported)."""

        def begin_generation(self, run: Evolution) -> None: ...
        def evaluated(self, n: int) -> None: ...
        def generation(self, run: Evolution, done: Generation) -> None: ...
        def say(self, message: str) -> None: ...


CHECKPOINT = "checkpoint.h5"
PARAMS = "params.toml"
BEST = "best.json"


class WriteFailed(RuntimeError):
    """A file of the run directory could not be written (the disk full, an I/O error); the files written before
    are intact, since every file is replaced atomically."""


class RunDirectory:
    """The files of one run; ``source`` is what ``ens3 resume`` takes to continue it."""

    def __init__(self, path: str | Path, saved_generation: int = 0) -> None:
        self.path = self.source = Path(path)
        self.checkpoint = self.path / CHECKPOINT
        self.params = self.path / PARAMS
        self.best = self.path / BEST
        #: the generation of the checkpoint on disk (0: none yet)
        self.saved_generation = saved_generation
        self._params_seen: tuple[int, int] | None = None
        self._best_saved = -1  # the generation whose best network best.json holds

    @classmethod
    def of(cls, checkpoint: Path, saved_generation: int) -> RunDirectory:
        """The files of the run whose checkpoint is ``checkpoint``. A run directory's ``checkpoint.h5`` has its
        ``params.toml`` and ``best.json`` beside it; any other checkpoint file (``Evolution.save("x.h5")``, a
        copy) has its own, ``x.params.toml`` and ``x.best.json``, so that it never takes or overwrites another
        run's files in the same folder."""
        directory = cls(checkpoint.parent, saved_generation)
        if checkpoint.name != CHECKPOINT:
            directory.source = directory.checkpoint = checkpoint
            directory.params = checkpoint.with_name(f"{checkpoint.stem}.{PARAMS}")
            directory.best = checkpoint.with_name(f"{checkpoint.stem}.{BEST}")
        return directory

    def save(self, run: Evolution) -> None:
        """The checkpoint, and ``best.json`` when the best network changed (or the file is gone): most
        generations find no better network, and the JSON cost as much as a tenth of a checkpoint. Raises
        :class:`WriteFailed` if either cannot be written."""
        with _writing(self.checkpoint):
            save_checkpoint(self.checkpoint, run.checkpoint())
        self.saved_generation = run.generation
        if run.best is not None and (run.best_generation != self._best_saved or not self.best.exists()):
            with _writing(self.best):
                run.best_module().save(self.best)
            self._best_saved = run.best_generation

    def write_params(self, run: Evolution) -> None:
        write_params(run.params, self.params)
        self._params_seen = self._stamp()

    def reload_params(self, run: Evolution, say: Callable[[str], None]) -> None:
        """Apply an edited ``params.toml`` from the next generation on; report and ignore a bad edit."""
        stamp = self._stamp()
        if stamp is None or stamp == self._params_seen:
            return
        self._params_seen = stamp
        try:
            changed = run.set_params(load_params(self.params, base=run.params))
        except ParameterError as exc:
            say(f"warning: {exc}; keeping the current parameters")
            return
        for key, old, value in changed:
            say(f"{self.params.name}: {key} {old!r} -> {value!r} from generation {run.generation + 1}")

    def _stamp(self) -> tuple[int, int] | None:
        try:
            status = self.params.stat()
        except FileNotFoundError:
            return None
        return status.st_mtime_ns, status.st_size


@contextmanager
def _writing(path: Path) -> Iterator[None]:
    """Turn a failure to write ``path`` into :class:`WriteFailed`, naming the file and the reason. (h5py reports
    some failures, e.g. a full disk while it closes the file, as RuntimeError with the system's message inside.)"""
    try:
        yield
    except (OSError, RuntimeError) as exc:
        found = re.search(r"error message = '([^']*)'", str(exc))
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else found[1] if found else str(exc)
        raise WriteFailed(f"could not write {path}: {reason}") from exc


@contextmanager
def exclusive(path: Path) -> Iterator[None]:
    """Hold the run directory ``path`` while this process evolves it: a second ``ens3 evolve`` or ``resume`` of the
    same run is refused instead of racing this one for the checkpoint. The lock (``flock`` on the folder) goes
    with the process, however it ends; where there is no ``flock`` (Windows, some network file systems) nothing is
    held."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise Ens3Error(
                f"{path} is being evolved by another process (ens3 evolve or resume); stop that one "
                "first (Ctrl-C), or wait for it to finish"
            ) from None
        except OSError:  # a file system without locks (some NFS): go on unlocked
            pass
        yield
    finally:
        os.close(fd)


def new_run_directory(out: str | None, task: str) -> Path:
    """``out`` if given (a new or existing directory without a run's files: none is overwritten), else the first
    free ``runs/TASK[-k]``."""
    if out is not None:
        path = Path(out)
        if not out.strip():
            raise Ens3Error("--out is empty; give the run directory's name")
        if path.exists() and not path.is_dir():
            raise Ens3Error(f"--out {path} is a file, not a directory; give another --out")
        if (path / CHECKPOINT).exists():
            raise Ens3Error(f"{path} already holds a run; continue it with `ens3 resume {path}` or give another --out")
        taken = [name for name in (PARAMS, BEST) if (path / name).exists()]
        if taken:
            raise Ens3Error(
                f"{path} holds {' and '.join(taken)}, which the run would overwrite; move them away or "
                "give another --out"
            )
        return path
    path, k = Path("runs") / task, 1
    while path.exists():
        k += 1
        path = Path("runs") / f"{task}-{k}"
    return path


class _Stop:
    """First SIGINT/SIGTERM: stop at the next generation boundary; second SIGINT: stop at once."""

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum: int, frame: object) -> None:
        if self.requested and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.requested = True
        print("\nstopping after this generation (Ctrl-C again to stop at once) …", file=sys.stderr, flush=True)


@contextmanager
def _stop_on_signals() -> Iterator[_Stop]:
    stop = _Stop()
    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def drive(
    run: Evolution,
    directory: RunDirectory,
    generations: int | None,
    progress: _Progress,
    checkpoint_interval: float = 0.0,
) -> bool:
    """Run to ``generations`` completed generations (None: until stopped); True if stopped early.

    The checkpoint is written after every generation, or, with ``checkpoint_interval`` > 0, after the first
    generation that ends at least that many seconds after the last checkpoint — and always after the last one,
    however the run ends short of a second Ctrl-C (its own stop, the generation limit, a failed evaluation). A run
    is the same whichever generations were written, since a resumed run is identical to an uninterrupted one."""
    last = time.monotonic()
    clock = _Clock(hint=checkpoint_interval == 0)
    with _stop_on_signals() as stop:
        try:
            while not stop.requested and (generations is None or run.generation < generations):
                progress.begin_generation(run)
                run.on_evaluated = progress.evaluated
                started = time.monotonic()
                done: Generation = run.step()
                stepped = saved = time.monotonic()
                if stepped - last >= checkpoint_interval:
                    directory.save(run)
                    last = saved = time.monotonic()
                clock.add(stepped - started, saved - stepped, progress.say)
                progress.generation(run, done)
                directory.reload_params(run, progress.say)
        except (KeyboardInterrupt, WriteFailed):  # the second Ctrl-C stops at once; a failed write is not retried
            raise
        except BaseException:  # a failed evaluation: the generations before it are kept
            _save_the_last(run, directory)
            raise
        _save_the_last(run, directory)
        return stop.requested


class _Clock:
    """Time spent evolving and saving; once, after :data:`HINT_AFTER` generations, a note when saving took longer
    (the main job's checkpoint costs twice its generation), naming ``--checkpoint-interval``. The first generation,
    which loads the compiled kernels, is not counted."""

    HINT_AFTER = 20

    def __init__(self, hint: bool) -> None:
        self.hint = hint
        self.generations = -1
        self.stepping = self.saving = 0.0

    def add(self, stepping: float, saving: float, say: Callable[[str], None]) -> None:
        self.generations += 1
        if not self.generations:
            return
        self.stepping += stepping
        self.saving += saving
        if self.hint and self.generations >= self.HINT_AFTER and self.saving > self.stepping:
            share = self.saving / (self.saving + self.stepping)
            say(
                f"note: writing the checkpoint after every generation takes {share:.0%} of this run's time; "
                "--checkpoint-interval 1 writes it at most once a second, and the run stays the same"
            )
            self.hint = False


def _save_the_last(run: Evolution, directory: RunDirectory) -> None:
    """Write the last completed generation's checkpoint if the one on disk is older."""
    if run.generation > directory.saved_generation:
        directory.save(run)
