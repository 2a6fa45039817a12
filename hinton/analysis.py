"""The analyser: the numbers behind the book's characteristic curves and dynamics figures.

What Hinton's analyser and ISEE's Brightwell tools did for the book (Fig. 3.7–3.8, 5.2b, 5.4,
5.5b, 5.7, 5.9c, 5.22, 5.25–5.27), as plain functions returning result objects:

- :func:`freq_response` — unit sines over a frequency range; steady-state output max, min and
  swing per frequency; the cutoff frequency at a threshold.
- :func:`hysteresis` — an input or a bias swept slowly up and then down; the switching points and
  the loop width (optionally for a family of values of one weight or bias, Fig. 3.8).
- :func:`parameter_sweep` — the steady-state response to a signal while a weight or bias steps over
  a range (Fig. 5.4).
- :func:`bifurcation` — the attractor of a neuron against a parameter: the values visited after a
  transient, the period, the largest Lyapunov exponent and a class (fixed point, period-k,
  quasi-periodic, chaotic).
- :func:`phase_portrait` — two neurons against each other (Fig. 5.26b): ranges, rotation number,
  whether the orbit is closed.
- :func:`spectrum` — the FFT of a neuron's signal at its update rate (Fig. 5.27b).
- :func:`traces` — every neuron over an input (Fig. 5.7, 5.18).

Everything runs through :func:`hinton.execute` / :func:`hinton.execute_population`; parameter values
(and, for the frequency response, frequencies) are evaluated as one population, never by a Python
loop over time. Definitions (steady state, cutoff, loop width …) are in ``docs/analysis.md``; every
result has ``summary()``, a JSON-ready dict of its key numbers. Plots live in
:mod:`hinton.analysis_plots`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numba
import numpy as np

import hinton
from ens3.errors import Ens3Error
from ens3.jit import njit
from ens3.neuromodule import NeuroModule, Neuron, Synapse

MEASURES = ("ptp", "max", "amplitude")
_MEMORY_FLOATS = 8_000_000  # about 64 MB of recorded signal per batch
#: the longest run an analysis makes, in samples (80 MB per signal; 3.5 min at 48 kHz, 4.5 days at 25.6 Hz)
MAX_SAMPLES = 10_000_000
#: a bifurcation run starts from rest plus this kick to the activations (times 1, -1/2, 1/4 … neuron by neuron)
PERTURBATION = 1e-3


class AnalysisError(Ens3Error):
    """An analysis was asked for something the network or the options do not allow."""


# --- naming neurons and parameters ----------------------------------------------------------------


def _name(module: NeuroModule) -> str:
    return module.name or "network"


def _listing(module: NeuroModule) -> str:
    return ", ".join(f"{label} (id {n.id}, {n.role})" for label, n in zip(module.labels(), module.neurons))


def find_neuron(module: NeuroModule, spec: str | int) -> int:
    """The position of the neuron ``spec`` names: its label (exact, then ignoring case) or its id."""
    text = str(spec).strip()
    for matches in (
        [k for k, n in enumerate(module.neurons) if n.label == text],
        [k for k, n in enumerate(module.neurons) if n.label is not None and n.label.lower() == text.lower()],
    ):
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise AnalysisError(
                f"network {_name(module)!r} has {len(matches)} neurons labelled {text!r}; "
                f"name it by id instead ({_listing(module)})"
            )
    if re.fullmatch(r"\d+", text):
        for k, n in enumerate(module.neurons):
            if n.id == int(text):
                return k
    raise AnalysisError(f"network {_name(module)!r} has no neuron {text!r}; its neurons: {_listing(module)}")


def check_length(samples: float, what: str) -> None:
    """Refuse a run of ``samples`` steps (a float: it may be huge, inf or nan) longer than :data:`MAX_SAMPLES`.

    ``what`` names the options that asked for it, e.g. ``"--duration 1e+09 s at 25.6 Hz"``.
    """
    if not samples <= MAX_SAMPLES:
        raise AnalysisError(
            f"{what}: a run of {samples:.3g} samples, more than the {MAX_SAMPLES:,} an analysis "
            f"runs at most (docs/analysis.md); ask for a shorter one"
        )


def _computing(module: NeuroModule, spec: str | int, what: str) -> int:
    position = find_neuron(module, spec)
    if module.neurons[position].role == "input":
        raise AnalysisError(
            f"{what}: {module.labels()[position]} is an input neuron (a buffer without bias or "
            f"dynamics); name a hidden or output neuron"
        )
    return position


def default_neuron(module: NeuroModule) -> int:
    """The neuron analysed when none is named: the first output neuron (else the first hidden one)."""
    for role in ("output", "hidden"):
        for k, n in enumerate(module.neurons):
            if n.role == role:
                return k
    raise AnalysisError(f"network {_name(module)!r} has only input neurons; there is nothing to analyse")


@dataclass(frozen=True)
class Parameter:
    """A weight (``source`` → ``target``, by neuron id) or a bias (``target``) an analysis varies.

    ``sign`` −1 sets the negated value (to move antisymmetric pairs such as the SO(2) cross weights
    together).
    """

    kind: str
    target: int
    source: int | None = None
    sign: float = 1.0
    name: str = ""

    def value_in(self, module: NeuroModule) -> float:
        if self.kind == "bias":
            return next(n.bias for n in module.neurons if n.id == self.target) * self.sign
        return next(s.weight for s in module.synapses if (s.source, s.target) == (self.source, self.target)) * self.sign


def parse_weight(module: NeuroModule, spec: str) -> Parameter:
    """A weight named ``SRC:TGT`` (labels or ids; also ``SRC->TGT``); a leading ``-`` negates it."""
    text = spec.strip()
    sign = 1.0
    if text.startswith("-") and not re.fullmatch(r"-\d+", text):
        sign, text = -1.0, text[1:]
    parts = re.split(r"\s*(?:->|→|:)\s*", text)
    if len(parts) != 2 or not all(parts):
        raise AnalysisError(f"weight {spec!r}: name a synapse as SOURCE:TARGET, e.g. O1:O1 (labels or ids)")
    source, target = (module.neurons[find_neuron(module, p)] for p in parts)
    if not any((s.source, s.target) == (source.id, target.id) for s in module.synapses):
        label_of = dict(zip((n.id for n in module.neurons), module.labels()))
        have = ", ".join(f"{label_of[s.source]}:{label_of[s.target]} ({s.weight:g})" for s in module.synapses) or "none"
        raise AnalysisError(
            f"network {_name(module)!r} has no synapse {label_of[source.id]}:{label_of[target.id]} "
            f"(id {source.id} -> {target.id}); its synapses: {have}"
        )
    labels = module.labels()
    name = f"{'-' if sign < 0 else ''}W {labels[module.index_of(source.id)]}→{labels[module.index_of(target.id)]}"
    return Parameter("weight", target.id, source.id, sign, name)


def parse_bias(module: NeuroModule, spec: str) -> Parameter:
    """The bias of the neuron ``spec`` names (label or id; a leading ``-`` negates it)."""
    text = spec.strip()
    sign = 1.0
    if text.startswith("-") and len(text) > 1 and not re.fullmatch(r"-\d+", text):
        sign, text = -1.0, text[1:]
    position = _computing(module, text, f"bias {spec!r}")
    neuron = module.neurons[position]
    return Parameter("bias", neuron.id, None, sign, f"{'-' if sign < 0 else ''}bias {module.labels()[position]}")


def with_parameters(module: NeuroModule, parameters: Sequence[Parameter], value: float) -> NeuroModule:
    """A copy of ``module`` with every parameter set to ``value`` (times its sign)."""
    biases = {p.target: p.sign * value for p in parameters if p.kind == "bias"}
    weights = {(p.source, p.target): p.sign * value for p in parameters if p.kind == "weight"}
    neurons = tuple(Neuron(n.id, n.role, biases.get(n.id, n.bias), n.decay, n.label, n.fixed) for n in module.neurons)
    synapses = tuple(
        Synapse(s.source, s.target, weights.get((s.source, s.target), s.weight), s.fixed) for s in module.synapses
    )
    return module.with_(neurons=neurons, synapses=synapses)


def parameter_label(parameters: Sequence[Parameter]) -> str:
    return " = ".join(p.name for p in parameters)


# --- running many copies at once ------------------------------------------------------------------


def _promote(module: NeuroModule, observe: Sequence[int]) -> NeuroModule:
    """The same dynamics with exactly the computing neurons at ``observe`` as outputs (in neuron order)."""
    wanted = set(observe)
    neurons = tuple(
        n if n.role == "input" else Neuron(n.id, "output" if k in wanted else "hidden", n.bias, n.decay, n.label)
        for k, n in enumerate(module.neurons)
    )
    return module.with_(neurons=neurons)


def _composite(
    copies: Sequence[NeuroModule], columns: Sequence[Sequence[int]], observe: Sequence[int], n_columns: int
) -> NeuroModule:
    """One network holding ``copies`` side by side; copy c reads input columns ``columns[c]``.

    Every composite has ``n_columns`` input neurons (so a population of them shares one input
    array); the observed computing neurons become outputs, copy after copy.
    """
    wanted = set(observe)
    neurons = [Neuron(c, "input") for c in range(n_columns)]
    synapses = []
    next_id = n_columns
    for module, cols in zip(copies, columns):
        new_id: dict[int, int] = {}
        rank = 0
        for k, n in enumerate(module.neurons):
            if n.role == "input":
                new_id[n.id] = cols[rank]
                rank += 1
            else:
                new_id[n.id] = next_id
                neurons.append(Neuron(next_id, "output" if k in wanted else "hidden", n.bias, n.decay))
                next_id += 1
        synapses += [Synapse(new_id[s.source], new_id[s.target], s.weight) for s in module.synapses]
    return NeuroModule(tuple(neurons), tuple(synapses), name="composite")


def simulate(modules: Sequence[NeuroModule], inputs: np.ndarray, observe: Sequence[int]) -> np.ndarray:
    """Signals of the neurons at ``observe`` in P copies of one structure: (P, T, len(observe)).

    ``inputs`` is (T, n_inputs), shared by every copy (parameter sweeps: one ``execute_population``
    call over the modified copies), or (P, T, n_inputs), one input per copy (frequency responses:
    the copies are packed side by side into a few composite networks that run in parallel).
    """
    modules = list(modules)
    base = modules[0]
    P = len(modules)
    x = np.asarray(inputs, dtype=np.float64)
    per_copy = x.ndim == 3
    T = x.shape[-2]
    k = base.n_inputs
    roles = [n.role for n in base.neurons]
    input_rank = {pos: r for r, pos in enumerate(p for p, role in enumerate(roles) if role == "input")}
    comp = sorted({p for p in observe if roles[p] != "input"})
    out = np.empty((P, T, len(observe)))
    for j, p in enumerate(observe):
        if roles[p] == "input":
            out[:, :, j] = x[..., input_rank[p]] if per_copy else x[:, input_rank[p]][None, :]
    if not comp:
        return out
    slot = [comp.index(p) if roles[p] != "input" else -1 for p in observe]
    if not per_copy:
        signals = hinton.execute_population([_promote(m, comp) for m in modules], x)
    else:
        groups = max(1, min(P, numba.get_num_threads()))
        per_group = -(-P // groups)
        order = [min(c, P - 1) for c in range(groups * per_group)]  # pad the last group with the last copy
        columns = [[c * k + r for r in range(k)] for c in order]
        composites = [
            _composite(
                [modules[c] for c in order[g * per_group : (g + 1) * per_group]],
                columns[g * per_group : (g + 1) * per_group],
                comp,
                P * k,
            )
            for g in range(groups)
        ]
        wide = np.ascontiguousarray(x.transpose(1, 0, 2).reshape(T, P * k)) if k else np.empty((T, 0))
        raw = hinton.execute_population(composites, wide)  # (groups, T, per_group * len(comp))
        signals = raw.reshape(groups, T, per_group, len(comp)).transpose(0, 2, 1, 3).reshape(-1, T, len(comp))[:P]
    for j, s in enumerate(slot):
        if s >= 0:
            out[:, :, j] = signals[:, :, s]
    return out


def _batches(P: int, T: int, width: int) -> list[slice]:
    """Slices of the P copies small enough that one batch's signals fit the memory budget."""
    size = max(1, _MEMORY_FLOATS // max(1, T * width))
    return [slice(a, min(P, a + size)) for a in range(0, P, size)]


def drive(
    module: NeuroModule, signal: np.ndarray, driven: Sequence[int] | None = None, input_value: float = 0.0
) -> np.ndarray:
    """Inputs (T, n_inputs): ``signal`` (T,) into the input neurons at ``driven`` (default all), the rest constant."""
    positions = [k for k, n in enumerate(module.neurons) if n.role == "input"]
    x = np.full((len(signal), len(positions)), float(input_value))
    for p in positions if driven is None else driven:
        x[:, positions.index(p)] = signal
    return x


def driven_inputs(module: NeuroModule, specs: Sequence[str]) -> list[int] | None:
    """Positions of the input neurons named by ``specs`` (None: all of them)."""
    if not specs:
        return None
    positions = []
    for spec in specs:
        p = find_neuron(module, spec)
        if module.neurons[p].role != "input":
            role = module.neurons[p].role
            raise AnalysisError(
                f"--input {spec}: {module.labels()[p]} is {'an' if role[0] in 'aeiou' else 'a'} "
                f"{role} neuron; "
                f"name an input neuron ({_listing(module)})"
            )
        positions.append(p)
    return positions


def _float(value: Any) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _floats(values: Any) -> list[float | None]:
    return [_float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)]


