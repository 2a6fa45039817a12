"""The book's walking behaviours in PyBullet (tasks.controllers) and ``ens3 sim``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from ens3.cli import main
from tasks import load_module
from tasks.simulation import simulate
from yars_compat.arenas import parse_arena

ROBOTS = ["amos-wd02", "amos-wd06"]


@pytest.mark.parametrize("robot", ROBOTS)
def test_forward_walks_along_plus_x_roughly_straight(robot):
    s = simulate(robot, "forward", seconds=5.0).summary()
    x, y, _ = s["final_pose"]
    assert x > 0.3 and abs(y) < 0.5 * x  # ≈ 0.15 m/s
    assert abs(s["heading_change_deg"]) < 30
    assert s["falls"] == 0 and not s["fell"] and s["collisions"] == 0


@pytest.mark.parametrize("robot", ROBOTS)
def test_backward_walks_along_minus_x(robot):
    x, _, _ = simulate(robot, "backward", seconds=5.0).summary()["final_pose"]
    assert x < -0.1


@pytest.mark.parametrize("robot", ROBOTS)
def test_left_and_right_turn_in_opposite_directions(robot):
    left = simulate(robot, "left", seconds=4.0).summary()["heading_change_deg"]
    right = simulate(robot, "right", seconds=4.0).summary()["heading_change_deg"]
    assert left > 30 and right < -30  # counter-clockwise positive


def test_simulation_is_deterministic():
    a = simulate("amos-wd02", "obstacle-avoidance", arena="corner", seconds=2.0, seed=3)
    b = simulate("amos-wd02", "obstacle-avoidance", arena="corner", seconds=2.0, seed=3)
    assert (a.trajectory == b.trajectory).all()


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("arena", ["corner", "obstacles"])
def test_obstacle_avoidance_turns_away_before_the_wall(robot, arena):
    blind = simulate(robot, "forward", arena=arena, seconds=20.0).summary()
    run = simulate(robot, "obstacle-avoidance", arena=arena, seconds=20.0)
    seeing = run.summary()
    assert blind["collisions"] > 0  # walking straight hits what is ahead
    assert seeing["collisions"] < blind["collisions"]
    assert math.degrees(np.ptp(run.trajectory[:, 2])) > 45  # it turned (and perhaps back)
    assert not seeing["fell"]


def test_wd02_avoids_the_corner_without_touching():
    s = simulate("amos-wd02", "obstacle-avoidance", arena="corner", seconds=15.0).summary()
    assert s["collisions"] == 0 and abs(s["heading_change_deg"]) > 45


def test_leg_collisions_are_the_contacts_of_the_legs_alone():
    """WD06 walking blind past a thin post beside its right front leg touches it with that leg only (3 contact
    events); into a box dead ahead, with its head only (2 events, no leg)."""

    def walk_past(obstacle):
        arena = parse_arena(
            {
                "format": "ens3.arena/1",
                "size": [3.0, 3.0],
                "walls": True,
                "obstacles": [obstacle],
                "sound_sources": [],
                "start": {"position": [0.0, 0.0], "yaw_deg": 0.0},
            }
        )
        return simulate("amos-wd06", "forward", arena=arena, seconds=6.0).summary()

    beside = walk_past({"type": "cylinder", "center": [0.35, -0.12], "radius": 0.02, "height": 0.45})
    ahead = walk_past({"type": "box", "center": [0.45, 0.0], "size": [0.1, 0.1, 0.3], "yaw_deg": 0.0})
    assert beside["collisions"] > 0 and beside["leg_collisions"] == beside["collisions"], beside
    assert ahead["collisions"] > 0 and ahead["leg_collisions"] == 0, ahead


def test_cli_sim_json_has_the_documented_keys(tmp_path):
    png = tmp_path / "t.png"
    result = CliRunner().invoke(
        main,
        [
            "sim",
            "--robot",
            "amos-wd02",
            "--controller",
            "forward",
            "--arena",
            "open",
            "--seconds",
            "1",
            "--seed",
            "2",
            "--json",
            "--plot",
            str(png),
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert {
        "robot",
        "controller",
        "arena",
        "seconds",
        "seed",
        "path_length_m",
        "displacement_m",
        "mean_speed_mps",
        "final_pose",
        "heading_change_deg",
        "collisions",
        "leg_collisions",
        "falls",
        "fell",
    } <= set(data)
    assert len(data["final_pose"]) == 3 and data["seconds"] == 1.0 and data["arena"] == "open"
    assert png.stat().st_size > 1000 and data["plot"] == str(png)


def test_cli_sim_prints_a_table():
    result = CliRunner().invoke(main, ["sim", "--robot", "amos-wd06", "--controller", "left", "--seconds", "0.5"])
    assert result.exit_code == 0, result.output
    assert "heading change" in result.output and "collisions" in result.output


@pytest.mark.parametrize(
    "args, message",
    [
        (["--robot", "amos-wd9", "--controller", "forward"], "unknown robot"),
        (["--robot", "amos-wd02", "--controller", "fly"], "unknown controller"),
        (["--robot", "amos-wd02", "--controller", "forward", "--arena", "nowhere"], "nowhere"),
        (["--robot", "amos-wd02", "--controller", "forward", "--arena", "/nonexistent/a.json"], "error"),
        (["--robot", "amos-wd02", "--controller", "forward", "--seconds", "0"], "--seconds"),
        (
            ["--robot", "amos-wd02", "--controller", "forward", "--seconds", "0.005"],
            "at least one control step (0.01333 s",
        ),
        (["--robot", "amos-wd02", "--controller", "forward", "--seconds", "1e12"], "at most 86400 (a day)"),
        (["--controller", "forward"], "Missing option '--robot'"),
    ],
)
def test_cli_sim_bad_input_exits_2_with_one_line(args, message):
    result = CliRunner().invoke(main, ["sim", *args])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines


def test_cli_sim_interrupted_says_so_in_one_line_with_exit_130(monkeypatch):
    import tasks.simulation

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(tasks.simulation, "simulate", interrupted)
    result = CliRunner().invoke(main, ["sim", "--robot", "amos-wd02", "--controller", "forward"], prog_name="ens3")
    assert result.exit_code == 130
    assert result.output.strip().splitlines() == [
        "ens3 sim: interrupted; files are written only when complete, so none was left half-written"
    ]


def test_cli_sim_reports_the_source_distance_and_the_stop(tmp_path):
    result = CliRunner().invoke(
        main,
        [
            "sim",
            "--robot",
            "amos-wd02",
            "--controller",
            "sound-tropism",
            "--arena",
            "sound-source",
            "--seconds",
            "2",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["controller"] == "sound-tropism"
    assert 1.0 < data["min_source_distance_m"] < 1.6 and data["stopped"] is False  # 1.5 m away, too far to hear
    no_source = json.loads(
        CliRunner()
        .invoke(main, ["sim", "--robot", "amos-wd02", "--controller", "forward", "--seconds", "0.5", "--json"])
        .output
    )
    assert "min_source_distance_m" not in no_source and "stopped" not in no_source


def test_a_source_under_the_body_is_0_m_away():
    """PyBullet reports a penetration as a negative distance; the distance to the body is 0 there."""
    arena = parse_arena(
        {
            "format": "ens3.arena/1",
            "size": [2.0, 2.0],
            "walls": False,
            "obstacles": [],
            "sound_sources": [{"position": [-0.05, 0.0], "frequency_hz": 200, "amplitude": 1, "on": [[0, 10]]}],
            "start": {"position": [0.0, 0.0], "yaw_deg": 0},
        }
    )
    distance = simulate("amos-wd02", "forward", arena=arena, seconds=0.2).source_distance
    assert distance.min() == 0.0, distance


def test_cli_sim_runs_any_network_on_the_raw_sensors(tmp_path):
    # the modular controller alone: its I1, I2 read the two head IR sensors directly
    result = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd02", "--controller", "modular-controller-wd02", "--seconds", "3", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["controller"] == "modular-controller-wd02" and data["final_pose"][0] > 0.2
    too_many = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd02", "--controller", "modular-controller-wd06", "--seconds", "1"]
    )
    assert too_many.exit_code == 2 and "18 outputs" in too_many.output and "11 motors" in too_many.output
    path = tmp_path / "mine.json"
    load_module("modular-controller-wd02").save(path)
    result = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd02", "--controller", str(path), "--seconds", "0.2", "--json"]
    )
    assert result.exit_code == 0 and json.loads(result.output)["controller"] == str(path), result.output


def test_cli_sim_runs_an_evolved_stage_inside_its_book_controller(tmp_path):
    """A run of obstacle-avoidance-wd02 evolved the antenna preprocessing: on the raw sensors alone it would drive
    two of eleven motors; in the book's controller it walks."""
    run = tmp_path / "oa"
    evolved = CliRunner().invoke(
        main,
        [
            "evolve",
            "obstacle-avoidance-wd02",
            "--generations",
            "1",
            "--population",
            "2",
            "--set",
            "evaluation_steps=40",
            "--out",
            str(run),
            "--quiet",
        ],
    )
    assert evolved.exit_code == 0, evolved.output
    result = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd02", "--controller", str(run), "--seconds", "3", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["controller"] == f"obstacle-avoidance (preprocessing: {run})" and data["path_length_m"] > 0.2
    wrong = CliRunner().invoke(main, ["sim", "--robot", "amos-wd06", "--controller", str(run), "--seconds", "1"])
    assert wrong.exit_code == 2 and "give --robot amos-wd02" in wrong.output


