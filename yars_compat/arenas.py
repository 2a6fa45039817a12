"""Arenas for the walking machines: the JSON format ``ens3.arena/1``, its loader and the built-in arenas.

An arena is a flat rectangle of ``size`` = [x, y] metres centred on the world origin (it spans
−x/2 … +x/2 and −y/2 … +y/2), optionally walled, with static box and cylinder obstacles, sound
sources and the robot's start pose (the robot faces +x at yaw 0, counter-clockwise positive).
See docs/arenas.md. ``load_arena(name_or_path)`` refuses a bad file with an :class:`ArenaError`
naming the problem.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, NoReturn, overload

from ens3.errors import Ens3Error
from ens3.files import read_json

FORMAT = "ens3.arena/1"
BUILTIN_DIR = Path(__file__).with_name("arenas")
# The start position (the body's middle) must be this far from every obstacle: a check against starting inside or
# on top of one (about half the length of AMOS-WD02); that the whole machine fits is up to the arena.
START_CLEARANCE_M = 0.15
WALL_THICKNESS_M = 0.02
WALL_HEIGHT_M = 0.3


class ArenaError(Ens3Error):
    """An arena file or description is invalid (or no built-in arena has that name)."""


@dataclass(frozen=True)
class Box:
    center: tuple[float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0

    def footprint(self) -> list[tuple[float, float]]:
        """The four corners of the box seen from above."""
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        hx, hy = self.size[0] / 2, self.size[1] / 2
        return [
            (self.center[0] + c * dx - s * dy, self.center[1] + s * dx + c * dy)
            for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))
        ]

    def distance_to(self, point: Sequence[float]) -> float:
        """Distance (m) from a point on the ground to the box's footprint (0 inside)."""
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        dx, dy = point[0] - self.center[0], point[1] - self.center[1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ox, oy = max(abs(lx) - self.size[0] / 2, 0.0), max(abs(ly) - self.size[1] / 2, 0.0)
        return math.hypot(ox, oy)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "box", "center": list(self.center), "size": list(self.size), "yaw_deg": self.yaw_deg}


@dataclass(frozen=True)
class Cylinder:
    center: tuple[float, float]
    radius: float
    height: float

    def footprint(self) -> list[tuple[float, float]]:
        x, y, r = self.center[0], self.center[1], self.radius
        return [(x - r, y), (x + r, y), (x, y - r), (x, y + r)]

    def distance_to(self, point: Sequence[float]) -> float:
        return max(math.hypot(point[0] - self.center[0], point[1] - self.center[1]) - self.radius, 0.0)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "cylinder", "center": list(self.center), "radius": self.radius, "height": self.height}


@dataclass(frozen=True)
class SoundSource:
    position: tuple[float, float]
    frequency_hz: float
    amplitude: float
    on: tuple[tuple[float, float], ...]

    def is_on(self, t: float) -> bool:
        """Whether the source sounds at time ``t`` (s since reset): t0 ≤ t < t1 for one of its intervals."""
        return any(t0 <= t < t1 for t0, t1 in self.on)

    def to_dict(self) -> dict[str, Any]:
        return {
            "position": list(self.position),
            "frequency_hz": self.frequency_hz,
            "amplitude": self.amplitude,
            "on": [list(i) for i in self.on],
        }


@dataclass(frozen=True)
class Start:
    position: tuple[float, float]
    yaw_deg: float

    def to_dict(self) -> dict[str, Any]:
        return {"position": list(self.position), "yaw_deg": self.yaw_deg}


@dataclass(frozen=True)
class Arena:
    """A validated arena (see the module docstring for the frame)."""

    size: tuple[float, float]
    walls: bool
    obstacles: tuple[Box | Cylinder, ...]
    sound_sources: tuple[SoundSource, ...]
    start: Start
    name: str = "arena"

    def contains(self, point: Sequence[float], margin: float = 0.0) -> bool:
        return abs(point[0]) <= self.size[0] / 2 - margin + 1e-12 and abs(point[1]) <= self.size[1] / 2 - margin + 1e-12

    def wall_boxes(self) -> tuple[Box, ...]:
        """The four walls (when :attr:`walls`): thin boxes whose inner faces are the arena's edges."""
        if not self.walls:
            return ()
        x, y, t, h = self.size[0] / 2, self.size[1] / 2, WALL_THICKNESS_M, WALL_HEIGHT_M
        return (
            Box((x + t / 2, 0.0), (t, 2 * y + 2 * t, h)),
            Box((-x - t / 2, 0.0), (t, 2 * y + 2 * t, h)),
            Box((0.0, y + t / 2), (2 * x, t, h)),
            Box((0.0, -y - t / 2), (2 * x, t, h)),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "size": list(self.size),
            "walls": self.walls,
            "obstacles": [o.to_dict() for o in self.obstacles],
            "sound_sources": [s.to_dict() for s in self.sound_sources],
            "start": self.start.to_dict(),
        }


