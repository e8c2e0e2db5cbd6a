"""Plots and a one-page Markdown report from traces (sim runs or bags), side by side."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from stoch2_analysis import metrics as M
from stoch2_analysis.summary import METRIC_LABELS
from stoch2_analysis.trace import Trace
from stoch2_sim import robot as R

JOINT_GROUPS = {"hip": [R.HIP_INDEX[leg] for leg in R.LEGS],
                "knee": [R.KNEE_INDEX[leg] for leg in R.LEGS],
                "spine": list(R.SPINE_INDEX)}
GROUP_NAMES = {"hip": "hip motors (mean of 4)", "knee": "knee motors (mean of 4)",
               "spine": "spine motors (mean of 2)"}
LEG_NAMES = {"fl": "front left", "fr": "front right", "bl": "back left", "br": "back right"}
REPORT_KEYS = ("mean_speed_mps", "distance_m", "cot", "stride_length_m", "stride_frequency_hz",
               "froude", "body_lengths_per_s", "com_height_m", "pair_phase_lag_deg",
               "peak_leg_torque_nm", "p95_leg_torque_nm", "rms_leg_torque_nm",
               "leg_torque_at_limit_fraction", "spine_work_share", "falls")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _speed_profile(trace: Trace, window_s: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed averaged over a sliding window (from odometry x)."""
    t, x = trace.time_s, trace.base_position[:, 0]
    n = max(1, int(round(window_s / np.median(np.diff(t)))))
    return t[n:], (x[n:] - x[:-n]) / (t[n:] - t[:-n])


