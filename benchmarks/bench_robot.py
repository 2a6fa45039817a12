"""Simulation speed: AMOS-WD06 with its controller and all its sensors against bare PyBullet stepping.

    python benchmarks/bench_robot.py                  # 1500 control steps (20 s at 75 Hz), best and median of 5
    python benchmarks/bench_robot.py --steps 750 --repeats 3 --robot amos-wd02 --json

**Full**: ``ComposedController(robot, "obstacle-avoidance")`` on ``Robot("amos-wd06", arena="obstacles",
auditory=True)``: per control step the antenna preprocessing (``antenna-6``) on the six IR readings, the modular
controller every third step, the motors sent (``setJointMotorControl2`` with force and servo-speed limits), four
physics sub-steps, then all sensors: six IR rays (``rayTestBatch``), 21 joint angles, the upside-down detector and the
stereo auditory sensor (≈ 27 samples at 2 kHz, tone and motor noise).

**Bare**: the same model in the same arena (a second ``Robot`` built identically), stepped with plain PyBullet calls
only: the joint targets the full run commanded, recorded step by step and replayed with one
``setJointMotorControlArray`` (position control, the same forces; it has no servo-speed argument) and the same four
``stepSimulation`` calls, no sensors and no networks. Also shown: the same replay with ``setJointMotorControl2`` per
joint and the servo speed (the robot's exact motor physics).

The figure of merit is full / bare (the goal: ≤ 1.3). The machine is shared: timings are noisy, so each
variant runs ``--repeats`` times, interleaved, and the best and the median are reported.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from tasks.controllers import ComposedController  # noqa: E402
from yars_compat.robot import Robot  # noqa: E402


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _since(start: tuple[float, float]) -> tuple[float, float]:
    wall, cpu = _clock()
    return wall - start[0], cpu - start[1]


def full_run(ctrl: ComposedController, steps: int, record: np.ndarray | None = None) -> tuple[float, float]:
    r = ctrl.robot
    ctrl.reset(0)
    start = _clock()
    if record is None:
        for _ in range(steps):
            ctrl.step()
    else:
        for t in range(steps):
            ctrl.step()
            record[t] = ctrl.motors
    elapsed = _since(start)
    assert not r.upside_down()
    return elapsed


def bare_run(r: Robot, targets: np.ndarray, per_joint: bool = False) -> tuple[float, float]:
    p, c, body = r._p, r._client, r.body
    joints = [int(j) for j in r.joint_indices]
    forces = [float(spec.effort) for spec in r.model.joints]
    speeds = [float(spec.velocity) for spec in r.model.joints]
    substeps = r.substeps
    rows = targets.tolist()
    r.reset(0)
    start = _clock()
    if per_joint:
        mode = p.POSITION_CONTROL
        for row in rows:
            for j, target, force, speed in zip(joints, row, forces, speeds):
                p.setJointMotorControl2(
                    body, j, mode, targetPosition=target, force=force, maxVelocity=speed, physicsClientId=c
                )
            for _ in range(substeps):
                p.stepSimulation(physicsClientId=c)
    else:
        for row in rows:
            p.setJointMotorControlArray(
                body, joints, p.POSITION_CONTROL, targetPositions=row, forces=forces, physicsClientId=c
            )
            for _ in range(substeps):
                p.stepSimulation(physicsClientId=c)
    return _since(start)


def measure(robot: str = "amos-wd06", arena: str = "obstacles", steps: int = 1500, repeats: int = 5) -> dict:
    with Robot(robot, arena=arena, auditory=True) as full, Robot(robot, arena=arena) as bare:
        ctrl = ComposedController(full, "obstacle-avoidance")
        motors = np.empty((steps, full.n_motors))
        full_run(ctrl, min(steps, 150))  # warm up (numba kernels, caches)
        full_run(ctrl, steps, motors)
        targets = full.targets_for(np.clip(motors, -1.0, 1.0))
        times = {"full": [], "bare": [], "bare_per_joint": []}
        for _ in range(repeats):
            times["full"].append(full_run(ctrl, steps))
            times["bare"].append(bare_run(bare, targets))
            times["bare_per_joint"].append(bare_run(bare, targets, per_joint=True))
        rate = full.rate_hz
    out = {"robot": robot, "arena": arena, "steps": steps, "repeats": repeats, "rate_hz": rate}
    wall = {key: [w for w, _ in values] for key, values in times.items()}
    cpu = {key: [c for _, c in values] for key, values in times.items()}
    for key, values in wall.items():
        out[key] = {
            "best_ms_per_step": 1e3 * min(values) / steps,
            "median_ms_per_step": 1e3 * statistics.median(values) / steps,
            "best_cpu_ms_per_step": 1e3 * min(cpu[key]) / steps,
            "best_steps_per_s": steps / min(values),
            "realtime_factor": steps / rate / min(values),
        }
    out["overhead_best"] = min(wall["full"]) / min(wall["bare"])
    out["overhead_median"] = statistics.median(wall["full"]) / statistics.median(wall["bare"])
    out["overhead_cpu_best"] = min(cpu["full"]) / min(cpu["bare"])
    out["overhead_vs_per_joint_best"] = min(wall["full"]) / min(wall["bare_per_joint"])
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="amos-wd06", choices=("amos-wd02", "amos-wd06"))
    ap.add_argument("--arena", default="obstacles")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    res = measure(args.robot, args.arena, args.steps, args.repeats)
    if args.json:
        print(json.dumps(res, indent=1))
        return
    print(
        f"{res['robot']} in {res['arena']}, {res['steps']} control steps at {res['rate_hz']:g} Hz, "
        f"best / median of {res['repeats']}"
    )
    print(
        "  variant                            ms/step (best)  ms/step (median)  CPU ms/step (best)  steps/s (best)"
        "  × real time"
    )
    names = {
        "full": "controller + all sensors",
        "bare": "bare (setJointMotorControlArray)",
        "bare_per_joint": "bare (setJointMotorControl2)",
    }
    for key, label in names.items():
        v = res[key]
        print(
            f"  {label:<34} {v['best_ms_per_step']:8.3f}        {v['median_ms_per_step']:8.3f}          "
            f"{v['best_cpu_ms_per_step']:8.3f}          {v['best_steps_per_s']:8.0f}       "
            f"{v['realtime_factor']:6.1f}"
        )
    print(
        f"  overhead full / bare: {res['overhead_best']:.2f}× (best wall), {res['overhead_median']:.2f}× (median "
        f"wall), {res['overhead_cpu_best']:.2f}× (best CPU time); against the per-joint replay "
        f"{res['overhead_vs_per_joint_best']:.2f}× (goal ≤ 1.3×)"
    )


if __name__ == "__main__":
    main()
