"""A short GIF of the gait, and gait tiles (one stride, side view), from PyBullet's
software renderer (no screen needed).

    python -m stoch2_analysis.render --controller scripted --spine active --seconds 3 \
        --out runs/latest/gait.gif --tiles runs/latest/gait_tiles.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from stoch2_analysis.evaluate import EvalConfig, run_trial
from stoch2_policy.controllers import make_controller
from stoch2_sim.simulator import Simulator

TILES = 8  # frames in the gait tiles
TILE_EVERY = 3  # control steps between tiles (8 x 30 ms: about one stride at 4-5 Hz)
TILE_START_S = 2.0  # [s] first tile (steady gait)
TILE_SIZE = (200, 160)  # [px] width, height of one tile


def _frame(sim: Simulator, width: int, height: int, yaw_deg: float = 20.0,
           distance_m: float = 0.9) -> np.ndarray:
    p = sim.p
    x, y, _ = sim.state.base_position
    view = p.computeViewMatrixFromYawPitchRoll([x, y, 0.15], distance_m, yaw_deg, -12.0, 0.0, 2)
    proj = p.computeProjectionMatrixFOV(45.0, width / height, 0.05, 5.0)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]


def render_gif(config: EvalConfig, out: Path, fps: int = 20, width: int = 360,
               height: int = 240, tiles: Path | None = None,
               tile_start_s: float = TILE_START_S) -> Path:
    """Run the controller and write every (100 / fps)-th control step as a GIF frame.

    tiles: also write TILES side-view frames, TILE_EVERY steps apart from tile_start_s,
    side by side as one PNG (the study's gait-sequence figure), if the run lasts that long."""
    import imageio.v2 as imageio

    sim_config = config.sim_config(0)
    every = max(1, round(sim_config.control_hz / fps))
    first_tile = round(tile_start_s * sim_config.control_hz)
    frames, tile_frames = [], []

    def grab(sim: Simulator, step: int) -> None:
        if step % every == 0:
            frames.append(_frame(sim, width, height))
        k = step - first_tile
        if tiles is not None and k >= 0 and k % TILE_EVERY == 0 and len(tile_frames) < TILES:
            tile_frames.append(_frame(sim, *TILE_SIZE, yaw_deg=0.0, distance_m=0.75))

    controller = make_controller(config.controller, config.v_des)
    run_trial(sim_config, controller, config.seconds, watch=grab)
    out.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(out, frames, duration=1.0 / fps, loop=0)
    if tiles is not None and tile_frames:
        gap = np.full((tile_frames[0].shape[0], 4, 3), 255, dtype=np.uint8)
        strip = np.concatenate([x for f in tile_frames for x in (f, gap)][:-1], axis=1)
        imageio.imwrite(tiles, strip)
    return out


def main(argv: list[str] | None = None) -> None:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", default="scripted")
    ap.add_argument("--spine", choices=("active", "rigid"), default="active")
    ap.add_argument("--v-des", type=float, default=2.0,
                    help="command of a speed-conditioned policy [m/s]")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--out", type=Path, default=Path("runs/latest/gait.gif"))
    ap.add_argument("--tiles", type=Path, help="also write one stride as side-view tiles")
    a = ap.parse_args(argv)
    config = EvalConfig(controller=a.controller, spine=a.spine, v_des=a.v_des, seconds=a.seconds)
    path = render_gif(config, a.out, tiles=a.tiles)
    print(f"wrote {path}" + (f" and {a.tiles}" if a.tiles else ""))


if __name__ == "__main__":
    main()
