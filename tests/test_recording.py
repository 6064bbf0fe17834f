"""EpisodeRecord transport: the compact pickled form restores every array bit for bit."""

from __future__ import annotations

import pickle

import numpy as np

from fallbench.recording import EpisodeRecord


def test_pickled_record_is_compact_and_bit_identical():
    rng = np.random.default_rng(0)
    n, nl = 3000, 23
    rec = EpisodeRecord.allocate([f"l{i}" for i in range(nl)], ["j"], 0.001, 55.0, n)
    rec.n = n
    rec.arrays["time_s"][:] = np.arange(n) * 1e-3
    forces = np.zeros((n, nl))
    forces[::7, 3] = rng.uniform(0, 1e4, len(forces[::7]))
    forces[5, 4] = -0.0  # a signed zero survives as a value
    rec.arrays["contact_force_N"][:] = forces
    poses = np.full((n, nl, 3), np.nan)
    poses[::10] = rng.normal(size=poses[::10].shape)
    rec.arrays["link_pos_W"] = poses
    rec.arrays["dense"] = rng.normal(size=(n, 20))
    blob = pickle.dumps(rec, protocol=pickle.HIGHEST_PROTOCOL)
    back = pickle.loads(blob)
    assert set(back.arrays) == set(rec.arrays)
    for key, value in rec.arrays.items():
        assert back.arrays[key].shape == value.shape
        assert back.arrays[key].tobytes() == value.tobytes(), key
    raw = sum(a.nbytes for a in rec.arrays.values())
    assert len(blob) < 0.4 * raw  # the NaN and zero blocks travel as bit masks
    assert back.n == n and back.link_names == rec.link_names
