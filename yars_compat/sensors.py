"""IR antenna sensors (SPEC §6): rays cast with ``rayTestBatch`` from the links the sensors sit on.

Each sensor is a ray from a mount point on a link (position and direction in that link's URDF frame), so it moves
with the head or the leg it is mounted on. The distance d to the first thing the ray meets (the ground, walls and
obstacles; the robot's own body is transparent to its sensors) gets seeded Gaussian noise and is mapped linearly
onto [−1, 1]: +1 at the minimum range or nearer, −1 at the maximum range, and −1 when nothing is within range::

    reading = clip(1 − 2 (d + noise − d_min) / (d_max − d_min), −1, 1)

The noise's standard deviation is ``noise`` × (d_max − d_min) in distance, i.e. 2·``noise`` in reading units
(default 0.02: a standard deviation of 0.04, 2 % of the [−1, 1] scale). A sensor that *folds back* reads less again
nearer than its minimum range, linearly down to −1 at 0 m, as a Sharp triangulation sensor's output voltage does
below the distance of its peak; the machines as built saturate at +1 there. :func:`ir_mounts` builds a machine's
sensors, as built or with other angles (docs/robots.md).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ens3.errors import SimulatorError

_DEG = math.pi / 180.0
#: rayTestBatch's collisionFilterMask for "everything but the robot": PyBullet puts a multibody's links in collision
#: group 1 and static bodies (ground, walls, obstacles) in group 2
_NOT_ROBOT = -2


@dataclass(frozen=True)
class IRMount:
    """One IR sensor: ``link`` (URDF link name), ``origin`` and unit ``direction`` in the link frame, range (m);
    ``fold_back``: nearer than ``min_range`` the reading falls again (the module docstring)."""

    name: str
    link: str
    origin: tuple[float, float, float]
    direction: tuple[float, float, float]
    min_range: float
    max_range: float
    fold_back: bool = False


def _heading(deg: float, up_deg: float = 0.0) -> tuple[float, float, float]:
    """A unit direction ``deg`` to the left of the link's x axis, tilted ``up_deg`` above its xy plane."""
    flat = math.cos(up_deg * _DEG)
    return (flat * math.cos(deg * _DEG), flat * math.sin(deg * _DEG), math.sin(up_deg * _DEG))


# The head segments' front faces (link frame x of the front face) and half-widths, as in models.py.
_WD02_HEAD_FRONT, _WD02_HALF_WIDTH = 0.01 + 0.13, 0.075
_WD06_HEAD_FRONT, _WD06_HALF_WIDTH = 0.01 + 0.13, 0.06
# The head sensors' angle to either side of the body axis: SPEC §6's ±25° for WD02. The book gives no angle for WD06;
# ±15° sees a thin post ahead before the legs reach it and, with the leg sensors at 45°, still the obstacles beside
# (docs/robots-measurements.md, "AMOS-WD06 among chair legs").
WD02_HEAD_ANGLE_DEG, WD06_HEAD_ANGLE_DEG = 25.0, 15.0
# AMOS-WD02's head sensors look 6° up: walking backward the machine pitches nose-down by up to ≈ 9°, and level
# sensors then see the floor within their 80 cm as an obstacle, which keeps it walking backward
# (docs/robots-measurements.md).
WD02_HEAD_TILT_DEG = 6.0
# WD06's leg sensors sit on the coxa's outer end, on its front face, looking 45° outward from forward when the thoracic
# joint is in the middle of its range (they turn with the thoracic joint): the middle legs' sensors look past the front
# legs, and they see what the legs on their side will sweep into when the machine turns (docs/robots-measurements.md).
LEG_OUTWARD_DEG = 45.0
_COXA_HALF_WIDTH, _WD06_COXA_LEN = 0.015, 0.025


def _head(
    name: str, front: float, half_width: float, side: int, deg: float, lo: float, hi: float, up_deg: float, fold: bool
) -> IRMount:
    origin = (front + 0.001, side * (half_width - 0.015), 0.0)
    return IRMount(name, "head", origin, _heading(side * deg, up_deg), lo, hi, fold)


def _leg(name: str, leg: str, side: int, deg: float, fold: bool) -> IRMount:
    origin = (_COXA_HALF_WIDTH + 0.001, side * _WD06_COXA_LEN, 0.0)
    return IRMount(name, f"coxa_{leg}", origin, _heading(side * deg), 0.04, 0.30, fold)


