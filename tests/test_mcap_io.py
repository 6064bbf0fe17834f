"""MCAP export: topics, schemas, /tf layout, downsampling, attachment and metadata."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from fallbench.core.recording import EpisodeRecord
from fallbench.run.mcap_io import read_mcap, write_episode_mcap
from fallbench_robots import fullsize

DT_S = 0.001
N_STEPS = 3500
MASS_KG = 55.0
IMPULSE_STEP = 2005  # not a multiple of the frame stride: only the window max can keep it
IMPULSE_N = 800.0


def synthetic_episode(n_steps: int = N_STEPS) -> EpisodeRecord:
    """A robot that tips forward about y and lands on its hands, with derived arrays set."""
    robot = fullsize()
    links = robot.link_names
    nl = len(links)
    meta = {"controller": "tripod", "simulator": "synthetic", "push_N": 120.0,
            "push_start_s": 0.5, "push_end_s": 0.7, "trigger_s": 0.9, "angle_deg": 0}
    rec = EpisodeRecord.allocate(links, robot.joint_names, DT_S, MASS_KG, n_steps, meta)
    t = (np.arange(n_steps) + 1) * DT_S
    tilt = 0.5 * math.pi * np.clip((t - 0.6) / 1.5, 0.0, 1.0) ** 2
    rec.arrays["time_s"][:] = t
    push = np.zeros((n_steps, 3))
    push[(t >= 0.5) & (t < 0.7), 0] = 120.0
    rec.arrays["push_force_W"][:] = push
    force = np.zeros((n_steps, nl))
    standing = t < 2.0
    force[standing, links.index("l_foot")] = 0.5 * MASS_KG * 9.81
    force[standing, links.index("r_foot")] = 0.5 * MASS_KG * 9.81
    force[~standing, links.index("l_hand")] = 0.5 * MASS_KG * 9.81 * np.exp(-(t[~standing] - 2))
    if n_steps > IMPULSE_STEP:
        force[IMPULSE_STEP, links.index("l_hand")] = IMPULSE_N
    rec.arrays["contact_force_N"][:] = force
    rec.n = n_steps

    height_m = np.linspace(0.1, 1.3, nl)
    link_pos = np.zeros((n_steps, nl, 3))
    link_pos[:, :, 0] = np.sin(tilt)[:, None] * height_m[None, :]
    link_pos[:, :, 1] = np.linspace(-0.2, 0.2, nl)[None, :]
    link_pos[:, :, 2] = np.cos(tilt)[:, None] * height_m[None, :]
    quat = np.zeros((n_steps, nl, 4))
    quat[:, :, 1] = np.sin(tilt / 2)[:, None]
    quat[:, :, 3] = np.cos(tilt / 2)[:, None]
    com = link_pos.mean(axis=1)
    com_vel = np.gradient(com, DT_S, axis=0)
    ke_com = 0.5 * MASS_KG * np.sum(com_vel**2, axis=1)
    rec.arrays.update(
        com_pos_W=com, com_vel_W=com_vel, ke_com_J=ke_com, ke_full_J=1.2 * ke_com,
        pe_J=MASS_KG * 9.81 * com[:, 2], link_pos_W=link_pos, link_quat_xyzw=quat,
        link_vel_W=np.gradient(link_pos, DT_S, axis=0),
    )
    return rec


def expected_frames(n_steps: int, stride: int) -> int:
    """First sample of each period plus the last sample."""
    return math.ceil(n_steps / stride) + (1 if (n_steps - 1) % stride else 0)


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple[Path, EpisodeRecord, float]:
    rec = synthetic_episode()
    path = tmp_path_factory.mktemp("mcap") / "episode.mcap"
    t0 = time.perf_counter()
    write_episode_mcap(path, rec, fullsize().urdf_path, frame_period_s=0.01)
    return path, rec, time.perf_counter() - t0


def test_topics_schemas_and_counts(written):
    path, rec, _ = written
    info = read_mcap(path)
    n_frames = expected_frames(N_STEPS, 10)
    assert n_frames == 351
    assert info["topics"] == {"/tf": n_frames, "/com": n_frames, "/energy": n_frames,
                              "/contacts": n_frames, "/robot_description": 1}
    assert info["schemas"]["/tf"] == "foxglove.FrameTransforms"
    assert info["schemas"]["/com"] == "foxglove.PoseInFrame"
    assert info["schemas"]["/energy"] == "fallbench.Energy"
    assert info["schemas"]["/contacts"] == "fallbench.ContactForces"
    assert info["attachments"] == ["robot.urdf"]
    episode = info["metadata"]["episode"]
    assert episode["controller"] == "tripod"
    assert float(episode["push_N"]) == 120.0
    assert json.loads(info["metadata"]["robot"]["link_names"]) == rec.link_names


def test_tf_one_transform_per_link(written):
    path, rec, _ = written
    first = read_mcap(path)["first"]["/tf"]
    tfs = first["transforms"]
    assert [tf["child_frame_id"] for tf in tfs] == rec.link_names
    assert {tf["parent_frame_id"] for tf in tfs} == {"world"}
    assert tfs[0]["timestamp"] == {"sec": 0, "nsec": 1_000_000}
    assert set(tfs[0]["rotation"]) == {"x", "y", "z", "w"}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        times_ns = []
        for _, _, msg in reader.iter_messages(topics=["/tf"]):
            data = json.loads(msg.data)
            assert len(data["transforms"]) == len(rec.link_names)
            assert msg.log_time == msg.publish_time
            times_ns.append(msg.log_time)
    assert np.all(np.diff(times_ns) > 0)
    assert times_ns[-1] == round(rec["time_s"][-1] * 1e9)
    assert times_ns[1] - times_ns[0] == 10_000_000


def test_contacts_keep_impact_peaks(written):
    path, rec, _ = written
    with open(path, "rb") as stream:
        msgs = [json.loads(m.data) for _, _, m in make_reader(stream).iter_messages(
            topics=["/contacts"])]
    assert set(msgs[0]["forces_N"]) == set(rec.link_names)
    assert max(m["forces_N"]["l_hand"] for m in msgs) == pytest.approx(IMPULSE_N)
    assert max(m["push_N"] for m in msgs) == pytest.approx(120.0)


def test_urdf_attachment_matches_file(written):
    path, _, _ = written
    urdf = Path(fullsize().urdf_path).read_text()
    with open(path, "rb") as stream:
        (att,) = list(make_reader(stream).iter_attachments())
    assert att.media_type == "application/xml"
    assert att.data.decode() == urdf


def test_write_is_atomic(written):
    path, _, _ = written
    assert sorted(p.name for p in path.parent.iterdir()) == ["episode.mcap"]


def test_non_finite_values_stay_valid_json(tmp_path):
    rec = synthetic_episode(400)
    rec.arrays["link_pos_W"][300:] = np.nan
    rec.arrays["ke_com_J"][300:] = np.inf
    path = tmp_path / "diverged.mcap"
    write_episode_mcap(path, rec, fullsize().urdf_path, frame_period_s=0.01)

    def reject(token: str):
        raise ValueError(token)

    with open(path, "rb") as stream:
        counts: dict[str, int] = {}
        for _, ch, msg in make_reader(stream).iter_messages():
            json.loads(msg.data, parse_constant=reject)
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
    assert counts["/tf"] == 30
    assert counts["/energy"] == expected_frames(400, 10)
