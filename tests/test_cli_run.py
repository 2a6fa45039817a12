"""`ens3 run` and `ens3 modules`: results as DESIGN.md fixes them, and one clear line for every user error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import hinton
from datareader import load, save, synth
from ens3.cli import main
from tasks import load_module

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "sine-100-1000hz-48k.wav"


def invoke(*args: str):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_user_error(result, message: str) -> None:
    """Exit 2, exactly one line on stderr naming the problem, no traceback."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines
    assert message in lines[0], lines[0]
    assert "Traceback" not in result.output + result.stderr


def test_run_writes_every_neuron_in_file_order(tmp_path):
    out, png = tmp_path / "signals.npy", tmp_path / "signals.png"
    result = invoke("run", "advanced-auditory", "--inputs", EXAMPLE, "--out", out, "--plot", png)
    assert result.exit_code == 0, result.stderr
    signals = np.load(out)
    buffer = load(EXAMPLE)
    assert signals.dtype == np.float64 and signals.shape == (len(buffer), 3)
    np.testing.assert_array_equal(signals[:, 0], buffer.inputs[:, 0])  # input column equals the inputs
    np.testing.assert_array_equal(signals, hinton.execute(load_module("advanced-auditory"), buffer))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "advanced-auditory: 19200 steps, 0.4 s at 48000 Hz" in result.stdout
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines[2:5]] == ["I1", "H1", "O1"]
    assert lines[5:] == [f"out: {out}", f"plot: {png}"]  # the files written, as analyze and sim report them


def test_run_takes_a_network_file_and_exact_output_path(tmp_path):
    network = tmp_path / "net.json"
    load_module("simple-auditory").save(network)
    inputs = tmp_path / "x.csv"
    inputs.write_text("x\n0.5\n-0.25\n1.0\n")
    out = tmp_path / "result.data"  # numpy would append .npy; we write exactly the path given
    result = invoke("run", network, "--inputs", inputs, "--out", out, "--rate", "48000")
    assert result.exit_code == 0, result.stderr
    signals = np.load(out)
    np.testing.assert_allclose(signals[0], [0.5, np.tanh(0.5 - 0.1)], atol=1e-15)
    assert signals.shape == (3, 2)


def test_simple_auditory_example_behaves_as_the_book_says():
    result = invoke("run", "simple-auditory", "--inputs", EXAMPLE)
    o1 = next(line for line in result.stdout.splitlines() if line.split()[0] == "O1").split()
    assert float(o1[2]) == pytest.approx(-0.998, abs=1e-3) and float(o1[3]) > 0.99


def test_shipped_example_is_what_its_generator_makes():
    import runpy

    make = runpy.run_path(str(ROOT / "examples" / "make_examples.py"))["sine_100_1000hz"]
    np.testing.assert_allclose(load(EXAMPLE).inputs, make().inputs, atol=1e-7)  # float32 file


def _bad_inputs(tmp_path: Path) -> dict[str, Path]:
    nan = tmp_path / "nan.npy"
    np.save(nan, np.array([0.0, np.nan, 1.0]))
    garbage = tmp_path / "garbage.wav"
    garbage.write_bytes(b"this is not a wave file")
    two = tmp_path / "two.npy"
    np.save(two, np.zeros((10, 2)))
    odd = tmp_path / "signal.mp3"
    odd.write_bytes(b"ID3")
    return {"nan": nan, "garbage": garbage, "two": two, "odd": odd}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "missing.json", "--inputs", "{good}"], "missing.json: no such network file"),
        (
            ["run", "no-such-module", "--inputs", "{good}"],
            "'no-such-module' is neither a network file nor a library module",
        ),
        (["run", "{invalid}", "--inputs", "{good}"], "synapse #0 (1 -> 0): synapse into input neuron 0"),
        (["run", "simple-auditory", "--inputs", "{tmp}/absent.wav"], "absent.wav"),
        (["run", "simple-auditory", "--inputs", "{garbage}"], "garbage.wav"),
        (["run", "simple-auditory", "--inputs", "{nan}"], "NaN"),
        (
            ["run", "simple-auditory", "--inputs", "{two}"],
            "has 2 column(s) but network 'simple-auditory' has 1 input neuron(s)",
        ),
        (["run", "simple-auditory", "--inputs", "{odd}"], ".mp3"),
        (["run", "simple-auditory", "--inputs", "{good}", "--out", "{tmp}/no/such/dir/x.npy"], "does not exist"),
        (
            ["run", "simple-auditory", "--inputs", "{good}", "--out", "{tmp}/x.npy", "--plot", "{tmp}/x.txt"],
            "x.txt: a figure is written as png, svg, pdf",
        ),
    ],
    ids=[
        "missing-network",
        "unknown-module",
        "invalid-network",
        "missing-inputs",
        "unreadable-inputs",
        "nan-inputs",
        "wrong-columns",
        "unknown-suffix",
        "missing-out-dir",
        "plot-not-an-image",
    ],
)
def test_user_errors_exit_2_with_one_clear_line(tmp_path, args, message):
    invalid = tmp_path / "invalid.json"
    doc = load_module("simple-auditory").to_dict()
    doc["synapses"][0] = {"source": 1, "target": 0, "weight": 1.0}
    invalid.write_text(json.dumps(doc))
    names = {"good": EXAMPLE, "invalid": invalid, "tmp": tmp_path, **_bad_inputs(tmp_path)}
    result = invoke(*[a.format(**names) for a in args])
    assert_user_error(result, message)
    assert not (tmp_path / "no").exists() and not (tmp_path / "x.npy").exists()  # refused before any work