def ir_mounts(
    model: str,
    *,
    head_angle_deg: float | None = None,
    head_tilt_deg: float | None = None,
    leg_angles_deg: tuple[float, float] | None = None,
    fold_back: bool = False,
) -> tuple[IRMount, ...]:
    """The IR sensors of ``model`` ("amos-wd02", "amos-wd06"; no other has any), as built, or with the head sensors
    ``head_angle_deg`` to either side of the body axis and tilted ``head_tilt_deg`` up, WD06's front and middle leg
    sensors ``leg_angles_deg`` outward, and every sensor folding back (``Robot(..., ir_mounts=...)``).

    AMOS-WD02: two 10–80 cm sensors on the head, right first (antenna-2: I1 right, I2 left). AMOS-WD06: the right
    side first, then the left (antenna-6: I1–I3 right, I4–I6 left); on each side the 20–150 cm head sensor, then
    the 4–30 cm sensors on the front and the middle leg."""
    if model == "amos-wd02":
        if leg_angles_deg is not None:
            raise SimulatorError("amos-wd02 has no leg sensors: leave leg_angles_deg out")
        deg = WD02_HEAD_ANGLE_DEG if head_angle_deg is None else float(head_angle_deg)
        up = WD02_HEAD_TILT_DEG if head_tilt_deg is None else float(head_tilt_deg)
        return tuple(
            _head(name, _WD02_HEAD_FRONT, _WD02_HALF_WIDTH, side, deg, 0.10, 0.80, up, fold_back)
            for name, side in (("ir_head_r", -1), ("ir_head_l", 1))
        )
    if model == "amos-wd06":
        deg = WD06_HEAD_ANGLE_DEG if head_angle_deg is None else float(head_angle_deg)
        up = 0.0 if head_tilt_deg is None else float(head_tilt_deg)
        front, middle = (LEG_OUTWARD_DEG, LEG_OUTWARD_DEG) if leg_angles_deg is None else map(float, leg_angles_deg)
        mounts: list[IRMount] = []
        for side, suffix in ((-1, "r"), (1, "l")):
            mounts += [
                _head(f"ir_head_{suffix}", _WD06_HEAD_FRONT, _WD06_HALF_WIDTH, side, deg, 0.20, 1.50, up, fold_back),
                _leg(f"ir_front_{suffix}", f"f{suffix}", side, front, fold_back),
                _leg(f"ir_middle_{suffix}", f"m{suffix}", side, middle, fold_back),
            ]
        return tuple(mounts)
    return ()


#: every machine's IR sensors as built
IR_MOUNTS: dict[str, tuple[IRMount, ...]] = {model: ir_mounts(model) for model in ("amos-wd02", "amos-wd06")}

#: links' world frames as :func:`link_frames` gives them: positions (L, 3), rotations (L, 3, 3), link id → row
LinkFrames = tuple[np.ndarray, np.ndarray, dict[int, int]]
#: one ray's result of PyBullet's rayTestBatch: object id (−1: nothing), link index, hit fraction, position, normal
RayHit = tuple[int, int, float, tuple[float, float, float], tuple[float, float, float]]


def link_frames(p: Any, client: int, body: int, links: Iterable[int], forward_kinematics: bool) -> LinkFrames:
    """World frames of ``links`` in one ``getLinkStates`` call: positions (L, 3), rotations (L, 3, 3) and a dict
    link id → row. Without ``forward_kinematics`` the frames are those the last physics step cached, which differ
    from the recomputed ones by up to 2e-5 m (and are stale after a ``restoreState``): the sensors use it on."""
    links = list(links)
    if not links:
        return np.zeros((0, 3)), np.zeros((0, 3, 3)), {}
    states = p.getLinkStates(
        body, links, computeForwardKinematics=1 if forward_kinematics else 0, physicsClientId=client
    )
    matrix = p.getMatrixFromQuaternion
    positions = np.array([state[4] for state in states])
    rotations = np.array([matrix(state[5]) for state in states]).reshape(-1, 3, 3)
    return positions, rotations, {link: k for k, link in enumerate(links)}


