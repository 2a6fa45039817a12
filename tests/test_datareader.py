"""Data Reader: file formats, transforms and the synthetic stand-ins for the book's recordings."""

from __future__ import annotations

import warnings
import wave
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.io import wavfile
from scipy.signal import hilbert, welch

import datareader
from datareader import SignalBuffer, concatenate, load, map_to_unit, mix, quantize, resample, save, synth
from ens3.errors import SignalError

# --- helpers -------------------------------------------------------------------------------------------------


def _write_pcm(path, samples: np.ndarray, width: int, rate: int = 8000) -> None:
    """A PCM WAV written by the standard library; ``samples`` (T, channels) are raw integer codes."""
    samples = np.asarray(samples, dtype=np.int64)
    if samples.ndim == 1:
        samples = samples[:, None]
    if width == 1:
        frames = samples.astype(np.uint8).tobytes()
    else:
        codes = samples.reshape(-1) & ((1 << (8 * width)) - 1)
        frames = b"".join(int(code).to_bytes(width, "little") for code in codes)
    with wave.open(str(path), "wb") as file:
        file.setnchannels(samples.shape[1])
        file.setsampwidth(width)
        file.setframerate(rate)
        file.writeframes(frames)


def _peak_hz(x: np.ndarray, rate: float) -> float:
    """The frequency of the largest FFT magnitude (Hann window, DC excluded)."""
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
    spectrum[0] = 0
    return np.fft.rfftfreq(len(x), 1 / rate)[np.argmax(spectrum)]


def _lag_s(lead: np.ndarray, lag: np.ndarray, t: np.ndarray, frequency: float) -> float:
    """How much later ``lag`` than ``lead`` the ``frequency`` component comes, from their phase difference."""
    phasor = np.exp(-2j * np.pi * frequency * t)
    return float(np.angle(np.sum(lead * phasor) * np.conj(np.sum(lag * phasor)))) / (2 * np.pi * frequency)


# --- WAV -----------------------------------------------------------------------------------------------------


def test_wav_pcm16_maps_full_scale_exactly_with_one_column_per_channel(tmp_path):
    codes = np.array([[0, 32767], [1, -32768], [-1, 16384], [-16384, 2]])
    _write_pcm(tmp_path / "a.wav", codes, width=2, rate=48000)
    buffer = load(tmp_path / "a.wav")
    assert buffer.rate_hz == 48000
    np.testing.assert_array_equal(buffer.inputs, codes / 32768.0)
    assert buffer.inputs.dtype == np.float64 and buffer.n_inputs == 2


def test_wav_pcm24_maps_exactly(tmp_path):
    codes = np.array([0, 1, -1, 2**23 - 1, -(2**23), 4194304, -12345])
    _write_pcm(tmp_path / "a.wav", codes, width=3)
    np.testing.assert_array_equal(load(tmp_path / "a.wav").inputs[:, 0], codes / 2.0**23)


def test_wav_pcm32_maps_exactly(tmp_path):
    codes = np.array([0, 1, -1, 2**31 - 1, -(2**31), 2**30])
    _write_pcm(tmp_path / "a.wav", codes, width=4)
    np.testing.assert_array_equal(load(tmp_path / "a.wav").inputs[:, 0], codes / 2.0**31)


def test_wav_pcm8_is_unsigned_around_128(tmp_path):
    codes = np.array([0, 128, 255, 64, 192])
    _write_pcm(tmp_path / "a.wav", codes, width=1)
    np.testing.assert_array_equal(load(tmp_path / "a.wav").inputs[:, 0], (codes - 128) / 128.0)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_float_wav_is_taken_as_it_is_and_explicit_rate_wins(tmp_path, dtype):
    data = np.array([[0.0, -1.0], [0.25, 0.5], [-0.75, 1.0]], dtype=dtype)
    wavfile.write(tmp_path / "f.wav", 2000, data)
    buffer = load(tmp_path / "f.wav")
    np.testing.assert_array_equal(buffer.inputs, data.astype(np.float64))
    assert buffer.rate_hz == 2000
    assert load(tmp_path / "f.wav", rate_hz=1999.5).rate_hz == 1999.5


def test_corrupt_wav_is_refused_naming_the_file(tmp_path):
    (tmp_path / "bad.wav").write_bytes(b"RIFF\x00\x00garbage")
    with pytest.raises(SignalError, match=r"bad\.wav: not a readable WAV file"):
        load(tmp_path / "bad.wav")


