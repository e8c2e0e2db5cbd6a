"""Evaluate a controller in-process (no ROS): speed, distance, Froude, CoT, falls.

    python -m stoch2_analysis.evaluate --controller scripted --spine active \
        --v-des 2.0 --seconds 10 --trials 5 --seed 0 --json
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

from stoch2_analysis.summary import aggregate, format_summary, summarize
from stoch2_analysis.trace import Trace, TraceRecorder
from stoch2_policy import observation
from stoch2_policy.controllers import Controller, command, make_controller
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig, Simulator


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation's settings: everything needed to re-run it."""

    controller: str = "scripted"  # 'scripted', 'spine', 'rigid' or a policy file
    spine: str = "active"  # 'active' or 'rigid'
    v_des: float = 2.0  # [m/s] commanded speed (input of speed-conditioned policies;
    #                    fixed-speed controllers run their own speed and only record it)
    seconds: float = 10.0  # [s] simulated time per trial
    trials: int = 1
    seed: int = 0  # trial k uses seed + k
    start_noise_rad: float = 0.01  # [rad] start-pitch noise so that trials differ
    spine_torque_limit_nm: float | None = None  # [N m] the spine motors' (None: SimConfig's,
    #                                            or the graph template's)
    push_interval_s: float = 0.0  # [s] mean time between pushes on the body (0: none)
    push_speed_mps: float = 0.0  # [m/s] horizontal velocity change of each push
    stand_s: float = 0.0  # [s] the controller stands this long first (controllers.StandFirst)
    stand_blend_s: float = 1.0  # [s] then crossfades into its gait this long (with stand_s)

    def sim_config(self, trial: int = 0) -> SimConfig:
        """The simulator settings of trial `trial`."""
        limit = ({} if self.spine_torque_limit_nm is None
                 else {"spine_torque_limit_nm": self.spine_torque_limit_nm})
        return SimConfig(spine_mode=self.spine, seed=self.seed + trial,
                         start_noise_rad=self.start_noise_rad, push_interval_s=self.push_interval_s,
                         push_speed_mps=self.push_speed_mps, **limit)

    @classmethod
    def trained(cls, controller: str, **settings) -> EvalConfig:
        """An evaluation of `controller` on the robot it was trained for: the spine mode and
        spine torque limit its policy file records (the defaults for the scripted bound and
        files that record none); `settings` set the other fields."""
        return cls(controller=controller, **trained_robot(controller), **settings)


def trained_robot(controller: str) -> dict:
    """{'spine', 'spine_torque_limit_nm'} a controller was trained with."""
    meta = getattr(make_controller(controller), "metadata", {})
    env = meta.get("env_config") or {}
    return {"spine": meta.get("spine", "active"),
            "spine_torque_limit_nm": float(env.get("spine_torque_limit_nm",
                                                   SimConfig.spine_torque_limit_nm))}


def labels_of(controllers: list[str]) -> list[str]:
    """Short unique names of controllers (file stems, else parent-stem)."""
    stems = [Path(c).stem for c in controllers]
    if len(set(stems)) == len(stems):
        return stems
    return [f"{Path(c).parent.name}-{Path(c).stem}" for c in controllers]


def run_trial(sim_config: SimConfig, controller: Controller, seconds: float,
              watch=None) -> Trace:
    """Run one episode, stopping early on a fall; returns its trace.

    watch(sim, step) is called before each control step (e.g. to grab video frames).
    """
    sim = Simulator(sim_config)
    try:
        controller.reset()
        state = sim.state
        recorder = TraceRecorder()
        recorder.add(state)
        fell = False
        for k in range(round(seconds / sim_config.control_dt_s)):
            if watch is not None:
                watch(sim, k)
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


def evaluate(config: EvalConfig) -> dict:
    """Run all trials of `config` and aggregate them."""
    controller = make_controller(config.controller, config.v_des, config.stand_s,
                                 config.stand_blend_s)
    per_trial = [summarize(run_trial(config.sim_config(k), controller, config.seconds))
                 for k in range(config.trials)]
    return aggregate(per_trial, config)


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
