"""Slide-ready PNGs of the analyser's results (:mod:`hinton.analysis`): one function per kind.

Matplotlib is imported on first use with the Agg backend, so importing this module costs nothing
and no display is needed. Every figure has a title naming the network and the analysis, axes with
units (neuron outputs are dimensionless, in [−1, 1]) and a legend where there is more than one curve.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ens3.files import save_figure

_DPI = 130


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "font.size": 11,
            "axes.titlesize": 13,
            "axes.labelsize": 12,
            "legend.fontsize": 10,
            "axes.grid": True,
            "grid.alpha": 0.3,
        }
    )
    return plt


def _save(fig: Any, path: str | os.PathLike[str]) -> None:
    save_figure(fig, path, dpi=_DPI, bbox_inches="tight")


def _hz(value: float) -> str:
    return f"{value / 1000:g} kHz" if value >= 1000 else f"{value:g} Hz"


def plot_freq_response(r: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 5.2b/5.5b/5.9c: steady-state max/min band, the measured swing, threshold and cutoff."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5.2))
    f = r.frequencies
    ax.fill_between(f, r.min, r.max, color="C0", alpha=0.18, lw=0, label="steady-state range")
    ax.plot(f, r.max, color="C0", lw=1.6, label="max")
    ax.plot(f, r.min, color="C0", lw=1.0, ls=":", label="min")
    if r.measure != "max":
        ax.plot(
            f,
            r.values(),
            color="C1",
            lw=1.6,
            ls="--",
            label={"ptp": "peak-to-peak (max − min)", "amplitude": "amplitude (max − min)/2"}[r.measure],
        )
    ax.axhline(r.threshold, color="C3", lw=1, ls="-.", label=f"threshold {r.threshold:g} ({r.measure})")
    if r.cutoff_hz is not None:
        edge = " (end of range)" if r.cutoff_at_edge else ""
        ax.axvline(r.cutoff_hz, color="C3", lw=1.2)
        ax.annotate(
            f"cutoff ≈ {r.cutoff_hz:.0f} Hz{edge}",
            (r.cutoff_hz, r.threshold),
            xytext=(8, 10),
            textcoords="offset points",
            color="C3",
            fontsize=11,
        )
    ax.set_xlabel("input frequency [Hz]")
    ax.set_ylabel(f"steady-state output {r.neuron}")
    ax.set_xlim(f[0], f[-1])
    ax.set_title(
        f"{r.network} — frequency response of {r.neuron}\n"
        f"sine of amplitude {r.amplitude:g} at {_hz(r.rate_hz)}, steady state after {r.settle_s:.3g} s"
    )
    ax.legend(loc="best")
    _save(fig, path)


def plot_hysteresis(h: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 3.8/5.22: output against the swept input or bias, up (solid) and down (dashed) branches."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.6))
    u = h.values
    for k, loop in enumerate(h.loops):
        color = f"C{k % 10}"
        width = ", open loop" if loop.is_open else f", width {loop.width:.3g}" if loop.is_loop else ", no loop"
        name = loop.label if h.family else "output"
        ax.plot(u, loop.up, color=color, lw=1.8, label=f"{name}{width}")
        ax.plot(u, loop.down, color=color, lw=1.8, ls="--")
        if loop.is_loop and not loop.is_open:
            for s, o in ((loop.switch_up, loop.up), (loop.switch_down, loop.down)):
                i = int(np.clip(np.searchsorted(u, s), 1, len(u) - 1))
                ax.annotate(
                    "",
                    xy=(s, o[i] if o is loop.up else o[i - 1]),
                    xytext=(s, o[i - 1] if o is loop.up else o[i]),
                    arrowprops={"arrowstyle": "->", "color": color, "lw": 1.5},
                )
    ax.plot([], [], color="0.3", lw=1.5, label="sweep up")
    ax.plot([], [], color="0.3", lw=1.5, ls="--", label="sweep down")
    ax.set_xlabel(h.swept)
    ax.set_ylabel(f"output {h.neuron}")
    ax.set_title(
        f"{h.network} — hysteresis of {h.neuron}\n{h.swept} swept {u[0]:g} → {u[-1]:g} → {u[0]:g} "
        f"({len(u)} values, {h.hold} updates each)"
    )
    ax.legend(loc="best")
    _save(fig, path)


def plot_sweep(s: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 5.4: per signal, output min/max against the parameter, and output against input for chosen values."""
    plt = _pyplot()
    n = len(s.signals)
    has_loops = bool(s.loops)
    fig, axes = plt.subplots(2 if has_loops else 1, n, figsize=(5.2 * n + 1, 8.4 if has_loops else 4.6), squeeze=False)
    for k, name in enumerate(s.signals):
        ax = axes[0, k]
        ax.fill_between(s.values, s.min[k], s.max[k], color="C0", alpha=0.2, lw=0)
        ax.plot(s.values, s.max[k], color="C0", lw=1.6, label="max")
        ax.plot(s.values, s.min[k], color="C2", lw=1.6, label="min")
        ax.plot(s.values, s.mean[k], color="0.4", lw=1, ls=":", label="mean")
        ax.axhline(0, color="0.2", lw=0.6)
        ax.set_xlabel(s.parameter)
        ax.set_ylabel(f"steady-state output {s.neuron}")
        ax.set_title(name)
        ax.set_ylim(-1.08, 1.08)
        ax.legend(loc="best")
        if has_loops:
            ax = axes[1, k]
            shown = sorted(v for (sk, v) in s.loops if sk == k)
            for j, v in enumerate(shown):
                drive, out = s.loops[(k, v)]
                ax.plot(drive, out, color=f"C{j}", lw=1.2, label=f"{s.parameter} = {s.values[v]:g}")
            ax.set_xlabel("input")
            ax.set_ylabel(f"output {s.neuron}")
            ax.set_title(f"{name}: output against input")
            ax.set_xlim(-1.05, 1.05) if shown and max(np.abs(s.loops[(k, v)][0]).max() for v in shown) <= 1 else None
            ax.set_ylim(-1.08, 1.08)
            ax.legend(loc="best")
    fig.suptitle(
        f"{s.network} — response of {s.neuron} while {s.parameter} steps {s.values[0]:g} → {s.values[-1]:g}",
        fontsize=14,
    )
    fig.tight_layout()
    _save(fig, path)