# --- frequency response ---------------------------------------------------------------------------


@dataclass
class FreqResponse:
    """Steady-state output statistics per frequency and the cutoff (``docs/analysis.md``)."""

    network: str
    neuron: str
    rate_hz: float
    frequencies: np.ndarray
    max: np.ndarray
    min: np.ndarray
    mean: np.ndarray
    threshold: float
    measure: str
    cutoff_hz: float | None
    cutoff_at_edge: bool
    amplitude: float
    settle_s: float
    window_s: float
    grid: np.ndarray  # True for the requested frequencies, False for the points added to refine the cutoff

    @property
    def ptp(self) -> np.ndarray:
        return cast(np.ndarray, self.max - self.min)

    def values(self, measure: str | None = None) -> np.ndarray:
        measure = measure or self.measure
        return cast(np.ndarray, {"ptp": self.ptp, "max": self.max, "amplitude": self.ptp / 2}[measure])

    def summary(self) -> dict[str, Any]:
        return {
            "kind": "freq-response",
            "network": self.network,
            "neuron": self.neuron,
            "rate_hz": self.rate_hz,
            "amplitude": self.amplitude,
            "threshold": self.threshold,
            "measure": self.measure,
            "cutoff_hz": _float(self.cutoff_hz),
            "cutoff_at_edge": self.cutoff_at_edge,
            "settle_s": self.settle_s,
            "window_s": self.window_s,
            "frequencies_hz": _floats(self.frequencies),
            "max": _floats(self.max),
            "min": _floats(self.min),
            "ptp": _floats(self.ptp),
            "mean": _floats(self.mean),
            "refined": [not g for g in self.grid],
        }


