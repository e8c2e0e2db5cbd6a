"""Gait metrics as pure functions of arrays: written once, used on sim runs and on bags."""

from __future__ import annotations

import math

import numpy as np

from stoch2_sim import robot as R


def distance_m(base_x: np.ndarray) -> float:
    """Forward distance covered [m]."""
    return float(base_x[-1] - base_x[0]) if len(base_x) else 0.0


def mean_speed_mps(base_x: np.ndarray, time_s: np.ndarray) -> float:
    """Mean forward speed over the samples [m/s]."""
    duration = float(time_s[-1] - time_s[0]) if len(time_s) > 1 else 0.0
    return distance_m(base_x) / duration if duration > 0 else 0.0


def froude(speed_mps: float, leg_length_m: float = R.LEG_LENGTH_L0_M) -> float:
    """Froude number v^2 / (g l0)."""
    return speed_mps**2 / (R.GRAVITY_MPS2 * leg_length_m)


def body_lengths_per_s(speed_mps: float, body_length_m: float = R.BODY_LENGTH_M) -> float:
    """Speed in body lengths per second."""
    return speed_mps / body_length_m


def positive_work_j(effort: np.ndarray, velocity: np.ndarray, time_s: np.ndarray) -> float:
    """Integral of sum over joints of max(tau * omega, 0) dt [J] (rectangle rule)."""
    dt = np.diff(time_s, prepend=time_s[0] - _period(time_s))
    power = np.clip(effort * velocity, 0.0, None).sum(axis=1)
    return float(np.sum(power * dt))


def cost_of_transport(work_j: float, distance: float, mass_kg: float = R.TOTAL_MASS_KG) -> float:
    """Positive-work cost of transport W / (M g X); NaN when the robot did not advance."""
    if distance <= 0:
        return math.nan
    return work_j / (mass_kg * R.GRAVITY_MPS2 * distance)


def _period(time_s: np.ndarray) -> float:
    return float(np.median(np.diff(time_s))) if len(time_s) > 1 else 0.0


def pair_phase_lag_deg(front: np.ndarray, back: np.ndarray, time_s: np.ndarray) -> float:
    """Phase of the back signal behind the front one at the front's dominant frequency.

    A bound gives about 180 deg (pairs alternate), a pronk about 0.
    """
    f = front - front.mean()
    b = back - back.mean()
    spec_f = np.fft.rfft(f)
    spec_b = np.fft.rfft(b)
    k = int(np.argmax(np.abs(spec_f[1:]))) + 1
    lag = np.angle(spec_f[k]) - np.angle(spec_b[k])
    return float(np.degrees(lag) % 360.0)


def dominant_frequency_hz(signal: np.ndarray, time_s: np.ndarray) -> float:
    """Frequency of the largest non-DC Fourier component."""
    spec = np.abs(np.fft.rfft(signal - signal.mean()))
    freqs = np.fft.rfftfreq(len(signal), _period(time_s))
    return float(freqs[int(np.argmax(spec[1:])) + 1])


def feet_world(position: np.ndarray, base_position: np.ndarray,
               orientation: np.ndarray) -> np.ndarray:
    """Foot centres in the world from joint angles and odometry; (T, 4, 3)."""
    from stoch2_policy.kinematics import feet_in_base_frame
    from stoch2_sim.geometry import quat_to_matrix

    local = feet_in_base_frame(position)
    return base_position[:, None, :] + np.einsum("tij,tkj->tki", quat_to_matrix(orientation),
                                                 local)


def stance_mask(foot_z: np.ndarray, down_m: float = R.FOOT_RADIUS_M + 0.004,
                up_m: float = R.FOOT_RADIUS_M + 0.012) -> np.ndarray:
    """Stance (True) or swing per sample and foot, with hysteresis between two heights."""
    mask = np.zeros(foot_z.shape, dtype=bool)
    state = foot_z[0] < down_m
    for t in range(foot_z.shape[0]):
        state = np.where(foot_z[t] < down_m, True, np.where(foot_z[t] > up_m, False, state))
        mask[t] = state
    return mask


def touchdown_indices(stance: np.ndarray) -> list[np.ndarray]:
    """Sample indices where each foot goes from swing to stance."""
    rises = np.diff(stance.astype(int), axis=0) == 1
    return [np.flatnonzero(rises[:, k]) + 1 for k in range(stance.shape[1])]


def stride_lengths_m(foot_x: np.ndarray, touchdowns: list[np.ndarray]) -> np.ndarray:
    """Forward distance between successive touchdowns of the same foot, all feet."""
    parts = [np.diff(foot_x[idx, k]) for k, idx in enumerate(touchdowns) if len(idx) > 1]
    return np.concatenate(parts) if parts else np.array([])


def stride_frequency_hz(time_s: np.ndarray, touchdowns: list[np.ndarray]) -> float:
    """Touchdowns per second of the same foot, averaged over feet."""
    periods = [np.diff(time_s[idx]) for idx in touchdowns if len(idx) > 1]
    periods = np.concatenate(periods) if periods else np.array([])
    return float(1.0 / periods.mean()) if len(periods) else math.nan


def cycle_profiles(signal: np.ndarray, starts: np.ndarray,
                   points: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std of a (T, J) signal over gait cycles, resampled to `points` phases."""
    cycles = []
    phase = np.linspace(0.0, 1.0, points, endpoint=False)
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        if b - a < 3:
            continue
        src = np.linspace(0.0, 1.0, b - a, endpoint=False)
        cycles.append(np.stack([np.interp(phase, src, signal[a:b, j])
                                for j in range(signal.shape[1])], axis=1))
    if not cycles:
        return np.full((points, signal.shape[1]), np.nan), np.full((points, signal.shape[1]),
                                                                   np.nan)
    stack = np.stack(cycles)
    return stack.mean(axis=0), stack.std(axis=0)


def peak_abs(values: np.ndarray) -> np.ndarray:
    """Largest magnitude per column."""
    return np.abs(values).max(axis=0)


def percentile_abs(values: np.ndarray, q: float) -> float:
    """q-th percentile [%] of the magnitudes, over all samples and columns."""
    return float(np.percentile(np.abs(values), q))


def fraction_at_limit(values: np.ndarray, limit: float, tolerance: float = 0.02) -> float:
    """Share of samples whose magnitude is within `tolerance` (relative) of `limit`."""
    return float(np.mean(np.abs(values) >= (1.0 - tolerance) * limit))


def yaw_drift_deg(orientation_xyzw: np.ndarray) -> float:
    """Heading at the end minus the heading at the start [deg], unwrapped (so a full turn
    reads 360, not 0); the heading is the body's yaw from its IMU quaternions."""
    from stoch2_sim.geometry import quat_to_rpy

    yaw = np.unwrap(quat_to_rpy(orientation_xyzw)[:, 2])
    return float(np.degrees(yaw[-1] - yaw[0]))
