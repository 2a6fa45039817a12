"""Drawing neuron signals as the book's monitoring figures do: one panel per neuron, stacked."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from ens3.files import save_figure


def plot_signals(
    signals: np.ndarray,
    labels: Sequence[str],
    path: str | os.PathLike[str],
    *,
    rate_hz: float | None = None,
    title: str = "",
) -> None:
    """Write a PNG with one panel per column of ``signals`` (T, n), sharing the time axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    T, n = signals.shape
    time = np.arange(T) / rate_hz if rate_hz else np.arange(T)
    fig, axes = plt.subplots(max(n, 1), 1, sharex=True, figsize=(9, 1.2 + 1.3 * n), squeeze=False)
    for k, ax in enumerate(axes[:, 0]):
        if k < n:
            ax.plot(time, signals[:, k], lw=0.8, color="C0")
            ax.set_ylabel(labels[k], rotation=0, ha="right", va="center")
            ax.set_ylim(-1.1, 1.1) if np.abs(signals[:, k]).max() <= 1.0 else None
            ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]" if rate_hz else "step")
    if title:
        axes[0, 0].set_title(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