# -- validation -----------------------------------------------------------------------------------------------------


class _Check:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, problem: str) -> NoReturn:
        raise ArenaError(f"{self.source}: {where}: {problem}" if where else f"{self.source}: {problem}")

    def keys(self, where: str, value: object, required: set[str]) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(where, f"must be an object, got {_kind(value)}")
        missing = sorted(required - set(value))
        if missing:
            self.fail(where, f"missing key(s) {', '.join(map(repr, missing))}")
        unknown = sorted(set(value) - required)
        if unknown:
            self.fail(where, f"unknown key(s) {', '.join(map(repr, unknown))} (allowed: {', '.join(sorted(required))})")
        return value

    def number(self, where: str, value: object, positive: bool = False, non_negative: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(where, f"must be a number, got {_shown(value)}")
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any double
            number = math.inf
        if not math.isfinite(number):
            self.fail(where, f"must be a finite number, got {value if isinstance(value, float) else 'a huge integer'}")
        if positive and not number > 0:
            self.fail(where, f"must be positive, got {value}")
        if non_negative and number < 0:
            self.fail(where, f"must not be negative, got {value}")
        return number

    @overload
    def vector(self, where: str, value: object, n: Literal[2], **kw: bool) -> tuple[float, float]: ...
    @overload
    def vector(self, where: str, value: object, n: Literal[3], **kw: bool) -> tuple[float, float, float]: ...
    def vector(self, where: str, value: object, n: int, **kw: bool) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            self.fail(where, f"must be a list of {n} numbers, got {_shown(value)}")
        return tuple(self.number(f"{where}[{i}]", v, **kw) for i, v in enumerate(value))

    def list(self, where: str, value: object) -> list[Any]:
        if not isinstance(value, list):
            self.fail(where, f"must be a list, got {_kind(value)}")
        return value


def _shown(value: object) -> str:
    """``value`` as it reads in JSON (``null``, ``[0, 5]``, ``"3x3"``), or its repr if it is no JSON value."""
    try:
        return json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)


def _kind(value: object) -> str:
    """The JSON name of ``value``'s type (``a list``, ``null`` …), for "must be an object, got …"."""
    names = {
        dict: "an object",
        list: "a list",
        tuple: "a list",
        str: "a string",
        bool: "true or false",
        type(None): "null",
        int: "a number",
        float: "a number",
    }
    return names.get(type(value), type(value).__name__)


