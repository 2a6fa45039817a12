"""What the behaviour batteries share (``wd02_battery.py``, ``wd06_battery.py``): a variant's module in place of the
library's (``turn_posture_fusion.py`` uses that too), the ``--only`` and ``--seeds`` arguments (``behaviours.py``
parses its seeds the same way), the escape summaries, and the runs spread over worker processes and reported."""

from __future__ import annotations

import argparse
import json
import multiprocessing
import statistics
from collections.abc import Callable, Sequence


def use_module(module) -> Callable[[], None]:
    """Have the library give ``module`` for its name in this process (``ComposedController`` loads its modules
    through ``tasks``); returns what undoes it."""
    import tasks
    import tasks.library

    original = tasks.library.load_module

    def load(name):
        return module if name == module.name else original(name)

    def undo() -> None:
        tasks.load_module = tasks.library.load_module = original

    tasks.load_module = tasks.library.load_module = load
    return undo


def parse_tests(ap: argparse.ArgumentParser, only: str, known: Sequence[str]) -> list[str]:
    """The comma-separated tests of ``--only``; an unknown one is a usage error."""
    tests = [t for t in only.split(",") if t]
    unknown = sorted(set(tests) - set(known))
    if unknown:
        ap.error(f"unknown test {', '.join(unknown)}; choose from {', '.join(known)}")
    return tests


def parse_seeds(text: str) -> list[int]:
    """``--seeds``: a range ``a-b`` or a list ``a,b,c``."""
    a, dash, b = text.partition("-")
    return list(range(int(a), int(b) + 1)) if dash else [int(s) for s in text.split(",")]


def escape_lines(rows: list[dict], traps: Sequence[tuple[str, bool]], seconds: float) -> list[str]:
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


def run_battery(
    machine: str,
    tests: list[str],
    jobs: list[tuple],
    variant: dict,
    apply_variant,
    run,
    summarise: Callable[[str, list[dict]], str],
    workers: int,
    as_json: bool,
) -> None:
    """Run ``jobs`` (tuples whose first item is the test) on ``workers`` spawned processes that each apply
    ``variant`` first, and print each test's summary (or one JSON object)."""
    with multiprocessing.get_context("spawn").Pool(workers, initializer=apply_variant, initargs=(variant,)) as pool:
        rows = pool.map(run, jobs, chunksize=1)
    results = {test: [r for job, r in zip(jobs, rows) if job[0] == test] for test in tests}
    if as_json:
        print(json.dumps({"variant": variant, "results": results}, default=float))
        return
    changed = {k: v for k, v in variant.items() if v is not None}
    print(f"{machine}, variant {json.dumps(changed) if changed else 'as shipped'}")
    for test in tests:
        print(summarise(test, results[test]))
