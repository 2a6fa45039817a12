"""The Hinton executor: SPEC §2 timing, agreement with a plain-numpy reference, and the book's figures."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hinton
from datareader.buffer import SignalBuffer
from ens3 import NeuroModule, Neuron, Synapse
from ens3.errors import SignalError, SimulatorError
from hinton import _kernels
from tasks import load_module

_tanh = _kernels.tanh.py_func  # the kernels' transfer function, checked against libm's below


def reference(module: NeuroModule, inputs: np.ndarray) -> np.ndarray:
    """SPEC §2 written out plainly: a(t) = κ a(t−1) + Σ_j w_ij o_j + b_i, inputs current, rest previous."""
    n = module.n_neurons
    pos = {neuron.id: k for k, neuron in enumerate(module.neurons)}
    W = np.zeros((n, n))
    for s in module.synapses:
        W[pos[s.target], pos[s.source]] = s.weight
    bias = np.array([neuron.bias for neuron in module.neurons])
    kappa = np.array([neuron.decay for neuron in module.neurons])
    is_input = np.array([neuron.role == "input" for neuron in module.neurons])
    inputs = np.asarray(inputs, dtype=float).reshape(len(inputs), -1)
    a = np.zeros(n)
    o = np.zeros(n)
    out = np.zeros((len(inputs), n))
    for t in range(len(inputs)):
        o[is_input] = inputs[t]
        new = o.copy()
        for i in np.flatnonzero(~is_input):
            a[i] = kappa[i] * a[i]
            for j in range(n):  # ascending source order, as the kernels sum
                if W[i, j] != 0.0:
                    a[i] += W[i, j] * o[j]
            a[i] += bias[i]
            new[i] = _tanh(a[i])
        o = new
        out[t] = o
    return out


def chain(w1=0.5, w2=2.0, bias=0.0):
    """input 0 -> hidden 1 -> output 2."""
    return NeuroModule(
        (Neuron(0, "input"), Neuron(1, "hidden"), Neuron(2, "output", bias=bias)),
        (Synapse(0, 1, w1), Synapse(1, 2, w2)),
    )


def test_transfer_function_is_tanh_to_within_2_ulp():
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [
            rng.uniform(-1, 1, 20000),
            rng.uniform(-25, 25, 20000),
            rng.normal(0, 1e-6, 2000),
            [0.0, -0.0, 0.625, -0.625, np.nextafter(0.625, 1), 19.1, 40.0, -800.0, 1e-300],
        ]
    )
    ours = hinton.execute(NeuroModule((Neuron(0, "input"), Neuron(1, "output")), (Synapse(0, 1, 1.0),)), x)[:, 1]
    exact = np.array([math.tanh(v) for v in x])
    assert np.all(np.abs(ours - exact) <= 2 * np.spacing(np.abs(exact)))
    assert ours[-1] == 1e-300 and ours[-2] == -1.0


# --- timing, by hand ------------------------------------------------------------------------------


def test_inputs_are_current_samples_everything_else_previous_outputs():
    x = np.array([0.3, -0.7, 0.9, 0.1])
    out = hinton.execute(chain(), x)
    np.testing.assert_array_equal(out[:, 0], x)  # input columns equal the inputs
    np.testing.assert_allclose(out[:, 1], np.tanh(0.5 * x), rtol=0, atol=1e-15)  # hidden sees x(t)
    expected_output = np.concatenate([[0.0], np.tanh(2.0 * np.tanh(0.5 * x[:-1]))])
    np.testing.assert_allclose(out[:, 2], expected_output, rtol=0, atol=1e-15)  # output sees hidden(t-1)


def test_state_starts_at_zero_and_self_connection_uses_previous_output():
    module = NeuroModule((Neuron(0, "output", bias=0.2),), (Synapse(0, 0, 1.5),))
    out = hinton.execute(module, np.empty((4, 0)))[:, 0]
    o, expected = 0.0, []
    for _ in range(4):
        o = math.tanh(1.5 * o + 0.2)
        expected.append(o)
    assert out[0] == pytest.approx(math.tanh(0.2), abs=1e-15)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-15)


def test_all_neurons_update_at_once():
    # two neurons that copy each other: a simultaneous update swaps their values every step
    module = NeuroModule(
        (Neuron(0, "output", bias=1.0), Neuron(1, "output")),
        (Synapse(1, 0, 1.0), Synapse(0, 1, 1.0)),
    )
    out = hinton.execute(module, np.empty((3, 0)))
    t1 = math.tanh(1.0)
    np.testing.assert_allclose(out[0], [t1, 0.0], atol=1e-15)  # neuron 1 saw neuron 0's previous 0
    np.testing.assert_allclose(out[1], [math.tanh(1.0), math.tanh(t1)], atol=1e-15)


def test_decay_carries_the_previous_activation():
    module = NeuroModule((Neuron(0, "output", bias=0.3, decay=0.5),), ())
    out = hinton.execute(module, np.empty((3, 0)))[:, 0]
    activations = [0.3, 0.5 * 0.3 + 0.3, 0.5 * (0.5 * 0.3 + 0.3) + 0.3]
    np.testing.assert_allclose(out, np.tanh(activations), atol=1e-15)


# --- against the reference, on random recurrent networks ------------------------------------------


@st.composite
def networks(draw, n_inputs=None, n_outputs=None):
    k = draw(st.integers(0, 3)) if n_inputs is None else n_inputs
    m = draw(st.integers(1, 3)) if n_outputs is None else n_outputs
    h = draw(st.integers(0, 4))
    roles = ["input"] * k + ["output"] * m + ["hidden"] * h
    order = draw(st.permutations(range(len(roles))))  # roles interleaved in file order
    ids = draw(st.lists(st.integers(0, 1000), min_size=len(roles), max_size=len(roles), unique=True))
    weight = st.floats(-4, 4, allow_nan=False)
    neurons = []
    for position in order:
        role = roles[position]
        computing = role != "input"
        neurons.append(
            Neuron(
                ids[position],
                role,
                bias=draw(weight) if computing else 0.0,
                decay=draw(st.sampled_from([0.0, 0.0, draw(st.floats(0, 1))])) if computing else 0.0,
            )
        )
    pairs = [(a.id, b.id) for a in neurons for b in neurons if b.role != "input"]  # self-connections included
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs))) if pairs else []
    synapses = [Synapse(source, target, draw(weight)) for source, target in chosen]
    return NeuroModule(tuple(neurons), tuple(synapses))


def _inputs(seed: int, T: int, k: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, size=(T, k))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(module=networks(), seed=st.integers(0, 2**32 - 1), T=st.integers(1, 300))
def test_execute_matches_reference(module, seed, T):
    x = _inputs(seed, T, module.n_inputs)
    np.testing.assert_allclose(hinton.execute(module, x), reference(module, x), rtol=0, atol=1e-12)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    population=st.integers(1, 3).flatmap(
        lambda k: st.integers(1, 3).flatmap(lambda m: st.lists(networks(k, m), min_size=1, max_size=8))
    ),
    seed=st.integers(0, 2**32 - 1),
)
def test_execute_population_matches_reference(population, seed):
    x = _inputs(seed, 200, population[0].n_inputs)
    out = hinton.execute_population(population, x)
    assert out.shape == (len(population), 200, population[0].n_outputs)
    for p, module in enumerate(population):
        expected = reference(module, x)[:, [k for k, n in enumerate(module.neurons) if n.role == "output"]]
        np.testing.assert_allclose(out[p], expected, rtol=0, atol=1e-12)


def test_population_accepts_a_packed_population_and_refuses_mixed_interfaces():
    a, b = chain(), chain(w1=-1.0, w2=0.5, bias=0.1)
    x = _inputs(1, 50, 1)
    packed = hinton.pack([a, b])
    np.testing.assert_array_equal(hinton.execute_population(packed, x), hinton.execute_population([a, b], x))
    other = NeuroModule((Neuron(0, "input"), Neuron(1, "input"), Neuron(2, "output")), ())
    with pytest.raises(Exception, match="network #1 has 2 inputs and 1 outputs, network #0 has 1 and 1"):
        hinton.execute_population([a, other], x)


def test_input_errors_name_the_problem():
    module = chain()
    with pytest.raises(SignalError, match=r"2 column\(s\) but the network has 1 input neuron"):
        hinton.execute(module, np.zeros((10, 2)))
    with pytest.raises(SignalError, match="NaN or inf \\(first at sample 3, column 0\\)"):
        hinton.execute(module, np.array([0.0, 0.1, 0.2, np.nan]))
    with pytest.raises(SignalError, match=r"shape \(T, 0\)"):
        hinton.execute(load_module("so2-oscillator"), np.zeros(10))


# --- the book's networks --------------------------------------------------------------------------


def _unit_sine(frequency_hz: float, rate_hz: float, seconds: float) -> np.ndarray:
    return np.sin(2 * np.pi * frequency_hz * np.arange(int(rate_hz * seconds)) / rate_hz)


def test_simple_auditory_network_at_48_khz():
    """SPEC §5 / Fig. 5.2: 1000 Hz stays between ≈ −0.998 and ≈ −0.804, 100 Hz swings above 0.99."""
    module = load_module("simple-auditory")
    high = hinton.execute(module, _unit_sine(1000, 48000, 0.2))[4800:, 1]
    assert high.min() == pytest.approx(-0.998, abs=5e-4)
    assert high.max() == pytest.approx(-0.804, abs=5e-4)
    low = hinton.execute(module, _unit_sine(100, 48000, 0.2))[4800:, 1]
    assert low.max() > 0.99
    assert low.min() < -0.99


def test_so2_oscillator_runs_at_0_8_hz_when_stepped_at_25_6_hz():
    """SPEC §5 / Fig. 5.27: the SO(2) oscillator at 25.6 Hz update oscillates at ≈ 0.8 Hz."""
    rate = 25.6
    out = hinton.execute(load_module("so2-oscillator"), np.empty((4096, 0)))[1024:]
    for column in range(2):
        signal = out[:, column] - out[:, column].mean()
        spectrum = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
        peak_hz = np.fft.rfftfreq(len(signal), 1 / rate)[spectrum.argmax()]
        assert peak_hz == pytest.approx(0.8, abs=0.02)
        assert signal.max() - signal.min() > 1.5  # a full swing, not a damped wiggle


# --- step by step against a Simulator -------------------------------------------------------------


def test_run_against_a_buffer_equals_execute():
    module = NeuroModule(
        (Neuron(0, "input"), Neuron(1, "input"), Neuron(2, "hidden", bias=0.1, decay=0.3), Neuron(3, "output")),
        (Synapse(0, 2, 1.2), Synapse(1, 2, -0.7), Synapse(2, 2, 0.9), Synapse(2, 3, 2.0), Synapse(3, 3, -0.4)),
    )
    buffer = SignalBuffer(_inputs(7, 120, 2), rate_hz=2000.0)
    assert isinstance(buffer, hinton.Simulator)
    trace = hinton.run(module, buffer, steps=len(buffer))
    np.testing.assert_array_equal(trace.neurons, hinton.execute(module, buffer))
    np.testing.assert_array_equal(trace.sensors, buffer.inputs)
    np.testing.assert_array_equal(trace.motors, trace.neurons[:, [3]])
    assert trace.rate_hz == 2000.0
    with pytest.raises(SimulatorError, match="only 120 samples"):
        hinton.run(module, buffer, steps=121)


class _Echo:
    """A toy closed-loop simulator: the next sensor value is the motor value just received, halved."""

    n_sensors, n_motors, rate_hz = 1, 1, 75.0

    def __init__(self) -> None:
        self.received: list[float] = []

    def reset(self, seed=None):
        return np.array([0.8])

    def step(self, motors):
        self.received.append(float(motors[0]))
        return np.array([0.5 * motors[0]])


def test_run_closes_the_loop_through_the_simulator():
    module = NeuroModule((Neuron(0, "input"), Neuron(1, "output", bias=0.1)), (Synapse(0, 1, 1.0),))
    sim = _Echo()
    trace = hinton.run(module, sim, steps=5)
    x, expected = 0.8, []
    for _ in range(5):
        out = math.tanh(x + 0.1)
        expected.append(out)
        x = 0.5 * out
    np.testing.assert_allclose(trace.motors[:, 0], expected, atol=1e-15)
    assert sim.received == pytest.approx(expected[:-1], abs=1e-15)  # the last outputs are recorded, not sent


def test_run_refuses_a_mismatched_simulator():
    with pytest.raises(SimulatorError, match=r"1 sensor\(s\) but the network has 2 input neuron"):
        hinton.run(NeuroModule((Neuron(0, "input"), Neuron(1, "input"), Neuron(2, "output")), ()), _Echo(), 3)
    with pytest.raises(SimulatorError, match=r"takes 1 motor value\(s\) but the network has 2 output"):
        hinton.run(NeuroModule((Neuron(0, "input"), Neuron(1, "output"), Neuron(2, "output")), ()), _Echo(), 3)


class _Broken(_Echo):
    """A simulator whose ``step`` answers with the wrong number of sensor values, or with nothing."""

    def __init__(self, answer: object) -> None:
        super().__init__()
        self.answer = answer

    def step(self, motors: np.ndarray) -> object:
        return self.answer


@pytest.mark.parametrize("answer, got", [(np.zeros(2), "2 value(s)"), (None, "None")])
def test_run_names_the_sensor_count_when_a_simulator_answers_wrongly(answer, got):
    module = NeuroModule((Neuron(0, "input"), Neuron(1, "output")), (Synapse(0, 1, 1.0),))
    with pytest.raises(
        SimulatorError, match=rf"step\(\) returned {re.escape(got)} but the simulator has n_sensors = 1"
    ):
        hinton.run(module, _Broken(answer), 3)


def test_executor_steps_and_resets():
    module = chain(bias=0.2)
    executor = hinton.Executor(module)
    x = np.array([0.3, -0.2, 0.5])
    rows = [executor.step([v]) for v in x]
    np.testing.assert_array_equal(np.array(rows), hinton.execute(module, x))
    np.testing.assert_array_equal(executor.outputs, rows[-1][[2]])
    executor.reset()
    np.testing.assert_array_equal(executor.step([0.3]), rows[0])
    with pytest.raises(SignalError, match=r"got 2 sensor value\(s\) for a network with 1 input"):
        executor.step([0.1, 0.2])


@pytest.mark.slow
def test_kernels_are_cached_on_disk(tmp_path):
    """A second process loads the compiled kernels instead of compiling them again."""
    import subprocess
    import sys

    script = (
        "import numpy as np, hinton\n"
        "from hinton import _kernels\n"
        "from tasks import load_module\n"
        "m = load_module('advanced-auditory')\n"
        "hinton.execute(m, np.zeros(10)); hinton.execute_population([m, m], np.zeros(10))\n"
        "print(sum(_kernels.run_traces.stats.cache_hits.values()), "
        "sum(_kernels.run_population.stats.cache_hits.values()))\n"
    )
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    first = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
    second = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
    assert first.stdout.split() == ["0", "0"]  # compiled into the empty cache …
    assert second.stdout.split() == ["1", "1"]  # … and loaded from it
    assert any(tmp_path.rglob("*.nbi"))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1), P=st.integers(1, 6), k=st.integers(0, 2), m=st.integers(1, 2), h=st.integers(0, 3)
)
def test_pack_dense_equals_the_same_networks_in_slot_order(seed, P, k, m, h):
    rng = np.random.default_rng(seed)
    C = k + m + h
    alive = np.ones((P, C), dtype=bool)
    alive[:, k + m :] = rng.random((P, h)) < 0.7
    connected = (rng.random((P, C, C)) < 0.4) & alive[:, :, None] & alive[:, None, :]
    connected[:, :k, :] = False  # nothing into inputs
    weights = np.where(connected, rng.normal(0, 2, (P, C, C)), 0.0)
    bias = np.where(alive, rng.normal(0, 1, (P, C)), 0.0)
    bias[:, :k] = 0.0
    decay = np.where(rng.random((P, C)) < 0.3, rng.random((P, C)), 0.0) * alive
    decay[:, :k] = 0.0
    modules = []
    for p in range(P):
        roles = ["input"] * k + ["output"] * m + ["hidden"] * h
        neurons = tuple(Neuron(c, roles[c], bias=bias[p, c], decay=decay[p, c]) for c in range(C) if alive[p, c])
        synapses = tuple(Synapse(int(j), int(i), weights[p, i, j]) for i, j in zip(*np.nonzero(connected[p])))
        modules.append(NeuroModule(neurons, synapses))
    x = _inputs(seed, 80, k)
    dense = hinton.pack_dense(alive, bias, decay, weights, connected, k, m)
    np.testing.assert_array_equal(hinton.execute_population(dense, x), hinton.execute_population(modules, x))


# --- the SIMD population kernel and its transfer function -----------------------------------------


def _bits(a: np.ndarray) -> np.ndarray:
    """The float64s as their bit patterns, so that comparisons also see the sign of zero."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def _kernel_tanh(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """tanh as the kernels compute it: on floats, on vectors of LANES and on vectors of two rows."""
    from numba import njit

    lanes, pair = _kernels.LANES, _kernels._PAIR

    @njit(error_model="numpy")
    def scalar(a, out):
        for i in range(a.shape[0]):
            out[i] = _kernels.tanh(a[i])

    @njit(error_model="numpy")
    def vector(a, out):
        for i in range(0, a.shape[0], lanes):
            _kernels.vstore(out, i, _kernels.tanh(_kernels.vload(a, i, lanes)))

    @njit(error_model="numpy")
    def vector2(a, out):
        for i in range(0, a.shape[0], pair):
            _kernels.vstore(out, i, _kernels.tanh(_kernels.vload(a, i, pair)))

    a = np.concatenate([values, np.zeros(-len(values) % pair)])
    outs = []
    for f in (scalar, vector, vector2):
        out = np.empty_like(a)
        f(a, out)
        outs.append(out[: len(values)])
    return tuple(outs)


def test_transfer_function_is_the_same_in_python_on_floats_and_in_simd_lanes():
    rng = np.random.default_rng(4)
    x = np.concatenate(
        [
            rng.uniform(-1, 1, 3000),
            rng.uniform(-30, 30, 3000),
            rng.normal(0, 1e-8, 300),
            rng.uniform(0.6, 0.65, 300),
            [
                0.0,
                -0.0,
                0.625,
                -0.625,
                np.nextafter(0.625, 0),
                19.06,
                20.0,
                -20.0,
                1e300,
                -1e300,
                5e-324,
                np.inf,
                -np.inf,
                np.nan,
            ],
        ]
    )
    scalar, vector, vector2 = _kernel_tanh(x)
    python = np.array([_tanh(float(v)) for v in x])
    for other in (vector, vector2, python):
        np.testing.assert_array_equal(_bits(other), _bits(scalar))
    assert scalar[-3] == 1.0 and scalar[-2] == -1.0 and np.isnan(scalar[-1])
    finite = np.isfinite(x)
    exact = np.array([math.tanh(v) for v in x[finite]])
    assert np.all(np.abs(scalar[finite] - exact) <= 2 * np.spacing(np.abs(exact)))


def test_fused_multiply_add_twin_rounds_once():
    from fractions import Fraction

    from numba import njit

    @njit
    def compiled(a, b, c):
        return _kernels._fma(a, b, c)

    rng = np.random.default_rng(5)
    pool = np.concatenate(
        [rng.normal(0, 1, 200), rng.normal(0, 1e-300, 20), rng.normal(0, 1e200, 20), [0.0, -0.0, 1.0]]
    )
    for a, b, c in rng.choice(pool, (3000, 3)):
        ours = _kernels._fma(a, b, c)
        assert ours == compiled(a, b, c) and math.copysign(1, ours) == math.copysign(1, compiled(a, b, c))
        exact = Fraction(a) * Fraction(b) + Fraction(c)
        if exact != 0 and abs(exact) < Fraction(2**1023):
            assert ours == float(exact)  # Fraction → float rounds to nearest
    assert _kernels._fma(1e200, 1e200, 0.0) == math.inf and _kernels._fma(-0.0, 1.0, -0.0) == -0.0


@st.composite
def populations(draw, max_size=40):
    k, m = draw(st.integers(0, 3)), draw(st.integers(1, 3))
    return draw(st.lists(networks(k, m), min_size=1, max_size=max_size))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(population=populations(), seed=st.integers(0, 2**32 - 1), T=st.integers(0, 200))
def test_every_lane_computes_exactly_what_the_network_computes_alone(population, seed, T):
    """Bit for bit (the sign of zero included), whatever the population's mix of sizes, wirings and
    neuron orders, the number of threads, and whether the networks run in lanes or alone."""
    import numba

    x = _inputs(seed, T, population[0].n_inputs)
    out = hinton.execute_population(population, x)
    assert out.shape == (len(population), T, population[0].n_outputs)
    for p, module in enumerate(population):
        alone = hinton.execute(module, x)[:, [k for k, n in enumerate(module.neurons) if n.role == "output"]]
        np.testing.assert_array_equal(_bits(out[p]), _bits(alone))
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        np.testing.assert_array_equal(_bits(hinton.execute_population(population, x)), _bits(out))
    finally:
        numba.set_num_threads(threads)
    packed = hinton.pack(population)
    no_targets, no_error = np.empty((0, 0)), np.empty(0)
    for alone in (False, True):  # in lanes, and each network by itself
        direct = np.empty_like(out)
        _kernels.run_population(np.ascontiguousarray(x), direct, no_targets, no_error, alone, *packed.kernel_args)
        np.testing.assert_array_equal(_bits(direct), _bits(out))


def _squared_error_of(outputs: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(1/T) Σ_t Σ_i (target − output)², summed in plain Python floats, t then i."""
    error = []
    for p in range(outputs.shape[0]):
        total = 0.0
        for t in range(outputs.shape[1]):
            for i in range(outputs.shape[2]):
                d = float(targets[t, i]) - float(outputs[p, t, i])
                total += d * d
        error.append(total / outputs.shape[1])
    return np.array(error)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(population=populations(max_size=40), seed=st.integers(0, 2**32 - 1), T=st.integers(1, 150))
