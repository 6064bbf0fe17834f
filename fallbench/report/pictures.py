"""Pictures drawn from recorded link poses, so they work for every engine.

- :func:`plot_filmstrip`: side-view stick figures of a fall at evenly spaced times,
  one row per episode (like the paper's Fig. 4);
- :func:`plot_peak_bars`: the maximum impact force per controller (like Fig. 7), with
  the 10 ms windowed peak beside the raw one.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fallbench.core.recording import EpisodeRecord
from fallbench.core.urdf import parse_urdf
from fallbench.fileio import save_figure


def _segments(urdf_path) -> list[tuple[str, str]]:
    model = parse_urdf(urdf_path)
    return [(j.parent, j.child) for j in model.joints]


def plot_filmstrip(recs: Mapping[str, EpisodeRecord], urdf_path, path: str | Path, *,
                   n_frames: int = 7, view: str = "side", start: str = "push",
                   span_s: float | None = None, title: str | None = None) -> Path:
    """Stick figures from the push (``start="push"``) or the trigger (``"trigger"``) to
    the end of the episode (or ``span_s`` after the start); ``view`` "side" (x-z) or
    "front" (y-z). The axes scale with the robot's standing height."""
    axis = 0 if view == "side" else 1
    segments = _segments(urdf_path)
    fig = Figure(figsize=(1.7 * n_frames, 2.2 * len(recs) + 0.4), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(recs), n_frames, sharey=True, squeeze=False))
    for row, (label, rec) in zip(axes, recs.items()):
        rows = np.flatnonzero(np.isfinite(rec["link_pos_W"][:, 0, 0]))
        t = rec.time_s[rows]
        start_s = rec.meta.get("push_start_s", t[0])
        if start == "trigger" and rec.meta.get("trigger_s") is not None:
            start_s = rec.meta["trigger_s"]
        height = float(np.nanmax(rec["link_pos_W"][rows[0], :, 2]))  # standing, m
        end_s = t[-1] if span_s is None else min(t[-1], start_s + span_s)
        picks = rows[np.searchsorted(t, np.linspace(start_s, end_s, n_frames)).clip(
            0, len(rows) - 1)]
        names = {name: i for i, name in enumerate(rec.link_names)}
        forces = rec["contact_force_N"]
        for ax, k in zip(row, picks):
            pos = rec["link_pos_W"][k]
            ax.axhline(0.0, color="0.4", lw=1)
            for parent, child in segments:
                a, b = pos[names[parent]], pos[names[child]]
                ax.plot([a[axis], b[axis]], [a[2], b[2]], color="C0", lw=2, solid_capstyle="round")
            touching = forces[max(k - 5, 0):k + 1].max(axis=0) > 1.0
            ax.scatter(pos[touching, axis], pos[touching, 2], color="C3", s=12, zorder=3)
            com = rec["com_pos_W"][k]
            ax.plot(com[axis], com[2], "k+", ms=8)
            ax.set_title(f"{rec.time_s[k] - start_s:.2f} s", fontsize=8)
            ax.set_aspect("equal")
            ax.set_xlim(pos[:, axis].mean() - 0.72 * height, pos[:, axis].mean() + 0.72 * height)
            ax.set_ylim(-0.045 * height, 1.25 * height)
            ax.tick_params(labelsize=6)
        row[0].set_ylabel(f"{label}\nz (m)", fontsize=8)
    fig.suptitle(title or f"Fall filmstrip ({view} view; red: links on the ground, +: CoM; "
                 f"time from the {'trigger' if start == 'trigger' else 'push'})", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path, dpi=110)


def plot_peak_bars(rows: list[dict], path: str | Path, *, title: str = "") -> Path:
    """Bars of the max impact force per controller: raw peak and 10 ms windowed peak,
    with the link that took it."""
    labels = [r["controller"] for r in rows]
    raw = [float(r["peak_force_N"]) for r in rows]
    win = [float(r["peak_force_10ms_N"]) for r in rows]
    x = np.arange(len(rows))
    fig = Figure(figsize=(1.6 * len(rows) + 2, 3.4), layout="constrained")
    ax = fig.subplots()
    ax.bar(x - 0.2, raw, 0.4, label="raw one-step peak (engine-specific)", color="0.7")
    bars = ax.bar(x + 0.2, win, 0.4, label="10 ms windowed peak", color="C3")
    for bar, r in zip(bars, rows):
        ax.annotate(r["peak_force_body"], (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                    ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_ylabel("max impact force (N)")
    ax.set_title(title or "Maximum impact force", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path, dpi=110)
