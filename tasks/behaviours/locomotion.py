"""Walking, measured: speed against the VRN input (Fig. 5.33), the gait, turning on the spot and walking backward
(Fig. 6.16), and how much the trunk rocks.

- :func:`speed_vs_y`: ``ComposedController(robot, "forward")`` with both inputs set to y (I1 = I2 = y feed the
  VRNs' y inputs directly; y = −1 walks forward, +1 backward); speed = net displacement of the body's middle over
  ``seconds`` after a settling second, and its component along the heading at the end of that second.
- :func:`gait`: foot contacts every control step walking forward: each foot's duty factor (the fraction of steps in
  contact) and its phase against the first foot (front right): the phase of its contact signal's Fourier component
  at the gait frequency (from the upward zero crossings of the front right thoracic command).
- :func:`turning`: ``left``, ``right``, ``backward`` and ``forward`` on bare ground: heading change, turning rate,
  net displacement and the distance along the start heading.
- :func:`body_pitch`: the trunk's pitch (nose up +) walking forward, backward and turning: its largest nose-up and
  nose-down values and its standard deviation, with each foot's duty factor.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np

from tasks.behaviours.machine import Machine, machine

Y_VALUES = (0.0, -0.2, -0.4, -0.6, -0.8, -1.0, 0.2, 0.4, 0.6, 0.8, 1.0)
#: the book's Fig. 5.33 (AMOS-WD02): forward speed (m/s) at |y|
BOOK_SPEED = {0.2: 0.027, 1.0: 0.127}
#: WD02 trot: diagonal pairs; WD06 tripods (right front, left middle, right hind) and (left front, right middle,
#: left hind), as foot names
PHASE_GROUPS = {"amos-wd02": (("fr", "hl"), ("hr", "fl")), "amos-wd06": (("fr", "ml", "hr"), ("fl", "mr", "hl"))}


def heading(yaw: float) -> np.ndarray:
    """The unit vector of heading ``yaw`` (rad) in the floor plane."""
    return np.array([math.cos(yaw), math.sin(yaw)])


def speed_vs_y(
    robot: str | Machine, ys: Sequence[float] = Y_VALUES, seconds: float = 10.0, settle: float = 1.0, seed: int = 0
) -> list[dict[str, Any]]:
    """Fig. 5.33: for each y, both VRN y inputs at y; net displacement over ``seconds`` after ``settle``."""
    m = machine(robot)
    rows = []
    with m.build(seed) as r:
        ctrl = m.controller(r, "forward")
        for y in ys:
            ctrl.reset(seed)
            ctrl.inputs = np.array([y, y], dtype=float)
            for _ in range(int(round(settle * r.rate_hz))):
                ctrl.step()
            p0, yaw0 = r.base_position()[:2].copy(), r.base_yaw()
            for _ in range(int(round(seconds * r.rate_hz))):
                ctrl.step()
            d = r.base_position()[:2] - p0
            turn = (r.base_yaw() - yaw0 + math.pi) % (2 * math.pi) - math.pi
            rows.append(
                {
                    "y": float(y),
                    "speed_mps": float(np.linalg.norm(d)) / seconds,
                    "forward_mps": float(d @ heading(yaw0)) / seconds,
                    "heading_change_deg": math.degrees(turn),
                }
            )
    return rows


def gait(robot: str | Machine, seconds: float = 10.0, settle: float = 1.0, seed: int = 0) -> dict[str, Any]:
    """Duty factor and relative phase (deg, against the first foot) of every foot walking forward."""
    m = machine(robot)
    with m.build(seed) as r:
        ctrl = m.controller(r, "forward")
        ctrl.reset(seed)
        for _ in range(int(round(settle * r.rate_hz))):
            ctrl.step()
        n = int(round(seconds * r.rate_hz))
        contacts = np.empty((n, len(r.foot_links)))
        command = np.empty(n)
        p0 = r.base_position()[:2].copy()
        for t in range(n):
            ctrl.step()
            contacts[t] = r.foot_contacts()
            command[t] = ctrl.motors[0]
        speed = float(np.linalg.norm(r.base_position()[:2] - p0)) / seconds
        feet = [name.removeprefix("foot_") for name in r.model.feet]
        rate = r.rate_hz
    # the gait frequency from the upward zero crossings of the front right thoracic command
    up = np.flatnonzero((command[:-1] < 0.0) & (command[1:] >= 0.0))
    f0 = (len(up) - 1) * rate / float(up[-1] - up[0]) if len(up) > 1 else 0.0
    times = np.arange(n) / rate
    phase = np.angle(((contacts - contacts.mean(axis=0)) * np.exp(-2j * math.pi * f0 * times)[:, None]).sum(axis=0))
    relative = (phase - phase[0] + math.pi) % (2 * math.pi) - math.pi
    return {
        "feet": feet,
        "frequency_hz": f0,
        "cycle_s": 1.0 / f0 if f0 else math.inf,
        "duty_factor": [float(v) for v in contacts.mean(axis=0)],
        "phase_deg": [float(math.degrees(v)) for v in relative],
        "speed_mps": speed,
    }


def phase_difference(g: Mapping[str, Any], a: str, b: str) -> float:
    """|phase(a) − phase(b)| in degrees, 0 … 180."""
    i, j = g["feet"].index(a), g["feet"].index(b)
    return cast(float, abs((g["phase_deg"][i] - g["phase_deg"][j] + 180.0) % 360.0 - 180.0))


def group_difference(g: Mapping[str, Any], a: Sequence[str], b: Sequence[str]) -> float:
    """Phase difference (deg, 0 … 180) between the circular mean phases of two groups of feet."""

    def mean(group: Sequence[str]) -> float:
        return np.angle(sum(np.exp(1j * math.radians(g["phase_deg"][g["feet"].index(f)])) for f in group))

    return abs(math.degrees((mean(a) - mean(b) + math.pi) % (2 * math.pi) - math.pi))


def turning(robot: str | Machine, seconds: float = 10.0, seed: int = 0) -> dict[str, dict[str, Any]]:
    """Fig. 6.16: turning left, right and walking backward on bare ground."""
    m = machine(robot)
    out = {}
    for controller in ("left", "right", "backward", "forward"):
        res = m.simulate(controller, seconds=seconds, seed=seed)
        s = res.summary()
        d = res.trajectory[-1, :2] - res.trajectory[0, :2]
        out[controller] = {
            "heading_change_deg": s["heading_change_deg"],
            "turn_rate_dps": s["heading_change_deg"] / s["seconds"],
            "displacement_m": s["displacement_m"],
            "along_start_heading_m": float(d @ heading(res.trajectory[0, 2])),
            "speed_mps": s["mean_speed_mps"],
            "final_pose": s["final_pose"],
        }
    return out


def body_pitch(
    robot: str | Machine, seconds: float = 9.0, settle: float = 1.0, seed: int = 0
) -> dict[str, dict[str, Any]]:
    """The trunk's pitch (deg, nose up +) walking forward, backward, left, right on bare ground."""
    m = machine(robot)
    out = {}
    with m.build(seed) as r:
        for controller in ("forward", "backward", "left", "right"):
            ctrl = m.controller(r, controller)
            ctrl.reset(seed)
            for _ in range(int(round(settle * r.rate_hz))):
                ctrl.step()
            n = int(round(seconds * r.rate_hz))
            pitch, feet = np.empty(n), np.empty((n, len(r.foot_links)))
            for t in range(n):
                ctrl.step()
                pitch[t] = math.degrees(r.base_pitch())
                feet[t] = r.foot_contacts()
            out[controller] = {
                "nose_up_max_deg": float(pitch.max()),
                "nose_down_max_deg": float(-pitch.min()),
                "std_deg": float(pitch.std()),
                "duty_factor": [float(v) for v in feet.mean(axis=0)],
            }
    return out
