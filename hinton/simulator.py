"""The Simulator protocol and the loop that runs a network against any simulator.

Kept as small as Gymnasium's ``Env``: ``reset(seed) -> sensors``, ``step(motors) -> sensors``,
plus ``n_sensors``, ``n_motors`` and ``rate_hz``. Values are float64 arrays in [−1, 1]. A signal
buffer (:class:`datareader.SignalBuffer`) is a Simulator with no motors; the walking machines of
``yars_compat`` are Simulators with motors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, cast, runtime_checkable

import numpy as np

from ens3.errors import SimulatorError
from ens3.neuromodule import NeuroModule
from hinton.compiled import CompiledNetwork
from hinton.executor import Executor


@runtime_checkable
class Simulator(Protocol):
    """Anything a network can be run against, one step at a time."""

    @property
    def n_sensors(self) -> int: ...

    @property
    def n_motors(self) -> int:
        """How many motor values ``step`` takes; 0 for a pure sensor source such as a buffer."""
        ...

    @property
    def rate_hz(self) -> float | None: ...

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start an episode; the first sensor values."""
        ...

    def step(self, motors: np.ndarray) -> np.ndarray:
        """Apply the motor values for one control period; the next sensor values."""
        ...


@dataclass(frozen=True, eq=False)
class Trace:
    """What one episode recorded, one row per step: ``neurons`` (T, n_neurons) in the network's
    neuron order, ``sensors`` (T, n_sensors) as the network saw them, ``motors`` (T, n_motors) as
    sent (the network's outputs)."""

    neurons: np.ndarray
    sensors: np.ndarray
    motors: np.ndarray
    rate_hz: float | None

    def __len__(self) -> int:
        return cast(int, self.neurons.shape[0])


def run(module: NeuroModule | CompiledNetwork, simulator: Simulator, steps: int, seed: int | None = None) -> Trace:
    """Run ``module`` against ``simulator`` for ``steps`` steps from rest, recording everything.

    Step t feeds the sensor values x(t) to the network and sends its outputs to the simulator,
    which answers with x(t+1); the outputs of the last step are recorded but not sent (there is
    no step after it). A simulator with ``n_motors == 0`` is a sensor source: it is sent nothing.
    """
    executor = Executor(module)
    network = executor.network
    if steps < 1:
        raise SimulatorError(f"steps must be at least 1, got {steps}")
    if simulator.n_sensors != network.n_inputs:
        raise SimulatorError(
            f"the simulator has {simulator.n_sensors} sensor(s) but the network has {network.n_inputs} input neuron(s)"
        )
    if simulator.n_motors not in (0, network.n_outputs):
        raise SimulatorError(
            f"the simulator takes {simulator.n_motors} motor value(s) but the network has "
            f"{network.n_outputs} output neuron(s)"
        )
    neurons = np.empty((steps, network.n_neurons))
    sensors = np.empty((steps, network.n_inputs))
    outs = network.outs
    no_motors = np.empty(0)
    x = _sensors(simulator.reset(seed), simulator.n_sensors, "reset")
    for t in range(steps):
        sensors[t] = x
        neurons[t] = executor.step(x)
        if t + 1 < steps:
            x = _sensors(
                simulator.step(neurons[t, outs] if simulator.n_motors else no_motors), simulator.n_sensors, "step"
            )
    return Trace(neurons=neurons, sensors=sensors, motors=neurons[:, outs], rate_hz=simulator.rate_hz)


def _sensors(values: object, n_sensors: int, call: str) -> np.ndarray:
    """What the simulator's ``reset``/``step`` returned as its ``n_sensors`` values, or a SimulatorError saying what
    came back instead (numpy would broadcast a wrong count, or turn None into NaN)."""
    try:
        x = None if values is None else np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        x = None
    if x is None or x.shape[0] != n_sensors:
        got = f"{x.shape[0]} value(s)" if x is not None else repr(values)[:60]
        raise SimulatorError(
            f"the simulator's {call}() returned {got} but the simulator has n_sensors = {n_sensors}; "
            f"it must return {n_sensors} sensor value(s)"
        )
    return x
