"""The walking machines in PyBullet (SPEC §7): the generated model, servos, standing, determinism, reset."""

from __future__ import annotations

import contextlib
import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")

import hinton
from ens3.errors import Ens3Error, SimulatorError
from yars_compat import Robot, load_model
from yars_compat.arenas import ArenaError, arena_names, load_arena, parse_arena

DEG = math.pi / 180.0

WD02_JOINTS = {
    # name: (axis, lower, upper, effort)
    "thoracic_fr": ((0, 0, 1), -70, 70, 0.8),
    "thoracic_hr": ((0, 0, 1), -70, 70, 0.8),
    "thoracic_fl": ((0, 0, -1), -70, 70, 0.8),
    "thoracic_hl": ((0, 0, -1), -70, 70, 0.8),
    "basal_fr": ((-1, 0, 0), -75, 75, 0.8),
    "basal_hr": ((-1, 0, 0), -75, 75, 0.8),
    "basal_fl": ((1, 0, 0), -75, 75, 0.8),
    "basal_hl": ((1, 0, 0), -75, 75, 0.8),
    "backbone": ((0, 0, 1), -45, 45, 2.1),
    "tail_pan": ((0, 0, 1), -45, 45, 0.2),
    "tail_tilt": ((0, 1, 0), -45, 45, 0.2),
}


def _wd06_joints() -> dict:
    joints = {}
    for kind in ("thoracic", "basal", "distal"):
        for leg in ("fr", "mr", "hr", "fl", "ml", "hl"):
            side = 1 if leg[1] == "l" else -1
            if kind == "thoracic":
                limit = 60 if leg[0] == "m" else 70
                joints[f"thoracic_{leg}"] = ((0, 0, -side), -limit, limit, 0.9)
            elif kind == "basal":
                joints[f"basal_{leg}"] = ((side, 0, 0), -75, 75, 0.9)
            else:
                joints[f"distal_{leg}"] = ((-side, 0, 0), 20, 130, 0.9)
    joints["backbone"] = ((0, -1, 0), -45, 45, 2.1)
    joints["tail_pan"] = WD02_JOINTS["tail_pan"]
    joints["tail_tilt"] = WD02_JOINTS["tail_tilt"]
    return joints


JOINTS = {"amos-wd02": WD02_JOINTS, "amos-wd06": _wd06_joints()}
# SPEC §7: mass (kg), size without the tail (m), standing height of the body's middle (m), controller outputs
IR_COUNT = {"amos-wd02": 2, "amos-wd06": 6}
FIGURES = {"amos-wd02": (3.3, (0.28, 0.30, 0.14), 0.105, 9), "amos-wd06": (4.2, (0.40, 0.30, 0.12), 0.09, 18)}


@pytest.fixture(scope="module", params=sorted(JOINTS))
def robot(request):
    with Robot(request.param) as r:
        yield r


def settle(robot: Robot, motors: np.ndarray, seconds: float) -> np.ndarray:
    sensors = robot.reset()
    for _ in range(int(seconds * robot.rate_hz)):
        sensors = robot.step(motors)
    return sensors


def test_importing_the_package_does_not_load_pybullet():
    code = "import sys, yars_compat; assert 'pybullet' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("name", sorted(JOINTS))
def test_the_urdf_states_the_joints_of_spec_7(name):
    model = load_model(name)
    root = ET.fromstring(model.urdf)
    revolute = {j.get("name"): j for j in root.iter("joint") if j.get("type") == "revolute"}
    assert set(revolute) == set(JOINTS[name]) == {spec.name for spec in model.joints}
    assert len(revolute) == {"amos-wd02": 11, "amos-wd06": 21}[name]  # SPEC §7: active DOF
    for joint_name, (axis, lower, upper, effort) in JOINTS[name].items():
        joint = revolute[joint_name]
        assert tuple(float(v) for v in joint.find("axis").get("xyz").split()) == axis
        limit = joint.find("limit")
        assert float(limit.get("lower")) == pytest.approx(lower * DEG)
        assert float(limit.get("upper")) == pytest.approx(upper * DEG)
        assert float(limit.get("effort")) == effort
    parents = {name: (j.find("parent").get("link"), j.find("child").get("link")) for name, j in revolute.items()}
    assert parents["backbone"] == ("trunk", "head")
    assert parents["thoracic_fr"][0] == parents["thoracic_fl"][0] == "head"
    assert parents["thoracic_hr"][0] == parents["thoracic_hl"][0] == "trunk"


def test_the_loaded_body_has_the_joints_mass_and_size_of_spec_7(robot):
    import pybullet as p

    c = robot._client
    info = {
        p.getJointInfo(robot.body, j, physicsClientId=c)[1].decode(): p.getJointInfo(robot.body, j, physicsClientId=c)
        for j in range(p.getNumJoints(robot.body, physicsClientId=c))
    }
    mass_kg, size, _, _ = FIGURES[robot.model.name]
    for name, (axis, lower, upper, effort) in JOINTS[robot.model.name].items():
        joint = info[name]
        assert joint[2] == p.JOINT_REVOLUTE
        assert joint[8] == pytest.approx(lower * DEG) and joint[9] == pytest.approx(upper * DEG)
        assert joint[10] == pytest.approx(effort)
        assert np.allclose(joint[13], axis)
    mass = sum(p.getDynamicsInfo(robot.body, j, physicsClientId=c)[0] for j in range(-1, len(info)))
    assert mass == pytest.approx(mass_kg, rel=0.02)
    n = len(JOINTS[robot.model.name])
    assert robot.n_motors == n and robot.n_sensors == robot.n_ir + n + 1 and robot.rate_hz == 75.0
    assert robot.n_ir == IR_COUNT[robot.model.name] and len(robot.sensor_names) == robot.n_sensors
    # the size without the tail, measured on the standing body's bounding boxes
    robot.reset()
    tail = {info["tail_pan"][0], info["tail_tilt"][0]}
    boxes = [p.getAABB(robot.body, j, physicsClientId=c) for j in range(-1, len(info)) if j not in tail]
    low = np.min([b[0] for b in boxes], axis=0)
    high = np.max([b[1] for b in boxes], axis=0)
    assert np.allclose(high - low, size, atol=0.005)
    assert low[2] == pytest.approx(0.0, abs=0.002)  # the feet stand on the ground


