"""AMOS-WD02's behaviour battery (tasks.behaviours.wd02_battery): the variants it builds and the runs it makes."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from tasks.behaviours import Machine
from tasks.behaviours import wd02_battery as battery
from tasks.behaviours.battery import parse_seeds, run_battery


def test_a_variant_is_parameters_of_the_robot_sensors_and_controller():
    """The tail held 45° down from the first step, the backbone motor left out, the head sensors tilted 30° up and
    readings that fall again below the minimum range; the shipped build untouched beside it."""
    variant = battery.variant(tail=-1.0, backbone=0.0, head_tilt=30.0, fold_back=True)
    for machine, tail, motors, up in ((variant, -1.0, 8, 0.5), (Machine("amos-wd02"), 0.0, 9, 0.104528)):
        with machine.build() as r:
            c = machine.controller(r, "forward")
            c.reset(0)
            tilt = [j.name for j in r.model.joints].index("tail_tilt")
            assert c.motors[tilt] == tail and len(c.modular.network.outs) == motors
            assert round(r.ir.mounts[0].direction[2], 6) == up
    with variant.build() as r:  # 5 cm (half the minimum range) reads 0 folding back, 45 cm 0 either way
        assert r.ir.expected([0.05, 0.45]).round(6).tolist() == [0.0, 0.0]
    with Machine("amos-wd02").build() as r:
        assert r.ir.expected([0.05, 0.45]).round(6).tolist() == [1.0, 0.0]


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


def test_worker_processes_run_the_variant_they_are_given():
    """Spawned workers build the variant from its parameters: the same figures as in this process."""
    machine = battery.variant(tail=-1.0, head_tilt=30.0)
    jobs = [("escape", ("corner", True, 1))]
    here = run_battery(machine, jobs, _short_escape, workers=1)
    there = run_battery(machine, jobs * 2, _short_escape, workers=2)
    assert there == here * 2 and here != run_battery(Machine("amos-wd02"), jobs, _short_escape, workers=1)


def _short_escape(machine: Machine, job: tuple) -> dict:
    from tasks.behaviours.obstacles import escape

    arena, inside, seed = job[1]
    e = escape(machine, arena, max_seconds=3.0, seed=seed, inside=inside)
    return {"final": np.round(e["final_position"], 9).tolist(), "nearest": round(e["nearest_m"], 9)}


def test_seeds_are_a_range_or_a_list():
    assert parse_seeds("8-11") == [8, 9, 10, 11] and parse_seeds("3") == [3] and parse_seeds("0,5,2") == [0, 5, 2]
