"""The shipped neuro-modules behave as the book says (SPEC §5)."""

from __future__ import annotations

import numpy as np
import pytest

import hinton
from ens3 import Neuron, Synapse
from tasks import load_module, module_names


@pytest.mark.parametrize("name", module_names())
def test_every_module_loads_with_its_figure_and_description(name):
    module = load_module(name)
    assert module.name == name
    assert module.meta["figure"].startswith("Fig. ") and len(module.meta["description"]) > 40
    assert module.meta["rate_hz"] > 0
    assert all(n.label for n in module.neurons)


def test_antenna_6_hidden_neurons_read_the_book_values():
    """Fig. 5.21: hidden output ≈ −0.245 with no obstacle, ≈ 0.572 when all three sensors of a side see one."""
    module = load_module("antenna-6")
    x = np.array([[-1.0] * 6, [-1.0] * 6, [1.0, 1.0, 1.0, -1.0, -1.0, -1.0], [1.0, 1.0, 1.0, -1.0, -1.0, -1.0]])
    out = hinton.execute(module, x)
    h1, h2 = module.index_of(8), module.index_of(9)
    assert out[1, h1] == pytest.approx(-0.245, abs=0.005) and out[1, h2] == pytest.approx(-0.245, abs=0.005)
    assert out[3, h1] == pytest.approx(0.572, abs=0.005) and out[3, h2] == pytest.approx(-0.245, abs=0.005)


def test_vrn_approximates_the_product():
    """Fig. 5.30: mean squared error ≈ 0.0047 against x·y over [−1, 1]² (here ≤ 0.006)."""
    grid = np.linspace(-1, 1, 101)
    x, y = (a.reshape(-1) for a in np.meshgrid(grid, grid))
    out = hinton.execute(load_module("vrn"), np.column_stack([x, y]))[:, 2]
    # no recurrence: the output at step t is the product of the inputs of step t−1 (one hidden layer)
    error = np.mean((out[1:] - x[:-1] * y[:-1]) ** 2)
    assert error <= 0.006


def test_vrn_shifts_an_oscillation_by_180_degrees_and_y_0_stops_it():
    t = np.arange(256)
    x = 0.9 * np.sin(2 * np.pi * 0.8 * t / 25.6)
    outputs = {}
    for y in (1.0, -1.0, 0.0, 0.2):
        outputs[y] = hinton.execute(load_module("vrn"), np.column_stack([x, np.full_like(x, y)]))[8:, 2]
    assert np.corrcoef(outputs[1.0], outputs[-1.0])[0, 1] < -0.999
    np.testing.assert_allclose(outputs[1.0], -outputs[-1.0], atol=1e-12)
    assert np.abs(outputs[0.0]).max() < 1e-12
    assert 0.05 < np.abs(outputs[0.2]).max() < 0.5 * np.abs(outputs[1.0]).max()


def _holding_time(module, self_weight: float) -> int:
    """Steps O1 stays positive after an obstacle on the right (I1 = +1) disappears (I1 = −1)."""
    module = module.with_(
        synapses=tuple(Synapse(s.source, s.target, self_weight) if s.source == s.target else s for s in module.synapses)
    )
    i1 = np.concatenate([np.ones(30), -np.ones(300)])
    out = hinton.execute(module, np.column_stack([i1, -np.ones_like(i1)]))[30:, 2]
    return int(np.argmax(out < 0))


def test_antenna_2_holds_its_output_longer_for_a_larger_self_connection():
    """Fig. 5.22: after the input falls back to ≈ −1 the output stays high longer, the stronger the self-connection
    (the turning angle); with the book's 5.4 it still lets go."""
    module = load_module("antenna-2")
    times = [_holding_time(module, w) for w in (2.0, 4.0, 5.0, 5.4)]
    assert times == sorted(times) and times[0] < times[-1]
    assert 0 < times[-1] < 300


def test_antenna_2_even_loop_keeps_one_output_positive():
    """Fig. 5.23: with both sensors active, the output that was active first stays the only positive one."""
    steps = 60
    i1 = np.concatenate([np.ones(steps), np.ones(steps), -np.ones(steps)])
    i2 = np.concatenate([-np.ones(steps), np.full(steps, 0.9), np.full(steps, 0.9)])  # a near, not saturated, reading
    out = hinton.execute(load_module("antenna-2"), np.column_stack([i1, i2]))[:, 2:]
    assert out[steps - 1, 0] > 0 > out[steps - 1, 1]  # right obstacle: O1
    assert out[2 * steps - 1, 0] > 0 > out[2 * steps - 1, 1]  # both: O1 keeps it
    assert out[3 * steps - 1, 1] > 0 > out[3 * steps - 1, 0]  # right clears: O2 takes over (the corner escape)
    assert ((out > 0).sum(axis=1) <= 1).all()