def test_the_console_script_exits_2_for_a_user_error(tmp_path):
    command = [sys.executable, "-m", "ens3.cli", "run", str(tmp_path / "nope.json"), "--inputs", str(EXAMPLE)]
    proc = subprocess.run(command, capture_output=True, text=True)
    assert proc.returncode == 2
    assert (
        proc.stderr.strip()
        == f"error: {tmp_path / 'nope.json'}: no such network file (nor a library module; see `ens3 modules`)"
    )


@pytest.mark.parametrize(
    "args, line",
    [
        (["run", "simple-auditory"], "error: ens3 run: Missing option '--inputs'. (see ens3 run --help)"),
        (
            ["evolve", "auditory-lowpass", "--generations", "-3"],
            "error: ens3 evolve: Invalid value for '--generations': -3 is not in the range x>=1. (see ens3 "
            "evolve --help)",
        ),
        (["evolv"], "error: No such command 'evolv'. Did you mean 'evolve'? (see ens3 --help)"),
        (["--bogus"], "error: ens3: No such option '--bogus'. (see ens3 --help)"),
    ],
    ids=["missing-option", "bad-value", "no-such-command", "no-such-group-option"],
)
def test_usage_errors_are_one_line_with_exit_2(args, line):
    """Click's own report is four lines (usage, "Try … --help", a blank, the error); DESIGN.md asks for one."""
    result = CliRunner().invoke(main, args, prog_name="ens3")
    assert result.exit_code == 2
    assert result.stderr.strip() == line
    bare = CliRunner().invoke(main, [], prog_name="ens3")
    assert bare.exit_code == 2 and "Usage: ens3 [OPTIONS] COMMAND" in bare.output  # the bare command: its help


def test_modules_lists_the_library():
    result = invoke("modules")
    assert result.exit_code == 0
    names = [line.split()[0] for line in result.stdout.splitlines()]
    assert {"simple-auditory", "advanced-auditory", "so2-oscillator"} <= set(names)
    listing = json.loads(invoke("modules", "--json").stdout)
    assert listing["advanced-auditory"] == {
        **listing["advanced-auditory"],
        "inputs": 1,
        "outputs": 1,
        "hidden": 1,
        "synapses": 4,
        "figure": "Fig. 5.5",
    }


def test_a_buffer_saved_as_h5_runs(tmp_path):
    path = tmp_path / "stereo.h5"
    save(synth.tone(100.0, 0.01, 48000.0), path)
    result = invoke("run", "simple-auditory", "--inputs", path)
    assert result.exit_code == 0 and "480 steps" in result.stdout


def test_a_network_without_inputs_is_pointed_to_its_autonomous_run(tmp_path):
    one = tmp_path / "one.npy"
    np.save(one, np.zeros(10))
    assert_user_error(
        invoke("run", "so2-oscillator", "--inputs", one),
        "'so2-oscillator' has no input neurons, so there is no input file to run it over; run it "
        "autonomously with `ens3 analyze traces so2-oscillator`",
    )


def test_help_says_what_rate_and_modules_json_give():
    run_help = " ".join(invoke("run", "--help").stdout.split())
    assert "overrides a .wav's or .h5's own rate" in run_help
    assert "0.8 s at 24000 Hz" in invoke("run", "simple-auditory", "--inputs", EXAMPLE, "--rate", "24000").stdout
    modules_help = " ".join(invoke("modules", "--help").stdout.split())
    assert "name -> {figure, inputs, outputs, hidden, synapses, description}" in modules_help
