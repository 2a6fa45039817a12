"""benchmarks/wd06_battery.py: the variants it runs and the runs it makes (its results: docs/robots-measurements.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import wd06_battery as battery  # noqa: E402


def test_a_worker_runs_the_variant_it_is_given():
    """The build shipped until session 9 (thoracic weights 1, basal 0.3, distal 0.3, head rays at ±25°, leg sensors
    at 30°), in a fresh process (the variant patches the library and the sensor mounts for the whole process, as in
    the battery's workers); WD02 is left alone."""
    code = (
        "import math, sys; sys.path.insert(0, 'benchmarks')\n"
        "import wd06_battery\n"
        "wd06_battery.apply_variant({'thoracic_gain': 1.0, 'basal': 0.3, 'distal': 0.3, 'head_angle': 25.0,\n"
        "                            'leg_angles': [30.0, 30.0]})\n"
        "import tasks\n"
        "from yars_compat.robot import Robot\n"
        "m = tasks.load_module('modular-controller-wd06')\n"
        "ids = {n.label: n.id for n in m.neurons}\n"
        "print(*(s.weight for k in ('M0', 'M6', 'M12') for s in m.synapses if s.target == ids[k]))\n"
        "for name in ('amos-wd06', 'amos-wd02'):\n"
        "    with Robot(name) as r:\n"
        "        print(*(round(math.degrees(math.atan2(mt.direction[1], mt.direction[0]))) for mt in r.ir.mounts))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    # thoracic M0 +1, basal M6 -0.3, distal M12 +0.3 (shipped +0.4, -0.45, -0.2)
    assert out.splitlines() == ["1.0 -0.3 0.3", "-25 -30 -30 25 30 30", "-25 25"]


def test_the_battery_makes_the_runs_its_docstring_names():
    counts = {test: len(battery.jobs_for(test, range(15))) for test in battery.TESTS}
    assert counts == {"chair": 15, "obstacles": 15, "escape": 24}
    assert len(battery.jobs_for("escape", range(15), escape_seeds=range(8, 24))) == 5 * 16
    rows = [{"leg_events": e, "pinned": p} for e, p in ((0, False), (3, True), (0, False))]
    assert battery.summarise("chair", rows) == (
        "chair, 3 seeds: leg contact events median 0, most 3; runs without 2; head pinned 1"
    )


def test_seeds_are_a_range_or_a_list():
    from batteries import parse_seeds

    assert parse_seeds("8-11") == [8, 9, 10, 11] and parse_seeds("3") == [3] and parse_seeds("0,5,2") == [0, 5, 2]