def frequency_grid(start_hz: float, stop_hz: float, steps: int, rate_hz: float, log: bool = False) -> np.ndarray:
    """``steps`` frequencies from ``start_hz`` to ``stop_hz`` (both included), checked against the rate."""
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise AnalysisError(f"--rate must be a positive number of Hz, got {rate_hz!r}")
    if not (math.isfinite(start_hz) and math.isfinite(stop_hz)) or start_hz <= 0:
        raise AnalysisError(f"frequency range {start_hz:g} to {stop_hz:g} Hz: frequencies must be positive")
    if stop_hz <= start_hz:
        raise AnalysisError(f"frequency range {start_hz:g} to {stop_hz:g} Hz: --to must be above --from")
    if stop_hz >= rate_hz / 2:
        raise AnalysisError(
            f"frequency range up to {stop_hz:g} Hz at --rate {rate_hz:g} Hz: frequencies must stay "
            f"below the Nyquist frequency {rate_hz / 2:g} Hz"
        )
    if steps < 2:
        raise AnalysisError(f"--steps {steps}: a frequency response needs at least 2 frequencies")
    return np.geomspace(start_hz, stop_hz, steps) if log else np.linspace(start_hz, stop_hz, steps)


def freq_response(
    module: NeuroModule,
    frequencies: Sequence[float] | np.ndarray,
    *,
    rate_hz: float,
    threshold: float = 0.5,
    measure: str = "ptp",
    neuron: int | None = None,
    driven: Sequence[int] | None = None,
    amplitude: float = 1.0,
    input_value: float = 0.0,
    settle_periods: float = 20.0,
    periods: float = 10.0,
    refine: int = 2,
) -> FreqResponse:
    """The steady-state response to sines ``amplitude·sin(2π f t)`` at each frequency.

    Every frequency runs from rest for ``settle_periods + periods`` periods of the lowest
    frequency; the last ``periods`` of those are the steady state, where the output's max, min
    and mean are taken. A frequency passes when its ``measure`` (``ptp``: max − min; ``max``;
    ``amplitude``: (max − min)/2) reaches ``threshold``. ``cutoff_hz`` is the last frequency that
    passes before the first one, going up, that does not (a low-pass edge: a network that passes
    again higher up, such as a bistable output locked high, does not move it); between that grid
    point and the next one the cutoff is refined ``refine`` times by 16 more frequencies.
    """
    if module.n_inputs == 0:
        raise AnalysisError(f"network {_name(module)!r} has no input neurons; a frequency response needs one")
    if measure not in MEASURES:
        raise AnalysisError(f"--measure {measure!r}: use one of {', '.join(MEASURES)}")
    if not math.isfinite(threshold):
        raise AnalysisError(f"--threshold {threshold!r}: the threshold must be a finite number")
    freqs = np.asarray(frequencies, dtype=np.float64)
    neuron = default_neuron(module) if neuron is None else neuron
    f_min = float(freqs.min())
    check_length(
        (settle_periods + periods) * rate_hz / f_min,
        f"--settle {settle_periods:g} + --periods {periods:g} periods of {f_min:g} Hz at {rate_hz:g} Hz",
    )
    T = int(math.ceil((settle_periods + periods) * rate_hz / f_min))
    W = max(2, int(math.ceil(periods * rate_hz / f_min)))
    t = np.arange(T) / rate_hz

    def run(fs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hi, lo, mean = np.empty(len(fs)), np.empty(len(fs)), np.empty(len(fs))
        for part in _batches(len(fs), T, module.n_inputs + 1):
            sines = amplitude * np.sin(2 * np.pi * fs[part, None] * t[None, :])
            x = np.stack([drive(module, s, driven, input_value) for s in sines])
            out = simulate([module] * len(sines), x, [neuron])[:, -W:, 0]
            hi[part], lo[part], mean[part] = out.max(axis=1), out.min(axis=1), out.mean(axis=1)
        return hi, lo, mean

    hi, lo, mean = run(freqs)
    grid = np.ones(len(freqs), dtype=bool)

    def score(h: np.ndarray, l: np.ndarray) -> np.ndarray:
        return cast(np.ndarray, {"ptp": h - l, "max": h, "amplitude": (h - l) / 2}[measure])

    passing = _passing_run(score(hi, lo) >= threshold)
    cutoff, at_edge = None, False
    if passing:
        last = passing - 1
        cutoff = float(freqs[last])
        at_edge = last == len(freqs) - 1
        if not at_edge and refine > 0:
            a, b = freqs[last], freqs[last + 1]
            extra = [(freqs, hi, lo, mean, grid)]
            for _ in range(refine):
                fs = np.linspace(a, b, 18)[1:-1]
                h, l, m = run(fs)
                extra.append((fs, h, l, m, np.zeros(len(fs), dtype=bool)))
                ok = _passing_run(score(h, l) >= threshold)
                if ok:
                    a = fs[ok - 1]
                    b = fs[ok] if ok < len(fs) else b
                else:
                    b = fs[0]
            cutoff = float(a)
            allf = np.concatenate([e[0] for e in extra])
            order = np.argsort(allf, kind="stable")
            freqs, hi, lo, mean, grid = (np.concatenate([e[i] for e in extra])[order] for i in range(5))
    return FreqResponse(
        network=_name(module),
        neuron=module.labels()[neuron],
        rate_hz=float(rate_hz),
        frequencies=freqs,
        max=hi,
        min=lo,
        mean=mean,
        threshold=float(threshold),
        measure=measure,
        cutoff_hz=cutoff,
        cutoff_at_edge=at_edge,
        amplitude=float(amplitude),
        settle_s=(T - W) / rate_hz,
        window_s=W / rate_hz,
        grid=grid,
    )


def _passing_run(passes: np.ndarray) -> int:
    """How many frequencies pass, from the lowest up, before the first that does not."""
    fails = np.flatnonzero(~passes)
    return int(fails[0]) if fails.size else len(passes)


# --- hysteresis -----------------------------------------------------------------------------------


def fold_points(w: float) -> tuple[float, float]:
    """The saddle-node (fold) points θ of the single neuron a ↦ w·tanh(a) + θ for w > 1 (Fig. 3.7).

    Bistable for θ between them: the low branch jumps up at θ₊ = w·√(1 − 1/w) − atanh √(1 − 1/w),
    the high branch down at θ₋ = −θ₊; the loop width is θ₊ − θ₋.
    """
    if w <= 1:
        raise AnalysisError(f"a single neuron is bistable only for a self-weight above 1, got {w:g}")
    o = math.sqrt(1 - 1 / w)
    theta = w * o - math.atanh(o)
    return -theta, theta


@dataclass
class Loop:
    """One hysteresis loop: output sampled at each value of the up and the down sweep."""

    label: str
    up: np.ndarray
    down: np.ndarray
    switch_up: float | None
    switch_down: float | None
    low: float
    high: float
    step: float

    @property
    def separation(self) -> float:
        """The loop's height: the largest output difference between the two branches at one input."""
        return float(np.abs(self.up - self.down).max())

    @property
    def is_open(self) -> bool:
        """Switched on one branch only: the output stays on the other attractor to the end of the sweep."""
        return (self.switch_up is None) != (self.switch_down is None) and self.separation > 1e-2

    @property
    def is_loop(self) -> bool:
        """Hysteresis: the branches differ and switch more than two sweep steps apart (or the loop is open)."""
        width = self.width
        return self.is_open or (width is not None and width > 2 * self.step and self.separation > 1e-2)

    @property
    def width(self) -> float | None:
        if self.switch_up is None or self.switch_down is None:
            return None
        return self.switch_up - self.switch_down

    def summary(self) -> dict[str, Any]:
        """The loop's numbers; without hysteresis there are no switching points and no width (all None)."""
        loop = self.is_loop
        return {
            "label": self.label,
            "switch_up": _float(self.switch_up) if loop else None,
            "switch_down": _float(self.switch_down) if loop else None,
            "width": _float(self.width) if loop else None,
            "separation": _float(self.separation),
            "output_low": _float(self.low),
            "output_high": _float(self.high),
            "hysteresis": self.is_loop,
            "open": self.is_open,
        }


@dataclass
class Hysteresis:
    network: str
    neuron: str
    swept: str
    values: np.ndarray
    hold: int
    loops: list[Loop]
    family: str | None = None

    def summary(self) -> dict[str, Any]:
        step = float(self.values[1] - self.values[0]) if len(self.values) > 1 else 0.0
        return {
            "kind": "hysteresis",
            "network": self.network,
            "neuron": self.neuron,
            "swept": self.swept,
            "from": _float(self.values[0]),
            "to": _float(self.values[-1]),
            "steps": len(self.values),
            "step": step,
            "hold": self.hold,
            "family": self.family,
            "loops": [loop.summary() for loop in self.loops],
        }


def _switch(u: np.ndarray, o: np.ndarray, mid: float) -> float | None:
    """The input at which ``o`` crosses ``mid`` with the largest step (interpolated), or None."""
    above = o >= mid
    crossings = np.flatnonzero(above[1:] != above[:-1])
    if crossings.size == 0:
        return None
    i = int(crossings[np.argmax(np.abs(o[crossings + 1] - o[crossings]))])
    return float(u[i] + (mid - o[i]) / (o[i + 1] - o[i]) * (u[i + 1] - u[i]))


def hysteresis(
    module: NeuroModule,
    *,
    start: float,
    stop: float,
    steps: int = 4000,
    hold: int = 50,
    settle: int = 500,
    sweep_input: int | None = None,
    sweep_bias: int | None = None,
    neuron: int | None = None,
    input_value: float = 0.0,
    family: tuple[Sequence[Parameter], Sequence[float]] | None = None,
) -> Hysteresis:
    """Sweep an input neuron (``sweep_input``) or a bias (``sweep_bias``) from ``start`` to ``stop`` and back.

    Each of the ``steps`` values per direction is held for ``hold`` updates and the output sampled
    at its last one; the sweep is preceded by ``settle`` updates at ``start``. A branch switches
    where the output crosses the middle of its range (the crossing with the largest jump,
    interpolated); loop width = up-switch − down-switch. ``family`` = (parameters, values) draws one
    loop per value, all in one population run.
    """
    if not (math.isfinite(start) and math.isfinite(stop)) or stop <= start:
        raise AnalysisError(f"sweep range {start:g} to {stop:g}: --to must be above --from")
    if steps < 2 or hold < 1 or settle < 0:
        raise AnalysisError(f"--steps {steps} / --hold {hold}: need at least 2 steps and 1 update per value")
    check_length(settle + 2.0 * steps * hold, f"--steps {steps} values up and down, --hold {hold} updates each")
    if (sweep_input is None) == (sweep_bias is None):
        raise AnalysisError("hysteresis sweeps either an input (--input) or a bias (--bias), exactly one")
    labels = module.labels()
    neuron = default_neuron(module) if neuron is None else neuron
    work = module
    if sweep_bias is not None:
        if module.neurons[sweep_bias].role == "input":
            raise AnalysisError(f"--bias {labels[sweep_bias]}: input neurons have no bias")
        swept = f"bias of {labels[sweep_bias]}"
        target = module.neurons[sweep_bias]
        if family and any(p.kind == "bias" and p.target == target.id for p in family[0]):
            raise AnalysisError(f"the bias of {labels[sweep_bias]} is swept; vary another parameter")
        aux = max(n.id for n in module.neurons) + 1
        neurons = tuple(
            Neuron(n.id, n.role, 0.0 if n.id == target.id else n.bias, n.decay, n.label) for n in module.neurons
        ) + (Neuron(aux, "input", label="bias"),)
        work = module.with_(neurons=neurons, synapses=module.synapses + (Synapse(aux, target.id, 1.0),))
        column = work.n_inputs - 1
    else:
        assert sweep_input is not None  # exactly one of the two is given (checked above)
        if module.neurons[sweep_input].role != "input":
            raise AnalysisError(f"--input {labels[sweep_input]} is not an input neuron; use --bias for a bias")
        swept = f"input {labels[sweep_input]}"
        column = [k for k, n in enumerate(module.neurons) if n.role == "input"].index(sweep_input)
    values = np.linspace(start, stop, steps)
    u = np.concatenate([np.full(settle, start), np.repeat(values, hold), np.repeat(values[::-1], hold)])
    x = np.full((len(u), work.n_inputs), float(input_value))
    x[:, column] = u
    sample = settle + hold * np.arange(1, 2 * steps + 1) - 1
    if family:
        parameters, fvalues = family
        copies = [with_parameters(work, parameters, v) for v in fvalues]
        names = [f"{parameter_label(parameters)} = {v:g}" for v in fvalues]
    else:
        copies, names = [work], [_name(module)]
    out = np.concatenate(
        [simulate(copies[part], x, [neuron])[:, sample, 0] for part in _batches(len(copies), len(x), 1)]
    )
    loops = []
    for name, o in zip(names, out):
        up, down = o[:steps], o[steps:]
        low, high = float(o.min()), float(o.max())
        mid = (low + high) / 2
        flat = high - low < 1e-3
        loops.append(
            Loop(
                label=name,
                up=up,
                down=down[::-1].copy(),
                low=low,
                high=high,
                step=float(values[1] - values[0]),
                switch_up=None if flat else _switch(values, up, mid),
                switch_down=None if flat else _switch(values[::-1], down, mid),
            )
        )
    family_name = parameter_label(family[0]) if family else None
    return Hysteresis(_name(module), labels[neuron], swept, values, hold, loops, family_name)


# --- parameter sweep (Fig. 5.4) -------------------------------------------------------------------


@dataclass
class Signal:
    """A drive for sweeps, phase portraits, spectra and traces: inputs (T, n_inputs) at a rate."""

    label: str
    inputs: np.ndarray
    rate_hz: float | None
    transient: int = 0
    drive: np.ndarray | None = None  # the driving waveform, for output-against-input plots


def tone_signal(
    module: NeuroModule,
    frequency_hz: float,
    *,
    rate_hz: float,
    amplitude: float = 1.0,
    settle_periods: float = 20.0,
    periods: float = 10.0,
    driven: Sequence[int] | None = None,
    input_value: float = 0.0,
) -> Signal:
    """A sine of ``frequency_hz`` for ``settle_periods + periods`` periods; the steady state is the last ``periods``."""
    if not (math.isfinite(frequency_hz) and 0 < frequency_hz < rate_hz / 2):
        raise AnalysisError(
            f"tone of {frequency_hz:g} Hz at {rate_hz:g} Hz: a tone must lie between 0 and the "
            f"Nyquist frequency {rate_hz / 2:g} Hz"
        )
    check_length(
        (settle_periods + periods) * rate_hz / frequency_hz,
        f"--tone {frequency_hz:g} ({settle_periods + periods:g} periods at {rate_hz:g} Hz)",
    )
    T = int(math.ceil((settle_periods + periods) * rate_hz / frequency_hz))
    W = max(2, int(math.ceil(periods * rate_hz / frequency_hz)))
    s = amplitude * np.sin(2 * np.pi * frequency_hz * np.arange(T) / rate_hz)
    return Signal(f"{frequency_hz:g} Hz", drive(module, s, driven, input_value), rate_hz, T - W, s)


@dataclass
class Sweep:
    network: str
    neuron: str
    parameter: str
    values: np.ndarray
    signals: list[str]
    min: np.ndarray  # (n_signals, n_values)
    max: np.ndarray
    mean: np.ndarray
    loops: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        return {
            "kind": "sweep",
            "network": self.network,
            "neuron": self.neuron,
            "parameter": self.parameter,
            "values": _floats(self.values),
            "signals": [
                {
                    "signal": name,
                    "min": _floats(self.min[k]),
                    "max": _floats(self.max[k]),
                    "mean": _floats(self.mean[k]),
                }
                for k, name in enumerate(self.signals)
            ],
        }


def parameter_sweep(
    module: NeuroModule,
    parameters: Sequence[Parameter],
    values: Sequence[float] | np.ndarray,
    signals: Sequence[Signal],
    *,
    neuron: int | None = None,
    show: Sequence[float] = (),
) -> Sweep:
    """The steady-state min, max and mean of ``neuron`` for each parameter value and each signal.

    Each signal runs from rest; everything after its ``transient`` samples is the steady state. The
    parameter values of one signal run as one population. For the values nearest ``show`` the
    steady-state output and drive are kept (Fig. 5.4's output-against-input loops).
    """
    if not parameters:
        raise AnalysisError("a sweep needs a parameter: --weight SRC:TGT or --bias NEURON")
    values = np.asarray(values, dtype=np.float64)
    neuron = default_neuron(module) if neuron is None else neuron
    copies = [with_parameters(module, parameters, v) for v in values]
    lo, hi, mean = (np.empty((len(signals), len(values))) for _ in range(3))
    shown = sorted({int(np.argmin(np.abs(values - s))) for s in show})
    loops = {}
    for k, sig in enumerate(signals):
        for part in _batches(len(values), len(sig.inputs), 1):
            out = simulate(copies[part], sig.inputs, [neuron])[:, sig.transient :, 0]
            lo[k, part], hi[k, part], mean[k, part] = out.min(axis=1), out.max(axis=1), out.mean(axis=1)
            for v in shown:
                if part.start <= v < part.stop:
                    d = sig.drive if sig.drive is not None else sig.inputs[:, 0]
                    loops[(k, v)] = (d[sig.transient :].copy(), out[v - part.start].copy())
    return Sweep(
        _name(module),
        module.labels()[neuron],
        parameter_label(parameters),
        values,
        [s.label for s in signals],
        lo,
        hi,
        mean,
        loops,
    )


# --- attractors: bifurcation and phase portraits ----------------------------------------------------


@njit(cache=True)
def _lyapunov(states, jac_w, kappa, start):  # pragma: no cover - compiled
    """Largest Lyapunov exponent of each copy's orbit ``states`` (P, T, n) of a ↦ κa + W tanh(a) + b.

    The tangent map at step t is diag(κ) + W · diag(1 − o(t−1)²); a unit vector is pushed through
    it and its log growth averaged from step ``start`` on.
    """
    P, T, n = states.shape
    out = np.empty(P)
    v = np.empty(n)
    nv = np.empty(n)
    for p in range(P):
        v[:] = 1.0 / math.sqrt(n)
        total = 0.0
        count = 0
        collapsed = False
        for t in range(1, T):
            for i in range(n):
                acc = kappa[p, i] * v[i]
                for j in range(n):
                    acc += jac_w[p, i, j] * (1.0 - states[p, t - 1, j] ** 2) * v[j]
                nv[i] = acc
            norm = 0.0
            for i in range(n):
                norm += nv[i] * nv[i]
            norm = math.sqrt(norm)
            if norm == 0.0:
                collapsed = True
                break
            for i in range(n):
                v[i] = nv[i] / norm
            if t >= start:
                total += math.log(norm)
                count += 1
        out[p] = -np.inf if collapsed else total / max(count, 1)
    return out


def _dense(module: NeuroModule, comp: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Weights among the computing neurons (target, source) and their decays."""
    index = {module.neurons[p].id: r for r, p in enumerate(comp)}
    w = np.zeros((len(comp), len(comp)))
    for s in module.synapses:
        if s.source in index and s.target in index:
            w[index[s.target], index[s.source]] = s.weight
    return w, np.array([module.neurons[p].decay for p in comp])


def _period(states: np.ndarray, tol: float, max_period: int) -> np.ndarray:
    """Smallest k ≤ max_period with |s(t+k) − s(t)| ≤ tol over the window, per copy (0: none)."""
    P, T, _ = states.shape
    period = np.zeros(P, dtype=np.int64)
    for k in range(1, min(max_period, T // 2) + 1):
        err = np.abs(states[:, k:, :] - states[:, :-k, :]).max(axis=(1, 2))
        period[(period == 0) & (err <= tol)] = k
    return period


def _distinct(values: np.ndarray, tol: float) -> np.ndarray:
    """The distinct values of ``values`` (sorted; neighbours closer than ``tol`` merged)."""
    v = np.sort(values)
    keep = np.concatenate([[True], np.diff(v) > tol])
    return cast(np.ndarray, v[keep])


def _classify(period: int, lyapunov: float, settled: bool, chaos: float = 0.01) -> str:
    if period == 1:  # an orbit held exactly on a repelling fixed point (e.g. at rest by symmetry) is no attractor
        return "fixed point" if lyapunov <= chaos else "unstable fixed point"
    if not settled:
        return "not settled"
    if period > 1:
        return f"period-{period}"
    return "chaotic" if lyapunov > chaos else "quasi-periodic"


def _attractors(
    modules: Sequence[NeuroModule], inputs: np.ndarray, transient: int, tol: float, max_period: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[int]]:
    """Run the copies, return (states after the transient, period, Lyapunov exponent, settled, comp)."""
    base = modules[0]
    comp = [k for k, n in enumerate(base.neurons) if n.role != "input"]
    states = simulate(modules, inputs, comp)
    dense = [_dense(m, comp) for m in modules]
    jac_w = np.stack([d[0] for d in dense])
    kappa = np.stack([d[1] for d in dense])
    lyap = _lyapunov(states, jac_w, kappa, transient // 2)
    window = states[:, transient:, :]
    period = _period(window, tol, max_period)
    half = window.shape[1] // 2
    first = np.ptp(window[:, :half, :], axis=1).max(axis=1)
    second = np.ptp(window[:, half:, :], axis=1).max(axis=1)
    settled = second >= 0.8 * first
    return window, period, lyap, settled, comp


@dataclass
class Bifurcation:
    network: str
    neuron: str
    parameter: str
    values: np.ndarray
    visited: list[np.ndarray]  # distinct values per parameter value (all kept samples if many)
    orbit: np.ndarray  # (n_values, keep) the observed neuron after the transient
    period: np.ndarray
    lyapunov: np.ndarray
    classes: list[str]

    def summary(self) -> dict[str, Any]:
        rows = []
        for v, vis, per, lam, cls in zip(self.values, self.visited, self.period, self.lyapunov, self.classes):
            rows.append(
                {
                    "value": _float(v),
                    "class": cls,
                    "period": int(per) or None,
                    "distinct": len(vis),
                    "lyapunov": _float(lam),
                    "min": _float(vis.min()),
                    "max": _float(vis.max()),
                    "visited": _floats(vis) if len(vis) <= 16 else None,
                }
            )
        changes = [
            {
                "between": [_float(self.values[i]), _float(self.values[i + 1])],
                "from": self.classes[i],
                "to": self.classes[i + 1],
            }
            for i in range(len(self.classes) - 1)
            if self.classes[i] != self.classes[i + 1]
        ]
        return {
            "kind": "bifurcation",
            "network": self.network,
            "neuron": self.neuron,
            "parameter": self.parameter,
            "transitions": changes,
            "points": rows,
        }


def bifurcation(
    module: NeuroModule,
    parameters: Sequence[Parameter],
    values: Sequence[float] | np.ndarray,
    *,
    neuron: int | None = None,
    transient: int = 2000,
    keep: int = 500,
    input_value: float = 0.0,
    tol: float = 1e-6,
    max_period: int = 64,
) -> Bifurcation:
    """The attractor of ``neuron`` for each parameter value (constant inputs ``input_value``).

    Each copy runs ``transient + keep`` steps from rest displaced by a small fixed kick (see
    :func:`_kicked`: rest itself is a fixed point of every network without biases or inputs, and
    one started exactly there never leaves it, however unstable it is); the last ``keep`` are its attractor. The
    period is the smallest k ≤ ``max_period`` with the whole state repeating within ``tol``; an
    aperiodic orbit is chaotic if its largest Lyapunov exponent exceeds 0.01, quasi-periodic
    otherwise, and "not settled" while its range still shrinks (slow convergence near a bifurcation).
    """
    if not parameters:
        raise AnalysisError("a bifurcation diagram needs a parameter: --weight SRC:TGT or --bias NEURON")
    if transient < 0 or keep < 4:
        raise AnalysisError(f"--transient {transient} / --keep {keep}: need transient >= 0 and keep >= 4")
    check_length(float(transient) + keep, f"--transient {transient} + --keep {keep} steps")
    values = np.asarray(values, dtype=np.float64)
    neuron = default_neuron(module) if neuron is None else neuron
    if module.neurons[neuron].role == "input":
        raise AnalysisError(
            f"--neuron {module.labels()[neuron]} is an input neuron; its values are the inputs, "
            f"not an attractor; name a hidden or output neuron"
        )
    work = _kicked(module)
    copies = [with_parameters(work, parameters, v) for v in values]
    x = np.full((transient + keep, work.n_inputs), float(input_value))
    x[:, -1] = 0.0
    x[0, -1] = 1.0  # the kick, at the first step only
    n_comp = sum(n.role != "input" for n in module.neurons)
    parts = [_attractors(copies[part], x, transient, tol, max_period) for part in _batches(len(copies), len(x), n_comp)]
    comp = parts[0][4]
    orbit = np.concatenate([p[0][:, :, comp.index(neuron)] for p in parts])
    period, lyap, settled = (np.concatenate([p[i] for p in parts]) for i in (1, 2, 3))
    visited = [_distinct(o, max(tol, 1e-9)) for o in orbit]
    classes = [_classify(int(p), float(lam), bool(s)) for p, lam, s in zip(period, lyap, settled)]
    return Bifurcation(
        _name(module),
        module.labels()[neuron],
        parameter_label(parameters),
        values,
        visited,
        orbit,
        period,
        lyap,
        classes,
    )


def _kicked(module: NeuroModule) -> NeuroModule:
    """``module`` with one more input neuron, the last, feeding its k-th computing neuron with weight
    ``PERTURBATION · (−1/2)^k``: a 1 on it at the first step displaces the start from rest by that
    much, in a fixed direction that no symmetry of a small network is likely to hide (docs/analysis.md)."""
    kick = max(n.id for n in module.neurons) + 1
    computing = [n for n in module.neurons if n.role != "input"]
    synapses = tuple(Synapse(kick, n.id, PERTURBATION * (-0.5) ** k) for k, n in enumerate(computing))
    return module.with_(neurons=module.neurons + (Neuron(kick, "input"),), synapses=module.synapses + synapses)


@dataclass
class Phase:
    network: str
    x_label: str
    y_label: str
    x: np.ndarray
    y: np.ndarray
    rate_hz: float | None
    period: int
    lyapunov: float
    rotation: float | None  # cycles per step about the orbit's centre (None: no consistent winding)
    orbit_class: str

    @property
    def closed(self) -> bool:
        return self.period > 1 or self.orbit_class == "quasi-periodic"

    def summary(self) -> dict[str, Any]:
        freq = None if self.rotation is None or self.rate_hz is None else abs(self.rotation) * self.rate_hz
        return {
            "kind": "phase",
            "network": self.network,
            "x": self.x_label,
            "y": self.y_label,
            "x_range": [_float(self.x.min()), _float(self.x.max())],
            "y_range": [_float(self.y.min()), _float(self.y.max())],
            "centre": [_float(self.x.mean()), _float(self.y.mean())],
            "class": self.orbit_class,
            "closed": self.closed,
            "period": self.period or None,
            "lyapunov": _float(self.lyapunov),
            "rotation_per_step": _float(self.rotation),
            "direction": None if self.rotation is None else ("counter-clockwise" if self.rotation > 0 else "clockwise"),
            "frequency_hz": _float(freq),
            "rate_hz": self.rate_hz,
            "samples": len(self.x),
        }


def _rotation(x: np.ndarray, y: np.ndarray) -> float | None:
    """Mean winding about the centre in cycles per step, if the orbit turns one way (≥ 99 % of steps)."""
    if len(x) < 3 or np.ptp(x) < 1e-9 or np.ptp(y) < 1e-9:
        return None
    angle = np.unwrap(np.arctan2((y - y.mean()) / np.ptp(y), (x - x.mean()) / np.ptp(x)))
    d = np.diff(angle)
    sign = np.sign(d.mean())
    if sign == 0 or np.mean(np.sign(d) == sign) < 0.99:
        return None
    return float(d.mean() / (2 * np.pi))


def phase_portrait(
    module: NeuroModule,
    inputs: np.ndarray,
    *,
    x: int | None = None,
    y: int | None = None,
    transient: int = 1000,
    rate_hz: float | None = None,
    tol: float = 1e-6,
) -> Phase:
    """Neuron ``y`` against neuron ``x`` after ``transient`` steps of ``inputs`` (Fig. 5.26b)."""
    comp = [k for k, n in enumerate(module.neurons) if n.role != "input"]
    picks = [p for p in (x, y) if p is not None]
    rest = [p for p in comp if p not in picks]
    x = x if x is not None else rest.pop(0) if rest else None
    y = y if y is not None else rest.pop(0) if rest else None
    if x is None or y is None:
        raise AnalysisError(f"network {_name(module)!r} has fewer than two computing neurons; name --x and --y")
    if x == y:
        raise AnalysisError(f"--x and --y name the same neuron {module.labels()[x]}; choose two")
    if len(inputs) <= transient + 3:
        raise AnalysisError(f"the run ({len(inputs)} steps) must be longer than the transient ({transient} steps)")
    _, period, lyap, settled, comp = _attractors([module], inputs, transient, tol, 64)
    signals = hinton.execute(module, inputs)[transient:]
    xs, ys = signals[:, x], signals[:, y]
    rotation = _rotation(xs, ys) if period[0] != 1 else None
    cls = _classify(int(period[0]), float(lyap[0]), bool(settled[0]))
    if cls == "quasi-periodic" and rotation is None:
        cls = "aperiodic"
    labels = module.labels()
    return Phase(_name(module), labels[x], labels[y], xs, ys, rate_hz, int(period[0]), float(lyap[0]), rotation, cls)


# --- spectrum and traces --------------------------------------------------------------------------


@dataclass
class Spectrum:
    network: str
    neuron: str
    rate_hz: float
    signal: np.ndarray
    frequencies: np.ndarray
    amplitudes: np.ndarray
    dominant_hz: float | None
    dominant_amplitude: float
    transient: int
    peaks: list[tuple[float, float]]

    def summary(self) -> dict[str, Any]:
        return {
            "kind": "spectrum",
            "network": self.network,
            "neuron": self.neuron,
            "rate_hz": self.rate_hz,
            "samples": len(self.signal),
            "resolution_hz": self.rate_hz / len(self.signal),
            "transient_s": self.transient / self.rate_hz,
            "dominant_hz": _float(self.dominant_hz),
            "period_s": _float(1 / self.dominant_hz if self.dominant_hz else None),
            "amplitude": _float(self.dominant_amplitude),
            "mean": _float(self.signal.mean()),
            "rms": _float(np.sqrt(np.mean((self.signal - self.signal.mean()) ** 2))),
            "peaks": [{"frequency_hz": _float(f), "amplitude": _float(a)} for f, a in self.peaks],
        }


def spectrum(
    module: NeuroModule,
    inputs: np.ndarray,
    *,
    rate_hz: float,
    neuron: int | None = None,
    transient: int = 256,
    n_peaks: int = 3,
) -> Spectrum:
    """The amplitude spectrum of ``neuron`` after ``transient`` samples (mean removed, Hann window).

    Amplitudes are single-sided and window-corrected (a sine of amplitude A reads about A); the
    dominant frequency is the largest bin above 0 Hz, refined by a parabola through the log
    amplitudes of it and its neighbours, and its amplitude the least-squares fit of a sine of that
    frequency to the signal (free of the window's scalloping loss).
    """
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise AnalysisError(f"--rate must be a positive number of Hz, got {rate_hz!r}")
    neuron = default_neuron(module) if neuron is None else neuron
    if len(inputs) - transient < 16:
        raise AnalysisError(
            f"the run ({len(inputs)} samples) leaves fewer than 16 samples after the transient "
            f"({transient}); give a longer --duration"
        )
    s = hinton.execute(module, inputs)[transient:, neuron]
    window = np.hanning(len(s))
    spec = np.abs(np.fft.rfft((s - s.mean()) * window)) * 2 / window.sum()
    freqs = np.fft.rfftfreq(len(s), 1 / rate_hz)
    dominant, amplitude = None, 0.0
    peaks: list[tuple[float, float]] = []
    if len(spec) > 2 and spec[1:].max() > 1e-9:
        k = 1 + int(np.argmax(spec[1:]))
        dominant, amplitude = float(freqs[k]), float(spec[k])
        if 1 < k < len(spec) - 1 and min(spec[k - 1], spec[k + 1]) > 0:
            a, b, c = np.log(spec[k - 1 : k + 2])
            shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
            dominant = float(freqs[k] + shift * (freqs[1] - freqs[0]))
        t = np.arange(len(s)) / rate_hz
        basis = np.column_stack([np.sin(2 * np.pi * dominant * t), np.cos(2 * np.pi * dominant * t), np.ones_like(t)])
        coef = np.linalg.lstsq(basis, s, rcond=None)[0]
        amplitude = float(np.hypot(coef[0], coef[1]))
        local = np.flatnonzero((spec[1:-1] > spec[:-2]) & (spec[1:-1] >= spec[2:])) + 1
        local = local[np.argsort(spec[local])[::-1]][:n_peaks]
        peaks = [(float(freqs[i]), float(spec[i])) for i in local]
    return Spectrum(
        _name(module), module.labels()[neuron], float(rate_hz), s, freqs, spec, dominant, amplitude, transient, peaks
    )


@dataclass
class Traces:
    network: str
    labels: list[str]
    roles: list[str]
    signals: np.ndarray
    rate_hz: float | None
    description: str

    def summary(self) -> dict[str, Any]:
        T = len(self.signals)
        return {
            "kind": "traces",
            "network": self.network,
            "signal": self.description,
            "samples": T,
            "rate_hz": self.rate_hz,
            "duration_s": _float(T / self.rate_hz) if self.rate_hz else None,
            "neurons": [
                {
                    "neuron": label,
                    "role": role,
                    "min": _float(s.min()),
                    "max": _float(s.max()),
                    "mean": _float(s.mean()),
                    "last": _float(s[-1]),
                }
                for label, role, s in zip(self.labels, self.roles, self.signals.T)
            ],
        }


def traces(module: NeuroModule, inputs: np.ndarray, *, rate_hz: float | None = None, description: str = "") -> Traces:
    """Every neuron's signal over ``inputs`` with its min, max and mean (Fig. 5.7, 5.18)."""
    signals = hinton.execute(module, inputs)
    return Traces(_name(module), module.labels(), [n.role for n in module.neurons], signals, rate_hz, description)
