"""A robot fallbench does not ship, added the documented way (docs/robots.md): a package
with a URDF whose collisions are meshes and a sensor link without ``<inertial>``, and a
robot.yaml beside it. It passes `fallbench check-robot` on the three engines and runs in
a scenario that names its robot.yaml; every bad input is one line and exit 2 before
anything runs."""

from __future__ import annotations

import csv
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from outside_robot import PACKAGE, build_outside_robot

from fallbench.cli import main
from fallbench.core.robot import Robot

pytest.importorskip("trimesh")
ENGINES = ["mujoco", "pybullet", "dart"]


def _lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


def test_the_outside_robot_loads_alike_and_the_changes_are_reported(tmp_path):
    robot = Robot.from_yaml(build_outside_robot(tmp_path))
    fixes = [str(f) for f in robot.prepared.fixes]
    assert any(f.startswith("link imu_mount") and "1 kg" in f for f in fixes), fixes
    assert any("convex hull" in f for f in fixes), fixes
    # The prepared URDF is what every engine loads: meshes resolved from the package.
    text = robot.urdf_path.read_text()
    assert "package://" not in text and robot.urdf_path != robot.source_urdf
    from fallbench.physics.kinematics import Kinematics

    assert Kinematics(robot).mass_kg == pytest.approx(55.0, rel=1e-6)


@pytest.mark.parametrize("engine", ENGINES)
def test_check_robot_passes_on_every_engine(tmp_path, capsys, engine):
    pytest.importorskip({"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy"}[engine])
    yaml_path = build_outside_robot(tmp_path)
    assert main(["check-robot", str(yaml_path), "--simulators", engine]) == 0
    out = capsys.readouterr()
    row = next(line for line in out.out.splitlines() if line.strip("│ ").startswith(engine))
    assert "ok" in row and "FAIL" not in row
    assert "55.0000" in row  # the mass every engine loads, the sensor frame's 1 kg avoided
    assert "problem" not in out.err


def test_dart_collides_meshes_with_ode_and_primitives_with_bullet(tmp_path, robot):
    """``collision_detector: auto``: DART's Bullet detector collides a mesh as a concave
    triangle mesh (5-7x slower on the G1 and the Talos), so a robot with mesh collisions
    gets ODE's; one with only primitives keeps Bullet; an explicit setting wins."""
    pytest.importorskip("dartpy")
    from fallbench_dart.simulator import DartSimulator

    meshes = Robot.from_yaml(build_outside_robot(tmp_path))
    assert any(c.kind == "mesh" for link in meshes.urdf.links for c in link.collisions)
    assert DartSimulator(meshes, 0.001).report()["collision_detector"] == "ode"
    forced = DartSimulator(meshes, 0.001, {"collision_detector": "bullet"}).report()
    assert forced["collision_detector"] == "bullet"
    assert forced["collision_detector_setting"] == "bullet"
    report = DartSimulator(robot, 0.001).report()  # the full-size robot: primitives
    assert report["collision_detector"] == "bullet"
    assert report["collision_detector_setting"] == "auto"