def test_tactile_rests_near_the_book_value_and_reacts_to_touch():
    """Fig. 5.18d: output ≈ −0.78 without touch (ours, evolved here: ≈ −0.77)."""
    from tasks import get_task

    task = get_task("tactile")
    module = load_module("tactile")
    out = hinton.execute(module, task.buffer)[:, module.index_of(module.outputs[0].id)]
    touch = task.buffer.labels["touch"]
    assert np.median(out[~touch]) == pytest.approx(-0.78, abs=0.03)
    assert out[touch].mean() > out[~touch].mean() + 0.3


def test_auditory_tactile_is_the_two_networks_side_by_side():
    from tasks import get_task

    x = get_task("tactile").buffer.inputs
    both = hinton.execute(load_module("auditory-tactile"), x)
    auditory = hinton.execute(load_module("advanced-auditory"), x)
    tactile = hinton.execute(load_module("tactile"), x)
    np.testing.assert_array_equal(both[:, 2], auditory[:, 2])  # O1 = the advanced network's output
    np.testing.assert_array_equal(both[:, 4], tactile[:, 1])  # O2 = the tactile network's output


def test_evolved_advanced_auditory_is_a_400_hz_low_pass_at_2_khz():
    """Fig. 5.9c: cutoff ≈ 400 Hz at threshold 0.6 (ours: 389 Hz for inputs of amplitude 0.6)."""
    module = load_module("evolved-advanced-auditory")
    swing = {}
    for f in (100, 200, 300, 500, 600, 800):
        x = 0.6 * np.sin(2 * np.pi * f * np.arange(4000) / 2000.0)
        out = hinton.execute(module, x)[2000:, module.index_of(module.outputs[0].id)]
        swing[f] = out.max() - out.min()
    assert min(swing[100], swing[200], swing[300]) > 1.5
    assert max(swing[500], swing[600], swing[800]) < 0.1


def _motor_signals(name: str, i1: float, i2: float, steps: int = 512) -> np.ndarray:
    module = load_module(name)
    x = np.column_stack([np.full(steps, i1), np.full(steps, i2)])
    out = hinton.execute(module, x)[128:]  # past the oscillator's transient (25.6 Hz)
    return out[:, [module.index_of(n.id) for n in module.outputs]]


def _phase_groups(signals: np.ndarray) -> np.ndarray:
    """+1/−1 per motor: in phase with motor 0 or in antiphase (|correlation| > 0.99 required)."""
    corr = np.corrcoef(signals.T)[0]
    assert np.all(np.abs(corr) > 0.99), corr
    return np.sign(corr)


def test_wd02_controller_trots_turns_and_stops():
    """Fig. 5.34: diagonal legs in phase; I2 (left) reverses the right thoracic motors; y = 0 stops them."""
    forward = _motor_signals("modular-controller-wd02", -1.0, -1.0)
    thoracic, basal = forward[:, :4], forward[:, 4:8]  # front-right, hind-right, front-left, hind-left
    np.testing.assert_array_equal(_phase_groups(thoracic), [1, -1, -1, 1])
    np.testing.assert_array_equal(_phase_groups(basal), [1, -1, -1, 1])
    # amplitudes tuned in the simulator (docs/modules.md): thoracic ±0.59, basal ±0.31 (against O2: up while swinging)
    assert np.ptp(thoracic, axis=0).min() > 1.0 and np.ptp(basal, axis=0).min() > 0.5
    left_obstacle = _motor_signals("modular-controller-wd02", -1.0, 1.0)[:, :4]
    turned = [np.corrcoef(forward[:, k], left_obstacle[:, k])[0, 1] for k in range(4)]
    np.testing.assert_allclose(turned, [-1, -1, 1, 1], atol=1e-9)  # right side reversed: it turns right
    stopped = _motor_signals("modular-controller-wd02", 0.0, 0.0)
    assert np.abs(stopped[:, :4]).max() < 1e-12 and np.ptp(stopped[:, 4:8], axis=0).min() > 0.5


