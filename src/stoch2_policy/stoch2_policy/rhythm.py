"""The rhythm generator: the scripted bound's foot trajectories driven by a phase the policy paces.

As in Policies Modulating Trajectory Generators (Iscen et al., 2018) and CPG-RL
(Bellegarda and Ijspeert, 2022), the phase is controller state: each control step the
policy chooses the generator's frequency f and stride scale s, and

    action_t  = BoundGait.at_phase(phi_t / 2 pi, s_t)      (the generator's 5-D action)
    phi_{t+1} = (phi_t + 2 pi f_t dt) mod 2 pi             (dt: the control period)

so the observation of step t carries (sin phi_t, cos phi_t), the action of step t uses
phi_t, and f_t takes effect from the next step. reset() puts phi back to 0 (touchdown
of the front pair, as the scripted bound at t = 0). Pure numpy, no wall time: the env,
the in-process evaluation and the policy node step the same object the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stoch2_policy.gait import BoundGait
from stoch2_sim.config import SimConfig

TWO_PI = 2.0 * math.pi


def geometric(u: float, low: float, high: float) -> float:
    """[-1, 1] -> [low, high] on a log scale: -1 -> low, 0 -> sqrt(low high), +1 -> high."""
    u = min(max(float(u), -1.0), 1.0)
    return low * (high / low) ** (0.5 * (u + 1.0))


@dataclass(frozen=True)
class RhythmConfig:
    """Ranges of the policy's rhythm outputs; the defaults halve and double the scripted 5.4 Hz."""

    frequency_min_hz: float = 2.7  # [Hz] at output -1 (half the scripted clock)
    frequency_max_hz: float = 10.8  # [Hz] at output +1 (twice it); output 0 gives 5.4 Hz
    stride_min: float = 0.5  # alpha-sweep scale at output -1 (0 gives 1: the scripted sweep)
    stride_max: float = 2.0  # alpha-sweep scale at output +1
    control_dt_s: float = field(default_factory=lambda: SimConfig().control_dt_s)  # [s]

    def __post_init__(self):
        for low, high in (("frequency_min_hz", "frequency_max_hz"), ("stride_min", "stride_max")):
            lo, hi = getattr(self, low), getattr(self, high)
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo <= hi):
                raise ValueError(f"rhythm: need 0 < {low} <= {high}, got {lo!r} and {hi!r}")
        if not (math.isfinite(self.control_dt_s) and self.control_dt_s > 0.0):
            raise ValueError(f"rhythm: control_dt_s must be > 0, got {self.control_dt_s!r}")

    def frequency_hz(self, u: float) -> float:
        """Policy output in [-1, 1] -> generator frequency [Hz]."""
        return geometric(u, self.frequency_min_hz, self.frequency_max_hz)

    def stride_scale(self, u: float) -> float:
        """Policy output in [-1, 1] -> scale of the alpha sweep."""
        return geometric(u, self.stride_min, self.stride_max)


class RhythmGenerator:
    """The bound's foot trajectories as a function of a phase [rad] advanced per control step."""

    def __init__(self, config: RhythmConfig | None = None, gait: BoundGait | None = None):
        self.config = config or RhythmConfig()
        self.gait = gait or BoundGait()
        self.phase_rad = 0.0

    def reset(self) -> None:
        """Restart the phase at 0 (front-pair touchdown)."""
        self.phase_rad = 0.0

    def observation(self) -> np.ndarray:
        """(sin phi, cos phi) of the current phase (float32)."""
        return np.array([math.sin(self.phase_rad), math.cos(self.phase_rad)], dtype=np.float32)

    def action(self, stride_scale: float = 1.0) -> np.ndarray:
        """The generator's physical 5-D action at the current phase."""
        return self.gait.at_phase(self.phase_rad / TWO_PI, stride_scale)

    def advance(self, frequency_hz: float) -> None:
        """One control period at `frequency_hz`: phi += 2 pi f dt, wrapped to [0, 2 pi)."""
        step = TWO_PI * frequency_hz * self.config.control_dt_s
        self.phase_rad = (self.phase_rad + step) % TWO_PI
