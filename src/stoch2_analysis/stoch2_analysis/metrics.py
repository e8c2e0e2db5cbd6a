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
