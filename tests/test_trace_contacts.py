"""benchmarks/trace_contacts.py: what it says the machine was doing, and its lines."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import trace_contacts


def test_the_mode_is_read_from_the_two_outputs():
    assert [trace_contacts.mode(o) for o in ((-1, -1), (1, 1), (1, -1), (-1, 1))] == [
        "forward",
        "back",
        "turn-left",
        "turn-right",
    ]  # O1 (right) on: turn left, away from it


def test_a_trace_names_the_links_that_start_touching():
    """AMOS-WD06 in `chair-legs`, seed 2: its right front leg hits the chair leg at (0.8, -0.2) (obstacle 2) while
    turning on the spot beside it, 40 s in (docs/robots-measurements.md, "Why the legs touch")."""
    lines = list(trace_contacts.trace("amos-wd06", "chair-legs", seed=2, seconds=40.5))
    assert any("tibia_fr@2" in line for line in lines), lines
    quiet = list(trace_contacts.trace("amos-wd06", "open", seconds=1.0, every=0.5))
    assert len(quiet) == 2 and all(line.endswith(" -") and "forward" in line for line in quiet), quiet
