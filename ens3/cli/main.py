"""The ``ens3`` command line (DESIGN.md fixes its contracts).

Results go to stdout, progress and errors to stderr. A user-caused error (any
:class:`ens3.errors.Ens3Error`) ends the command with one line ``error: …`` and exit status 2.
"""

from __future__ import annotations

import contextlib
import json
import math
import signal
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import click
import numpy as np

from ens3.cli.common import ErrorGroup, UserError, check_figure, check_writable
from ens3.errors import Ens3Error


@click.group(cls=ErrorGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="ens3")
def main() -> None:
    """Evolve, run and analyse small recurrent neuro-modules (ENS³, Hinton, Data Reader)."""


@main.command()
@click.argument("network")
@click.option(
    "--inputs",
    "inputs_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Input buffer: .npy, .csv, .wav or .h5, shape (T,) or (T, n_inputs).",
)
@click.option(
    "--out",
    "out_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write every neuron's signal, float64 (T, n_neurons) in the network's neuron order, as .npy.",
)
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Draw every neuron's signal, stacked, as a PNG.",
)
@click.option(
    "--rate",
    "rate_hz",
    type=float,
    help=(
        "Sample rate in Hz: needed for the rate a .npy or .csv file does not carry; given, it also "
        "overrides a .wav's or .h5's own rate."
    ),
)
def run(network: str, inputs_path: Path, out_path: Path | None, plot_path: Path | None, rate_hz: float | None) -> None:
    """Execute NETWORK (a network file, a library module name, or a run: its best network) over an input buffer.

    Prints each neuron's range; --out and --plot keep the whole signals.

    \b
    Example:
      ens3 run simple-auditory --inputs examples/sine-100-1000hz-48k.wav --plot simple.png
    """
    import datareader
    import hinton
    from ens3.cli.networks import resolve_network

    module = resolve_network(network)
    if module.n_inputs == 0:
        name = module.name or network
        raise UserError(
            f"network {name!r} has no input neurons, so there is no input file to run it over; run it "
            f"autonomously with `ens3 analyze traces {network}` (1000 steps, or --duration SECONDS)"
        )
    check_writable(out_path)
    check_figure(plot_path)
    buffer = datareader.load(inputs_path, rate_hz=rate_hz)
    if buffer.n_inputs != module.n_inputs:
        raise UserError(
            f"{inputs_path} has {buffer.n_inputs} column(s) but network {module.name or network!r} has "
            f"{module.n_inputs} input neuron(s); give one column per input neuron"
        )
    signals = hinton.execute(module, buffer)
    if out_path is not None:
        _save_npy(signals, out_path)
    if plot_path is not None:
        from hinton.plot import plot_signals

        title = f"{module.name or network} on {inputs_path.name}"
        plot_signals(signals, module.labels(), plot_path, rate_hz=buffer.rate_hz, title=title)
    _print_summary(module, signals, buffer.rate_hz)
    for key, path in (("out", out_path), ("plot", plot_path)):
        if path is not None:
            click.echo(f"{key}: {path}")


@main.command()
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="One JSON object: name -> {figure, inputs, outputs, hidden, synapses, description}.",
)
def modules(as_json: bool) -> None:
    """List the book's neuro-modules shipped with ens3 (usable wherever a network file is)."""
    from tasks import load_module, module_names

    entries = {name: load_module(name) for name in module_names()}
    if as_json:
        click.echo(
            json.dumps(
                {
                    name: {
                        "figure": m.meta.get("figure"),
                        "inputs": m.n_inputs,
                        "outputs": m.n_outputs,
                        "hidden": len(m.hidden),
                        "synapses": len(m.synapses),
                        "description": m.meta.get("description", ""),
                    }
                    for name, m in entries.items()
                }
            )
        )
        return
    width = max(map(len, entries))
    for name, m in entries.items():
        summary = m.meta.get("description", "").split(":")[0].split(". ")[0]
        click.echo(f"{name:<{width}}  {m.meta.get('figure', ''):<10}  {summary}")


_SET_HELP = "Set an evolution parameter, e.g. --set selection_pressure=0.8 (repeatable; see docs/parameters.md)."


