"""``ens3 analyze KIND NETWORK …``: the analyser on the command line (docs/analysis.md).

Each kind prints its key numbers as a short table, or one JSON object with ``--json``; ``--plot
PNG`` draws it. User errors (a bad range, an unknown neuron or synapse …) end with one line
``error: …`` and exit status 2, as everywhere in ens3. Register with ``main.add_command(analyze)``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Literal, cast, overload

import click
import numpy as np

from ens3.cli.common import ErrorGroup, UserError, check_figure


class _Group(ErrorGroup):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(self.commands)  # in the order of docs/analysis.md, not alphabetical

    def commands_hint(self, ctx: click.Context) -> str:
        return f"Kinds: {', '.join(self.list_commands(ctx))}"


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
def analyze() -> None:
    """Analyse a network (a file, a library module, or a run: its best): characteristic curves and dynamics.

    \b
    Kinds: freq-response, hysteresis, sweep, bifurcation, phase, spectrum, traces.
    Every kind prints its key numbers (--json: one JSON object) and draws them with --plot PNG.
    See docs/analysis.md for the definitions.
    """


# --- shared options and helpers -------------------------------------------------------------------


def _common(f: Any) -> Any:
    f = click.option(
        "--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path), help="Draw the result as a PNG."
    )(f)
    f = click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of the table.")(f)
    return click.argument("network")(f)


def _neuron_option(f: Any) -> Any:
    return click.option("--neuron", metavar="LABEL|ID", help="The neuron analysed (default: the first output).")(f)


def _range_options(
    default_from: float | None, default_to: float | None, default_steps: int, what: str
) -> Callable[[Any], Any]:
    def bound(default: float | None) -> dict[str, Any]:
        # no default at all when required: click >= 8.2 takes an explicit default=None as a value given
        return {"required": True} if default is None else {"default": default, "show_default": True}

    def decorate(f: Any) -> Any:
        f = click.option(
            "--steps",
            type=int,
            default=default_steps,
            show_default=True,
            help=f"Number of {what} values, both ends included.",
        )(f)
        f = click.option("--to", "stop", type=float, help=f"Last {what} value.", **bound(default_to))(f)
        return click.option("--from", "start", type=float, help=f"First {what} value.", **bound(default_from))(f)

    return decorate


def _finite(ctx: click.Context, param: click.Parameter, value: float | None) -> float | None:
    """Refuse nan and ±inf, which click's float type takes, for an option that must be an ordinary number."""
    if value is not None and not math.isfinite(value):
        raise click.BadParameter(f"{value:g} is not a finite number")
    return value


def _parameter_options(f: Any) -> Any:
    f = click.option(
        "--bias",
        "biases",
        multiple=True,
        metavar="NEURON",
        help="A bias to vary (label or id; repeatable: all take the value; '-NEURON' takes minus it).",
    )(f)
    return click.option(
        "--weight",
        "weights",
        multiple=True,
        metavar="SRC:TGT",
        help=(
            "A weight to vary, by labels or ids, e.g. O1:O1 (repeatable: all take the value; "
            "'-SRC:TGT' takes minus it, write --weight=-O1:O2)."
        ),
    )(f)


def _signal_options(f: Any) -> Any:
    f = click.option(
        "--input-value",
        type=float,
        default=0.0,
        show_default=True,
        callback=_finite,
        help="Constant value of the input neurons that are not driven.",
    )(f)
    f = click.option(
        "--input", "driven", multiple=True, metavar="LABEL|ID", help="Input neuron(s) the signal drives (default: all)."
    )(f)
    f = click.option(
        "--amplitude",
        type=float,
        default=1.0,
        show_default=True,
        callback=_finite,
        help="Amplitude of synthetic sines and chirps.",
    )(f)
    f = click.option(
        "--rate",
        "rate_hz",
        type=float,
        help="Update rate in Hz (default: the file's, else the network's own, e.g. 48000 for the auditory modules).",
    )(f)
    f = click.option(
        "--inputs",
        "inputs_path",
        type=click.Path(dir_okay=False, path_type=Path),
        help="Drive the network with a signal file (.npy, .csv, .wav, .h5), one column per input.",
    )(f)
    return click.option(
        "--tone",
        "tones",
        multiple=True,
        type=float,
        metavar="HZ",
        help="Drive the network with a unit sine of HZ (repeatable).",
    )(f)


def _load(network: str) -> Any:
    from ens3.cli.networks import resolve_network

    return resolve_network(network)