_CLASS_COLORS = {"fixed point": "C0", "quasi-periodic": "C2", "chaotic": "C3", "not settled": "0.6"}


def plot_bifurcation(b: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 3.7-style bifurcation diagram: values visited on the attractor against the parameter; Lyapunov exponent."""
    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(9, 7), height_ratios=(3, 1.3))
    groups: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for v, orbit, cls in zip(b.values, b.orbit, b.classes):
        key = cls if cls in _CLASS_COLORS else "periodic (period ≥ 2)"
        groups.setdefault(key, []).append((np.full(len(orbit), v), orbit))
    for key, parts in groups.items():
        xs = np.concatenate([p[0] for p in parts])
        ys = np.concatenate([p[1] for p in parts])
        top.scatter(xs, ys, s=1.5, color=_CLASS_COLORS.get(key, "C1"), alpha=0.7, lw=0, label=key, rasterized=True)
    top.legend(loc="best", markerscale=6)
    top.set_ylabel(f"{b.neuron} on the attractor")
    top.set_title(f"{b.network} — bifurcation diagram of {b.neuron} against {b.parameter}")
    lam = np.where(np.isfinite(b.lyapunov), b.lyapunov, np.nan)
    bottom.plot(b.values, lam, color="C4", lw=1.4)
    bottom.axhline(0, color="0.2", lw=0.8)
    bottom.set_ylabel("largest Lyapunov\nexponent [1/step]")
    bottom.set_xlabel(b.parameter)
    fig.tight_layout()
    _save(fig, path)


def plot_phase(ph: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 5.26: both signals against time, and the phase portrait."""
    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5.2), width_ratios=(1.5, 1))
    n = len(ph.x)
    if ph.rotation:
        n = min(n, int(6 / abs(ph.rotation)) + 1)  # about six cycles
    else:
        n = min(n, 300)
    t = np.arange(n) / ph.rate_hz if ph.rate_hz else np.arange(n)
    left.plot(t, ph.x[:n], color="C0", ls="--", lw=1.4, label=ph.x_label)
    left.plot(t, ph.y[:n], color="C1", lw=1.4, label=ph.y_label)
    left.set_xlabel("time after the transient [s]" if ph.rate_hz else "step after the transient")
    left.set_ylabel("output")
    left.set_title("signals")
    if max(np.abs(ph.x).max(), np.abs(ph.y).max()) <= 1:
        left.set_ylim(-1.08, 1.4)
    left.legend(loc="upper right", ncol=2)
    right.plot(ph.x, ph.y, ".", color="C2", ms=2)
    right.set_xlabel(f"output {ph.x_label}")
    right.set_ylabel(f"output {ph.y_label}")
    right.set_aspect("equal", adjustable="datalim")
    freq = ph.summary()["frequency_hz"]
    right.set_title(f"phase portrait: {ph.orbit_class}" + (f", {freq:.3g} Hz" if freq else ""))
    fig.suptitle(f"{ph.network} — phase portrait of {ph.y_label} against {ph.x_label}", fontsize=14)
    fig.tight_layout()
    _save(fig, path)


