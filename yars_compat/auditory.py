"""The stereo auditory sensor (SPEC §6): two microphones on the legs, sampled at ≈ 2 kHz between control steps.

Each microphone sits on a moving leg link (AMOS-WD02: the fore-left and the rear-right leg). Every sound source of
the arena is a tone of its ``frequency_hz`` whose level at a microphone a distance r away (in the ground plane: a
source is a vertical line at its [x, y]) is::

    level(r) = amplitude · min(1, r0 / r)          (r0 = ``full_level_m``, default 0.2 m)

and whose sound reaches the microphone r / 343 s after it left the source, so a microphone at time t hears::

    s(t) = Σ_sources level(r(t)) · sin(2π f (t − r(t)/c)) · on(t − r(t)/c)

computed analytically (an exact fractional delay), with ``on`` the source's switching intervals evaluated at the
emission time. On top: gait-rhythmic motor noise — high-frequency noise (first difference of white Gaussian noise,
a high-pass with its maximum at the Nyquist frequency and 0.19 of its power density at 200 Hz of 2 kHz sampling) whose
standard deviation is ``ambient_noise + motor_noise · e(t)``, with e the servos' mean speed as a fraction of their
speed limit (0 still, 1 all at full speed), interpolated linearly across a control period; drawn from the robot's rng.
The sum is clipped to [−1, 1] and optionally quantised to 7 bits (128 levels, steps of 1/64).

Samples are taken at exactly ``sample_rate_hz`` over time: sample k is at t_k = k / sample_rate_hz s after the reset,
and a control step from t_n = n / rate_hz to t_{n+1} returns the samples with t_n ≤ t_k < t_{n+1} (26 or 27 of them
at 2 kHz and 75 Hz), the microphones' positions interpolated linearly between their positions at t_n and t_{n+1}.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

if TYPE_CHECKING:
    from yars_compat.arenas import SoundSource
    from yars_compat.sensors import LinkFrames

SPEED_OF_SOUND = 343.0
_SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class MicMount:
    """One microphone: ``link`` (URDF link name) and its ``origin`` in that link's frame (m)."""

    name: str
    link: str
    origin: tuple[float, float, float]


# AMOS-WD02: on the leg links (``femur_*``: they turn with the thoracic and basal joints) of the fore-left and the
# rear-right leg, each at the end of a stalk 8.2 cm long from the basal joint, pointing 45° outward and away from the
# body's middle (forward on the fore leg, backward on the rear leg), so that the two are 42 cm apart standing, as in
# the book; the machine's feet are only 31 cm apart diagonally.
_WD02_STALK = 0.0577
# AMOS-WD06 (our choice; the book's stereo sensor is on AMOS-WD02): at the basal joints of the same legs, 32 cm apart.
MIC_MOUNTS: dict[str, tuple[MicMount, ...]] = {
    "amos-wd02": (
        MicMount("mic_r", "femur_hr", (-_WD02_STALK, -_WD02_STALK, 0.0)),
        MicMount("mic_l", "femur_fl", (_WD02_STALK, _WD02_STALK, 0.0)),
    ),
    "amos-wd06": (MicMount("mic_r", "femur_hr", (0.0, 0.0, 0.0)), MicMount("mic_l", "femur_fl", (0.0, 0.0, 0.0))),
}


def first_sample(step: int, rate_hz: float, sample_rate_hz: float) -> int:
    """Index of the first sample at or after control step ``step``'s start (t = step / rate_hz)."""
    return math.ceil(round(step * sample_rate_hz / rate_hz, 9))