@overload
def _rate(module: Any, rate_hz: float | None, required: Literal[True] = True) -> float: ...
@overload
def _rate(module: Any, rate_hz: float | None, required: bool) -> float | None: ...
def _rate(module: Any, rate_hz: float | None, required: bool = True) -> float | None:
    """The update rate: ``--rate`` if given, else the network's ``meta.rate_hz`` (None if neither and not required)."""
    if rate_hz is not None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise UserError(f"--rate {rate_hz:g}: the update rate must be a positive number of Hz")
        return float(rate_hz)
    rate = module.meta.get("rate_hz")  # a positive number if there: NeuroModule validates it
    if rate is None:
        if required:
            raise UserError(f"network {module.name or 'network'!r} has no update rate; give --rate HZ")
        return None
    return float(rate)


def _positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0):
        raise UserError(f"{name} {value:g}: must be a positive number")


def _parameters(module: Any, weights: Sequence[str], biases: Sequence[str]) -> list[Any]:
    from hinton.analysis import parse_bias, parse_weight

    params = [parse_weight(module, w) for w in weights] + [parse_bias(module, b) for b in biases]
    if not params:
        raise UserError("name the parameter to vary: --weight SRC:TGT (e.g. O1:O1) or --bias NEURON")
    return params


def _values(start: float, stop: float, steps: int) -> np.ndarray:
    if not (math.isfinite(start) and math.isfinite(stop)) or stop <= start:
        raise UserError(f"--from {start:g} --to {stop:g}: --to must be above --from")
    if not math.isfinite(stop - start):
        raise UserError(f"--from {start:g} --to {stop:g}: the range is wider than a float holds; narrow it")
    if steps < 2:
        raise UserError(f"--steps {steps}: need at least 2 values")
    return np.linspace(start, stop, steps)


def _samples(seconds: float | None, rate: float | None, default: int, name: str) -> int:
    from hinton.analysis import check_length

    if seconds is None:
        return default
    if not (math.isfinite(seconds) and seconds >= 0):
        raise UserError(f"{name} {seconds:g}: must be a non-negative number of seconds")
    if rate is None:
        raise UserError(f"{name} is in seconds; give --rate HZ as well")
    check_length(seconds * rate, f"{name} {seconds:g} s at {rate:g} Hz")
    return int(round(seconds * rate))


def _not_with_file(inputs_path: Path | None, option: str, value: Any, why: str) -> None:
    """Refuse an option that only shapes a synthetic signal when the signal comes from a file."""
    if inputs_path is not None and value is not None:
        raise UserError(f"{option} {value:g} does not apply to --inputs {inputs_path.name}: {why}; drop one of them")


def _file_signal(
    module: Any, path: Path, *, tones: Sequence[float], rate_hz: float | None, driven: Sequence[str], input_value: float
) -> tuple[np.ndarray, float | None, str]:
    """Inputs (T, n_inputs) from a signal file, and their rate: ``--rate`` if given, else the file's, else the
    network's (as ``ens3 run`` and docs/analysis.md have it)."""
    import datareader
    from hinton.analysis import drive, driven_inputs

    if tones:
        raise UserError("give either --inputs FILE or --tone HZ, not both")
    name = module.name or "network"
    if module.n_inputs == 0:
        raise UserError(
            f"network {name!r} has no input neurons for {path.name} to drive; drop --inputs to run it autonomously"
        )
    positions = driven_inputs(module, driven)
    buffer = datareader.load(path, rate_hz=None if rate_hz is None else _rate(module, rate_hz))
    x = buffer.inputs
    if positions is not None or x.shape[1] != module.n_inputs:
        if x.shape[1] != 1:
            raise UserError(
                f"{path} has {x.shape[1]} columns but network {name!r} has {module.n_inputs} input "
                f"neuron(s); give one column per input neuron, or one column and --input"
            )
        x = drive(module, x[:, 0], positions, input_value)
    return x, buffer.rate_hz or _rate(module, None, required=False), path.name