# --- CSV -----------------------------------------------------------------------------------------------------


def test_csv_without_header(tmp_path):
    (tmp_path / "a.csv").write_text("1, 2\n-0.5,3e-1\n\n4,5\n")
    buffer = load(tmp_path / "a.csv")
    np.testing.assert_array_equal(buffer.inputs, [[1, 2], [-0.5, 0.3], [4, 5]])
    assert buffer.rate_hz is None


def test_csv_header_row_is_skipped_and_single_column_works(tmp_path):
    (tmp_path / "a.csv").write_text("left,right\n0.1,0.2\n0.3,0.4\n")
    buffer = load(tmp_path / "a.csv", rate_hz=75)
    np.testing.assert_array_equal(buffer.inputs, [[0.1, 0.2], [0.3, 0.4]])
    assert buffer.rate_hz == 75 and "left, right" in buffer.description
    (tmp_path / "b.csv").write_text("x\n1\n2\n3\n")
    assert load(tmp_path / "b.csv").inputs.shape == (3, 1)


def test_csv_non_numeric_cell_names_line_and_column(tmp_path):
    (tmp_path / "a.csv").write_text("t,x\n0,1\n1,oops\n")
    with pytest.raises(SignalError, match=r"a\.csv: line 3, column 2: 'oops' is not a number"):
        load(tmp_path / "a.csv")


def test_csv_ragged_rows_and_empty_files_are_refused(tmp_path):
    (tmp_path / "r.csv").write_text("1,2\n3\n")
    with pytest.raises(SignalError, match=r"line 2 has 1 values but line 1 has 2"):
        load(tmp_path / "r.csv")
    (tmp_path / "e.csv").write_text("name,other\n")
    with pytest.raises(SignalError, match=r"e\.csv: holds no samples"):
        load(tmp_path / "e.csv")


def test_csv_nan_is_refused_naming_the_file(tmp_path):
    (tmp_path / "n.csv").write_text("1\nnan\n")
    with pytest.raises(SignalError, match=r"n\.csv: .*non-finite.*sample 1, column 0"):
        load(tmp_path / "n.csv")


# --- NPY -----------------------------------------------------------------------------------------------------


def test_npy_1d_and_2d(tmp_path):
    np.save(tmp_path / "a.npy", np.arange(5, dtype=np.int16))
    np.save(tmp_path / "b.npy", np.arange(6.0).reshape(3, 2))
    a, b = load(tmp_path / "a.npy"), load(tmp_path / "b.npy", rate_hz=10)
    np.testing.assert_array_equal(a.inputs, np.arange(5.0)[:, None])
    assert a.rate_hz is None and b.rate_hz == 10
    np.testing.assert_array_equal(b.inputs, np.arange(6.0).reshape(3, 2))


