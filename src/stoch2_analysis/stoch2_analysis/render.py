"""A short GIF of the gait from PyBullet's software renderer (no screen needed).

    python -m stoch2_analysis.render --controller scripted --spine active --seconds 3 \
        --out runs/latest/gait.gif
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from stoch2_analysis.evaluate import EvalConfig, run_trial
from stoch2_policy.controllers import make_controller
from stoch2_sim.simulator import Simulator


def _frame(sim: Simulator, width: int, height: int) -> np.ndarray:
    p = sim.p
    x, y, _ = sim.state.base_position
    view = p.computeViewMatrixFromYawPitchRoll([x, y, 0.15], 0.9, 20.0, -12.0, 0.0, 2)
    proj = p.computeProjectionMatrixFOV(45.0, width / height, 0.05, 5.0)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]


def render_gif(config: EvalConfig, out: Path, fps: int = 20, width: int = 360,
               height: int = 240) -> Path:
    """Run the controller and write every (100 / fps)-th control step as a GIF frame."""
    import imageio.v2 as imageio

    sim_config = config.sim_config(0)
    every = max(1, round(sim_config.control_hz / fps))
    frames = []

    def grab(sim: Simulator, step: int) -> None:
        if step % every == 0:
            frames.append(_frame(sim, width, height))

    run_trial(sim_config, make_controller(config.controller), config.seconds, watch=grab)
    out.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(out, frames, duration=1.0 / fps, loop=0)
    return out


def main(argv: list[str] | None = None) -> None:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", default="scripted")
    ap.add_argument("--spine", choices=("active", "rigid"), default="active")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--out", type=Path, default=Path("runs/latest/gait.gif"))
    a = ap.parse_args(argv)
    path = render_gif(EvalConfig(controller=a.controller, spine=a.spine, seconds=a.seconds), a.out)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
