"""The book's walking behaviours, measured (tasks.behaviours; docs/robots.md): Fig. 5.33
(speed against the VRN y input), the gait from foot contacts, turning and walking backward (Fig. 6.16), escaping the
corner and the deadlock, AMOS-WD06 among chair legs. The numbers are in the docs; these tests assert the qualitative
behaviour with generous margins."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

pytest.importorskip("pybullet")

from tasks.behaviours import locomotion, obstacles

ROBOTS = ["amos-wd02", "amos-wd06"]
#: the least speed at |y| = 1 (measured: WD02 0.16 m/s, WD06 0.074; the book: 0.127 and ≈ 0.07)
FULL_SPEED_MPS = {"amos-wd02": 0.1, "amos-wd06": 0.05}


@pytest.mark.parametrize("robot", ROBOTS)
def test_speed_grows_with_the_size_of_the_vrn_y_input_and_is_zero_at_zero(robot):
    """Fig. 5.33: y < 0 walks forward, y > 0 backward, faster the larger |y|; y = 0 stops the thoracic joints."""
    ys = (0.0, -0.2, -0.6, -1.0, 0.2, 0.6, 1.0)
    rows = {row["y"]: row for row in locomotion.speed_vs_y(robot, ys, seconds=5.0)}
    assert rows[0.0]["speed_mps"] < 0.015
    for sign in (-1.0, 1.0):
        along = [-sign * rows[sign * a]["forward_mps"] for a in (0.0, 0.2, 0.6, 1.0)]  # forward for y < 0
        assert all(b > a - 0.01 for a, b in itertools.pairwise(along)), along  # monotone, 1 cm/s tolerance
        assert along[-1] > FULL_SPEED_MPS[robot]


def test_wd02_trots_diagonal_pairs_in_phase():
    g = locomotion.gait("amos-wd02", seconds=5.0)
    for a, b in locomotion.PHASE_GROUPS["amos-wd02"]:
        assert locomotion.phase_difference(g, a, b) < 60
    for a, b in (("fr", "fl"), ("hr", "hl"), ("fr", "hr")):
        assert locomotion.phase_difference(g, a, b) > 120
    assert all(0.25 < d < 0.95 for d in g["duty_factor"])
    assert 1.1 < g["cycle_s"] < 1.4  # the book: 1.25 s


def test_wd06_walks_with_two_alternating_tripods():
    g = locomotion.gait("amos-wd06", seconds=5.0)
    first, second = locomotion.PHASE_GROUPS["amos-wd06"]
    for group in (first, second):
        assert max(locomotion.phase_difference(g, a, b) for a in group for b in group) < 30
    assert locomotion.group_difference(g, first, second) > 150
    assert all(0.35 < d < 0.65 for d in g["duty_factor"])  # each tripod on the ground half the cycle


@pytest.mark.parametrize("robot", ROBOTS)
def test_turning_directions_and_backward_walking(robot):
    t = locomotion.turning(robot, seconds=4.0)
    assert t["left"]["heading_change_deg"] > 30 and t["right"]["heading_change_deg"] < -30  # counter-clockwise +
    least = 2.0 * FULL_SPEED_MPS[robot]  # in 4 s (measured: WD02 0.51 m forward, 0.53 backward; WD06 0.26 either way)
    assert t["backward"]["along_start_heading_m"] < -least
    assert t["forward"]["along_start_heading_m"] > least
    for side in ("left", "right"):  # it turns more than it walks (WD02 spirals: 0.26 m in 4 s, forward 0.52)
        assert t[side]["displacement_m"] < 0.75 * t["forward"]["displacement_m"]


@pytest.mark.parametrize("robot", ROBOTS)
def test_started_in_the_corner_it_walks_back_out(robot):
    e = obstacles.escape(robot, "corner", max_seconds=40.0, inside=True)
    assert e["trapped"] and e["escape_s"] is not None and e["escape_s"] < 40.0, e  # measured: WD02 21 s, WD06 16.5 s


def test_wd02_walking_into_the_corner_turns_back_out():
    e = obstacles.escape("amos-wd02", "corner", max_seconds=40.0)
    # seed 0: its head gets 9 cm into the V and is out again 13 s later (other seeds: turned away at the mouth)
    assert not e["trapped"] or e["escape_s"] is not None, e
    assert e["collisions"] == 0


def test_wd06_walking_into_the_deadlock_turns_around_and_out():
    """Its narrow head rays (±15°) see the dead end's walls late: it walks in, turns and walks out (measured: in after
    3 s, out 16.6 s later, turning one way; seeds 0–11: out in 14–90 s; docs/robots-measurements.md)."""
    e = obstacles.escape("amos-wd06", "deadlock", max_seconds=60.0)
    assert e["trapped"] and e["escape_s"] is not None and e["escape_s"] < 40.0, e


def test_wd02_started_in_the_deadlock_turns_around_and_out():
    """The book's escape (Sect. 6.1.3): both head sensors see walls, the even loop of the preprocessing keeps one
    output active, so the machine keeps turning the same way until it faces the open end."""
    e = obstacles.escape("amos-wd02", "deadlock", max_seconds=40.0, inside=True)
    assert e["escape_s"] is not None and e["escape_s"] < 40.0, e  # measured: 12 s
    # measured: turning 628 steps, backward 0, the turning direction changed once
    assert e["turning_steps"] > 3 * e["backward_steps"] and e["turn_switches"] <= 3, e


@pytest.mark.slow
def test_wd06_started_in_the_deadlock_gets_out_in_the_end():
    """WD06 turns back and forth in the 70 cm wide dead end: turning toward a side wall, the leg sensor on that side
    sees it and the preprocessing turns the other way. The first four seeds, up to 150 s each (measured: 120, 78 and
    72 s, seed 0 still in; seeds 0–23: 23 out in 21–121 s; docs/robots-measurements.md)."""
    runs = [obstacles.escape("amos-wd06", "deadlock", max_seconds=150.0, seed=seed, inside=True) for seed in range(4)]
    assert sum(e["escape_s"] is not None for e in runs) >= 2, runs  # measured 3 (the previous build: 4)


def test_wd06_started_in_the_narrow_corridor_walks_backward_out():
    """Beyond the book: the 40 cm corridor is too narrow to turn in (WD02 does not get out:
    docs/robots-measurements.md)."""
    e = obstacles.escape("amos-wd06", "corridor", max_seconds=40.0, inside=True)
    assert e["escape_s"] is not None and e["escape_s"] < 40.0, e  # measured: 17–20 s


@pytest.mark.slow
def test_wd06_keeps_its_legs_off_the_chair_legs_in_most_runs():
    """Sect. 6.2.1 among chair and desk legs, 60 s, the first five seeds: measured 1, 3, 19, 0 and 1 leg contact
    events (seeds 0–14: none in 8 runs, median 0; the previous build: 0, 20, 23, 30, 17). Not every run is
    clean: turning on the spot beside a post sweeps the legs on its side past it (docs/robots-measurements.md)."""
    events = [obstacles.chair_legs("amos-wd06", seconds=60.0, seed=seed)["leg_contact_events"] for seed in range(5)]
    assert np.median(events) <= 2, events


@pytest.mark.slow
@pytest.mark.xfail(
    reason=(
        "AMOS-WD02, sensor seed 9: rear up on the cylinder at (1.0, 0.9), its head sensors see the "
        "floor, it keeps pushing and stands on its head, upside down to the end (seeds 0-23: 2 of 24; "
        "docs/robots-measurements.md); strict, so that a build that cures it says so"
    ),
    strict=True,
)
def test_wd02_obstacle_avoidance_does_not_turn_over():
    (run,) = obstacles.contact_over_seeds("amos-wd02", seeds=(9,))
    assert run["falls"] == 0 and not run["fell"], run


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
def test_two_minutes_of_obstacle_avoidance_touch_less_than_walking_blind(robot):
    o = obstacles.obstacles(robot, seconds=120.0)
    seeing, blind = o["obstacle-avoidance"], o["forward"]
    assert seeing["collisions"] < blind["collisions"] / 2  # WD02 131 against 425 (it backs into things), WD06 0 / 158
    assert seeing["falls"] == 0 and not seeing["fell"]
    assert seeing["path_length_m"] > 3.0
