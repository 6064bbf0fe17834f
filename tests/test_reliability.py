"""The ten defect classes of hostile or unlucky input, one test (or more) each.

1. non-finite values are refused up front, and never reach an engine;
2. a learning checkpoint of other settings is refused (tests/test_learning.py has more);
3. a trial is only what an episode computed: a worker that dies twice stops the run;
4. an errored, missing or cut-off episode is rerun, a changed store reruns its episodes;
5. one writer per folder; rows of other settings never mix into summary.csv;
6. YAML alias bombs are refused;
7. labels and names are identifiers, never paths;
8. one line, never a traceback, for bad files and an unwritable or full disk;
9. a diverging episode gets a row with blank metrics, and the reports go on;
10. nothing is accepted silently: duplicate keys, booleans and strings as numbers,
    values that print alike, bad worker counts, recordings that cannot fit in memory.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

import fallbench
from fallbench.cli import main
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"name": "rel", "robot": "fullsize", "simulators": ["mujoco"],
         "controllers": ["none"], "timestep_s": 0.002, "settle_s": 0.2, "duration_s": 0.6,
         "mcap": False,
         "push": {"duration_s": 0.1, "magnitudes_N": [200], "angles_deg": [0]}}


@pytest.fixture(autouse=True)
def default_plugins(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    reset_plugin_manager()
    yield
    reset_plugin_manager()


def write(tmp_path: Path, data: dict | str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def one_line(capsys, argv: list[str], code: int = 2) -> str:
    got = main(argv)
    captured = capsys.readouterr()
    lines = [x for x in captured.err.strip().splitlines() if not x.startswith("warning:")
             and not re.search(r"\d+:\d\d:\d\d$", x)]  # not rich's progress bars
    assert got == code, captured.err
    assert len(lines) == 1 and "Traceback" not in captured.err + captured.out, captured.err
    return lines[0]


def rows(folder: Path) -> list[dict]:
    with (folder / "summary.csv").open(newline="") as f:
        return list(csv.DictReader(f))


# 1. Non-finite values ----------------------------------------------------------------
@pytest.mark.parametrize("params, field", [
    ({"left_shoulder_pitch_deg": float("nan")}, "left_shoulder_pitch_deg"),
    ({"swing_s": float("inf")}, "swing_s"),
    ({"trunk_pitch_deg": "55"}, "trunk_pitch_deg"),
])
def test_non_finite_or_string_controller_params_are_refused(tmp_path, capsys, params, field):
    pytest.importorskip("placo")
    data = {**SMALL, "controllers": [{"name": "tripod", "params": params}]}
    line = one_line(capsys, ["validate", str(write(tmp_path, data))])
    assert f"controllers[0].params.{field}" in line


def store_with(tmp_path: Path, value) -> Path:
    src = ROOT / "robots" / "fullsize" / "stores" / "tripod-fullsize-mujoco.json"
    data = json.loads(src.read_text())
    data["entries"][0]["params"]["step_x_m"] = value
    path = tmp_path / "store.json"
    path.write_text(json.dumps(data).replace('"step_x_m": "NaN"', '"step_x_m": NaN'))
    return path


def test_a_nan_in_a_store_is_refused_up_front(tmp_path, capsys):
    pytest.importorskip("placo")
    store = store_with(tmp_path, "NaN")
    data = {**SMALL, "controllers": [{"name": "tripod", "params": {"store": str(store)}}]}
    line = one_line(capsys, ["validate", str(write(tmp_path, data))])
    assert "entries[0].params.step_x_m" in line and "finite" in line


def test_a_non_finite_command_never_reaches_the_engine():
    pytest.importorskip("mujoco")
    from fallbench.core.simulator import JointCommand
    from fallbench.errors import DivergenceError

    pm = PluginManager()
    robot = pm.robot("fullsize")()
    sim = pm.simulator("mujoco")(robot, 0.001)
    n = len(robot.joint_names)
    q = np.zeros(n)
    q[3] = np.nan
    with pytest.raises(DivergenceError, match="non-finite joint command"):
        sim.apply(JointCommand(q, np.ones(n), np.ones(n)))
    with pytest.raises(DivergenceError, match="non-finite external force"):
        sim.set_external_force(robot.link("trunk"), np.array([np.inf, 0.0, 0.0]))


# 3. A dead worker is not a trial -------------------------------------------------------
class DyingExecutor:
    """The in-process executor, except that the worker of every task for which
    ``dies(arg)`` is true "dies" (each time): it comes back as ``WorkerDied(reason)``."""

    def __init__(self, dies, reason: str = "killed"):
        self.dies, self.reason = dies, reason

    @fallbench.hookimpl
    def register_executors(self, register):
        from fallbench.core.executor import Executor, WorkerDied

        plugin = self

        class Dying(Executor):
            name = "test_dying"

            def __init__(self, workers=None, **options):
                super().__init__(workers, **options)
                self._done, self._calls = [], 0

            def submit(self, fn, arg):
                self._calls += 1
                died = plugin.dies(arg)
                self._done.append((self._calls, not died,
                                   WorkerDied(plugin.reason) if died else fn(arg)))
                return self._calls

            def wait(self):
                return self._done.pop(0)

            def pending(self):
                return len(self._done)

        register("test_dying", Dying)


def _a_300N_trial_of_the_search(arg) -> bool:
    _, _, job, params = arg
    return bool(params) and params.get("step_x_m", 0) > 0 and job.push_N == 300.0


def test_a_worker_that_dies_twice_stops_learning_and_keeps_every_real_trial(tmp_path, capsys):
    pytest.importorskip("placo")
    reset_plugin_manager(PluginManager(plugins=[DyingExecutor(_a_300N_trial_of_the_search)]))
    data = {**SMALL, "controllers": ["tripod"], "duration_s": 1.2,
            "push": {"duration_s": 0.1, "magnitudes_N": [280, 300], "angles_deg": [0]},
            "learning": {"learner": "cma", "trials": 3}}
    line = one_line(capsys, ["learn", str(write(tmp_path, data)), "--out", str(tmp_path / "o"),
                             "--executor", "test_dying", "--no-install"], code=1)
    assert "killed" in line and "rerun to resume" in line
    folder = tmp_path / "o" / "learn_cma"
    for path in folder.glob("*.jsonl"):
        trials = [json.loads(x) for x in path.read_text().splitlines()[1:]]
        assert all(t["metrics"]["status"] == "ok" for t in trials)  # no invented trial
        assert [t["trial"] for t in trials] == list(range(len(trials)))
    assert not list(folder.glob("*-fullsize-*.json"))  # no store from an unfinished run


def test_an_episode_whose_worker_died_keeps_its_row_and_is_rerun(tmp_path, capsys):
    pytest.importorskip("mujoco")
    reset_plugin_manager(PluginManager(plugins=[DyingExecutor(
        lambda arg: arg[1].push_N == 300.0, reason="killed by SIGABRT")]))
    data = {**SMALL, "push": {"duration_s": 0.1, "magnitudes_N": [200, 300],
                              "angles_deg": [0]}}
    path, out = write(tmp_path, data), tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--executor", "test_dying"]) == 1
    assert "mujoco__none__300N_0deg: error: WorkerDied: killed by SIGABRT" in (
        capsys.readouterr().err.replace("\n", ""))
    lost, kept = sorted(rows(out), key=lambda r: -float(r["push_N"]))
    assert (lost["status"], lost["error"]) == ("error", "WorkerDied: killed by SIGABRT")
    assert lost["peak_force_N"] == "" and kept["status"] == "ok"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert "skipping 1 finished episode(s)" in capsys.readouterr().out
    assert [r["status"] for r in rows(out)] == ["ok", "ok"]


def test_a_worker_killed_by_a_signal_says_which():
    from fallbench_executors.local import _exit_reason

    assert _exit_reason(-6) == "killed by SIGABRT"
    assert _exit_reason(-9) == "killed by SIGKILL"
    assert _exit_reason(13) == "exit code 13"


# 4. Episodes that failed, are missing or cut off are rerun ------------------------------
def test_errored_and_cut_off_episodes_are_rerun(tmp_path, capsys):
    pytest.importorskip("mujoco")
    path = write(tmp_path, {**SMALL, "controllers": ["none", "limp"]})
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    none = out / "episodes" / "mujoco__none__200N_0deg"
    limp = out / "episodes" / "mujoco__limp__200N_0deg"
    saved = json.loads(none.with_suffix(".json").read_text())
    saved["row"]["status"], saved["row"]["error"] = "error", "RuntimeError: was broken"
    none.with_suffix(".json").write_text(json.dumps(saved))
    data = limp.with_suffix(".npz").read_bytes()
    limp.with_suffix(".npz").write_bytes(data[: len(data) // 2])  # cut off
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert "skipping" not in capsys.readouterr().out
    assert {r["status"] for r in rows(out)} == {"ok"}
    assert len(limp.with_suffix(".npz").read_bytes()) == len(data)


def test_a_changed_store_file_reruns_the_episodes_that_read_it(tmp_path, capsys):
    pytest.importorskip("placo")
    store = tmp_path / "store.json"
    src = ROOT / "robots" / "fullsize" / "stores" / "tripod-fullsize-mujoco.json"
    store.write_text(src.read_text())
    data = {**SMALL, "controllers": ["none", {"name": "tripod", "params": {"store": str(store)}}]}
    path, out = write(tmp_path, data), tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert "skipping 2 finished" in capsys.readouterr().out
    changed = json.loads(store.read_text())
    changed["entries"][0]["params"]["left_shoulder_roll_deg"] += 1.0
    store.write_text(json.dumps(changed))
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert "skipping 1 finished" in capsys.readouterr().out  # none kept, tripod reran


def test_an_explicit_store_that_does_not_exist_is_refused(tmp_path, capsys):
    pytest.importorskip("placo")
    data = {**SMALL, "controllers": [{"name": "tripod", "params": {"store": "nope.json"}}]}
    line = one_line(capsys, ["validate", str(write(tmp_path, data))])
    assert "controllers[0].params.store" in line and "no store file" in line


# 5. One writer per folder; no mixed rows ------------------------------------------------
def test_a_second_writer_is_refused_and_named(tmp_path, capsys):
    from fallbench.run.lock import FolderLock

    out = tmp_path / "out"
    with FolderLock(out):
        line = one_line(capsys, ["run", str(write(tmp_path, SMALL)), "--out", str(out)])
    assert "in use by process" in line and "fallbench" in line
    assert not (out / "summary.csv").exists()


def test_rows_of_other_settings_never_mix_and_are_reported_stale(tmp_path, capsys):
    pytest.importorskip("mujoco")
    out = tmp_path / "out"
    first = write(tmp_path, {**SMALL, "controllers": ["none", "limp"]})
    assert main(["run", str(first), "--out", str(out), "--workers", "1"]) == 0
    # other settings for one controller: its old row must not stay in the summary
    second = write(tmp_path, {**SMALL, "controllers": [
        "none", {"name": "limp", "params": {}}], "duration_s": 0.5}, "t.yaml")
    from fallbench.config.loading import load_scenario
    from fallbench.run.results import ResultsDir
    from fallbench.run.runner import EpisodeRunner

    sc = load_scenario(second)
    results = ResultsDir(out, sc, EpisodeRunner(sc))
    assert results.rows() == []  # every saved row is of the first settings
    (out / "run.json").write_text(json.dumps({"scenario": sc.model_dump(mode="json")}))
    results.write_summary()
    capsys.readouterr()
    main(["show", str(out)])
    assert "2 episode(s) here were run with other settings" in capsys.readouterr().err


# 6. and 10. YAML: aliases, duplicate keys, types ---------------------------------------
def test_a_yaml_alias_bomb_is_refused(tmp_path, capsys):
    bomb = ["a: &a [x, x, x, x, x, x, x, x, x, x]"]
    for i, name in enumerate("bcdefgh"):
        prev = "abcdefg"[i]
        bomb.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 10) + "]")
    text = yaml.safe_dump(SMALL) + "learning:\n  learner_params:\n" + "".join(
        f"    {line}\n" for line in bomb)
    line = one_line(capsys, ["validate", str(write(tmp_path, text))])
    assert "aliases" in line


@pytest.mark.parametrize("text, words", [
    ("name: a\nname: b\n", "given twice"),
    ("x: " + "[" * 100_000 + "]" * 100_000 + "\n", "nested"),
])
def test_duplicate_keys_and_deep_nesting_are_refused(tmp_path, capsys, text, words):
    assert words in one_line(capsys, ["validate", str(write(tmp_path, text))])


@pytest.mark.parametrize("magnitudes, words", [
    ([True], "valid number"), (["280"], "valid number"),
    ([280, 280.0000001], "print them"),
])
def test_magnitudes_must_be_distinct_numbers(tmp_path, capsys, magnitudes, words):
    data = {**SMALL, "push": {**SMALL["push"], "magnitudes_N": magnitudes}}
    assert words in one_line(capsys, ["validate", str(write(tmp_path, data))])


# 7. Names and labels are identifiers ---------------------------------------------------
@pytest.mark.parametrize("change, field", [
    ({"controllers": [{"name": "none", "label": "a/b"}]}, "controllers[0].label"),
    ({"controllers": [{"name": "none", "label": "../escape"}]}, "controllers[0].label"),
    ({"name": ".."}, "name"), ({"name": "."}, "name"),
])
def test_labels_and_names_are_not_paths(tmp_path, capsys, change, field):
    line = one_line(capsys, ["validate", str(write(tmp_path, {**SMALL, **change}))])
    assert f": {field}: " in line and "letters, digits" in line


# 8. One line for bad files and for the environment --------------------------------------
def test_out_that_is_a_file_is_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    line = one_line(capsys, ["run", str(write(tmp_path, SMALL)), "--out",
                             str(tmp_path / "file")])
    assert "--out" in line and "is a file" in line


def test_an_unwritable_out_is_one_line_and_exit_1(tmp_path, capsys):
    line = one_line(capsys, ["run", str(write(tmp_path, SMALL)), "--out",
                             "/proc/fallbench_cannot_write_here"], code=1)
    assert line.startswith("error: /proc/fallbench_cannot_write_here")


def test_a_full_disk_is_one_line_and_keeps_what_was_written(tmp_path, capsys, monkeypatch):
    pytest.importorskip("mujoco")
    import errno

    import fallbench.run.results as results_mod

    data = {**SMALL, "controllers": ["none", "limp"]}
    path, out = write(tmp_path, data), tmp_path / "out"
    real, calls = results_mod.atomic_write_bytes, []

    def full(target, payload):
        calls.append(target)
        if "limp" in str(target):
            raise OSError(errno.ENOSPC, "No space left on device", str(target))
        real(target, payload)

    monkeypatch.setattr(results_mod, "atomic_write_bytes", full)
    line = one_line(capsys, ["run", str(path), "--out", str(out), "--workers", "1"], code=1)
    assert "No space left on device" in line
    (none,) = rows(out)  # the first episode is whole and in the summary
    assert none["controller"] == "none" and none["status"] == "ok"
    assert not list((out / "episodes").glob("*limp*"))


@pytest.mark.parametrize("content", [b"\x00\xff\xfe binary", b"just,some\ngarbage\n"])
def test_a_garbage_summary_is_one_line(tmp_path, capsys, content):
    (tmp_path / "summary.csv").write_bytes(content)
    (tmp_path / "run.json").write_text(json.dumps({"scenario": SMALL}))
    for command in ("show", "compare"):
        assert "summary.csv" in one_line(capsys, [command, str(tmp_path)])


def test_a_summary_cut_off_mid_row_is_one_line(tmp_path, capsys):
    pytest.importorskip("mujoco")
    data = {**SMALL, "controllers": ["none", "limp"]}
    out = tmp_path / "out"
    assert main(["run", str(write(tmp_path, data)), "--out", str(out)]) == 0
    summary = out / "summary.csv"
    summary.write_bytes(summary.read_bytes()[:-200])
    for command in ("show", "compare"):
        line = one_line(capsys, [command, str(out)])
        assert line.startswith(f"{summary}: row 2: has ") and "cut off" in line


@pytest.mark.parametrize("store, words", [
    ("[1, 2, 3]", "a JSON object"), ("{not json", "invalid JSON"),
])
def test_a_corrupt_store_is_one_line(tmp_path, capsys, store, words):
    pytest.importorskip("placo")
    (tmp_path / "store.json").write_text(store)
    data = {**SMALL, "controllers": [{"name": "tripod", "params": {
        "store": str(tmp_path / "store.json")}}]}
    assert words in one_line(capsys, ["validate", str(write(tmp_path, data))])


LEARN = {**SMALL, "controllers": ["tripod"], "learning": {"learner": "pg", "trials": 2}}


def test_a_push_that_diverges_before_the_fall_is_not_learned_and_the_others_are(
        tmp_path, capsys):
    """Trial 0 blows the engine up before the controller acts (no parameters looked up):
    the push is listed as not learned, with the field to change; the others learn."""
    pytest.importorskip("placo")
    pytest.importorskip("dartpy")
    data = {**LEARN, "simulators": ["dart"],
            "push": {"duration_s": 0.1, "magnitudes_N": [300, 1e9], "angles_deg": [0]}}
    folder = tmp_path / "o" / "learn_pg"
    assert main(["learn", str(write(tmp_path, data)), "--out", str(tmp_path / "o"),
                 "--workers", "1", "--no-install"]) == 0
    out = capsys.readouterr().out.replace("\n", "")
    assert ("not learned: dart__1e+09N_0deg diverged before the controller acted (dart: "
            "base speed above 100 m/s at t=") in out
    assert "lower the push (push.magnitudes_N)" in out and "1 not learned" in out
    (store,) = folder.glob("tripod-fullsize-dart.json")
    assert [e["id"] for e in json.loads(store.read_text())["entries"]] == ["300N_0deg"]
    assert "- not learned: dart__1e+09N_0deg diverged" in (folder / "learning.md").read_text()


@pytest.mark.parametrize("record", ["null", "{}", '{"trial": 0, "cost": "high"}', "garbage"])
def test_bad_checkpoint_records_are_one_line(tmp_path, capsys, record):
    pytest.importorskip("placo")
    path, out = write(tmp_path, LEARN), tmp_path / "out"
    assert main(["learn", str(path), "--out", str(out), "--workers", "1", "--no-install"]) == 0
    checkpoint = out / "learn_pg" / "mujoco__200N_0deg.jsonl"
    lines = checkpoint.read_text().splitlines()
    checkpoint.write_text("\n".join([lines[0], lines[1], record, *lines[2:]]) + "\n")
    capsys.readouterr()
    line = one_line(capsys, ["learn", str(path), "--out", str(out), "--workers", "1",
                             "--no-install"])
    assert "mujoco__200N_0deg.jsonl: line 3" in line


def test_a_non_finite_learner_setting_is_one_line(tmp_path, capsys):
    path = write(tmp_path, {**LEARN, "learning": {"learner": "cma"}})
    line = one_line(capsys, ["learn", str(path), "--out", str(tmp_path / "o"),
                             "--set", "sigma0=.inf"])
    assert "sigma0" in line and "finite" in line


# 9. Divergence -------------------------------------------------------------------------
@pytest.mark.parametrize("engine, settings", [
    ("mujoco", {}), ("dart", {}),
    # ODE's collision check aborted the process (an assertion) the step after the blow-up,
    # before the runner's periodic check: the backend stops at that step itself.
    ("dart", {"collision_detector": "ode"})])
def test_a_diverging_push_gets_a_row_with_blank_metrics_and_reports_go_on(
        tmp_path, capsys, engine, settings, monkeypatch):
    pytest.importorskip({"mujoco": "mujoco", "dart": "dartpy"}[engine])
    monkeypatch.chdir(tmp_path)
    data = {**SMALL, "simulators": [engine], "controllers": ["none", "limp"],
            "engine": {engine: settings},
            "push": {"duration_s": 0.1, "magnitudes_N": [1e9], "angles_deg": [0]}}
    out = tmp_path / "out"
    code = main(["run", str(write(tmp_path, data)), "--out", str(out), "--workers", "1"])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    summary = rows(out)
    assert len(summary) == 2 and code in (0, 1)
    line = one_line(capsys, ["compare", str(out)])  # nothing to compare, and it says why
    assert line.startswith(f"{out / 'summary.csv'}: status: no episode here ended ok (")
    for row in summary:
        assert row["status"] in ("diverged", "error") and row["error"]
        assert row["peak_force_N"] == "" and row["final_com_height_m"] == ""
        if row["status"] == "diverged" and "between" in row["error"]:
            # when, on the runner's clock (MuJoCo resets its own)
            t_ok, t_bad = (float(x) for x in re.findall(
                r"between t=([0-9.]+) s \(the last check that passed\) and t=([0-9.]+) s",
                row["error"])[0])
            settle = SMALL["settle_s"]
            assert settle <= t_ok < t_bad <= settle + 0.1 + 1e-9  # during the push
        elif row["status"] == "diverged":  # caught by the backend at the step itself
            (t_bad,) = (float(x) for x in re.findall(r"at t=([0-9.]+) s$", row["error"]))
            assert SMALL["settle_s"] < t_bad <= SMALL["settle_s"] + 0.1 + 1e-9
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()  # MuJoCo's warnings stay in the row


def test_an_episode_too_short_for_its_fall_is_flagged(tmp_path, capsys):
    """A robot still falling when the episode ends: a warning naming duration_s (its
    row has the kinetic energy at the end); the same push given time to land: none."""
    pytest.importorskip("mujoco")
    for duration, warned in ((0.6, True), (2.5, False)):
        data = {**SMALL, "simulators": ["mujoco"], "controllers": ["none"],
                "duration_s": duration}
        path = write(tmp_path, data)
        assert main(["run", str(path), "--out", str(tmp_path / f"out{duration}")]) == 0
        err = capsys.readouterr().err
        assert (f"{path}: duration_s: 1 episode(s) ended with the robot still moving"
                in err.replace("\n", "")) is warned
        (row,) = rows(tmp_path / f"out{duration}")
        assert (float(row["final_kinetic_energy_J"])
                > 0.1 * float(row["max_kinetic_energy_full_J"])) is warned


@pytest.mark.parametrize("change, field, words", [
    ({"push": {**SMALL["push"], "angles_deg": [0, 360]}}, "push.angles_deg",
     "push the same way"),
    ({"report": {"focus_push_N": 999}}, "report", "focus_push_N 999 is not one of"),
    ({"report": {"focus_angle_deg": 45}}, "report", "focus_angle_deg 45 is not one of"),
    ({"name": "a" * 300}, "name", "at most 100 characters"),
    ({"controllers": [{"name": "knee", "params": {"knee_rad": 100}}]},
     "controllers[0].params.knee_rad", "less than or equal to 6.28"),
    ({"controllers": [{"name": "tripod", "params": {"trunk_pitch_deg": 1000}}]},
     "controllers[0].params.trunk_pitch_deg", "less than or equal to 135"),
    ({"engine": {"mujoco": {"solref_timeconst_s": 0.001}}}, "engine.mujoco.solref_timeconst_s",
     "under 2 x the time step (0.002 s)"),
])
def test_settings_that_would_fail_or_do_nothing_later_are_refused(tmp_path, capsys, change,
                                                                   field, words):
    path = write(tmp_path, {**SMALL, **change})
    line = one_line(capsys, ["validate", str(path)])
    assert line.startswith(f"{path}: {field}: ") and words in line


def test_a_scenario_given_as_the_robot_is_one_line_at_the_robot_field(tmp_path, capsys):
    other = write(tmp_path, SMALL, "other.yaml")
    path = write(tmp_path, {**SMALL, "robot": "other.yaml"})
    line = one_line(capsys, ["validate", str(path)])
    assert line.startswith(f"{path}: robot: {other} is a scenario, not a robot.yaml")




LEARN_CMA = {**SMALL, "controllers": ["tripod"], "learning": {"learner": "cma", "trials": 2}}


@pytest.mark.parametrize("change, field, words", [
    ({"controllers": [{"name": "tripod", "params": {"store_engine": "mujocoo"}}]},
     "controllers[0].params.store_engine", "no simulator 'mujocoo'"),
    ({"controllers": [{"name": "tripod", "params": {"learned_at_key": [1, 2, 3]}}]},
     "controllers[0].params.learned_at_key", "3 values for the key"),
    ({"controllers": [{"name": "tripod", "params": {"learned_at_key": [0.1, 0.0]}}]},
     "controllers[0].params.learned_at_key", "none is given"),
    ({"learning": {**LEARN_CMA["learning"], "cold": {"trials": 2,
                                                  "learner_params": {"popsizee": 8}}}},
     "learning.cold.learner_params.popsizee", "unknown key"),
    ({"learning": {**LEARN_CMA["learning"], "holdout": {"magnitudes_N": [200],
                                                     "angles_deg": [0]}}},
     "learning.holdout", "200 N at 0 deg is also a trained push"),
    ({"learning": {**LEARN_CMA["learning"], "holdout": {"magnitudes_N": [290],
                                                     "angles_deg": [0, 360]}}},
     "learning.holdout.angles_deg", "push the same way"),
])
def test_learnable_settings_that_would_fail_later_are_refused(tmp_path, capsys, change,
                                                              field, words):
    pytest.importorskip("placo")
    path = write(tmp_path, {**LEARN_CMA, **change})
    line = one_line(capsys, ["validate", str(path)])
    assert line.startswith(f"{path}: {field}: ") and words in line, line


@pytest.mark.parametrize("argv, words", [
    (["--address", "x:1"], "the local executor takes none"),
    (["--executor", "ray", "--address", "127.0.0.1:1"], "nothing answers at 127.0.0.1:1"),
])
def test_a_cluster_address_that_cannot_work_is_one_line(tmp_path, capsys, argv, words):
    if "ray" in argv:
        pytest.importorskip("ray")
    path = write(tmp_path, SMALL)
    line = one_line(capsys, ["run", str(path), "--out", str(tmp_path / "o"), *argv])
    assert line.startswith("command line: --address: ") and words in line


# 10. Worker counts and resources ---------------------------------------------------------
@pytest.mark.parametrize("workers", ["-1", "0"])
def test_a_bad_worker_count_is_one_line(tmp_path, capsys, workers):
    line = one_line(capsys, ["run", str(write(tmp_path, SMALL)), "--workers", workers,
                             "--out", str(tmp_path / "o")])
    assert "--workers" in line


@pytest.mark.parametrize("change, field", [
    ({"duration_s": 1e6}, "duration_s"),
    ({"timestep_s": 1e-9}, "duration_s"),  # what fits in memory, said up front
])
def test_recordings_that_cannot_fit_are_refused_up_front(tmp_path, capsys, change, field):
    line = one_line(capsys, ["validate", str(write(tmp_path, {**SMALL, **change}))])
    assert f": {field}: " in line
