"""The walking machines as URDF, generated from a few numbers (SPEC §7); no binary assets.

Frame: x forward, y left, z up; metres, kilograms, radians. The root link is the trunk (hind
segment); its link frame sits on the backbone joint, which is the middle of the body. Every
active joint is listed in :attr:`Model.joints` in motor order (the order of the book's modular
controller: thoracic front-right, hind-right, front-left, hind-left; basal in the same leg order;
backbone; tail). Sign conventions, the same on both sides of the body: thoracic positive =
protraction (foot forward), basal positive = elevation (foot up), backbone positive = head turns
left (WD02) or tips up (WD06), tail pan positive = counter-clockwise from above (the tip, behind the
body, to the right), tail tilt positive = tail tip up.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ens3.errors import SimulatorError
from ens3.files import write_text

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class JointSpec:
    """One active (position-controlled) joint."""

    name: str
    parent: str
    child: str
    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    effort: float
    velocity: float


@dataclass(frozen=True)
class Model:
    """A generated walking machine: its URDF text and what the simulator needs to know."""

    name: str
    urdf: str
    joints: tuple[JointSpec, ...]
    feet: tuple[str, ...]
    total_mass: float
    foot_friction: float
    dimensions: tuple[float, float, float]
    meta: dict[str, Any] = field(default_factory=dict)

    def urdf_path(self) -> Path:
        """The URDF written once to a per-user cache file named by its content hash."""
        digest = hashlib.sha256(self.urdf.encode()).hexdigest()[:16]
        directory = Path(tempfile.gettempdir()) / f"ens3-yars-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{self.name}-{digest}.urdf"
        if not path.exists():
            write_text(path, self.urdf)
        return path


class _Builder:
    def __init__(self, name: str) -> None:
        self.name = name
        self.parts: list[str] = []
        self.joints: list[JointSpec] = []
        self.mass = 0.0

    @staticmethod
    def _v(values: Iterable[float]) -> str:
        return " ".join(repr(float(v)) for v in values)

    def link(
        self,
        name: str,
        mass: float,
        inertia: tuple[float, float, float],
        com: tuple[float, float, float] = (0.0, 0.0, 0.0),
        rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
        shapes: Sequence[str] = (),
        friction: float | None = None,
        color: str = "0.6 0.6 0.6 1",
    ) -> None:
        self.mass += mass
        ixx, iyy, izz = inertia
        body = [
            f'<link name="{name}">',
            (
                f'<inertial><origin xyz="{self._v(com)}" rpy="{self._v(rpy)}"/><mass value="{mass!r}"/>'
                f'<inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/></inertial>'
            ),
        ]
        for shape in shapes:
            body.append(f'<visual>{shape}<material name="{name}-m"><color rgba="{color}"/></material></visual>')
            body.append(f"<collision>{shape}</collision>")
        if friction is not None:
            body.append(f'<contact><lateral_friction value="{friction!r}"/></contact>')
        body.append("</link>")
        self.parts.append("".join(body))

    def box(self, size: tuple[float, float, float], xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
        return f'<origin xyz="{self._v(xyz)}" rpy="0 0 0"/><geometry><box size="{self._v(size)}"/></geometry>'

    def cylinder(
        self, radius: float, length: float, xyz: tuple[float, float, float], rpy: tuple[float, float, float]
    ) -> str:
        return (
            f'<origin xyz="{self._v(xyz)}" rpy="{self._v(rpy)}"/>'
            f'<geometry><cylinder radius="{radius!r}" length="{length!r}"/></geometry>'
        )

    def sphere(self, radius: float, xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
        return f'<origin xyz="{self._v(xyz)}" rpy="0 0 0"/><geometry><sphere radius="{radius!r}"/></geometry>'

    def revolute(self, spec: JointSpec) -> None:
        self.joints.append(spec)
        self.parts.append(
            f'<joint name="{spec.name}" type="revolute"><parent link="{spec.parent}"/><child link="{spec.child}"/>'
            f'<origin xyz="{self._v(spec.origin)}" rpy="0 0 0"/><axis xyz="{self._v(spec.axis)}"/>'
            f'<limit lower="{spec.lower!r}" upper="{spec.upper!r}" effort="{spec.effort!r}" '
            f'velocity="{spec.velocity!r}"/>'
            f"</joint>"
        )

    def fixed(self, name: str, parent: str, child: str, origin: tuple[float, float, float]) -> None:
        self.parts.append(
            f'<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{self._v(origin)}" rpy="0 0 0"/></joint>'
        )

    def text(self) -> str:
        return f'<?xml version="1.0"?>\n<robot name="{self.name}">\n' + "\n".join(self.parts) + "\n</robot>\n"


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy * sy + sz * sz) / 12.0, m * (sx * sx + sz * sz) / 12.0, m * (sx * sx + sy * sy) / 12.0)


def _rod_inertia(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Solid cylinder about its own frame (axis z)."""
    side = m * (3.0 * r * r + length * length) / 12.0
    return (side, side, m * r * r / 2.0)


