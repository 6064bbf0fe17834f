"""The ``fallbench`` command line.

Exit codes: 0 success, 1 runtime failure, 2 bad input (one ``FILE: FIELD: problem``
line per problem, no traceback).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from pydantic import ValidationError
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from fallbench.errors import FallbenchError, InputError

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
#: `fallbench show`: these columns, then every metric the registry shows.
SHOW_IDENTITY = [("simulator", "sim"), ("controller", "controller"), ("push_N", "push N"),
                 ("angle_deg", "deg"), ("status", "status")]
SHOW_OUTCOME = [("landing_as_intended", "as intended")]

out = Console(width=None if sys.stdout.isatty() else 200)
err = Console(stderr=True, highlight=False, soft_wrap=True)


def _num(value: str) -> str:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def show_columns(manager=None) -> list[tuple[str, str]]:
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()
    return (SHOW_IDENTITY + [(m.column, m.show) for m in pm.metrics() if m.show]
            + SHOW_OUTCOME)


def cmd_validate(args) -> int:
    from fallbench.config.loading import load_scenario

    scenario = load_scenario(args.scenario)
    n = len(scenario.episodes())
    out.print(f"{args.scenario}: ok ({n} episodes: {len(scenario.simulators)} simulator(s) x "
              f"{len(scenario.controllers)} controller(s) x {len(scenario.push.magnitudes_N)} "
              f"magnitude(s) x {len(scenario.push.angles_deg)} angle(s))")
    return EXIT_OK


def cmd_schema(args) -> int:
    """The JSON schema of a scenario, of robot.yaml, or of a controller's parameters."""
    from fallbench.config.scenario import Scenario
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.core.robot import RobotMeta

    pm = get_plugin_manager()
    if args.what == "scenario":
        model = Scenario
    elif args.what == "robot":
        model = RobotMeta
    else:  # a controller's params, a learner's (learner_params), a simulator's (engine:)
        found = [(kind, attr) for kind, attr in (("controller", "Params"),
                                                  ("learner", "Params"),
                                                  ("simulator", "Settings"))
                 if args.what in pm.registry(kind).entries]
        if not found:
            known = {kind: ", ".join(pm.registry(kind).names())
                     for kind in ("controller", "learner", "simulator")}
            raise InputError.at("command line", "schema", (
                f"'{args.what}' is neither 'scenario', 'robot', a controller "
                f"({known['controller']}), a learner ({known['learner']}) nor a simulator "
                f"({known['simulator']})"))
        kind, attr = found[0]
        try:
            model = getattr(pm.registry(kind).load(args.what), attr)
        except FallbenchError as exc:
            raise InputError.at("command line", "schema", str(exc)) from None
    print(json.dumps(model.model_json_schema(), indent=2))
    return EXIT_OK


def cmd_plugins(args) -> int:
    from fallbench.core.plugins import get_plugin_manager

    pm = get_plugin_manager()
    table = Table("kind", "name", "provider", "available", "description")
    for entry in pm.entries():
        if entry.available:
            avail = "yes"
        elif entry.missing:
            avail = f"no: {entry.install_hint or 'missing deps'}"
        else:
            avail = f"no: {entry.factory_problem}"
        table.add_row(entry.kind, entry.name, entry.provider, avail, entry.description)
    for plugin, why in pm.broken.items():
        table.add_row("plugin", plugin, plugin, f"no: did not load ({why})", "")
    out.print(table)
    return EXIT_OK


def cmd_show(args) -> int:
    path = Path(args.results) / "summary.csv"
    if not path.is_file():
        raise InputError.at(str(args.results), "-", "no summary.csv here (run `fallbench run`)")
    from fallbench.report.view import RunView, read_summary

    rows = read_summary(args.results)  # no robot needed
    try:
        warn_stale(RunView(args.results))
    except InputError:
        pass  # no run.json or no robot plugin here: the rows are still shown
    columns = show_columns()
    if getattr(args, "markdown", False):
        print("| " + " | ".join(title for _, title in columns) + " |")
        print("|" + "---|" * len(columns))
        for row in rows:
            print("| " + " | ".join(_num(row.get(key, "")) for key, _ in columns) + " |")
        return EXIT_OK
    table = Table(*[title for _, title in columns], title=str(path))
    for row in rows:
        table.add_row(*[_num(row.get(key, "")) for key, _ in columns])
    out.print(table)
    return EXIT_OK


