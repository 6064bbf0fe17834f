"""Learners, the trial cost, the parameter store, and resumable learning runs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fallbench.config.learning import CostSpec, LearningSpec
from fallbench.core.executor import Executor
from fallbench.core.plugins import PluginManager
from fallbench.core.store import ParameterStore
from fallbench.learn.cost import trial_cost
from fallbench.metrics.impacts import LinkImpact

SIX = ("step_x_m", "step_y_m", "left_shoulder_pitch_deg", "left_shoulder_roll_deg",
       "right_shoulder_pitch_deg", "right_shoulder_roll_deg")

MANAGER = PluginManager()
ROBOT = MANAGER.robot("fullsize")()
ROOT = Path(__file__).resolve().parents[1]


class InlineExecutor(Executor):
    """Runs each task at once, in this process."""

    def __init__(self):
        super().__init__(1)
        self.done, self.waited = [], 0

    def submit(self, fn, arg):
        self.done.append(fn(arg))
        return len(self.done) - 1

    def wait(self):
        self.waited += 1
        return self.waited - 1, True, self.done[self.waited - 1]

    def pending(self):
        return len(self.done) - self.waited


def impact(link: str, peak_N: float) -> LinkImpact:
    return LinkImpact(link, 2 * peak_N, peak_N, 1.0, 1.0, 1.0, 1.0)


# The cost ------------------------------------------------------------------------------
def test_cost_adds_foot_hand_other_links_and_the_penalty():
    spec = CostSpec(alpha=1.0, beta=2.0, other_weight=1.0, penalty_N=1000.0,
                    com_threshold_m=0.35)
    per_link = [impact("r_foot", 1500.0), impact("l_hand", 3000.0), impact("r_hand", 2000.0)]
    row = {"status": "ok", "final_com_height_m": 0.40}
    cost, parts = trial_cost(row, per_link, ROBOT, spec, 0.7)
    assert cost == pytest.approx(1500.0 + 2 * 3000.0)
    # Landing on the forearm and ending low is not a tripod: it costs what it hits + Gamma.
    per_link.append(impact("l_forearm", 5000.0))
    cost, parts = trial_cost({"status": "ok", "final_com_height_m": 0.2}, per_link, ROBOT, spec,
                              0.7)
    assert parts["other_links"] == "l_forearm" and parts["penalty_N"] == 1000.0
    assert cost == pytest.approx(1500.0 + 6000.0 + 5000.0 + 1000.0)
    raw = trial_cost(row, per_link[:1], ROBOT, spec.model_copy(update={"peak": "raw"}),
                     0.7)[0]
    assert raw == pytest.approx(3000.0)
    assert trial_cost({"status": "diverged"}, [], ROBOT, spec, 0.7)[0] == spec.diverged_cost_N


def test_body_contact_penalty_adds_gamma_for_a_head_landing_above_the_threshold():
    spec = CostSpec(penalty_N=500.0, com_threshold_m=0.13)
    per_link = [impact("r_foot", 200.0), impact("l_hand", 150.0), impact("head", 40.0)]
    row = {"status": "ok", "final_com_height_m": 0.15}  # high enough, but the head hit
    assert trial_cost(row, per_link, ROBOT, spec, 0.7)[1]["penalty_N"] == 0.0  # off by default
    on = spec.model_copy(update={"body_contact_penalty": True})
    cost, parts = trial_cost(row, per_link, ROBOT, on, 0.27)
    assert parts["penalty_N"] == 500.0 and cost == pytest.approx(200 + 150 + 40 + 500)
    knee = [impact("r_foot", 200.0), impact("l_knee", 90.0)]  # not trunk, pelvis, head
    assert trial_cost(row, knee, ROBOT, on, 0.27)[1]["penalty_N"] == 0.0


# Learners ------------------------------------------------------------------------------
def quadratic(x):
    return float(1.0 + np.sum((np.asarray(x) - 1.5) ** 2))


def test_pg_update_is_algorithm_1_as_written():
    pg = MANAGER.learner("pg")(np.zeros(3), {"sigma": 0.5, "eta": 0.1, "max_step": 100.0},
                               seed=3)
    pg.prime(2.0)  # g(w) = 2 (normalised to 1)
    x1 = pg.ask()
    z1 = x1.copy()
    pg.tell(x1, 3.0)  # g = 1.5
    e1 = z1 / 0.25
    assert np.allclose(pg.w, -0.1 * (1.5 - 1.0) * e1)
    w1 = pg.w.copy()
    x2 = pg.ask()
    z2 = x2 - w1
    pg.tell(x2, 1.0)  # g = 0.5, g(w) = the previous trial's 1.5
    e2 = e1 + z2 / 0.25  # the eligibility accumulates over trials
    assert np.allclose(pg.w, w1 - 0.1 * (0.5 - 1.5) * e2)


@pytest.mark.parametrize("name, params", [
    ("pg", {"eligibility": "per_trial", "sigma": 0.3, "eta": 0.05}),
    ("cma", {}),
])
def test_learners_reduce_a_quadratic_cost(name, params):
    learner = MANAGER.learner(name)(np.zeros(4), params, seed=0)
    learner.prime(quadratic(np.zeros(4)))
    for _ in range(80):
        x = learner.ask()
        learner.tell(x, quadratic(x))
    _, best = learner.best()
    assert best < 0.5 * quadratic(np.zeros(4))


def learner_alone(name: str, seed: int, trials: int) -> np.ndarray:
    """The points a fresh learner asks for on the quadratic cost, trial after trial."""
    learner = MANAGER.learner(name)(np.zeros(6), None, seed=seed)
    learner.prime(10.0)
    xs = []
    for _ in range(trials):
        x = learner.ask()
        learner.tell(x, quadratic(x))
        xs.append(x)
    return np.array(xs)


def test_learners_are_deterministic_for_a_seed():
    for name in ("pg", "cma"):
        runs = [learner_alone(name, 7, 12) for _ in range(2)]
        assert np.array_equal(runs[0], runs[1])


def test_learners_side_by_side_equal_learners_alone():
    """One process runs one learner per push, interleaved: each must not depend on the
    others (cma uses numpy's global random state)."""
    for name in ("pg", "cma"):
        a, b = (MANAGER.learner(name)(np.zeros(6), None, seed=s) for s in (1, 2))
        for learner in (a, b):
            learner.prime(10.0)
        xs = {1: [], 2: []}
        for _ in range(20):
            for seed, learner in ((1, a), (2, b)):
                np.random.rand()  # someone else using the global state in between
                x = learner.ask()
                learner.tell(x, quadratic(x))
                xs[seed].append(x)
        assert np.array_equal(np.array(xs[1]), learner_alone(name, 1, 20))
        assert np.array_equal(np.array(xs[2]), learner_alone(name, 2, 20))


# The store -----------------------------------------------------------------------------
def params(step_x, step_y, angle):
    return dict(zip(SIX, [step_x, step_y, angle, 20.0, angle, 20.0]))


def tripod_store() -> ParameterStore:
    contract = MANAGER.controller("tripod").learnable
    return ParameterStore("tripod", "fullsize", "mujoco", key_fields=list(contract.key),
                          params=list(contract.names), offsets=contract.offsets)


def test_store_lookup_exact_between_and_far(tmp_path):
    pytest.importorskip("placo")
    store = tripod_store()
    store.add("a", (0.10, 0.0), params(0.05, -0.10, 0.0))
    store.add("b", (0.20, 0.0), params(0.12, -0.12, 10.0))
    path = tmp_path / "store.json"
    store.save(path)
    store = ParameterStore.load(path)
    exact = store.lookup((0.20, 0.0))
    assert exact.params == pytest.approx(params(0.12, -0.12, 10.0))
    mid = store.lookup((0.15, 0.0))  # halfway: an equal blend, steps as offsets from GFPE
    assert [w for _, w in mid.used] == pytest.approx([0.5, 0.5])
    assert mid.params["left_shoulder_pitch_deg"] == pytest.approx(5.0)
    assert mid.params["step_x_m"] == pytest.approx(0.15 + 0.5 * (-0.05 - 0.08))
    assert mid.params["step_y_m"] == pytest.approx(-0.11)
    far = store.lookup((0.60, 0.0))  # nothing within radius: the nearest entry alone
    assert len(far.used) == 1 and far.used[0][0] == 1


def test_tripod_looks_up_a_push_between_two_trained_ones(tmp_path):
    """On an engine: the GFPE of a 280 N push lies between those of 260 and 300 N."""
    pytest.importorskip("mujoco")
    pytest.importorskip("placo")
    from fallbench.config.scenario import ControllerSpec, EpisodeSpec, Scenario
    from fallbench.run.runner import EpisodeRunner

    sc = Scenario.model_validate({
        "name": "t", "robot": "fullsize", "simulators": ["mujoco"], "controllers": ["tripod"],
        "timestep_s": 0.001, "settle_s": 0.3, "duration_s": 2.0,
        "push": {"duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]}})
    runner = EpisodeRunner(sc, MANAGER)

    def gfpe_of(push_N):
        spec = EpisodeSpec("mujoco", ControllerSpec(name="tripod", params={
            "parameters": "initial"}), push_N, 0.0, 0.001)
        info = json.loads(runner.run(spec).row["controller_info"])
        return info["gfpe_x_m"], info["gfpe_y_m"]

    store = tripod_store()
    g260, g300 = gfpe_of(260.0), gfpe_of(300.0)
    store.add("260N_0deg", g260, params(g260[0] - 0.08, -0.10, 0.0))
    store.add("300N_0deg", g300, params(g300[0] - 0.08, -0.10, 8.0))
    path = tmp_path / "store.json"
    store.save(path)
    spec = EpisodeSpec("mujoco", ControllerSpec(name="tripod", params={"store": str(path)}),
                       280.0, 0.0, 0.001)
    result = runner.run(spec)
    info = json.loads(result.row["controller_info"])
    assert result.row["params_source"] == ("store:store.json#260N_0deg,300N_0deg"
                                           "@mujoco/fullsize")
    assert sorted(i for i, _ in info["store_entries"]) == [0, 1]  # both neighbours blend
    assert g260[0] < info["gfpe_x_m"] < g300[0]
    assert 0.0 < info["params"]["left_shoulder_pitch_deg"] < 8.0
    assert info["step_x_m"] == pytest.approx(info["gfpe_x_m"] - 0.08, abs=1e-6)
    assert result.status == "ok"

    # Values given explicitly with the key they were learned at (learned_at_key, as the
    # robust check's untrained pushes run them): the step point moves with the GFPE.
    six = params(g260[0] - 0.08, -0.10, 4.0)
    spec = EpisodeSpec("mujoco", ControllerSpec(name="tripod", params={
        **six, "learned_at_key": list(g260)}), 280.0, 0.0, 0.001)
    info = json.loads(runner.run(spec).row["controller_info"])
    assert info["learned_at_key"] == pytest.approx(list(g260))
    assert info["params"]["step_x_m"] == pytest.approx(info["gfpe_x_m"] - 0.08, abs=1e-9)
    assert info["params"]["step_y_m"] == pytest.approx(
        -0.10 + info["gfpe_y_m"] - g260[1], abs=1e-9)
    assert info["params"]["left_shoulder_pitch_deg"] == 4.0


# Learning runs -------------------------------------------------------------------------
SMALL = """
name: learn_test
robot: fullsize
simulators: {simulators}
controllers: [tripod]
timestep_s: 0.002
settle_s: 0.2
duration_s: 1.6
push: {{body: trunk, duration_s: 0.1, magnitudes_N: {pushes}, angles_deg: [0]}}
learning: {{learner: {learner}, trials: {trials}{extra}}}
"""


def small(pushes="[280]", learner="cma", trials=8, simulators="[mujoco]", extra="") -> str:
    """A small learning scenario (MuJoCo, 0 deg, 2 ms steps); ``extra``: more learning
    settings, e.g. ``", warm_start: chain"``."""
    return SMALL.format(pushes=pushes, learner=learner, trials=trials,
                        simulators=simulators, extra=extra)


def learn(tmp_path: Path, name: str, *, pushes="[280]", learner="cma", trials=8, workers=1,
          background=False):
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(small(pushes, learner, trials))
    cmd = [sys.executable, "-m", "fallbench.cli", "learn", str(scenario), "--out",
           str(tmp_path / name), "--workers", str(workers), "--no-install"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    if background:
        return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                env=env, start_new_session=True)
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return tmp_path / name / f"learn_{learner}"


def trials_of(path: Path) -> list[dict]:
    lines = path.read_text().splitlines()
    return [json.loads(x) for x in lines[1:]]


@pytest.mark.skipif(sys.platform == "win32", reason="kill -9")
def test_learning_resumes_after_kill_9_with_no_trial_lost_or_repeated(tmp_path):
    pytest.importorskip("mujoco")
    reference = trials_of(learn(tmp_path, "ref") / "mujoco__280N_0deg.jsonl")
    assert [t["trial"] for t in reference] == list(range(9))
    proc = learn(tmp_path, "cut", background=True)
    checkpoint = tmp_path / "cut" / "learn_cma" / "mujoco__280N_0deg.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline:
        if checkpoint.is_file() and checkpoint.read_text().count("\n") >= 4:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    cut = trials_of(checkpoint)
    assert 3 <= len(cut) < 9, "the kill should land mid-run"
    resumed = trials_of(learn(tmp_path, "cut") / "mujoco__280N_0deg.jsonl")
    assert [t["trial"] for t in resumed] == list(range(9))  # none lost, none twice
    assert [t["u"] for t in resumed] == [t["u"] for t in reference]
    assert [t["cost"] for t in resumed] == [t["cost"] for t in reference]


def test_learning_result_does_not_depend_on_the_worker_count(tmp_path):
    pytest.importorskip("mujoco")
    one = learn(tmp_path, "one", pushes="[260, 300]", learner="pg", trials=4, workers=1)
    two = learn(tmp_path, "two", pushes="[260, 300]", learner="pg", trials=4, workers=2)
    a = json.loads((one / "tripod-fullsize-mujoco.json").read_text())
    b = json.loads((two / "tripod-fullsize-mujoco.json").read_text())
    assert a == b
    assert len(a["entries"]) == 2
    for entry in a["entries"]:
        prov = entry["provenance"]
        assert prov["learner"] == "pg" and prov["trials"] == 4
        assert prov["cost_after_N"] <= prov["cost_before_N"]
    assert (one / "learning.md").is_file()
    assert (one / "plots" / "learned_steps_mujoco.png").is_file()


# Bad input to `fallbench learn` -------------------------------------------------------
@pytest.mark.parametrize("argv, field", [
    (["--learner", "nope"], "learning.learner / --learner"),
    (["--set", "nope=1"], "learning.learner_params / --set.nope"),
    (["--set", "sigma"], "--set"),
    (["--trials", "0"], "trials"),
    (["--executor", "nope"], "--executor"),
    (["--merge", "--replace"], "--replace"),
    (["--replace", "--no-install"], "--replace"),
    # the shipped store holds 21 pushes, this run learns one: installing would drop 20
    ([], "robots/fullsize/stores/tripod-fullsize-mujoco.json: entries"),
])
def test_learn_bad_input_is_one_line(tmp_path, capsys, argv, field):
    from fallbench.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text(small(learner="pg", trials=2))
    code = main(["learn", str(scenario), "--out", str(tmp_path / "out"), *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert f": {field}" in err or f"{field}:" in err, err
    assert not list((tmp_path / "out").glob("learn_*/*.jsonl"))


def job_state(sc, spec: LearningSpec, path: Path):
    from fallbench.config.scenario import ControllerSpec, EpisodeSpec
    from fallbench.learn.jobs import Job, JobState
    from fallbench.run.cache import episode_config

    spec = spec.model_copy(update={"controller": "tripod", "scales": dict.fromkeys(SIX, 1.0)})
    ep = EpisodeSpec("mujoco", ControllerSpec(name="tripod", params={"parameters": "initial"}),
                     280.0, 0.0, sc.timesteps_s[0])
    return JobState(sc, spec, MANAGER.controller("tripod").learnable, Job("mujoco", 280.0, 0.0),
                    path, episode_config(sc, ep, MANAGER, ROBOT), MANAGER)


def test_a_checkpoint_from_other_settings_is_refused(tmp_path):
    from fallbench.config.scenario import Scenario
    from fallbench.errors import InputError

    pytest.importorskip("placo")
    sc = Scenario.model_validate(yaml_of(small(learner="pg", trials=2)))
    path = tmp_path / "ck.jsonl"
    job_state(sc, LearningSpec(learner="pg"), path).close()
    job_state(sc, LearningSpec(learner="pg"), path).close()  # the same settings: resumes
    with pytest.raises(InputError, match=r"other settings \(learning\)"):
        job_state(sc, LearningSpec(learner="cma"), path)
    longer = sc.model_copy(update={"settle_s": 0.3})
    with pytest.raises(InputError, match=r"other settings \(settle_s\)"):
        job_state(longer, LearningSpec(learner="pg"), path)
    data = sc.model_dump(mode="json")
    for change, what in (({"push": {**data["push"], "duration_s": 0.2}}, "push"),
                         ({"trigger": {"kind": "lean", "lean_deg": 10}}, "trigger"),
                         ({"engine": {"mujoco": {"friction": 0.7}}}, "engine"),
                         ({"timestep_s": 0.001}, "timestep_s")):
        other = Scenario.model_validate({**data, **change})
        with pytest.raises(InputError, match=rf"other settings \({what}\)"):
            job_state(other, LearningSpec(learner="pg"), path)


def yaml_of(text: str) -> dict:
    import yaml

    return yaml.safe_load(text)


# Reports --------------------------------------------------------------------------------
def test_table1_ratios_paper_columns_and_tripod_check(tmp_path):
    import csv

    from fallbench.cli import main

    pytest.importorskip("placo")
    learned = "store:tripod-fullsize-mujoco.json#280N_0deg@mujoco/fullsize"

    def row(ctrl, peak, raw, order, com, ke, source="initial", landing="yes"):
        return {"episode_id": f"mujoco__{ctrl}__280N_0deg", "simulator": "mujoco",
                "robot": "fullsize", "controller": ctrl, "controller_name": "tripod",
                "push_N": "280", "angle_deg": "0", "status": "ok", "timestep_s": "0.001",
                "peak_force_10ms_N": peak, "peak_force_N": raw, "contact_order": order,
                "final_com_height_m": com, "initial_com_height_m": 0.7,
                "max_kinetic_energy_J": ke, "params_source": source,
                "landing_as_intended": landing}

    rows = [row("none", 12000, 40000, "l_thigh;torso", 0.1, 270, landing="unchecked"),
            row("tripod_initial", 4000, 9000, "r_foot;l_hand;r_hand", 0.38, 140),
            row("tripod", 3000, 8000, "r_foot;l_hand;r_hand;torso", 0.30, 120, learned, "no")]
    rows[0]["controller_name"] = "none"
    with (tmp_path / "summary.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    scenario = {"name": "t", "robot": "fullsize", "simulators": ["mujoco"],
                "controllers": ["none", "tripod"], "timestep_s": 0.001, "settle_s": 0.5,
                "duration_s": 3.0, "report": {"compare_with_paper": True},
                "push": {"duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]}}
    (tmp_path / "run.json").write_text(json.dumps({"scenario": scenario}))
    assert main(["compare", str(tmp_path)]) == 0
    with (tmp_path / "table1_mujoco.csv").open() as f:
        (rec,) = list(csv.DictReader(f))
    assert float(rec["learned_10ms_ratio"]) == pytest.approx(0.25)
    assert float(rec["initial_10ms_ratio"]) == pytest.approx(1 / 3, rel=1e-4)
    assert float(rec["paper_none_N"]) == 11900 and float(rec["paper_learned_N"]) == 3900
    assert rec["learned_is_tripod"] == "False"  # trunk contact and a low CoM
    md = (tmp_path / "table1_mujoco.md").read_text()
    assert "real tripods: 0 of 1" in md and "learned/none 0.44" in md
    assert "Time step 0.001 s" in md


def test_a_time_step_study_gets_one_table1_per_time_step(tmp_path):
    """Each time step's Table I compares the episodes of that step only, and says which."""
    import csv

    from fallbench.cli import main

    pytest.importorskip("placo")
    learned = "store:tripod-fullsize-mujoco.json#280N_0deg@mujoco/fullsize"

    def row(ctrl, dt, peak, source):
        return {"episode_id": f"mujoco__{ctrl}__280N_0deg__{dt}", "simulator": "mujoco",
                "robot": "fullsize", "controller": ctrl, "controller_name": ctrl.split("_")[0],
                "push_N": "280", "angle_deg": "0", "status": "ok", "timestep_s": dt,
                "peak_force_10ms_N": peak, "peak_force_N": 2 * peak,
                "contact_order": "r_foot;l_hand;r_hand", "final_com_height_m": 0.4,
                "initial_com_height_m": 0.7, "max_kinetic_energy_J": 100,
                "params_source": source, "landing_as_intended": "yes"}

    rows = [row("none", "0.001", 12000, "initial"), row("tripod", "0.001", 3000, learned),
            row("none", "0.0005", 10000, "initial"), row("tripod", "0.0005", 4000, learned)]
    with (tmp_path / "summary.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    scenario = {"name": "t", "robot": "fullsize", "simulators": ["mujoco"],
                "controllers": ["none", "tripod"], "timestep_s": [0.001, 0.0005],
                "settle_s": 0.5, "duration_s": 3.0,
                "push": {"duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]}}
    (tmp_path / "run.json").write_text(json.dumps({"scenario": scenario}))
    assert main(["compare", str(tmp_path)]) == 0
    assert not (tmp_path / "table1_mujoco.csv").exists()
    for dt, ratio in (("0.001", 0.25), ("0.0005", 0.4)):
        with (tmp_path / f"table1_mujoco_{dt}s.csv").open() as f:
            (rec,) = list(csv.DictReader(f))
        assert float(rec["learned_10ms_ratio"]) == pytest.approx(ratio)
        assert f"Time step {dt} s" in (tmp_path / f"table1_mujoco_{dt}s.md").read_text()


# Stopping rule and warm start ---------------------------------------------------------
WARM = """
name: warm_test
robot: fullsize
simulators: [mujoco, dart]
controllers: [tripod]
timestep_s: 0.002
settle_s: 0.2
duration_s: 1.6
push: {{body: trunk, duration_s: 0.1, magnitudes_N: [260, 320], angles_deg: [0]}}
learning:
  learner: cma
  trials: {trials}
  warm_start: first_simulator
  stop: {{patience_trials: 3, min_improvement: 0.02}}
"""


def warm_learn(tmp_path: Path, name: str, workers: int, trials: int = 10):
    from fallbench.cli import main

    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(WARM.format(trials=trials))
    out = tmp_path / name
    assert main(["learn", str(scenario), "--out", str(out), "--workers", str(workers),
                 "--no-install"]) == 0
    return out / "learn_cma"


def test_warm_start_and_stopping_rule(tmp_path):
    """DART's pushes start from MuJoCo's best (trial 1, the step moved with DART's own
    GFPE); a push stops when 3 trials bring less than 2 %; the stores do not depend on
    the worker count, and a rerun resumes without a trial more."""
    pytest.importorskip("mujoco")
    pytest.importorskip("dartpy")
    one = warm_learn(tmp_path, "one", workers=1)
    for push in ("260N_0deg", "320N_0deg"):
        mj = trials_of(one / f"mujoco__{push}.jsonl")
        dart = trials_of(one / f"dart__{push}.jsonl")
        best = min(mj, key=lambda t: (t["cost"], t["trial"]))
        key_mj, key_dart = mj[0]["info"]["key"], dart[0]["info"]["key"]
        warm = dart[1]["params"]
        assert dart[1]["u"] == [0.0] * 6
        assert warm["step_x_m"] == pytest.approx(
            best["params"]["step_x_m"] - key_mj[0] + key_dart[0], abs=1e-12)
        assert warm["left_shoulder_pitch_deg"] == best["params"]["left_shoulder_pitch_deg"]
        for trials in (mj, dart):  # the rule, checked on the recorded costs
            costs = [t["cost"] for t in trials]
            if len(costs) - 1 < 10:  # stopped early
                before, now = min(costs[:-3]), min(costs)
                assert before - now < 0.02 * abs(before)
    md = (one / "learning.md").read_text()
    assert "warm: mujoco__260N_0deg" in md and "over its last 3 trials" in md
    two = warm_learn(tmp_path, "two", workers=2)
    for engine in ("mujoco", "dart"):
        name = f"tripod-fullsize-{engine}.json"
        assert json.loads((one / name).read_text()) == json.loads((two / name).read_text())
    before = {p.name: p.read_text() for p in one.glob("*.jsonl")}
    warm_learn(tmp_path, "one", workers=2)  # a rerun: every push is done, nothing runs
    assert {p.name: p.read_text() for p in one.glob("*.jsonl")} == before




def learn_on_one_and_two_workers(scenario: Path) -> tuple[Path, Path]:
    """``fallbench learn`` of ``scenario`` on 1 and on 2 workers: their learn folders."""
    from fallbench.cli import main

    outs = []
    for workers in (1, 2):
        out = scenario.parent / f"w{workers}"
        assert main(["learn", str(scenario), "--out", str(out), "--workers", str(workers),
                     "--no-install"]) == 0
        outs.append(out / "learn_cma")
    return outs[0], outs[1]


def assert_rerun_runs_nothing(scenario: Path, folder: Path) -> None:
    """Learning ``scenario`` again into ``folder`` (every push done) changes no checkpoint."""
    from fallbench.cli import main

    before = {p.name: p.read_text() for p in folder.glob("*.jsonl")}
    assert main(["learn", str(scenario), "--out", str(folder.parent), "--no-install"]) == 0
    assert {p.name: p.read_text() for p in folder.glob("*.jsonl")} == before


def test_the_chain_warm_start_goes_outward_from_the_middle_magnitude(tmp_path):
    """warm_start: chain: 260 N (the middle) starts cold, 240 and 300 N from its best,
    320 N from 300 N's (trial 1, the step moved with the GFPE); the cold one runs its own
    budget and learner settings (learning.cold); the same stores on 1 and 2 workers, and
    a rerun runs nothing."""
    pytest.importorskip("mujoco")

    scenario = tmp_path / "chain.yaml"
    scenario.write_text(small("[240, 260, 300, 320]", trials=3, extra=(
        ", warm_start: chain, cold: {trials: 5, learner_params: {popsize: 5}}")))
    one, two = learn_on_one_and_two_workers(scenario)
    trials = {m: trials_of(one / f"mujoco__{m}N_0deg.jsonl") for m in (240, 260, 300, 320)}
    for push, source in ((240, 260), (300, 260), (320, 300)):
        best = min(trials[source], key=lambda t: (t["cost"], t["trial"]))
        shift = trials[push][0]["info"]["key"][0] - trials[source][0]["info"]["key"][0]
        assert trials[push][1]["u"] == [0.0] * 6
        assert trials[push][1]["params"]["step_x_m"] == pytest.approx(
            best["params"]["step_x_m"] + shift, abs=1e-12)
    assert trials[260][1]["u"] != [0.0] * 6  # the middle one learns from its initial values
    assert {m: len(t) for m, t in trials.items()} == {240: 4, 260: 6, 300: 4, 320: 4}
    md = (one / "learning.md").read_text()
    assert "warm: mujoco__300N_0deg" in md and "just inside it" in md
    assert "A push that starts cold runs 5 trials" in md
    headers = {m: json.loads((one / f"mujoco__{m}N_0deg.jsonl").read_text().splitlines()[0])
               for m in (240, 260)}
    assert headers[260]["header"]["learning"]["learner_params"] == {"popsize": 5}
    assert headers[240]["header"]["learning"]["learner_params"] == {}
    name = "tripod-fullsize-mujoco.json"
    assert json.loads((one / name).read_text()) == json.loads((two / name).read_text())
    assert_rerun_runs_nothing(scenario, one)


def test_the_chain_over_engines_tries_the_other_engines_values_first(tmp_path):
    """warm_start: chain_engines: DART's 320 N push runs DART's 300 N best values
    (trial 1), then MuJoCo's (trial 2, the step moved with the GFPE), and searches around
    the cheaper; the same stores on 1 and 2 workers, and a rerun runs nothing."""
    pytest.importorskip("mujoco")
    pytest.importorskip("dartpy")

    scenario = tmp_path / "chain.yaml"
    scenario.write_text(small("[240, 300, 320]", trials=4, simulators="[mujoco, dart]",
                              extra=", warm_start: chain_engines"))
    one, two = learn_on_one_and_two_workers(scenario)
    dart = trials_of(one / "dart__320N_0deg.jsonl")
    for k, engine in ((1, "dart"), (2, "mujoco")):
        source = trials_of(one / f"{engine}__300N_0deg.jsonl")
        best = min(source, key=lambda t: (t["cost"], t["trial"]))
        shift = dart[0]["info"]["key"][0] - source[0]["info"]["key"][0]
        assert dart[k]["u"] == [0.0] * 6
        assert dart[k]["params"]["step_x_m"] == pytest.approx(
            best["params"]["step_x_m"] + shift, abs=1e-12)
        assert dart[k]["params"]["right_shoulder_roll_deg"] == pytest.approx(
            best["params"]["right_shoulder_roll_deg"])
    assert len(dart) == 5 and dart[3]["u"] != [0.0] * 6
    md = (one / "learning.md").read_text()
    assert "warm: dart__300N_0deg, mujoco__300N_0deg" in md
    for engine in ("mujoco", "dart"):
        name = f"tripod-fullsize-{engine}.json"
        assert json.loads((one / name).read_text()) == json.loads((two / name).read_text())
    assert_rerun_runs_nothing(scenario, one)


def test_the_chain_over_the_grid_starts_one_push_cold_per_engine():
    """warm_start: chain_grid: per engine only the middle push starts cold; the middle
    magnitude's other angles chain from it along the angle, each other magnitude from
    the one inside it, also running that magnitude's next angle either side (its own
    engine) after the other engines' values; every source learns first."""
    from fallbench.learn.jobs import Job, further_sources, sources_first, warm_sources

    jobs = [Job(e, m, a) for e in ("mujoco", "dart") for m in (240.0, 300.0, 320.0)
            for a in (0.0, 20.0, 30.0)]
    sources = warm_sources(jobs, "chain_grid", "mujoco")
    extra = further_sources(jobs, sources, "chain_grid")
    assert [j.key for j in jobs if j.key not in sources] == [
        "mujoco__300N_20deg", "dart__300N_20deg"]
    assert sources["mujoco__300N_0deg"].key == "mujoco__300N_20deg"
    assert [j.key for j in extra["mujoco__300N_30deg"]] == ["dart__300N_20deg"]
    assert sources["mujoco__320N_20deg"].key == "mujoco__300N_20deg"
    assert [j.key for j in extra["mujoco__320N_20deg"]] == [
        "dart__300N_20deg", "mujoco__300N_0deg", "mujoco__300N_30deg"]
    assert [j.key for j in extra["dart__240N_0deg"]] == ["mujoco__300N_0deg", "dart__300N_20deg"]
    assert [j.key for j in further_sources(jobs, sources, "chain_engines")[
        "dart__240N_0deg"]] == ["mujoco__300N_0deg"]
    order = [j.key for j in sources_first(jobs[::-1], sources, extra)]
    for key, before in extra.items():
        assert all(order.index(j.key) < order.index(key) for j in [sources[key], *before])
    # warm_start: grid: the same chain, each push starting from its own engine's only.
    assert warm_sources(jobs, "grid", "mujoco") == sources
    assert further_sources(jobs, sources, "grid") == {}
    # grid_engines: and the other engines' values of that push, not its angle neighbours'.
    assert warm_sources(jobs, "grid_engines", "mujoco") == sources
    assert [j.key for j in further_sources(jobs, sources, "grid_engines")[
        "mujoco__320N_20deg"]] == ["dart__300N_20deg"]


def test_mirror_images_share_the_better_values():
    """learning.mirror: a push and its mirror image (90 and 270 deg) keep the values of
    the one that learned the lower cost; a push without a mirror keeps its own; the
    store says where a value came from."""
    from fallbench.cli import load_robot
    from fallbench.learn.jobs import Job, JobResult, store_from_results

    robot = load_robot("nao")
    spec = LearningSpec(controller="directional", learner="cma", mirror=True,
                        controller_params={"learn_landing": "side"})

    def result(angle, cost, value):
        params = {k: value for k in ("side_hip_flexion_rad", "side_knee_rad",
                                     "side_arm_abduction_rad", "side_elbow_flexion_rad")}
        trials = [{"trial": 0, "cost": 1000.0, "params": params, "info": {"key": [0.1, 0.0]}},
                  {"trial": 1, "cost": cost, "params": params, "info": {}}]
        return JobResult(Job("mujoco", 40.0, angle), trials)

    results = [result(90.0, 500.0, 0.2), result(270.0, 300.0, 0.7), result(60.0, 400.0, 0.5)]
    entries = {e["id"]: e for e in store_from_results(robot, "mujoco", spec, results).entries}
    assert entries["40N_90deg"]["params"]["side_knee_rad"] == 0.7
    assert entries["40N_90deg"]["provenance"]["mirrored_from"] == "40N_270deg"
    assert entries["40N_90deg"]["provenance"]["own_cost_after_N"] == 500.0
    assert entries["40N_270deg"]["params"]["side_knee_rad"] == 0.7
    assert "mirrored_from" not in entries["40N_270deg"]["provenance"]
    assert entries["40N_60deg"]["params"]["side_knee_rad"] == 0.5
    spec = spec.model_copy(update={"mirror": False})
    entries = {e["id"]: e for e in store_from_results(robot, "mujoco", spec, results).entries}
    assert entries["40N_90deg"]["params"]["side_knee_rad"] == 0.2


@pytest.mark.parametrize("field", ["mirror", "mirror_check"])
def test_mirror_is_refused_for_offsets(tmp_path, capsys, field):
    """The tripod's step point is an offset from the push's key: no mirror image."""
    from fallbench.cli import main

    path = tmp_path / "m.yaml"
    path.write_text(
        "name: m\nrobot: fullsize\nsimulators: [mujoco]\ncontrollers: [tripod]\n"
        "timestep_s: 0.001\nsettle_s: 0.5\nduration_s: 1.0\n"
        "push: {magnitudes_N: [280], angles_deg: [0], duration_s: 0.1}\n"
        f"learning: {{controller: tripod, learner: cma, {field}: true}}\n")
    assert main(["validate", str(path)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert f"learning.{field}:" in err and "step_x_m, step_y_m are offsets" in err, err
    assert f"set {field}: false" in err, err


def test_neighbours_and_the_neighbour_check(monkeypatch):
    """learning.neighbour_check: every learned push tries the best values of the pushes
    next to it (magnitude either side at its angle, angle either side at its magnitude,
    its own engine); one that costs less becomes its best and the store says so."""
    import fallbench.learn.tasks as tasks
    from fallbench.cli import load_robot
    from fallbench.learn.jobs import (
        Job,
        JobResult,
        neighbours,
        run_checks,
        store_from_results,
    )

    jobs = [Job(e, m, a) for e in ("mujoco", "dart") for m in (35, 42, 49) for a in (150, 180)]
    assert [j.key for j in neighbours(Job("mujoco", 42, 180), jobs)] == [
        "mujoco__35N_180deg", "mujoco__49N_180deg", "mujoco__42N_150deg"]
    assert [j.key for j in neighbours(Job("dart", 35, 150), jobs)] == [
        "dart__42N_150deg", "dart__35N_180deg"]
    # The corners around a push (robust_check along: diagonal), where trained.
    assert [j.key for j in neighbours(Job("mujoco", 42, 180), jobs, ("diagonal",))] == [
        "mujoco__35N_150deg", "mujoco__49N_150deg"]
    three = jobs + [Job("mujoco", m, 210) for m in (35, 49)]
    assert [j.key for j in neighbours(Job("mujoco", 42, 180), three, ("diagonal",))] == [
        "mujoco__35N_150deg", "mujoco__35N_210deg", "mujoco__49N_150deg",
        "mujoco__49N_210deg"]

    # A stub trial: the cost is how far the knee value is from 0.5 (in N, say).
    monkeypatch.setattr(tasks, "run_trial", lambda args: {
        "cost": 1000.0 * abs(args[3]["side_knee_rad"] - 0.5), "parts": {}, "info": {},
        "metrics": {}})
    names = ("side_hip_flexion_rad", "side_knee_rad", "side_arm_abduction_rad",
             "side_elbow_flexion_rad")

    def result(push, knee, cost):
        params = dict.fromkeys(names, knee)
        return JobResult(Job("mujoco", push, 180.0), [
            {"trial": 0, "cost": 900.0, "params": params, "info": {"key": [0.0, 0.0]}},
            {"trial": 1, "cost": cost, "params": params, "info": {}}])

    class State:
        from fallbench_controllers.directional import SIDE as contract
        trial0_fixed: dict = {}

    results = [result(35.0, 0.5, 0.0), result(42.0, 2.0, 800.0), result(49.0, 0.7, 200.0)]
    spec = LearningSpec(controller="directional", learner="cma", neighbour_check=True,
                        controller_params={"learn_landing": "side"})
    states = {r.job.key: State() for r in results}
    checked = run_checks(None, spec, results, InlineExecutor(), states)
    middle = checked[1]
    assert [t.get("neighbour") for t in middle.trials[2:]] == [
        "mujoco__35N_180deg", "mujoco__49N_180deg"]
    assert middle.best["params"]["side_knee_rad"] == 0.5 and middle.best["cost"] == 0.0
    assert checked[0].best["trial"] == 1  # its own best stays: no neighbour is better
    entry = next(e for e in store_from_results(load_robot("nao"), "mujoco", spec, checked)
                 .entries if e["id"] == "42N_180deg")
    assert entry["provenance"]["from_neighbour"] == "mujoco__35N_180deg"


def test_the_robust_check_stores_values_that_hold_on_the_neighbouring_pushes(monkeypatch):
    """learning.robust_check: a push's cheapest values run on its neighbouring trained
    pushes; where one pays Gamma there, its next cheapest distinct values are tried, and
    the first that pays it on none is stored (the cheapest still stands in the trials,
    and the report's trials to within 5 % count to the stored cost)."""
    import fallbench.learn.tasks as tasks
    from fallbench.cli import load_robot
    from fallbench.learn.jobs import (
        Job,
        JobResult,
        neighbours,
        run_robust_check,
        store_from_results,
    )
    from fallbench.report.learning import _robust_lines, trials_to_within

    jobs = [Job("mujoco", m, a) for m in (35, 42, 49) for a in (150, 180)]
    assert [j.key for j in neighbours(Job("mujoco", 42, 180), jobs, ("angle",))] == [
        "mujoco__42N_150deg"]

    # A stub episode: each push wants the knee near its own value; 0.15 rad off, the
    # landing fails (Gamma).
    target = {35.0: 0.5, 42.0: 0.6, 49.0: 0.7}
    ran = []

    def episode(args):
        job, knee = args[2], args[3]["side_knee_rad"]
        ran.append(job.push_N)
        gamma = abs(knee - target[job.push_N]) > 0.15
        return {"cost": 1000.0 * abs(knee - target[job.push_N]) + 5000.0 * gamma,
                "parts": {"penalty_N": 5000.0 * gamma}, "info": {}, "metrics": {}}

    monkeypatch.setattr(tasks, "run_trial", episode)
    names = ("side_hip_flexion_rad", "side_knee_rad", "side_arm_abduction_rad",
             "side_elbow_flexion_rad")

    def result(push, *trials):  # trials: (knee, cost), trial 0 first
        return JobResult(Job("mujoco", push, 180.0), [
            {"trial": i, "cost": cost, "params": dict.fromkeys(names, knee),
             "info": {"key": [0.0, 0.0]} if i == 0 else {}}
            for i, (knee, cost) in enumerate(trials)])

    class State:
        from fallbench_controllers.directional import SIDE as contract
        names = contract.names
        trial0_fixed: dict = {}

    results = [result(35.0, (0.3, 900.0), (0.5, 5.0)),
               # its cheapest (0.95, twice) fails both neighbours; 0.6 holds on both
               result(42.0, (0.3, 900.0), (0.95, 10.0), (0.95, 15.0), (0.6, 40.0)),
               # nothing it tried holds on 42 N: the cheapest of the two tried stays
               result(49.0, (0.3, 900.0), (1.5, 1.0), (1.6, 2.0))]
    spec = LearningSpec(controller="directional", learner="cma", robust_check={"candidates": 2},
                        controller_params={"learn_landing": "side"})
    states = {r.job.key: State() for r in results}
    low, middle, high = run_robust_check(None, spec, results, InlineExecutor(), states)
    assert sorted(ran) == [35.0, 35.0, 42.0, 42.0, 42.0, 49.0, 49.0]
    assert low.best["trial"] == 1 and [c["trial"] for c in low.robust] == [1]
    assert middle.best["trial"] == 3 and middle.cheapest["trial"] == 1
    assert [c["trial"] for c in middle.robust] == [1, 3]  # (trial 2: the same values)
    assert middle.robust[0]["neighbours"]["mujoco__35N_180deg"]["gamma"]
    assert high.best["trial"] == 1 and [c["trial"] for c in high.robust] == [1, 2]
    assert trials_to_within([t["cost"] for t in middle.trials], final=middle.best["cost"]) == 1
    assert trials_to_within([t["cost"] for t in middle.trials]) == 1
    assert trials_to_within([900.0, 100.0, 10.0], final=100.0) == 1
    entry = next(e for e in store_from_results(load_robot("nao"), "mujoco", spec,
                                               [low, middle, high]).entries
                 if e["id"] == "42N_180deg")
    assert entry["params"]["side_knee_rad"] == 0.6
    assert entry["provenance"]["cheapest_cost_N"] == 10.0
    assert len(entry["provenance"]["robust_check"]) == 2
    (line,) = _robust_lines([low, middle, high])  # each push listed once, under what it did
    assert line == (
        "- mujoco, robust check: the cheapest values of 2 of 3 pushes paid Gamma on a "
        "neighbouring push; 1 stored other values that pay it on none (42 N 180 deg: "
        "trial 3, 40 N against 10 N); 0 stored the values that pay it on the fewest "
        "neighbours; 1 kept the cheapest, none of the others paying it on fewer (49 N 180 deg)")


def test_the_robust_check_also_runs_untrained_pushes_between(monkeypatch):
    """robust_check.between_pushes: each candidate also runs on untrained pushes drawn
    (seeded) between the push and halfway to its trained neighbours, its values given
    with the key they were learned at (the controller moves them with the episode's);
    a candidate that fails one of them is passed over like one that fails a neighbour."""
    import fallbench.learn.tasks as tasks
    from fallbench.learn.jobs import Job, JobResult, between_pushes, run_robust_check

    jobs = [Job("mujoco", m, a) for m in (240.0, 260.0, 280.0) for a in (0.0, 20.0, 30.0)]
    inner = between_pushes(Job("mujoco", 260.0, 20.0), jobs, 6, seed=3)
    assert len(inner) == 6 and len(set(inner)) == 6
    assert all(250 <= j.push_N <= 270 and 10 <= j.angle_deg <= 25 for j in inner)
    assert all((j.push_N, j.angle_deg) not in {(k.push_N, k.angle_deg) for k in jobs}
               for j in inner)
    assert inner == between_pushes(Job("mujoco", 260.0, 20.0), jobs, 6, seed=3)
    assert inner != between_pushes(Job("mujoco", 260.0, 20.0), jobs, 6, seed=4)
    edge = between_pushes(Job("mujoco", 240.0, 0.0), jobs, 4, seed=3)  # a grid corner
    assert all(240 <= j.push_N <= 250 and 0 <= j.angle_deg <= 10 for j in edge)
    assert between_pushes(Job("mujoco", 240.0, 0.0), [Job("mujoco", 240.0, 0.0)], 4, 3) == []
    tiny = [Job("mujoco", 240.0, 0.0), Job("mujoco", 240.2, 0.0)]  # room for 2 pushes
    assert len(between_pushes(tiny[0], tiny, 5, 3)) <= 2

    # A stub episode: the values hold between the pushes only where the knee is 0.6.
    ran = []

    def episode(args):
        job, values = args[2], args[3]
        ran.append((job.push_N, values.get("learned_at_key")))
        gamma = "learned_at_key" in values and values["side_knee_rad"] != 0.6
        return {"cost": 10.0, "parts": {"penalty_N": 5000.0 * gamma}, "info": {},
                "metrics": {}}

    monkeypatch.setattr(tasks, "run_trial", episode)

    class State:
        from fallbench_controllers.directional import SIDE as contract
        names = contract.names
        trial0_fixed: dict = {}

    job = Job("mujoco", 300.0, 0.0)
    res = JobResult(job, [
        {"trial": i, "cost": cost, "params": dict.fromkeys(State.names, knee),
         "info": {"key": [0.5, 0.1]} if i == 0 else {}}
        for i, (knee, cost) in enumerate([(0.3, 900.0), (0.9, 5.0), (0.6, 8.0)])])
    spec = LearningSpec(controller="directional", learner="cma",
                        controller_params={"learn_landing": "side"},
                        robust_check={"between_pushes": 2})

    class Scenario:
        seed = 0
    twin = JobResult(Job("mujoco", 340.0, 0.0), [dict(t) for t in res.trials])
    (checked, _) = run_robust_check(Scenario(), spec, [res, twin], InlineExecutor(),
                                    {r.job.key: State() for r in (res, twin)})
    assert checked.best["trial"] == 2 and [c["trial"] for c in checked.robust] == [1, 2]
    between = [k for k in checked.robust[0]["neighbours"] if k != "mujoco__340N_0deg"]
    assert len(between) == 2 and all(checked.robust[0]["neighbours"][k]["gamma"]
                                     for k in between)
    assert all(key == [0.5, 0.1] for push, key in ran if push not in (300.0, 340.0))

    # borrow: a push none of whose candidates holds tries its neighbour's stored values
    # (which hold), on itself too; they are appended to its trials and stored.
    spec = spec.model_copy(update={"robust_check": spec.robust_check.model_copy(
        update={"borrow": True})})
    donor = JobResult(Job("mujoco", 340.0, 0.0), [
        {"trial": i, "cost": cost, "params": dict.fromkeys(State.names, knee),
         "info": {"key": [0.5, 0.1]} if i == 0 else {}}
        for i, (knee, cost) in enumerate([(0.3, 900.0), (0.6, 5.0)])])
    needy = JobResult(job, [t for t in res.trials if t["trial"] != 2])  # no 0.6 of its own
    ran.clear()
    (checked, held) = run_robust_check(Scenario(), spec, [needy, donor], InlineExecutor(),
                                       {r.job.key: State() for r in (needy, donor)})
    assert held.best["trial"] == 1 and len(held.trials) == 2
    assert len(checked.trials) == 3 and checked.trials[2]["neighbour"] == "mujoco__340N_0deg"
    assert checked.best["trial"] == 2 and checked.best["params"]["side_knee_rad"] == 0.6
    assert checked.robust[-1]["from"] == "mujoco__340N_0deg"
    assert "mujoco__300N_0deg" in checked.robust[-1]["neighbours"]  # run on itself too
    # ... unless it costs the push more than borrow_max_cost_ratio times its cheapest
    # (10 N against 5 N here): the push keeps its own, the episode stays in its trials.
    spec = spec.model_copy(update={"robust_check": spec.robust_check.model_copy(
        update={"borrow_max_cost_ratio": 1.5})})
    (checked, _) = run_robust_check(Scenario(), spec, [needy, donor], InlineExecutor(),
                                    {r.job.key: State() for r in (needy, donor)})
    assert len(checked.trials) == 3 and checked.best["trial"] == 1
    assert all("from" not in c for c in checked.robust)


def test_the_mirror_check_tries_the_mirror_image_on_the_push_itself(monkeypatch):
    """learning.mirror_check: a push tries its mirror image's best values (angle ->
    -angle, same engine and magnitude) in a trial of its own and keeps them only if that
    trial costs less; 0 and 180 deg are their own mirror images and try nothing."""
    import fallbench.learn.tasks as tasks
    from fallbench.learn.jobs import Job, JobResult, candidates, run_checks

    jobs = [Job(e, 40.0, a) for e in ("mujoco", "dart") for a in (0, 60, 90, 270, 300)]
    spec = LearningSpec(controller="directional", learner="cma", mirror_check=True,
                        controller_params={"learn_landing": "side"})
    assert [j.key for j in candidates(Job("mujoco", 40.0, 90), jobs, spec)] == [
        "mujoco__40N_270deg"]
    assert candidates(Job("mujoco", 40.0, 0), jobs, spec) == []
    both = spec.model_copy(update={"neighbour_check": True})
    assert [j.key for j in candidates(Job("dart", 40.0, 60), jobs, both)] == [
        "dart__40N_0deg", "dart__40N_90deg", "dart__40N_300deg"]

    # A stub trial on a robot that is not symmetric: the cost is how far the knee is from
    # 0.5 at 90 deg and from 0.9 at 270 deg, so the mirror's values help only one way.
    target = {90.0: 0.5, 270.0: 0.9}
    monkeypatch.setattr(tasks, "run_trial", lambda args: {
        "cost": 1000.0 * abs(args[3]["side_knee_rad"] - target[args[2].angle_deg]),
        "parts": {}, "info": {}, "metrics": {}})
    names = ("side_hip_flexion_rad", "side_knee_rad", "side_arm_abduction_rad",
             "side_elbow_flexion_rad")

    def result(angle, knee):
        params = dict.fromkeys(names, knee)
        cost = 1000.0 * abs(knee - target[angle])
        return JobResult(Job("mujoco", 40.0, angle), [
            {"trial": 0, "cost": 900.0, "params": params, "info": {"key": [0.0, 0.0]}},
            {"trial": 1, "cost": cost, "params": params, "info": {}}])

    class State:
        from fallbench_controllers.directional import SIDE as contract
        trial0_fixed: dict = {}

    results = [result(90.0, 0.1), result(270.0, 0.7)]
    states = {r.job.key: State() for r in results}
    left, right = run_checks(None, spec, results, InlineExecutor(), states)
    assert [t.get("neighbour") for t in left.trials] == [None, None, "mujoco__40N_270deg"]
    assert left.best["params"]["side_knee_rad"] == 0.7  # 0.2 off instead of 0.4
    assert left.best["cost"] == pytest.approx(200.0)
    # 0.1 is 0.8 off at 270 deg (a symmetric robot would have said 0.4): its own stays
    assert right.trials[-1]["cost"] == pytest.approx(800.0)
    assert right.best["trial"] == 1 and right.best["params"]["side_knee_rad"] == 0.7


def test_the_engine_check_tries_the_same_push_learned_on_the_other_engines(monkeypatch):
    """learning.engine_check: each push tries the best values the other engines of the
    run found for the same push (the tripod's step point moved with this engine's GFPE
    key) and keeps them only if they cost less here."""
    import fallbench.learn.tasks as tasks
    from fallbench.learn.jobs import Job, JobResult, candidates, run_checks
    from fallbench_controllers.tripod import SIX

    jobs = [Job(e, m, a) for e in ("mujoco", "pybullet", "dart") for m in (240, 300)
            for a in (0, 30)]
    spec = LearningSpec(controller="tripod", learner="cma", engine_check=True)
    assert [j.key for j in candidates(Job("pybullet", 300, 30), jobs, spec)] == [
        "mujoco__300N_30deg", "dart__300N_30deg"]
    both = spec.model_copy(update={"neighbour_check": True})
    assert [j.key for j in candidates(Job("dart", 240, 0), jobs, both)] == [
        "dart__300N_0deg", "dart__240N_30deg", "mujoco__240N_0deg", "pybullet__240N_0deg"]

    # A stub trial: the cost is how far the step point lands from 0.4 m past the key on
    # MuJoCo and PyBullet, and from 0.3 m past it on DART.
    target = {"mujoco": 0.4, "pybullet": 0.4, "dart": 0.3}

    def cost(engine, key_x, step_x):
        return 1000.0 * abs(step_x - key_x - target[engine])

    monkeypatch.setattr(tasks, "run_trial", lambda args: {
        "cost": cost(args[2].engine, args[3]["key_x"], args[3]["step_x_m"]), "parts": {},
        "info": {}, "metrics": {}})

    def result(engine, key_x, step_x):
        params = {**dict.fromkeys(SIX.names, 0.1), "step_x_m": step_x}
        return JobResult(Job(engine, 300.0, 0.0), [
            {"trial": 0, "cost": 900.0, "params": params, "info": {"key": [key_x, 0.0]}},
            {"trial": 1, "cost": cost(engine, key_x, step_x), "params": params, "info": {}}])

    class State:
        contract = SIX

        def __init__(self, key_x):
            self.trial0_fixed = {"key_x": key_x}  # (handed to the stub trial)

    # MuJoCo found its 0.4 m; PyBullet's search stalled 0.2 m short; DART's is right.
    results = [result("mujoco", 0.50, 0.90), result("pybullet", 0.55, 0.75),
               result("dart", 0.60, 0.90)]
    states = {r.job.key: State(r.trials[0]["info"]["key"][0]) for r in results}
    mujoco, pybullet, dart = run_checks(None, spec, results, InlineExecutor(), states)
    assert [t.get("neighbour") for t in pybullet.trials[2:]] == [
        "dart__300N_0deg", "mujoco__300N_0deg"]
    # MuJoCo's step, 0.4 m past its key, moved to PyBullet's key: 0.95 m, cost 0
    assert pybullet.best["neighbour"] == "mujoco__300N_0deg"
    assert pybullet.best["params"]["step_x_m"] == pytest.approx(0.95)
    assert pybullet.best["cost"] == pytest.approx(0.0)
    assert dart.best["trial"] == 1  # the others' 0.4 m is worse on DART: its own stays
    assert mujoco.best["trial"] == 1


def test_the_engine_check_needs_two_engines(tmp_path, capsys):
    from fallbench.cli import main

    path = tmp_path / "e.yaml"
    path.write_text(
        "name: e\nrobot: fullsize\nsimulators: [mujoco]\ncontrollers: [tripod]\n"
        "timestep_s: 0.001\nsettle_s: 0.5\nduration_s: 1.0\n"
        "push: {magnitudes_N: [280], angles_deg: [0], duration_s: 0.1}\n"
        "learning: {controller: tripod, learner: cma, engine_check: true}\n")
    assert main(["validate", str(path)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "learning.engine_check:" in err and "mujoco alone" in err, err


def test_warm_sources():
    from fallbench.learn.jobs import Job, sources_first, warm_sources

    jobs = [Job(e, m, a) for e in ("mujoco", "dart") for m in (240, 300, 360) for a in (0, 30)]
    across = warm_sources(jobs, "first_simulator", "mujoco")
    assert across["dart__300N_30deg"].key == "mujoco__300N_30deg"
    assert not any(key.startswith("mujoco") for key in across)
    around = warm_sources(jobs, "neighbours", "mujoco")
    assert around["dart__240N_0deg"].key == "dart__300N_0deg"
    assert around["mujoco__360N_30deg"].key == "mujoco__300N_30deg"
    assert "mujoco__300N_0deg" not in around  # the seeds start cold
    chain = warm_sources(jobs, "chain", "mujoco")
    assert chain["dart__240N_0deg"].key == "dart__300N_0deg"
    assert "dart__300N_0deg" not in chain
    five = [Job("mujoco", m, 0) for m in (240, 260, 280, 300, 320)]
    chain = warm_sources(five, "chain", "mujoco")
    assert {k: v.push_N for k, v in chain.items()} == {
        "mujoco__240N_0deg": 260, "mujoco__260N_0deg": 280, "mujoco__300N_0deg": 280,
        "mujoco__320N_0deg": 300}
    order = [j.push_N for j in sources_first(five[::-1], chain)]
    assert order.index(280) == 0 and order.index(260) < order.index(240)
    assert order.index(300) < order.index(320)
    assert warm_sources(jobs, "none", "mujoco") == {}


def test_merge_replaces_the_entries_of_the_pushes_it_refines(tmp_path):
    from fallbench.cli import _merged

    installed = tripod_store()
    installed.add("240N_0deg", (0.10, 0.0), params(0.05, -0.10, 0.0))
    installed.add("280N_0deg", (0.20, 0.0), params(0.12, -0.12, 10.0))
    installed.add("slow:240N_0deg", (0.15, 0.0), params(0.08, -0.11, 5.0), scenario="slow")
    target = tmp_path / "store.json"
    installed.save(target)
    refined = tripod_store()
    refined.add("240N_0deg", (0.10, 0.0), params(0.06, -0.09, 2.0))
    merged = _merged(refined, target, "refine")
    ids = [e["id"] for e in merged.entries]
    # The refined push replaces its untagged entry; another push, and a push of the same
    # name at another key (another scenario's slow push), stay.
    assert sorted(ids) == ["280N_0deg", "refine:240N_0deg", "slow:240N_0deg"]
    assert merged.lookup((0.10, 0.0)).params["step_x_m"] == pytest.approx(0.06)


def test_merge_refuses_other_fixed_settings_but_not_a_setting_the_store_predates(tmp_path):
    from fallbench.cli import _merged
    from fallbench.errors import InputError

    installed = tripod_store()
    installed.controller_params = {"trunk_pitch_deg": 55.0}
    installed.add("240N_0deg", (0.10, 0.0), params(0.05, -0.10, 0.0))
    target = tmp_path / "store.json"
    installed.save(target)

    def refined(**fixed):
        store = tripod_store()
        store.controller_params = {"trunk_pitch_deg": 55.0, **fixed}
        store.add("280N_0deg", (0.20, 0.0), params(0.12, -0.12, 10.0))
        return store

    # A setting added after the installed store was learned, at its default: the same.
    merged = _merged(refined(swing_foot="right"), target, "r", {"swing_foot": "right"})
    assert len(merged.entries) == 2
    with pytest.raises(InputError, match=r"swing_foot: right -> left"):
        _merged(refined(swing_foot="left"), target, "r", {"swing_foot": "right"})
    with pytest.raises(InputError, match=r"trunk_pitch_deg: 55.0 -> 40.0"):
        _merged(refined(trunk_pitch_deg=40.0), target, "r")


def test_merge_refuses_entries_learned_under_other_conditions(tmp_path):
    """``learn --merge`` keeps one ``learned_with`` per store: other conditions than the
    installed entries' are refused; an installed store that records none makes the
    merged one record none."""
    from fallbench.cli import _merged
    from fallbench.errors import InputError

    def store(dt, push="240N_0deg", key=(0.10, 0.0)):
        s = tripod_store()
        s.learned_with = {"timestep_s": dt, "settle_s": 0.5, "engine_settings": {"friction": 1.0}}
        s.add(push, key, params(0.05, -0.10, 0.0))
        return s

    target = tmp_path / "store.json"
    store(0.001).save(target)
    assert _merged(store(0.001, "280N_0deg", (0.2, 0.0)), target, "r").learned_with[
        "timestep_s"] == 0.001
    with pytest.raises(InputError, match=r"learned_with: .*timestep_s: 0.001 -> 0.002"):
        _merged(store(0.002, "280N_0deg", (0.2, 0.0)), target, "r")
    assert _merged(store(0.002), target, "r").learned_with["timestep_s"] == 0.002  # replaces all
    old = tripod_store()
    old.add("240N_0deg", (0.10, 0.0), params(0.05, -0.10, 0.0))
    old.save(target)
    assert _merged(store(0.001, "280N_0deg", (0.2, 0.0)), target, "r").learned_with is None


def test_held_out_pushes_run_with_the_new_store_and_the_initial_values(tmp_path):
    """``learning.holdout``: after learning, each held-out push runs with the run's own
    store (looked up, not installed) and with the initial values, as learning trials;
    adding it to a finished run reruns no trial."""
    import csv

    pytest.importorskip("mujoco")
    from fallbench.cli import main

    plain = tmp_path / "plain.yaml"
    plain.write_text(small("[260, 300]", trials=3))
    held = tmp_path / "held.yaml"
    held.write_text(small("[260, 300]", trials=3, extra=(
        ", holdout: {magnitudes_N: [280], angles_deg: [0, 10]}, robust_check: {}")))
    out = tmp_path / "out"
    assert main(["learn", str(plain), "--out", str(out), "--no-install"]) == 0
    folder = out / "learn_cma"
    assert not (folder / "holdout.csv").exists()
    assert_rerun_runs_nothing(held, folder)
    rows = list(csv.DictReader((folder / "holdout.csv").open()))
    assert [(r["push_N"], r["angle_deg"]) for r in rows] == [("280.0", "0.0"), ("280.0", "10.0")]
    store = folder / "tripod-fullsize-mujoco.json"
    for r in rows:
        assert r["status"] == "ok"
        # looked up in the run's store: 280 N lies between the two trained pushes
        assert r["params_source"].startswith(f"store:{store.name}#")
        assert float(r["cost_initial_N"]) > 0 and float(r["cost_learned_N"]) > 0
        assert float(r["ratio"]) == pytest.approx(
            float(r["cost_learned_N"]) / float(r["cost_initial_N"]))
    assert "260N_0deg" in rows[0]["params_source"] and "300N_0deg" in rows[0]["params_source"]
    assert rows[0]["cost_learned_N"] != rows[0]["cost_initial_N"]
    text = (folder / "learning.md").read_text()
    assert "## Held-out pushes" in text and "- mujoco, held out: mean cost ratio" in text
    # (robust_check, added with it: each push's values also ran on the other push)
    assert "- mujoco, robust check: the cheapest values of" in text
    entries = json.loads(store.read_text())["entries"]
    assert all(len(e["provenance"]["robust_check"]) >= 1 for e in entries)


def test_a_store_records_its_conditions_and_a_run_under_others_says_so(tmp_path, capsys):
    """A learned store keeps the time step, settling time and resolved engine settings of
    its trials (``learned_with``); ``fallbench run`` with that store at another time step
    or engine setting warns once per store and condition and lists it in ``run.json``,
    and says nothing when the conditions are the learning's."""
    pytest.importorskip("mujoco")
    from fallbench.cli import main

    scenario = tmp_path / "learn.yaml"
    scenario.write_text(small(trials=2))
    assert main(["learn", str(scenario), "--out", str(tmp_path / "out"), "--no-install"]) == 0
    store = tmp_path / "out" / "learn_cma" / "tripod-fullsize-mujoco.json"
    learned_with = json.loads(store.read_text())["learned_with"]
    assert learned_with["timestep_s"] == 0.002 and learned_with["settle_s"] == 0.2
    assert learned_with["engine_settings"]["friction"] == 1.0
    assert ParameterStore.load(store).learned_with == learned_with

    def run(name: str, timestep: str, engine: str = "") -> tuple[str, dict]:
        path = tmp_path / f"{name}.yaml"
        path.write_text(f"""
name: {name}
robot: fullsize
simulators: [mujoco]
controllers: [{{name: tripod, params: {{store: {store}}}}}]
timestep_s: {timestep}
settle_s: 0.2
duration_s: 1.0
mcap: false
{engine}
push: {{body: trunk, duration_s: 0.1, magnitudes_N: [280], angles_deg: [0]}}
""")
        capsys.readouterr()
        assert main(["run", str(path), "--out", str(tmp_path / name)]) == 0
        run_json = json.loads((tmp_path / name / "run.json").read_text())
        return capsys.readouterr().err, run_json

    err, info = run("same", "0.002")
    assert "learned under other conditions" not in err and info["stores_learned_otherwise"] == []
    err, info = run("other", "0.001", "engine: {mujoco: {friction: 0.8}}")
    lines = [x for x in err.splitlines() if "learned under other conditions" in x]
    assert len(lines) == 1 and str(store) in lines[0].replace("\n", "")
    assert "timestep_s: 0.002 -> 0.001" in lines[0]
    assert "engine_settings.friction: 1.0 -> 0.8" in lines[0]
    (entry,) = info["stores_learned_otherwise"]
    assert entry["simulator"] == "mujoco" and entry["timestep_s"] == 0.001
    assert len(entry["differences"]) == 2


def test_a_smaller_budget_than_the_checkpoints_says_so(tmp_path, capsys):
    """Learning again with fewer trials than a folder's checkpoints hold uses the first
    ones (as a rerun must), and says that more are kept there."""
    pytest.importorskip("mujoco")
    from fallbench.cli import main

    scenario = tmp_path / "learn.yaml"
    scenario.write_text(small(trials=3))
    out = tmp_path / "out"
    assert main(["learn", str(scenario), "--out", str(out), "--no-install"]) == 0
    capsys.readouterr()
    assert main(["learn", str(scenario), "--out", str(out), "--no-install",
                 "--trials", "1"]) == 0
    err = capsys.readouterr().err.replace("\n", " ")
    assert "note: 1 push(es) have up to 2 more trials in" in err
    assert main(["learn", str(scenario), "--out", str(out), "--no-install"]) == 0
    assert "more trials in" not in capsys.readouterr().err
