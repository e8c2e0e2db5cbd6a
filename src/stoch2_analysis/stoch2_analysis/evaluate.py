"""Evaluate a controller in-process (no ROS): speed, distance, Froude, CoT, falls.

    python -m stoch2_analysis.evaluate --controller scripted --spine active \
        --v-des 2.0 --seconds 10 --trials 5 --seed 0 --json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass

import numpy as np

from stoch2_analysis import metrics as M
from stoch2_analysis.trace import Trace, TraceRecorder
from stoch2_policy import observation
from stoch2_policy.controllers import Controller, command, make_controller
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig, Simulator

METRIC_KEYS = ("mean_speed_mps", "distance_m", "froude", "body_lengths_per_s", "cot",
               "stride_length_m", "stride_frequency_hz", "pair_phase_lag_deg",
               "com_height_m", "peak_leg_torque_nm")


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation's settings: everything needed to re-run it."""

    controller: str = "scripted"  # 'scripted', 'spine', 'rigid' or a policy file
    spine: str = "active"  # 'active' or 'rigid'
    v_des: float = 2.0  # [m/s] commanded speed (recorded; scripted ignores it)
    seconds: float = 10.0  # [s] simulated time per trial
    trials: int = 1
    seed: int = 0  # trial k uses seed + k
    start_noise_rad: float = 0.01  # [rad] start-pitch noise so that trials differ

    def sim_config(self, trial: int = 0) -> SimConfig:
        """The simulator settings of trial `trial`."""
        return SimConfig(spine_mode=self.spine, seed=self.seed + trial,
                         start_noise_rad=self.start_noise_rad)


def run_trial(sim_config: SimConfig, controller: Controller, seconds: float) -> Trace:
    """Run one episode, stopping early on a fall; returns its trace."""
    sim = Simulator(sim_config)
    try:
        controller.reset()
        state = sim.state
        recorder = TraceRecorder()
        recorder.add(state)
        fell = False
        for _ in range(round(seconds / sim_config.control_dt_s)):
            targets = command(controller, observation.from_state(state), state.time_s,
                              sim_config.spine_mode)
            state = sim.step(targets.position)
            recorder.add(state)
            if R.is_fallen(state.imu_orientation, state.base_position[2]):
                fell = True
                break
        return recorder.trace(fell=fell)
    finally:
        sim.close()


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
    out["fell"] = trace.fell
    return out


def aggregate(per_trial: list[dict], config: EvalConfig) -> dict:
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


def evaluate(config: EvalConfig) -> dict:
    """Run all trials of `config` and aggregate them."""
    controller = make_controller(config.controller)
    per_trial = [summarize(run_trial(config.sim_config(k), controller, config.seconds))
                 for k in range(config.trials)]
    return aggregate(per_trial, config)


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
        f"  peak torque     {_fmt(result['peak_leg_torque_nm'], ' N m', 2)} (largest leg motor)",
        f"  rear-front lag  {_fmt(result['pair_phase_lag_deg'], ' deg', 0)}"
        "  (bound: pairs alternate, far from 0)",
        f"  falls           {result['falls']} of {result['trials']}",
    ]
    return "\n".join(lines)


def parse_args(argv: list[str] | None = None) -> tuple[EvalConfig, bool]:
    """Command line -> (EvalConfig, print JSON?)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    d = EvalConfig()
    ap.add_argument("--controller", default=d.controller)
    ap.add_argument("--spine", choices=("active", "rigid"), default=d.spine)
    ap.add_argument("--v-des", type=float, default=d.v_des)
    ap.add_argument("--seconds", type=float, default=d.seconds)
    ap.add_argument("--trials", type=int, default=d.trials)
    ap.add_argument("--seed", type=int, default=d.seed)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    config = EvalConfig(controller=args.controller, spine=args.spine, v_des=args.v_des,
                        seconds=args.seconds, trials=args.trials, seed=args.seed)
    return config, args.json


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    config, as_json = parse_args(argv)
    try:
        result = evaluate(config)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result) if as_json else format_summary(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
