"""Draw every synthetic stand-in signal of datareader.synth for docs/signals.md (python docs/make_signal_plots.py)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from datareader import SignalBuffer, synth

HERE = Path(__file__).resolve().parent / "signals"


def examples() -> dict[str, tuple[SignalBuffer, str]]:
    return {
        "mixture": (synth.mixture([100.0, 1000.0], [1.0, 0.5], 0.02, 48000.0), "sine mixture"),
        "square": (synth.tone(200.0, 0.02, 48000.0, waveform="square"), ""),
        "triangle": (synth.tone(200.0, 0.02, 48000.0, waveform="triangle"), ""),
        "alternating": (
            synth.alternating((100.0, 1000.0), segment_s=0.02, duration_s=0.1, rate_hz=48000.0),
            "Fig. 5.1a",
        ),
        "sweep": (synth.sweep(100.0, 1000.0, duration_s=0.2, rate_hz=48000.0, steps=10), "Fig. 5.3a"),
        "vary-amplitude": (
            synth.vary_amplitude(
                synth.alternating((100.0, 1000.0), segment_s=0.02, duration_s=0.2, rate_hz=48000.0), seed=1
            ),
            "Fig. 5.1b",
        ),
        "motor-noise": (synth.motor_noise(2.5, 2000.0, seed=1), "§6.1.2"),
        "white-noise": (synth.white_noise(0.02, 48000.0, seed=1), ""),
        "whisker-bursts": (synth.whisker_bursts(0.3, seed=2, touches_per_s=6.0), "Fig. 5.15"),
        "stereo": (
            synth.stereo(200.0, 2000.0, segment_s=0.0375, sides=(1, -1, -1, 1), level_ratio=(0.8, 0.0, 0.8, 0.5)),
            "Fig. 4.6, 5.10b",
        ),
    }


def main() -> None:
    HERE.mkdir(exist_ok=True)
    for name, (buffer, figure) in examples().items():
        t = np.arange(len(buffer)) / buffer.rate_hz
        fig, ax = plt.subplots(figsize=(7, 2.2))
        labels = ("right", "left") if buffer.n_inputs == 2 else ("",)
        for column, label in zip(range(buffer.n_inputs), labels):
            ax.plot(t * 1e3, buffer.inputs[:, column], lw=0.8, label=label or None)
        if buffer.n_inputs == 2:
            ax.legend(loc="upper right", fontsize=8)
        ax.set_xlabel("time [ms]")
        ax.set_ylim(-1.1, 1.1)
        ax.set_title(f"{name}: {buffer.description}" + (f" ({figure})" if figure else ""), fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(HERE / f"{name}.png", dpi=90)
        plt.close(fig)
        print(HERE / f"{name}.png")


if __name__ == "__main__":
    main()
