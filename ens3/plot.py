"""Drawing a run's history: fitness (best, mean, median) and the best network's size per generation."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from ens3.files import save_figure


def plot_history(history: Mapping[str, np.ndarray], path: str | os.PathLike[str], *, title: str = "") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    generations = np.arange(1, len(history["best_system"]) + 1)
    fig, (fit, size) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), height_ratios=(2, 1))
    fit.plot(generations, history["best_system"], label="best (system)", color="C0")
    fit.plot(generations, history["best_raw"], label="best (raw)", color="C0", ls=":")
    fit.plot(generations, history["mean_system"], label="mean", color="C1")
    fit.plot(generations, history["median_system"], label="median", color="C2", lw=0.8)
    fit.set_ylabel("fitness")
    fit.legend(loc="lower right")
    fit.grid(alpha=0.3)
    size.step(generations, history["best_hidden"], where="mid", label="hidden neurons")
    size.step(generations, history["best_synapses"], where="mid", label="synapses")
    size.set_ylabel("best network")
    size.set_xlabel("generation")
    size.legend(loc="upper left")
    size.grid(alpha=0.3)
    if title:
        fit.set_title(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