def test_it_is_a_hinton_simulator(robot):
    assert isinstance(robot, hinton.Simulator)


@contextlib.contextmanager
def held_in_the_air(robot: Robot):
    """The trunk fixed 30 cm above the ground, so that the ground does not stand in the servos' way."""
    import pybullet as p

    c = robot._client
    robot.reset()
    com, orientation = p.getBasePositionAndOrientation(robot.body, physicsClientId=c)
    lifted = (com[0], com[1], 0.3)
    p.resetBasePositionAndOrientation(robot.body, lifted, orientation, physicsClientId=c)
    hold = p.createConstraint(
        robot.body,
        -1,
        -1,
        -1,
        p.JOINT_FIXED,
        (0, 0, 0),
        (0, 0, 0),
        lifted,
        (0, 0, 0, 1),
        orientation,
        physicsClientId=c,
    )
    try:
        yield
    finally:
        p.removeConstraint(hold, physicsClientId=c)


@pytest.mark.parametrize("value", [1.0, -1.0, 0.0])
def test_motor_values_drive_the_joints_to_their_range_ends_and_middle(robot, value):
    lower = np.array([spec.lower for spec in robot.model.joints])
    upper = np.array([spec.upper for spec in robot.model.joints])
    expected = lower + (value + 1) / 2 * (upper - lower)
    with held_in_the_air(robot):
        sensors = settle_without_reset(robot, 1.0, np.full(robot.n_motors, value))
    assert np.all(np.abs(robot.joint_angles() - expected) < 1.0 * DEG), np.degrees(robot.joint_angles())
    assert np.allclose(sensors[robot.n_ir : -1], value, atol=0.02)


def test_positive_thoracic_moves_every_foot_forward_and_positive_basal_lifts_it(robot):
    import pybullet as p

    def feet(kind: str, value: float) -> np.ndarray:
        motors = np.array([value if spec.name.startswith(kind) else 0.0 for spec in robot.model.joints])
        with held_in_the_air(robot):
            settle_without_reset(robot, 0.5, motors)
            return np.array(
                [p.getLinkState(robot.body, link, physicsClientId=robot._client)[0] for link in robot.foot_links]
            )

    rest = feet("thoracic", 0.0)
    assert np.all(feet("thoracic", 0.5)[:, 0] > rest[:, 0] + 0.01)
    assert np.all(feet("basal", 0.5)[:, 2] > rest[:, 2] + 0.01)


def test_it_stands_on_flat_ground(robot):
    start = robot.reset()
    x0 = robot.base_position()
    sensors = settle(robot, np.zeros(robot.n_motors), 2.0)
    assert start[-1] == -1.0 and sensors[-1] == -1.0
    assert np.allclose(sensors[robot.n_ir : -1], 0.0, atol=0.01)
    assert np.all(sensors[: robot.n_ir] == -1.0)  # nothing in sight on bare ground
    assert np.linalg.norm(robot.base_position() - x0) < 0.005
    assert robot.base_position()[2] == pytest.approx(FIGURES[robot.model.name][2], abs=0.005)
    assert robot.foot_contacts().all()


def test_the_upside_down_detector(robot):
    import pybullet as p

    robot.reset()
    com, _ = p.getBasePositionAndOrientation(robot.body, physicsClientId=robot._client)
    flipped = p.getQuaternionFromEuler((math.pi, 0.0, 0.0))
    p.resetBasePositionAndOrientation(robot.body, (com[0], com[1], 0.2), flipped, physicsClientId=robot._client)
    sensors = settle_without_reset(robot, 1.0)
    assert sensors[-1] == 1.0 and robot.upside_down()
    assert robot.reset()[-1] == -1.0


def settle_without_reset(robot: Robot, seconds: float, motors: np.ndarray | None = None) -> np.ndarray:
    motors = np.zeros(robot.n_motors) if motors is None else motors
    sensors = robot.sensors()
    for _ in range(int(seconds * robot.rate_hz)):
        sensors = robot.step(motors)
    return sensors


def trajectory(robot: Robot, seed: int, steps: int = 150) -> np.ndarray:
    motors = np.random.default_rng(7).uniform(-1.0, 1.0, (steps, robot.n_motors))
    rows = [np.concatenate([robot.reset(seed), robot.base_position(), robot.base_orientation()])]
    for m in motors:
        rows.append(np.concatenate([robot.step(m), robot.base_position(), robot.base_orientation()]))
    return np.array(rows)