def plot_overview(traces: dict[str, Trace], path: Path) -> Path:
    """Speed, centre-of-mass height and spine angle against time, one line per trace."""
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for label, tr in traces.items():
        if tr.base_position is not None:
            axes[0].plot(*_speed_profile(tr), label=label)
            axes[1].plot(tr.time_s, tr.base_position[:, 2], label=label)
        if tr.position is not None:
            axes[2].plot(tr.time_s, tr.position[:, R.SPINE_INDEX[0]], label=label)
    for ax, name in zip(axes, ("forward speed [m/s]\n(mean over 0.5 s)", "base height [m]",
                               "front spine angle [rad]"), strict=True):
        ax.set_ylabel(name, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[0].set_title("Speed, height and spine over the run", fontsize=10)
    axes[-1].set_xlabel("time since the start of the recording [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _feet(trace: Trace) -> np.ndarray:
    return M.feet_world(trace.position, trace.base_position, trace.orientation)


def plot_gait_diagram(traces: dict[str, Trace], path: Path, seconds: float = 2.0) -> Path:
    """Stance (bars) and swing per foot over the last `seconds`, from kinematics."""
    plt = _plt()
    fig, axes = plt.subplots(len(traces), 1, figsize=(9, 1.6 * len(traces) + 0.6), squeeze=False)
    for ax, (label, tr) in zip(axes[:, 0], traces.items(), strict=True):
        stance = M.stance_mask(_feet(tr)[..., 2])
        keep = tr.time_s >= tr.time_s[-1] - seconds
        t = tr.time_s[keep]
        for k in range(len(R.LEGS)):
            on = stance[keep, k]
            ax.fill_between(t, k - 0.4, k + 0.4, where=on, step="mid", color=f"C{k}")
        ax.set_yticks(range(len(R.LEGS)), [LEG_NAMES[leg] for leg in R.LEGS])
        ax.set_title(f"{label}: when each foot is on the ground (bars), last {seconds:g} s",
                     fontsize=9)
    axes[-1, 0].set_xlabel("time since the start of the recording [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_foot_paths(traces: dict[str, Trace], path: Path) -> Path:
    """Foot end-point paths relative to the hip (front left and back left legs)."""
    from stoch2_policy.kinematics import fk_xy

    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), sharey=True)
    for ax, leg in zip(axes, ("fl", "bl"), strict=True):
        for label, tr in traces.items():
            foot = fk_xy(tr.position[:, R.HIP_INDEX[leg]], tr.position[:, R.KNEE_INDEX[leg]])
            ax.plot(100 * foot[:, 0], 100 * foot[:, 1], lw=0.6, label=label)
        ax.set_title(f"{LEG_NAMES[leg]} foot, seen from the side", fontsize=9)
        ax.set_xlabel("ahead of the hip motor [cm]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("height relative to the hip motor [cm]")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def cycle_starts(trace: Trace) -> np.ndarray:
    """Gait-cycle starts: touchdowns of the front left foot."""
    return M.touchdown_indices(M.stance_mask(_feet(trace)[..., 2]))[0]


def plot_cycle_profiles(traces: dict[str, Trace], path: Path) -> Path:
    """Torque and mechanical power of hips, knees and spine over a gait cycle (mean +- std)."""
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.8), sharex=True)
    phase = np.linspace(0.0, 100.0, 100, endpoint=False)
    for label, tr in traces.items():
        starts = cycle_starts(tr)
        power = tr.effort * tr.velocity
        for col, (group, idx) in enumerate(JOINT_GROUPS.items()):
            for row, signal in enumerate((tr.effort, power)):
                mean, std = M.cycle_profiles(signal[:, idx].mean(axis=1, keepdims=True), starts)
                ax = axes[row, col]
                line, = ax.plot(phase, mean[:, 0], label=f"{label} ({len(starts) - 1} cycles)")
                ax.fill_between(phase, mean[:, 0] - std[:, 0], mean[:, 0] + std[:, 0],
                                color=line.get_color(), alpha=0.2)
                ax.set_title(f"{GROUP_NAMES[group]}: "
                             f"{'torque [N m]' if row == 0 else 'power [W]'}", fontsize=9)
                ax.axhline(0.0, color="0.5", lw=0.5)
                ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("gait cycle [% from front-left touchdown]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("One gait cycle: mean over cycles (line) ± one standard deviation (band)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _cell(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "missing"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def _run_description(trace: Trace, m: dict) -> str:
    """What ran: controller, spine, command and length, from what the bag or run recorded."""
    s = m.get("settings") or {}
    parts = [f"controller {s['controller']}" if s.get("controller") else None,
             f"{s['spine']} spine" if s.get("spine") else None,
             f"v_des {s['v_des']:g} m/s" if s.get("v_des") is not None else None,
             f"{s['mode']} graph" if s.get("mode") else None]
    seconds = float(trace.time_s[-1] - trace.time_s[0]) if len(trace.time_s) > 1 else 0.0
    parts.append(f"{seconds:.1f} s recorded ({len(trace.time_s)} samples)")
    return ", ".join(p for p in parts if p)


def headline(label: str, trace: Trace, m: dict) -> str:
    """One sentence for people: what the run was and what it achieved."""
    falls = m.get("falls", int(bool(m.get("fell"))))
    if m.get("mean_speed_mps") is None:
        achieved = "no odometry in the bag, so speed, distance and cost are missing"
    else:
        achieved = (f"**{m['distance_m']:.1f} m at {m['mean_speed_mps']:.2f} m/s, "
                    f"{'fell' if falls else 'no fall'}**")
    extra = []
    if m.get("cot") is not None:
        extra.append(f"cost of transport {m['cot']:.2f}")
    if m.get("stride_length_m") is not None:
        extra.append(f"strides of {m['stride_length_m']:.2f} m at "
                     f"{m['stride_frequency_hz']:.1f} Hz")
    if m.get("leg_torque_at_limit_fraction") is not None:
        extra.append(f"leg motors at the {R.TORQUE_LIMIT_NM:g} N m limit "
                     f"{100 * m['leg_torque_at_limit_fraction']:.0f} % of the time")
    return (f"**{label}** ({_run_description(trace, m)}): {achieved}"
            + ("; " + "; ".join(extra) if extra else "") + ".")


def write_report(traces: dict[str, Trace], metrics: dict[str, dict], out: Path,
                 gif: str | None = None, tiles: str | None = None) -> Path:
    """Write the plots and report.md into `out`; returns the report's path.

    gif, tiles: names (in `out`) of the gait video and the gait tiles, linked if given."""
    out.mkdir(parents=True, exist_ok=True)
    have_all = all(tr.position is not None and tr.base_position is not None
                   and tr.orientation is not None for tr in traces.values())
    plots = {"overview": plot_overview(traces, out / "overview.png")}
    if have_all:
        plots["gait"] = plot_gait_diagram(traces, out / "gait_diagram.png")
        plots["feet"] = plot_foot_paths(traces, out / "foot_paths.png")
        if all(tr.effort is not None and tr.velocity is not None for tr in traces.values()):
            plots["cycle"] = plot_cycle_profiles(traces, out / "cycle_profiles.png")
    rows = ["| | " + " | ".join(traces) + " |", "|---|" + "---|" * len(traces)]
    for key in REPORT_KEYS:
        rows.append(f"| {METRIC_LABELS[key]} | "
                    + " | ".join(_cell(m.get(key)) for m in metrics.values()) + " |")
    title = "Gait report: " + ", ".join(traces)
    lines = [f"# {title}", "", *(f"- {headline(label, traces[label], m)}"
                                for label, m in metrics.items()), "", *rows, ""]
    if gif:
        lines += [f"Gait video: [{gif}]({gif})", ""]
    if tiles:
        lines += [f"One stride, side view: ![gait tiles]({tiles})", ""]
    lines += [f"![{name}]({p.name})" for name, p in plots.items()]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
