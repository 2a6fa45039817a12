"""Turning buffers into network input: range mapping, resampling, ADC quantisation, joining and mixing.

Every function returns a new :class:`SignalBuffer` and leaves its argument untouched. Targets and labels are
per-sample levels (a direction, a touch flag), so they are carried along unchanged, resampled by nearest sample,
or joined, but never filtered.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import cast

import numpy as np

from datareader.buffer import SignalBuffer
from ens3.errors import SignalError, is_whole


def map_to_unit(
    buffer: SignalBuffer,
    lo: float | Sequence[float] | None = None,
    hi: float | Sequence[float] | None = None,
    *,
    clip: bool = True,
) -> SignalBuffer:
    """Map the inputs linearly from [lo, hi] onto [-1, 1], as the book's Data Reader did.

    ``lo``/``hi`` are scalars or one value per column; left out, each column's own minimum/maximum is used, and a
    constant column maps to 0. With ``clip`` (the default) values outside [lo, hi] saturate at -1/+1, like a sensor
    reading past its range.
    """
    inputs = buffer.inputs
    lo_c = inputs.min(axis=0) if lo is None else _per_column(lo, inputs.shape[1], "lo")
    hi_c = inputs.max(axis=0) if hi is None else _per_column(hi, inputs.shape[1], "hi")
    if lo is not None and hi is not None and np.any(lo_c >= hi_c):
        raise SignalError(f"map_to_unit needs lo < hi in every column, got lo={lo!r}, hi={hi!r}")
    if np.any(lo_c > hi_c):
        raise SignalError(f"map_to_unit: the range [lo, hi] = [{lo_c}, {hi_c}] is empty; give lo below hi")
    span = hi_c - lo_c
    constant = span == 0
    mapped = 2.0 * (inputs - lo_c) / np.where(constant, 1.0, span) - 1.0
    mapped[:, constant] = 0.0
    if clip:
        np.clip(mapped, -1.0, 1.0, out=mapped)
    return _like(buffer, mapped, description=_note(buffer, "mapped to [-1, 1]"))


def resample(buffer: SignalBuffer, rate_hz: float) -> SignalBuffer:
    """The buffer at ``rate_hz``: inputs by rational polyphase filtering, targets and labels by nearest sample.

    The ratio new/old is approximated by a fraction with denominator at most 10 000, and the result's ``rate_hz``
    is the rate that fraction really gives (equal to the request whenever the ratio is that simple, e.g.
    48 kHz -> 2 kHz = 1/24). The output has ceil(T * up / down) samples. Filtering may overshoot [-1, 1] slightly
    at sharp edges; apply :func:`map_to_unit` or :func:`quantize` afterwards if that matters.
    """
    from scipy.signal import resample_poly

    if buffer.rate_hz is None:
        raise SignalError("cannot resample a buffer of unknown sample rate; load it with rate_hz=… first")
    try:
        new_rate = float(rate_hz)
    except (TypeError, ValueError):
        raise SignalError(f"the target rate must be a number of Hz, got {rate_hz!r}") from None
    if not np.isfinite(new_rate) or new_rate <= 0:
        raise SignalError(f"the target rate must be a positive number of Hz, got {rate_hz!r}")
    ratio = (Fraction(new_rate) / Fraction(buffer.rate_hz)).limit_denominator(10000)
    if ratio == 0:
        raise SignalError(f"cannot resample from {buffer.rate_hz} Hz to {new_rate} Hz: the ratio is too small")
    up, down = ratio.numerator, ratio.denominator
    if up == down:
        return _like(buffer, buffer.inputs)
    inputs = resample_poly(buffer.inputs, up, down, axis=0)
    # output sample j lies at source position j * down / up; round it to the nearest source sample
    source = (2 * np.arange(len(inputs), dtype=np.int64) * down + up) // (2 * up)
    source = np.minimum(source, len(buffer) - 1)
    return SignalBuffer(
        inputs,
        None if buffer.targets is None else buffer.targets[source],
        rate_hz=float(Fraction(buffer.rate_hz) * ratio),
        description=_note(buffer, f"resampled to {float(Fraction(buffer.rate_hz) * ratio):g} Hz"),
        labels={name: value[source] for name, value in buffer.labels.items()},
    )


def quantize(buffer: SignalBuffer, bits: int = 7) -> SignalBuffer:
    """The inputs as an ADC of ``bits`` bits would read them (the MBoard's is 7-bit).

    [-1, 1] is divided into 2**bits equally spaced levels with -1 and +1 themselves among them
    (level k <-> 2k / (2**bits - 1) - 1); every value goes to its nearest level, values outside saturate. With an
    even number of levels there is no level at exactly 0: silence reads as +1 / (2**bits - 1).
    """
    if not is_whole(bits, 1, 32):
        raise SignalError(f"bits must be an integer from 1 to 32, got {bits!r}")
    steps = 2.0**bits - 1.0
    levels = np.floor((np.clip(buffer.inputs, -1.0, 1.0) + 1.0) * 0.5 * steps + 0.5)
    return _like(buffer, 2.0 * levels / steps - 1.0, description=_note(buffer, f"quantised to {bits} bits"))


def concatenate(buffers: Sequence[SignalBuffer]) -> SignalBuffer:
    """The buffers one after the other (same rate, same input and target columns).

    Labels that every buffer has are concatenated; a label only some buffers have is dropped.
    """
    buffers = list(buffers)
    if not buffers:
        raise SignalError("concatenate needs at least one buffer")
    first = buffers[0]
    for index, other in enumerate(buffers[1:], 1):
        _check_compatible(first, other, index, "concatenate")
        if other.n_targets != first.n_targets:
            raise SignalError(
                f"concatenate: buffer {index} has {other.n_targets} target column(s) but buffer 0 has "
                f"{first.n_targets}; give all buffers targets of the same width, or none"
            )
    common = [name for name in first.labels if all(name in other.labels for other in buffers[1:])]
    return SignalBuffer(
        np.concatenate([b.inputs for b in buffers]),
        None if first.targets is None else np.concatenate([b.targets for b in buffers]),
        rate_hz=first.rate_hz,
        description=" + ".join(dict.fromkeys(b.description for b in buffers if b.description)),
        labels={name: np.concatenate([b.labels[name] for b in buffers]) for name in common},
    )


def mix(*buffers: SignalBuffer, gains: Sequence[float] | None = None) -> SignalBuffer:
    """The sample-wise weighted sum of the buffers' inputs (same length, rate and columns), e.g. tone + noise.

    ``gains`` (default all 1) weight the buffers; the sum is not rescaled, so choose gains that keep it in
    [-1, 1] or map it afterwards. At most one buffer may carry targets; they are kept. Labels are merged: a name
    that several buffers carry with different values is kept once per buffer as ``name_<index>``.
    """
    if not buffers:
        raise SignalError("mix needs at least one buffer")
    gains = [1.0] * len(buffers) if gains is None else [float(g) for g in gains]
    if len(gains) != len(buffers):
        raise SignalError(f"mix got {len(buffers)} buffers but {len(gains)} gains; give one gain per buffer")
    if not all(np.isfinite(gains)):
        raise SignalError(f"mix gains must be finite numbers, got {gains}")
    first = buffers[0]
    for index, other in enumerate(buffers[1:], 1):
        _check_compatible(first, other, index, "mix")
        if len(other) != len(first):
            raise SignalError(
                f"mix: buffer {index} has {len(other)} samples but buffer 0 has {len(first)}; "
                "give buffers of equal length"
            )
    with_targets = [b for b in buffers if b.targets is not None]
    if len(with_targets) > 1:
        raise SignalError(
            f"mix: {len(with_targets)} buffers carry targets; mixing cannot combine targets, keep "
            "them on one buffer (build them from the merged labels)"
        )
    return SignalBuffer(
        cast(np.ndarray, sum(g * b.inputs for g, b in zip(gains, buffers))),
        with_targets[0].targets if with_targets else None,
        rate_hz=first.rate_hz,
        description=" mixed with ".join(b.description for b in buffers if b.description),
        labels=_merge_labels(buffers),
    )


def _merge_labels(buffers: Sequence[SignalBuffer]) -> dict[str, np.ndarray]:
    merged: dict[str, np.ndarray] = {}
    names = dict.fromkeys(name for b in buffers for name in b.labels)
    for name in names:
        owners = [(i, b.labels[name]) for i, b in enumerate(buffers) if name in b.labels]
        if all(np.array_equal(owners[0][1], value) for _, value in owners[1:]):
            merged[name] = owners[0][1]
        else:
            merged.update({f"{name}_{i}": value for i, value in owners})
    return merged


def _check_compatible(first: SignalBuffer, other: SignalBuffer, index: int, what: str) -> None:
    if other.rate_hz != first.rate_hz:
        raise SignalError(
            f"{what}: buffer {index} is sampled at {other.rate_hz} Hz but buffer 0 at "
            f"{first.rate_hz} Hz; resample them to one rate first"
        )
    if other.n_inputs != first.n_inputs:
        raise SignalError(
            f"{what}: buffer {index} has {other.n_inputs} input column(s) but buffer 0 has "
            f"{first.n_inputs}; give all buffers the same channels"
        )


def _per_column(value: float | Sequence[float], n_columns: int, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.size == 1:
        array = np.full(n_columns, array[0])
    if array.size != n_columns:
        raise SignalError(
            f"{name} has {array.size} values but the buffer has {n_columns} columns; give one value or one per column"
        )
    if not np.all(np.isfinite(array)):
        raise SignalError(f"{name} must be finite, got {value!r}")
    return array


def _like(buffer: SignalBuffer, inputs: np.ndarray, description: str | None = None) -> SignalBuffer:
    """A new buffer with ``inputs`` and everything else of ``buffer``."""
    return SignalBuffer(
        inputs,
        buffer.targets,
        rate_hz=buffer.rate_hz,
        description=buffer.description if description is None else description,
        labels={name: value.copy() for name, value in buffer.labels.items()},
    )


def _note(buffer: SignalBuffer, step: str) -> str:
    return f"{buffer.description}; {step}" if buffer.description else step
