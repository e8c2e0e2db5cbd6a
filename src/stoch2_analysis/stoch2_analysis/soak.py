"""Soak test: the node graph in realtime with the recorder, for minutes or hours.

    python -m stoch2_analysis.soak --minutes 30 --out runs/soak

Samples every node's resident memory and CPU and the bag's size every few seconds
(psutil), then reports messages published and recorded, lost messages, memory growth per
node per hour, bag size per hour and the sim's on-time fraction (soak.json, samples.csv),
with plots (soak.png). Not in CI; `--minutes 0.1` is a smoke test.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import psutil
import yaml

from stoch2_analysis import bringup
from stoch2_analysis.bag_reader import message_counts
from stoch2_analysis.demo import graph_parameters
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.report import _plt

NODE_OF_MODULE = {module: name for name, module in bringup.NODES}
CSV_FIELDS = ("t_s", "node", "rss_mb", "cpu_percent", "bag_mb")


@dataclass(frozen=True)
class SoakConfig:
    """One soak run."""

    minutes: float = 30.0  # [min] of sim time, realtime (so also of wall time)
    sample_period_s: float = 5.0  # [s] wall time between samples
    warmup_s: float = 60.0  # [s] samples before this are left out of the growth fits
    controller: str = "scripted"  # policy_node controller
    template: str = "config/demo.yaml"  # ros__parameters of the three nodes

    def __post_init__(self):
        if not self.minutes > 0:
            raise ValueError(f"soak minutes must be > 0, got {self.minutes}")
        if not self.sample_period_s > 0:
            raise ValueError(f"soak sample_period_s must be > 0, got {self.sample_period_s}")


class Sampler(threading.Thread):
    """Samples the node processes (children of this one) and the bag size until stopped."""

    def __init__(self, period_s: float, bag: Path, csv_path: Path):
        super().__init__(daemon=True)
        self.period_s, self.bag = period_s, bag
        self.rows: list[dict] = []  # t_s, node, rss_mb, cpu_percent, bag_mb
        self._csv = csv_path.open("w", newline="")  # noqa: SIM115 (closed by stop)
        self._writer = csv.DictWriter(self._csv, fieldnames=CSV_FIELDS)
        self._writer.writeheader()
        self._done = threading.Event()
        self._procs: dict[int, psutil.Process] = {}
        self._t0 = time.monotonic()

    def run(self) -> None:
        while not self._done.wait(self.period_s):
            self.sample()
        self._csv.close()

    def stop(self) -> None:
        """End the sampling loop (returns at once; join() waits for it)."""
        self._done.set()

    def sample(self) -> None:
        """One row per live node process."""
        t, bag_mb = time.monotonic() - self._t0, _size_mb(self.bag)
        for proc in psutil.Process(os.getpid()).children(recursive=True):
            node = self._node(proc)
            if node is None:
                continue
            proc = self._procs.setdefault(proc.pid, proc)
            try:
                rss, cpu = proc.memory_info().rss / 2**20, proc.cpu_percent(None)
            except psutil.Error:
                continue
            self.rows.append({"t_s": round(t, 3), "node": node, "rss_mb": round(rss, 3),
                              "cpu_percent": cpu, "bag_mb": round(bag_mb, 4)})
            self._writer.writerow(self.rows[-1])
        self._csv.flush()  # what a crash of the soak itself would keep

    @staticmethod
    def _node(proc: psutil.Process) -> str | None:
        try:
            cmdline = proc.cmdline()
        except psutil.Error:
            return None
        return next((NODE_OF_MODULE[a] for a in cmdline if a in NODE_OF_MODULE), None)


def _size_mb(bag: Path) -> float:
    return sum(p.stat().st_size for p in bag.glob("*.mcap")) / 2**20 if bag.is_dir() else 0.0


def growth_per_hour(t_s: np.ndarray, values: np.ndarray, warmup_s: float) -> float | None:
    """Slope of a straight-line fit, per hour, over the samples after the warm-up."""
    keep = t_s >= warmup_s
    if keep.sum() < 3:
        keep = np.ones_like(t_s, dtype=bool)
    if keep.sum() < 2 or np.ptp(t_s[keep]) <= 0:
        return None
    return float(np.polyfit(t_s[keep], values[keep], 1)[0] * 3600.0)


def node_figures(rows: list[dict], warmup_s: float) -> dict[str, dict]:
    """Per node: resident memory at start and end [MB], growth [MB/h], mean CPU [%].

    Only the samples taken while the sim ran count (not the shutdown).
    """
    end_s = max((r["t_s"] for r in rows if r["node"] == "sim"), default=math.inf)
    out = {}
    for node in sorted({r["node"] for r in rows}):
        mine = [r for r in rows if r["node"] == node and r["t_s"] <= end_s]
        t = np.array([r["t_s"] for r in mine])
        rss = np.array([r["rss_mb"] for r in mine])
        cpu = np.array([r["cpu_percent"] for r in mine[1:]])  # the first has no interval
        growth = growth_per_hour(t, rss, warmup_s)
        out[node] = {"samples": len(mine), "rss_start_mb": round(float(rss[0]), 2),
                     "rss_end_mb": round(float(rss[-1]), 2),
                     "rss_growth_mb_per_h": None if growth is None else round(growth, 3),
                     "cpu_mean_percent": round(float(cpu.mean()), 2) if len(cpu) else None}
    return out


def message_figures(folder: Path) -> dict:
    """Published (the sim's and the policy's stats files) against recorded (the bag)."""
    sim = json.loads((folder / "sim_stats.json").read_text())
    policy = json.loads((folder / "policy_stats.json").read_text())
    recorded = message_counts(folder / "bag")
    published = sim["published"] + policy["published"]
    return {"published": published, "recorded": sum(recorded.values()),
            "lost": published - sum(recorded.values()), "recorded_per_topic": recorded,
            "steps": sim["steps"], "steps_per_s": round(sim["steps_per_s"], 3),
            "on_time_fraction": round(sim["on_time_fraction"], 5),
            "latency_ms_p50": round(sim["latency_ms_p50"], 3),
            "latency_ms_p99": round(sim["latency_ms_p99"], 3),
            "watchdog_trips": sim["watchdog_trips"]}


def _parameters(config: SoakConfig, folder: Path) -> Path:
    seconds = config.minutes * 60.0
    params = graph_parameters(EvalConfig(controller=config.controller, seconds=seconds),
                              Path(config.template), seconds)
    params["sim_node"]["ros__parameters"].update(
        mode="realtime", stats_file=str(folder / "sim_stats.json"))
    params["policy_node"]["ros__parameters"]["stats_file"] = str(folder / "policy_stats.json")
    path = folder / "params.yaml"
    path.write_text(yaml.safe_dump(params))
    return path


def run_soak(config: SoakConfig, folder: Path) -> dict:
    """Run the graph for config.minutes with the sampler; soak.json, samples.csv, soak.png."""
    folder.mkdir(parents=True, exist_ok=True)
    seconds = config.minutes * 60.0
    params, bag = _parameters(config, folder), folder / "bag"
    sampler = Sampler(config.sample_period_s, bag, folder / "samples.csv")
    sampler.start()
    try:
        codes = bringup.run(bringup.BringupConfig(
            config=str(params), out=str(bag), duration_s=seconds, log_dir=str(folder / "logs"),
            wall_limit_s=seconds + 120.0))
    finally:
        sampler.stop()
        sampler.join()
    (folder / "exit_codes.json").write_text(json.dumps(codes) + "\n")
    return report_soak(folder, config)


def read_samples(path: Path) -> list[dict]:
    """samples.csv -> rows with numbers."""
    with path.open(newline="") as f:
        return [{k: (v if k == "node" else float(v)) for k, v in row.items()}
                for row in csv.DictReader(f)]


def report_soak(folder: Path, config: SoakConfig) -> dict:
    """The figures of a soak folder (samples.csv, stats files, bag): soak.json and soak.png."""
    rows = read_samples(folder / "samples.csv")
    messages = message_figures(folder)
    wall_h = (messages["steps"] - 1) / messages["steps_per_s"] / 3600.0
    t = np.array([r["t_s"] for r in rows] or [0.0])
    bag_mb = np.array([r["bag_mb"] for r in rows] or [0.0])
    codes_file = folder / "exit_codes.json"
    expected_steps = round(config.minutes * 60.0 / 0.01)
    results = {"config": asdict(config),
               "exit_codes": json.loads(codes_file.read_text()) if codes_file.is_file() else {},
               "ran_minutes": round(wall_h * 60.0, 2),
               "ended_early": messages["steps"] < expected_steps, **messages,
               "nodes": node_figures(rows, config.warmup_s),
               "bag_mb": round(_size_mb(folder / "bag"), 3),
               "bag_mb_per_h": round(_size_mb(folder / "bag") / wall_h, 2) if wall_h else None,
               "bag_growth_fit_mb_per_h": growth_per_hour(t, bag_mb, config.warmup_s)}
    (folder / "soak.json").write_text(json.dumps(results, indent=2) + "\n")
    plot_soak(rows, results, folder / "soak.png")
    return results


def plot_soak(rows: list[dict], results: dict, path: Path) -> Path:
    """Resident memory (change since the start) and CPU per node, and the bag, against time."""
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for node, f in results["nodes"].items():
        mine = [r for r in rows if r["node"] == node]
        minutes = [r["t_s"] / 60.0 for r in mine]
        growth = f["rss_growth_mb_per_h"]
        label = (f"{node}: {f['rss_start_mb']:.0f} -> {f['rss_end_mb']:.0f} MB, "
                 + (f"{growth:+.1f} MB/h" if growth is not None else "growth n/a"))
        axes[0].plot(minutes, [r["rss_mb"] - mine[0]["rss_mb"] for r in mine], label=label)
        axes[1].plot(minutes[1:], [r["cpu_percent"] for r in mine[1:]], label=node)
    bag = sorted({(r["t_s"], r["bag_mb"]) for r in rows})
    axes[2].plot([t / 60.0 for t, _ in bag], [mb for _, mb in bag], color="k")
    titles = ("resident memory,\nchange since start [MB]", "CPU [% of one core]",
              "bag size [MB]")
    for ax, title in zip(axes, titles, strict=True):
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    axes[2].set_xlabel("time since start [min]")
    r = results
    early = " (ended early)" if r["ended_early"] else ""
    fig.suptitle(f"Soak: {r['ran_minutes']:.1f} min{early} realtime at 100 Hz "
                 f"({r['config']['controller']} controller)\n{r['recorded']} of {r['published']} "
                 f"messages recorded, {r['lost']} lost; steps on time "
                 f"{100 * r['on_time_fraction']:.1f} %; bag {r['bag_mb_per_h']:.0f} MB/h",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: run, print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--sample-period", type=float, default=5.0, help="[s]")
    ap.add_argument("--controller", default="scripted")
    ap.add_argument("--config", default="config/demo.yaml")
    ap.add_argument("--out", type=Path, default=Path("runs/soak"))
    ap.add_argument("--report", action="store_true",
                    help="no new run: the figures again from what --out holds")
    a = ap.parse_args(argv)
    try:
        config = SoakConfig(minutes=a.minutes, sample_period_s=a.sample_period,
                            warmup_s=min(60.0, a.minutes * 60.0 / 5), controller=a.controller,
                            template=a.config)
        results = report_soak(a.out, config) if a.report else run_soak(config, a.out)
    except (ValueError, OSError, RuntimeError) as exc:
        print(f"soak: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({k: v for k, v in results.items() if k != "config"}, indent=2))
    print(f"wrote {a.out / 'soak.json'}, {a.out / 'samples.csv'} and {a.out / 'soak.png'}")
    return int(any(results["exit_codes"].values()) or results["ended_early"])


if __name__ == "__main__":
    sys.exit(main())
