"""The signal buffer: sensor samples, optional targets, and the rate they were taken at.

This is what ISEE's Data Reader held: a recorded (or synthesised) stretch of sensor data plus the
target data an error function compares the network's output with. The network is updated once
per sample, so the buffer's sample rate is the network's update rate.

A buffer is also a Simulator (DESIGN.md): ``reset`` returns the first sample, every ``step``
the next one, and the motor values it is given are ignored. Evolution normally evaluates a
buffer whole inside a numba kernel instead (``hinton.execute_population``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np

from ens3.errors import SignalError, SimulatorError


@dataclass(eq=False)
class SignalBuffer:
    """Sensor data ``inputs`` (T, n_inputs), optional ``targets`` (T, n_targets), in float64.

    ``rate_hz`` is the sample rate (``None`` when unknown, e.g. a bare .npy file); ``labels``
    holds per-sample ground truth that a synthetic generator knows (instantaneous frequency,
    whether a whisker touches, which side a sound comes from …), each an array of length T, from
    which tasks build their targets.
    """

    inputs: np.ndarray
    targets: np.ndarray | None = None
    rate_hz: float | None = None
    description: str = ""
    labels: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.inputs = _as_columns(self.inputs, "inputs")
        if self.targets is not None:
            self.targets = _as_columns(self.targets, "targets")
            if len(self.targets) != len(self.inputs):
                raise SignalError(
                    f"targets have {len(self.targets)} samples but inputs have {len(self.inputs)}; "
                    "give one target row per input sample"
                )
        if self.rate_hz is not None:
            rate = float(self.rate_hz)
            if not np.isfinite(rate) or rate <= 0:
                raise SignalError(f"sample rate must be a positive number of Hz, got {self.rate_hz!r}")
            self.rate_hz = rate
        self.labels = {name: np.asarray(value) for name, value in self.labels.items()}
        for name, value in self.labels.items():
            if value.shape[:1] != (len(self.inputs),):
                raise SignalError(f"label {name!r} has shape {value.shape}, expected ({len(self.inputs)}, …)")
        self._cursor = -1

    def __len__(self) -> int:
        return len(self.inputs)

    @property
    def n_inputs(self) -> int:
        return cast(int, self.inputs.shape[1])

    @property
    def n_targets(self) -> int:
        return 0 if self.targets is None else self.targets.shape[1]

    @property
    def duration_s(self) -> float | None:
        return None if self.rate_hz is None else len(self) / self.rate_hz

    # --- the Simulator protocol -------------------------------------------------------------

    @property
    def n_sensors(self) -> int:
        return self.n_inputs

    @property
    def n_motors(self) -> int:
        """A buffer takes no motor values: it is a pure sensor source (0)."""
        return 0

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Rewind to the first sample and return it (``seed`` is unused: a buffer is fixed)."""
        if len(self) == 0:
            raise SimulatorError("the signal buffer is empty")
        self._cursor = 0
        return cast(np.ndarray, self.inputs[0].copy())

    def step(self, motors: np.ndarray | None = None) -> np.ndarray:
        """Advance one sample and return it; the motor values are ignored."""
        if self._cursor < 0:
            raise SimulatorError("call reset() before step()")
        if self._cursor + 1 >= len(self):
            raise SimulatorError(f"the signal buffer has only {len(self)} samples; it cannot step past its end")
        self._cursor += 1
        return cast(np.ndarray, self.inputs[self._cursor].copy())


def _as_columns(values: np.ndarray, what: str) -> np.ndarray:
    """Return ``values`` as a C-contiguous float64 (T, n) array of finite numbers."""
    try:
        array = np.array(values, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise SignalError(f"{what} are not numbers: {exc}") from None
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2:
        raise SignalError(f"{what} must have shape (T,) or (T, channels), got {array.shape}")
    bad = ~np.isfinite(array)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise SignalError(
            f"{what} contain {int(bad.sum())} non-finite value(s) (NaN or inf), the first at sample {row}, "
            f"column {col}; clean or interpolate the signal first"
        )
    return array
