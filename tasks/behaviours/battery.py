"""What the behaviour batteries share: runs spread over worker processes, and the escape summaries.

A battery judges one :class:`~tasks.behaviours.machine.Machine` (the shipped build or a variant) on many seeded runs
of several behaviours at once: the machines' obstacle avoidance is chaotic in the details, so that a change of a few
per cent reorders which runs get stuck, and a variant is only known from many seeds (docs/robots.md).
"""

from __future__ import annotations

import functools
import multiprocessing
import statistics
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from tasks.behaviours.machine import Machine

#: one run of a battery: (machine, job) -> its measurements; a module-level function, so that workers can run it
Run = Callable[[Machine, tuple[Any, ...]], dict[str, Any]]


def run_battery(machine: Machine, jobs: Sequence[tuple[Any, ...]], run: Run, workers: int = 2) -> list[dict[str, Any]]:
    """Every job's measurements, in the order of ``jobs``, run on ``workers`` spawned processes (1: here)."""
    one = functools.partial(run, machine)
    if workers <= 1:
        return [one(job) for job in jobs]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return pool.map(one, jobs, chunksize=1)


def parse_seeds(text: str) -> list[int]:
    """Seeds as a command line gives them: a range ``a-b`` or a list ``a,b,c``."""
    a, dash, b = text.partition("-")
    return list(range(int(a), int(b) + 1)) if dash else [int(s) for s in text.split(",")]


def escape_lines(rows: Sequence[Mapping[str, Any]], traps: Sequence[tuple[str, bool]], seconds: float) -> list[str]:
    """One line per (arena, started inside) of ``traps``: escape runs (rows with ``arena``, ``inside``, ``trapped``,
    ``escape_s``) not trapped, out (with the times), and still in after ``seconds``."""
    lines = []
    for arena, inside in traps:
        group = [r for r in rows if r["arena"] == arena and r["inside"] == inside]
        out = [r["escape_s"] for r in group if r["escape_s"] is not None]
        stuck = sum(r["trapped"] and r["escape_s"] is None for r in group)
        times = f" in {min(out):.1f}–{max(out):.1f} s (median {statistics.median(out):.1f})" if out else ""
        lines.append(
            f"{arena} {'from inside' if inside else 'from the start'}, {len(group)} seeds: not trapped "
            f"{sum(not r['trapped'] for r in group)}, out {len(out)}{times}, still in after {seconds:g} s "
            f"{stuck}"
        )
    return lines