class StereoAuditory:
    """The two microphones of one robot; :meth:`advance` gives one control period's (k, 2) block (right, left)."""

    def __init__(
        self,
        p: Any,
        client: int,
        body: int,
        link_index: dict[str, int],
        mounts: tuple[MicMount, ...],
        sources: Sequence[SoundSource],
        joint_indices: Iterable[int],
        speed_limits: Sequence[float],
        rate_hz: float,
        sample_rate_hz: float = 2000.0,
        full_level_m: float = 0.2,
        motor_noise: float = 0.2,
        ambient_noise: float = 0.005,
        quantize: bool = False,
        speed_of_sound: float = SPEED_OF_SOUND,
    ) -> None:
        for key, value in (
            ("sample_rate_hz", sample_rate_hz),
            ("full_level_m", full_level_m),
            ("speed_of_sound", speed_of_sound),
        ):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{key} must be a positive number, got {value!r}")
        for key, value in (("motor_noise", motor_noise), ("ambient_noise", ambient_noise)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{key} must be a non-negative number, got {value!r}")
        if len(mounts) != 2:
            raise ValueError("the stereo auditory sensor needs two microphone mounts")
        for k, source in enumerate(sources):  # a tone above half the sample rate would be heard as another one
            if source.frequency_hz >= sample_rate_hz / 2:
                raise ValueError(
                    f"sound_sources[{k}] sounds at {source.frequency_hz:g} Hz, at or above half the "
                    f"microphones' sample rate ({sample_rate_hz:g} Hz): give a lower frequency_hz or "
                    "a higher sample_rate_hz"
                )
        self._p, self._client, self._body = p, client, body
        self.mounts = mounts
        self.names = [m.name for m in mounts]
        self._links = [link_index[m.link] for m in mounts]
        self._origin = np.array([m.origin for m in mounts], dtype=float)
        self.sources = tuple(sources)
        self._joints = [int(j) for j in joint_indices]
        self._speed = np.asarray(speed_limits, dtype=float)
        self.rate_hz = float(rate_hz)
        self.sample_rate_hz = float(sample_rate_hz)
        self.full_level_m = float(full_level_m)
        self.motor_noise = float(motor_noise)
        self.ambient_noise = float(ambient_noise)
        self.quantize = bool(quantize)
        self.speed_of_sound = float(speed_of_sound)
        self.block = np.zeros((0, 2))
        self.times = np.zeros(0)
        self.reset()

    # -- geometry ---------------------------------------------------------------------------------------------------

    def mic_positions(self, frames: LinkFrames | None = None) -> np.ndarray:
        """World positions (2, 3) of the microphones (right, left) in the current pose (``frames``: the links' world
        frames already read this step, as :func:`yars_compat.sensors.link_frames` gives them)."""
        from yars_compat.sensors import link_frames

        if frames is None:
            frames = link_frames(self._p, self._client, self._body, self._links, True)
        positions, rotations, row = frames
        rows = [row[link] for link in self._links]
        return cast(np.ndarray, positions[rows] + (rotations[rows] @ self._origin[:, :, None])[:, :, 0])

    def spacing(self) -> float:
        """Distance (m) between the two microphones now."""
        m = self.mic_positions()
        return float(np.linalg.norm(m[0] - m[1]))

    def _angles(self) -> np.ndarray:
        states = self._p.getJointStates(self._body, self._joints, physicsClientId=self._client)
        return np.array([s[0] for s in states])

    # -- the signal -------------------------------------------------------------------------------------------------

    def level(self, distance: object, amplitude: float = 1.0) -> np.ndarray:
        """The tone's level at ``distance`` (m) from a source of ``amplitude``: amplitude · min(1, r0 / r)."""
        r = np.maximum(np.asarray(distance, dtype=float), 1e-9)
        return cast(np.ndarray, amplitude * np.minimum(1.0, self.full_level_m / r))

    def tone(self, times: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """The noise-free sound (k, 2) at sample ``times`` (k,) for microphone ``positions`` (k, 2, ≥2)."""
        t = np.asarray(times, dtype=float)[:, None]
        out = np.zeros((len(t), 2))
        for source in self.sources:
            r = np.hypot(positions[..., 0] - source.position[0], positions[..., 1] - source.position[1])
            emitted = t - r / self.speed_of_sound
            on = np.zeros(r.shape, dtype=bool)
            for t0, t1 in source.on:
                on |= (emitted >= t0) & (emitted < t1)
            out += np.where(
                on, self.level(r, source.amplitude) * np.sin(2.0 * math.pi * source.frequency_hz * emitted), 0.0
            )
        return out

    def reset(self) -> None:
        """Back to time 0: the microphones' current positions start the next period; no samples yet."""
        self._positions = self.mic_positions()
        self._angles_prev = self._angles()
        self._envelope = 0.0
        self._last_white = np.zeros(2)
        self.block = np.zeros((0, 2))
        self.times = np.zeros(0)

    def advance(
        self,
        step: int,
        rng: np.random.Generator,
        frames: LinkFrames | None = None,
        angles: np.ndarray | None = None,
    ) -> np.ndarray:
        """The samples (k, 2) of control period ``step`` (from step / rate_hz to (step + 1) / rate_hz), which the
        physics has just simulated; draws k × 2 normal numbers from ``rng``. ``frames`` and ``angles`` (the joint
        angles in motor order) are the new state when the robot has already read it."""
        k0 = first_sample(step, self.rate_hz, self.sample_rate_hz)
        k1 = first_sample(step + 1, self.rate_hz, self.sample_rate_hz)
        times = np.arange(k0, k1) / self.sample_rate_hz
        frac = (times - step / self.rate_hz) * self.rate_hz
        if self.sources:
            start, end = self._positions, self.mic_positions(frames)
            positions = start[None] + frac[:, None, None] * (end - start)[None]
            signal = self.tone(times, positions)
        else:  # no tone: the microphones' positions do not matter
            end, signal = self._positions, np.zeros((len(times), 2))
        if angles is None:
            angles = self._angles()
        speed = np.abs(angles - self._angles_prev) * self.rate_hz / self._speed
        envelope = float(min(1.0, speed.sum() / len(speed))) if len(speed) else 0.0  # the mean, as np.mean
        white = rng.standard_normal((len(times), 2))
        high = np.empty_like(white)
        if len(times):
            high[0] = white[0] - self._last_white
            np.subtract(white[1:], white[:-1], out=high[1:])
            self._last_white = white[-1]
        high /= _SQRT2
        sigma = self.ambient_noise + self.motor_noise * (self._envelope + frac * (envelope - self._envelope))
        x: np.ndarray = np.minimum(np.maximum(signal + sigma[:, None] * high, -1.0), 1.0)
        if self.quantize:
            x = np.clip(np.round(x * 64.0), -64.0, 63.0) / 64.0
        self._positions, self._angles_prev, self._envelope = end, angles, envelope
        self.block, self.times = x, times
        return x
