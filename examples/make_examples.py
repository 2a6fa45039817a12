"""Regenerate the example signals shipped in this folder (tests check they match)."""

from __future__ import annotations

from pathlib import Path

from datareader import SignalBuffer, save, synth

HERE = Path(__file__).resolve().parent


def sine_100_1000hz() -> SignalBuffer:
    """Fig. 5.1a: a noise-free unit sine alternating between 100 Hz and 1000 Hz every 50 ms, at 48 kHz."""
    return synth.alternating((100.0, 1000.0), segment_s=0.05, duration_s=0.4, rate_hz=48000.0)


EXAMPLES = {"sine-100-1000hz-48k.wav": sine_100_1000hz}

if __name__ == "__main__":
    for name, make in EXAMPLES.items():
        save(make(), HERE / name)
        print(HERE / name)
