"""The behaviour-fusion logic of §5.3.3 (docs/controllers.md): look-up table 5.1, Om/Cm time scheduling, the stop.

The fusion is the one part of the book's controllers that is not a neural network. It takes the two preprocessing
channels as binary signals — IRR, IRL from the antenna preprocessing (+1 an obstacle on that side), AR, AL from the
auditory signal processing (+1 the sound comes from that side) — and chooses an action, which it hands to the modular
neural controller as its two inputs (I1, I2):

    Forward (−1, −1)   Backward (+1, +1)   TurnLeft (+1, −1)   TurnRight (−1, +1)   Stop (0, 0)

(I1 = +1 reverses the left legs, so the machine turns left.) The time schedule alternates the obstacle-avoidance
mode Om (≈ 3.2 s, the auditory channel ignored) and the composite mode Cm (≈ 13.7 s, the table decides), starting
with Om.
Whenever the amplitude of either auditory channel is above the stop threshold (0.37, Fig. 6.24), the machine stops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

#: the modular controller's inputs (I1, I2) for each action
ACTIONS: dict[str, tuple[float, float]] = {
    "Forward": (-1.0, -1.0),
    "Backward": (1.0, 1.0),
    "TurnLeft": (1.0, -1.0),
    "TurnRight": (-1.0, 1.0),
    "Stop": (0.0, 0.0),
}

#: Table 5.1 as printed: (IRR, IRL, AR, AL) -> (behaviour, action). Rows (+1, +1, −1, +1) and (+1, +1, +1, −1) are
#: sound-tropism turns although both IR sensors see an obstacle; "IR has priority" would make them Backward. They are
#: kept as printed (docs/controllers.md).
TABLE_5_1: dict[tuple[int, int, int, int], tuple[str, str]] = {
    (+1, -1, -1, +1): ("obstacle avoidance", "TurnLeft"),
    (-1, -1, -1, +1): ("sound tropism", "TurnLeft"),
    (-1, +1, -1, +1): ("obstacle avoidance", "TurnRight"),
    (+1, +1, -1, +1): ("sound tropism", "TurnLeft"),
    (+1, -1, +1, +1): ("obstacle avoidance", "TurnLeft"),
    (-1, -1, +1, +1): ("sound tropism", "Forward"),
    (-1, +1, +1, +1): ("obstacle avoidance", "TurnRight"),
    (+1, +1, +1, +1): ("obstacle avoidance", "Backward"),
    (+1, -1, +1, -1): ("obstacle avoidance", "TurnLeft"),
    (-1, -1, +1, -1): ("sound tropism", "TurnRight"),
    (-1, +1, +1, -1): ("obstacle avoidance", "TurnRight"),
    (+1, +1, +1, -1): ("sound tropism", "TurnRight"),
    (+1, -1, -1, -1): ("obstacle avoidance", "TurnLeft"),
    (-1, -1, -1, -1): ("default", "Forward"),
    (-1, +1, -1, -1): ("obstacle avoidance", "TurnRight"),
    (+1, +1, -1, -1): ("obstacle avoidance", "Backward"),
}

#: the book's time scheduling (Fig. 5.43): Om for t1 ≈ 3.2 s, then Cm until t2 ≈ 16.9 s, repeated
OM_SECONDS = 3.2
CM_SECONDS = 13.7
#: Fig. 6.24: the machine stops when one auditory channel's amplitude is above this
STOP_THRESHOLD = 0.37


def binary(value: float) -> int:
    """A preprocessing output as the table's ±1 (active above 0)."""
    return 1 if value > 0.0 else -1


def book_amplitude(block: np.ndarray) -> np.ndarray:
    """Each channel's amplitude on the book's scale, from one control period's samples (k, 2).

    The tone's amplitude is estimated as √2 · RMS (exact for a sine, and less sensitive to the motor noise's
    spikes than the peak), then read as the MBoard's 7-bit amplitude reading (0 = silence, 128 = full level) mapped
    onto [−1, 1] like every sensor: 2·A − 1 (docs/controllers.md explains the choice). Silence reads −1."""
    if len(block) == 0:
        return np.full(block.shape[1], -1.0)
    amplitude = np.sqrt(2.0 * np.mean(np.square(block), axis=0))
    return cast(np.ndarray, np.minimum(2.0 * amplitude - 1.0, 1.0))


@dataclass(frozen=True)
class Schedule:
    """Om for ``om_seconds``, then Cm for ``cm_seconds``, repeated from t = 0."""

    om_seconds: float = OM_SECONDS
    cm_seconds: float = CM_SECONDS

    def __post_init__(self) -> None:
        for key in ("om_seconds", "cm_seconds"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{key} must be a non-negative number of seconds, got {value}")
        if self.om_seconds + self.cm_seconds <= 0:
            raise ValueError("the schedule's cycle (om_seconds + cm_seconds) must be positive")

    def mode(self, t: float) -> str:
        """``"Om"`` or ``"Cm"`` at time ``t`` (s)."""
        return "Om" if t % (self.om_seconds + self.cm_seconds) < self.om_seconds else "Cm"


def fuse(irr: int, irl: int, ar: int, al: int, mode: str = "Cm", stop: bool = False) -> str:
    """The action for one control step: Stop when ``stop``; in Om the auditory channel counts as silent."""
    if stop:
        return "Stop"
    if mode == "Om":
        ar = al = -1
    return TABLE_5_1[(irr, irl, ar, al)][1]
