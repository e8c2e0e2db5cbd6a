"""Stoch2Bound-v0: the simulator core with the shared observation and action code.

Reward (the study's): r = w_vel * exp(-(v - v_des)^2 / (2 sigma^2)) - w_E * dE, i.e.
w_vel * N(v_des, sigma^2) * sigma * sqrt(2 pi), with dE = sum |tau * omega| dt over the
10 motors during the control step (summed at physics rate by the simulator). With
w_pitch > 0 (not the study's; 0 by default) a pitch term - w_pitch * pitch^2 [rad] is
added: the 60 s falls of the lateral policies are pitch-overs (docs/learning.md). With
w_heading > 0 (not the study's; 0 by default) a heading term - w_heading * min(e^2,
heading_cap_rad^2) is added, e the yaw since the episode's first step (the lateral
stabiliser's reference): for a policy with a steering output (lateral_steer_residual),
which can act on it. The cap keeps a turned robot's step reward mostly above zero, so
that ending an episode by a fall does not pay.

Training episodes end when the robot falls (robot.is_fallen: |pitch| > 35 deg, |roll| >
30 deg or the body low), or, with `terminate_pitch_deg` / `terminate_roll_deg` set below
those, when the body tips past the tighter angle: a margin that ends an episode long
before a fall, so that the rare pitch-overs of long runs become frequent terminations in
training. `info["fell"]` is always the robot's own criterion (the periodic checks and
every evaluation count falls by it).

With `speed_command=True` the env trains one policy for a range of speeds: the target
v_des is drawn uniformly from [v_des_min, v_des_max] at each reset and again every
`command_hold_steps`, and is appended to the observation (35-D). `reset(options=
{"v_des": v})` holds a fixed command for the whole episode (evaluation).

With `stand_start_prob` > 0 that share of the episodes starts standing: after the reset
the robot holds controllers.STAND_ACTION for a time drawn from [stand_start_min_s,
stand_start_max_s] (not steps of the episode), and the policy takes over from there, as
StandFirst hands over in an evaluation or on the robot. The others start as the study's
do, the gait beginning with the body dropped from its start height.

The env owns the prior (`prior.Prior`) and takes the policy's raw output in
[-1, 1]^action_dim: 5-D for 'none' (the study's method) and 'scripted', 7-D for
'rhythm' (residual, frequency, stride scale), whose observation carries the generator's
phase (sin phi, cos phi) after the 34 and before the command.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import gymnasium as gym
import numpy as np

from stoch2_policy import action as A
from stoch2_policy import observation as O
from stoch2_policy.controllers import STAND_ACTION
from stoch2_policy.gait import BoundGait
from stoch2_policy.lateral import STEER_NAMES, LateralConfig
from stoch2_policy.prior import PRIORS, RHYTHM_NAMES, Prior
from stoch2_policy.rhythm import RhythmConfig
from stoch2_sim import robot as R
from stoch2_sim.config import is_real
from stoch2_sim.geometry import rpy_of, wrap_angle
from stoch2_sim.simulator import SimConfig, Simulator


@dataclass(frozen=True)
class EnvConfig:
    """Settings of the training environment."""

    v_des: float = 2.0  # [m/s] target forward speed
    sigma: float = 1.0  # [m/s] width of the speed reward (the study does not give it)
    w_vel: float = 1.0  # weight of the speed term
    w_energy: float = 0.02  # [1/J] weight of the energy term
    w_pitch: float = 0.0  # [1/rad^2] weight of the body-pitch penalty (not the study's; 0: off)
    episode_steps: int = 1000  # control steps per episode (10 s at 100 Hz)
    spine: str = "active"  # 'active' or 'rigid'
    prior: str = "scripted"  # 'scripted': residual on the scripted bound; 'none': plain;
    #                         'rhythm': residual on the generator whose rhythm the policy sets
    residual_scale: float = 0.5  # largest residual, in normalised action units
    randomize: bool = False  # domain randomisation of friction and motor strength
    start_noise_rad: float = 0.01  # [rad] start-pitch noise
    speed_command: bool = False  # the target speed is an input, drawn per episode
    v_des_min: float = 0.4  # [m/s] range the command is drawn from
    v_des_max: float = 2.6  # [m/s]
    command_hold_steps: int = 250  # control steps between command draws
    rhythm_frequency_min_hz: float = 2.7  # [Hz] 'rhythm': generator frequency at output -1
    rhythm_frequency_max_hz: float = 10.8  # [Hz] at output +1 (0 gives the geometric mean)
    rhythm_stride_min: float = 0.5  # 'rhythm': alpha-sweep scale at output -1
    rhythm_stride_max: float = 2.0  # at output +1 (0 gives the geometric mean)
    spine_torque_limit_nm: float = 7.0  # [N m] spine motors' torque limit (SimConfig's)
    lateral_kp_roll: float = 0.0  # [m/rad] lateral stabiliser (lateral.py; 0 gains: off)
    lateral_kd_roll: float = 0.0  # [m s/rad]
    lateral_kp_yaw: float = 0.0  # [1/rad]
    lateral_kd_yaw: float = 0.0  # [s/rad]
    lateral_ki_yaw: float = 0.0  # [1/(rad s)] heading integral (0: the PD law)
    lateral_steer_residual: float = 0.0  # the policy's own steering output adds up to this
    #                                      to the heading law's (0: no such output)
    w_heading: float = 0.0  # [1/rad^2] weight of the heading penalty (not the study's; 0: off)
    heading_cap_rad: float = 0.5  # [rad] the penalty stops growing past this heading error
    terminate_pitch_deg: float = R.FALL_PITCH_DEG  # [deg] training episodes end past this
    #                                                |pitch| (default: the fall criterion)
    terminate_roll_deg: float = R.FALL_ROLL_DEG  # [deg] and past this |roll|
    observe_rates: bool = False  # the policy also takes the body's roll, pitch and yaw rates
    #                              (not the study's; observation.RATE_NAMES)
    push_interval_s: float = 0.0  # [s] mean time between pushes on the body (SimConfig's; 0: none)
    push_speed_mps: float = 0.0  # [m/s] horizontal velocity change of each push
    stand_start_prob: float = 0.0  # share of episodes that start standing (0: none, the study's)
    stand_start_min_s: float = 0.3  # [s] such an episode first stands (STAND_ACTION) for a
    stand_start_max_s: float = 1.0  # [s]   time drawn uniformly from this range

    def __post_init__(self):
        if self.prior not in PRIORS:
            raise ValueError(f"prior must be one of {list(PRIORS)}, got {self.prior!r}")
        for name, fall_deg in (("terminate_pitch_deg", R.FALL_PITCH_DEG),
                               ("terminate_roll_deg", R.FALL_ROLL_DEG)):
            value = getattr(self, name)
            if not (is_real(value) and 0.0 < value <= fall_deg):
                raise ValueError(f"{name} must be in (0, {fall_deg:g}] (the robot falls "
                                 f"past {fall_deg:g} deg), got {value!r}")
        for name in ("w_heading", "heading_cap_rad"):
            if not (is_real(getattr(self, name)) and getattr(self, name) >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got "
                                 f"{getattr(self, name)!r}")
        if not (is_real(self.stand_start_prob) and 0.0 <= self.stand_start_prob <= 1.0):
            raise ValueError(f"stand_start_prob must be in [0, 1], got {self.stand_start_prob!r}")
        if not (is_real(self.stand_start_min_s) and is_real(self.stand_start_max_s)
                and 0.0 <= self.stand_start_min_s <= self.stand_start_max_s):
            raise ValueError("stand_start_min_s and stand_start_max_s must be finite with "
                             f"0 <= min <= max, got {self.stand_start_min_s!r} and "
                             f"{self.stand_start_max_s!r}")

    @property
    def margin_rad(self) -> tuple[float, float] | None:
        """(pitch, roll) limits [rad] tighter than the fall criterion, or None."""
        if (self.terminate_pitch_deg, self.terminate_roll_deg) == (R.FALL_PITCH_DEG,
                                                                   R.FALL_ROLL_DEG):
            return None
        return math.radians(self.terminate_pitch_deg), math.radians(self.terminate_roll_deg)

    def robot_criterion(self) -> EnvConfig:
        """This config with episodes ending at the robot's fall criterion only."""
        return replace(self, terminate_pitch_deg=R.FALL_PITCH_DEG,
                       terminate_roll_deg=R.FALL_ROLL_DEG)

    @property
    def obs_names(self) -> tuple[str, ...]:
        """The observation's entries: 34 [+ phase for 'rhythm'] [+ command]."""
        return O.input_layout(self.prior == "rhythm", self.speed_command, self.observe_rates)[0]

    @property
    def obs_dim(self) -> int:
        """Observation size: 34, + 2 phase inputs for 'rhythm', + 3 body rates with
        observe_rates, + 1 for the speed command."""
        return len(self.obs_names)

    @property
    def action_names(self) -> tuple[str, ...]:
        """What each policy output drives: the 5-D action [+ the rhythm's two] [+ the
        steering output]."""
        return (A.ACTION_NAMES + (RHYTHM_NAMES if self.prior == "rhythm" else ())
                + (STEER_NAMES if self.lateral_steer_residual > 0 else ()))

    @property
    def action_dim(self) -> int:
        """Policy output size: 5, or 7 for 'rhythm'; one more with a steering output."""
        return len(self.action_names)

    def prior_gait(self) -> BoundGait | None:
        """The gait of the prior ('scripted' and 'rhythm' share its shape), or None."""
        return None if self.prior == "none" else BoundGait()

    def make_prior(self, control_dt_s: float | None = None) -> Prior:
        """The prior the policy's output acts on; its rhythm steps every `control_dt_s` [s]
        (default: the simulator's default control period, which the env runs)."""
        rhythm = None
        dt = {} if control_dt_s is None else {"control_dt_s": control_dt_s}
        if self.prior == "rhythm":
            rhythm = RhythmConfig(frequency_min_hz=self.rhythm_frequency_min_hz,
                                  frequency_max_hz=self.rhythm_frequency_max_hz,
                                  stride_min=self.rhythm_stride_min,
                                  stride_max=self.rhythm_stride_max, **dt)
        lateral = LateralConfig(kp_roll_m_per_rad=self.lateral_kp_roll,
                                kd_roll_m_s_per_rad=self.lateral_kd_roll,
                                kp_yaw=self.lateral_kp_yaw, kd_yaw_s=self.lateral_kd_yaw,
                                ki_yaw_per_s=self.lateral_ki_yaw,
                                steer_residual=self.lateral_steer_residual, **dt)
        return Prior(self.prior, self.residual_scale, self.prior_gait(), rhythm, lateral,
                     self.observe_rates, control_dt_s)