class IRSensors:
    """The IR sensors of one robot in one PyBullet world."""

    _row_source: dict[int, int] | None  # the links' rows that _rows was found for

    def __init__(
        self, p: Any, client: int, body: int, link_index: dict[str, int], mounts: tuple[IRMount, ...], noise: float
    ) -> None:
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
        self._hi_list: list[float] = self._hi.tolist()
        self._span = self._hi - self._lo
        self._sigma = self.noise * self._span
        self._fold = np.array([m.fold_back for m in mounts], dtype=bool)
        self._row_source, self._rows = None, np.zeros(0, dtype=np.intp)

    def rays(self, frames: LinkFrames | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World coordinates of each ray's start and end (at the maximum range) in the current pose.

        ``frames`` (positions (L, 3), rotations (L, 3, 3), row of each link id) are the links' world frames when the
        robot has already read them this step (:meth:`yars_compat.Robot.step`); otherwise they are computed here by
        forward kinematics."""
        if not self.mounts:
            return np.zeros((0, 3)), np.zeros((0, 3))
        if frames is None:
            frames = link_frames(self._p, self._client, self._body, self._unique_links, True)
        positions, rotations, row = frames
        rows = self._rows if row is self._row_source else self._rows_for(row)
        rotation = rotations[rows]
        start = positions[rows] + (rotation @ self._origin[:, :, None])[:, :, 0]
        end = start + (rotation @ self._direction[:, :, None])[:, :, 0] * self._hi[:, None]
        return start, end

    def _rows_for(self, row: dict[int, int]) -> np.ndarray:
        self._row_source, self._rows = row, np.array([row[link] for link in self._links], dtype=np.intp)
        return self._rows

    def distances(self, frames: LinkFrames | None = None) -> np.ndarray:
        """Noise-free distance (m) along each ray to the first thing it meets; ``inf`` when nothing is in range.

        The robot's own body is transparent: a ray that hits it is cast again from just beyond the hit, up to 8 times.
        Only rays that hit the robot first and have something else behind it need those casts (rare): whether they
        do is found by one cast that ignores the robot (``collisionFilterMask``: the robot's links are in collision
        group 1, the ground, walls and obstacles, all static, in group 2)."""
        p, c = self._p, self._client
        if not self.mounts:
            return np.zeros(0)
        start, end = self.rays(frames)
        hi = self._hi_list
        distance = [math.inf] * len(hi)
        hits = p.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=c)
        through = []
        for i, hit in enumerate(hits):
            if hit[0] < 0:
                continue
            if hit[0] != self._body:
                distance[i] = hit[2] * hi[i]
            else:
                through.append(i)
        if through:
            behind = p.rayTestBatch(
                start[through].tolist(), end[through].tolist(), collisionFilterMask=_NOT_ROBOT, physicsClientId=c
            )
            for i, hit in zip(through, behind):
                if hit[0] >= 0:  # something behind the robot's own links: find it as the casts from the hits do
                    distance[i] = self._cast_through(i, start[i], end[i], hits[i][2] * hi[i])
        return np.array(distance)

    def _cast_through(self, i: int, start: np.ndarray, end: np.ndarray, d: float) -> float:
        """The distance beyond the robot's own body, cast again from just beyond each hit (at most 8 casts; the
        eighth one's hit is not used, as before)."""
        p, c, hi = self._p, self._client, self._hi_list[i]
        for k in range(8):
            d += 1e-4
            if d >= hi:
                return math.inf
            frm = start + (end - start) * (d / hi)
            hit: RayHit = p.rayTestBatch([frm.tolist()], [end.tolist()], physicsClientId=c)[0]
            if hit[0] < 0:
                return math.inf
            d += hit[2] * (hi - d)
            if hit[0] != self._body and k < 7:
                return d
        return math.inf

    def read(self, rng: np.random.Generator, frames: LinkFrames | None = None) -> np.ndarray:
        """The readings in [−1, 1]; one normal draw per sensor from ``rng`` on every call (hit or not)."""
        d = self.distances(frames)
        noise = rng.standard_normal(len(self.mounts)) * self._sigma
        measured = d + noise
        reading = self._reading(measured)
        reading = np.where(np.isfinite(d) & (measured <= self._hi), reading, -1.0)
        return cast(np.ndarray, np.minimum(np.maximum(reading, -1.0), 1.0))

    def _reading(self, measured: np.ndarray) -> np.ndarray:
        """The linear map of measured distances onto the readings, before the range and the clipping."""
        reading: np.ndarray = 1.0 - 2.0 * (measured - self._lo) / self._span
        if self._fold.any():  # nearer than the minimum range, a folding sensor reads less again
            reading = np.where(self._fold & (measured < self._lo), -1.0 + 2.0 * measured / self._lo, reading)
        return reading

    def expected(self, distance: object) -> np.ndarray:
        """The noise-free reading for given distances (m) per sensor."""
        d = np.asarray(distance, dtype=float)
        return np.clip(np.where(np.isfinite(d) & (d <= self._hi), self._reading(d), -1.0), -1.0, 1.0)