def test_the_error_summed_while_running_is_the_error_of_the_outputs_bit_for_bit(population, seed, T):
    x = _inputs(seed, T, population[0].n_inputs)
    targets = np.random.default_rng(seed).uniform(-1, 1, (T, population[0].n_outputs))
    outputs = hinton.execute_population(population, x)
    expected = _squared_error_of(outputs, targets)
    np.testing.assert_array_equal(_bits(hinton.execute_population(population, x, targets)), _bits(expected))
    packed = hinton.pack(population)
    for alone in (False, True):
        error = np.empty(len(population))
        _kernels.run_population(x, np.empty((0, 0, 0)), targets, error, alone, *packed.kernel_args)
        np.testing.assert_array_equal(_bits(error), _bits(expected))


def test_the_error_refuses_targets_of_the_wrong_shape():
    x = _inputs(1, 20, 1)
    with pytest.raises(SignalError, match=r"targets must have shape \(20, 1\)"):
        hinton.execute_population([chain()], x, np.zeros((19, 1)))
    assert np.isnan(hinton.execute_population([chain()], x[:0], np.zeros((0, 1)))).all()


def test_inputs_that_are_not_real_numbers_are_refused_as_such():
    for values, message in (
        (None, "inputs must be real numbers, got None"),
        (np.array([1 + 2j, 3j]), "inputs must be real numbers, got complex numbers"),
    ):
        with pytest.raises(SignalError, match=message):
            hinton.execute(chain(), values)
    with pytest.raises(SignalError, match="targets must be real numbers, got complex numbers"):
        hinton.execute_population([chain()], _inputs(1, 20, 1), np.full((20, 1), 1j))


