"""Results folders written by hand, for testing reports without running episodes."""

from __future__ import annotations

import csv
import json
from pathlib import Path

#: The columns a report reads, with harmless defaults.
DEFAULTS = {"robot": "fullsize", "angle_deg": 0, "status": "ok", "timestep_s": 0.001,
            "initial_com_height_m": 0.70, "final_com_height_m": 0.40,
            "max_kinetic_energy_J": 100.0, "landing_as_intended": "yes",
            "params_source": "initial", "contact_order": "r_foot;l_hand;r_hand"}


def row(controller: str, push_N: float, peak_10ms_N: float, *, engine: str = "mujoco",
        name: str | None = None, **values) -> dict:
    """One summary row; ``name`` is the registered controller (default: the label, or
    ``tripod`` for a label that starts with it)."""
    name = name or ("tripod" if controller.startswith("tripod") else controller)
    values = {**DEFAULTS, **values}
    return {"episode_id": f"{engine}__{controller}__{push_N:g}N_{values['angle_deg']:g}deg",
            "simulator": engine, "controller": controller, "controller_name": name,
            "push_N": push_N, "peak_force_10ms_N": peak_10ms_N,
            "peak_force_N": values.pop("peak_force_N", 3 * peak_10ms_N), **values}


def write_folder(root: Path, rows: list[dict], scenario: dict) -> Path:
    """A folder with ``run.json`` (the scenario) and ``summary.csv`` (the rows)."""
    root.mkdir(parents=True, exist_ok=True)
    (root / "run.json").write_text(json.dumps({"scenario": scenario}))
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with (root / "summary.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    return root