def _signal(
    module: Any,
    *,
    tones: Sequence[float],
    rate: float | None,
    samples: int,
    amplitude: float,
    driven: Sequence[str],
    input_value: float,
) -> tuple[np.ndarray, str]:
    """Synthetic inputs (T, n_inputs): tones (in equal segments, phase-continuous) or constants."""
    from hinton.analysis import drive, driven_inputs

    positions = driven_inputs(module, driven)
    if tones:
        if module.n_inputs == 0:
            raise UserError(f"network {module.name or 'network'!r} has no input neurons to play --tone into")
        if rate is None:
            raise UserError("--tone needs an update rate; give --rate HZ")
        for f in tones:
            if not (math.isfinite(f) and 0 < f < rate / 2):
                raise UserError(
                    f"--tone {f:g}: frequencies must lie between 0 and the Nyquist frequency {rate / 2:g} Hz"
                )
        segment = np.minimum(np.arange(samples) * len(tones) // samples, len(tones) - 1)
        freq = np.asarray(tones, dtype=np.float64)[segment]
        s = amplitude * np.sin(2 * np.pi * np.cumsum(freq) / rate)
        return drive(module, s, positions, input_value), " then ".join(f"{f:g} Hz" for f in tones) + " sine"
    text = f"constant inputs {input_value:g}" if module.n_inputs else "no inputs"
    return np.full((samples, module.n_inputs), float(input_value)), text


def _emit(result: Any, as_json: bool, plot_path: Path | None, kind: str, table: Any) -> None:
    summary = result.summary()
    if plot_path is not None:
        from hinton.analysis_plots import PLOTTERS

        PLOTTERS[kind](result, plot_path)
        summary["plot"] = str(plot_path)
    if as_json:
        click.echo(json.dumps(summary, allow_nan=False))
    else:
        for line in table(summary):
            click.echo(line)
        if plot_path is not None:
            click.echo(f"plot: {plot_path}")


def _fmt(value: Any, spec: str = "9.4f") -> str:
    width = spec.split(".", maxsplit=1)[0]
    return "—".rjust(int(width) if width else 1) if value is None else format(value, spec)


def _rows(n: int, keep: Sequence[int] = (), limit: int = 24) -> list[int]:
    """Row indices to print: all of them when few, else about ``limit`` evenly spaced plus ``keep``."""
    if n <= limit:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, limit).round().astype(int).tolist()) | {k for k in keep if 0 <= k < n})


# --- the kinds ------------------------------------------------------------------------------------