# Servo speed (no load) used as the joint velocity limit: ≈ 60° in 0.17 s, typical of the hobby
# servos of the AMOS family.
_SERVO_SPEED = 6.0
_FOOT_RADIUS = 0.012
_FOOT_FRICTION = 1.0


def _leg(
    b: _Builder,
    leg: str,
    parent: str,
    hip: tuple[float, float, float],
    side: int,
    thoracic: float,
    basal: float,
    effort: float,
    coxa_len: float,
    foot: tuple[float, float],
    masses: tuple[float, float, float],
    distal: tuple[float, float] | None = None,
    tibia: tuple[float, float] | None = None,
) -> None:
    """A leg on the ``side`` (+1 left, −1 right) of ``parent``: thoracic about the vertical axis, basal about the
    horizontal axis along the body, optionally a distal (femur-tibia) joint parallel to the basal one whose positive
    sense is flexion (tibia tip down). ``foot`` is (outward, down) from the basal joint to the foot centre, or to the
    distal joint when there is one; ``tibia`` is (outward, down) from the distal joint to the foot centre at distal
    angle 0 (the tibia continuing the femur)."""
    m_coxa, m_leg, m_foot = masses
    coxa, femur, foot_link = f"coxa_{leg}", f"femur_{leg}", f"foot_{leg}"
    # thoracic: protraction (foot forward) is +z on the right side (leg along −y), −z on the left
    b.revolute(
        JointSpec(
            f"thoracic_{leg}", parent, coxa, hip, (0.0, 0.0, -float(side)), -thoracic, thoracic, effort, _SERVO_SPEED
        )
    )
    cw = 0.03
    b.link(
        coxa,
        m_coxa,
        _box_inertia(m_coxa, cw, coxa_len, cw),
        com=(0.0, side * coxa_len / 2, 0.0),
        shapes=[b.box((cw, coxa_len, cw), (0.0, side * coxa_len / 2, 0.0))],
        color="0.2 0.2 0.2 1",
    )
    # basal: elevation (foot up) is −x on the right, +x on the left
    b.revolute(
        JointSpec(
            f"basal_{leg}",
            coxa,
            femur,
            (0.0, side * coxa_len, 0.0),
            (float(side), 0.0, 0.0),
            -basal,
            basal,
            effort,
            _SERVO_SPEED,
        )
    )

    def segment(link: str, mass: float, out: float, down: float) -> None:
        dy, dz = side * out, -down
        length = math.hypot(dy, dz)
        roll = math.atan2(dy, -dz)
        mid = (0.0, dy / 2, dz / 2)
        b.link(
            link,
            mass,
            _rod_inertia(mass, 0.01, length),
            com=mid,
            rpy=(roll, 0.0, 0.0),
            shapes=[b.cylinder(0.01, length, mid, (roll, 0.0, 0.0))],
            color="0.85 0.5 0.1 1",
        )

    if distal is None:
        segment(femur, m_leg, *foot)
        end_link, end = femur, foot
    else:
        assert tibia is not None
        segment(femur, m_leg / 2, *foot)
        b.revolute(
            JointSpec(
                f"distal_{leg}",
                femur,
                f"tibia_{leg}",
                (0.0, side * foot[0], -foot[1]),
                (-float(side), 0.0, 0.0),
                distal[0],
                distal[1],
                effort,
                _SERVO_SPEED,
            )
        )
        segment(f"tibia_{leg}", m_leg / 2, *tibia)
        end_link, end = f"tibia_{leg}", tibia
    b.fixed(f"foot_{leg}_fixed", end_link, foot_link, (0.0, side * end[0], -end[1]))
    b.link(
        foot_link,
        m_foot,
        (0.4 * m_foot * _FOOT_RADIUS**2,) * 3,
        shapes=[b.sphere(_FOOT_RADIUS)],
        friction=_FOOT_FRICTION,
        color="0.1 0.1 0.1 1",
    )


