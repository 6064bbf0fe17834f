"""Print speed ratios against the bare engine loop at the end of a benchmark run."""

from __future__ import annotations

from pathlib import Path

from fallbench.fileio import save_figure


def _axes(size_in: tuple[float, float]):
    """A figure (no pyplot: nothing global) and its one axes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=120)
    return fig, fig.subplots()


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    return save_figure(fig, path)


def _scaling_figure(sweeps: dict[int, float], plain: dict | None, folder: Path) -> Path:
    """Bars of the 2-worker speed-up over 1 worker, beside the machine's own 2-process
    speed-up and the ideal 2x."""
    labels = ["fallbench run,\n2 workers vs 1\n(episodes + files)"]
    values = [sweeps[1] / sweeps[2]]
    if plain:
        labels.append("2 plain processes\nvs 1 (episodes only,\nno executor)")
        values.append(plain["speedup"])
    fig, ax = _axes((5.0, 3.4))
    bars = ax.bar(labels, values, color=["tab:blue", "tab:gray"][: len(values)], width=0.5)
    ax.axhline(2.0, color="k", ls="--", lw=1, label="ideal on 2 cores")
    ax.axhline(1.8, color="tab:red", ls=":", lw=1, label="aim (1.8x)")
    for bar, value in zip(bars, values, strict=True):
        ax.text(bar.get_x() + bar.get_width() / 2, value - 0.2, f"{value:.2f}x", ha="center",
                color="white", fontweight="bold")
    ax.set_ylim(0, 2.4)
    ax.set_ylabel("speed-up")
    ax.set_title("21-push sweep, 42 episodes (MuJoCo)", fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, folder / "scaling.png")


def _nodes_figure(rates: dict[str, float], workers: dict[int, float] | None,
                  folder: Path) -> Path:
    """Episodes per second against local workers and against Ray nodes."""
    fig, ax = _axes((5.0, 3.4))
    if workers:
        ax.plot(sorted(workers), [workers[k] for k in sorted(workers)], "o-",
                label="local executor, workers")
    ks = sorted(int(k) for k in rates)
    ax.plot(ks, [rates[str(k)] for k in ks], "s-", label="Ray, nodes (1 CPU each)")
    ax.set_xticks([1, 2])
    ax.set_xlabel("workers / nodes")
    ax.set_ylabel("episodes per second")
    ax.set_title("42 MuJoCo episodes (none and tripod, 21 pushes)", fontsize=10)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    return _save(fig, folder / "scaling_nodes.png")


def _env_figure(rates: dict[int, float], folder: Path) -> Path:
    """Environment steps per second of ``fallbench/Fall-v0`` against processes."""
    ks = sorted(rates)
    fig, ax = _axes((4.2, 3.2))
    bars = ax.bar([f"{k} process{'es' if k > 1 else ''}" for k in ks], [rates[k] for k in ks],
                  color="tab:blue", width=0.5)
    for bar, k in zip(bars, ks, strict=True):
        ax.text(bar.get_x() + bar.get_width() / 2, rates[k] * 0.9, f"{rates[k]:.0f}",
                ha="center", color="white", fontweight="bold")
    ax.set_ylabel("environment steps per second")
    ax.set_title("fallbench/Fall-v0, MuJoCo (vector env, 1 env each)", fontsize=9)
    return _save(fig, folder / "env_throughput.png")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    session = getattr(config, "_benchmarksession", None)
    if session is None or not session.benchmarks:
        return
    groups: dict[str, dict[str, float]] = {}
    for bench in session.benchmarks:
        if bench.stats is None or not bench.stats.data or "bare_ms" in bench.extra_info:
            continue  # (alternating pairs report their own ratio)
        groups.setdefault(bench.group or "", {})[bench.name] = bench.stats.median
    tr = terminalreporter
    infos = [(b.name, b.extra_info) for b in session.benchmarks
             if b.extra_info.get("engine_steps_per_s")]
    if infos:
        tr.write_sep("-", "episode loop vs the engine's own step, same episode")
        for name, info in infos:
            tr.write_line(f"{name:48s} engine {info['engine_steps_per_s']:7d} steps/s  "
                          f"fallbench {info['fallbench_steps_per_s']:7d} steps/s  "
                          f"ratio {info['ratio']:.2f}")
    pairs = [(b.name, b.extra_info) for b in session.benchmarks if "bare_ms" in b.extra_info]
    if pairs:
        tr.write_sep("-", "fallbench loop vs a bare loop, alternating rounds (medians)")
        for name, info in pairs:
            tr.write_line(f"{name:48s} bare {info['bare_ms']:8.1f} ms  fallbench "
                          f"{info['fallbench_ms']:8.1f} ms  speed {info['ratio']:.2f}x")
    tr.write_sep("-", "speed relative to the bare engine loop (median times, same run)")
    for group, medians in sorted(groups.items()):
        bare = next((t for name, t in medians.items() if "bare" in name), None)
        if not bare:
            continue
        for name, t in sorted(medians.items(), key=lambda kv: kv[1]):
            tr.write_line(f"{group:24s} {name:48s} {t * 1e3:9.1f} ms  speed {bare / t:5.2f}x")
    trials = {b.extra_info["stepping"]: b.stats.median for b in session.benchmarks
              if b.group == "learning-trial" and b.stats is not None and b.stats.data}
    if len(trials) == 2:
        tr.write_sep("-", "one tripod learning trial (MuJoCo), one core")
        tr.write_line(f"bulk {trials['bulk'] * 1e3:.1f} ms, step by step "
                      f"{trials['step_by_step'] * 1e3:.1f} ms: "
                      f"{1 / trials['bulk']:.2f} vs {1 / trials['step_by_step']:.2f} trials/s "
                      f"per core ({trials['step_by_step'] / trials['bulk']:.2f}x)")
    per_engine = {b.extra_info["trial_engine"]: b.stats.median for b in session.benchmarks
                  if b.group == "learning-trial-per-engine" and b.stats is not None
                  and b.stats.data}
    if per_engine:
        tr.write_sep("-", "one tripod learning trial per engine (learn_tripod.yaml's, one core)")
        tr.write_line(", ".join(f"{e} {t * 1e3:.0f} ms" for e, t in per_engine.items()))
    sweeps = {b.extra_info["workers"]: b.stats.median for b in session.benchmarks
              if b.group == "sweep-workers" and b.stats is not None and b.stats.data}
    if 1 in sweeps and 2 in sweeps:
        tr.write_sep("-", "scaling: 21-push sweep (42 episodes), warm local executor")
        tr.write_line(f"1 worker {sweeps[1]:.2f} s, 2 workers {sweeps[2]:.2f} s: speed-up "
                      f"{sweeps[1] / sweeps[2]:.2f}x (episodes, .npz, .mcap and summary)")
    plain = next((b.extra_info for b in session.benchmarks
                  if b.group == "sweep-plain-processes" and "speedup" in b.extra_info), None)
    if plain:
        tr.write_line(f"the machine alone: the 42 episodes in 1 process {plain['one_process_s']}"
                      f" s, split over 2 independent processes {plain['two_processes_s']} s: "
                      f"{plain['speedup']:.2f}x")
    if 1 in sweeps and 2 in sweeps:
        path = _scaling_figure(sweeps, plain, Path(config.rootpath) / "results" / "benchmarks")
        tr.write_line(f"scaling figure: {path}")
    pb = next((b.extra_info for b in session.benchmarks
               if "pybullet_after_over_before" in b.extra_info), None)
    if pb:
        tr.write_sep("-", "a PyBullet episode: the explicit PD (before) vs the implicit PD "
                     "(the default)")
        tr.write_line(f"explicit {pb['pybullet_before_s']:.3f} s, implicit "
                      f"{pb['pybullet_after_s']:.3f} s: {pb['pybullet_after_over_before']:.2f}x "
                      "the time (docs/engines.md)")
    robots = [b.extra_info for b in session.benchmarks if "robot_vs_fullsize" in b.extra_info]
    if robots:
        tr.write_sep("-", "episode speed per robot vs the full-size robot, alternating rounds")
        for info in robots:
            tr.write_line(f"{info['engine']:9s} {info['robot']:6s} {info['robot_steps_per_s']:7d} "
                          f"steps/s  fullsize {info['fullsize_steps_per_s']:7d} steps/s  "
                          f"ratio {info['robot_vs_fullsize']:.2f}")
    ray_nodes = next((b.extra_info for b in session.benchmarks
                      if "ray_episodes_per_s" in b.extra_info), None)
    if ray_nodes:
        rates = ray_nodes["ray_episodes_per_s"]
        tr.write_sep("-", "Ray: episodes per second against nodes (ray start, 1 CPU each)")
        tr.write_line(", ".join(f"{k} node(s) {v:.2f}/s" for k, v in sorted(rates.items()))
                      + (f": {rates['2'] / rates['1']:.2f}x" if "1" in rates and "2" in rates
                         else ""))
        per_worker = ({w: 42 / t for w, t in sweeps.items()} if sweeps else None)
        path = _nodes_figure(rates, per_worker, Path(config.rootpath) / "results" / "benchmarks")
        tr.write_line(f"scaling figure: {path}")
    envs = {b.extra_info["processes"]: b.extra_info["env_steps_per_s"]
            for b in session.benchmarks if b.group == "fall-env-vector"}
    if envs:
        path = _env_figure(envs, Path(config.rootpath) / "results" / "benchmarks")
        tr.write_sep("-", "fallbench/Fall-v0: environment steps per second")
        tr.write_line(", ".join(f"{k} process(es) {v:.0f}/s" for k, v in sorted(envs.items()))
                      + f"; figure: {path}")
    for b in session.benchmarks:
        if b.group == "memory" and "peak_rss_MB" in b.extra_info:
            tr.write_sep("-", "memory")
            tr.write_line(f"full push sweep ({b.extra_info['episodes']} episodes, recordings "
                          f"and MCAP), one process: peak RSS {b.extra_info['peak_rss_MB']} MB")
