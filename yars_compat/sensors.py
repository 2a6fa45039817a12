"""IR antenna sensors (SPEC §6): rays cast with ``rayTestBatch`` from the links the sensors sit on.

Each sensor is a ray from a mount point on a link (position and direction in that link's URDF frame), so it moves
with the head or the leg it is mounted on. The distance d to the first thing the ray meets (the ground, walls and
obstacles; the robot's own body is transparent to its sensors) gets seeded Gaussian noise and is mapped linearly
onto [−1, 1]: +1 at the minimum range or nearer, −1 at the maximum range, and −1 when nothing is within range::

    reading = clip(1 − 2 (d + noise − d_min) / (d_max − d_min), −1, 1)

The noise's standard deviation is ``noise`` × (d_max − d_min) in distance, i.e. 2·``noise`` in reading units
(default 0.02: a standard deviation of 0.04, 2 % of the [−1, 1] scale). See docs/robots.md for the mounts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class IRMount:
    """One IR sensor: ``link`` (URDF link name), ``origin`` and unit ``direction`` in the link frame, range (m)."""

    name: str
    link: str
    origin: tuple[float, float, float]
    direction: tuple[float, float, float]
    min_range: float
    max_range: float


def _heading(deg: float) -> tuple[float, float, float]:
    return (math.cos(deg * _DEG), math.sin(deg * _DEG), 0.0)


# The head segments' front faces (link frame x of the front face) and half-widths, as in models.py.
_WD02_HEAD_FRONT, _WD02_HALF_WIDTH = 0.01 + 0.13, 0.075
_WD06_HEAD_FRONT, _WD06_HALF_WIDTH = 0.01 + 0.13, 0.06
HEAD_ANGLE_DEG = 25.0
# Leg sensors on the coxa's outer end, on its front face, looking forward and 30° outward when the thoracic joint is
# in the middle of its range (they turn with the thoracic joint); outward so that the middle legs' sensors look past
# the front legs.
LEG_OUTWARD_DEG = 30.0
_COXA_HALF_WIDTH, _WD06_COXA_LEN = 0.015, 0.025


def _head(name: str, front: float, half_width: float, side: int, lo: float, hi: float) -> IRMount:
    return IRMount(name, "head", (front + 0.001, side * (half_width - 0.015), 0.0), _heading(side * HEAD_ANGLE_DEG),
                   lo, hi)


def _leg(name: str, leg: str, side: int) -> IRMount:
    return IRMount(name, f"coxa_{leg}", (_COXA_HALF_WIDTH + 0.001, side * _WD06_COXA_LEN, 0.0),
                   _heading(side * LEG_OUTWARD_DEG),
                   0.04, 0.30)


IR_MOUNTS: dict[str, tuple[IRMount, ...]] = {
    # AMOS-WD02: two 10–80 cm sensors on the head at ±25° to the body axis, right first (antenna-2: I1 right, I2 left)
    "amos-wd02": (_head("ir_head_r", _WD02_HEAD_FRONT, _WD02_HALF_WIDTH, -1, 0.10, 0.80),
                  _head("ir_head_l", _WD02_HEAD_FRONT, _WD02_HALF_WIDTH, 1, 0.10, 0.80)),
    # AMOS-WD06: the right side first, then the left (antenna-6: I1–I3 right, I4–I6 left); on each side the 20–150 cm
    # head sensor, then the 4–30 cm sensors on the front and the middle leg
    "amos-wd06": (_head("ir_head_r", _WD06_HEAD_FRONT, _WD06_HALF_WIDTH, -1, 0.20, 1.50),
                  _leg("ir_front_r", "fr", -1), _leg("ir_middle_r", "mr", -1),
                  _head("ir_head_l", _WD06_HEAD_FRONT, _WD06_HALF_WIDTH, 1, 0.20, 1.50),
                  _leg("ir_front_l", "fl", 1), _leg("ir_middle_l", "ml", 1)),
}


class IRSensors:
    """The IR sensors of one robot in one PyBullet world."""

    def __init__(self, p, client: int, body: int, link_index: dict[str, int], mounts: tuple[IRMount, ...],
                 noise: float) -> None:
        self._p, self._client, self._body = p, client, body
        self.mounts = mounts
        self.names = [m.name for m in mounts]
        self.noise = float(noise)
        self._links = [link_index[m.link] for m in mounts]
        self._unique_links = sorted(set(self._links))
        self._origin = np.array([m.origin for m in mounts])
        self._direction = np.array([m.direction for m in mounts])
        self._lo = np.array([m.min_range for m in mounts])
        self._hi = np.array([m.max_range for m in mounts])

    def rays(self) -> tuple[np.ndarray, np.ndarray]:
        """World coordinates of each ray's start and end (at the maximum range) in the current pose."""
        p, c = self._p, self._client
        if not self.mounts:
            return np.zeros((0, 3)), np.zeros((0, 3))
        states = p.getLinkStates(self._body, self._unique_links, computeForwardKinematics=1, physicsClientId=c)
        frames = {}
        for link, state in zip(self._unique_links, states):
            frames[link] = (np.asarray(state[4]), np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3))
        start = np.empty((len(self.mounts), 3))
        end = np.empty_like(start)
        for i, link in enumerate(self._links):
            position, rotation = frames[link]
            start[i] = position + rotation @ self._origin[i]
            end[i] = start[i] + rotation @ self._direction[i] * self._hi[i]
        return start, end

    def distances(self) -> np.ndarray:
        """Noise-free distance (m) along each ray to the first thing it meets; ``inf`` when nothing is in range."""
        p, c = self._p, self._client
        if not self.mounts:
            return np.zeros(0)
        start, end = self.rays()
        distance = np.full(len(self.mounts), np.inf)
        hits = p.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=c)
        for i, hit in enumerate(hits):
            if hit[0] < 0:
                continue
            d = hit[2] * self._hi[i]
            # the robot's own body is transparent: cast again from just beyond the hit (rarely needed)
            for _ in range(8):
                if hit[0] != self._body:
                    distance[i] = d
                    break
                d += 1e-4
                if d >= self._hi[i]:
                    break
                frm = start[i] + (end[i] - start[i]) * (d / self._hi[i])
                hit = p.rayTestBatch([frm.tolist()], [end[i].tolist()], physicsClientId=c)[0]
                if hit[0] < 0:
                    break
                d += hit[2] * (self._hi[i] - d)
        return distance

    def read(self, rng: np.random.Generator) -> np.ndarray:
        """The readings in [−1, 1]; one normal draw per sensor from ``rng`` on every call (hit or not)."""
        d = self.distances()
        noise = rng.standard_normal(len(self.mounts)) * (self.noise * (self._hi - self._lo))
        measured = d + noise
        reading = 1.0 - 2.0 * (measured - self._lo) / (self._hi - self._lo)
        reading = np.where(np.isfinite(d) & (measured <= self._hi), reading, -1.0)
        return np.clip(reading, -1.0, 1.0)

    def expected(self, distance) -> np.ndarray:
        """The noise-free reading for given distances (m) per sensor."""
        d = np.asarray(distance, dtype=float)
        reading = 1.0 - 2.0 * (d - self._lo) / (self._hi - self._lo)
        return np.clip(np.where(np.isfinite(d) & (d <= self._hi), reading, -1.0), -1.0, 1.0)