def plot_spectrum(sp: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 5.27: the signal (a few periods) and its amplitude spectrum with the dominant peak marked."""
    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7))
    n = len(sp.signal)
    if sp.dominant_hz:
        n = min(n, int(8 * sp.rate_hz / sp.dominant_hz) + 1)
    t = np.arange(n) / sp.rate_hz
    top.plot(t, sp.signal[:n], color="C0", lw=1.3)
    top.set_xlabel("time after the transient [s]")
    top.set_ylabel(f"output {sp.neuron}")
    top.set_title(f"{sp.network} — {sp.neuron} at {_hz(sp.rate_hz)}")
    bottom.plot(sp.frequencies, sp.amplitudes, color="C1", lw=1.3)
    if sp.dominant_hz:
        bottom.plot(
            [sp.dominant_hz],
            [sp.amplitudes.max() * 1.04],
            "v",
            color="C3",
            ms=9,
            label=f"dominant {sp.dominant_hz:.3g} Hz, amplitude {sp.dominant_amplitude:.3g}",
        )
        bottom.set_xlim(0, min(sp.rate_hz / 2, 8 * sp.dominant_hz))
        bottom.legend(loc="upper right")
    bottom.set_xlabel("frequency [Hz]")
    bottom.set_ylabel("amplitude")
    bottom.set_title(
        f"amplitude spectrum (Hann window, {len(sp.signal)} samples, resolution {sp.rate_hz / len(sp.signal):.3g} Hz)"
    )
    fig.tight_layout()
    _save(fig, path)


_ROLE_COLORS = {"input": "C0", "hidden": "C2", "output": "C3"}


def plot_traces(tr: Any, path: str | os.PathLike[str]) -> None:
    """Fig. 5.7/5.18: every neuron's signal, stacked, sharing the time axis."""
    plt = _pyplot()
    T, n = tr.signals.shape
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(10, 1.5 + 1.6 * n), squeeze=False)
    t = np.arange(T) / tr.rate_hz if tr.rate_hz else np.arange(T)
    for k, ax in enumerate(axes[:, 0]):
        s = tr.signals[:, k]
        ax.plot(t, s, lw=0.8, color=_ROLE_COLORS.get(tr.roles[k], "C1"))
        ax.set_ylabel(f"{tr.labels[k]}\n({tr.roles[k]})", rotation=0, ha="right", va="center")
        if np.abs(s).max() <= 1.0:
            ax.set_ylim(-1.1, 1.1)
    axes[-1, 0].set_xlabel("time [s]" if tr.rate_hz else "step")
    axes[0, 0].set_title(f"{tr.network} — every neuron" + (f" over {tr.description}" if tr.description else ""))
    fig.tight_layout()
    _save(fig, path)


PLOTTERS = {
    "freq-response": plot_freq_response,
    "hysteresis": plot_hysteresis,
    "sweep": plot_sweep,
    "bifurcation": plot_bifurcation,
    "phase": plot_phase,
    "spectrum": plot_spectrum,
    "traces": plot_traces,
}