@analyze.command("freq-response")
@_common
@_neuron_option
@_range_options(100.0, 1000.0, 91, "frequency [Hz]")
@click.option("--log", "log_spaced", is_flag=True, help="Space the frequencies logarithmically.")
@click.option("--rate", "rate_hz", type=float, help="Update rate in Hz (default: the network's own).")
@click.option(
    "--threshold",
    type=float,
    default=0.5,
    show_default=True,
    callback=_finite,
    help=(
        "A frequency passes when its measure reaches this value; the cutoff is the last one passing "
        "before the first, going up, that does not."
    ),
)
@click.option(
    "--measure",
    type=click.Choice(["ptp", "max", "amplitude"]),
    default="ptp",
    show_default=True,
    help="What must reach the threshold: peak-to-peak swing, maximum, or half the swing.",
)
@click.option("--amplitude", type=float, default=1.0, show_default=True, help="Amplitude of the input sines.")
@click.option("--input", "driven", multiple=True, metavar="LABEL|ID", help="Input neuron(s) driven (default: all).")
@click.option(
    "--input-value", type=float, default=0.0, show_default=True, callback=_finite, help="Value of the other inputs."
)
@click.option(
    "--settle",
    type=float,
    default=20.0,
    show_default=True,
    help="Transient, in periods of the lowest frequency, before the steady state.",
)
@click.option(
    "--periods",
    type=float,
    default=10.0,
    show_default=True,
    help="Steady-state window, in periods of the lowest frequency.",
)
def freq_response_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    neuron: str | None,
    start: float,
    stop: float,
    steps: int,
    log_spaced: bool,
    rate_hz: float | None,
    threshold: float,
    measure: str,
    amplitude: float,
    driven: tuple[str, ...],
    input_value: float,
    settle: float,
    periods: float,
) -> None:
    """Steady-state response to unit sines over a frequency range, and the cutoff (Fig. 5.2b, 5.5b, 5.9c).

    \b
    Example:
      ens3 analyze freq-response simple-auditory --from 100 --to 1000 --plot fr.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    rate = _rate(module, rate_hz)
    _positive("--amplitude", amplitude)
    _positive("--periods", periods)
    if not (math.isfinite(settle) and settle >= 0):
        raise UserError(f"--settle {settle:g}: must be a non-negative number of periods")
    freqs = analysis.frequency_grid(start, stop, steps, rate, log_spaced)
    result = analysis.freq_response(
        module,
        freqs,
        rate_hz=rate,
        threshold=threshold,
        measure=measure,
        neuron=None if neuron is None else analysis.find_neuron(module, neuron),
        driven=analysis.driven_inputs(module, driven),
        amplitude=amplitude,
        input_value=input_value,
        settle_periods=settle,
        periods=periods,
    )

    def table(s: dict[str, Any]) -> list[str]:
        cut = s["cutoff_hz"]
        head = [
            (
                f"{s['network']}: frequency response of {s['neuron']} to sines of amplitude {s['amplitude']:g} "
                f"at {s['rate_hz']:g} Hz (steady state: {s['window_s']:.3g} s after {s['settle_s']:.3g} s)"
            )
        ]
        if cut is None:
            head.append(f"cutoff: none — the lowest frequency does not reach {s['measure']} >= {s['threshold']:g}")
        else:
            edge = " (the end of the range: the cutoff lies higher)" if s["cutoff_at_edge"] else ""
            head.append(f"cutoff_hz: {cut:.1f}  ({s['measure']} >= {s['threshold']:g}){edge}")
        grid = [i for i, refined in enumerate(s["refined"]) if not refined]
        f = np.asarray(s["frequencies_hz"])[grid]
        near = [] if cut is None else [int(np.searchsorted(f, cut)) - 1, int(np.searchsorted(f, cut))]
        head.append(f"  {'freq [Hz]':>10}  {'max':>9}  {'min':>9}  {'ptp':>9}")
        for i in (grid[j] for j in _rows(len(f), near)):
            head.append(f"  {s['frequencies_hz'][i]:10.1f}  {s['max'][i]:9.4f}  {s['min'][i]:9.4f}  {s['ptp'][i]:9.4f}")
        return head

    _emit(result, as_json, plot_path, "freq-response", table)


@analyze.command("hysteresis")
@_common
@_neuron_option
@click.option("--input", "sweep_input", metavar="LABEL|ID", help="Sweep this input neuron (default: the first input).")
@click.option("--bias", "sweep_bias", metavar="NEURON", help="Sweep this neuron's bias instead of an input.")
@_range_options(-1.0, 1.0, 4000, "swept")
@click.option("--hold", type=int, default=50, show_default=True, help="Network updates per swept value.")
@click.option(
    "--input-value", type=float, default=0.0, show_default=True, callback=_finite, help="Value of the inputs not swept."
)
@click.option(
    "--vary",
    metavar="PARAM=V1,V2,…",
    help="One loop per value of a weight (SRC:TGT) or bias (NEURON), e.g. O1:O1=2,4,6 (Fig. 3.8).",
)
def hysteresis_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    neuron: str | None,
    sweep_input: str | None,
    sweep_bias: str | None,
    start: float,
    stop: float,
    steps: int,
    hold: int,
    input_value: float,
    vary: str | None,
) -> None:
    """Sweep an input (or a bias) slowly up and down: switching points and loop width (Fig. 3.8, 5.22).

    \b
    Example:
      ens3 analyze hysteresis antenna-2 --input I1 --from -1 --to 1 --plot loop.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    if sweep_input and sweep_bias:
        raise UserError("sweep either --input or --bias, not both")
    if sweep_input is None and sweep_bias is None:
        if module.n_inputs == 0:
            raise UserError(f"network {module.name or 'network'!r} has no inputs; sweep a bias with --bias NEURON")
        sweep_input = module.labels()[[n.role for n in module.neurons].index("input")]
    family = None
    if vary:
        spec, _, listed = vary.rpartition("=")
        if not spec or not listed:
            raise UserError(f"--vary {vary!r}: write PARAM=V1,V2,… e.g. O1:O1=2,4,6")
        try:
            values = [float(v) for v in listed.split(",") if v.strip()]
        except ValueError:
            raise UserError(f"--vary {vary!r}: the values must be numbers separated by commas") from None
        if not values:
            raise UserError(f"--vary {vary!r}: give at least one value")
        if not all(math.isfinite(v) for v in values):
            raise UserError(f"--vary {vary!r}: the values must be finite numbers")
        weight = ":" in spec or "->" in spec
        param = analysis.parse_weight(module, spec) if weight else analysis.parse_bias(module, spec)
        family = ([param], values)
    result = analysis.hysteresis(
        module,
        start=start,
        stop=stop,
        steps=steps,
        hold=hold,
        input_value=input_value,
        family=family,
        sweep_input=None if sweep_input is None else analysis.find_neuron(module, sweep_input),
        sweep_bias=None if sweep_bias is None else analysis.find_neuron(module, sweep_bias),
        neuron=None if neuron is None else analysis.find_neuron(module, neuron),
    )

    def table(s: dict[str, Any]) -> list[str]:
        lines = [
            (
                f"{s['network']}: hysteresis of {s['neuron']}, {s['swept']} swept {s['from']:g} -> {s['to']:g} -> "
                f"{s['from']:g} ({s['steps']} values, step {s['step']:.3g}, {s['hold']} updates each)"
            ),
            f"  {'loop':<24}  {'switch up':>10}  {'switch down':>11}  {'width':>9}  {'low':>8}  {'high':>8}",
        ]
        for loop in s["loops"]:
            width = "     open" if loop["open"] else _fmt(loop["width"], "9.4f") if loop["hysteresis"] else "  no loop"
            lines.append(
                f"  {loop['label']:<24}  {_fmt(loop['switch_up'], '10.4f')}  "
                f"{_fmt(loop['switch_down'], '11.4f')}  {width}  {loop['output_low']:8.4f}  "
                f"{loop['output_high']:8.4f}"
            )
        if any(loop["open"] for loop in s["loops"]):
            lines.append("  open: switched one way only; the loop is wider than the swept range")
        return lines

    _emit(result, as_json, plot_path, "hysteresis", table)


