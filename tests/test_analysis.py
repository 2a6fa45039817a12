"""The analyser (hinton.analysis, `ens3 analyze`): each kind on a network whose answer is known.

Book figures: Fig. 5.2b (simple auditory cutoff ≈ 300 Hz), Fig. 5.4 (W2 sweep), Fig. 5.5b (advanced
cutoff ≈ 400 Hz at threshold 0.5), Fig. 3.7/3.8 (single-neuron hysteresis, fold points), Fig. 5.26–5.27
(SO(2) oscillator, quasi-periodic, 0.8 Hz at 25.6 Hz).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import hinton
from ens3.cli.analyze import analyze
from ens3.neuromodule import NeuroModule, Neuron, Synapse
from hinton import analysis as A
from tasks import load_module

PNG = b"\x89PNG\r\n\x1a\n"


def self_neuron(w: float, bias: float = 0.0, with_input: bool = True) -> NeuroModule:
    """The single neuron with a self-connection of Fig. 3.6: a(t+1) = w·tanh(a(t)) + θ, θ = input + bias."""
    if not with_input:
        return NeuroModule((Neuron(0, "output", bias=bias, label="O1"),), (Synapse(0, 0, w),), name=f"self-{w:g}")
    neurons = (Neuron(0, "input", label="I1"), Neuron(1, "output", bias=bias, label="O1"))
    return NeuroModule(neurons, (Synapse(0, 1, 1.0), Synapse(1, 1, w)), name=f"self-{w:g}")


def invoke(*args):
    return CliRunner().invoke(analyze, [str(a) for a in args])


def as_json(*args) -> dict:
    result = invoke(*args, "--json")
    assert result.exit_code == 0, (result.output, result.stderr)
    return json.loads(result.stdout)


def assert_user_error(result, *fragments: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert "Traceback" not in result.output


# --- running many copies ------------------------------------------------------------------------


def test_batched_runs_equal_single_runs_bit_for_bit():
    module = load_module("advanced-auditory")
    t = np.arange(3000) / 48000
    x = np.stack([np.sin(2 * np.pi * f * t)[:, None] for f in (120.0, 450.0, 999.0)])
    per_copy = A.simulate([module] * 3, x, [0, 1, 2])  # one input per copy: composite networks
    for k in range(3):
        np.testing.assert_array_equal(per_copy[k], hinton.execute(module, x[k]))
    param = A.parse_weight(module, "H1:O1")
    copies = [A.with_parameters(module, [param], v) for v in (10.0, 32.0)]
    shared = A.simulate(copies, x[0], [1, 2])  # one input for all: execute_population
    for k, copy in enumerate(copies):
        np.testing.assert_array_equal(shared[k], hinton.execute(copy, x[0])[:, 1:])


# --- freq-response ------------------------------------------------------------------------------


def test_simple_auditory_cutoff_and_high_frequency_band():
    module = load_module("simple-auditory")
    r = A.freq_response(module, A.frequency_grid(100, 1000, 91, 48000), rate_hz=48000)
    assert r.cutoff_hz == pytest.approx(300, abs=50)  # Fig. 5.2b: ≈ 300 Hz
    k = int(np.argmin(np.abs(r.frequencies - 1000)))
    assert r.max[k] == pytest.approx(-0.804, abs=0.005) and r.min[k] == pytest.approx(-0.998, abs=0.005)
    k = int(np.argmin(np.abs(r.frequencies - 100)))
    assert r.max[k] == pytest.approx(0.998, abs=0.005) and r.min[k] == pytest.approx(-0.997, abs=0.005)
    # "it will never rise above 0 again": the same cutoff by the output's maximum at threshold 0
    by_max = A.freq_response(
        module, A.frequency_grid(100, 1000, 91, 48000), rate_hz=48000, measure="max", threshold=0.0
    )
    assert by_max.cutoff_hz == pytest.approx(r.cutoff_hz, abs=2)
    below = r.frequencies < r.cutoff_hz - 1
    assert (r.ptp[below] >= 0.5).all() and (r.ptp[r.frequencies > r.cutoff_hz + 1] < 0.5).all()


def test_advanced_auditory_cutoff_at_threshold_half():
    r = A.freq_response(
        load_module("advanced-auditory"), A.frequency_grid(100, 1000, 91, 48000), rate_hz=48000, threshold=0.5
    )
    assert r.cutoff_hz == pytest.approx(400, abs=60)  # Fig. 5.5b / 5.6b
    assert r.min.max() < -0.99 and r.max[-1] < -0.99  # high frequencies end near -0.998


def test_cutoff_is_the_first_edge_going_up_not_a_bistable_lock_higher_up():
    module = load_module("simple-auditory")
    r = A.freq_response(module, A.frequency_grid(100, 5000, 50, 48000), rate_hz=48000)
    assert (r.ptp[r.frequencies > 2000] >= 0.5).any()  # near 2.3 kHz the output locks high and passes again
    assert r.cutoff_hz == pytest.approx(321, abs=2) and not r.cutoff_at_edge


def test_cutoff_is_refined_between_grid_points_and_edges_are_reported():
    module = load_module("simple-auditory")
    coarse = A.freq_response(module, A.frequency_grid(100, 1000, 10, 48000), rate_hz=48000)
    fine = A.freq_response(module, A.frequency_grid(100, 1000, 181, 48000), rate_hz=48000)
    assert coarse.cutoff_hz == pytest.approx(fine.cutoff_hz, abs=0.5)
    assert coarse.grid.sum() == 10 and len(coarse.frequencies) > 10
    low = A.freq_response(module, A.frequency_grid(50, 200, 4, 48000), rate_hz=48000)
    assert low.cutoff_at_edge and low.cutoff_hz == 200
    none = A.freq_response(module, A.frequency_grid(500, 1000, 3, 48000), rate_hz=48000)
    assert none.cutoff_hz is None


# --- hysteresis ---------------------------------------------------------------------------------


@pytest.mark.parametrize("w", [2.0, 4.0, 6.0])
def test_single_neuron_loop_matches_the_fold_points(w):
    h = A.hysteresis(self_neuron(w), start=-6, stop=6, sweep_input=0)
    loop = h.loops[0]
    down, up = A.fold_points(w)
    assert up == pytest.approx(w * math.sqrt(1 - 1 / w) - math.atanh(math.sqrt(1 - 1 / w)))
    assert loop.switch_up == pytest.approx(up, abs=0.005)
    assert loop.switch_down == pytest.approx(down, abs=0.005)
    assert loop.width == pytest.approx(up - down, abs=0.01) and loop.is_loop


def test_loop_width_grows_with_the_self_weight_as_fig_3_8():
    module = self_neuron(2.0, with_input=False)
    h = A.hysteresis(module, start=-6, stop=6, sweep_bias=0, family=([A.parse_weight(module, "O1:O1")], [2, 4, 6]))
    widths = [loop.width for loop in h.loops]
    assert widths[0] < widths[1] < widths[2]
    for w, width in zip((2, 4, 6), widths):  # sweeping the bias is the same as sweeping the input
        assert width == pytest.approx(2 * A.fold_points(w)[1], abs=0.01)


def test_no_loop_without_crossing_the_bistable_region_or_below_w_one():
    inside = A.hysteresis(self_neuron(4.0), start=-2, stop=2, sweep_input=0).loops[0]
    assert not inside.is_loop and inside.high < -0.9  # Fig. 3.7 a-b: stays on the low attractor
    s = inside.summary()
    assert s["switch_up"] is None and s["switch_down"] is None and s["width"] is None  # no made-up switch points
    smooth = A.hysteresis(self_neuron(0.5), start=-2, stop=2, sweep_input=0).loops[0]
    assert not smooth.is_loop and abs(smooth.width) < 1e-3 and smooth.separation < 1e-2
    with pytest.raises(A.AnalysisError, match="above 1"):
        A.fold_points(0.9)


# --- sweep (Fig. 5.4) ---------------------------------------------------------------------------


def test_w2_sweep_of_the_simple_network_as_fig_5_4():
    module = load_module("simple-auditory")
    signals = [A.tone_signal(module, f, rate_hz=48000) for f in (100.0, 1000.0)]
    values = np.linspace(0, 2.5, 51)
    s = A.parameter_sweep(module, [A.parse_weight(module, "O1:O1")], values, signals, show=[0.25, 2.45])
    at = {round(v, 2): k for k, v in enumerate(values)}
    low, high = 0, 1
    assert s.max[high, at[2.45]] < 0 < s.max[high, at[0.25]]  # 1000 Hz suppressed at 2.45, not at 0.25
    assert s.max[low, at[2.45]] > 0.99 and s.min[low, at[2.45]] < -0.99  # 100 Hz passes between the saturations
    assert s.max[low, at[2.5]] < 0  # at 2.50 the low frequency is suppressed too
    drive, out = s.loops[(high, at[0.25])]
    assert drive.shape == out.shape and np.ptp(drive) == pytest.approx(2, abs=0.01)


# --- bifurcation --------------------------------------------------------------------------------


def test_inhibitory_self_connection_doubles_the_period():
    module = self_neuron(-1.0, bias=0.2, with_input=False)
    b = A.bifurcation(module, [A.parse_weight(module, "O1:O1")], [-3.0, -2.0, -0.5, 0.5])
    assert b.classes == ["period-2", "period-2", "fixed point", "fixed point"]
    assert [len(v) for v in b.visited] == [2, 2, 1, 1]
    assert (b.lyapunov < 0).all()
    low, high = b.visited[1]
    assert low < 0 < high


def test_bifurcation_leaves_the_unstable_rest_state_of_a_network_without_bias():
    module = self_neuron(-2.0, with_input=False)  # bias 0: rest is a fixed point, unstable for w < -1
    b = A.bifurcation(module, [A.parse_weight(module, "O1:O1")], [-3.0, -2.0, -0.5])
    assert b.classes == ["period-2", "period-2", "fixed point"]  # docs/analysis.md: period 2 below w ≈ -1
    assert (b.lyapunov < 0).all()
    so2 = load_module("so2-oscillator")
    zero = A.bifurcation(so2, [A.parse_bias(so2, "O1"), A.parse_bias(so2, "O2")], [0.0])
    assert zero.classes == ["quasi-periodic"] and len(zero.visited[0]) > 100
    assert A._classify(1, 0.44, True) == "unstable fixed point"  # held on a repeller: never called a fixed point


def test_so2_neimark_sacker_between_self_weights_below_and_above_one():
    module = load_module("so2-oscillator")
    params = [A.parse_weight(module, "O1:O1"), A.parse_weight(module, "O2:O2")]
    b = A.bifurcation(module, params, np.linspace(0.8, 1.5, 29))
    assert b.classes[0] == "fixed point" and b.classes[-1] == "quasi-periodic"
    first = next(v for v, c in zip(b.values, b.classes) if c == "quasi-periodic")
    # linear stability of SO(2): |eigenvalue| = sqrt(w² + 0.4²) = 1 at w ≈ 0.917
    assert first == pytest.approx(math.sqrt(1 - 0.4**2), abs=0.03)
    assert abs(b.lyapunov[-1]) < 0.005 and len(b.visited[-1]) > 100


# --- phase, spectrum, traces --------------------------------------------------------------------


def test_so2_phase_portrait_is_a_closed_quasi_periodic_orbit():
    ph = A.phase_portrait(load_module("so2-oscillator"), np.empty((6000, 0)), rate_hz=25.6)
    s = ph.summary()
    assert s["class"] == "quasi-periodic" and s["closed"] and s["period"] is None
    assert s["frequency_hz"] == pytest.approx(0.8, abs=0.05)
    for lo, hi in (s["x_range"], s["y_range"]):
        assert -1 < lo < -0.8 and 0.8 < hi < 1


def test_so2_spectrum_peaks_at_0_8_hz():
    sp = A.spectrum(load_module("so2-oscillator"), np.empty((4096 + 256, 0)), rate_hz=25.6)
    assert sp.dominant_hz == pytest.approx(0.8, abs=0.05)  # Fig. 5.27b
    assert sp.peaks[0][0] == pytest.approx(0.8, abs=0.05)


def test_spectrum_reads_frequency_and_amplitude_of_a_known_sine():
    quiet = NeuroModule((Neuron(0, "input"), Neuron(1, "output")), (Synapse(0, 1, 0.01),), name="linear")
    t = np.arange(8192) / 1000
    sp = A.spectrum(quiet, np.sin(2 * np.pi * 37.3 * t), rate_hz=1000, transient=0)
    assert sp.dominant_hz == pytest.approx(37.3, abs=0.02)
    assert sp.dominant_amplitude == pytest.approx(np.tanh(0.01), rel=1e-3)


def test_traces_statistics_are_those_of_every_neuron():
    module = load_module("advanced-auditory")
    x = np.sin(2 * np.pi * 100 * np.arange(4800) / 48000)
    tr = A.traces(module, x, rate_hz=48000)
    signals = hinton.execute(module, x)
    rows = tr.summary()["neurons"]
    assert [r["neuron"] for r in rows] == ["I1", "H1", "O1"]
    for k, r in enumerate(rows):
        assert (r["min"], r["max"], r["mean"]) == pytest.approx(
            (signals[:, k].min(), signals[:, k].max(), signals[:, k].mean())
        )


# --- naming neurons and parameters --------------------------------------------------------------


def test_neurons_and_parameters_by_label_or_id_with_clear_errors():
    module = load_module("so2-oscillator")
    assert A.find_neuron(module, "O2") == A.find_neuron(module, "o2") == A.find_neuron(module, "1") == 1
    p = A.parse_weight(module, "-O1:O2")
    assert p.sign == -1 and p.value_in(module) == pytest.approx(0.4)
    moved = A.with_parameters(module, [A.parse_weight(module, "O2:O1"), p], 0.8)
    assert {(s.source, s.target): s.weight for s in moved.synapses}[(0, 1)] == -0.8
    with pytest.raises(A.AnalysisError, match="no neuron 'X'"):
        A.find_neuron(module, "X")
    simple = load_module("simple-auditory")
    with pytest.raises(A.AnalysisError, match="no synapse O1:I1"):
        A.parse_weight(simple, "O1:I1")
    with pytest.raises(A.AnalysisError, match="input neuron"):
        A.parse_bias(simple, "I1")


# --- the command line ---------------------------------------------------------------------------


def test_cli_freq_response_json_and_table():
    s = as_json("freq-response", "advanced-auditory", "--threshold", "0.5")
    assert s["kind"] == "freq-response" and s["rate_hz"] == 48000  # the module's own rate
    assert s["cutoff_hz"] == pytest.approx(400, abs=60)
    assert len(s["frequencies_hz"]) == len(s["max"]) == len(s["ptp"])
    table = invoke("freq-response", "simple-auditory", "--threshold", "0", "--measure", "max")
    assert table.exit_code == 0 and "cutoff_hz: 32" in table.stdout


def test_cli_hysteresis_family_json(tmp_path):
    network = tmp_path / "neuron.json"
    self_neuron(2.0).save(network)
    s = as_json("hysteresis", network, "--from", "-5", "--to", "5", "--vary", "O1:O1=2,4,6")
    widths = [loop["width"] for loop in s["loops"]]
    assert widths == sorted(widths) and widths[0] == pytest.approx(2 * A.fold_points(2)[1], abs=0.01)
    assert all(loop["hysteresis"] for loop in s["loops"])


def test_cli_sweep_bifurcation_phase_spectrum_traces_json():
    s = as_json(
        "sweep", "simple-auditory", "--weight", "O1:O1", "--from", "0", "--to", "2.5", "--steps", "11", "--tone", "1000"
    )
    assert s["values"][1] == pytest.approx(0.25) and s["signals"][0]["max"][1] > 0
    s = as_json(
        "bifurcation",
        "so2-oscillator",
        "--weight",
        "O1:O1",
        "--weight",
        "O2:O2",
        "--from",
        "0.8",
        "--to",
        "1.5",
        "--steps",
        "8",
    )
    assert s["points"][0]["class"] == "fixed point" and s["points"][-1]["class"] == "quasi-periodic"
    assert s["transitions"][0]["from"] == "fixed point"
    s = as_json("phase", "so2-oscillator")
    assert s["closed"] and s["frequency_hz"] == pytest.approx(0.8, abs=0.05)
    s = as_json("spectrum", "so2-oscillator", "--neuron", "O1", "--rate", "25.6")
    assert s["dominant_hz"] == pytest.approx(0.8, abs=0.05)
    s = as_json("traces", "simple-auditory", "--tone", "100", "--tone", "1000", "--duration", "0.1")
    assert s["samples"] == 4800 and [n["neuron"] for n in s["neurons"]] == ["I1", "O1"]


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("freq-response", "simple-auditory", "--from", "500", "--to", "100"), ("--to must be above --from",)),
        (("freq-response", "simple-auditory", "--to", "30000"), ("Nyquist",)),
        (("freq-response", "simple-auditory", "--neuron", "O7"), ("no neuron 'O7'", "I1 (id 0, input)")),
        (("freq-response", "simple-auditory", "--steps", "many"), ("'--steps'", "not a valid integer")),
        (("freq-response", "so2-oscillator", "--from", "0.1", "--to", "1"), ("no input neurons",)),
        (
            ("sweep", "simple-auditory", "--weight", "O1:I1", "--from", "0", "--to", "1", "--tone", "100"),
            ("no synapse O1:I1", "I1:O1 (1)"),
        ),
        (("sweep", "simple-auditory", "--from", "0", "--to", "1", "--tone", "100"), ("--weight SRC:TGT",)),
        (("bifurcation", "simple-auditory", "--bias", "I1", "--from", "0", "--to", "1"), ("input neuron",)),
        (("hysteresis", "so2-oscillator"), ("--bias NEURON",)),
        (("hysteresis", "simple-auditory", "--vary", "O1:O1=2,x"), ("numbers separated by commas",)),
        (("spectrum", "no-such-module"), ("neither a network file nor a library module",)),
        (("phase", "so2-oscillator", "--x", "O1", "--y", "O1"), ("same neuron",)),
        (("freq-response", "simple-auditory", "--plot", "/no/such/dir/x.png"), ("does not exist",)),
        (("freqresponse", "simple-auditory"), ("No such command", "freq-response")),
        (("sweep", "simple-auditory", "--weight", "O1:O1", "--tone", "100"), ("Missing option '--from'",)),
        (("bifurcation", "simple-auditory", "--weight", "O1:O1", "--from", "0"), ("Missing option '--to'",)),
        (
            ("bifurcation", "so2-oscillator", "--weight", "O1:O1", "--from", "-1e308", "--to", "1e308"),
            ("wider than a float holds",),
        ),
        (
            ("freq-response", "simple-auditory", "--threshold", "nan", "--json"),
            ("'--threshold'", "nan is not a finite number"),
        ),
        (("freq-response", "simple-auditory", "--threshold", "inf"), ("'--threshold'", "inf is not a finite number")),
        (("freq-response", "simple-auditory", "--input-value", "nan"), ("'--input-value'",)),
        (("freq-response", "simple-auditory", "--settle", "1e9"), ("--settle 1e+09", "10,000,000")),
        (("freq-response", "simple-auditory", "--from", "1e-300", "--to", "1e-299"), ("1e-300 Hz", "10,000,000")),
        (("hysteresis", "simple-auditory", "--steps", "100000000"), ("--steps 100000000", "10,000,000")),
        (("hysteresis", "simple-auditory", "--hold", "100000000"), ("--hold 100000000", "10,000,000")),
        (("hysteresis", "simple-auditory", "--vary", "O1:O1=nan"), ("--vary 'O1:O1=nan'", "finite")),
        (
            ("sweep", "simple-auditory", "--weight", "O1:O1", "--from", "0", "--to", "1", "--tone", "1e-9"),
            ("--tone 1e-09", "10,000,000"),
        ),
        (
            (
                "sweep",
                "simple-auditory",
                "--weight",
                "O1:O1",
                "--from",
                "0",
                "--to",
                "1",
                "--tone",
                "100",
                "--duration",
                "1",
            ),
            ("--duration 1", "without inputs"),
        ),
        (("spectrum", "so2-oscillator", "--duration", "1e9"), ("--duration 1e+09 s at 25.6 Hz", "10,000,000")),
        (("phase", "so2-oscillator", "--steps", "100000000"), ("--steps 100000000", "10,000,000")),
        (("traces", "simple-auditory", "--input", "O1"), ("O1 is an output neuron",)),
    ],
)
def test_cli_bad_values_exit_2_with_one_line(args, fragments):
    assert_user_error(invoke(*args), *fragments)


def test_cli_signal_files_use_their_own_rate(tmp_path):
    import datareader

    wav = tmp_path / "t100_8k.wav"
    datareader.save(datareader.synth.tone(100.0, 0.5, 8000.0), wav)
    s = as_json("spectrum", "simple-auditory", "--inputs", wav, "--neuron", "I1")
    assert s["rate_hz"] == 8000 and s["dominant_hz"] == pytest.approx(100, abs=0.5)
    assert as_json("traces", "simple-auditory", "--inputs", wav)["rate_hz"] == 8000
    assert as_json("phase", "advanced-auditory", "--inputs", wav, "--transient", "100")["rate_hz"] == 8000
    assert as_json("spectrum", "simple-auditory", "--inputs", wav, "--rate", "4000")["rate_hz"] == 4000  # --rate wins


def test_cli_refuses_files_and_options_that_would_be_ignored(tmp_path):
    one, short, wav = tmp_path / "one.npy", tmp_path / "short.npy", tmp_path / "x.wav"
    np.save(one, np.zeros(100))
    np.save(short, np.zeros(1))
    import datareader

    datareader.save(datareader.synth.tone(100.0, 0.1, 8000.0), wav)

    for args, fragments in [
        (("phase", "so2-oscillator", "--inputs", one), ("'so2-oscillator' has no input neurons", "drop --inputs")),
        (("traces", "so2-oscillator", "--inputs", one), ("'so2-oscillator' has no input neurons",)),
        (("spectrum", "simple-auditory", "--inputs", wav, "--duration", "1"), ("--duration 1 does not apply",)),
        (("phase", "advanced-auditory", "--inputs", wav, "--steps", "100"), ("--steps 100 does not apply",)),
        (("traces", "simple-auditory", "--inputs", wav, "--duration", "1"), ("--duration 1 does not apply",)),
        (
            ("sweep", "simple-auditory", "--weight", "O1:O1", "--from", "0", "--to", "1", "--inputs", short),
            ("short.npy has 1 sample(s)",),
        ),
    ]:
        assert_user_error(invoke(*args), *fragments)
    autonomous = as_json("traces", "so2-oscillator", "--duration", "1")  # the way to run a network without inputs
    assert autonomous["samples"] == 26 and autonomous["rate_hz"] == 25.6


def test_cli_chirp_and_tone_take_the_same_amplitude():
    for signal in (("--chirp", "100:1000"), ("--tone", "100")):
        s = as_json("traces", "simple-auditory", *signal, "--amplitude", "3", "--duration", "0.05")
        assert s["neurons"][0]["max"] == pytest.approx(3, abs=0.01)


KIND_ARGS = {
    "freq-response": ("simple-auditory", "--steps", "19"),
    "hysteresis": ("simple-auditory", "--from", "-1", "--to", "1", "--vary", "O1:O1=1.5,2.45,3"),
    "sweep": (
        "simple-auditory",
        "--weight",
        "O1:O1",
        "--from",
        "0",
        "--to",
        "2.5",
        "--steps",
        "11",
        "--tone",
        "100",
        "--tone",
        "1000",
        "--show",
        "0.25,2.45,2.5",
    ),
    "bifurcation": (
        "so2-oscillator",
        "--weight",
        "O1:O1",
        "--weight",
        "O2:O2",
        "--from",
        "0.5",
        "--to",
        "2",
        "--steps",
        "31",
    ),
    "phase": ("so2-oscillator",),
    "spectrum": ("so2-oscillator",),
    "traces": ("advanced-auditory", "--tone", "100", "--tone", "1000", "--duration", "0.1"),
}


@pytest.mark.parametrize("kind", list(KIND_ARGS))
def test_cli_plot_writes_a_png_for_every_kind(kind, tmp_path):
    png = tmp_path / f"{kind}.png"
    result = invoke(kind, *KIND_ARGS[kind], "--plot", png)
    assert result.exit_code == 0, (result.output, result.stderr)
    assert png.read_bytes()[:8] == PNG and png.stat().st_size > 20_000
    assert f"plot: {png}" in result.stdout


def test_open_loop_when_the_sweep_reaches_only_one_fold():
    loop = A.hysteresis(self_neuron(2.0), start=-0.3, stop=1.0, sweep_input=0).loops[0]
    assert loop.switch_up == pytest.approx(A.fold_points(2.0)[1], abs=0.005) and loop.switch_down is None
    assert loop.is_open and loop.is_loop and loop.width is None


def test_cli_nested_under_a_parent_group_keeps_one_line_errors():
    import click

    @click.group()
    def parent() -> None:
        pass

    parent.add_command(analyze)
    result = CliRunner().invoke(
        parent,
        ["analyze", "sweep", "simple-auditory", "--weight", "O9:O1", "--from", "0", "--to", "1", "--tone", "100"],
    )
    assert_user_error(result, "no neuron 'O9'")
    ok = CliRunner().invoke(parent, ["analyze", "spectrum", "so2-oscillator", "--json"])
    assert ok.exit_code == 0 and json.loads(ok.stdout)["kind"] == "spectrum"