def test_runs_are_deterministic_bit_for_bit(robot):
    first = trajectory(robot, seed=3)
    again = trajectory(robot, seed=3)
    with Robot(robot.model.name, seed=3) as other:
        fresh = trajectory(other, seed=3)
    assert np.array_equal(first, again)
    assert np.array_equal(first, fresh)
    assert np.ptp(first[:, 12], axis=0) > 0.005  # the random motors did move the body


def test_reset_restores_the_initial_state_exactly(robot):
    initial = robot.reset()
    pose = robot.base_pose()
    trajectory(robot, seed=1, steps=75)
    assert not np.array_equal(robot.sensors(), initial)
    assert np.array_equal(robot.reset(), initial)
    assert all(np.array_equal(a, b) for a, b in zip(robot.base_pose(), pose))
    assert robot.time == 0.0


def test_bad_motor_values_and_a_closed_robot_are_refused():
    r = Robot("amos-wd02")
    r.reset()
    with pytest.raises(SimulatorError, match="11 motor values"):
        r.step(np.zeros(9))
    with pytest.raises(SimulatorError, match="finite"):
        r.step(np.full(11, np.nan))
    r.close()
    r.close()
    for method in (r.reset, r.sensors, r.joint_angles, r.upside_down, r.foot_contacts, r.base_pose):
        with pytest.raises(SimulatorError, match="closed"):
            method()
    with pytest.raises(SimulatorError, match="no robot model named 'amos-wd99'"):
        Robot("amos-wd99")
    with pytest.raises(SimulatorError, match="rate_hz must be a positive number"):
        Robot("amos-wd02", rate_hz=0.0)
    with pytest.raises(SimulatorError, match="seed must be a non-negative integer, got -1"):
        Robot("amos-wd02", seed=-1)
    with pytest.raises(SimulatorError, match="substeps must be a positive integer"):
        Robot("amos-wd02", substeps=0)


def test_the_modular_controller_runs_at_25_hz_held_over_three_robot_steps(robot):
    """ComposedController steps the modular controller every third 75 Hz robot step (its module's 25.6 Hz) and holds
    its outputs in between; every driven motor oscillates, the others (tail; WD06's backbone) stay in the middle.
    Walking itself is tested in test_sim.py and test_walking.py."""
    from tasks.controllers import ComposedController

    n_driven = FIGURES[robot.model.name][3]
    ctrl = ComposedController(robot, "forward")
    ctrl.reset()
    assert ctrl.hold == 3
    motors = []
    for _ in range(int(3 * robot.rate_hz)):
        ctrl.step()
        motors.append(ctrl.motors.copy())
    motors = np.array(motors)
    changed = np.flatnonzero(np.any(np.diff(motors, axis=0) != 0.0, axis=1)) + 1
    assert len(changed) > 0 and np.all(changed % 3 == 0)
    assert np.ptp(motors[:, :n_driven], axis=0).min() > 0.3  # the smallest swing: WD06's distal joints, 0.37
    assert np.all(motors[:, n_driven:] == 0.0)
    assert not robot.upside_down()


# -- arenas (ens3.arena/1) ------------------------------------------------------------------------------------------

BUILTIN_ARENAS = {"open", "obstacles", "corner", "corridor", "deadlock", "chair-legs", "sound-source", "fusion"}


def arena_dict(obstacles=(), start=(0.0, 0.0), yaw=0.0, walls=True, size=(3.0, 3.0), sources=()) -> dict:
    return {
        "format": "ens3.arena/1",
        "size": list(size),
        "walls": walls,
        "obstacles": list(obstacles),
        "sound_sources": list(sources),
        "start": {"position": list(start), "yaw_deg": yaw},
    }


def wall_ahead(x_face: float, width: float = 2.0) -> dict:
    """A wide box whose near face is the plane x = x_face."""
    return {"type": "box", "center": [x_face + 0.05, 0.0], "size": [0.1, width, 0.3], "yaw_deg": 0.0}


def test_every_builtin_arena_loads_and_the_robot_stands_at_its_start():
    assert set(arena_names()) == BUILTIN_ARENAS
    for name in sorted(BUILTIN_ARENAS):
        arena = load_arena(name)
        assert arena.name == name and arena.to_dict()["format"] == "ens3.arena/1"
        assert parse_arena(arena.to_dict()) == arena.__class__(**{**arena.__dict__, "name": "arena"})
        with Robot("amos-wd02", arena=name) as r:
            assert len(r.obstacle_bodies) == len(arena.obstacles) + (4 if arena.walls else 0)
            r.reset()
            position = r.base_position()
            assert np.allclose(position[:2], arena.start.position, atol=0.01)
            assert math.degrees(r.base_yaw()) == pytest.approx(arena.start.yaw_deg, abs=1.0)
    sound = load_arena("sound-source").sound_sources[0]
    assert sound.frequency_hz == 200.0 and sound.is_on(10.0)
    assert all(o.radius == pytest.approx(0.02) for o in load_arena("chair-legs").obstacles)


@pytest.mark.parametrize("x", [-0.25, 0.0, 0.25, 0.4])
def test_facing_into_the_deadlock_both_wd02_head_sensors_see_a_wall(x):
    """What makes `deadlock` the book's deadlock situation (docs/arenas.md): anywhere along its middle, facing in,
    both head sensors meet a wall within their 80 cm — both inputs are active, and only the even loop of the
    preprocessing decides which way to turn."""
    doc = load_arena("deadlock").to_dict()
    doc["start"] = {"position": [x, 0.0], "yaw_deg": 0.0}
    with Robot("amos-wd02", arena=parse_arena(doc), ir_noise=0.0) as r:
        right, left = r.reset()[:2]
    assert right > -1.0 and left > -1.0, (right, left)


