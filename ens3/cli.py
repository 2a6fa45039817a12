"""The ``ens3`` command line (DESIGN.md fixes its contracts).

Results go to stdout, progress and errors to stderr. A user-caused error (any
:class:`ens3.errors.Ens3Error`) ends the command with one line ``error: …`` and exit status 2.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from ens3.errors import Ens3Error


class _UserError(click.ClickException):
    exit_code = 2

    def show(self, file: Any = None) -> None:
        click.echo(f"error: {self.message}", err=True)


class _Group(click.Group):
    """Turns every :class:`Ens3Error` raised by a command into a one-line error, exit 2."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except Ens3Error as exc:
            raise _UserError(str(exc)) from None


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="ens3")
def main() -> None:
    """Evolve, run and analyse small recurrent neuro-modules (ENS³, Hinton, Data Reader)."""


@main.command()
@click.argument("network")
@click.option("--inputs", "inputs_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Input buffer: .npy, .csv, .wav or .h5, shape (T,) or (T, n_inputs).")
@click.option("--out", "out_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Write every neuron's signal, float64 (T, n_neurons) in the network's neuron order, as .npy.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Draw every neuron's signal, stacked, as a PNG.")
@click.option("--rate", "rate_hz", type=float, help="Sample rate in Hz for files that carry none (.npy, .csv).")
def run(network: str, inputs_path: Path, out_path: Path | None, plot_path: Path | None, rate_hz: float | None) -> None:
    """Execute NETWORK (a file or a library module name) over an input buffer.

    Prints each neuron's range; --out and --plot keep the whole signals.

    \b
    Example:
      ens3 run simple-auditory --inputs examples/sine-100-1000hz-48k.wav --plot simple.png
    """
    import datareader
    import hinton
    from tasks import resolve_network

    module = resolve_network(network)
    for target in (out_path, plot_path):
        _check_writable(target)
    buffer = datareader.load(inputs_path, rate_hz=rate_hz)
    if buffer.n_inputs != module.n_inputs:
        raise _UserError(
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


@main.command()
@click.option("--json", "as_json", is_flag=True, help="One JSON object: name -> description.")
def modules(as_json: bool) -> None:
    """List the book's neuro-modules shipped with ens3 (usable wherever a network file is)."""
    from tasks import load_module, module_names

    entries = {name: load_module(name) for name in module_names()}
    if as_json:
        click.echo(json.dumps({
            name: {"figure": m.meta.get("figure"), "inputs": m.n_inputs, "outputs": m.n_outputs,
                   "hidden": len(m.hidden), "synapses": len(m.synapses), "description": m.meta.get("description", "")}
            for name, m in entries.items()
        }, indent=2))  # fmt: skip
        return
    width = max(map(len, entries))
    for name, m in entries.items():
        summary = m.meta.get("description", "").split(":")[0].split(". ")[0]
        click.echo(f"{name:<{width}}  {m.meta.get('figure', ''):<10}  {summary}")


def _check_writable(path: Path | None) -> None:
    if path is not None and not path.resolve().parent.is_dir():
        raise _UserError(f"{path}: the folder {path.parent} does not exist; create it first")


def _save_npy(array: np.ndarray, path: Path) -> None:
    """Write ``array`` to exactly ``path`` (numpy would add .npy), atomically."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            np.save(fh, array)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _print_summary(module: Any, signals: np.ndarray, rate_hz: float | None) -> None:
    T = signals.shape[0]
    duration = f", {T / rate_hz:g} s at {rate_hz:g} Hz" if rate_hz else ""
    click.echo(f"{module.name or 'network'}: {T} steps{duration}")
    labels = module.labels()
    width = max(len("neuron"), *(len(label) for label in labels))
    click.echo(f"  {'neuron':<{width}}  {'role':<6}  {'min':>9}  {'max':>9}  {'mean':>9}  {'last':>9}")
    for k, (label, neuron) in enumerate(zip(labels, module.neurons)):
        s = signals[:, k]
        click.echo(f"  {label:<{width}}  {neuron.role:<6}  {s.min():9.4f}  {s.max():9.4f}  {s.mean():9.4f}  {s[-1]:9.4f}")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
