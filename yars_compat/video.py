"""Headless video of an episode: PyBullet's software renderer (TinyRenderer) and imageio.

A camera 1.2 m behind-right of the machine and 0.9 m up follows its body middle; frames are rendered every
round(robot rate / fps) control steps. ``.mp4`` goes through imageio-ffmpeg (H.264), ``.gif`` through Pillow. The
file is written to a temporary name and renamed when complete, so an interrupted run leaves no half video.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ens3.errors import SimulatorError
from ens3.files import move_into_place, temporary_beside

if TYPE_CHECKING:
    from yars_compat.robot import Robot

FORMATS = (".mp4", ".gif")


def check_video_path(path: str | os.PathLike[str]) -> Path:
    """The path as a Path, refused (naming the problem) unless it ends in .mp4 or .gif."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise SimulatorError(f"{path}: a video must be .mp4 or .gif")
    return path


class VideoRecorder:
    """``VideoRecorder(robot, "run.mp4")``; ``capture()`` after each control step, ``close()`` writes the file."""

    def __init__(
        self, robot: Robot, path: str | os.PathLike[str], fps: float = 25.0, size: tuple[int, int] = (480, 360)
    ) -> None:
        import imageio.v2 as imageio

        self.path = check_video_path(path)
        self.robot = robot
        self.every = max(1, round(robot.rate_hz / fps))
        self.fps = robot.rate_hz / self.every
        self.width, self.height = size
        self._tmp = temporary_beside(self.path, keep_suffix=True)  # imageio picks the format by the suffix
        kwargs: dict[str, Any] = (
            {"fps": self.fps, "macro_block_size": 8}
            if self.path.suffix.lower() == ".mp4"
            else {"duration": 1000.0 / self.fps, "loop": 0}
        )
        try:
            self._writer = imageio.get_writer(self._tmp, **kwargs)
        except Exception as exc:  # noqa: BLE001 - imageio's errors (of any type) name the missing backend
            raise SimulatorError(f"{self.path}: cannot write this video ({exc})") from None
        self._step = 0

    def capture(self) -> None:
        if self._step % self.every == 0:
            self._writer.append_data(self._frame())
        self._step += 1

    def _frame(self) -> np.ndarray:
        p, c = self.robot._p, self.robot._client
        target = self.robot.base_position()
        view = p.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=target.tolist(),
            distance=1.4,
            yaw=self._camera_yaw(),
            pitch=-35.0,
            roll=0.0,
            upAxisIndex=2,
            physicsClientId=c,
        )
        projection = p.computeProjectionMatrixFOV(
            fov=60.0, aspect=self.width / self.height, nearVal=0.05, farVal=20.0, physicsClientId=c
        )
        _, _, rgba, _, _ = p.getCameraImage(
            self.width, self.height, view, projection, renderer=p.ER_TINY_RENDERER, physicsClientId=c
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]

    def _camera_yaw(self) -> float:
        # PyBullet's camera yaw 0 looks along +y; follow the machine's heading from behind and to its right
        return float(np.degrees(self.robot.base_yaw())) - 90.0 + 30.0

    def close(self) -> None:
        """Finish the file and move it into place."""
        self._writer.close()
        move_into_place(self._tmp, self.path)

    def abort(self) -> None:
        """Drop the unfinished file."""
        try:
            self._writer.close()
        finally:
            self._tmp.unlink(missing_ok=True)