def _with(change) -> dict:
    data = arena_dict(obstacles=[wall_ahead(0.6)])
    change(data)
    return data


REFUSALS = [
    (lambda d: d.update(format="ens3.arena/2"), r"format: unknown format 'ens3.arena/2'"),
    (lambda d: d.pop("format"), r"missing key 'format'"),
    (lambda d: d.pop("start"), r"missing key\(s\) 'start'"),
    (lambda d: d.update(colour="red"), r"unknown key\(s\) 'colour'"),
    (lambda d: d["obstacles"][0].update(mass=3), r"obstacles\[0\]: unknown key\(s\) 'mass'"),
    (lambda d: d["obstacles"][0].pop("yaw_deg"), r"obstacles\[0\]: missing key\(s\) 'yaw_deg'"),
    (lambda d: d["obstacles"][0].update(type="sphere"), r"obstacles\[0\].type: unknown obstacle type 'sphere'"),
    (lambda d: d.update(walls="yes"), r"walls: must be true or false, got \"yes\"$"),
    (lambda d: d.update(size=[0, 5, 6]), r"size: must be a list of 2 numbers, got \[0, 5, 6\]$"),
    (lambda d: d["start"].update(yaw_deg=None), r"start.yaw_deg: must be a number, got null$"),
    (lambda d: d.update(start=[]), r"start: must be an object, got a list$"),
    (lambda d: d.update(size=[3.0]), r"size: must be a list of 2 numbers"),
    (lambda d: d.update(size=[3.0, "3"]), r"size\[1\]: must be a number"),
    (lambda d: d.update(size=[3.0, True]), r"size\[1\]: must be a number"),
    (lambda d: d.update(size=[3.0, float("inf")]), r"size\[1\]: must be a finite number"),
    (lambda d: d["start"].update(yaw_deg=float("nan")), r"start.yaw_deg: must be a finite number"),
    (lambda d: d.update(size=[3.0, -3.0]), r"size\[1\]: must be positive"),
    (lambda d: d["obstacles"][0].update(size=[0.1, -2.0, 0.3]), r"obstacles\[0\].size\[1\]: must be positive"),
    (
        lambda d: d["obstacles"].append({"type": "cylinder", "center": [1.0, 1.0], "radius": -0.1, "height": 0.3}),
        r"obstacles\[1\].radius: must be positive",
    ),
    (
        lambda d: d["obstacles"].append({"type": "cylinder", "center": [1.45, 0.0], "radius": 0.1, "height": 0.3}),
        r"obstacles\[1\]: lies \(partly\) outside the 3 × 3 m arena",
    ),
    (lambda d: d["obstacles"][0].update(yaw_deg=90.0), r"obstacles\[0\]: lies \(partly\) outside"),
    (lambda d: d["start"].update(position=[1.6, 0.0]), r"start.position: \[1.6, 0.0\] is outside the arena"),
    (lambda d: d["start"].update(position=[0.7, 0.0]), r"start.position: \[0.7, 0.0\] is inside obstacles\[0\]"),
    (
        lambda d: d["start"].update(position=[0.5, 0.0]),
        r"is 0.100 m from obstacles\[0\]; the start must be at least 0.15 m",
    ),
    (lambda d: d["obstacles"][0].update(size=[0.1, 10**400, 0.3]), r"size\[1\]: must be a finite number, got a huge"),
    (
        lambda d: d["sound_sources"].append({"position": [0.0, 2.0], "frequency_hz": 200, "amplitude": 1, "on": []}),
        r"sound_sources\[0\].position: \[0.0, 2.0\] is outside the arena",
    ),
    (
        lambda d: d["sound_sources"].append({"position": [0.0, 1.0], "frequency_hz": 0, "amplitude": 1, "on": []}),
        r"sound_sources\[0\].frequency_hz: must be positive",
    ),
    (
        lambda d: d["sound_sources"].append({"position": [0, 1], "frequency_hz": 200, "amplitude": 1, "on": [[5, 2]]}),
        r"sound_sources\[0\].on\[0\]: must be \[t0, t1\] with t1 > t0",
    ),
    (lambda d: d.update(obstacles={}), r"obstacles: must be a list"),
]


@pytest.mark.parametrize("change, message", REFUSALS)
def test_bad_arenas_are_refused_naming_the_problem(change, message, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_with(change)))
    with pytest.raises(ArenaError, match=message) as info:
        load_arena(str(path))
    assert isinstance(info.value, Ens3Error) and str(path) in str(info.value)


def test_arena_files_that_are_not_arenas_are_refused(tmp_path):
    assert parse_arena(arena_dict(obstacles=[wall_ahead(0.6)])).obstacles[0].size == (0.1, 2.0, 0.3)
    with pytest.raises(ArenaError, match="no built-in arena named 'moon'; available: chair-legs, corner"):
        load_arena("moon")
    with pytest.raises(ArenaError, match=r"missing.json: no such arena file"):
        load_arena(str(tmp_path / "missing.json"))
    garbage = tmp_path / "garbage.json"
    for text, message in (
        ("{not json", "not valid JSON"),
        ("[" * 100_000 + "]" * 100_000, "not valid JSON"),
        ("[" + "9" * 5000 + "]", "not valid JSON"),
    ):
        garbage.write_text(text)
        with pytest.raises(ArenaError, match=message):
            load_arena(str(garbage))
    garbage.write_bytes(b'{"format": "ens3.arena/1" \xe9}')
    with pytest.raises(ArenaError, match=r"garbage.json: cannot read the arena file .*utf-8"):
        load_arena(str(garbage))
    garbage.write_text("[1, 2]")
    with pytest.raises(ArenaError, match="an arena must be a JSON object, got a list"):
        load_arena(str(garbage))
    with pytest.raises(ArenaError):
        Robot("amos-wd02", arena="moon")


