"""Drawings of a network as the book draws them: inputs at the bottom, outputs at the top.

Excitatory synapses (w > 0) are red arrows, inhibitory ones (w < 0) blue lines ending in a dot; every
synapse carries its weight, every computing neuron its bias (and decay κ if any); self-connections
are loops; fixed neurons have a double rim and fixed synapses a thicker line. :func:`to_dot` gives
Graphviz text; :func:`draw` renders SVG or PNG with Graphviz's ``dot`` when it is installed and with
matplotlib otherwise (or when asked to, or, with a :class:`RendererWarning`, when ``dot`` fails).
"""

from __future__ import annotations

import itertools
import math
import os
import shutil
import subprocess
import warnings
from pathlib import Path

from ens3.errors import Ens3Error
from ens3.files import replacing, write_text
from ens3.neuromodule import NeuroModule, Synapse

EXCITATORY, INHIBITORY, NEUTRAL = "#c0392b", "#1f5fa8", "#777777"
_ROW = {"input": 0, "hidden": 1, "output": 2}
_FILL = {"input": "#e8e8e8", "hidden": "#ffffff", "output": "#fff3cf"}
RENDERERS = ("auto", "graphviz", "matplotlib")


class RendererWarning(UserWarning):
    """The automatic renderer choice took Graphviz, Graphviz failed, and matplotlib drew the network instead."""


def layout(module: NeuroModule) -> dict[int, tuple[float, float]]:
    """Neuron id → (x, y): inputs on y = 0, hidden neurons above them, outputs on top; rows centred on x = 0."""
    rows: dict[int, list[int]] = {0: [], 1: [], 2: []}
    for n in module.neurons:
        rows[_ROW[n.role]].append(n.id)
    used = [r for r in (0, 1, 2) if rows[r]]
    spot = {}
    for level, r in enumerate(used):
        ids = rows[r]
        for k, neuron_id in enumerate(ids):
            spot[neuron_id] = (1.2 * (k - (len(ids) - 1) / 2), 1.3 * level)
    return spot


def _number(value: float) -> str:
    text = f"{value:.4g}"
    return "0" if text == "-0" else text


def _node_caption(module: NeuroModule, k: int) -> list[str]:
    n = module.neurons[k]
    lines = [module.labels()[k]]
    if n.role != "input":
        lines.append(f"b={_number(n.bias)}")
    if n.decay != 0.0:
        lines.append(f"κ={_number(n.decay)}")
    return lines


def _colour(s: Synapse) -> str:
    return EXCITATORY if s.weight > 0 else INHIBITORY if s.weight < 0 else NEUTRAL


