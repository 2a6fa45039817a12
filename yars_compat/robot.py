"""A walking machine in its own PyBullet world, as a :class:`hinton.Simulator`.

Motors: one value in [−1, 1] per active joint in the model's motor order, mapped linearly onto the
joint's range (−1 → lower limit, 0 → middle, +1 → upper limit) and applied as position-controlled
servos with the joint's force limit and servo speed. Sensors (this version): the joint angles in
motor order, mapped the same way onto [−1, 1], then the upside-down detector (+1 upside down, −1
upright). The physics runs ``substeps`` steps of 1/(rate_hz·substeps) s per control step.
"""

from __future__ import annotations

import math

import numpy as np

from ens3.errors import SimulatorError
from yars_compat.models import Model, load_model

_SETTLE_SECONDS = 1.0


class Robot:
    """``Robot("amos-wd02")``: a machine standing on flat ground, reset by restoring a saved state."""

    def __init__(self, model: str | Model = "amos-wd02", rate_hz: float = 75.0, substeps: int = 4,
                 seed: int | None = None) -> None:
        import pybullet

        if not rate_hz > 0 or not math.isfinite(rate_hz):
            raise SimulatorError(f"rate_hz must be a positive number, got {rate_hz}")
        if int(substeps) != substeps or substeps < 1:
            raise SimulatorError(f"substeps must be a positive integer, got {substeps}")
        self._p = pybullet
        self.model = model if isinstance(model, Model) else load_model(model)
        self._rate_hz = float(rate_hz)
        self.substeps = int(substeps)
        self.timestep = 1.0 / (self._rate_hz * self.substeps)
        self._seed = seed
        self.rng = np.random.default_rng(seed)
        self._client = pybullet.connect(pybullet.DIRECT)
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
        p.setPhysicsEngineParameter(fixedTimeStep=self.timestep, numSubSteps=0, deterministicOverlappingPairs=1,
                                    physicsClientId=c)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.ground = p.createMultiBody(0.0, plane, physicsClientId=c)
        p.changeDynamics(self.ground, -1, lateralFriction=1.0, physicsClientId=c)
        flags = p.URDF_USE_INERTIA_FROM_FILE
        self.body = p.loadURDF(str(self.model.urdf_path()), basePosition=(0.0, 0.0, 0.0), flags=flags,
                               physicsClientId=c)
        names = {}
        links = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, j, physicsClientId=c)
            names[info[1].decode()] = j
            links[info[12].decode()] = j
        self.joint_indices = np.array([names[spec.name] for spec in self.model.joints], dtype=int)
        self.foot_links = tuple(links[name] for name in self.model.feet)
        self._lower = np.array([spec.lower for spec in self.model.joints])
        self._upper = np.array([spec.upper for spec in self.model.joints])
        self._forces = [spec.effort for spec in self.model.joints]
        self._speeds = [spec.velocity for spec in self.model.joints]
        for link in self.foot_links:
            p.changeDynamics(self.body, link, lateralFriction=self.model.foot_friction, physicsClientId=c)
        # the base's inertial frame is offset from the link frame (the body's middle)
        self._inertial_offset = np.array(p.getDynamicsInfo(self.body, -1, physicsClientId=c)[3])
        start_z = self.model.meta["base_height_m"] + 0.005
        p.resetBasePositionAndOrientation(self.body, tuple(self._link_to_com((0.0, 0.0, start_z))), (0, 0, 0, 1),
                                          physicsClientId=c)
        for j, angle in zip(self.joint_indices, self.targets_for(np.zeros(self.n_motors))):
            p.resetJointState(self.body, int(j), float(angle), 0.0, physicsClientId=c)
        self._apply(np.zeros(self.n_motors))
        for _ in range(int(round(_SETTLE_SECONDS * self._rate_hz * self.substeps))):
            p.stepSimulation(physicsClientId=c)
        self._state = p.saveState(physicsClientId=c)
        self._steps = 0

    def _link_to_com(self, position) -> np.ndarray:
        return np.asarray(position, dtype=float) + self._inertial_offset

    # -- the Simulator protocol -------------------------------------------------------------------------------------

    @property
    def n_motors(self) -> int:
        return len(self.model.joints)

    @property
    def n_sensors(self) -> int:
        return len(self.model.joints) + 1

    @property
    def rate_hz(self) -> float:
        return self._rate_hz

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Back to the standing start (the state saved after settling); ``seed`` reseeds :attr:`rng`."""
        self._require_open()
        self.rng = np.random.default_rng(self._seed if seed is None else seed)
        self._p.restoreState(self._state, physicsClientId=self._client)
        self._apply(np.zeros(self.n_motors))
        self._steps = 0
        return self.sensors()

    def step(self, motors: np.ndarray) -> np.ndarray:
        """Send ``motors`` (clipped to [−1, 1]) to the servos and simulate one control period."""
        self._require_open()
        m = np.asarray(motors, dtype=np.float64)
        if m.shape != (self.n_motors,):
            raise SimulatorError(f"{self.model.name} takes {self.n_motors} motor values, got shape {m.shape}")
        if not np.all(np.isfinite(m)):
            raise SimulatorError(f"motor values must be finite, got {m}")
        self._apply(np.clip(m, -1.0, 1.0))
        p, c = self._p, self._client
        for _ in range(self.substeps):
            p.stepSimulation(physicsClientId=c)
        self._steps += 1
        return self.sensors()

    # -- motors and sensors -----------------------------------------------------------------------------------------

    def targets_for(self, motors: np.ndarray) -> np.ndarray:
        """Joint angles (rad) that the motor values command."""
        return self._lower + (np.asarray(motors, dtype=float) + 1.0) * 0.5 * (self._upper - self._lower)

    def _apply(self, motors: np.ndarray) -> None:
        p = self._p
        targets = self.targets_for(motors)
        for j, target, force, speed in zip(self.joint_indices, targets, self._forces, self._speeds):
            p.setJointMotorControl2(self.body, int(j), p.POSITION_CONTROL, targetPosition=float(target), force=force,
                                    maxVelocity=speed, physicsClientId=self._client)

    def joint_angles(self) -> np.ndarray:
        """The active joints' angles (rad) in motor order."""
        states = self._p.getJointStates(self.body, [int(j) for j in self.joint_indices], physicsClientId=self._client)
        return np.array([s[0] for s in states])

    def upside_down(self) -> bool:
        """Whether the trunk's up axis points below the horizon."""
        _, orientation = self._p.getBasePositionAndOrientation(self.body, physicsClientId=self._client)
        matrix = self._p.getMatrixFromQuaternion(orientation)
        return matrix[8] < 0.0

    def sensors(self) -> np.ndarray:
        """Joint angles mapped onto [−1, 1] over their ranges (motor order), then upside-down (+1 / −1)."""
        angles = self.joint_angles()
        scaled = 2.0 * (angles - self._lower) / (self._upper - self._lower) - 1.0
        return np.append(np.clip(scaled, -1.0, 1.0), 1.0 if self.upside_down() else -1.0)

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

    def foot_contacts(self) -> np.ndarray:
        """Whether each foot touches the ground, in the model's foot order."""
        p, c = self._p, self._client
        return np.array([bool(p.getContactPoints(self.body, self.ground, link, -1, physicsClientId=c))
                         for link in self.foot_links])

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

    def __enter__(self) -> "Robot":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