def test_an_arena_file_is_read_whatever_its_name(tmp_path, monkeypatch):
    """A file that exists is an arena file even without a .json suffix or a folder; a built-in name still wins."""
    monkeypatch.chdir(tmp_path)
    Path("my-arena.txt").write_text(json.dumps(arena_dict(obstacles=[wall_ahead(0.6)])))
    Path("open").write_text("not an arena")
    assert load_arena("my-arena.txt").obstacles[0].size == (0.1, 2.0, 0.3)
    assert load_arena("open").obstacles == ()
    assert load_arena(arena_dict(obstacles=[wall_ahead(0.6)])).obstacles[0].size == (0.1, 2.0, 0.3)


# -- IR antenna sensors (SPEC §6) -----------------------------------------------------------------------------------


def expected_wall_reading(robot: Robot, x_face: float) -> np.ndarray:
    """The noise-free reading of each IR ray against the plane x = x_face, from the rays' pose and the mapping."""
    start, end = robot.ir.rays()
    direction = (end - start) / np.linalg.norm(end - start, axis=1, keepdims=True)
    distance = (x_face - start[:, 0]) / direction[:, 0]
    lo, hi = np.array([m.min_range for m in robot.ir.mounts]), np.array([m.max_range for m in robot.ir.mounts])
    return np.clip(1.0 - 2.0 * (distance - lo) / (hi - lo), -1.0, 1.0)


def test_wd02_head_sensors_read_a_wall_40_cm_ahead():
    sensor_x = 0.141  # the head sensors' mount: the head's front face, 14 cm ahead of the backbone joint
    x_face = sensor_x + 0.40
    arena = parse_arena(arena_dict(obstacles=[wall_ahead(x_face)]))
    with Robot("amos-wd02", arena=arena, ir_noise=0.0) as exact:
        readings = exact.reset()[:2]
        assert exact.sensor_names[:2] == ["ir_head_r", "ir_head_l"]
        assert np.allclose(readings, expected_wall_reading(exact, x_face), atol=1e-6)
        # along the rays at ±25°, 6° up, the wall is 0.40 / (cos 25° cos 6°) = 0.444 m away: 1 − 2 (0.444 − 0.10) /
        # 0.70 = 0.018 (standing level; the body's own pitch adds a little)
        assert np.allclose(
            readings, 1 - 2 * (0.40 / (math.cos(25 * DEG) * math.cos(6 * DEG)) - 0.10) / 0.70, atol=0.005
        )
    with Robot("amos-wd02", arena=arena, seed=5) as noisy:
        noisy.reset()
        samples = np.array([noisy.sensors()[:2] for _ in range(400)])
        expected = expected_wall_reading(noisy, x_face)
    assert np.allclose(samples.mean(axis=0), expected, atol=4 * 0.04 / math.sqrt(400))
    assert np.allclose(samples.std(axis=0), 0.04, rtol=0.2)  # 2 % of the range span in distance


def test_nothing_ahead_reads_minus_one_and_an_obstacle_right_front_raises_the_right_sensor():
    with Robot("amos-wd02", arena="open") as r:
        assert all(np.all(r.step(np.zeros(r.n_motors))[:2] == -1.0) for _ in range(20))
    # a post 30 cm along the right sensor's ray
    post = {
        "type": "cylinder",
        "center": [0.141 + 0.3 * math.cos(25 * DEG), -0.06 - 0.3 * math.sin(25 * DEG)],
        "radius": 0.05,
        "height": 0.3,
    }
    with Robot("amos-wd02", arena=parse_arena(arena_dict(obstacles=[post]))) as r:
        right, left = r.reset()[:2]
        assert right > 0.0 and left == -1.0
        assert right == pytest.approx(1 - 2 * (0.3 - 0.05 - 0.10) / 0.70, abs=0.2)


def test_a_wd06_leg_sensor_moves_with_its_leg():
    # a chair leg 15 cm straight ahead of the right front leg's sensor: the sensor looks 45° outward at thoracic 0
    # and turns toward the chair leg when the leg protracts
    chair_leg = {"type": "cylinder", "center": [0.091 + 0.15, -0.085], "radius": 0.02, "height": 0.45}
    with Robot("amos-wd06", arena=parse_arena(arena_dict(obstacles=[chair_leg])), ir_noise=0.0) as r:
        front_r = r.sensor_names.index("ir_front_r")
        assert r.sensor_names[:6] == [
            "ir_head_r",
            "ir_front_r",
            "ir_middle_r",
            "ir_head_l",
            "ir_front_l",
            "ir_middle_l",
        ]
        before = r.reset()[front_r]
        origin_before = r.ir.rays()[0][front_r]
        motors = np.zeros(r.n_motors)
        motors[[spec.name for spec in r.model.joints].index("thoracic_fr")] = 0.65  # ≈ +45°
        for _ in range(int(0.5 * r.rate_hz)):
            after = r.step(motors)[front_r]
        assert before == -1.0
        assert after > 0.0  # now ≈ 13 cm away
        assert np.linalg.norm(r.ir.rays()[0][front_r] - origin_before) > 0.005