def _tail(b: _Builder, parent: str, origin: tuple[float, float, float], masses: tuple[float, float]) -> None:
    m_base, m_tail = masses
    b.revolute(
        JointSpec("tail_pan", parent, "tail_base", origin, (0.0, 0.0, 1.0), -45 * _DEG, 45 * _DEG, 0.2, _SERVO_SPEED)
    )
    b.link(
        "tail_base",
        m_base,
        _box_inertia(m_base, 0.02, 0.02, 0.02),
        shapes=[b.box((0.02, 0.02, 0.02))],
        color="0.2 0.2 0.2 1",
    )
    # the tail points along −x, so a rotation about +y raises its tip
    b.revolute(
        JointSpec(
            "tail_tilt",
            "tail_base",
            "tail",
            (-0.01, 0.0, 0.0),
            (0.0, 1.0, 0.0),
            -45 * _DEG,
            45 * _DEG,
            0.2,
            _SERVO_SPEED,
        )
    )
    length = 0.12
    b.link(
        "tail",
        m_tail,
        _rod_inertia(m_tail, 0.008, length),
        com=(-length / 2, 0.0, 0.0),
        rpy=(0.0, math.pi / 2, 0.0),
        shapes=[b.cylinder(0.008, length, (-length / 2, 0.0, 0.0), (0.0, math.pi / 2, 0.0))],
        color="0.2 0.2 0.2 1",
    )


def amos_wd02() -> Model:
    """AMOS-WD02 (SPEC §7): 28 × 30 × 14 cm without tail, 3.3 kg, 4 legs × 2 DOF, backbone on the vertical axis,
    2-DOF tail; 11 active joints."""
    b = _Builder("amos-wd02")
    body_z, body_h, body_w, seg_len, gap = 0.105, 0.07, 0.15, 0.13, 0.02
    # The root link frame is the backbone joint at the body's middle, at body height.
    m_trunk, m_head = 1.3, 1.1
    trunk_c = (-(gap / 2 + seg_len / 2), 0.0, 0.0)
    b.link(
        "trunk",
        m_trunk,
        _box_inertia(m_trunk, seg_len, body_w, body_h),
        com=trunk_c,
        shapes=[b.box((seg_len, body_w, body_h), trunk_c)],
        color="0.3 0.5 0.8 1",
    )
    b.revolute(
        JointSpec(
            "backbone", "trunk", "head", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), -45 * _DEG, 45 * _DEG, 2.1, _SERVO_SPEED
        )
    )
    head_c = (gap / 2 + seg_len / 2, 0.0, 0.0)
    b.link(
        "head",
        m_head,
        _box_inertia(m_head, seg_len, body_w, body_h),
        com=head_c,
        shapes=[b.box((seg_len, body_w, body_h), head_c)],
        color="0.3 0.5 0.8 1",
    )
    hip_x, hip_y, hip_z = gap / 2 + seg_len / 2, body_w / 2, -0.005
    coxa_len = 0.03
    # foot centre: 3.3 cm outward, 8.8 cm down from the basal joint: outer width 2·(0.075+0.03+0.033+0.012) = 0.30 m
    foot = (0.033, body_z + hip_z - _FOOT_RADIUS)
    masses = (0.04, 0.15, 0.01)
    legs = {
        "fr": ("head", (hip_x, -hip_y, hip_z), -1),
        "hr": ("trunk", (-hip_x, -hip_y, hip_z), -1),
        "fl": ("head", (hip_x, hip_y, hip_z), 1),
        "hl": ("trunk", (-hip_x, hip_y, hip_z), 1),
    }
    for leg, (parent, hip, side) in legs.items():
        _leg(b, leg, parent, hip, side, 70 * _DEG, 75 * _DEG, 0.8, coxa_len, foot, masses)
    _tail(b, "trunk", (-(gap / 2 + seg_len), 0.0, 0.015), (0.03, 0.07))
    order = (
        [f"thoracic_{leg}" for leg in legs] + [f"basal_{leg}" for leg in legs] + ["backbone", "tail_pan", "tail_tilt"]
    )
    by_name = {j.name: j for j in b.joints}
    return Model(
        name="amos-wd02",
        urdf=b.text(),
        joints=tuple(by_name[n] for n in order),
        feet=tuple(f"foot_{leg}" for leg in legs),
        total_mass=b.mass,
        foot_friction=_FOOT_FRICTION,
        dimensions=(2 * (gap / 2 + seg_len), 2 * (hip_y + coxa_len + foot[0] + _FOOT_RADIUS), body_z + body_h / 2),
        meta={"base_height_m": body_z},
    )


