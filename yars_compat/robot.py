"""A walking machine in its own PyBullet world, as a :class:`hinton.Simulator`.

Motors: one value in [−1, 1] per active joint in the model's motor order, mapped linearly onto the
joint's range (−1 → lower limit, 0 → middle, +1 → upper limit) and applied as position-controlled
servos with the joint's force limit and servo speed. Sensors, in this order (names in
:attr:`Robot.sensor_names`): the IR antenna sensors (yars_compat.sensors: WD02 right, left head
sensor; WD06 right head, right front leg, right middle leg, then the same on the left), the joint
angles in motor order mapped the same way onto [−1, 1], then the upside-down detector (+1 upside
down, −1 upright). ``arena`` (a built-in name, a JSON file or an :class:`Arena`) adds walls and
obstacles as static bodies and puts the robot at the arena's start pose. The physics runs
``substeps`` steps of 1/(rate_hz·substeps) s per control step. ``auditory=True`` (or a dict of
:class:`yars_compat.auditory.StereoAuditory` options) adds the stereo auditory sensor: after each step
:attr:`Robot.auditory_block` holds that control period's ≈ 2 kHz samples, columns (right, left).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from collections.abc import Collection, Sequence
from typing import Any, cast

import numpy as np

from ens3.errors import SimulatorError, is_whole
from yars_compat.arenas import Arena, Box, Cylinder, load_arena
from yars_compat.auditory import MIC_MOUNTS, StereoAuditory
from yars_compat.models import Model, load_model
from yars_compat.sensors import IR_MOUNTS, IRMount, IRSensors, LinkFrames, link_frames

_SETTLE_SECONDS = 1.0
_LEG_SEGMENTS = ("coxa", "femur", "tibia", "foot")


def _pybullet() -> Any:
    """PyBullet, imported without the line it writes to stderr on import ("pybullet build time: …"), which would
    otherwise follow every ``ens3 sim`` and ``--quiet`` run (and every worker process of a run)."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet


def physics_errors() -> tuple[type[Exception], ...]:
    """The exceptions by which PyBullet reports a failure of the simulation itself (its ``pybullet.error``): what a
    task may turn into a penalty, where any other exception is a bug."""
    return (_pybullet().error,)