def test_a_large_dense_population_runs_block_by_block_like_its_networks_alone():
    rng = np.random.default_rng(11)
    P, k, m, C = 3 * _kernels.LANES + 5, 2, 2, 9  # several blocks, the last one partly empty
    alive = np.ones((P, C), dtype=bool)
    alive[:, k + m :] = rng.random((P, C - k - m)) < 0.6
    connected = (rng.random((P, C, C)) < 0.35) & alive[:, :, None] & alive[:, None, :]
    connected[:, :k, :] = False
    weights = np.where(connected, rng.normal(0, 1.5, (P, C, C)), 0.0)
    bias = np.where(alive, rng.normal(0, 0.5, (P, C)), 0.0)
    decay = np.where(rng.random((P, C)) < 0.3, rng.random((P, C)), 0.0) * alive
    bias[:, :k] = decay[:, :k] = 0.0
    x = _inputs(3, 3 * 64 + 17, k)  # not a whole number of output stages
    dense = hinton.pack_dense(alive, bias, decay, weights, connected, k, m)
    assert len(dense) == P
    out = hinton.execute_population(dense, x)
    roles = ["input"] * k + ["output"] * m + ["hidden"] * (C - k - m)
    for p in range(P):
        neurons = tuple(Neuron(c, roles[c], bias=bias[p, c], decay=decay[p, c]) for c in range(C) if alive[p, c])
        synapses = tuple(Synapse(int(j), int(i), weights[p, i, j]) for i, j in zip(*np.nonzero(connected[p])))
        alone = hinton.execute(NeuroModule(neurons, synapses), x)[:, k : k + m]
        np.testing.assert_array_equal(_bits(out[p]), _bits(alone))


def test_lanes_may_disagree_about_which_slot_is_an_input_or_an_output():
    """Networks whose neurons come in different orders share a block: an input slot of one lane computes
    in another, and the output slots differ."""
    a = chain(w1=0.9, w2=-1.3, bias=0.2)  # input, hidden, output
    b = NeuroModule(
        (Neuron(7, "output", bias=-0.1, decay=0.4), Neuron(3, "input"), Neuron(5, "hidden", bias=0.3)),
        (Synapse(3, 5, 1.1), Synapse(5, 7, 0.8), Synapse(7, 7, -0.6), Synapse(5, 5, 0.5)),
    )
    packed = hinton.pack([a, b, b, a])
    assert packed.lane_in_slot.size and not packed.out_same.all()
    x = _inputs(8, 150, 1)
    out = hinton.execute_population(packed, x)
    for p, module in enumerate([a, b, b, a]):
        alone = hinton.execute(module, x)[:, [k for k, n in enumerate(module.neurons) if n.role == "output"]]
        np.testing.assert_array_equal(_bits(out[p]), _bits(alone))