def write_reports(folder: Path) -> tuple[list[Path], int]:
    """Every ``run`` report that applies to the folder (the same set for run and
    compare); each failed report is one line on stderr. Returns the files written and
    the number of failed reports."""
    from fallbench.report.view import RunView, write_reports

    view = RunView(folder)
    warn_stale(view)
    written, failed = write_reports(view, "run")
    for line in failed:
        err.print(f"error: {line}", markup=False)
    return written, len(failed)


#: An episode whose kinetic energy at the end is over this fraction of its peak was
#: still falling (or rolling) when it ended.
STILL_MOVING_FRACTION = 0.1


def warn_still_moving(summary: Path, scenario_file) -> None:
    """One warning line if any ``ok`` episode ended with its robot still moving: its
    impacts may be yet to come (a ``duration_s`` too short for the fall)."""
    from fallbench.report.view import read_summary
    from fallbench.run.results import num

    moving = []
    for row in read_summary(summary.parent):
        final, peak = num(row, "final_kinetic_energy_J"), num(row, "max_kinetic_energy_full_J")
        if row.get("status") == "ok" and final > STILL_MOVING_FRACTION * peak > 0:
            moving.append((row["episode_id"], final, final / peak))
    if moving:
        first, final, fraction = moving[0]
        err.print(f"warning: {scenario_file}: duration_s: {len(moving)} episode(s) ended "
                  f"with the robot still moving (e.g. {first}: {final:.0f} J of kinetic "
                  f"energy, {fraction:.0%} of its peak), so impacts may be missing; "
                  "lengthen duration_s", markup=False)


def warn_stale(view) -> None:
    stale = view.stale()
    if stale:
        err.print(f"warning: {view.root}: {len(stale)} episode(s) here were run with other "
                  f"settings than the scenario's now (e.g. {stale[0]}) and are left out; "
                  "`fallbench run` reruns them", markup=False)