def test_npy_refuses_pickles_non_numbers_bad_shapes_and_empty(tmp_path):
    np.save(tmp_path / "o.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(SignalError, match=r"o\.npy: not a readable \.npy array"):
        load(tmp_path / "o.npy")
    np.save(tmp_path / "s.npy", np.array(["a", "b"]))
    with pytest.raises(SignalError, match=r"s\.npy: inputs hold <U1 values, not real numbers"):
        load(tmp_path / "s.npy")
    np.save(tmp_path / "c.npy", np.zeros((2, 2, 2)))
    with pytest.raises(SignalError, match=r"shape \(2, 2, 2\)"):
        load(tmp_path / "c.npy")
    np.save(tmp_path / "e.npy", np.zeros(0))
    with pytest.raises(SignalError, match=r"e\.npy: inputs are empty"):
        load(tmp_path / "e.npy")


def test_nan_in_npy_names_the_file(tmp_path):
    np.save(tmp_path / "n.npy", np.array([0.0, np.inf]))
    with pytest.raises(SignalError, match=r"n\.npy: inputs contain 1 non-finite"):
        load(tmp_path / "n.npy")


def test_n_inputs_splits_columns_into_inputs_and_targets(tmp_path):
    np.save(tmp_path / "a.npy", np.arange(12.0).reshape(4, 3))
    buffer = load(tmp_path / "a.npy", n_inputs=1)
    np.testing.assert_array_equal(buffer.inputs[:, 0], [0, 3, 6, 9])
    np.testing.assert_array_equal(buffer.targets, np.arange(12.0).reshape(4, 3)[:, 1:])
    assert load(tmp_path / "a.npy", n_inputs=3).targets is None
    with pytest.raises(SignalError, match=r"has 3 column\(s\) but n_inputs=4"):
        load(tmp_path / "a.npy", n_inputs=4)
    with pytest.raises(SignalError, match=r"n_inputs must be a positive integer"):
        load(tmp_path / "a.npy", n_inputs=0)


# --- HDF5 ----------------------------------------------------------------------------------------------------


def test_h5_inputs_targets_labels_and_attributes(tmp_path):
    with h5py.File(tmp_path / "a.h5", "w") as file:
        file.attrs["rate_hz"] = 2000.0
        file.attrs["description"] = "root text"
        data = file.create_dataset("inputs", data=np.ones((3, 2)))
        data.attrs["description"] = "dataset text"
        file.create_dataset("targets", data=[-1.0, 1.0, -1.0])
        file.create_dataset("labels/side", data=np.array([1, -1, 0], dtype=np.int8))
    buffer = load(tmp_path / "a.h5")
    assert buffer.rate_hz == 2000.0 and buffer.description == "dataset text"
    np.testing.assert_array_equal(buffer.targets[:, 0], [-1, 1, -1])
    np.testing.assert_array_equal(buffer.labels["side"], [1, -1, 0])
    assert load(tmp_path / "a.h5", rate_hz=48000).rate_hz == 48000


def test_h5_dataset_choice_sole_dataset_and_no_usable_dataset(tmp_path):
    with h5py.File(tmp_path / "one.hdf5", "w") as file:
        file.create_dataset("recording/mic", data=np.arange(4.0)).attrs["rate_hz"] = 48000
    buffer = load(tmp_path / "one.hdf5")
    np.testing.assert_array_equal(buffer.inputs[:, 0], np.arange(4.0))
    assert buffer.rate_hz == 48000
    with h5py.File(tmp_path / "two.h5", "w") as file:
        file.create_dataset("a", data=np.zeros(3))
        file.create_dataset("b", data=np.ones(3))
    np.testing.assert_array_equal(load(tmp_path / "two.h5", dataset="b").inputs[:, 0], 1.0)
    with pytest.raises(SignalError, match=r"two\.h5: has no dataset 'inputs' and 2 datasets .*'a', 'b'.*dataset="):
        load(tmp_path / "two.h5")
    with pytest.raises(SignalError, match=r"has no dataset 'c'; datasets found: 'a', 'b'"):
        load(tmp_path / "two.h5", dataset="c")
    with h5py.File(tmp_path / "empty.h5", "w"):
        pass
    with pytest.raises(SignalError, match=r"empty\.h5: has no dataset 'inputs' and 0 datasets .*none"):
        load(tmp_path / "empty.h5")


def test_corrupt_h5_and_dataset_on_other_formats_are_refused(tmp_path):
    (tmp_path / "bad.h5").write_bytes(b"not hdf5 at all")
    with pytest.raises(SignalError, match=r"bad\.h5: not a readable HDF5 file"):
        load(tmp_path / "bad.h5")
    np.save(tmp_path / "a.npy", np.zeros(3))
    with pytest.raises(SignalError, match=r"dataset='x' applies to \.h5/\.hdf5 files only"):
        load(tmp_path / "a.npy", dataset="x")


def test_missing_file_and_unknown_suffix(tmp_path):
    with pytest.raises(SignalError, match=r"nothere\.wav: no such file"):
        load(tmp_path / "nothere.wav")
    (tmp_path / "a.txt").write_text("1\n")
    with pytest.raises(SignalError, match=r"unknown file type '\.txt'; supported are \.npy, \.csv, \.wav, \.h5"):
        load(tmp_path / "a.txt")


# --- save / load round trips ---------------------------------------------------------------------------------


def test_round_trips_are_lossless_where_the_format_allows(tmp_path):
    rng = np.random.default_rng(0)
    inputs = rng.uniform(-1, 1, (50, 2))
    buffer = SignalBuffer(
        inputs,
        targets=rng.uniform(-1, 1, (50, 1)),
        rate_hz=48000,
        description="round trip",
        labels={"touch": rng.random(50) > 0.5, "frequency_hz": rng.uniform(0, 1e3, 50)},
    )
    for suffix in (".npy", ".csv"):
        save(buffer, tmp_path / f"a{suffix}")
        back = load(tmp_path / f"a{suffix}")
        np.testing.assert_array_equal(back.inputs, inputs)
        assert back.targets is None
    save(buffer, tmp_path / "a.h5")
    back = load(tmp_path / "a.h5")
    np.testing.assert_array_equal(back.inputs, inputs)
    np.testing.assert_array_equal(back.targets, buffer.targets)
    assert back.rate_hz == 48000 and back.description == "round trip"
    assert back.labels["touch"].dtype == bool
    for name in buffer.labels:
        np.testing.assert_array_equal(back.labels[name], buffer.labels[name])
    save(buffer, tmp_path / "a.wav")
    back = load(tmp_path / "a.wav")
    assert back.rate_hz == 48000
    np.testing.assert_array_equal(back.inputs, inputs.astype(np.float32).astype(np.float64))


def test_save_errors(tmp_path):
    buffer = SignalBuffer(np.zeros(4))
    with pytest.raises(SignalError, match=r"WAV file needs a sample rate"):
        save(buffer, tmp_path / "a.wav")
    with pytest.raises(SignalError, match=r"whole number of Hz but the buffer's rate is 1000\.5"):
        save(SignalBuffer(np.zeros(4), rate_hz=1000.5), tmp_path / "a.wav")
    with pytest.raises(SignalError, match=r"the directory .*missing does not exist"):
        save(buffer, tmp_path / "missing" / "a.npy")
    with pytest.raises(SignalError, match=r"unknown file type '\.mat'"):
        save(buffer, tmp_path / "a.mat")


def test_a_save_that_is_interrupted_leaves_the_old_file_as_it_was(tmp_path, monkeypatch):
    path = tmp_path / "a.h5"
    save(SignalBuffer(np.arange(4.0)), path)

    def half_written(buffer, target):
        target.write_bytes(b"HDF")  # the start of a file, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(datareader.io, "_write_h5", half_written)
    with pytest.raises(KeyboardInterrupt):
        save(SignalBuffer(np.ones(8)), path)
    np.testing.assert_array_equal(load(path).inputs[:, 0], np.arange(4.0))
    assert [p.name for p in tmp_path.iterdir()] == ["a.h5"]


# --- transforms ----------------------------------------------------------------------------------------------


def test_map_to_unit_uses_each_columns_range_and_maps_constants_to_zero():
    buffer = SignalBuffer(
        np.array([[0.0, 5.0, 7.0], [10.0, 15.0, 7.0], [5.0, 10.0, 7.0]]),
        targets=[1.0, 2.0, 3.0],
        labels={"k": np.arange(3)},
    )
    mapped = map_to_unit(buffer)
    np.testing.assert_array_equal(mapped.inputs, [[-1, -1, 0], [1, 1, 0], [0, 0, 0]])
    np.testing.assert_array_equal(mapped.targets[:, 0], [1, 2, 3])
    np.testing.assert_array_equal(mapped.labels["k"], [0, 1, 2])
    np.testing.assert_array_equal(buffer.inputs[:, 0], [0, 10, 5])  # the argument is untouched


def test_map_to_unit_with_a_given_range_saturates_outside_it():
    buffer = SignalBuffer(np.array([0.0, 64.0, 128.0, 200.0]))
    np.testing.assert_array_equal(map_to_unit(buffer, 0, 128).inputs[:, 0], [-1, 0, 1, 1])
    assert map_to_unit(buffer, 0, 128, clip=False).inputs[3, 0] == pytest.approx(2.125)
    with pytest.raises(SignalError, match=r"lo < hi"):
        map_to_unit(buffer, 1.0, 1.0)


def test_resample_48k_to_2k_keeps_a_100hz_tone():
    source = synth.tone(100.0, 0.48, 48000)
    out = resample(source, 2000)
    assert out.rate_hz == 2000 and len(out) == len(source) * 2000 // 48000 == 960
    assert _peak_hz(out.inputs[:, 0], 2000) == pytest.approx(100.0, abs=2000 / 960)
    t = np.arange(960) / 2000
    np.testing.assert_allclose(out.inputs[100:-100, 0], np.sin(2 * np.pi * 100 * t[100:-100]), atol=2e-3)
    np.testing.assert_array_equal(out.labels["frequency_hz"], 100.0)


def test_resample_takes_targets_and_labels_by_nearest_sample():
    index = np.arange(480.0)
    buffer = SignalBuffer(np.zeros(480), targets=index, rate_hz=48000, labels={"i": index.astype(int)})
    down = resample(buffer, 2000)
    np.testing.assert_array_equal(down.targets[:, 0], 24 * np.arange(20))
    np.testing.assert_array_equal(down.labels["i"], 24 * np.arange(20))
    up = resample(SignalBuffer(np.zeros(3), targets=[0.0, 1.0, 2.0], rate_hz=1000), 4000)
    np.testing.assert_array_equal(up.targets[:, 0], [0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2])


def test_resample_refuses_unknown_and_bad_rates():
    with pytest.raises(SignalError, match=r"unknown sample rate"):
        resample(SignalBuffer(np.zeros(10)), 2000)
    for bad in (0, -5, float("nan")):
        with pytest.raises(SignalError, match=r"positive number of Hz"):
            resample(SignalBuffer(np.zeros(10), rate_hz=48000), bad)


def test_quantize_to_the_mboards_7_bits():
    buffer = SignalBuffer(np.linspace(-1.2, 1.2, 5001))
    q = quantize(buffer).inputs[:, 0]
    levels = np.unique(q)
    assert len(levels) == 128 and levels[0] == -1 and levels[-1] == 1
    np.testing.assert_allclose(np.diff(levels), 2 / 127)
    inside = np.abs(buffer.inputs[:, 0]) <= 1
    assert np.max(np.abs(q[inside] - buffer.inputs[inside, 0])) <= 1 / 127 + 1e-12
    np.testing.assert_array_equal(quantize(SignalBuffer(q)).inputs[:, 0], q)
    assert len(np.unique(quantize(buffer, bits=2).inputs)) == 4
    with pytest.raises(SignalError, match=r"bits must be an integer from 1 to 32"):
        quantize(buffer, bits=0)


def test_concatenate_joins_samples_and_common_labels():
    a = synth.tone(100, 0.01, 1000)
    b = synth.tone(200, 0.02, 1000)
    joined = concatenate([a, b])
    assert len(joined) == 30 and joined.rate_hz == 1000
    np.testing.assert_array_equal(joined.labels["frequency_hz"], [100.0] * 10 + [200.0] * 20)
    c = SignalBuffer(np.zeros(5), rate_hz=1000, labels={"other": np.zeros(5)})
    assert set(concatenate([a, c]).labels) == set()
    with pytest.raises(SignalError, match=r"buffer 1 is sampled at 2000\.0 Hz but buffer 0 at 1000\.0 Hz"):
        concatenate([a, synth.tone(100, 0.01, 2000)])
    with pytest.raises(SignalError, match=r"at least one buffer"):
        concatenate([])


def test_mix_weights_inputs_and_merges_labels():
    low = synth.tone(100, 0.1, 48000)
    high = synth.tone(1000, 0.1, 48000)
    touch = synth.whisker_bursts(0.1, seed=3)
    mixed = mix(low, high, touch, gains=[0.5, 0.25, 0.25])
    np.testing.assert_allclose(mixed.inputs, 0.5 * low.inputs + 0.25 * high.inputs + 0.25 * touch.inputs)
    assert set(mixed.labels) == {"frequency_hz_0", "frequency_hz_1", "touch"}
    np.testing.assert_array_equal(mixed.labels["frequency_hz_1"], 1000.0)
    with pytest.raises(SignalError, match=r"buffer 1 has 4800 samples but buffer 0 has 9600"):
        mix(synth.tone(100, 0.2, 48000), high)
    with pytest.raises(SignalError, match=r"2 buffers but 1 gains"):
        mix(low, high, gains=[1.0])
    with_t = SignalBuffer(low.inputs, targets=np.ones(len(low)), rate_hz=48000)
    with pytest.raises(SignalError, match=r"2 buffers carry targets"):
        mix(with_t, with_t)
    np.testing.assert_array_equal(mix(with_t, high).targets, 1.0)


# --- synthetic signals ---------------------------------------------------------------------------------------


SEEDED = {
    "vary_amplitude": lambda seed: synth.vary_amplitude(synth.tone(100, 0.3, 48000), seed=seed),
    "white_noise": lambda seed: synth.white_noise(0.1, 2000, seed=seed),
    "motor_noise": lambda seed: synth.motor_noise(0.5, 2000, seed=seed),
    "whisker_bursts": lambda seed: synth.whisker_bursts(0.5, seed=seed),
}


@pytest.mark.parametrize("name", sorted(SEEDED))
def test_random_generators_are_reproducible_by_seed(name):
    make = SEEDED[name]
    a, b, c = make(7), make(7), make(8)
    np.testing.assert_array_equal(a.inputs, b.inputs)
    assert not np.array_equal(a.inputs, c.inputs)
    assert np.all(np.abs(a.inputs) <= 1) and a.rate_hz and a.description and a.labels
    with pytest.raises(SignalError, match=r"seed must be an integer"):
        make(None)


def test_tone_sine_square_and_triangle():
    rate = 8000  # 40 samples a period: the peaks fall on samples
    sine = synth.tone(200, 1.0, rate, amplitude=0.8)
    square = synth.tone(200, 1.0, rate, amplitude=0.8, waveform="square")
    triangle = synth.tone(200, 1.0, rate, amplitude=0.8, waveform="triangle")
    for buffer in (sine, square, triangle):
        assert _peak_hz(buffer.inputs[:, 0], rate) == 200
        assert np.max(np.abs(buffer.inputs)) == pytest.approx(0.8)
    np.testing.assert_array_equal(np.unique(square.inputs), [-0.8, 0.8])
    # all three in phase: same sign as the sine, the triangle peaks where the sine does, linear in between
    x_sine, x_square, x_tri = sine.inputs[:40, 0], square.inputs[:40, 0], triangle.inputs[:40, 0]
    nonzero = np.abs(x_sine) > 1e-9
    assert np.all(np.sign(x_square[nonzero]) == np.sign(x_sine[nonzero]))
    assert np.all(np.sign(x_tri[nonzero]) == np.sign(x_sine[nonzero]))
    assert x_tri[10] == pytest.approx(0.8) and x_tri[30] == pytest.approx(-0.8)
    np.testing.assert_allclose(np.diff(x_tri[:11]), 0.08)
    np.testing.assert_array_equal(sine.labels["frequency_hz"], 200.0)
    t = np.arange(400) / rate
    np.testing.assert_allclose(synth.tone(50, 0.05, rate, phase=0.5).inputs[:, 0], np.sin(2 * np.pi * 50 * t + 0.5))
    # a 50 Hz square at 48 kHz: odd harmonics at 1/3, 1/5 of the fundamental (Fig. 6.10b)
    spectrum = np.abs(np.fft.rfft(synth.tone(50, 1.0, 48000, waveform="square").inputs[:, 0]))
    assert spectrum[150] / spectrum[50] == pytest.approx(1 / 3, rel=0.01)
    assert spectrum[100] / spectrum[50] < 1e-6
    with pytest.raises(SignalError, match=r"unknown waveform 'saw'"):
        synth.tone(50, 0.1, 1000, waveform="saw")
    with pytest.raises(SignalError, match=r"Nyquist frequency 500 Hz"):
        synth.tone(600, 0.1, 1000)
    with pytest.raises(SignalError, match=r"amplitude must lie in \[0, 1\]"):
        synth.tone(50, 0.1, 1000, amplitude=1.5)


def test_mixture_is_bounded_and_holds_its_components():
    buffer = synth.mixture([100, 1000], [1.0, 1.0], 0.5, 48000)
    assert np.max(np.abs(buffer.inputs)) <= 1.0
    np.testing.assert_allclose(buffer.labels["components"].sum(axis=1), buffer.inputs[:, 0])
    spectrum = np.abs(np.fft.rfft(buffer.inputs[:, 0]))
    assert set(np.argsort(spectrum)[-2:] * 2) == {100, 1000}  # 0.5 s: bin k is 2k Hz
    quiet = synth.mixture([100], [0.3], 0.1, 48000)
    assert np.max(np.abs(quiet.inputs)) == pytest.approx(0.3, rel=1e-3)


def test_alternating_segments_have_their_frequencies_and_continuous_phase():
    buffer = synth.alternating((100, 1000), segment_s=0.05, duration_s=0.4, rate_hz=48000)
    x, freq = buffer.inputs[:, 0], buffer.labels["frequency_hz"]
    segment = 2400
    for k in range(8):
        part = slice(k * segment, (k + 1) * segment)
        assert np.all(freq[part] == (100, 1000)[k % 2])
        assert _peak_hz(x[part], 48000) == pytest.approx((100, 1000)[k % 2], abs=20)
    # no jump at the boundaries: a step never exceeds what 1000 Hz allows
    assert np.max(np.abs(np.diff(x))) <= 2 * np.pi * 1000 / 48000 + 1e-9


def test_sweep_chirp_runs_from_start_to_stop():
    buffer = synth.sweep(100, 1000, duration_s=1.0, rate_hz=48000)
    x, label = buffer.inputs[:, 0], buffer.labels["frequency_hz"]
    instantaneous = np.diff(np.unwrap(np.angle(hilbert(x)))) * 48000 / (2 * np.pi)
    for part in (slice(2400, 4800), slice(43200, 45600)):
        assert np.median(instantaneous[part]) == pytest.approx(np.median(label[part]), rel=0.02)
    assert label[0] == 100 and label[-1] == pytest.approx(1000, abs=0.1)


def test_stepped_sweep_holds_each_frequency():
    buffer = synth.sweep(100, 1000, duration_s=1.0, rate_hz=8000, steps=4)
    label = buffer.labels["frequency_hz"]
    np.testing.assert_array_equal(np.unique(label), [100, 400, 700, 1000])
    for k, f in enumerate((100, 400, 700, 1000)):
        assert _peak_hz(buffer.inputs[k * 2000 : (k + 1) * 2000, 0], 8000) == pytest.approx(f, abs=4)
    assert np.max(np.abs(np.diff(buffer.inputs[:, 0]))) <= 2 * np.pi * 1000 / 8000 + 1e-9


def test_vary_amplitude_is_a_smooth_piecewise_constant_envelope():
    source = synth.tone(100, 0.5, 48000)
    varied = synth.vary_amplitude(source, seed=1, low=0.2, high=1.0, segment_s=0.05, transition_s=0.005)
    envelope = varied.labels["amplitude"]
    np.testing.assert_allclose(varied.inputs[:, 0], source.inputs[:, 0] * envelope)
    assert envelope.min() >= 0.2 and envelope.max() <= 1.0
    middle = envelope[1200 : 2400 - 240]  # inside the first segment's plateau
    assert np.all(middle == middle[0])
    assert len(np.unique(np.round(envelope[::2400], 12))) >= 8  # ten segments, new level each
    assert np.max(np.abs(np.diff(envelope))) < 0.8 * np.pi / 240  # raised-cosine ramp over 240 samples
    assert varied.labels["frequency_hz"][0] == 100


def test_white_noise_channels_are_independent_and_bounded():
    noise = synth.white_noise(1.0, 2000, seed=0, amplitude=0.4, channels=2)
    assert noise.inputs.shape == (2000, 2) and np.max(np.abs(noise.inputs)) <= 0.4
    assert abs(np.corrcoef(noise.inputs.T)[0, 1]) < 0.1
    assert np.std(noise.inputs) == pytest.approx(0.4 / np.sqrt(3), rel=0.05)


def test_motor_noise_is_high_frequency_and_pulses_twice_per_gait_cycle():
    noise = synth.motor_noise(5.0, 2000, seed=2, gait_hz=0.8, amplitude=0.3, low_cut_hz=500)
    x, envelope = noise.inputs[:, 0], noise.labels["envelope"]
    assert np.all(np.abs(x) <= envelope + 1e-12) and envelope.max() <= 0.3
    f, power = welch(x, fs=2000, nperseg=256)
    assert power[f < 300].sum() < 0.02 * power.sum()
    assert _peak_hz(envelope, 2000) == pytest.approx(1.6, abs=0.2)
    loud, quiet = envelope > 0.25, envelope < 0.1
    assert np.mean(x[loud] ** 2) > 5 * np.mean(x[quiet] ** 2)
    with pytest.raises(SignalError, match=r"low_cut_hz must lie between 0 and the Nyquist frequency 1000 Hz"):
        synth.motor_noise(1.0, 2000, seed=0, low_cut_hz=1200)


def test_whisker_bursts_ring_near_1400_and_5200_hz_while_touching():
    buffer = synth.whisker_bursts(2.0, seed=0, touches_per_s=2.0, touch_s=(0.02, 0.08))
    x, touch = buffer.inputs[:, 0], buffer.labels["touch"]
    assert np.max(np.abs(x)) == pytest.approx(1.0)
    f, power = welch(x, fs=48000, nperseg=1024)
    for low, high, resonance in ((500, 3000, 1400), (3000, 10000, 5200)):
        band = (f > low) & (f < high)
        assert f[band][np.argmax(power[band])] == pytest.approx(resonance, rel=0.05)
    assert np.sum(x[~touch] ** 2) < 0.01 * np.sum(x[touch] ** 2)
    edges = np.flatnonzero(np.diff(touch.astype(int)))
    lengths = (edges[1::2] - edges[::2]) / 48000
    assert len(lengths) >= 2 and np.all((lengths >= 0.02 - 1e-4) & (lengths <= 0.08 + 1e-4))
    assert touch.dtype == bool and 0.02 < touch.mean() < 0.3


def test_stereo_delay_lead_and_levels_follow_the_schedule():
    rate, f = 2000, 200
    buffer = synth.stereo(
        f, rate, segment_s=0.05, sides=(1, -1, 0, 1), delays_s=(1.25e-3, 0.6e-3, 0.0, 0.3e-3), level_ratio=0.5
    )
    right, left = buffer.inputs[:, 0], buffer.inputs[:, 1]
    assert buffer.inputs.shape == (400, 2)
    t = np.arange(400) / rate
    for k, (side, delay) in enumerate(((1, 1.25e-3), (-1, 0.6e-3), (1, 0.3e-3))):
        seg = slice(*(((0, 100), (100, 200), (300, 400))[k]))
        lag_of_left = _lag_s(right[seg], left[seg], t[seg], f)
        assert lag_of_left == pytest.approx(side * delay, abs=1e-9)  # > 0: the right channel leads
        near, far = (right, left) if side > 0 else (left, right)
        phasor = np.exp(-2j * np.pi * f * t[seg])
        assert abs(np.sum(far[seg] * phasor)) / abs(np.sum(near[seg] * phasor)) == pytest.approx(0.5)
        assert np.all(buffer.labels["side"][seg] == side)
        assert np.all(buffer.labels["delay_s"][seg] == delay)
    np.testing.assert_array_equal(buffer.inputs[200:300], 0.0)
    assert np.all(buffer.labels["side"][200:300] == 0)
    # an exact fractional delay: 1.25 ms is 2.5 samples at 2 kHz
    np.testing.assert_allclose(left[:100], 0.5 * np.sin(2 * np.pi * f * (t[:100] - 1.25e-3)), atol=1e-12)


def test_stereo_like_fig_5_10b_and_refusing_overlong_delays():
    buffer = synth.stereo(sides=(1, -1, -1, 1), level_ratio=(0.8, 0.0, 0.8, 0.5))
    assert buffer.rate_hz == 2000 and len(buffer) == 300
    np.testing.assert_array_equal(buffer.labels["side"][::75], [1, -1, -1, 1])
    np.testing.assert_array_equal(buffer.inputs[75:150, 0], 0.0)  # only the left microphone hears it
    assert np.max(np.abs(buffer.inputs[75:150, 1])) > 0.9
    assert np.all(buffer.labels["delay_s"] == 1.25e-3)  # a quarter period of 200 Hz by default
    with pytest.raises(SignalError, match=r"level_ratio has 2 values but there are 4 segments"):
        synth.stereo(level_ratio=(0.5, 0.5))
    with pytest.raises(SignalError, match=r"delays_s must lie in \[0, 0\.00125\] s"):
        synth.stereo(delays_s=2e-3)
    with pytest.raises(SignalError, match=r"sides must be"):
        synth.stereo(sides=(2,))


def test_package_exports():
    assert datareader.synth is synth
    assert set(datareader.__all__) == {
        "SignalBuffer",
        "load",
        "save",
        "map_to_unit",
        "resample",
        "quantize",
        "concatenate",
        "mix",
        "synth",
    }


def test_a_truncated_wav_is_refused_naming_the_file(tmp_path):
    example = (Path(__file__).resolve().parent.parent / "examples" / "sine-100-1000hz-48k.wav").read_bytes()
    for size in (100, 44, 30):  # cut inside the data, right after the header, inside the header
        cut = tmp_path / f"cut{size}.wav"
        cut.write_bytes(example[:size])
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # scipy only warns about a short file; no warning may get out
            with pytest.raises(SignalError, match=rf"cut{size}\.wav: "):
                load(cut)


def test_h5_labels_and_targets_do_not_count_as_the_sole_inputs_dataset(tmp_path):
    with h5py.File(tmp_path / "a.h5", "w") as file:
        file.create_dataset("signal", data=np.arange(4.0))
        file.create_dataset("targets", data=np.zeros(4))
        file.create_dataset("labels/x", data=np.ones(4))
    buffer = load(tmp_path / "a.h5")
    np.testing.assert_array_equal(buffer.inputs[:, 0], np.arange(4.0))
    assert buffer.n_targets == 1 and list(buffer.labels) == ["x"]