def amos_wd06() -> Model:
    """AMOS-WD06 (SPEC §7): 40 × 30 × 12 cm without tail, 4.2 kg, 6 legs × 3 DOF, backbone on a horizontal axis
    (pitch) between the front segment (front legs) and the rear segment (middle and hind legs), 2-DOF tail;
    21 active joints."""
    b = _Builder("amos-wd06")
    body_z, body_h, body_w, gap = 0.09, 0.06, 0.12, 0.02
    front_len, rear_len = 0.13, 0.25
    m_rear, m_front = 1.82, 0.9
    rear_c = (-(gap / 2 + rear_len / 2), 0.0, 0.0)
    b.link(
        "trunk",
        m_rear,
        _box_inertia(m_rear, rear_len, body_w, body_h),
        com=rear_c,
        shapes=[b.box((rear_len, body_w, body_h), rear_c)],
        color="0.3 0.5 0.8 1",
    )
    # positive backbone = the head tips up (climbing), a rotation about −y
    b.revolute(
        JointSpec(
            "backbone", "trunk", "head", (0.0, 0.0, 0.0), (0.0, -1.0, 0.0), -45 * _DEG, 45 * _DEG, 2.1, _SERVO_SPEED
        )
    )
    front_c = (gap / 2 + front_len / 2, 0.0, 0.0)
    b.link(
        "head",
        m_front,
        _box_inertia(m_front, front_len, body_w, body_h),
        com=front_c,
        shapes=[b.box((front_len, body_w, body_h), front_c)],
        color="0.3 0.5 0.8 1",
    )
    hip_y, hip_z, coxa_len, femur = body_w / 2, -0.005, 0.025, 0.035
    standing_distal = 75 * _DEG  # the middle of the distal range 20°–130°
    tibia_len = (body_z + hip_z - _FOOT_RADIUS) / math.sin(standing_distal)
    masses = (0.04, 0.18, 0.01)
    xs = {"f": ("head", front_c[0], 70), "m": ("trunk", -0.07, 60), "h": ("trunk", -(gap / 2 + rear_len) + 0.06, 70)}
    legs = [f"{pos}{side}" for side in "rl" for pos in "fmh"]
    for leg in legs:
        parent, x, thoracic = xs[leg[0]]
        side = 1 if leg[1] == "l" else -1
        _leg(
            b,
            leg,
            parent,
            (x, side * hip_y, hip_z),
            side,
            thoracic * _DEG,
            75 * _DEG,
            0.9,
            coxa_len,
            (femur, 0.0),
            masses,
            distal=(20 * _DEG, 130 * _DEG),
            tibia=(tibia_len, 0.0),
        )
    _tail(b, "trunk", (-(gap / 2 + rear_len), 0.0, 0.01), (0.03, 0.07))
    order = (
        [f"thoracic_{leg}" for leg in legs]
        + [f"basal_{leg}" for leg in legs]
        + [f"distal_{leg}" for leg in legs]
        + ["backbone", "tail_pan", "tail_tilt"]
    )
    by_name = {j.name: j for j in b.joints}
    foot_out = femur + tibia_len * math.cos(standing_distal)
    return Model(
        name="amos-wd06",
        urdf=b.text(),
        joints=tuple(by_name[n] for n in order),
        feet=tuple(f"foot_{leg}" for leg in legs),
        total_mass=b.mass,
        foot_friction=_FOOT_FRICTION,
        dimensions=(gap + front_len + rear_len, 2 * (hip_y + coxa_len + foot_out + _FOOT_RADIUS), body_z + body_h / 2),
        meta={"base_height_m": body_z},
    )


_MODELS = {"amos-wd02": amos_wd02, "amos-wd06": amos_wd06}


def model_names() -> list[str]:
    return sorted(_MODELS)


def load_model(name: str) -> Model:
    """The generated model called ``name`` (``amos-wd02`` …)."""
    try:
        return _MODELS[name]()
    except KeyError:
        raise SimulatorError(f"no robot model named {name!r}; available: {', '.join(model_names())}") from None