def test_a_scenario_names_the_robot_yaml(tmp_path):
    pytest.importorskip("mujoco")
    build_outside_robot(tmp_path)
    scenario = {
        "name": "outside", "robot": f"{PACKAGE}/robot.yaml", "simulators": ["mujoco"],
        "controllers": ["none", "knee"], "timestep_s": 0.001, "settle_s": 0.3,
        "duration_s": 2.0, "mcap": False,
        "push": {"duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [0]},
    }
    path = tmp_path / "outside.yaml"
    path.write_text(yaml.safe_dump(scenario))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    with (out / "summary.csv").open(newline="") as f:
        rows = {r["controller"]: r for r in csv.DictReader(f)}
    assert {r["status"] for r in rows.values()} == {"ok"}
    assert {r["robot"] for r in rows.values()} == {PACKAGE}
    assert float(rows["none"]["max_kinetic_energy_J"]) > 50.0  # it falls
    assert rows["knee"]["landing_as_intended"] == "yes"  # the knee controller carries over


def test_a_robot_whose_root_faces_backward_declares_its_yaw(tmp_path):
    """The same robot with its root link's x axis pointing backward and ``base_yaw_deg:
    180``: it stands facing world +x on every engine, and a push from behind makes the
    same fall as the original's."""
    pytest.importorskip("mujoco")
    rows = {}
    for backward in (False, True):
        folder = tmp_path / ("backward" if backward else "forward")
        build_outside_robot(folder, facing_backward=backward)
        scenario = folder / "s.yaml"
        scenario.write_text(yaml.safe_dump({
            "name": "yaw", "robot": f"{PACKAGE}/robot.yaml", "simulators": ENGINES,
            "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.3,
            "duration_s": 1.5, "mcap": False,
            "push": {"duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [0]}}))
        assert main(["run", str(scenario), "--out", str(folder / "out"), "--workers", "1"]) == 0
        with (folder / "out" / "summary.csv").open(newline="") as f:
            rows[backward] = {r["simulator"]: r for r in csv.DictReader(f)}
    for engine in ENGINES:
        ahead, behind = rows[False][engine], rows[True][engine]
        assert behind["first_contact_body"] == ahead["first_contact_body"]
        for column in ("max_kinetic_energy_J", "impulse_Ns", "final_com_height_m"):
            assert float(behind[column]) == pytest.approx(float(ahead[column]), rel=0.02)


def _drop_mesh(urdf: ET.Element, pkg: Path) -> None:
    (pkg / "meshes" / "torso_0.stl").unlink()


def _flatten_mesh(urdf: ET.Element, pkg: Path) -> None:
    import trimesh

    square = trimesh.Trimesh(vertices=[[0, 0, 0], [0.2, 0, 0], [0, 0.3, 0], [0.2, 0.3, 0]],
                             faces=[[0, 1, 2], [1, 3, 2]])
    square.export(pkg / "meshes" / "torso_0.stl")


def _capsule(urdf: ET.Element, pkg: Path) -> None:
    link = next(x for x in urdf.findall("link") if x.get("name") == "head")
    geometry = link.find("collision/geometry")
    geometry.remove(geometry[0])
    ET.SubElement(geometry, "capsule", radius="0.09", length="0.1")


def _set(path: str, value):
    def mutate(meta: dict) -> None:
        *keys, last = path.split(".")
        node = meta
        for key in keys:
            node = node[key]
        node[last] = value
    return mutate


def _misspell_posture(meta: dict) -> None:
    meta["standing_posture_rad"]["l_kne"] = meta["standing_posture_rad"].pop("l_knee")


def _swap_hands(meta: dict) -> None:
    roles = meta["roles"]
    roles["left_hand"], roles["right_hand"] = roles["right_hand"], roles["left_hand"]


BAD = {
    "a role naming no link": (dict(mutate_yaml=_set("roles.trunk", "torsoo")),
                              "robot.yaml: roles.trunk: no link 'torsoo'", "did you mean 'torso'"),
    "a misspelt posture joint": (dict(mutate_yaml=_misspell_posture),
                                 "robot.yaml: standing_posture_rad.l_kne: no actuated joint",
                                 "did you mean 'l_knee'"),
    "a missing mesh": (dict(mutate_urdf=_drop_mesh),
                       f"{PACKAGE}.urdf: links.torso.collision[0]: mesh file not found",
                       "torso_0.stl"),
    "a flat mesh": (dict(mutate_urdf=_flatten_mesh),
                    f"{PACKAGE}.urdf: links.torso.collision: mesh torso_0.stl is flat",
                    "give the link `collision_box`"),
    "unsupported geometry": (dict(mutate_urdf=_capsule),
                             f"{PACKAGE}.urdf: links.head.collision[0]: unsupported geometry "
                             "<capsule>", "box, cylinder, sphere, mesh"),
    "a role left out": (dict(mutate_yaml=lambda meta: meta["roles"].pop("imu")),
                        "robot.yaml: roles: missing: imu", "every robot names trunk"),
    "a sign of no function": (dict(mutate_yaml=_set("signs.elboww", 1)),
                              "robot.yaml: signs: unknown function(s) elboww", "known: "),
    "two roles on one link": (dict(mutate_yaml=_set("roles.trunk", "l_foot")),
                              "robot.yaml: roles.left_foot: 'l_foot' is also roles.trunk",
                              "a link of their own"),
    "the hands swapped": (dict(mutate_yaml=_swap_hands),
                          "robot.yaml: roles.left_hand: 'r_hand' is moved by none of "
                          "joints.left_arm", "name the left arm's hand link"),
    "a joint of the other arm": (dict(mutate_yaml=_set("joints.left_arm.elbow", "r_elbow")),
                                 "robot.yaml: joints.left_arm.elbow: 'r_elbow' does not move "
                                 "roles.left_hand 'l_hand'", "name the left arm's elbow joint"),
    "a mass mismatch": (dict(mutate_yaml=_set("total_mass_kg", 50.0)),
                        "robot.yaml: total_mass_kg: 50 kg, but the URDF's links weigh 55",
                        "correct one of them"),
}


@pytest.mark.parametrize("case", list(BAD))
@pytest.mark.parametrize("command", ["validate", "check-robot"])
def test_bad_robot_input_is_one_line_and_exit_2(tmp_path, capsys, case, command):
    kwargs, head, hint = BAD[case]
    yaml_path = build_outside_robot(tmp_path, **kwargs)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump({
        "name": "bad_robot", "robot": f"{PACKAGE}/robot.yaml", "simulators": ["mujoco"],
        "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.3, "duration_s": 1.0,
        "push": {"duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [0]}}))
    target = str(scenario) if command == "validate" else str(yaml_path)
    assert main([command, target]) == 2
    captured = capsys.readouterr()
    lines = _lines(captured.err)
    assert len(lines) == 1 and not captured.out.strip(), captured
    assert head in lines[0] and hint in lines[0], lines[0]


def test_a_dae_without_pycollada_is_one_line(tmp_path, capsys, monkeypatch):
    yaml_path = build_outside_robot(tmp_path, dae_link="torso")
    monkeypatch.setitem(sys.modules, "collada", None)  # import collada -> ImportError
    assert main(["check-robot", str(yaml_path)]) == 2
    lines = _lines(capsys.readouterr().err)
    assert len(lines) == 1
    assert "links.torso.collision" in lines[0] and "pip install 'fallbench[meshes]'" in lines[0]


@pytest.mark.parametrize("up_axis", ["Z_UP", "Y_UP", "X_UP"])
def test_a_dae_up_axis_is_honoured(tmp_path, up_axis):
    """The torso box exported as COLLADA with an up axis (its vertices in that axis
    convention): read back z up, it is the torso's 0.2 x 0.3 x 0.32 m box again (read as
    written, a Y_UP file would give 0.2 x 0.32 x 0.3), and the turn is reported."""
    pytest.importorskip("collada")
    import trimesh

    robot = Robot.from_yaml(build_outside_robot(tmp_path, dae_link="torso", up_axis=up_axis))
    reported = any(f"declares <up_axis>{up_axis}" in str(f) for f in robot.prepared.fixes)
    assert reported == (up_axis != "Z_UP")
    link = next(x for x in ET.parse(robot.urdf_path).getroot().findall("link")
                if x.get("name") == "torso")
    mesh = trimesh.load(link.find("collision/geometry/mesh").get("filename"), force="mesh")
    assert np.allclose(mesh.extents, [0.2, 0.3, 0.32], atol=1e-6)


def test_an_invalid_inertia_becomes_the_box_of_its_mesh_collision(tmp_path):
    """A zero inertia on a link whose collision is a mesh: replaced by the inertia of a
    solid box of the mesh's size (the thigh: a 0.12 x 0.12 x 0.3 m cylinder, 4 kg)."""

    def zero_thigh_inertia(urdf: ET.Element, pkg: Path) -> None:
        link = next(x for x in urdf.findall("link") if x.get("name") == "l_thigh")
        for key in ("ixx", "iyy", "izz"):
            link.find("inertial/inertia").set(key, "0")

    robot = Robot.from_yaml(build_outside_robot(tmp_path, mutate_urdf=zero_thigh_inertia))
    assert any(str(f).startswith("link l_thigh: invalid inertia") for f in robot.prepared.fixes)
    link = next(x for x in ET.parse(robot.urdf_path).getroot().findall("link")
                if x.get("name") == "l_thigh")
    inertia = link.find("inertial/inertia")
    mass = float(link.find("inertial/mass").get("value"))
    x, z = 0.12, 0.3
    assert float(inertia.get("ixx")) == pytest.approx(mass / 12 * (x * x + z * z), rel=0.02)
    assert float(inertia.get("izz")) == pytest.approx(mass / 12 * (2 * x * x), rel=0.02)


def test_check_robot_catches_a_robot_that_cannot_stand(tmp_path, capsys):
    """The checker can fail: with ankle gains of 20 N m/rad the robot sags over its
    feet, and the 5 s drift check says so (exit 1, the check named)."""
    pytest.importorskip("mujoco")

    def weak_ankles(meta: dict) -> None:
        for joint in ("l_ankle_pitch", "r_ankle_pitch"):
            meta["gains"][joint] = {"kp_Nm_per_rad": 20.0, "kd_Nms_per_rad": 1.0}

    yaml_path = build_outside_robot(tmp_path, mutate_yaml=weak_ankles)
    assert main(["check-robot", str(yaml_path), "--simulators", "mujoco"]) == 1
    err = capsys.readouterr().err
    assert "problem: mujoco: FAIL standing_drift" in err


def test_check_robot_catches_a_wrong_sign(tmp_path, capsys):
    """A sign that turns the joint against its function (the right elbow's flexion made
    positive: the hand goes backward) is named with the fix, and the check fails (the
    NAO shipped with exactly that mistake)."""

    def right_elbow_backward(meta: dict) -> None:
        meta["signs"]["elbow"] = {"left": -1, "right": 1}

    yaml_path = build_outside_robot(tmp_path, mutate_yaml=right_elbow_backward)
    assert main(["check-robot", str(yaml_path), "--simulators", "mujoco"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "signs.elbow (right) = +1" in err and "write -1" in err, err
    assert "signs.elbow (left)" not in err


@pytest.mark.parametrize("name", ["fullsize", "nao", "g1", "talos"])
def test_every_shipped_robots_signs_move_their_functions_way(name):
    from fallbench.cli import load_robot
    from fallbench.physics.kinematics import kinematics_for
    from fallbench.physics.signs import check_signs

    robot = load_robot(name)
    checks = check_signs(robot, kinematics_for(robot))
    assert len(checks) >= 14  # legs, arms (and the waist or the head where they have one)
    assert [str(c) for c in checks if c.verdict != "ok"] == []


def test_recordings_show_the_robot_with_its_visuals(tmp_path):
    """The MCAP's URDF is the robot's own (visuals kept), with relative mesh paths made
    file:// URIs a viewer finds from anywhere; the engines' copy has no visuals."""

    def relative_meshes(urdf: ET.Element, pkg: Path) -> None:
        for mesh in urdf.iter("mesh"):
            mesh.set("filename", mesh.get("filename").replace(f"package://{PACKAGE}", ".."))
        link = next(x for x in urdf.findall("link") if x.get("name") == "torso")
        visual = link.find("visual/geometry")
        visual.remove(visual[0])
        ET.SubElement(visual, "mesh", filename="../meshes/torso_0.stl")

    robot = Robot.from_yaml(build_outside_robot(tmp_path, mutate_urdf=relative_meshes))
    shown = ET.parse(robot.display_urdf_path).getroot()
    engines = ET.parse(robot.urdf_path).getroot()
    assert shown.findall("link/visual") and not engines.findall("link/visual")
    uris = [m.get("filename") for m in shown.iter("mesh")]
    assert uris and all(u.startswith("file:///") and Path(u[7:]).is_file() for u in uris)