def test_runs_with_noisy_sensors_are_deterministic_and_seeded():
    wall = {**wall_ahead(0.5), "size": [0.1, 2.0, 1.0]}  # tall: the random motors pitch the head sensors up and down
    arena = parse_arena(arena_dict(obstacles=[wall]))
    with Robot("amos-wd02", arena=arena, seed=3) as r:
        first = trajectory(r, seed=3)
        again = trajectory(r, seed=3)
        other_seed = trajectory(r, seed=4)
    with Robot("amos-wd02", arena=arena, seed=3) as fresh:
        fresh_run = trajectory(fresh, seed=None)
    assert np.array_equal(first, again) and np.array_equal(first, fresh_run)
    ir = first[:, :2]
    assert np.all(ir > -1.0) and np.ptp(ir, axis=0).min() > 0.05  # the sensors see the wall, noisily
    assert not np.array_equal(ir, other_seed[:, :2])
    assert np.array_equal(first[:, 2:], other_seed[:, 2:])  # the noise does not touch the physics


def _distances_casting_through_the_robot(r: Robot) -> np.ndarray:
    """The IR distances as first written: every ray that hits the robot is cast again from just beyond the hit."""
    p, c, ir = r._p, r._client, r.ir
    start, end = ir.rays()
    distance = np.full(len(ir.mounts), np.inf)
    for i, hit in enumerate(p.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=c)):
        if hit[0] < 0:
            continue
        d = hit[2] * ir._hi[i]
        for _ in range(8):
            if hit[0] != r.body:
                distance[i] = d
                break
            d += 1e-4
            if d >= ir._hi[i]:
                break
            frm = start[i] + (end[i] - start[i]) * (d / ir._hi[i])
            hit = p.rayTestBatch([frm.tolist()], [end[i].tolist()], physicsClientId=c)[0]
            if hit[0] < 0:
                break
            d += hit[2] * (ir._hi[i] - d)
    return distance


def test_the_fast_sensing_gives_the_same_bits_as_the_plain_one():
    """The optimisations of Robot.step (shared link and joint reads, IR casts through the robot only when something
    is behind it, servos re-sent only when their commands change) change no bit: WD06 walking among chair legs (its
    middle leg sensors look past the front legs), against the IR distances cast the plain way and a twin robot whose
    servos get every command again."""
    from tasks.controllers import ComposedController

    with Robot("amos-wd06", arena="chair-legs") as r, Robot("amos-wd06", arena="chair-legs") as twin:
        ctrl = ComposedController(r, "obstacle-avoidance")
        ctrl.reset(0)
        twin.reset(0)
        through = 0
        for _ in range(300):
            sensors = ctrl.step()
            twin._applied = None  # force re-sending every command
            assert np.array_equal(twin.step(ctrl.motors), sensors)
            assert np.array_equal(r.ir.distances(), _distances_casting_through_the_robot(r))
            first = r._p.rayTestBatch(*[x.tolist() for x in r.ir.rays()], physicsClientId=r._client)
            through += sum(hit[0] == r.body for hit in first)
        assert through > 10  # the shortcut was exercised (29 rays hit the robot first)
        assert np.array_equal(r.joint_angles(), twin.joint_angles())


def test_reset_in_an_arena_restores_the_start_pose_exactly():
    arena = parse_arena(arena_dict(obstacles=[wall_ahead(0.9)], start=(-0.4, 0.3), yaw=90.0))
    with Robot("amos-wd06", arena=arena, seed=1) as r:
        initial = r.reset()
        pose = r.base_pose()
        assert np.allclose(pose[0][:2], (-0.4, 0.3), atol=0.01)
        assert math.degrees(r.base_yaw()) == pytest.approx(90.0, abs=1.0)
        trajectory(r, seed=1, steps=75)
        assert not np.allclose(r.base_pose()[0], pose[0], atol=1e-4)
        assert np.array_equal(r.reset(), initial)
        assert all(np.array_equal(a, b) for a, b in zip(r.base_pose(), pose))


def test_reset_at_another_start_stands_the_machine_there_as_it_stands_at_its_own():
    arena = arena_dict(obstacles=[wall_ahead(0.9)], start=(-0.4, 0.3), yaw=90.0)
    elsewhere = (0.1, -0.2, 60.0)
    with (
        Robot("amos-wd02", arena=parse_arena(arena), seed=1) as r,
        Robot(
            "amos-wd02", arena=parse_arena(arena | {"start": {"position": [0.1, -0.2], "yaw_deg": 60.0}}), seed=1
        ) as built_there,
    ):
        assert r.start == pytest.approx((-0.4, 0.3, 90.0)) and built_there.start == pytest.approx(elsewhere)
        at_own = r.reset(2)
        (x, y, z), _ = r.base_pose()
        moved = r.reset(2, start=elsewhere)
        assert r.base_pose()[0] == pytest.approx((0.1, -0.2, z), abs=1e-4)  # it settled within 0.1 mm of its start
        assert math.degrees(r.base_yaw()) == pytest.approx(60.0, abs=0.01)
        assert np.array_equal(moved[r.n_ir :], at_own[r.n_ir :])  # the same posture: joint angles, upright
        built_there.reset(2)
        walk = np.array([r.step(np.full(r.n_motors, 0.5)) for _ in range(75)])
        for _ in range(75):
            built_there.step(np.full(r.n_motors, 0.5))
        assert np.allclose(r.base_position(), built_there.base_position(), atol=0.01)  # as if it had settled there
        assert np.array_equal(r.reset(2, start=elsewhere), moved)  # seeded and repeatable
        assert np.array_equal(np.array([r.step(np.full(r.n_motors, 0.5)) for _ in range(75)]), walk)
        assert np.array_equal(r.reset(2), at_own) and r.base_pose()[0] == pytest.approx((x, y, z), abs=1e-12)
        for bad in [(1.0, 2.0), ("a", 0.0, 0.0), (math.nan, 0.0, 0.0), 3.0]:
            with pytest.raises(SimulatorError, match="start must be"):
                r.reset(2, start=bad)