def _dot_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(module: NeuroModule) -> str:
    """Graphviz DOT text of the network (``n<id>`` per neuron, one edge per synapse)."""
    row = {n.id: _ROW[n.role] for n in module.neurons}
    title = module.name or "network"
    lines = [
        f"digraph {_dot_string(title)} {{",
        "  rankdir=BT; nodesep=0.7; ranksep=0.9; newrank=true;",
        f"  label={_dot_string(title + '  —  red arrow: excitatory, blue dot: inhibitory, double rim/bold: fixed')};",
        '  labelloc=t; fontname="Helvetica"; fontsize=12;',
        '  node [shape=circle, fixedsize=true, width=0.95, fontname="Helvetica", fontsize=10, style=filled];',
        '  edge [fontname="Helvetica", fontsize=9, arrowsize=0.8];',
    ]
    for role, rank in (("input", "min"), ("hidden", "same"), ("output", "max")):
        members = [k for k, n in enumerate(module.neurons) if n.role == role]
        if not members:
            continue
        lines.append(f"  {{ rank={rank};  /* {role} neurons */")
        for k in members:
            n = module.neurons[k]
            extra = ", peripheries=2" if n.fixed else ""
            lines.append(
                f"    n{n.id} [label={_dot_string(chr(10).join(_node_caption(module, k)))}, "
                f'fillcolor="{_FILL[role]}"{extra}];'
            )
        if len(members) > 1:  # keep the file order from left to right
            chain = " -> ".join(f"n{module.neurons[k].id}" for k in members)
            lines.append(f"    {chain} [style=invis];")
        lines.append("  }")
    for s in module.synapses:
        colour = _colour(s)
        head = "dot" if s.weight < 0 else "normal"
        # a same-row synapse is labelled with xlabel: dot's label nodes for such edges, against the
        # invisible chain that keeps the row's order, break its edge routing ("in routesplines, illegal
        # values of prev 1 and next 1", Graphviz 2.43, one random network in ten)
        lateral = s.source != s.target and row[s.source] == row[s.target]
        attrs = [
            f"{'xlabel' if lateral else 'label'}={_dot_string(_number(s.weight))}",
            f'color="{colour}"',
            f'fontcolor="{colour}"',
            f"arrowhead={head}",
        ]
        if s.fixed:
            attrs.append("penwidth=2.4")
        if s.source != s.target and row[s.source] >= row[s.target]:
            attrs.append("constraint=false")  # recurrent and lateral synapses do not reorder the layers
        lines.append(f"  n{s.source} -> n{s.target} [{', '.join(attrs)}];")
    # keep hidden neurons between inputs and outputs even when no synapse says so
    ordered = [[n.id for n in module.neurons if n.role == role] for role in ("input", "hidden", "output")]
    layers = [ids for ids in ordered if ids]
    for lower, upper in itertools.pairwise(layers):
        for neuron_id in upper:
            lines.append(f"  n{lower[0]} -> n{neuron_id} [style=invis];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def draw(module: NeuroModule, path: str | os.PathLike[str], fmt: str | None = None, renderer: str = "auto") -> Path:
    """Render the network to ``path`` as ``svg`` or ``png`` (default: from the suffix)."""
    path = Path(path)
    fmt = (fmt or path.suffix.lstrip(".")).lower()
    if fmt not in ("svg", "png"):
        raise Ens3Error(f"{path}: a drawing is written as svg or png, not {fmt!r}")
    if renderer not in RENDERERS:
        raise Ens3Error(f"renderer {renderer!r}: use one of {', '.join(RENDERERS)}")
    dot = shutil.which("dot")
    if renderer == "graphviz" and dot is None:
        raise Ens3Error("Graphviz's `dot` program is not installed; install graphviz or use the matplotlib renderer")
    if dot is None or renderer == "matplotlib":
        _render_matplotlib(module, path, fmt)
        return path
    try:
        _render_graphviz(dot, module, path, fmt)
    except Ens3Error as error:
        if renderer == "graphviz":
            raise
        warnings.warn(f"{error}; drawn with matplotlib instead", RendererWarning, stacklevel=2)
        _render_matplotlib(module, path, fmt)
    return path


def _render_graphviz(dot: str, module: NeuroModule, path: Path, fmt: str) -> None:
    name = module.name or "the network"
    with replacing(path) as tmp:
        try:
            done = subprocess.run(
                [dot, f"-T{fmt}", "-o", str(tmp)], input=to_dot(module).encode(), capture_output=True, timeout=60
            )
        except subprocess.TimeoutExpired:
            raise Ens3Error(f"Graphviz could not draw {name}: no drawing after 60 s") from None
        if done.returncode != 0:
            message = done.stderr.decode(errors="replace").strip().splitlines()
            raise Ens3Error(f"Graphviz could not draw {name}: {message[0] if message else done.returncode}")


# --- matplotlib ----------------------------------------------------------------------------------

_R = 0.3  # neuron radius in layout units


def _bezier(a: tuple[float, float], b: tuple[float, float], rad: float, steps: int = 60) -> list[tuple[float, float]]:
    (x1, y1), (x2, y2) = a, b
    cx, cy = (x1 + x2) / 2 + rad * (y2 - y1), (y1 + y2) / 2 - rad * (x2 - x1)
    points = []
    for i in range(steps + 1):
        t = i / steps
        u = 1 - t
        points.append((u * u * x1 + 2 * u * t * cx + t * t * x2, u * u * y1 + 2 * u * t * cy + t * t * y2))
    return points


def _outside(
    points: list[tuple[float, float]], a: tuple[float, float], b: tuple[float, float], gap: float
) -> list[tuple[float, float]]:
    def far(p: tuple[float, float], c: tuple[float, float]) -> bool:
        return math.hypot(p[0] - c[0], p[1] - c[1]) >= _R + gap

    kept = [p for p in points if far(p, a) and far(p, b)]
    return kept if len(kept) >= 2 else points[len(points) // 3 : 2 * len(points) // 3 + 1]


def _loop(centre: tuple[float, float], direction: tuple[float, float]) -> list[tuple[float, float]]:
    """A self-connection: most of a small circle beside the neuron, starting and ending on its rim."""
    rl = 0.17
    dx, dy = direction
    lc = (centre[0] + dx * (_R + rl * 0.6), centre[1] + dy * (_R + rl * 0.6))
    base = math.atan2(-dy, -dx)  # the angle pointing back at the neuron
    points = []
    for i in range(81):
        angle = base + 0.55 + (2 * math.pi - 1.1) * i / 80
        p = (lc[0] + rl * math.cos(angle), lc[1] + rl * math.sin(angle))
        if math.hypot(p[0] - centre[0], p[1] - centre[1]) >= _R + 0.015:
            points.append(p)
    return points


def _render_matplotlib(module: NeuroModule, path: Path, fmt: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch
    from matplotlib.path import Path as MplPath

    spot = layout(module)
    xs = [p[0] for p in spot.values()]
    ys = [p[1] for p in spot.values()]
    width = max(xs) - min(xs) + 2.2
    height = max(ys) - min(ys) + 2.0
    fig, ax = plt.subplots(figsize=(max(4.0, 1.5 * width), max(3.2, 1.5 * height)))
    pairs = {(s.source, s.target) for s in module.synapses}
    row = {n.id: _ROW[n.role] for n in module.neurons}
    for s in module.synapses:
        colour = _colour(s)
        a, b = spot[s.source], spot[s.target]
        if s.source == s.target:
            direction = (0.0, 1.0) if module.neurons[module.index_of(s.source)].role == "output" else (1.0, 0.0)
            points = _loop(a, direction)
            label_at = (a[0] + direction[0] * (_R + 0.45), a[1] + direction[1] * (_R + 0.42))
        else:
            rad = 0.0
            if row[s.source] == row[s.target]:
                rad = 0.35 if abs(a[0] - b[0]) < 1.3 else 0.25
            elif (s.target, s.source) in pairs:
                rad = 0.12
            points = _outside(_bezier(a, b, rad), a, b, 0.02 if s.weight < 0 else 0.005)
            label_at = points[int(0.6 * (len(points) - 1))]  # nearer the target: crossing synapses keep apart
        style = "-" if s.weight < 0 else "-|>"
        ax.add_patch(
            FancyArrowPatch(
                path=MplPath(points),
                arrowstyle=style,
                mutation_scale=13,
                color=colour,
                linewidth=2.6 if s.fixed else 1.3,
                zorder=2,
            )
        )
        if s.weight < 0:
            ax.add_patch(Circle(points[-1], 0.045, color=colour, zorder=3))
        ax.text(
            *label_at,
            _number(s.weight),
            color=colour,
            fontsize=8,
            ha="center",
            va="center",
            zorder=4,
            bbox=dict(boxstyle="round,pad=0.12", facecolor="white", edgecolor="none", alpha=0.85),
        )
    for k, n in enumerate(module.neurons):
        centre = spot[n.id]
        ax.add_patch(Circle(centre, _R, facecolor=_FILL[n.role], edgecolor="black", linewidth=1.2, zorder=5))
        if n.fixed:
            ax.add_patch(Circle(centre, _R - 0.045, facecolor="none", edgecolor="black", linewidth=0.8, zorder=6))
        caption = _node_caption(module, k)
        ax.text(
            centre[0],
            centre[1] + (0.06 if len(caption) > 1 else 0),
            caption[0],
            ha="center",
            va="center",
            fontsize=9,
            fontweight="bold",
            zorder=7,
        )
        if len(caption) > 1:
            ax.text(
                centre[0],
                centre[1] - 0.1,
                "\n".join(caption[1:]),
                ha="center",
                va="center",
                fontsize=6.5,
                zorder=7,
                linespacing=1.0,
            )
    ax.set_xlim(min(xs) - 1.1, max(xs) + 1.1)
    ax.set_ylim(min(ys) - 0.6, max(ys) + 1.0)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(module.name or "network", fontsize=11)
    fig.text(
        0.5,
        0.02,
        "red arrow: excitatory   blue dot: inhibitory   double rim / bold: fixed",
        ha="center",
        fontsize=7,
        color="#555555",
    )
    try:
        with replacing(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)


def write_dot(module: NeuroModule, path: str | os.PathLike[str]) -> list[Path]:
    """Write the DOT text; returns the files written."""

    path = Path(path)
    write_text(path, to_dot(module))
    return [path]