def parse_arena(data: object, source: str = "arena", name: str | None = None) -> Arena:
    """Validate a decoded ``ens3.arena/1`` document; ``source`` names it in error messages."""
    ck = _Check(source)
    if not isinstance(data, dict):
        ck.fail("", f"an arena must be a JSON object, got {_kind(data)}")
    if "format" not in data:
        ck.fail("", f"missing key 'format' (expected {FORMAT!r})")
    if data["format"] != FORMAT:
        ck.fail("format", f"unknown format {data['format']!r} (expected {FORMAT!r})")
    ck.keys("", data, {"format", "size", "walls", "obstacles", "sound_sources", "start"})
    size = ck.vector("size", data["size"], 2, positive=True)
    if not isinstance(data["walls"], bool):
        ck.fail("walls", f"must be true or false, got {_shown(data['walls'])}")
    half = (size[0] / 2, size[1] / 2)

    def inside(point: Sequence[float]) -> bool:
        return abs(point[0]) <= half[0] + 1e-9 and abs(point[1]) <= half[1] + 1e-9

    obstacles: list[Box | Cylinder] = []
    obstacle: Box | Cylinder
    for i, item in enumerate(ck.list("obstacles", data["obstacles"])):
        where = f"obstacles[{i}]"
        if not isinstance(item, dict):
            ck.fail(where, f"must be an object, got {_kind(item)}")
        kind = item.get("type")
        if kind == "box":
            ck.keys(where, item, {"type", "center", "size", "yaw_deg"})
            obstacle = Box(
                ck.vector(f"{where}.center", item["center"], 2),
                ck.vector(f"{where}.size", item["size"], 3, positive=True),
                ck.number(f"{where}.yaw_deg", item["yaw_deg"]),
            )
        elif kind == "cylinder":
            ck.keys(where, item, {"type", "center", "radius", "height"})
            obstacle = Cylinder(
                ck.vector(f"{where}.center", item["center"], 2),
                ck.number(f"{where}.radius", item["radius"], positive=True),
                ck.number(f"{where}.height", item["height"], positive=True),
            )
        else:
            ck.fail(f"{where}.type", f"unknown obstacle type {kind!r} (expected 'box' or 'cylinder')")
        if not all(inside(p) for p in obstacle.footprint()):
            ck.fail(
                where,
                f"lies (partly) outside the {size[0]:g} × {size[1]:g} m arena (which spans "
                f"±{half[0]:g} m in x and ±{half[1]:g} m in y)",
            )
        obstacles.append(obstacle)
    sources = []
    for i, item in enumerate(ck.list("sound_sources", data["sound_sources"])):
        where = f"sound_sources[{i}]"
        ck.keys(where, item, {"position", "frequency_hz", "amplitude", "on"})
        position = ck.vector(f"{where}.position", item["position"], 2)
        if not inside(position):
            ck.fail(f"{where}.position", f"{list(position)} is outside the arena")
        intervals = []
        for k, interval in enumerate(ck.list(f"{where}.on", item["on"])):
            t0, t1 = ck.vector(f"{where}.on[{k}]", interval, 2, non_negative=True)
            if not t1 > t0:
                ck.fail(f"{where}.on[{k}]", f"must be [t0, t1] with t1 > t0, got {[t0, t1]}")
            intervals.append((t0, t1))
        sources.append(
            SoundSource(
                position,
                ck.number(f"{where}.frequency_hz", item["frequency_hz"], positive=True),
                ck.number(f"{where}.amplitude", item["amplitude"], non_negative=True),
                tuple(intervals),
            )
        )
    start_d = ck.keys("start", data["start"], {"position", "yaw_deg"})
    start = Start(ck.vector("start.position", start_d["position"], 2), ck.number("start.yaw_deg", start_d["yaw_deg"]))
    if not inside(start.position):
        ck.fail("start.position", f"{list(start.position)} is outside the arena")
    for i, obstacle in enumerate(obstacles):
        gap = obstacle.distance_to(start.position)
        if gap < START_CLEARANCE_M:
            where_is = "is inside" if gap == 0 else f"is {gap:.3f} m from"
            ck.fail(
                "start.position",
                f"{list(start.position)} {where_is} obstacles[{i}]; the start must be at least "
                f"{START_CLEARANCE_M} m from every obstacle",
            )
    return Arena(size, data["walls"], tuple(obstacles), tuple(sources), start, name or source)


def arena_names() -> list[str]:
    """The built-in arenas."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.json"))


def load_arena(name_or_path: str | Path | Arena | dict[str, Any]) -> Arena:
    """A built-in arena by name (``open``, ``obstacles`` …), an ``ens3.arena/1`` JSON file, or such a document
    already decoded."""
    if isinstance(name_or_path, Arena):
        return name_or_path
    if isinstance(name_or_path, dict):
        return parse_arena(name_or_path)
    text = str(name_or_path)
    builtin = BUILTIN_DIR / f"{text}.json"
    if "/" not in text and builtin.is_file():  # a built-in name wins over a file of that name here
        path, name = builtin, text
    elif "/" in text or text.lower().endswith(".json") or Path(text).is_file():
        path, name = Path(text), Path(text).stem
    else:
        raise ArenaError(
            f"no built-in arena named {text!r}; available: {', '.join(arena_names())} "
            f"(or give the path of an arena .json file)"
        )
    return parse_arena(read_json(path, "arena file", ArenaError), str(path), name)