def _folder(path: Path, option: str = "--out") -> Path:
    """A results folder to write: refused if it is a file (a one-line error)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError.at("command line", option, f"{path} is a file, not a folder")
    return path


def cmd_run(args) -> int:
    from fallbench.config.loading import load_scenario
    from fallbench.run.lock import FolderLock
    from fallbench.run.results import ResultsDir
    from fallbench.run.runner import EpisodeRunner

    scenario = load_scenario(args.scenario)
    executor = _executor(args, args.workers if args.workers is not None else os.cpu_count() or 1)
    folder = _folder(args.out or Path("results") / scenario.name)
    with FolderLock(folder):
        return _run(args, scenario, executor, folder, EpisodeRunner, ResultsDir)


def _run(args, scenario, executor, folder: Path, EpisodeRunner, ResultsDir) -> int:
    from fallbench.run.conditions import store_mismatches

    runner = EpisodeRunner(scenario)
    results = ResultsDir(folder, scenario, runner)
    study = len(scenario.timesteps_s) > 1  # keys "mujoco" or, in a study, "mujoco@0.001s"
    reports = {f"{name}@{dt:g}s" if study else name: runner.simulator(name, dt).report()
               for name in scenario.simulators for dt in scenario.timesteps_s}
    robot = runner.robot
    mismatches = store_mismatches(scenario, runner.pm, robot)
    for m in mismatches:
        err.print(f"warning: {m.line()}", markup=False)
    results.write_run_json(reports, {"name": robot.name, "urdf": str(robot.source_urdf),
                                     "engine_urdf": str(robot.urdf_path),
                                     "urdf_changes": [str(f) for f in robot.prepared.fixes],
                                     "mass_kg": runner.kin.mass_kg,
                                     "standing_base_height_m": runner.base_height_m,
                                     "standing_com_height_m": runner.standing_com_m},
                           stores_learned_otherwise=[
                               {"store": str(m.store), "simulator": m.simulator,
                                "timestep_s": m.timestep_s, "differences": list(m.differences)}
                               for m in mismatches])
    episodes = scenario.episodes()
    todo = [e for e in episodes if args.force or not results.is_done(e)]
    if len(todo) < len(episodes):
        out.print(f"skipping {len(episodes) - len(todo)} finished episode(s) (--force reruns)")
    failures = 0
    columns = [TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TimeElapsedColumn()]
    from fallbench.core.executor import map_tasks
    from fallbench.run.tasks import run_episode_files

    try:
        with Progress(*columns, console=err, transient=False) as progress:
            task = progress.add_task("episodes", total=len(todo))
            items = [(spec, (scenario, spec)) for spec in todo]
            for spec, ok, result in map_tasks(executor, run_episode_files, items):
                progress.update(task, description=spec.episode_id)
                if not ok:  # the worker died twice, or the task could not run
                    failures += 1
                    reason = f"{type(result).__name__}: {result}"
                    err.print(f"{spec.episode_id}: error: {reason}", markup=False)
                    results.write_episode(runner.lost(spec, reason))  # its row, rerun later
                    results.write_summary()
                    progress.advance(task)
                    continue
                results.write_episode(result)
                results.write_summary()
                if result.status == "error":
                    failures += 1
                    err.print(f"{spec.episode_id}: error: {result.row['error']}", markup=False)
                elif result.status == "diverged":
                    err.print(f"{spec.episode_id}: diverged: {result.row['error']}",
                              markup=False)
                progress.advance(task)
    except KeyboardInterrupt:
        results.write_summary()
        err.print(f"interrupted: finished episodes are kept in {results.root}; "
                  "rerun to continue")
        return 130
    summary = results.write_summary()
    warn_still_moving(summary, args.scenario)
    written, failed = write_reports(results.root)
    for path in written:
        out.print(f"report: {path}")
    out.print(f"summary: {summary}")
    cmd_show(argparse.Namespace(results=results.root))
    return EXIT_FAILURE if failures or failed else EXIT_OK


def cmd_compare(args) -> int:
    path = Path(args.results)
    written, failed = write_reports(path)
    if failed:
        return EXIT_FAILURE
    if not written:
        from collections import Counter

        from fallbench.report.view import read_summary

        status = Counter(r.get("status", "") for r in read_summary(path))
        if not status.get("ok"):
            raise InputError.at(str(path / "summary.csv"), "status", (
                "no episode here ended ok ("
                + ", ".join(f"{n} {s}" for s, n in sorted(status.items()))
                + "): nothing to compare; `fallbench show` lists their errors"))
        raise InputError.at(str(path), "simulators", (
            "no report applies to this folder (compare needs several engines or time "
            "steps, or a baseline and other controllers)"))
    for p in written:
        out.print(f"wrote {p}")
    return EXIT_OK


def _executor(args, workers: int):
    """The executor named on the command line (``local`` by default)."""
    import inspect

    from fallbench.core.plugins import get_plugin_manager

    if workers < 1:
        raise InputError.at("command line", "--workers", f"must be at least 1 (got {workers})")
    try:
        cls = get_plugin_manager().registry("executor").load(args.executor)
    except FallbenchError as exc:
        raise InputError.at("command line", "--executor", str(exc)) from None
    options = {"address": args.address} if getattr(args, "address", None) else {}
    if options and "address" not in inspect.signature(cls).parameters:
        raise InputError.at("command line", "--address", (
            f"a cluster's address, for an executor that takes one (--executor ray); the "
            f"{args.executor} executor takes none"))
    return cls(workers, **options)


def _add_executor_options(p) -> None:
    p.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    p.add_argument("--executor", default="local",
                   help="where episodes run: local (a process pool) or ray")
    p.add_argument("--address", help="Ray cluster address (with --executor ray)")


def _parse_sets(items: list[str]) -> dict:
    from fallbench.yamlio import parse_yaml

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise InputError.at("command line", "--set", f"'{item}' is not KEY=VALUE")
        out[key] = parse_yaml(value, f"command line: --set {key}")
    return out


def cmd_learn(args) -> int:
    import shutil

    from fallbench.config.learning import LearningSpec
    from fallbench.config.loading import load_scenario
    from fallbench.config.validate import check_learning
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.core.validation import format_validation_error

    for flag in ("merge", "replace"):
        if getattr(args, flag) and not args.install:
            raise InputError.at("command line", f"--{flag}", (
                f"{flag}s the installed store, and --no-install installs nothing: drop one"))
    if args.merge and args.replace:
        raise InputError.at("command line", "--replace", (
            "--merge keeps the store's other pushes, --replace drops them: choose one"))
    scenario = load_scenario(args.scenario)
    spec = scenario.learning or LearningSpec()
    update = {k: v for k, v in (("learner", args.learner), ("trials", args.trials))
              if v is not None}
    if args.learner and args.learner != spec.learner:
        update["learner_params"] = {}  # the scenario's settings belong to its own learner
    if args.set:
        update["learner_params"] = {**update.get("learner_params", spec.learner_params),
                                    **_parse_sets(args.set)}
    try:
        spec = LearningSpec.model_validate({**spec.model_dump(), **update})
    except ValidationError as exc:
        raise format_validation_error("command line", exc) from None
    pm = get_plugin_manager()
    robot = pm.robot(scenario.robot)()
    spec = check_learning(scenario, args.scenario, pm, robot, spec)
    if spec is None:
        raise InputError.at(args.scenario, "learning.controller", (
            "no controller of this scenario declares learnable parameters"))
    workers = args.workers if args.workers is not None else os.cpu_count() or 1
    tag = "".join(f"_{k}-{v}" for k, v in sorted(_parse_sets(args.set or []).items()))
    folder = _folder(Path(args.out or Path("results") / scenario.name)) / \
        f"learn_{spec.learner}{tag}"
    from fallbench.run.lock import FolderLock

    with FolderLock(folder):
        if args.restart:
            for path in folder.iterdir():
                if path.name != ".fallbench.lock":
                    shutil.rmtree(path) if path.is_dir() else path.unlink()
        return _learn(args, scenario, spec, pm, robot, workers, folder)


def _entry_push(entry: dict) -> str:
    """A store entry's push (:func:`fallbench.config.scenario.push_key`), without the
    scenario a ``learn --merge`` tagged its id with (``<scenario>:<push>``)."""
    return entry["id"].split(":")[-1]


def _refuse_shrinking_install(source: str, scenario, spec, pm, robot) -> None:
    """Installing replaces the robot's store of each engine: refuse, before any trial,
    where that would drop pushes it holds that this run does not learn (a quick run on
    one push would otherwise wipe a shipped store)."""
    from fallbench.config.scenario import push_key
    from fallbench.core.store import ParameterStore, store_path

    ctrl = pm.controller(spec.controller)
    name = ctrl.store_name(ctrl.resolved_params(robot, spec.controller_params))
    learns = {push_key(m, a) for m in scenario.push.magnitudes_N
              for a in scenario.push.angles_deg}
    for sim in scenario.simulators:
        target = store_path(robot.root, name, robot.name, sim)
        if not target.is_file():
            continue
        held = {_entry_push(e) for e in ParameterStore.load(target).entries}
        dropped = sorted(held - learns)
        if dropped:
            shown = ", ".join(dropped[:3]) + (", ..." if len(dropped) > 3 else "")
            raise InputError.at(str(target), "entries", (
                f"installing {source}'s store would drop {len(dropped)} push(es) this run "
                f"does not learn ({shown}): add --merge to add its pushes to the store, "
                "--replace to replace it, or --no-install to leave it"))


def _learn(args, scenario, spec, pm, robot, workers: int, folder: Path) -> int:
    with _executor(args, workers) as executor:  # the trials, the checks, the held-out pushes
        if args.install and not (args.merge or args.replace):
            _refuse_shrinking_install(args.scenario, scenario, spec, pm, robot)
        return _learn_on(executor, args, scenario, spec, pm, robot, workers, folder)


def _learn_on(executor, args, scenario, spec, pm, robot, workers: int, folder: Path) -> int:
    import time

    from fallbench.core.store import store_path
    from fallbench.learn.jobs import Job, run_jobs, store_from_results
    from fallbench.report.learning import LearnView
    from fallbench.report.view import write_reports as run_reports
    from fallbench.run.conditions import run_conditions

    jobs = [Job(sim, float(m), float(a)) for sim in scenario.simulators
            for m in scenario.push.magnitudes_N for a in scenario.push.angles_deg]
    columns = [TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[cost]}"), TimeElapsedColumn()]

    def trials_on_disk() -> int:
        return sum(max(0, len(p.read_text().splitlines()) - 1)
                   for p in folder.glob("*.jsonl"))

    before = trials_on_disk()
    wall0 = time.perf_counter()
    try:
        with Progress(*columns, console=err, transient=False) as progress:
            tasks = {job.key: progress.add_task(job.key, total=spec.trials, cost="")
                     for job in jobs}

            def report(job, k, cost, best):
                progress.update(tasks[job.key], completed=k,
                                cost=f"cost {cost:7.0f} N  best {best:7.0f} N")

            results = run_jobs(scenario, spec, jobs, folder, executor, report, manager=pm)
    except KeyboardInterrupt:
        err.print(f"interrupted: every finished trial is kept in {folder}; rerun to resume")
        return 130
    wall_s = time.perf_counter() - wall0
    unread = [r for r in results if r.unread_trials]
    if unread:
        err.print(f"note: {len(unread)} push(es) have up to "
                  f"{max(r.unread_trials for r in unread)} more trials in {folder} than this "
                  "run's budget (learning.trials / --trials); they are kept there and not "
                  "used: the stores come from the first ones", markup=False)
    # Every invocation is kept: a resumed run's wall time only covers its new trials.
    runs = []
    if (folder / "learn.json").is_file():
        try:
            runs = json.loads((folder / "learn.json").read_text()).get("runs", [])
        except (ValueError, AttributeError):
            runs = []
    runs.append({"executor": args.executor, "workers": workers, "cpu_count": os.cpu_count(),
                 "trials_run": trials_on_disk() - before, "wall_s": round(wall_s, 1)})
    info = {"scenario": str(args.scenario), "learner": spec.learner, "trials": spec.trials,
            "pushes": len(jobs), "learning": spec.model_dump(mode="json"), "runs": runs}
    from fallbench.fileio import atomic_write_text

    atomic_write_text(folder / "learn.json", json.dumps(info, indent=1) + "\n")
    ctrl_cls = pm.controller(spec.controller)
    store_name = ctrl_cls.store_name(ctrl_cls.resolved_params(robot, spec.controller_params))
    # --merge: a fixed setting an installed store predates counts as the controller's default
    defaults = ctrl_cls.resolved_params(robot, {}).model_dump(mode="json") if args.merge else {}
    written_stores: dict[str, Path] = {}
    for sim in scenario.simulators:
        mine = [r for r in results if r.job.engine == sim]
        for res in mine:
            if res.unused is not None:
                out.print(f"not learned: {res.job.key} {res.unused}", markup=False)
        store = store_from_results(robot, sim, spec, mine, manager=pm)
        store.learned_with = run_conditions(scenario, sim, scenario.timesteps_s[0], pm)
        if not store.entries:
            out.print(f"no store for {sim}: none of its pushes used the parameters")
            continue
        name = store_path(folder, store_name, robot.name, sim).name
        store.save(folder / name)
        written_stores[sim] = folder / name
        out.print(f"store: {folder / name}")
        if args.install:
            target = store_path(robot.root, store_name, robot.name, sim)
            if args.merge:
                store = _merged(store, target, scenario.name, defaults)
            store.save(target)
            out.print(f"installed: {target}")
    holdout = None
    if spec.holdout is not None and written_stores:
        from fallbench.learn.holdout import holdout_rows

        holdout = holdout_rows(scenario, spec, written_stores, executor)
    view = LearnView(folder, results, spec, scenario, robot, pm, holdout=holdout)
    written, failed = run_reports(view, "learn")
    for path in written:
        out.print(f"report: {path}")
    for line in failed:
        err.print(f"error: {line}", markup=False)
    skipped = sum(r.unused is not None for r in results)
    out.print(f"learned {len(jobs) - skipped} push(es) x {spec.trials} trials with "
              f"{spec.learner} in {wall_s:.0f} s ({workers} worker(s))"
              + (f"; {skipped} not learned (above)" if skipped else ""))
    return EXIT_FAILURE if failed else EXIT_OK


def _merged(store, target: Path, scenario_name: str, defaults: dict | None = None):
    """``store``'s entries, tagged with the scenario, added to the store at ``target``
    in place of that scenario's earlier entries and of any entry for the same push (the
    same push id at the same key: a refinement of it; ``learn --merge``). The two must
    have been learned with the same fixed settings; a setting one of them predates
    counts as its default (``defaults``: the controller's, for the robot)."""
    from fallbench.core.store import ParameterStore, condition_differences

    def push(entry) -> tuple:
        return _entry_push(entry), tuple(round(float(x), 6) for x in entry["key"])

    for entry in store.entries:
        entry["scenario"] = scenario_name
        entry["id"] = f"{scenario_name}:{_entry_push(entry)}"
    if not target.is_file():
        return store
    old = ParameterStore.load(target)
    refined = {push(e) for e in store.entries}
    kept = [e for e in old.entries
            if e.get("scenario") != scenario_name and push(e) not in refined]
    fixed_old, fixed_new = old.controller_params, store.controller_params
    defaults = defaults or {}

    def setting(fixed: dict, key: str):
        return fixed.get(key, defaults.get(key))

    differ = sorted(k for k in set(fixed_old) | set(fixed_new)
                    if setting(fixed_old, k) != setting(fixed_new, k))
    if kept and fixed_old and fixed_new and differ:
        changes = ", ".join(f"{k}: {setting(fixed_old, k)} -> {setting(fixed_new, k)}"
                            for k in differ)
        raise InputError.at(str(target), "controller_params", (
            f"its other entries were learned with other fixed settings ({changes}); "
            "relearn them too, or install without --merge"))
    conditions = condition_differences(old.learned_with, store.learned_with or {})
    if kept and conditions:
        raise InputError.at(str(target), "learned_with", (
            f"its other entries were learned under other conditions ({'; '.join(conditions)}); "
            "relearn them too, or install without --merge"))
    merged = ParameterStore.from_json(store.to_json(), str(target))
    merged.entries = kept + store.entries
    merged.k, merged.radius, merged.eps = old.k, old.radius, old.eps
    merged.controller_params = fixed_new or fixed_old
    if kept and not old.learned_with:  # the kept entries' conditions were not recorded
        merged.learned_with = None
    return merged


def load_robot(name_or_yaml: str):
    """A registered robot by name, or a robot.yaml file (a robot not packaged yet)."""
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.core.robot import Robot

    path = Path(name_or_yaml)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return Robot.from_yaml(path)
    try:
        return get_plugin_manager().robot(name_or_yaml)()
    except FallbenchError as exc:
        raise InputError.at("command line", "robot", str(exc)) from None


def cmd_check_robot(args) -> int:
    from fallbench.config.validate import check_robot_controllers
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.physics.kinematics import Kinematics
    from fallbench.physics.signs import check_signs
    from fallbench.testing import check_engine, standing_height_m

    robot = load_robot(args.robot)
    pm = get_plugin_manager()
    check_robot_controllers(robot, pm)
    registry = pm.registry("simulator")
    engines = args.simulators or [e.name for e in registry.entries.values() if e.available]
    for name in engines:
        try:
            registry.load(name)
        except FallbenchError as exc:
            raise InputError.at("command line", "--simulators", str(exc)) from None
    kin = Kinematics(robot)
    out.print(f"robot {robot.name}: {robot.source} -> URDF {robot.source_urdf}")
    out.print(f"  {len(robot.joint_names)} actuated joints, {len(robot.link_names)} links; the "
              f"robot.yaml names agree with the URDF")
    fixes = robot.prepared.fixes
    out.print(f"  URDF: {len(fixes)} change(s) for the engines"
              + (f" (written to {robot.urdf_path})" if robot.prepared.changed else ""))
    for fix in fixes:
        out.print(f"    - {fix}", markup=False)
    height = standing_height_m(kin)
    problems = []
    signs = check_signs(robot, kin)
    ok = sum(c.verdict == "ok" for c in signs)
    out.print(f"  signs: {ok} of {len(signs)} move their function's way (each joint turned "
              f"0.2 rad from the standing posture, arms straight)")
    for c in signs:
        if c.verdict == "unclear":
            out.print(f"    - unclear: {c}", markup=False)
        elif c.verdict == "wrong":
            problems.append(f"{robot.source}: {c}, the other way: write {-c.sign:+d}")
    if robot.meta.height_m is not None and abs(height - robot.meta.height_m) > 0.05 * height:
        problems.append(f"height_m {robot.meta.height_m:g} m, but the standing robot is "
                        f"{height:.3f} m tall")
    com = kin.com(kin.standing_q())
    table = Table("engine", "result", "mass kg", "standing CoM m", "5 s drift mm",
                  "drop impulse error", "steps/s", "substeps", title=f"check-robot {robot.name}")
    for name in engines:
        report = check_engine(registry.load(name), robot, name)
        failed = [c for c in report.checks if not c.passed]
        problems += [f"{name}: {c}" for c in failed]
        table.add_row(name, "ok" if report.passed else f"FAIL ({len(failed)})",
                      f"{report.checks[0].detail.split()[1]}",
                      f"{com[2]:.3f} (x {com[0]:+.3f})",
                      f"{1e3 * report.value('standing_drift'):.1f}",
                      f"{100 * report.value('drop_impulse'):.2f} %",
                      f"{report.steps_per_s:,.0f}", str(report.substeps or 1))
    out.print(table)
    out.print(f"standing: height {height:.3f} m, CoM {com[2]:.3f} m, leg "
              f"{kin.leg_length_m():.3f} m, mass {kin.mass_kg:.4f} kg")
    for line in problems:
        err.print(f"problem: {line}", markup=False)
    return EXIT_FAILURE if problems else EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fallbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scenario")
    p.add_argument("scenario")
    p.add_argument("--out", help="results folder (default: results/<scenario name>)")
    p.add_argument("--force", action="store_true", help="rerun finished episodes")
    _add_executor_options(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("learn", help="learn a controller's parameters for every push")
    p.add_argument("scenario")
    p.add_argument("--learner", help="a registered learner (default: the scenario's, or pg)")
    p.add_argument("--trials", type=int, help="trials per push (default: the scenario's)")
    _add_executor_options(p)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="a learner setting, e.g. --set eligibility=per_trial (repeatable)")
    p.add_argument("--out", help="results folder (default: results/<scenario name>)")
    p.add_argument("--restart", action="store_true", help="discard checkpoints, start over")
    p.add_argument("--no-install", dest="install", action="store_false",
                   help="do not install the learned stores with the robot")
    p.add_argument("--merge", action="store_true",
                   help="install by adding this scenario's entries to the robot's store, "
                   "in place of its earlier ones and of those for the same pushes, instead "
                   "of replacing the whole store")
    p.add_argument("--replace", action="store_true",
                   help="install by replacing the robot's store even where it holds pushes "
                   "this run does not learn (refused without it)")
    p.set_defaults(func=cmd_learn)
    p = sub.add_parser("validate", help="check a scenario file without running it")
    p.add_argument("scenario")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("plugins", help="list everything registered, and what is usable here")
    p.set_defaults(func=cmd_plugins)
    p = sub.add_parser("show", help="print the summary of a results folder")
    p.add_argument("results")
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    p.set_defaults(func=cmd_show)
    p = sub.add_parser("compare", aliases=["report"],
                       help="write every report that applies to a results folder")
    p.add_argument("results")
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("check-robot", help="check a robot on every engine: its robot.yaml "
                       "against its URDF, the URDF's defects, the conformance suite")
    p.add_argument("robot", help="a registered robot, or a robot.yaml")
    p.add_argument("--simulators", nargs="+", help="engines to check (default: every one "
                   "installed)")
    p.set_defaults(func=cmd_check_robot)
    p = sub.add_parser("schema", help="print the JSON schema of a scenario, of robot.yaml, "
                       "of a controller's params, a learner's learner_params or a "
                       "simulator's engine settings")
    p.add_argument("what", nargs="?", default="scenario",
                   help="scenario (the default), robot, or a controller's, learner's or "
                   "simulator's name")
    p.set_defaults(func=cmd_schema)
    return parser


def _warn_broken_plugins() -> None:
    """One line on stderr per installed plugin that did not load (it was left out)."""
    from fallbench.core import plugins

    manager = plugins._default
    for plugin, why in (manager.broken.items() if manager is not None else ()):
        err.print(f"warning: plugin '{plugin}' did not load and was left out ({why}); fix "
                  f"or uninstall it, or leave it out with {plugins.ENV_VAR}", markup=False)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return _main(args)
    finally:
        _warn_broken_plugins()


def _main(args) -> int:
    try:
        return args.func(args)
    except InputError as exc:
        for line in exc.lines:
            err.print(line, markup=False)
        return EXIT_BAD_INPUT
    except FallbenchError as exc:
        err.print(f"error: {exc}", markup=False)
        return EXIT_FAILURE
    except KeyboardInterrupt:  # outside the loops that keep their results (those say so)
        err.print("interrupted", markup=False)
        return 130
    except BrokenPipeError:  # `fallbench show ... | head`: the reader has what it wanted
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # no second error when Python flushes stdout
        return EXIT_OK
    except OSError as exc:  # the environment: a folder not writable, a full disk
        where = exc.filename or "-"
        err.print(f"error: {where}: {exc.strerror or exc} (files already written are "
                  "whole: every file is written to a temporary name, then renamed)",
                  markup=False)
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