def test_wd06_controller_is_the_same_core_with_a_tripod_gait():
    """Fig. 5.35: only motor neurons are added; (R1, L2, R3) against (L1, R2, L3)."""
    wd02, wd06 = load_module("modular-controller-wd02"), load_module("modular-controller-wd06")

    def core(m):
        return sorted(
            (s.weight, m.labels()[m.index_of(s.source)], m.labels()[m.index_of(s.target)])
            for s in m.synapses
            if not m.labels()[m.index_of(s.target)].startswith("M")
        )

    assert core(wd02) == core(wd06)
    forward = _motor_signals("modular-controller-wd06", -1.0, -1.0)
    tripod = [1, -1, 1, -1, 1, -1]  # right front, middle, hind, left front, middle, hind
    for joints in (forward[:, :6], forward[:, 6:12], forward[:, 12:18]):
        np.testing.assert_array_equal(_phase_groups(joints), tripod)
    right_obstacle = _motor_signals("modular-controller-wd06", 1.0, -1.0)[:, :6]
    turned = [np.corrcoef(forward[:, k], right_obstacle[:, k])[0, 1] for k in range(6)]
    np.testing.assert_allclose(turned, [1, 1, 1, -1, -1, -1], atol=1e-9)  # left side reversed: it turns left


def test_sound_direction_follows_the_side_and_keeps_one_output_positive():
    """Fig. 5.11: O1 active for a source on the right, O2 on the left; an even loop (one positive at a time)."""
    from tasks import get_task

    task = get_task("sound-direction")
    out = hinton.execute(load_module("sound-direction"), task.buffer)[:, 2:]
    side = task.buffer.labels["side"]
    settled = np.ones(len(side), dtype=bool)
    for change in np.flatnonzero(np.diff(side) != 0) + 1:
        settled[change : change + 30] = False  # the latch needs a few periods to switch
    assert ((out[settled, 0] > 0) == (side[settled] > 0)).mean() > 0.9
    assert ((out[settled, 1] > 0) == (side[settled] < 0)).mean() > 0.9
    assert ((out > 0).sum(axis=1) <= 1).mean() > 0.98  # both positive only for a step while O2 crosses 0


def test_auditory_signal_processing_chains_the_filters_and_the_direction_network():
    """Fig. 5.14: equal to running the filters, then (one step later) the direction network."""
    rng = np.random.default_rng(5)
    x = np.clip(0.8 * np.sin(2 * np.pi * 200 * np.arange(600) / 2000)[:, None] + rng.normal(0, 0.1, (600, 2)), -1, 1)
    whole = hinton.execute(load_module("auditory-signal-processing"), x)
    whole_out = whole[:, [whole.shape[1] - 2, whole.shape[1] - 1]]
    f = load_module("evolved-advanced-auditory")
    filtered = np.column_stack([hinton.execute(f, x[:, [c]])[:, f.index_of(f.outputs[0].id)] for c in range(2)])
    delayed = np.vstack([np.zeros((1, 2)), filtered[:-1]])  # inside one network: one update later
    staged = hinton.execute(load_module("sound-direction"), delayed)[:, 2:]
    np.testing.assert_allclose(whole_out, staged, atol=1e-12)


def _so2_variant(bias: float = 0.01, self_weight: float = 1.5, cross: float = 0.4) -> tuple[float, float]:
    """Frequency (Hz at 25.6 Hz) and peak-to-peak amplitude of O1 for an SO(2) variant of Fig. 5.25."""
    base = load_module("so2-oscillator")
    module = base.with_(
        neurons=tuple(Neuron(n.id, n.role, bias=bias, label=n.label) for n in base.neurons),
        synapses=(Synapse(0, 0, self_weight), Synapse(1, 1, self_weight), Synapse(0, 1, -cross), Synapse(1, 0, cross)),
    )
    late = hinton.execute(module, np.empty((4096, 0)))[2048:, 0]
    spectrum = np.abs(np.fft.rfft((late - late.mean()) * np.hanning(len(late))))
    return float(np.fft.rfftfreq(len(late), 1 / 25.6)[spectrum.argmax()]), float(np.ptp(late))


def test_so2_variants_change_frequency_and_amplitude_as_fig_5_25():
    """Fig. 5.25: larger cross weights oscillate faster, larger self-connections swing wider."""
    slow, _ = _so2_variant(cross=0.25)
    book, book_swing = _so2_variant()
    fast, _ = _so2_variant(cross=0.8)
    assert slow < book < fast and book == pytest.approx(0.8, abs=0.05)
    _, narrow = _so2_variant(self_weight=1.0)
    _, wide = _so2_variant(self_weight=1.7)
    assert narrow < book_swing < wide
