"""Summaries of runs: the metrics of a Trace, their mean over trials, and a screenful.

Pure numpy: works on bags without PyBullet; the in-process evaluation uses it too.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np

from stoch2_analysis import metrics as M
from stoch2_analysis.trace import Trace
from stoch2_sim import robot as R

METRIC_KEYS = ("mean_speed_mps", "distance_m", "froude", "body_lengths_per_s", "cot",
               "stride_length_m", "stride_frequency_hz", "pair_phase_lag_deg",
               "com_height_m", "peak_leg_torque_nm", "rms_leg_torque_nm",
               "p95_leg_torque_nm", "leg_torque_at_limit_fraction", "spine_work_share",
               "yaw_drift_deg")

METRIC_LABELS = {
    "mean_speed_mps": "forward speed [m/s]",
    "distance_m": "distance covered [m]",
    "froude": "Froude number v²/(g·l0)",
    "body_lengths_per_s": "speed [body lengths/s]",
    "cot": "cost of transport (positive work / weight·distance)",
    "stride_length_m": "stride length [m]",
    "stride_frequency_hz": "stride frequency [Hz]",
    "pair_phase_lag_deg": "rear pair behind the front pair [deg]",
    "com_height_m": "mean base height [m]",
    "peak_leg_torque_nm": "peak leg motor torque [N m]",
    "rms_leg_torque_nm": "RMS leg motor torque [N m]",
    "p95_leg_torque_nm": "95th-percentile leg motor torque [N m]",
    "leg_torque_at_limit_fraction": "share of time leg motors are at the torque limit",
    "spine_work_share": "share of the positive work done by the spine motors",
    "falls": "falls",
}
"""What each metric is, with its unit, for tables and plots read by people."""


def summarize(trace: Trace) -> dict:
    """Metrics of one trace; metrics whose inputs are missing are None (never 0)."""
    out: dict = {k: None for k in METRIC_KEYS}
    out["peak_torque_nm"] = None
    t = trace.time_s
    if trace.base_position is not None:
        x = trace.base_position[:, 0]
        speed = M.mean_speed_mps(x, t)
        out.update(mean_speed_mps=speed, distance_m=M.distance_m(x), froude=M.froude(speed),
                   body_lengths_per_s=M.body_lengths_per_s(speed),
                   com_height_m=float(trace.base_position[:, 2].mean()))
        if trace.effort is not None and trace.velocity is not None:
            work = M.positive_work_j(trace.effort, trace.velocity, t)
            out["cot"] = M.cost_of_transport(work, M.distance_m(x))
            spine = list(R.SPINE_INDEX)
            spine_work = M.positive_work_j(trace.effort[:, spine], trace.velocity[:, spine], t)
            out["spine_work_share"] = spine_work / work if work > 0 else None
    if trace.position is not None and len(t) > 8:
        front = trace.position[:, R.HIP_INDEX["fl"]]
        back = trace.position[:, R.HIP_INDEX["bl"]]
        out["pair_phase_lag_deg"] = M.pair_phase_lag_deg(front, back, t)
        if trace.base_position is not None and trace.orientation is not None:
            feet = M.feet_world(trace.position, trace.base_position, trace.orientation)
            touchdowns = M.touchdown_indices(M.stance_mask(feet[..., 2]))
            strides = M.stride_lengths_m(feet[..., 0], touchdowns)
            out["stride_length_m"] = float(strides.mean()) if len(strides) else None
            out["stride_frequency_hz"] = M.stride_frequency_hz(t, touchdowns)
    if trace.effort is not None:
        peaks = M.peak_abs(trace.effort)
        out["peak_torque_nm"] = dict(zip(R.MOTOR_JOINTS, peaks.tolist(), strict=True))
        legs = [i for i in range(R.NUM_MOTORS) if i not in R.SPINE_INDEX]
        out["peak_leg_torque_nm"] = float(peaks[legs].max())
        out["rms_leg_torque_nm"] = float(np.sqrt(np.mean(trace.effort[:, legs] ** 2)))
        out["p95_leg_torque_nm"] = M.percentile_abs(trace.effort[:, legs], 95.0)
        out["leg_torque_at_limit_fraction"] = M.fraction_at_limit(trace.effort[:, legs],
                                                                  R.TORQUE_LIMIT_NM)
    if trace.orientation is not None and len(t) > 1:
        out["yaw_drift_deg"] = M.yaw_drift_deg(trace.orientation)
    out["fell"] = trace.fell
    return out


def aggregate(per_trial: list[dict], config) -> dict:
    """Mean (and std) over trials, the fall count and the run's own settings."""
    result: dict = {}
    for key in METRIC_KEYS:
        values = [r[key] for r in per_trial if r[key] is not None and not math.isnan(r[key])]
        result[key] = float(np.mean(values)) if values else None
        result[f"{key}_std"] = float(np.std(values)) if values else None
    peaks = [r["peak_torque_nm"] for r in per_trial if r["peak_torque_nm"]]
    result["peak_torque_nm"] = ({j: float(np.mean([p[j] for p in peaks])) for j in peaks[0]}
                                if peaks else None)
    result["falls"] = sum(bool(r["fell"]) for r in per_trial)
    result.update(asdict(config))
    result["per_trial"] = per_trial
    return result


def _fmt(value, unit: str = "", digits: int = 3) -> str:
    return "missing" if value is None else f"{value:.{digits}f}{unit}"


def format_summary(result: dict) -> str:
    """A screenful for people."""
    lines = [
        f"controller {result['controller']}  spine {result['spine']}  v_des "
        f"{result['v_des']} m/s  {result['trials']} x {result['seconds']} s  seed {result['seed']}",
        f"  mean speed      {_fmt(result['mean_speed_mps'], ' m/s')}"
        f"  (+- {_fmt(result['mean_speed_mps_std'])})",
        f"  distance        {_fmt(result['distance_m'], ' m')}",
        f"  Froude          {_fmt(result['froude'])}",
        f"  body lengths/s  {_fmt(result['body_lengths_per_s'])}",
        f"  cost of transp. {_fmt(result['cot'])}",
        f"  stride length   {_fmt(result['stride_length_m'], ' m')}"
        f"  at {_fmt(result['stride_frequency_hz'], ' Hz', 2)}",
        f"  peak torque     {_fmt(result['peak_leg_torque_nm'], ' N m', 2)} (largest leg motor)"
        f"  p95 {_fmt(result['p95_leg_torque_nm'], ' N m', 2)}"
        f"  at limit {_fmt(result['leg_torque_at_limit_fraction'], '', 2)}",
        f"  rear-front lag  {_fmt(result['pair_phase_lag_deg'], ' deg', 0)}"
        "  (bound: pairs alternate, far from 0)",
        f"  falls           {result['falls']} of {result['trials']}",
    ]
    return "\n".join(lines)
