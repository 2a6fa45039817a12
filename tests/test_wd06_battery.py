"""AMOS-WD06's behaviour battery (tasks.behaviours.wd06_battery): the variants it builds and the runs it makes."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("pybullet")

from tasks.behaviours import Machine
from tasks.behaviours import wd06_battery as battery


def test_a_variant_is_parameters_of_the_sensors_and_the_modular_controller():
    """The previous build (thoracic weights 1, basal 0.3, distal 0.3, head rays at ±25°, leg sensors at 30°);
    the shipped WD06 and WD02 untouched beside it."""
    variant = battery.variant(1.0, 0.3, 0.3, 25.0, (30.0, 30.0))
    ids = {n.label: n.id for n in variant.modular.neurons}
    weights = [s.weight for k in ("M0", "M6", "M12") for s in variant.modular.synapses if s.target == ids[k]]
    assert weights == [1.0, -0.3, 0.3]  # thoracic M0 +1, basal M6 -0.3, distal M12 +0.3 (shipped +0.4, -0.45, -0.2)
    for machine, angles in (
        (variant, [-25, -30, -30, 25, 30, 30]),
        (Machine("amos-wd06"), [-15, -45, -45, 15, 45, 45]),
        (Machine("amos-wd02"), [-25, 25]),
    ):
        with machine.build() as r:
            assert [round(math.degrees(math.atan2(m.direction[1], m.direction[0]))) for m in r.ir.mounts] == angles


def test_the_battery_makes_the_runs_its_docstring_names():
    counts = {test: len(battery.jobs_for(test, range(15))) for test in battery.TESTS}
    assert counts == {"chair": 15, "obstacles": 15, "escape": 24}
    assert len(battery.jobs_for("escape", range(15), escape_seeds=range(8, 24))) == 5 * 16
    rows = [{"leg_events": e, "pinned": p} for e, p in ((0, False), (3, True), (0, False))]
    assert battery.summarise("chair", rows) == (
        "chair, 3 seeds: leg contact events median 0, most 3; runs without 2; head pinned 1"
    )