def reward_terms(speed_mps: float, energy_j: float, config: EnvConfig,
                 v_des: float | None = None, pitch_rad: float = 0.0,
                 heading_rad: float = 0.0) -> dict[str, float]:
    """The study's reward as named, weighted terms (their sum is the reward), and the
    pitch and heading penalties when config.w_pitch or config.w_heading > 0.

    v_des: the current target speed (default config.v_des)."""
    v_des = config.v_des if v_des is None else v_des
    velocity = np.exp(-((speed_mps - v_des) ** 2) / (2.0 * config.sigma**2))
    terms = {"velocity": config.w_vel * float(velocity), "energy": -config.w_energy * energy_j}
    if config.w_pitch > 0.0:
        terms["pitch"] = -config.w_pitch * pitch_rad**2
    if config.w_heading > 0.0:
        terms["heading"] = -config.w_heading * min(heading_rad**2, config.heading_cap_rad**2)
    return terms


class Stoch2BoundEnv(gym.Env):
    """Gymnasium env: observation of config.obs_dim, raw policy output of config.action_dim."""

    metadata = {"render_modes": []}

    def __init__(self, **kwargs):
        self.config = EnvConfig(**kwargs)
        self._margin = self.config.margin_rad
        self._prior = self.config.make_prior(self._sim_config(0).control_dt_s)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.config.obs_dim,),
                                                np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (self.config.action_dim,), np.float32)
        self._sim: Simulator | None = None
        self._steps = 0
        self._t0 = 0.0  # [s] the simulator's time at the episode's first step
        self.v_des = self.config.v_des
        self._fixed_command = False

    def _sim_config(self, seed: int) -> SimConfig:
        cfg = SimConfig(spine_mode=self.config.spine, seed=seed,
                        start_noise_rad=self.config.start_noise_rad,
                        spine_torque_limit_nm=self.config.spine_torque_limit_nm,
                        push_interval_s=self.config.push_interval_s,
                        push_speed_mps=self.config.push_speed_mps)
        if self.config.randomize:
            rng = np.random.default_rng(seed)
            cfg = SimConfig(**{**asdict(cfg), "friction": float(rng.uniform(0.55, 0.8)),
                               "torque_limit_nm": float(rng.uniform(5.0, 8.0))})
        return cfg

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a new episode at the robot's zero pose."""
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(0, 2**31 - 1))
        if self._sim is None or self.config.randomize:
            if self._sim is not None:
                self._sim.close()
            self._sim = Simulator(self._sim_config(episode_seed))
        state = self._sim.reset(seed=episode_seed)
        stand_steps = self._stand_steps()
        if stand_steps:  # not steps of the episode: the policy starts from there
            stand = A.joint_targets(np.array(STAND_ACTION), self.config.spine).position
            for _ in range(stand_steps):
                state = self._sim.step(stand)
        self._t0 = state.time_s
        self._yaw0 = rpy_of(state.imu_orientation)[2]  # the heading penalty's reference
        self._prior.reset()
        self._steps = 0
        self._x = float(state.base_position[0])
        fixed = (options or {}).get("v_des")
        self._fixed_command = fixed is not None
        self.v_des = float(fixed) if fixed is not None else self._draw_command()
        return self._observe(state), {"v_des": self.v_des}

    def _stand_steps(self) -> int:
        """Control steps this episode stands first (controllers.StandFirst's pose): 0, or with
        probability stand_start_prob a time drawn from [stand_start_min_s, stand_start_max_s].
        Nothing is drawn when stand_start_prob is 0, so episodes are as they were."""
        if self.config.stand_start_prob == 0.0:
            return 0
        if self.np_random.uniform() >= self.config.stand_start_prob:
            return 0
        seconds = self.np_random.uniform(self.config.stand_start_min_s,
                                         self.config.stand_start_max_s)
        return round(seconds / self._sim.config.control_dt_s)

    def _draw_command(self) -> float:
        if not self.config.speed_command:
            return self.config.v_des
        return float(self.np_random.uniform(self.config.v_des_min, self.config.v_des_max))

    def _observe(self, state) -> np.ndarray:
        command = self.v_des if self.config.speed_command else None
        self._obs34 = O.from_state(state)  # the lateral stabiliser reads its quaternion
        return O.policy_input(self._obs34, self._prior.observation(self._obs34), command)

    def step(self, action):
        """One control step; returns (obs, reward, terminated, truncated, info)."""
        sim = self._sim
        physical = self._prior.action(action, sim.state.time_s - self._t0, self._obs34)
        state = sim.step(A.joint_targets(physical, self.config.spine).position)
        self._steps += 1
        x = float(state.base_position[0])
        speed = (x - self._x) / sim.config.control_dt_s
        self._x = x
        roll, pitch, heading = 0.0, 0.0, 0.0
        if self.config.w_pitch > 0.0 or self._margin or self.config.w_heading > 0.0:
            roll, pitch, yaw = rpy_of(state.imu_orientation)
            heading = wrap_angle(yaw - self._yaw0)
        terms = reward_terms(speed, state.energy_j, self.config, self.v_des, pitch, heading)
        fell = R.is_fallen(state.imu_orientation, state.base_position[2])
        terminated = fell or bool(self._margin and (abs(pitch) > self._margin[0]
                                                    or abs(roll) > self._margin[1]))
        truncated = self._steps >= self.config.episode_steps
        info = {"speed_mps": speed, "energy_j": state.energy_j, "v_des": self.v_des, "fell": fell,
                **{f"reward/{k}": v for k, v in terms.items()}}
        if self._prior.phase_inputs:
            info["frequency_hz"] = self._prior.frequency_hz
        if (self.config.speed_command and not self._fixed_command
                and self._steps % self.config.command_hold_steps == 0):
            self.v_des = self._draw_command()  # the next observation carries the new command
        return self._observe(state), float(sum(terms.values())), terminated, truncated, info

    def heading_rad(self) -> float:
        """The body's yaw since the episode's start [rad], wrapped to [-pi, pi)."""
        return wrap_angle(rpy_of(self._sim.state.imu_orientation)[2] - self._yaw0)

    def close(self):
        """Release the simulator."""
        if self._sim is not None:
            self._sim.close()
            self._sim = None
