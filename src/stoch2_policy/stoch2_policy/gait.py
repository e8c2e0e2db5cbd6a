"""Open-loop scripted bound in the 5-D action space: the baseline controller.

Each pair's foot runs a stance sweep (alpha from +sweep to -sweep at the stance
radius) and a swing (the foot lifted by shortening r and brought forward); the rear
pair runs half a cycle behind the front pair, and the spine flexes while the feet
gather under the body and extends while they spread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BoundGait:
    """Parameters of the scripted bound (defaults: a random search, docs/robot.md)."""

    frequency_hz: float = 5.4  # [Hz] stride frequency
    duty: float = 0.55  # stance fraction of a cycle
    stance_r_m: float = 0.197  # [m] hip-to-foot distance in stance
    lift_m: float = 0.044  # [m] r shortened at mid-swing
    push_m: float = 0.022  # [m] r lengthened at mid-stance (vertical thrust)
    sweep_rad: float = 0.174  # [rad] alpha goes +sweep -> -sweep in stance
    alpha_offset_rad: float = -0.123  # [rad] centre of the sweep
    rear_lag: float = 0.40  # rear pair's phase lag behind the front pair [cycles]
    spine_rad: float = 0.113  # [rad] spine amplitude (beta = -spine at front touchdown)
    spine_lag: float = -0.32  # spine phase shift [cycles]

    def foot(self, phase: float, stride_scale: float = 1.0) -> tuple[float, float]:
        """(r, alpha) of one pair at its phase in [0, 1), 0 = touchdown.

        stride_scale multiplies the alpha sweep (1: the scripted stride)."""
        phase %= 1.0
        sweep = self.sweep_rad * stride_scale
        if phase < self.duty:
            s = phase / self.duty
            r = self.stance_r_m + self.push_m * math.sin(math.pi * s)
            return r, self.alpha_offset_rad + sweep * (1.0 - 2.0 * s)
        s = (phase - self.duty) / (1.0 - self.duty)
        alpha = self.alpha_offset_rad - sweep * math.cos(math.pi * s)
        return self.stance_r_m - self.lift_m * math.sin(math.pi * s), alpha

    def at_phase(self, phase: float, stride_scale: float = 1.0) -> np.ndarray:
        """Physical 5-D action at the front pair's phase [cycles]."""
        r_f, a_f = self.foot(phase, stride_scale)
        r_b, a_b = self.foot(phase - self.rear_lag, stride_scale)
        beta = -self.spine_rad * math.cos(2.0 * math.pi * (phase - self.spine_lag))
        return np.array([r_f, a_f, r_b, a_b, beta])

    def action(self, time_s: float) -> np.ndarray:
        """Physical 5-D action at `time_s` (the fixed clock: phase = time * frequency)."""
        return self.at_phase(time_s * self.frequency_hz)
