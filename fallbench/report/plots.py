"""Figures of fall episodes in the style of the Tripod Fall paper (Figs. 8-10).

Every function takes ``{label: EpisodeRecord}`` (label: usually the controller name), writes
one PNG and returns its path. Figures are built with :class:`matplotlib.figure.Figure`
directly (Agg canvas, no pyplot), so they never open windows or touch global state.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from fallbench.core.recording import EpisodeRecord
from fallbench.fileio import save_figure

DPI = 150


def _link_colors(recs: Mapping[str, EpisodeRecord], min_peak_N: float) -> dict[str, tuple]:
    """One distinct colour per drawn link name, the same in every subplot."""
    from matplotlib import colormaps

    names: list[str] = []
    for rec in recs.values():
        force = np.nan_to_num(np.asarray(rec["contact_force_N"], dtype=float), nan=0.0)
        peaks = force.max(axis=0) if len(force) else np.zeros(len(rec.link_names))
        names += [n for n, p in zip(rec.link_names, peaks, strict=True)
                  if p > min_peak_N and n not in names]
    palette = list(colormaps["tab10"].colors) + list(colormaps["Dark2"].colors)
    palette += list(colormaps["tab20b"].colors)
    return {n: palette[i % len(palette)] for i, n in enumerate(names)}


def _mark_events(ax: Axes, rec: EpisodeRecord) -> None:
    """Shade the push interval and draw the controller trigger time, when known."""
    meta = rec.meta
    t0, t1 = meta.get("push_start_s"), meta.get("push_end_s")
    if t0 is not None and t1 is not None:
        push = meta.get("push_N")
        label = f"push ({float(push):.0f} N)" if push is not None else "push"
        ax.axvspan(float(t0), float(t1), color="0.85", zorder=0, label=label)
    if meta.get("trigger_s") is not None:
        ax.axvline(float(meta["trigger_s"]), color="0.4", ls=":", lw=1.0, label="trigger")


def _title(label: str, rec: EpisodeRecord) -> str:
    sim = rec.meta.get("simulator")
    return f"{label} ({sim})" if sim else label


def _save(fig: Figure, path: str | Path) -> Path:
    return save_figure(fig, path, dpi=DPI)


def _stacked(n: int, height_in: float) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=(9.0, max(2.6, height_in) * max(n, 1) + 0.6), layout="constrained")
    axes = fig.subplots(max(n, 1), 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


def plot_forces(
    recs: Mapping[str, EpisodeRecord], path: str | Path, *, min_peak_N: float = 1.0,
) -> Path:
    """Ground normal force per link vs time, one subplot per episode (cf. Fig. 8).

    Args:
        recs: Episodes by label.
        path: Output PNG path.
        min_peak_N: Only links whose peak force exceeds this are drawn, N.

    Returns:
        The PNG path.
    """
    colors = _link_colors(recs, min_peak_N)
    fig, axes = _stacked(len(recs), 2.8)
    for ax, (label, rec) in zip(axes, recs.items(), strict=False):
        t = rec["time_s"]
        force = np.asarray(rec["contact_force_N"], dtype=float)
        _mark_events(ax, rec)
        peaks = np.nanmax(np.nan_to_num(force, nan=0.0), axis=0) if len(t) else []
        order = np.argsort(peaks)[::-1] if len(t) else []
        drawn = 0
        for i in order:
            if peaks[i] <= min_peak_N:
                break
            name = rec.link_names[i]
            ax.plot(t, force[:, i], lw=1.1, color=colors[name], label=name)
            drawn += 1
        if not drawn:
            ax.text(0.5, 0.5, f"no link above {min_peak_N:g} N", transform=ax.transAxes,
                    ha="center", va="center", color="0.4")
        ax.set_title(_title(label, rec), loc="left", fontsize=10)
        ax.set_ylabel("normal force (N)")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Ground normal force per link")
    return _save(fig, path)


def plot_energies(recs: Mapping[str, EpisodeRecord], path: str | Path) -> Path:
    """Potential and kinetic energy vs time, one subplot per episode (cf. Fig. 9).

    PE is absolute (``m g z_com``); KE is drawn for the CoM (``ke_com_J``, solid) and for
    the whole body (``ke_full_J``, dashed).

    Returns:
        The PNG path.
    """
    fig, axes = _stacked(len(recs), 2.4)
    for ax, (label, rec) in zip(axes, recs.items(), strict=False):
        t = rec["time_s"]
        _mark_events(ax, rec)
        ax.plot(t, rec["pe_J"], color="tab:blue", lw=1.4, label="PE")
        ax.plot(t, rec["ke_com_J"], color="tab:red", lw=1.4, label="KE (CoM)")
        ax.plot(t, rec["ke_full_J"], color="tab:red", lw=1.1, ls="--", label="KE (full body)")
        ax.set_title(_title(label, rec), loc="left", fontsize=10)
        ax.set_ylabel("energy (J)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Potential and kinetic energy")
    return _save(fig, path)


def _direction_arrows(ax: Axes, x: np.ndarray, y: np.ndarray, color, n_arrows: int = 4) -> None:
    """Arrows at evenly spaced arc-length fractions of the (normalised) curve."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) < 3:
        return
    span_x = float(np.ptp(x)) or 1.0
    span_y = float(np.ptp(y)) or 1.0
    seg = np.hypot(np.diff(x) / span_x, np.diff(y) / span_y)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    if arc[-1] <= 0:
        return
    for frac in (np.arange(n_arrows) + 0.5) / n_arrows:
        k = int(np.searchsorted(arc, frac * arc[-1]))
        k = min(max(k, 1), len(x) - 1)
        ax.annotate("", xy=(x[k], y[k]), xytext=(x[k - 1], y[k - 1]),
                    arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2,
                                "mutation_scale": 14})


