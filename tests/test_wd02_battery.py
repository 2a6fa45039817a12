"""benchmarks/wd02_battery.py: the variants it runs and the runs it makes (its results: docs/robots-measurements.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import wd02_battery as battery  # noqa: E402


def test_a_worker_runs_the_variant_it_is_given():
    """The tail held 45° down from the first step, the backbone motor left out, the head sensors tilted, readings
    that fall again below the minimum range (in a fresh process: the variant patches the controllers for the whole
    process, as in the battery's workers)."""
    code = (
        "import sys; sys.path.insert(0, 'benchmarks')\n"
        "import wd02_battery\n"
        "wd02_battery.apply_variant({'tail': -1.0, 'backbone': 0.0, 'head_tilt': 30.0, 'fold_back': True})\n"
        "from tasks.controllers import ComposedController\n"
        "from yars_compat.robot import Robot\n"
        "for name in ('amos-wd02', 'amos-wd06'):\n"
        "    with Robot(name) as r:\n"
        "        c = ComposedController(r, 'forward'); c.reset(0)\n"
        "        print(c.motors[10], len(c.modular.network.outs), round(r.ir.mounts[0].direction[2], 6))\n"
        "import numpy as np\n"
        "with Robot('amos-wd02', ir_noise=0.0) as r:\n"
        "    r.ir.distances = lambda frames=None: np.array([0.05, 0.45])\n"
        "    print(*r.ir.read(np.random.default_rng(0)).round(6))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    # WD02: tail down, M8 gone, head rays 30° up; WD06 untouched; 5 cm (half the minimum range) reads 0, 45 cm 0
    assert out.split() == ["-1.0", "8", "0.5", "0.0", "18", "0.0", "0.0", "0.0"]


def test_the_battery_makes_the_runs_its_docstring_names():
    counts = {test: len(battery.jobs_for(test, range(24))) for test in battery.TESTS}
    assert counts == {"obstacles": 24, "fusion": 24, "fusion-random": 16, "tropism": 33, "escape": 40}
    starts = battery.random_fusion_starts()
    assert starts == battery.random_fusion_starts() and len(set(starts)) == 16
    assert all(abs(x) <= 1.15 and abs(y) <= 1.15 and -180 <= yaw < 180 for x, y, yaw in starts)
    assert all(((x - 0.9) ** 2 + (y - 0.8) ** 2) ** 0.5 > 0.8 for x, y, _ in starts)  # away from the source


def test_the_summary_counts_stuck_runs_and_escapes():
    rows = [{"contact_s": c, "falls": f} for c, f in ((5.0, 0), (40.0, 0), (80.0, 3))]
    assert battery.summarise("obstacles", rows).endswith("median 40.0 s, mean 41.7 s; over 30 s: 2; turned over: 1")
    escapes = [{"arena": "deadlock", "inside": True, "trapped": True, "escape_s": t} for t in (10.0, None, 20.0)]
    line = battery.summarise("escape", escapes).splitlines()[0]
    assert line == (
        "deadlock from inside, 3 seeds: not trapped 0, out 2 in 10.0–20.0 s (median 15.0), still in after 60 s 1"
    )
