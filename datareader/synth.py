"""Synthetic stand-ins for the book's recorded sensor signals (SPEC §6; book §4.1, §5.1, §6.1).

The recordings of the book are not available, so each generator here is a documented model of one of them: tones
and mixtures (Fig. 5.1a), frequency sweeps (Fig. 5.3a), varying amplitude (Fig. 5.1b), square and triangle waves
(Fig. 6.10), white and gait-rhythmic motor noise (§6.1.2), whisker bursts with resonances near 1400 and 5200 Hz
(Fig. 5.15) and delayed stereo pairs (Fig. 4.6, 5.10b). Each returns a :class:`SignalBuffer` with ``rate_hz``, a
``description`` and ``labels`` (the per-sample ground truth tasks build targets from); channels are columns and
every value lies in [-1, 1].

Generators that draw random numbers take a keyword-only integer ``seed`` and use ``numpy.random.default_rng(seed)``
alone: the same seed gives the same signal. Generators without randomness take no seed. A duration becomes
``round(duration_s * rate_hz)`` samples, sample n lies at time n / rate_hz.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np

from datareader.buffer import SignalBuffer
from ens3.errors import SignalError, is_whole

WAVEFORMS = ("sine", "square", "triangle")


def tone(
    frequency_hz: float,
    duration_s: float,
    rate_hz: float,
    amplitude: float = 1.0,
    phase: float = 0.0,
    waveform: str = "sine",
) -> SignalBuffer:
    """A constant tone ``amplitude * w(2 pi f t + phase)``.

    ``waveform`` "sine", or, as the function generator of Fig. 6.10, "square" (+A for the first half of each
    period, -A for the second; sampled naively, not band-limited) or "triangle" (peaks where the sine peaks), all
    with the same peak amplitude. Labels: ``frequency_hz``.
    """
    n, rate = _samples(duration_s, rate_hz)
    _frequency(frequency_hz, rate)
    amplitude = _amplitude(amplitude)
    inputs = amplitude * _wave(frequency_hz * np.arange(n) / rate + phase / (2 * np.pi), waveform)
    return SignalBuffer(
        inputs,
        rate_hz=rate,
        description=f"{frequency_hz:g} Hz {waveform}, amplitude {amplitude:g}",
        labels={"frequency_hz": np.full(n, float(frequency_hz))},
    )


def mixture(
    frequencies_hz: Sequence[float],
    amplitudes: Sequence[float],
    duration_s: float,
    rate_hz: float,
) -> SignalBuffer:
    """A sum of sines ``sum_i a_i sin(2 pi f_i t)``, scaled by min(1, 1 / sum |a_i|) so its peak stays <= 1.

    The bound does not depend on the duration, so a longer mixture is the same signal continued. Labels:
    ``components`` (T, k), the scaled sines themselves (they add up to the inputs).
    """
    n, rate = _samples(duration_s, rate_hz)
    freqs = np.asarray(frequencies_hz, dtype=np.float64).reshape(-1)
    amps = np.asarray(amplitudes, dtype=np.float64).reshape(-1)
    if freqs.size == 0 or freqs.size != amps.size:
        raise SignalError(
            f"mixture needs one amplitude per frequency, got {freqs.size} frequencies and {amps.size} amplitudes"
        )
    for f in freqs:
        _frequency(f, rate)
    if not np.all(np.isfinite(amps)):
        raise SignalError(f"mixture amplitudes must be finite, got {list(amplitudes)}")
    scale = min(1.0, 1.0 / np.sum(np.abs(amps))) if np.any(amps) else 1.0
    t = np.arange(n) / rate
    components = scale * amps * np.sin(2 * np.pi * freqs * t[:, None])
    names = " + ".join(f"{a:g}x{f:g} Hz" for a, f in zip(amps, freqs))
    return SignalBuffer(
        components.sum(axis=1),
        rate_hz=rate,
        description=f"sine mixture {names}, scaled {scale:g}",
        labels={"components": components},
    )


def alternating(
    frequencies_hz: Sequence[float] = (100.0, 1000.0),
    *,
    segment_s: float,
    duration_s: float,
    rate_hz: float = 48000.0,
    amplitude: float = 1.0,
    waveform: str = "sine",
) -> SignalBuffer:
    """Segments of ``segment_s`` cycling through ``frequencies_hz`` with continuous phase (Fig. 5.1a).

    The book's first auditory test signal: noise-free, constant amplitude, 100 Hz and 1000 Hz in turn, 48 kHz.
    Labels: ``frequency_hz`` per sample.
    """
    n, rate = _samples(duration_s, rate_hz)
    freqs = np.asarray(frequencies_hz, dtype=np.float64).reshape(-1)
    if freqs.size == 0:
        raise SignalError("alternating needs at least one frequency")
    for f in freqs:
        _frequency(f, rate)
    segment_n, _ = _samples(segment_s, rate, "segment_s")
    frequency = freqs[(np.arange(n) // segment_n) % freqs.size]
    inputs = _amplitude(amplitude) * _wave(_cycles(frequency, rate), waveform)
    listed = "/".join(f"{f:g}" for f in freqs)
    return SignalBuffer(
        inputs,
        rate_hz=rate,
        description=f"{listed} Hz {waveform} alternating every {segment_s:g} s",
        labels={"frequency_hz": frequency},
    )


def sweep(
    start_hz: float = 100.0,
    stop_hz: float = 1000.0,
    *,
    duration_s: float,
    rate_hz: float = 48000.0,
    steps: int | None = None,
    amplitude: float = 1.0,
    waveform: str = "sine",
) -> SignalBuffer:
    """A frequency sweep from ``start_hz`` to ``stop_hz`` over ``duration_s`` (Fig. 5.3a), phase continuous.

    ``steps=None``: a linear chirp, f(t) = start + (stop - start) t / duration, with the exact quadratic phase.
    ``steps=k``: k stages of equal length at k frequencies equally spaced from start to stop (both included).
    Labels: ``frequency_hz``, the instantaneous frequency.
    """
    n, rate = _samples(duration_s, rate_hz)
    _frequency(start_hz, rate)
    _frequency(stop_hz, rate)
    t = np.arange(n) / rate
    if steps is None:
        frequency = start_hz + (stop_hz - start_hz) * t / duration_s
        cycles = start_hz * t + 0.5 * (stop_hz - start_hz) * t * t / duration_s
        kind = "chirp"
    else:
        if not is_whole(steps, 1):
            raise SignalError(f"steps must be a positive integer or None, got {steps!r}")
        stage = np.minimum(np.arange(n) * steps // n, steps - 1)
        frequency = np.linspace(start_hz, stop_hz, steps)[stage]
        cycles = _cycles(frequency, rate)
        kind = f"{steps}-step sweep"
    inputs = _amplitude(amplitude) * _wave(cycles, waveform)
    return SignalBuffer(
        inputs,
        rate_hz=rate,
        description=f"{start_hz:g}-{stop_hz:g} Hz {waveform} {kind}",
        labels={"frequency_hz": frequency},
    )


def vary_amplitude(
    buffer: SignalBuffer,
    *,
    seed: int,
    low: float = 0.2,
    high: float = 1.0,
    segment_s: float = 0.05,
    transition_s: float = 0.005,
) -> SignalBuffer:
    """``buffer`` times a random piecewise-constant envelope (Fig. 5.1b: a recording whose loudness varies).

    Every ``segment_s`` the level jumps to a new value drawn uniformly from [low, high]; each jump is a
    raised-cosine ramp ``transition_s`` long centred on the segment boundary. All columns share the envelope.
    Labels: those of ``buffer`` plus ``amplitude``, the envelope (multiplied into any ``amplitude`` already there).
    """
    if buffer.rate_hz is None:
        raise SignalError("vary_amplitude needs a buffer with a sample rate")
    if not 0.0 <= low <= high <= 1.0:
        raise SignalError(f"vary_amplitude needs 0 <= low <= high <= 1, got low={low!r}, high={high!r}")
    _samples(segment_s, buffer.rate_hz, "segment_s")
    if not 0.0 <= transition_s <= segment_s:
        raise SignalError(f"transition_s must be between 0 and segment_s ({segment_s:g}), got {transition_s!r}")
    rng = _rng(seed)
    t = np.arange(len(buffer)) / buffer.rate_hz
    levels = rng.uniform(low, high, size=int(t[-1] // segment_s) + 2)
    envelope = levels[(t // segment_s).astype(np.int64)]
    boundary = np.rint(t / segment_s).astype(np.int64)
    offset = t - boundary * segment_s
    ramp = (boundary >= 1) & (np.abs(offset) < transition_s / 2)
    if transition_s > 0 and ramp.any():
        k = boundary[ramp]
        weight = 0.5 - 0.5 * np.cos(np.pi * (offset[ramp] / transition_s + 0.5))
        envelope[ramp] = levels[k - 1] + (levels[k] - levels[k - 1]) * weight
    labels = {name: value.copy() for name, value in buffer.labels.items()}
    labels["amplitude"] = envelope * labels["amplitude"] if "amplitude" in labels else envelope
    return SignalBuffer(
        buffer.inputs * envelope[:, None],
        buffer.targets,
        rate_hz=buffer.rate_hz,
        description=f"{buffer.description}; amplitude varied in [{low:g}, {high:g}] (seed {seed})",
        labels=labels,
    )


def white_noise(
    duration_s: float,
    rate_hz: float,
    *,
    seed: int,
    amplitude: float = 0.5,
    channels: int = 1,
) -> SignalBuffer:
    """Independent samples uniform in [-amplitude, amplitude], one independent stream per channel.

    Uniform rather than Gaussian so the bound holds without clipping. Labels: ``amplitude`` (constant).
    """
    n, rate = _samples(duration_s, rate_hz)
    amplitude = _amplitude(amplitude)
    inputs = _rng(seed).uniform(-amplitude, amplitude, size=(n, _channels(channels)))
    return SignalBuffer(
        inputs,
        rate_hz=rate,
        description=f"white noise, amplitude {amplitude:g} (seed {seed})",
        labels={"amplitude": np.full(n, amplitude)},
    )


def motor_noise(
    duration_s: float,
    rate_hz: float,
    *,
    seed: int,
    gait_hz: float = 0.8,
    amplitude: float = 0.3,
    low_cut_hz: float = 500.0,
    floor: float = 0.2,
    channels: int = 1,
) -> SignalBuffer:
    """The servo noise a walking machine's microphones pick up (§6.1.2: "most of them vibrate at high frequencies").

    Model: Gaussian noise through a 4th-order Butterworth high-pass at ``low_cut_hz``, peak-normalised, times an
    envelope that pulses twice per gait cycle (a leg pair swings every half cycle of the trot):
    ``amplitude * (floor + (1 - floor) * sin^2(pi * 2 gait_hz * t + phi))`` with a random gait phase phi; ``floor``
    is the hum of the servos holding the legs. The default 500 Hz cut sits above the evolved auditory network's
    400 Hz cutoff, so at 2 kHz the noise fills 500-1000 Hz, at 48 kHz 500 Hz-24 kHz. Channels get independent
    noise under the same envelope (one machine, two microphones). Labels: ``envelope`` (|inputs| <= envelope).
    """
    from scipy.signal import butter, sosfilt

    n, rate = _samples(duration_s, rate_hz)
    amplitude = _amplitude(amplitude)
    if not 0 < low_cut_hz < rate / 2:
        raise SignalError(
            f"low_cut_hz must lie between 0 and the Nyquist frequency {rate / 2:g} Hz, got {low_cut_hz!r}"
        )
    if not gait_hz > 0:
        raise SignalError(f"gait_hz must be positive, got {gait_hz!r}")
    if not 0.0 <= floor <= 1.0:
        raise SignalError(f"floor must lie in [0, 1], got {floor!r}")
    rng = _rng(seed)
    carrier = sosfilt(
        butter(4, low_cut_hz, "highpass", fs=rate, output="sos"), rng.standard_normal((n, _channels(channels))), axis=0
    )
    peak = np.max(np.abs(carrier))
    carrier = carrier / peak if peak > 0 else carrier
    t = np.arange(n) / rate
    envelope = amplitude * (floor + (1 - floor) * np.sin(2 * np.pi * gait_hz * t + rng.uniform(0, np.pi)) ** 2)
    return SignalBuffer(
        carrier * envelope[:, None],
        rate_hz=rate,
        description=f"motor noise above {low_cut_hz:g} Hz pulsing at 2 x {gait_hz:g} Hz (seed {seed})",
        labels={"envelope": envelope},
    )


def whisker_bursts(
    duration_s: float,
    rate_hz: float = 48000.0,
    *,
    seed: int,
    touches_per_s: float = 2.0,
    touch_s: tuple[float, float] = (0.02, 0.08),
    slips_per_s: float = 400.0,
    resonances_hz: Sequence[float] = (1400.0, 5200.0),
    decays_s: Sequence[float] = (0.002, 0.001),
    mode_gains: Sequence[float] = (1.0, 0.5),
    amplitude: float = 1.0,
) -> SignalBuffer:
    """The tactile signal of the auditory-tactile sensor (§4.1.1, Fig. 4.3b, 5.15) swept over an object.

    Model: touch episodes of random length uniform in ``touch_s`` (tens of ms) start on average ``touches_per_s``
    times a second, separated by silence at least half the mean gap long. While touching, the whisker sticks and
    slips: impulses of random height (uniform 0.3-1) at Poisson times (``slips_per_s``, plus one at the onset)
    excite damped resonances of the whisker-diaphragm system, two-pole resonators at ``resonances_hz`` with 1/e
    decay times ``decays_s`` (Q = pi f tau, about 9 and 16) and relative gains ``mode_gains``. Slips stop three decay
    times before an episode ends so the ringing fits the episode. The sum is normalised to peak ``amplitude``.
    Labels: ``touch`` (bool, True during an episode).
    """
    from scipy.signal import lfilter

    n, rate = _samples(duration_s, rate_hz)
    amplitude = _amplitude(amplitude)
    freqs = [float(f) for f in resonances_hz]
    if not (len(freqs) == len(decays_s) == len(mode_gains)) or not freqs:
        raise SignalError("whisker_bursts needs one decay time and one gain per resonance")
    for f in freqs:
        _frequency(f, rate, "resonance")
    if any(not tau > 0 for tau in decays_s):
        raise SignalError(f"decays_s must be positive, got {list(decays_s)}")
    short, long_ = touch_s
    if not 0 < short <= long_:
        raise SignalError(f"touch_s must be (shortest, longest) with 0 < shortest <= longest, got {touch_s!r}")
    mean_gap = 1.0 / touches_per_s - 0.5 * (short + long_) if touches_per_s > 0 else -1.0
    if mean_gap <= 0:
        raise SignalError(
            f"touches_per_s={touches_per_s!r} leaves no silence between touches of "
            f"{short:g}-{long_:g} s; lower it below {2 / (short + long_):g}"
        )
    rng = _rng(seed)
    impulses = np.zeros(n)
    touch = np.zeros(n, dtype=bool)
    settle = 3 * max(decays_s)
    start = rng.uniform(0.5, 1.5) * mean_gap
    while start * rate < n:
        length = rng.uniform(short, long_)
        first, last = int(round(start * rate)), min(int(round((start + length) * rate)), n)
        touch[first:last] = True
        slip_end = max(start, start + length - settle)
        times = np.concatenate([[start], rng.uniform(start, slip_end, rng.poisson(slips_per_s * (slip_end - start)))])
        where = np.rint(times * rate).astype(np.int64)
        keep = where < n
        np.add.at(impulses, where[keep], rng.uniform(0.3, 1.0, where.size)[keep])
        start += length + rng.uniform(0.5, 1.5) * mean_gap
    signal = np.zeros(n)
    for f, tau, gain in zip(freqs, decays_s, mode_gains):
        omega, r = 2 * np.pi * f / rate, np.exp(-1.0 / (tau * rate))
        signal += lfilter([gain * np.sin(omega)], [1.0, -2 * r * np.cos(omega), r * r], impulses)
    peak = np.max(np.abs(signal))
    if peak > 0:
        signal *= amplitude / peak
    listed = " and ".join(f"{f:g}" for f in freqs)
    return SignalBuffer(
        signal,
        rate_hz=rate,
        description=f"whisker bursts ringing at {listed} Hz (seed {seed})",
        labels={"touch": touch},
    )


def stereo(
    frequency_hz: float = 200.0,
    rate_hz: float = 2000.0,
    *,
    segment_s: float = 0.0375,
    sides: Sequence[int] = (1, -1, 0, 1),
    delays_s: float | Sequence[float] | None = None,
    level_ratio: float | Sequence[float] = 0.7,
    amplitude: float | Sequence[float] = 1.0,
    waveform: str = "sine",
) -> SignalBuffer:
    """The stereo auditory sensor's two channels, columns (right, left) (§4.1.2, Fig. 4.6, 5.10b).

    One segment of ``segment_s`` per entry of ``sides``: +1 the source is on the right, -1 on the left, 0 silent.
    The near microphone hears ``amplitude * w(2 pi f t)``; the far one hears it ``level_ratio`` times as loud and
    ``delays_s`` later, ``level_ratio * amplitude * w(2 pi f (t - delay))`` - an exact fractional delay computed from
    time, not by shifting samples. ``level_ratio`` 0 means only the near microphone hears the source. The book's
    maximum delay is a quarter period (microphones 0.42 m apart: 0.42 / 343 m/s = 1.22 ms, about 1/(4 * 200 Hz) =
    1.25 ms); ``delays_s=None`` uses the quarter period in every segment, and larger delays are refused (past
    half a period the far channel would even seem to lead). ``delays_s``, ``level_ratio`` and ``amplitude`` are one
    value or one per segment; segments of 75 samples at 2 kHz, ``sides=(1, -1, -1, 1)`` and
    ``level_ratio=(0.8, 0.0, 0.8, 0.5)`` resemble Fig. 5.10b (right; only left; left; right, farther from the left).
    Labels: ``side`` (int8), ``delay_s`` and ``amplitude`` (the near level; 0 while silent).
    """
    rate = _rate(rate_hz)
    _frequency(frequency_hz, rate)
    if not frequency_hz > 0:
        raise SignalError(f"the stereo source needs a positive frequency, got {frequency_hz!r}")
    side_seq = np.asarray(sides).reshape(-1)
    if side_seq.size == 0 or not np.all(np.isin(side_seq, (-1, 0, 1))):
        raise SignalError(f"sides must be a non-empty sequence of +1 (right), -1 (left) or 0 (silent), got {sides!r}")
    k = side_seq.size
    quarter = 1.0 / (4.0 * frequency_hz)
    delay = _per_segment(quarter if delays_s is None else delays_s, k, "delays_s")
    if np.any(delay < 0) or np.any(delay > quarter * (1 + 1e-12)):
        raise SignalError(
            f"delays_s must lie in [0, {quarter:g}] s (a quarter period of {frequency_hz:g} Hz), got {delays_s!r}"
        )
    ratio = _per_segment(level_ratio, k, "level_ratio")
    if np.any(ratio < 0) or np.any(ratio > 1):
        raise SignalError(f"level_ratio must lie in [0, 1] (the far microphone is not louder), got {level_ratio!r}")
    level = _per_segment(amplitude, k, "amplitude")
    for value in level:
        _amplitude(value)
    segment_n, _ = _samples(segment_s, rate, "segment_s")
    segment = np.arange(k * segment_n) // segment_n
    side = side_seq[segment].astype(np.int8)
    cycles = frequency_hz * np.arange(k * segment_n) / rate
    near = level[segment] * _wave(cycles, waveform)
    far = (level * ratio)[segment] * _wave(cycles - frequency_hz * delay[segment], waveform)
    right = np.where(side > 0, near, np.where(side < 0, far, 0.0))
    left = np.where(side < 0, near, np.where(side > 0, far, 0.0))
    silent = side == 0
    return SignalBuffer(
        np.column_stack([right, left]),
        rate_hz=rate,
        description=f"stereo {frequency_hz:g} Hz {waveform} (right, left), sides {tuple(int(s) for s in side_seq)}",
        labels={
            "side": side,
            "delay_s": np.where(silent, 0.0, delay[segment]),
            "amplitude": np.where(silent, 0.0, level[segment]),
        },
    )


# --- helpers -------------------------------------------------------------------------------------------------


def _wave(cycles: np.ndarray, waveform: str) -> np.ndarray:
    """The unit-peak waveform after ``cycles`` periods; all three rise through 0 at 0.

    Phase is counted in periods, not radians, so that the square wave's edges land exactly on the samples they
    should (f * n / rate is exact where 2 pi f n / rate is not).
    """
    if waveform == "sine":
        return cast(np.ndarray, np.sin(2 * np.pi * cycles))
    if waveform == "square":
        return np.where(np.mod(cycles, 1.0) < 0.5, 1.0, -1.0)
    if waveform == "triangle":
        return cast(np.ndarray, 4.0 * np.abs(np.mod(cycles - 0.25, 1.0) - 0.5) - 1.0)
    raise SignalError(f"unknown waveform {waveform!r}; choose one of {', '.join(WAVEFORMS)}")


def _cycles(frequency: np.ndarray, rate: float) -> np.ndarray:
    """The phase (in periods) of an oscillator whose frequency is ``frequency[n]`` during sample n; starts at 0."""
    return cast(np.ndarray, np.concatenate([[0.0], np.cumsum(frequency[:-1])]) / rate)


def _rate(rate_hz: float) -> float:
    try:
        rate = float(rate_hz)
    except (TypeError, ValueError):
        raise SignalError(f"rate_hz must be a number of Hz, got {rate_hz!r}") from None
    if not np.isfinite(rate) or rate <= 0:
        raise SignalError(f"rate_hz must be a positive number of Hz, got {rate_hz!r}")
    return rate


def _samples(duration_s: float, rate_hz: float, name: str = "duration_s") -> tuple[int, float]:
    """The number of samples ``duration_s`` spans (at least one) and the checked rate."""
    rate = _rate(rate_hz)
    try:
        n = round(float(duration_s) * rate)
    except (TypeError, ValueError, OverflowError):
        raise SignalError(f"{name} must be a number of seconds, got {duration_s!r}") from None
    if not n >= 1:
        raise SignalError(f"{name}={duration_s!r} s is shorter than one sample at {rate:g} Hz; make it longer")
    return n, rate


def _frequency(frequency_hz: float, rate: float, name: str = "frequency") -> None:
    if not 0 <= frequency_hz <= rate / 2:
        raise SignalError(
            f"{name} {frequency_hz!r} Hz must lie between 0 and the Nyquist frequency {rate / 2:g} Hz "
            f"of {rate:g} Hz sampling; raise rate_hz or lower the frequency"
        )


def _amplitude(amplitude: float) -> float:
    if not 0.0 <= amplitude <= 1.0:
        raise SignalError(f"amplitude must lie in [0, 1] (signals stay within [-1, 1]), got {amplitude!r}")
    return float(amplitude)


def _channels(channels: int) -> int:
    if not is_whole(channels, 1):
        raise SignalError(f"channels must be a positive integer, got {channels!r}")
    return int(channels)


def _per_segment(value: float | Sequence[float], k: int, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.size == 1:
        array = np.full(k, array[0])
    if array.size != k:
        raise SignalError(f"{name} has {array.size} values but there are {k} segments; give one or one per segment")
    if not np.all(np.isfinite(array)):
        raise SignalError(f"{name} must be finite, got {value!r}")
    return array


def _rng(seed: int) -> np.random.Generator:
    if not is_whole(seed):
        raise SignalError(f"seed must be an integer (the same seed gives the same signal), got {seed!r}")
    return np.random.default_rng(int(seed))