def plot_pe_ke(recs: Mapping[str, EpisodeRecord], path: str | Path) -> Path:
    """CoM kinetic energy vs potential energy, one curve per episode (cf. Fig. 10).

    A circle marks the start, a cross the end, and arrows the direction of time.

    Returns:
        The PNG path.
    """
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    ax = fig.subplots()
    for j, (label, rec) in enumerate(recs.items()):
        color = cmap(j % 10)
        pe = np.asarray(rec["pe_J"], dtype=float)
        ke = np.asarray(rec["ke_com_J"], dtype=float)
        if not len(pe):
            continue
        ax.plot(pe, ke, color=color, lw=1.4, label=_title(label, rec))
        ax.plot(pe[0], ke[0], "o", color=color, ms=6)
        ax.plot(pe[-1], ke[-1], "x", color=color, ms=8, mew=2)
        _direction_arrows(ax, pe, ke, color)
    ax.plot([], [], "o", color="0.3", label="start")
    ax.plot([], [], "x", color="0.3", mew=2, label="end")
    ax.set_xlabel("potential energy PE (J)")
    ax.set_ylabel("CoM kinetic energy KE (J)")
    ax.set_title("KE vs PE (time runs along the arrows)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


#: The paper's Fig. 13 styles: no control dotted blue, the tripod solid red.
_ACCEL_STYLE = {"none": {"color": "tab:blue", "ls": ":", "lw": 1.6},
                "tripod": {"color": "tab:red", "ls": "-", "lw": 1.4}}


def plot_trunk_accel(recs: Mapping[str, EpisodeRecord], path: str | Path, *,
                     before_s: float = 0.3, after_s: float = 1.2,
                     title: str | None = None) -> Path:
    """The trunk IMU's acceleration vs time from the trigger, one curve per episode
    (cf. the paper's Fig. 13).

    The curve is the accelerometer's norm ``|a - g|`` (``imu_specific_force_B`` of
    :func:`fallbench.metrics.episode.derive_imu`: g at rest, 0 in free fall); the thin line is
    its component along the IMU's z axis (the trunk's "downward" axis when upright).

    Args:
        recs: Episodes by label (``none`` dotted blue, ``tripod`` solid red, as in the
            paper; others in the default colours).
        path: Output PNG path.
        before_s: Time drawn before the trigger, s.
        after_s: Time drawn after the trigger, s.
    """
    fig = Figure(figsize=(8.0, 4.2), layout="constrained")
    ax = fig.subplots()
    for j, (label, rec) in enumerate(recs.items()):
        t0 = rec.meta.get("trigger_s")
        t0 = rec.meta.get("push_start_s", 0.0) if t0 is None else t0
        t = rec["time_s"] - float(t0)
        keep = (t >= -before_s) & (t <= after_s)
        f = np.asarray(rec["imu_specific_force_B"], dtype=float)[keep]
        style = _ACCEL_STYLE.get(label, {"color": f"C{(j + 2) % 10}", "ls": "-", "lw": 1.1})
        norm = np.linalg.norm(f, axis=1)
        peak = int(np.argmax(norm)) if len(norm) else 0
        ax.plot(t[keep], norm, **style,
                label=f"{label}: peak {norm[peak]:.0f} m/s$^2$" if len(norm) else label)
        ax.plot(t[keep], f[:, 2], color=style["color"], lw=0.6, alpha=0.5)
        if len(norm):
            ax.plot(t[keep][peak], norm[peak], "v", color=style["color"], ms=6)
    ax.axvline(0.0, color="0.4", ls="--", lw=0.8, label="trigger")
    ax.set_xlabel("time from the trigger (s)")
    ax.set_ylabel("trunk acceleration (m/s$^2$)")
    ax.set_title(title or "Trunk IMU acceleration |a - g| (thin: along the IMU z axis)",
                 fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)