class Robot:
    """``Robot("amos-wd02", arena="obstacles")``: a machine standing in an arena (default: bare flat ground at the
    origin), reset by restoring a saved state. ``seed`` (default 0) seeds the sensor noise; ``ir_noise`` is the IR
    sensors' noise standard deviation as a fraction of their range span (0 turns it off). ``auditory`` (``True`` or a
    dict of options: ``sample_rate_hz``, ``full_level_m``, ``motor_noise``, ``ambient_noise``, ``quantize``) adds the
    stereo auditory sensor (docs/robots.md); its samples are in :attr:`auditory_block`, not in the sensor vector.
    ``ir_mounts`` replaces the machine's IR sensors (:func:`yars_compat.sensors.ir_mounts` builds them with other
    angles or folding back). ``gui=True`` opens PyBullet's window (needs a display)."""

    auditory: StereoAuditory | None
    _applied: np.ndarray | None  # the motor values last sent to the servos

    def __init__(
        self,
        model: str | Model = "amos-wd02",
        rate_hz: float = 75.0,
        substeps: int = 4,
        seed: int | None = None,
        arena: str | Arena | None = None,
        ir_noise: float = 0.02,
        auditory: bool | dict[str, Any] = False,
        gui: bool = False,
        ir_mounts: Sequence[IRMount] | None = None,
    ) -> None:
        pybullet = _pybullet()
        if not rate_hz > 0 or not math.isfinite(rate_hz):
            raise SimulatorError(f"rate_hz must be a positive number, got {rate_hz}")
        if int(substeps) != substeps or substeps < 1:
            raise SimulatorError(f"substeps must be a positive integer, got {substeps}")
        self._p = pybullet
        self.model = model if isinstance(model, Model) else load_model(model)
        self._rate_hz = float(rate_hz)
        self.substeps = int(substeps)
        self.timestep = 1.0 / (self._rate_hz * self.substeps)
        if not (isinstance(ir_noise, (int, float)) and math.isfinite(ir_noise) and ir_noise >= 0):
            raise SimulatorError(f"ir_noise must be a non-negative number, got {ir_noise}")
        self.ir_noise = float(ir_noise)
        self._ir_mounts = None if ir_mounts is None else tuple(ir_mounts)
        if seed is not None and not is_whole(seed, 0):
            raise SimulatorError(f"seed must be a non-negative integer, got {seed!r}")
        self._seed = 0 if seed is None else int(seed)
        self.rng = np.random.default_rng(self._seed)
        self.arena = None if arena is None else load_arena(arena)
        if auditory is True:
            auditory = {}
        if auditory is not False and auditory is not None and not isinstance(auditory, dict):
            raise SimulatorError(f"auditory must be True, False or a dict of options, got {auditory!r}")
        self._auditory_options = auditory if isinstance(auditory, dict) else None
        self.auditory = None
        if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise SimulatorError(
                "the PyBullet window needs a display and DISPLAY is not set; render headless with "
                "a video file instead (ens3 sim --video FILE.mp4)"
            )
        self._client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        if self._client < 0:
            raise SimulatorError("could not start a PyBullet physics server")
        try:
            self._build()
        except BaseException:
            self.close()
            raise

    # -- construction -----------------------------------------------------------------------------------------------

    def _build(self) -> None:
        p, c = self._p, self._client
        p.resetSimulation(physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.timestep, numSubSteps=0, deterministicOverlappingPairs=1, physicsClientId=c
        )
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.ground = p.createMultiBody(0.0, plane, physicsClientId=c)
        p.changeDynamics(self.ground, -1, lateralFriction=1.0, physicsClientId=c)
        self.obstacle_bodies = self._build_arena()
        self._obstacle_set = frozenset(self.obstacle_bodies)
        self._ear: int | None = None  # the thin cylinder distance_to_vertical measures with
        flags = p.URDF_USE_INERTIA_FROM_FILE
        self.body = p.loadURDF(
            str(self.model.urdf_path()), basePosition=(0.0, 0.0, 0.0), flags=flags, physicsClientId=c
        )
        names: dict[str, int] = {}
        links: dict[str, int] = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, j, physicsClientId=c)
            names[info[1].decode()] = j
            links[info[12].decode()] = j
        self.link_index = links
        self.joint_indices = np.array([names[spec.name] for spec in self.model.joints], dtype=int)
        self.foot_links = tuple(links[name] for name in self.model.feet)
        #: the links of the legs (coxa, femur, tibia, foot), for telling a leg's contact from the body's
        self.leg_links = frozenset(j for name, j in links.items() if name.split("_")[0] in _LEG_SEGMENTS)
        self._lower = np.array([spec.lower for spec in self.model.joints])
        self._upper = np.array([spec.upper for spec in self.model.joints])
        self._span = self._upper - self._lower
        self._forces = [spec.effort for spec in self.model.joints]
        self._speeds = [spec.velocity for spec in self.model.joints]
        self._joint_list = [int(j) for j in self.joint_indices]
        self._applied = None  # the motor values last sent to the servos
        for link in self.foot_links:
            p.changeDynamics(self.body, link, lateralFriction=self.model.foot_friction, physicsClientId=c)
        # the base's inertial frame is offset from the link frame (the body's middle)
        self._inertial_offset = np.array(p.getDynamicsInfo(self.body, -1, physicsClientId=c)[3])
        start_z = self.model.meta["base_height_m"] + 0.005
        x, y, yaw = 0.0, 0.0, 0.0
        if self.arena is not None:
            (x, y), yaw = self.arena.start.position, math.radians(self.arena.start.yaw_deg)
        self._start = (float(x), float(y), yaw)
        orientation = p.getQuaternionFromEuler((0.0, 0.0, yaw))
        rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        com = np.array([x, y, start_z]) + rotation @ self._inertial_offset
        p.resetBasePositionAndOrientation(self.body, tuple(com), orientation, physicsClientId=c)
        mounts = IR_MOUNTS.get(self.model.name, ()) if self._ir_mounts is None else self._ir_mounts
        unknown = sorted({m.link for m in mounts} - set(links))
        if unknown:
            raise SimulatorError(f"{self.model.name} has no link {', '.join(unknown)} to mount an IR sensor on")
        self.ir = IRSensors(p, c, self.body, links, mounts, self.ir_noise)
        self.sensor_names = list(self.ir.names) + [f"angle_{spec.name}" for spec in self.model.joints] + ["upside_down"]
        if self._auditory_options is not None:
            mic_mounts = MIC_MOUNTS.get(self.model.name)
            if mic_mounts is None:
                raise SimulatorError(f"{self.model.name} has no microphone mounts")
            sources = self.arena.sound_sources if self.arena is not None else ()
            try:
                self.auditory = StereoAuditory(
                    p,
                    c,
                    self.body,
                    links,
                    mic_mounts,
                    sources,
                    self.joint_indices,
                    self._speeds,
                    self._rate_hz,
                    **self._auditory_options,
                )
            except (TypeError, ValueError) as exc:
                raise SimulatorError(f"the auditory sensor: {exc}") from None
        self._n_ir = len(self.ir.names)
        frame_links = set(self.ir._unique_links)
        if self.auditory is not None and self.auditory.sources:  # without a source the positions do not matter
            frame_links |= set(self.auditory._links)
        self._frame_links = sorted(frame_links)
        for j, angle in zip(self.joint_indices, self.targets_for(np.zeros(self.n_motors))):
            p.resetJointState(self.body, int(j), float(angle), 0.0, physicsClientId=c)
        self._apply(np.zeros(self.n_motors), force=True)
        for _ in range(int(round(_SETTLE_SECONDS * self._rate_hz * self.substeps))):
            p.stepSimulation(physicsClientId=c)
        self._state = p.saveState(physicsClientId=c)
        self._steps = 0
        if self.auditory is not None:
            self.auditory.reset()

    def _build_arena(self) -> list[int]:
        """The arena's walls and obstacles as static bodies standing on the ground; their body ids."""
        if self.arena is None:
            return []
        p, c = self._p, self._client
        bodies = []
        for obstacle in self.arena.wall_boxes() + self.arena.obstacles:
            if isinstance(obstacle, Box):
                half = [s / 2 for s in obstacle.size]
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
                visual = p.createVisualShape(
                    p.GEOM_BOX, halfExtents=half, rgbaColor=(0.7, 0.7, 0.6, 1), physicsClientId=c
                )
                height, yaw = obstacle.size[2], math.radians(obstacle.yaw_deg)
            else:
                assert isinstance(obstacle, Cylinder)
                shape = p.createCollisionShape(
                    p.GEOM_CYLINDER, radius=obstacle.radius, height=obstacle.height, physicsClientId=c
                )
                visual = p.createVisualShape(
                    p.GEOM_CYLINDER,
                    radius=obstacle.radius,
                    length=obstacle.height,
                    rgbaColor=(0.55, 0.35, 0.2, 1),
                    physicsClientId=c,
                )
                height, yaw = obstacle.height, 0.0
            body = p.createMultiBody(
                0.0,
                shape,
                visual,
                (obstacle.center[0], obstacle.center[1], height / 2),
                p.getQuaternionFromEuler((0.0, 0.0, yaw)),
                physicsClientId=c,
            )
            p.changeDynamics(body, -1, lateralFriction=0.5, physicsClientId=c)
            bodies.append(body)
        return bodies

    def _link_to_com(self, position: object) -> np.ndarray:
        return cast(np.ndarray, np.asarray(position, dtype=float) + self._inertial_offset)

    # -- the Simulator protocol -------------------------------------------------------------------------------------

    @property
    def n_motors(self) -> int:
        return len(self.model.joints)

    @property
    def n_sensors(self) -> int:
        return self.n_ir + len(self.model.joints) + 1

    @property
    def n_ir(self) -> int:
        """How many IR sensors lead the sensor vector."""
        return len(self.ir.names)

    @property
    def start(self) -> tuple[float, float, float]:
        """Where :meth:`reset` stands the machine (x m, y m, yaw degrees): the arena's start, else the origin."""
        x, y, yaw = self._start
        return x, y, math.degrees(yaw)

    @property
    def rate_hz(self) -> float:
        return self._rate_hz

    def reset(self, seed: int | None = None, start: tuple[float, float, float] | None = None) -> np.ndarray:
        """Back to the standing start (the state saved after settling); ``seed`` reseeds :attr:`rng`. ``start``
        (x m, y m, yaw degrees) stands the settled machine there instead of at the arena's start: moved and
        turned as one rigid body, so it stands exactly as it would at its own start, without settling again."""
        self._require_open()
        if start is not None:
            start = self._checked_start(start)
        self.rng = np.random.default_rng(self._seed if seed is None else seed)
        self._p.restoreState(self._state, physicsClientId=self._client)
        if start is not None:
            self._move_to(*start)
        self._apply(np.zeros(self.n_motors), force=True)
        self._steps = 0
        if self.auditory is not None:
            self.auditory.reset()
        return self.sensors()

    @staticmethod
    def _checked_start(start: tuple[float, float, float]) -> tuple[float, float, float]:
        try:
            x, y, yaw_deg = (float(v) for v in start)
        except (TypeError, ValueError):
            raise SimulatorError(f"start must be (x m, y m, yaw degrees), got {start!r}") from None
        if not all(math.isfinite(v) for v in (x, y, yaw_deg)):
            raise SimulatorError(f"start must be finite, got {start!r}")
        return x, y, math.radians(yaw_deg)

    def _move_to(self, x: float, y: float, yaw: float) -> None:
        """Turn the standing machine about its start by (yaw − the start's yaw) and move it to (x, y); its
        velocities (nearly zero after settling) turn with it."""
        p, c = self._p, self._client
        x0, y0, yaw0 = self._start
        turn = yaw - yaw0
        cos, sin = math.cos(turn), math.sin(turn)
        com, orientation = p.getBasePositionAndOrientation(self.body, physicsClientId=c)
        dx, dy = com[0] - x0, com[1] - y0
        position = (x + cos * dx - sin * dy, y + sin * dx + cos * dy, com[2])
        spin = p.getQuaternionFromEuler((0.0, 0.0, turn))
        _, orientation = p.multiplyTransforms((0.0, 0.0, 0.0), spin, (0.0, 0.0, 0.0), orientation)
        linear, angular = p.getBaseVelocity(self.body, physicsClientId=c)
        turned = [(cos * v[0] - sin * v[1], sin * v[0] + cos * v[1], v[2]) for v in (linear, angular)]
        p.resetBasePositionAndOrientation(self.body, position, orientation, physicsClientId=c)
        p.resetBaseVelocity(self.body, *turned, physicsClientId=c)

    def step(self, motors: np.ndarray) -> np.ndarray:
        """Send ``motors`` (clipped to [−1, 1]) to the servos and simulate one control period."""
        self._require_open()
        m = np.asarray(motors, dtype=np.float64)
        if m.shape != (self.n_motors,):
            raise SimulatorError(f"{self.model.name} takes {self.n_motors} motor values, got shape {m.shape}")
        if not np.isfinite(m).all():
            raise SimulatorError(f"motor values must be finite, got {m}")
        self._apply(np.minimum(np.maximum(m, -1.0), 1.0))
        p, c = self._p, self._client
        for _ in range(self.substeps):
            p.stepSimulation(physicsClientId=c)
        # what the sensors need of the new state, read once: the joint angles and the frames of the links the IR
        # sensors and the microphones sit on (by forward kinematics: the frames the physics step leaves cached
        # differ from them by up to 2e-5 m)
        angles = self.joint_angles()
        frames = link_frames(p, c, self.body, self._frame_links, True)
        if self.auditory is not None:
            self.auditory.advance(self._steps, self.rng, frames=frames, angles=angles)
        self._steps += 1
        return self._sensor_vector(angles, frames)

    # -- motors and sensors -----------------------------------------------------------------------------------------

    def targets_for(self, motors: np.ndarray) -> np.ndarray:
        """Joint angles (rad) that the motor values command."""
        return cast(np.ndarray, self._lower + (np.asarray(motors, dtype=float) + 1.0) * 0.5 * self._span)

    def _apply(self, motors: np.ndarray, force: bool = False) -> None:
        # the servos keep their commands between steps: sending the same ones again changes nothing (the modular
        # controller holds its outputs over 3 robot steps), so they are sent only when they change
        if not force and self._applied is not None and (motors == self._applied).all():
            return
        self._applied = np.array(motors, dtype=float)
        p, body, client = self._p, self.body, self._client
        control, mode = p.setJointMotorControl2, p.POSITION_CONTROL
        for j, target, effort, speed in zip(
            self._joint_list, self.targets_for(motors).tolist(), self._forces, self._speeds
        ):
            control(body, j, mode, targetPosition=target, force=effort, maxVelocity=speed, physicsClientId=client)

    def joint_angles(self) -> np.ndarray:
        """The active joints' angles (rad) in motor order."""
        self._require_open()
        states = self._p.getJointStates(self.body, self._joint_list, physicsClientId=self._client)
        return np.array([s[0] for s in states])

    def upside_down(self) -> bool:
        """Whether the trunk's up axis points below the horizon."""
        self._require_open()
        _, orientation = self._p.getBasePositionAndOrientation(self.body, physicsClientId=self._client)
        matrix: Sequence[float] = self._p.getMatrixFromQuaternion(orientation)
        return matrix[8] < 0.0

    def ir_readings(self) -> np.ndarray:
        """The IR sensors' readings in [−1, 1] (draws their noise from :attr:`rng`)."""
        return self.ir.read(self.rng)

    def sensors(self) -> np.ndarray:
        """IR readings, joint angles mapped onto [−1, 1] over their ranges (motor order), then upside-down (+1 / −1);
        see :attr:`sensor_names`."""
        return self._sensor_vector(self.joint_angles(), None)

    def _sensor_vector(self, angles: np.ndarray, frames: LinkFrames | None) -> np.ndarray:
        scaled = 2.0 * (angles - self._lower) / self._span - 1.0
        n_ir = self._n_ir
        out = np.empty(n_ir + len(angles) + 1)
        out[:n_ir] = self.ir.read(self.rng, frames)
        out[n_ir:-1] = np.minimum(np.maximum(scaled, -1.0), 1.0)
        out[-1] = 1.0 if self.upside_down() else -1.0
        return out

    @property
    def auditory_block(self) -> np.ndarray:
        """The auditory samples (k, 2) of the last control period, columns (right, left) microphone; (0, 2) after a
        reset. Needs ``auditory=True``."""
        if self.auditory is None:
            raise SimulatorError("this robot has no auditory sensor (build it with auditory=True)")
        return self.auditory.block

    # -- pose and time ----------------------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Seconds simulated since the last reset."""
        return self._steps / self._rate_hz

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Position of the body's middle (the backbone joint, m) and the trunk's orientation quaternion (x, y, z, w)."""
        self._require_open()
        p = self._p
        com, orientation = p.getBasePositionAndOrientation(self.body, physicsClientId=self._client)
        rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        return np.asarray(com) - rotation @ self._inertial_offset, np.asarray(orientation)

    def base_position(self) -> np.ndarray:
        return self.base_pose()[0]

    def base_orientation(self) -> np.ndarray:
        return self.base_pose()[1]

    def base_yaw(self) -> float:
        """Heading of the trunk (rad, 0 = facing +x, counter-clockwise positive)."""
        return float(self._p.getEulerFromQuaternion(tuple(self.base_orientation()))[2])

    def base_pitch(self) -> float:
        """Pitch of the trunk (rad, nose up positive): the elevation of its forward axis."""
        rotation = self._p.getMatrixFromQuaternion(tuple(self.base_orientation()))
        return math.asin(max(-1.0, min(1.0, rotation[6])))

    def obstacle_contacts(self, bodies: Collection[int] | None = None) -> list[int]:
        """The robot's links (−1: the trunk) touching a wall or an obstacle now (of ``bodies`` only, if given: ids of
        :attr:`obstacle_bodies`), one entry per contact point."""
        self._require_open()
        obstacles = self._obstacle_set if bodies is None else frozenset(bodies)
        points = self._p.getContactPoints(bodyA=self.body, physicsClientId=self._client)
        return [point[3] for point in points if point[2] in obstacles]

    def distance_to_vertical(self, x: float, y: float) -> float:
        """The distance (m) from the vertical line through (x, y) to the nearest point of the robot's body: how far
        a sound source standing there is (0 with the source under the body)."""
        self._require_open()
        p, c = self._p, self._client
        if self._ear is None:
            self._ear = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.001, height=2.0, physicsClientId=c)
        points = p.getClosestPoints(
            bodyA=self.body,
            bodyB=-1,
            distance=100.0,
            collisionShapeB=self._ear,
            collisionShapePositionB=[x, y, 1.0],
            physicsClientId=c,
        )
        return max(0.0, min(point[8] for point in points))  # 0, not PyBullet's negative penetration

    def foot_contacts(self) -> np.ndarray:
        """Whether each foot touches the ground, in the model's foot order."""
        self._require_open()
        p, c = self._p, self._client
        return np.array(
            [bool(p.getContactPoints(self.body, self.ground, link, -1, physicsClientId=c)) for link in self.foot_links]
        )

    # -- lifetime ---------------------------------------------------------------------------------------------------

    def _require_open(self) -> None:
        if self._client is None:
            raise SimulatorError("this robot has been closed")

    def close(self) -> None:
        """Disconnect the robot's physics server; closing twice is harmless."""
        if self._client is not None:
            try:
                self._p.disconnect(physicsClientId=self._client)
            finally:
                self._client = None

    def __enter__(self) -> Robot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):  # at interpreter exit PyBullet may be gone already
            self.close()
