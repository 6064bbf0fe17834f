"""EpisodeRecord storage: the .npz round trip, its reproducible bytes, sparse deflation."""

from __future__ import annotations

import io
import zipfile

import numpy as np

from fallbench.core.recording import EpisodeRecord


def record(n: int = 3000, nl: int = 23) -> EpisodeRecord:
    rng = np.random.default_rng(0)
    rec = EpisodeRecord.allocate([f"l{i}" for i in range(nl)], ["j0", "j1"], 0.001, 55.0, n,
                                 meta={"push_N": 280.0})
    rec.n = n
    rec.arrays["time_s"][:] = np.arange(n) * 1e-3
    rec.arrays["joint_pos_rad"][:] = rng.normal(size=(n, 2))
    forces = np.zeros((n, nl))
    forces[::7, 3] = rng.uniform(0, 1e4, len(forces[::7]))
    rec.arrays["contact_force_N"][:] = forces
    poses = np.full((n, nl, 3), np.nan)
    poses[::10] = rng.normal(size=poses[::10].shape)
    rec.arrays["link_pos_W"] = poses
    return rec


def test_npz_round_trip_and_reproducible_bytes(tmp_path):
    rec = record()
    data = rec.npz_bytes()
    assert rec.npz_bytes() == data  # no timestamps: the same record, the same bytes
    path = tmp_path / "episode.npz"
    rec.save(path)
    back = EpisodeRecord.load(path)
    assert back.n == rec.n and back.link_names == rec.link_names
    assert back.meta == rec.meta and back.timestep_s == rec.timestep_s
    for key, value in rec.arrays.items():
        got = back.arrays[key]
        assert got.shape == value.shape, key
        # bulky arrays are stored as float32
        assert np.allclose(got, value, rtol=1e-6, atol=1e-6, equal_nan=True), key
    assert np.array_equal(back["time_s"], rec["time_s"])  # 1-D arrays stay float64


def test_npz_deflates_only_the_mostly_empty_arrays():
    rec = record()
    with zipfile.ZipFile(io.BytesIO(rec.npz_bytes())) as archive:
        kinds = {info.filename: info.compress_type for info in archive.infolist()}
        sizes = {info.filename: info.compress_size for info in archive.infolist()}
    assert kinds["contact_force_N.npy"] == zipfile.ZIP_DEFLATED
    assert kinds["link_pos_W.npy"] == zipfile.ZIP_DEFLATED
    assert kinds["joint_pos_rad.npy"] == zipfile.ZIP_STORED  # dense: stored as it is
    assert sizes["link_pos_W.npy"] < 0.2 * rec.arrays["link_pos_W"].astype(np.float32).nbytes