def test_cli_sim_renders_a_video_headless(tmp_path):
    import imageio.v2 as imageio

    gif = tmp_path / "walk.gif"
    result = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd06", "--controller", "forward", "--seconds", "0.5", "--video", str(gif)]
    )
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[-1].split() == ["video", str(gif)]
    frames = imageio.mimread(gif)
    assert len(frames) == 13 and frames[0].shape[:2] == (360, 480)  # 25 fps: every 3rd of 38 steps
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary left behind


@pytest.mark.parametrize(
    "args, message",
    [
        (["--video", "walk.avi"], ".mp4 or .gif"),
        (["--video", "/nonexistent/walk.mp4"], "does not exist"),
        (["--plot", "walk.jpg"], "PNG"),
        (["--gui"], "DISPLAY"),
    ],
)
def test_cli_sim_bad_output_options_exit_2(args, message, monkeypatch, tmp_path):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(
        main, ["sim", "--robot", "amos-wd02", "--controller", "forward", "--seconds", "0.5", *args]
    )
    assert result.exit_code == 2, result.output
    assert message in result.output


@pytest.mark.parametrize("behaviour", ["forward", "backward", "left"])
def test_wd02_head_sensors_do_not_see_the_floor_while_walking(behaviour):
    """Walking backward pitches WD02 nose-down; level sensors would read the floor as an obstacle on both sides."""
    from tasks.controllers import ComposedController
    from yars_compat.robot import Robot

    with Robot("amos-wd02", arena="open", ir_noise=0.0) as r:
        c = ComposedController(r, behaviour)
        c.reset(0)
        seen = [c.step()[: r.n_ir] > -1.0 for _ in range(450)]
    assert not np.any(seen)


def test_ens3_sim_writes_nothing_to_stderr_not_even_pybullets_banner():
    """PyBullet prints "pybullet build time: …" when imported; ens3 keeps it off stderr (--quiet means quiet)."""
    import subprocess
    import sys

    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "ens3.cli",
            "sim",
            "--robot",
            "amos-wd02",
            "--controller",
            "forward",
            "--seconds",
            "0.2",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert json.loads(done.stdout)["robot"] == "amos-wd02"