@analyze.command("sweep")
@_common
@_neuron_option
@_parameter_options
@_range_options(None, None, 51, "parameter")
@_signal_options
@click.option(
    "--duration", type=float, help="Run length in seconds for networks without inputs (default 4096 samples)."
)
@click.option(
    "--transient",
    type=float,
    help=(
        "Seconds discarded before the steady state (default: 20 periods of each tone; 0 for a file; "
        "a quarter of the run without inputs)."
    ),
)
@click.option(
    "--show",
    "show",
    metavar="V1,V2,…",
    help="Parameter values whose output-against-input loops are drawn (default: first, middle, last).",
)
def sweep_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    neuron: str | None,
    weights: tuple[str, ...],
    biases: tuple[str, ...],
    start: float,
    stop: float,
    steps: int,
    tones: tuple[float, ...],
    inputs_path: Path | None,
    rate_hz: float | None,
    amplitude: float,
    driven: tuple[str, ...],
    input_value: float,
    duration: float | None,
    transient: float | None,
    show: str | None,
) -> None:
    """Step a weight or bias over a range: the steady-state output range for each value and signal (Fig. 5.4).

    \b
    Example:
      ens3 analyze sweep simple-auditory --weight O1:O1 --from 0 --to 2.5 --tone 100 --tone 1000 --plot w2.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    params = _parameters(module, weights, biases)
    values = _values(start, stop, steps)
    _positive("--amplitude", amplitude)
    neuron_pos = None if neuron is None else analysis.find_neuron(module, neuron)
    positions = analysis.driven_inputs(module, driven)
    signals = []
    rate: float | None
    if duration is not None and (tones or inputs_path is not None):
        raise UserError(
            f"--duration {duration:g} sets the length of a run without inputs only; a --tone lasts 30 "
            f"periods and --inputs its file; drop --duration"
        )
    if tones:
        if module.n_inputs == 0:
            raise UserError(f"network {module.name or 'network'!r} has no input neurons to play --tone into")
        if inputs_path is not None:
            raise UserError("give either --inputs FILE or --tone HZ, not both")
        rate = _rate(module, rate_hz)
        for f in tones:
            sig = analysis.tone_signal(
                module, f, rate_hz=rate, amplitude=amplitude, driven=positions, input_value=input_value
            )
            if transient is not None:
                sig.transient = min(_samples(transient, rate, 0, "--transient"), len(sig.inputs) - 2)
            signals.append(sig)
    elif inputs_path is not None:
        x, rate, text = _file_signal(
            module, inputs_path, tones=(), rate_hz=rate_hz, driven=driven, input_value=input_value
        )
        skip = _samples(transient, rate, 0, "--transient")
        if skip >= len(x) - 1:
            cut = f" of which --transient {transient:g} s discards {skip}" if skip else ""
            raise UserError(f"{inputs_path.name} has {len(x)} sample(s){cut}; a steady state needs at least 2")
        signals.append(analysis.Signal(text, x, rate, skip))
    elif module.n_inputs == 0:
        rate = _rate(module, rate_hz, required=False)
        samples = _samples(duration, rate, 4096, "--duration")
        skip = _samples(transient, rate, samples // 4, "--transient")
        if samples < 4 or skip >= samples - 1:
            raise UserError("--duration must be longer than --transient")
        signals.append(analysis.Signal("autonomous", np.empty((samples, 0)), rate, skip))
    else:
        raise UserError(f"network {module.name or 'network'!r} has inputs: give the signal, --tone HZ or --inputs FILE")
    if show:
        try:
            shown = [float(v) for v in show.split(",") if v.strip()]
        except ValueError:
            raise UserError(f"--show {show!r}: give numbers separated by commas") from None
    else:
        shown = [values[0], values[len(values) // 2], values[-1]]
    if module.n_inputs == 0:
        shown = []
    result = analysis.parameter_sweep(module, params, values, signals, neuron=neuron_pos, show=shown)

    def table(s: dict[str, Any]) -> list[str]:
        lines = [
            (
                f"{s['network']}: steady-state output of {s['neuron']} while {s['parameter']} steps "
                f"{s['values'][0]:g} -> {s['values'][-1]:g}"
            )
        ]
        head = f"  {'value':>8}" + "".join(
            f"  {sig['signal'] + ' min':>14}  {sig['signal'] + ' max':>14}" for sig in s["signals"]
        )
        lines.append(head)
        for i in _rows(len(s["values"]), limit=60):
            lines.append(
                f"  {s['values'][i]:8.4g}"
                + "".join(f"  {sig['min'][i]:14.4f}  {sig['max'][i]:14.4f}" for sig in s["signals"])
            )
        return lines

    _emit(result, as_json, plot_path, "sweep", table)


@analyze.command("bifurcation")
@_common
@_neuron_option
@_parameter_options
@_range_options(None, None, 201, "parameter")
@click.option("--transient", type=int, default=2000, show_default=True, help="Steps discarded before the attractor.")
@click.option("--keep", type=int, default=500, show_default=True, help="Steps kept as the attractor.")
@click.option(
    "--input-value", type=float, default=0.0, show_default=True, callback=_finite, help="Constant value of every input."
)
def bifurcation_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    neuron: str | None,
    weights: tuple[str, ...],
    biases: tuple[str, ...],
    start: float,
    stop: float,
    steps: int,
    transient: int,
    keep: int,
    input_value: float,
) -> None:
    """The attractor of a neuron against a parameter: fixed point, period-k, quasi-periodic, chaotic (Fig. 3.7).

    \b
    Example:
      ens3 analyze bifurcation so2-oscillator --weight O1:O1 --weight O2:O2 --from 0.5 --to 2 --plot bif.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    params = _parameters(module, weights, biases)
    values = _values(start, stop, steps)
    result = analysis.bifurcation(
        module,
        params,
        values,
        transient=transient,
        keep=keep,
        input_value=input_value,
        neuron=None if neuron is None else analysis.find_neuron(module, neuron),
    )

    def table(s: dict[str, Any]) -> list[str]:
        lines = [
            (
                f"{s['network']}: attractor of {s['neuron']} against {s['parameter']} "
                f"({len(s['points'])} values, {transient} steps transient, {keep} kept)"
            )
        ]
        for change in s["transitions"]:
            a, b = change["between"]
            lines.append(f"  {change['from']} -> {change['to']} between {a:.4g} and {b:.4g}")
        if not s["transitions"]:
            lines.append(f"  {s['points'][0]['class']} over the whole range")
        lines.append(f"  {'value':>9}  {'class':<16}  {'distinct':>8}  {'min':>8}  {'max':>8}  {'lyapunov':>9}")
        keep_rows = [i for i, p in enumerate(s["points"]) if i and p["class"] != s["points"][i - 1]["class"]]
        keep_rows += [i - 1 for i in keep_rows]
        for i in _rows(len(s["points"]), keep_rows):
            p = s["points"][i]
            lam = "     -inf" if p["lyapunov"] is None else f"{p['lyapunov']:9.4f}"
            lines.append(
                f"  {p['value']:9.4g}  {p['class']:<16}  {p['distinct']:8d}  {p['min']:8.4f}  {p['max']:8.4f}  {lam}"
            )
        return lines

    _emit(result, as_json, plot_path, "bifurcation", table)