def _backend_options(command: Any) -> Any:
    """--backend, --workers, --ray-address, --max-retries, --batch-timeout: how a run is evaluated (never what it
    computes)."""
    options = [
        click.option(
            "--backend",
            type=click.Choice(["serial", "process", "ray"]),
            help="Who evaluates: this process (serial, the default), worker processes, or Ray actors.",
        ),
        click.option("--workers", type=click.IntRange(min=1), help="Worker processes or Ray actors (default 2)."),
        click.option(
            "--ray-address",
            metavar="HOST:PORT",
            help="With --backend ray: an existing Ray cluster (ray start --head prints it); default: local.",
        ),
        click.option(
            "--max-retries",
            type=click.IntRange(min=0),
            help="Times a batch is sent again after its worker died before the run stops (default 3).",
        ),
        click.option(
            "--batch-timeout",
            type=click.FloatRange(min=0, min_open=True),
            metavar="SECONDS",
            help=(
                "process and ray: seconds a worker may take over one batch; one that takes longer counts "
                "as hung: it is killed and the batch sent again (default: no limit)."
            ),
        ),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def _make_backend(
    backend: str | None,
    workers: int | None,
    ray_address: str | None,
    max_retries: int | None,
    batch_timeout: float | None,
    config: Any = None,
) -> Any:
    """The backend the options ask for, over the run configuration's backend keys."""
    from ens3.backends import DEFAULT_MAX_RETRIES, make_backend

    base = config.backend if config is not None else None
    name = backend or (base.backend if base else None) or "serial"
    if workers is None and base is not None and (backend is None or backend == base.backend):
        workers = base.workers
    if ray_address is None and base is not None and name == "ray":
        ray_address = base.ray_address
    if max_retries is None:
        max_retries = base.max_retries if base is not None else DEFAULT_MAX_RETRIES
    if batch_timeout is None and base is not None:
        batch_timeout = base.batch_timeout
    return make_backend(name, workers, ray_address=ray_address, max_retries=max_retries, batch_timeout=batch_timeout)


def _count(n: int, noun: str) -> str:
    """``1 synapse``, ``2 synapses``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _a_number(ctx: click.Context, param: click.Parameter, value: float | None) -> float | None:
    if value is not None and math.isnan(value):
        raise click.BadParameter("nan is not a number of seconds; give e.g. 1 (or 0 for every generation)")
    return value


def _checkpoint_interval_option(default: str) -> Callable[[Any], Any]:
    return click.option(
        "--checkpoint-interval",
        type=click.FloatRange(min=0),
        callback=_a_number,
        metavar="SECONDS",
        help=(
            f"Write the checkpoint at most this often (default {default}; 0: after every generation). The last "
            "generation is always written when the run ends or is stopped; a resume from any checkpoint gives the "
            "same run."
        ),
    )


@main.command()
@click.argument("source")
@click.option("--generations", type=click.IntRange(min=1), help="Stop after this many generations in total.")
@click.option("--seed", type=click.IntRange(min=0), help="The run's seed (default: the configuration's, or 1).")
@click.option("--population", type=click.IntRange(min=1), help="Target population size N.")
@click.option("--out", help="Run directory (default: runs/TASK, or runs/TASK-2 … if taken).")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help=_SET_HELP)
@_backend_options
@_checkpoint_interval_option("0, or the run configuration's checkpoint_interval")
@click.option("--quiet", is_flag=True, help="Print nothing but errors and warnings.")
def evolve(
    source: str,
    generations: int | None,
    seed: int | None,
    population: int | None,
    out: str | None,
    sets: tuple[str, ...],
    backend: str | None,
    workers: int | None,
    ray_address: str | None,
    max_retries: int | None,
    batch_timeout: float | None,
    checkpoint_interval: float | None,
    quiet: bool,
) -> None:
    """Evolve networks for a task (SOURCE: a task name or a run configuration .toml).

    The run directory gets checkpoint.h5 after every generation (or every --checkpoint-interval
    seconds), params.toml (edit it to change parameters while the run goes on) and best.json. Ctrl-C
    stops at the next generation boundary.

    The backend (--backend, --workers) changes how fast a run goes, never its result: the same seed gives
    the same run on every backend and number of workers.

    \b
    Examples:
      ens3 evolve auditory-lowpass --generations 100 --seed 3
      ens3 evolve obstacle-avoidance-wd02 --generations 30 --backend process --workers 2
    """
    from ens3.cli.config import load_config
    from ens3.evolution import Evolution
    from ens3.params import Params, parse_set
    from ens3.runner import RunDirectory, exclusive, new_run_directory

    _interrupt_on_sigterm()

    config = load_config(source)
    params = config.params
    if population:
        params = Params.from_dict({"population": population}, source=f"--population {population}", base=params)
    params = parse_set(sets, params)
    generations = generations or config.generations
    checkpoint_interval = config.checkpoint_interval if checkpoint_interval is None else checkpoint_interval
    evaluator = _make_backend(backend, workers, ray_address, max_retries, batch_timeout, config)
    run = Evolution(
        config.task, params, config.seed if seed is None else seed, task_config=config.text, backend=evaluator
    )
    run.target_generations = generations
    directory = RunDirectory(new_run_directory(out, config.task.name))
    created = not directory.path.exists()
    try:
        try:
            directory.path.mkdir(parents=True, exist_ok=True)
            click.get_current_context().with_resource(exclusive(directory.path))
            directory.write_params(run)
        except OSError as exc:
            raise UserError(f"cannot create the run directory {directory.path}: {exc.strerror or exc}") from None
        if not quiet:
            click.echo(
                f"evolving {config.task.name} (seed {run.seed}, {evaluator.describe()}) in {directory.path}", err=True
            )
        _drive(run, directory, generations, quiet, checkpoint_interval)
    finally:
        if not directory.saved_generation:  # stopped before its first checkpoint: nothing to resume, so that the
            _remove_unstarted(directory, created)  # same command can be given again


def _interrupt_on_sigterm() -> None:
    """Make SIGTERM before the run loop takes over (while the task and kernels load) what Ctrl-C is then: one line,
    and nothing left half-made; the run loop then stops at a generation boundary for either."""

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    click.get_current_context().call_on_close(lambda: signal.signal(signal.SIGTERM, previous))


def _remove_unstarted(directory: Any, created: bool) -> None:
    """Remove what ``ens3 evolve`` wrote into a run directory that never got a checkpoint, its ``params.toml``
    (``best.json`` comes only with a checkpoint), and the directory, if it made it and it is empty now."""
    with contextlib.suppress(OSError):  # e.g. the directory could not be made: the error that says so stands
        directory.params.unlink(missing_ok=True)
        if created:
            directory.path.rmdir()


@main.command()
@click.argument("source")
@click.option(
    "--generations",
    type=click.IntRange(min=1),
    help=(
        "Continue to this many generations in total (default: the total the run was started or last "
        "resumed with; without one, until stopped)."
    ),
)
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help=_SET_HELP)
@_backend_options
@_checkpoint_interval_option("0")
@click.option("--quiet", is_flag=True, help="Print nothing but errors and warnings.")
def resume(
    source: str,
    generations: int | None,
    sets: tuple[str, ...],
    backend: str | None,
    workers: int | None,
    ray_address: str | None,
    max_retries: int | None,
    batch_timeout: float | None,
    checkpoint_interval: float | None,
    quiet: bool,
) -> None:
    """Continue a run (SOURCE: its directory or checkpoint) exactly where it stopped.

    The backend is not part of a run: resume on any (default serial), the result is the same."""
    from ens3.checkpoint import find_checkpoint, load_checkpoint
    from ens3.evolution import Evolution
    from ens3.files import remove_stale_temporaries
    from ens3.params import parse_set
    from ens3.runner import RunDirectory, exclusive

    _interrupt_on_sigterm()
    path = find_checkpoint(source)
    click.get_current_context().with_resource(exclusive(path.parent))
    checkpoint = load_checkpoint(path)
    evaluator = _make_backend(backend, workers, ray_address, max_retries, batch_timeout)
    task = _task_of(checkpoint, path)
    run = Evolution.from_checkpoint(checkpoint, task, evaluator)
    directory = RunDirectory.of(path, saved_generation=run.generation)
    if generations is None:  # on to the total the run was started (or last resumed) with, if any
        generations = run.target_generations
    if generations is not None and generations <= run.generation:  # before anything is changed or written
        click.echo(f"{path}: already at generation {run.generation}; give a larger --generations", err=True)
        return
    run.target_generations = generations
    for stale in remove_stale_temporaries(directory.path):
        if not quiet:
            click.echo(f"removed {stale.name}, which a run killed while writing left", err=True)

    def progress_say(message: str) -> None:
        if not quiet or message.startswith("warning"):
            click.echo(message, err=True)

    directory.reload_params(run, progress_say)  # edits made while the run was stopped
    if sets:
        for key, old, new in run.set_params(parse_set(sets, run.params)):
            progress_say(f"--set: {key} {old!r} -> {new!r} from generation {run.generation + 1}")
    if sets or not directory.params.exists():  # otherwise the user's file stays as they left it
        directory.write_params(run)  # a failure is one line naming the file (ErrorGroup)
    if not quiet:
        click.echo(f"resuming {checkpoint.task} at generation {run.generation} in {directory.source}", err=True)
    _drive(run, directory, generations, quiet, checkpoint_interval or 0.0)


def _task_of(checkpoint: Any, path: Path) -> Any:
    """The task a checkpoint's run evolves for; a task this ens3 does not have is the user's error, naming the file."""
    from tasks import get_task

    try:
        return get_task(checkpoint.task)
    except Ens3Error as exc:
        raise UserError(f"{path}: {exc}") from None


def _report_task_failure(exc: Exception) -> None:
    """A task that raised has a bug: its traceback (from whichever worker it ran in) goes to stderr first."""
    from ens3.evaluation import TaskFailed

    if isinstance(exc, TaskFailed):
        click.echo(f"{exc.details.rstrip()}\n(a bug in the task, not a failure of the simulator)", err=True)


def _drive(run: Any, directory: Any, generations: int | None, quiet: bool, checkpoint_interval: float = 0.0) -> None:
    from ens3.backends import EvaluationFailed
    from ens3.cli.progress import Progress
    from ens3.evaluation import TaskFailed
    from ens3.evolution import DiedOut
    from ens3.runner import WriteFailed, drive

    progress = Progress(generations, quiet)
    try:
        with run.backend:
            stopped = drive(run, directory, generations, progress, checkpoint_interval)
    except KeyboardInterrupt:  # perhaps while a checkpoint was being written: the one before it is on disk
        progress.close()
        saved = directory.saved_generation
        click.echo(
            f"stopped at once; the checkpoint of generation {saved} is intact: ens3 resume {directory.source}"
            if saved
            else "stopped at once, before the first checkpoint",
            err=True,
        )
        sys.exit(130)
    except DiedOut as exc:
        progress.close()
        raise UserError(
            f"{exc}. The checkpoint of generation {run.generation} is intact: continue with elitism, "
            f"ens3 resume {directory.source} --set keep_best=1"
        ) from None
    except (EvaluationFailed, TaskFailed) as exc:
        progress.close()
        kept = (
            f"The checkpoint of generation {run.generation} is intact: ens3 resume {directory.source}"
            if run.generation
            else "No generation was completed."
        )
        _report_task_failure(exc)
        click.echo(f"error: generation {run.generation + 1} could not be evaluated: {exc}. {kept}", err=True)
        sys.exit(3)
    except WriteFailed as exc:
        progress.close()
        saved = directory.saved_generation
        kept = (
            f"The checkpoint of generation {saved} is intact: once the disk has room, ens3 resume {directory.source}"
            if saved
            else "No checkpoint was written."
        )
        click.echo(f"error: {exc}. {kept}", err=True)
        sys.exit(3)
    progress.close()
    if run.generation and not quiet:  # the result, on stdout (DESIGN.md); progress and notes went to stderr
        best = run.best
        click.echo(
            f"generation {run.generation}: best system fitness {best.system_fitness[0]:.4f} "
            f"(raw {best.raw_fitness[0]:.4f}, {int(best.n_hidden[0])} hidden, "
            f"{_count(int(best.n_synapses[0]), 'synapse')}) in {directory.best}"
        )
    if stopped:
        click.echo(f"stopped at generation {run.generation}; continue with: ens3 resume {directory.source}", err=True)


@main.command()
@click.argument("source")
@click.option("--json", "as_json", is_flag=True, help="One JSON object (generation, params, best, history …).")
def inspect(source: str, as_json: bool) -> None:
    """Summarise a run (SOURCE: its directory or checkpoint)."""
    from ens3.checkpoint import find_checkpoint, load_checkpoint

    path = find_checkpoint(source)
    c = load_checkpoint(path)
    best: dict[str, Any] | None = None
    if c.best is not None:
        best = {
            "raw_fitness": float(c.best.raw_fitness[0]),
            "system_fitness": float(c.best.system_fitness[0]),
            "hidden": int(c.best.n_hidden[0]),
            "synapses": int(c.best.n_synapses[0]),
            "id": int(c.best.ids[0]),
            "generation": c.best_generation,
        }
    summary = {
        "checkpoint": str(path),
        "task": c.task,
        "generation": c.generation,
        "population_size": len(c.population),
        "seed": c.seed,
        "params": c.params,
        "best": best,
        "target_generations": c.target_generations,
        "history": {column: values.tolist() for column, values in c.history.items()},
        "param_log": [{"generation": g, "key": k, "old": o, "new": n} for g, k, o, n in c.param_log],
    }
    if as_json:
        click.echo(json.dumps(summary))
        return
    parents = _count(len(c.population), "parent")
    click.echo(f"{path}: task {c.task}, seed {c.seed}, generation {c.generation}, {parents}")
    if best:
        click.echo(
            f"best: system fitness {best['system_fitness']:.6g} (raw {best['raw_fitness']:.6g}), "
            f"{best['hidden']} hidden, {_count(best['synapses'], 'synapse')}, id {best['id']}, "
            f"found in generation {best['generation']}"
        )
    history = c.history
    for g in range(max(0, c.generation - 5), c.generation):
        click.echo(
            f"  generation {g + 1:>5}: best {history['best_system'][g]:.6g}  mean {history['mean_system'][g]:.6g}"
            f"  size {history['best_hidden'][g]}h/{history['best_synapses'][g]}s  "
            f"population {history['population'][g]}"
        )
    for g, key, old, new in c.param_log:
        click.echo(f"  changed after generation {g}: {key} {old} -> {new}")


_EXPORT_FORMATS = ["json", "evosun-xml", "nerd-onn", "c", "python", "dot", "svg", "png"]


@main.command()
@click.argument("source")
@click.option(
    "--individual",
    default="best",
    show_default=True,
    metavar="best|rank:K|id:N",
    help=(
        "From a checkpoint: the best ever, the K-th best current parent, or the individual with id N; "
        "from an ISEE <Evolution> file: the highest SysPerf, the K-th of the last generation, or PIN N."
    ),
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(_EXPORT_FORMATS),
    help=(
        "Output format (default: from the -o suffix: .json .xml .onn .c .py .dot .svg .png; else json, "
        "or c for a whole controller)."
    ),
)
@click.option(
    "-o",
    "--output",
    "output",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="File to write; for --format c, FILE.c and FILE.h are written side by side.",
)
@click.option(
    "--prefix",
    default="ens3_net",
    show_default=True,
    metavar="NAME",
    help="Names of the C code: NAME_step, NAME_reset, NAME_state, NAME_N_INPUTS … (a C identifier).",
)
def export(source: str, individual: str, fmt: str | None, output: Path, prefix: str) -> None:
    """Write a network (SOURCE: a run directory, checkpoint, network file or module name) in another format,
    or a whole controller (obstacle-avoidance-wd02 …, sound-tropism-…, behavior-fusion-wd02|wd06) as C.

    Formats: json (ens3.neuromodule/1), evosun-xml (ISEE/EvoSun <Net>), nerd-onn (NERD .onn),
    c (C99 FILE.c + FILE.h), python (dependency-free module), dot, svg, png (drawings).
    Prints the files written; what a format cannot hold is reported as a warning (docs/export.md).

    \b
    Examples:
      ens3 export simple-auditory --format c -o net.c
      ens3 export behavior-fusion-wd02 -o fusion.c
      ens3 export runs/auditory-lowpass --individual rank:2 -o best.xml
      ens3 export simple-auditory -o simple-auditory.png
    """
    import warnings

    from ens3.cli.networks import is_unknown_name, resolve_network
    from ens3.errors import NetworkError
    from ens3.formats import LossWarning, drawing, format_for_suffix
    from ens3.formats import export as write_format
    from tasks import controller_c

    check_writable(output)
    fmt = fmt or format_for_suffix(output)
    if source in controller_c.NAMES:  # a whole controller: its networks and the fusion logic, as C
        if fmt not in ("c", None):
            raise UserError(f"{source} is a whole controller and exports only as C (--format c)")
        for path in controller_c.write(controller_c.controller(source), output, prefix=prefix):
            click.echo(str(path))
        return
    try:
        module = resolve_network(source, individual)
    except NetworkError as error:  # a bare name that is no module: perhaps a mistyped controller
        if not is_unknown_name(source):
            raise
        raise NetworkError(f"{error}; the whole controllers (C only): {', '.join(controller_c.NAMES)}") from None
    reported = (LossWarning, drawing.RendererWarning)
    with warnings.catch_warnings(record=True) as caught:
        for category in reported:
            warnings.simplefilter("always", category)
        written = write_format(module, fmt or "json", output, prefix=prefix)
    for warning in caught:
        if issubclass(warning.category, reported):
            click.echo(f"warning: {warning.message}", err=True)
        else:
            warnings.warn_explicit(warning.message, warning.category, warning.filename, warning.lineno)
    for path in written:
        click.echo(str(path))


@main.command()
@click.argument("source")
@click.option(
    "--evaluations",
    type=click.IntRange(min=1),
    default=8,
    show_default=True,
    help="Evaluations of each candidate, with episode seeds 0…N−1 (the same for every candidate).",
)
@_backend_options
@click.option("--json", "as_json", is_flag=True, help="One JSON object: the candidates, best mean first.")
def evaluate(
    source: str,
    evaluations: int,
    backend: str | None,
    workers: int | None,
    ray_address: str | None,
    max_retries: int | None,
    batch_timeout: float | None,
    as_json: bool,
) -> None:
    """Evaluate a simulator run's best ever and its parents again, on fixed seeds, and rank them.

    The best ever is the run's highest single evaluation, among new sensor noise every generation: often the
    luckiest rather than the best. Export the one that ranks first with ens3 export SOURCE --individual id:N."""
    from ens3.backends import EvaluationFailed
    from ens3.checkpoint import find_checkpoint, load_checkpoint
    from ens3.evaluation import TaskFailed
    from ens3.reevaluation import candidates_of, reevaluate

    path = find_checkpoint(source)
    checkpoint = load_checkpoint(path)
    task = _task_of(checkpoint, path)
    evaluator = _make_backend(backend, workers, ray_address, max_retries, batch_timeout)
    try:
        with _evaluations_bar(len(candidates_of(checkpoint)) * evaluations, quiet=as_json) as done:
            ranked = reevaluate(checkpoint, task, evaluations, evaluator, done)
    except (EvaluationFailed, TaskFailed) as exc:
        _report_task_failure(exc)
        click.echo(f"error: the candidates could not be evaluated: {exc}", err=True)
        sys.exit(3)
    if as_json:
        click.echo(
            json.dumps(
                {
                    "checkpoint": str(path),
                    "task": checkpoint.task,
                    "generation": checkpoint.generation,
                    "evaluations": evaluations,
                    "episode_seeds": list(range(evaluations)),
                    "candidates": [
                        {
                            "id": c.id,
                            "age": c.age,
                            "best_ever": c.best_ever,
                            "recorded_system": c.recorded,
                            "mean_system": c.mean,
                            "sd_system": c.sd,
                            "system": c.scores.tolist(),
                        }
                        for c in ranked
                    ],
                }
            )
        )
        return
    click.echo(
        f"{path}: task {checkpoint.task}, generation {checkpoint.generation}; the best ever and the parents, "
        f"{_count(evaluations, 'evaluation')} each (episode seeds 0–{evaluations - 1}), system fitness:"
    )
    click.echo(f"  {'rank':>4}  {'individual':<22}{'age':>4}  {'recorded':>9}  {'mean':>9}  {'sd':>8}")
    for rank, c in enumerate(ranked, 1):
        name = f"id:{c.id}" + (" (best ever)" if c.best_ever else "")
        click.echo(f"  {rank:>4}  {name:<22}{c.age:>4}  {c.recorded:>9.4f}  {c.mean:>9.4f}  {c.sd:>8.4f}")
    click.echo(f"export the first: ens3 export {source} --individual id:{ranked[0].id} -o FILE.json")


@contextlib.contextmanager
def _evaluations_bar(total: int, quiet: bool) -> Iterator[Callable[[int], None] | None]:
    """A bar of ``total`` evaluations on a terminal (stderr); yields its ``done(n)``, or None when not shown."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    with Progress(
        BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), console=Console(stderr=True), transient=True
    ) as bar:
        task = bar.add_task("evaluations", total=total)
        yield lambda n: bar.advance(task, n)