# -- the stereo auditory sensor (SPEC §6) -----------------------------------------------------------------------------

FS = 2000.0


def source(x: float, y: float = 0.0, on=((0.0, 3600.0),), frequency: float = 200.0, amplitude: float = 1.0) -> dict:
    return {"position": [x, y], "frequency_hz": frequency, "amplitude": amplitude, "on": [list(i) for i in on]}


def listen(robot: Robot, steps: int, motors=None, seed=None) -> np.ndarray:
    robot.reset(seed)
    blocks = []
    for i in range(steps):
        m = np.zeros(robot.n_motors) if motors is None else motors(i)
        robot.step(m)
        blocks.append(robot.auditory_block.copy())
    return np.concatenate(blocks)


def tone_at(samples: np.ndarray, frequency: float = 200.0) -> np.ndarray:
    """Complex amplitude (amplitude, phase of a cosine) of ``frequency`` in each column (a whole number of periods)."""
    t = np.arange(len(samples)) / FS
    return 2.0 * (np.exp(-2j * math.pi * frequency * t) @ samples) / len(samples)


def walking(robot: Robot):
    return lambda i: 0.6 * math.sin(2 * math.pi * 0.8 * i / robot.rate_hz) * np.ones(robot.n_motors)


def test_the_microphones_sit_on_the_fore_left_and_rear_right_legs_42_cm_apart():
    with Robot("amos-wd02", auditory=True) as r:
        right, left = r.auditory.mic_positions()
        assert r.auditory.names == ["mic_r", "mic_l"]
        assert right[0] < 0 and right[1] < 0 and left[0] > 0 and left[1] > 0  # rear right, fore left
        assert r.auditory.spacing() == pytest.approx(0.42, abs=0.005)
        motors = np.zeros(r.n_motors)
        motors[[spec.name for spec in r.model.joints].index("thoracic_fl")] = 0.5
        for _ in range(40):
            r.step(motors)
        right_after, left_after = r.auditory.mic_positions()
        assert np.linalg.norm(left_after - left) > 0.03 and np.linalg.norm(right_after - right) < 0.005
    with pytest.raises(SimulatorError, match="auditory"):
        _ = Robot("amos-wd02").auditory_block
    with pytest.raises(SimulatorError, match="full_level_m"):
        Robot("amos-wd02", auditory={"full_level_m": -1.0})
    too_high = parse_arena(arena_dict(sources=[{**source(0.4), "frequency_hz": 1500}], walls=False))
    with pytest.raises(SimulatorError, match=r"sound_sources\[0\] sounds at 1500 Hz, at or above half the microphones"):
        Robot("amos-wd02", arena=too_high, auditory=True)


def test_a_source_40_cm_ahead_is_louder_and_earlier_at_the_near_microphone():
    arena = parse_arena(arena_dict(sources=[source(0.4)], walls=False))
    with Robot("amos-wd02", arena=arena, auditory=True) as r:
        samples = listen(r, 75)  # 1 s = 2000 samples = 200 periods
        positions = r.auditory.mic_positions()
    d_far, d_near = np.hypot(positions[:, 0] - 0.4, positions[:, 1])  # right (rear right) is the far one
    far, near = tone_at(samples)
    assert abs(near) > abs(far) + 0.2
    assert abs(near) == pytest.approx(min(1.0, r.auditory.full_level_m / d_near), rel=0.03)
    assert abs(far) == pytest.approx(r.auditory.full_level_m / d_far, rel=0.03)
    delay = ((np.angle(near) - np.angle(far)) % (2 * math.pi)) / (2 * math.pi * 200.0)
    assert delay == pytest.approx((d_far - d_near) / 343.0, abs=0.1 / FS)


def test_a_source_that_is_off_gives_only_noise_and_switching_on_starts_the_tone():
    arena = parse_arena(arena_dict(sources=[source(0.4, on=[(0.5, 1.5)])], walls=False))
    with Robot("amos-wd02", arena=arena, auditory=True) as r:
        samples = listen(r, 150, walking(r))
    off, on = samples[:900], samples[1100:1900]  # before 0.45 s and from 0.55 s on (the sound travels ≈ 1 ms)
    assert np.all(np.abs(tone_at(off)) < 0.03) and np.all(np.std(off, axis=0) > 0.005)
    assert np.all(np.abs(tone_at(on)) > 0.3)
    assert np.all(np.abs(tone_at(samples[3100:])) < 0.03)  # off again after 1.5 s