@analyze.command("phase")
@_common
@click.option(
    "--x", "x_neuron", metavar="LABEL|ID", help="Neuron on the horizontal axis (default: the first computing one)."
)
@click.option("--y", "y_neuron", metavar="LABEL|ID", help="Neuron on the vertical axis (default: the next one).")
@click.option("--steps", type=int, help="Steps run, the transient included (default 6000; with --inputs: the file's).")
@click.option("--transient", type=int, default=1000, show_default=True, help="Steps discarded first.")
@_signal_options
def phase_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    x_neuron: str | None,
    y_neuron: str | None,
    steps: int,
    transient: int,
    tones: tuple[float, ...],
    inputs_path: Path | None,
    rate_hz: float | None,
    amplitude: float,
    driven: tuple[str, ...],
    input_value: float,
) -> None:
    """The phase portrait of two neurons: ranges, rotation, frequency, closed or not (Fig. 5.26b).

    \b
    Example:
      ens3 analyze phase so2-oscillator --x O1 --y O2 --plot phase.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    _not_with_file(inputs_path, "--steps", steps, "the file's length is the run")
    if inputs_path is not None:
        x, rate, _ = _file_signal(
            module, inputs_path, tones=tones, rate_hz=rate_hz, driven=driven, input_value=input_value
        )
    else:
        steps = 6000 if steps is None else steps
        if steps < 4 or transient < 0:
            raise UserError(f"--steps {steps} / --transient {transient}: need steps >= 4 and transient >= 0")
        analysis.check_length(steps, f"--steps {steps}")
        rate = _rate(module, rate_hz, required=bool(tones))
        x, _ = _signal(
            module, tones=tones, rate=rate, samples=steps, amplitude=amplitude, driven=driven, input_value=input_value
        )
    result = analysis.phase_portrait(
        module,
        x,
        transient=transient,
        rate_hz=rate,
        x=None if x_neuron is None else analysis.find_neuron(module, x_neuron),
        y=None if y_neuron is None else analysis.find_neuron(module, y_neuron),
    )

    def table(s: dict[str, Any]) -> list[str]:
        lines = [
            f"{s['network']}: phase portrait of {s['y']} against {s['x']} ({s['samples']} steps after {transient})",
            f"  class: {s['class']}{' (closed orbit)' if s['closed'] else ''}"
            + (f", period {s['period']} steps" if s["period"] and s["period"] > 1 else ""),
            f"  {s['x']} range: {s['x_range'][0]:.4f} .. {s['x_range'][1]:.4f}",
            f"  {s['y']} range: {s['y_range'][0]:.4f} .. {s['y_range'][1]:.4f}",
            f"  lyapunov: {'-inf' if s['lyapunov'] is None else format(s['lyapunov'], '.3g')}",
        ]
        if s["rotation_per_step"] is not None:
            per = f"{s['rotation_per_step']:+.5f} cycles/step ({s['direction']})"
            freq = f", {s['frequency_hz']:.4g} Hz at {s['rate_hz']:g} Hz" if s["frequency_hz"] is not None else ""
            lines.append(f"  rotation: {per}{freq}")
        return lines

    _emit(result, as_json, plot_path, "phase", table)


@analyze.command("spectrum")
@_common
@_neuron_option
@click.option("--duration", type=float, help="Seconds analysed after the transient (default: 4096 samples).")
@click.option("--transient", type=float, help="Seconds discarded first (default: 256 samples).")
@_signal_options
def spectrum_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    neuron: str | None,
    duration: float | None,
    transient: float | None,
    tones: tuple[float, ...],
    inputs_path: Path | None,
    rate_hz: float | None,
    amplitude: float,
    driven: tuple[str, ...],
    input_value: float,
) -> None:
    """The FFT of a neuron's signal at its update rate: dominant frequency and amplitude (Fig. 5.27b).

    \b
    Example:
      ens3 analyze spectrum so2-oscillator --neuron O1 --rate 25.6 --plot fft.png
    """
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    _not_with_file(inputs_path, "--duration", duration, "the whole file after --transient is analysed")
    if inputs_path is not None:
        x, rate, _ = _file_signal(
            module, inputs_path, tones=tones, rate_hz=rate_hz, driven=driven, input_value=input_value
        )
        if rate is None:
            raise UserError(f"{inputs_path} carries no sample rate, nor has the network one; give --rate HZ")
        skip = _samples(transient, rate, 256, "--transient")
    else:
        rate = _rate(module, rate_hz)
        skip = _samples(transient, rate, 256, "--transient")
        n = _samples(duration, rate, 4096, "--duration")
        if n < 16:
            raise UserError(f"--duration {duration:g} s gives {n} samples; the spectrum needs at least 16")
        analysis.check_length(skip + n, f"--transient and --duration ({skip} + {n} samples)")
        x, _ = _signal(
            module,
            tones=tones,
            rate=rate,
            samples=skip + n,
            amplitude=amplitude,
            driven=driven,
            input_value=input_value,
        )
    result = analysis.spectrum(
        module,
        x,
        rate_hz=rate,
        transient=min(skip, max(0, len(x) - 16)),
        neuron=None if neuron is None else analysis.find_neuron(module, neuron),
    )

    def table(s: dict[str, Any]) -> list[str]:
        lines = [
            (
                f"{s['network']}: spectrum of {s['neuron']} at {s['rate_hz']:g} Hz ({s['samples']} samples after "
                f"{s['transient_s']:.3g} s, resolution {s['resolution_hz']:.3g} Hz)"
            )
        ]
        if s["dominant_hz"] is None:
            lines.append("  dominant_hz: none (the signal is constant)")
        else:
            lines.append(
                f"  dominant_hz: {s['dominant_hz']:.4f}  (period {s['period_s']:.4g} s), amplitude {s['amplitude']:.4f}"
            )
        lines.append(f"  mean {s['mean']:.4f}, rms about the mean {s['rms']:.4f}")
        for p in s["peaks"]:
            lines.append(f"  peak {p['frequency_hz']:10.4f} Hz  amplitude {p['amplitude']:.4f}")
        return lines

    _emit(result, as_json, plot_path, "spectrum", table)


@analyze.command("traces")
@_common
@_signal_options
@click.option("--chirp", metavar="F0:F1", help="Drive with a linear frequency sweep from F0 to F1 Hz (Fig. 5.3a).")
@click.option(
    "--duration", type=float, help="Seconds of synthetic signal (default: 0.4 s of --tone/--chirp, else 1000 steps)."
)
def traces_cmd(
    network: str,
    as_json: bool,
    plot_path: Path | None,
    tones: tuple[float, ...],
    inputs_path: Path | None,
    rate_hz: float | None,
    amplitude: float,
    driven: tuple[str, ...],
    input_value: float,
    chirp: str | None,
    duration: float | None,
) -> None:
    """Every neuron's signal over an input file or a synthetic signal: min, max, mean (Fig. 5.7, 5.18).

    \b
    Example:
      ens3 analyze traces advanced-auditory --tone 100 --tone 1000 --duration 0.2 --plot traces.png
    """
    import datareader
    from hinton import analysis

    module = _load(network)
    check_figure(plot_path)
    if chirp and (tones or inputs_path):
        raise UserError("give one signal: --chirp, --tone or --inputs")
    _not_with_file(inputs_path, "--duration", duration, "the file's length is the run")
    if inputs_path is not None:
        x, rate, text = _file_signal(
            module, inputs_path, tones=tones, rate_hz=rate_hz, driven=driven, input_value=input_value
        )
    else:
        rate = _rate(module, rate_hz, required=bool(tones or chirp))
        # with tones or a chirp the rate is required: not None
        samples = _samples(
            duration, rate, int(round(0.4 * cast(float, rate))) if tones or chirp else 1000, "--duration"
        )
        if samples < 1:
            raise UserError("--duration gives no samples; make it longer")
        if chirp:
            try:
                f0, f1 = (float(v) for v in chirp.split(":"))
            except ValueError:
                raise UserError(f"--chirp {chirp!r}: write F0:F1 in Hz, e.g. 100:1000") from None
            assert rate is not None  # required with a chirp
            # a unit chirp scaled afterwards: --amplitude means the same as for --tone (synth keeps to [-1, 1])
            buffer = datareader.synth.sweep(f0, f1, duration_s=samples / rate, rate_hz=rate)
            x = analysis.drive(
                module, amplitude * buffer.inputs[:, 0], analysis.driven_inputs(module, driven), input_value
            )
            text = f"{f0:g}-{f1:g} Hz chirp"
        else:
            x, text = _signal(
                module,
                tones=tones,
                rate=rate,
                samples=samples,
                amplitude=amplitude,
                driven=driven,
                input_value=input_value,
            )
    result = analysis.traces(module, x, rate_hz=rate, description=text)

    def table(s: dict[str, Any]) -> list[str]:
        length = f", {s['duration_s']:g} s at {s['rate_hz']:g} Hz" if s["duration_s"] else ""
        lines = [f"{s['network']} over {s['signal']}: {s['samples']} steps{length}"]
        width = max(6, *(len(n["neuron"]) for n in s["neurons"]))
        lines.append(f"  {'neuron':<{width}}  {'role':<6}  {'min':>9}  {'max':>9}  {'mean':>9}")
        for n in s["neurons"]:
            lines.append(
                f"  {n['neuron']:<{width}}  {n['role']:<6}  {n['min']:9.4f}  {n['max']:9.4f}  {n['mean']:9.4f}"
            )
        return lines

    _emit(result, as_json, plot_path, "traces", table)