@main.command()
@click.option("--json", "as_json", is_flag=True, help="One JSON object: task name -> its one-line summary.")
def tasks(as_json: bool) -> None:
    """List the evolution tasks (`ens3 evolve NAME`)."""
    from tasks.registry import task_names, task_summary

    summaries = {name: task_summary(name) for name in task_names()}
    if as_json:
        click.echo(json.dumps(summaries))
        return
    width = max(map(len, summaries))
    for name, summary in summaries.items():
        click.echo(f"{name:<{width}}  {summary}")


@main.command()
@click.argument("source")
@click.option(
    "-o", "--output", type=click.Path(dir_okay=False, path_type=Path), help="PNG file (default: DIR/history.png)."
)
def plot(source: str, output: Path | None) -> None:
    """Draw a run's fitness and network-size history as a PNG."""
    from ens3.checkpoint import find_checkpoint, load_checkpoint
    from ens3.plot import plot_history

    path = find_checkpoint(source)
    c = load_checkpoint(path)
    output = output or path.parent / "history.png"
    check_figure(output)
    plot_history(c.history, output, title=f"{c.task} (seed {c.seed})")
    click.echo(str(output))


def _save_npy(array: np.ndarray, path: Path) -> None:
    """Write ``array`` to exactly ``path`` (numpy would add .npy), atomically."""
    from ens3.files import replacing

    with replacing(path) as tmp, open(tmp, "wb") as fh:
        np.save(fh, array)


def _print_summary(module: Any, signals: np.ndarray, rate_hz: float | None) -> None:
    T = signals.shape[0]
    duration = f", {T / rate_hz:g} s at {rate_hz:g} Hz" if rate_hz else ""
    click.echo(f"{module.name or 'network'}: {T} steps{duration}")
    labels = module.labels()
    width = max(len("neuron"), *(len(label) for label in labels))
    click.echo(f"  {'neuron':<{width}}  {'role':<6}  {'min':>9}  {'max':>9}  {'mean':>9}  {'last':>9}")
    for k, (label, neuron) in enumerate(zip(labels, module.neurons)):
        s = signals[:, k]
        click.echo(
            f"  {label:<{width}}  {neuron.role:<6}  {s.min():9.4f}  {s.max():9.4f}  {s.mean():9.4f}  {s[-1]:9.4f}"
        )


def _register_subcommands() -> None:
    from ens3.cli.analyze import analyze
    from ens3.cli.sim import sim

    main.add_command(analyze)
    main.add_command(sim)


_register_subcommands()

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