def test_the_level_falls_with_distance():
    levels = []
    for distance in (0.4, 0.6, 0.8):
        arena = parse_arena(arena_dict(sources=[source(distance)], walls=False))
        with Robot("amos-wd02", arena=arena, auditory=True) as r:
            levels.append(np.abs(tone_at(listen(r, 75)))[1])  # the near (left) microphone
    assert levels[0] > levels[1] > levels[2]
    # r0 = 0.2 m: the near microphone is ≈ 0.25, 0.5 and 0.7 m from the source (Table 6.1: tests/test_controllers.py)
    assert levels[0] > 0.55 and levels[1] == pytest.approx(0.4, abs=0.05) and levels[2] < 0.33


@pytest.mark.parametrize("rate_hz, steps", [(75.0, 1), (75.0, 7), (75.0, 100), (60.0, 33)])
def test_the_sample_clock_runs_at_exactly_2_khz(rate_hz, steps):
    with Robot("amos-wd02", rate_hz=rate_hz, auditory=True) as r:
        r.reset()
        counts, times = [], []
        for _ in range(steps):
            r.step(np.zeros(r.n_motors))
            counts.append(len(r.auditory_block))
            times.append(r.auditory.times.copy())
    assert abs(sum(counts) - round(steps * FS / rate_hz)) <= 1
    assert set(counts) <= {math.floor(FS / rate_hz), math.ceil(FS / rate_hz)}
    t = np.concatenate(times)
    assert t[0] == 0.0 and np.allclose(np.diff(t), 1.0 / FS) and t[-1] < steps / rate_hz


def test_the_auditory_sensor_is_deterministic_and_its_motor_noise_follows_the_gait():
    arena = parse_arena(arena_dict(sources=[source(0.5, on=[(100.0, 200.0)])], walls=False))
    with Robot("amos-wd02", arena=arena, auditory={"quantize": True}, seed=2) as r:
        gait = walking(r)
        first = listen(r, 60, gait, seed=2)
        again = listen(r, 60, gait, seed=2)
        other = listen(r, 60, gait, seed=5)
        still = listen(r, 60)
    with Robot("amos-wd02", arena=arena, auditory={"quantize": True}, seed=2) as fresh:
        fresh_run = listen(fresh, 60, gait)
    assert np.array_equal(first, again) and np.array_equal(first, fresh_run)
    assert not np.array_equal(first, other)
    assert np.array_equal(first * 64, np.round(first * 64))  # 7 bits: steps of 1/64
    assert np.std(first) > 5 * np.std(still)  # the servos make the noise
    spectrum = np.abs(np.fft.rfft(first[:, 0]))
    assert spectrum[len(spectrum) // 2 :].sum() > 3 * spectrum[: len(spectrum) // 4].sum()  # high-frequency


# -- the Gymnasium environments ---------------------------------------------------------------------------------

gymnasium = pytest.importorskip("gymnasium")


def test_importing_registers_the_environments_without_loading_pybullet():
    code = (
        "import sys, yars_compat, gymnasium; assert 'pybullet' not in sys.modules; "
        "assert 'yars_compat.gym_env' not in sys.modules; "
        "env = gymnasium.make('ens3/AmosWD02-v0'); obs, info = env.reset(seed=0); assert obs.shape == (14,); "
        "env.close()"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    without_import = "import gymnasium; gymnasium.make('yars_compat:ens3/AmosWD06-v0').close()"  # docs/robots.md
    subprocess.run([sys.executable, "-c", without_import], check=True)


@pytest.mark.parametrize("env_id, sensors, motors", [("ens3/AmosWD02-v0", 14, 11), ("ens3/AmosWD06-v0", 28, 21)])
def test_the_environments_pass_the_gymnasium_checker(env_id, sensors, motors):
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(env_id)
    try:
        assert env.observation_space.shape == (sensors,) and env.action_space.shape == (motors,)
        assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_the_environment_rewards_forward_progress_and_truncates_after_the_episode_length():
    env = gymnasium.make("ens3/AmosWD02-v0", episode_steps=20, arena="sound-source", auditory=True)
    try:
        _obs, info = env.reset(seed=3)
        start, heading = info["position"], np.array([math.cos(info["yaw"]), math.sin(info["yaw"])])
        total, steps, truncated = 0.0, 0, False
        while not truncated:
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += reward
            steps += 1
            assert not terminated and info["auditory"].shape[1] == 2
        assert steps == 20 and info["time"] == pytest.approx(20 / 75)
        assert abs(info["yaw"]) < 0.3  # facing about +x, as the arena's start says
        assert total == pytest.approx(np.dot(info["position"] - start, heading), abs=1e-12)
        with pytest.raises(ValueError, match="reset options"):
            env.reset(options={"arena": "open"})
    finally:
        env.close()
    for bad in (True, math.inf, 2.5, 0):
        with pytest.raises(ValueError, match="episode_steps must be a positive integer"):
            gymnasium.make("ens3/AmosWD02-v0", episode_steps=bad)


def test_the_environment_terminates_upside_down():
    env = gymnasium.make("ens3/AmosWD06-v0")
    try:
        env.reset(seed=0)
        robot = env.unwrapped.robot
        position, _ = robot._p.getBasePositionAndOrientation(robot.body, physicsClientId=robot._client)
        robot._p.resetBasePositionAndOrientation(
            robot.body,
            (position[0], position[1], 0.2),
            robot._p.getQuaternionFromEuler((math.pi, 0.0, 0.0)),
            physicsClientId=robot._client,
        )
        _, _, terminated, truncated, _ = env.step(np.zeros(21, dtype=np.float32))
        assert terminated and not truncated
    finally:
        env.close()
