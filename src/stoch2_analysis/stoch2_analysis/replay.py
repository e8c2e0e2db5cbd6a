"""Replay schedule of a bag (no rclpy): which message to publish when, like `ros2 bag play`."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass


@dataclass(frozen=True)
class ReplayConfig:
    """How to play a bag back."""

    bag: str = ""  # bag directory or MCAP file
    rate: float = 1.0  # playback speed factor (2.0: twice as fast)
    start_offset_s: float = 0.0  # [s] skip this much of the bag's start
    loop: bool = False  # start over at the end (until stopped)
    topics: tuple[str, ...] = ()  # topics to play; empty: all

    def __post_init__(self):
        if not self.rate > 0:
            raise ValueError(f"replay rate must be > 0, got {self.rate}")
        if self.start_offset_s < 0:
            raise ValueError(f"replay start offset must be >= 0, got {self.start_offset_s}")


def schedule(messages: list[tuple[int, str, bytes]],
             config: ReplayConfig) -> Iterator[tuple[float, str, bytes]]:
    """(wall seconds since the start of this pass, topic, data) in playback order.

    One pass, or passes without end when config.loop; each pass restarts at 0 s.
    """
    if not messages:
        return
    first = messages[0][0] + round(config.start_offset_s * 1e9)
    chosen = [m for m in messages if m[0] >= first
              and (not config.topics or m[1] in config.topics)]
    while chosen:
        for log_time, topic, data in chosen:
            yield (log_time - first) * 1e-9 / config.rate, topic, data
        if not config.loop:
            return
