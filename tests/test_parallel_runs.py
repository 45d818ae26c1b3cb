"""Runs flown in worker processes (``run --jobs 2``) write the same files as flown in turn."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from flightsim.api import run_scenario_file

DOC = {
    "name": "par",
    "duration_s": 8.0,
    "seed": 3,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "controllers": [
        {"name": "a", "type": "empc", "dt_s": 0.01,
         "loop": {"cvs": ["h_m", "v_mps"], "horizons_s": [2.0, 2.0], "Q": [1.0, 1.0],
                  "R": [1.0, 1.0]}},
        {"name": "b", "type": "empc", "dt_s": 0.01,
         "loop": {"cvs": ["h_m", "v_mps"], "horizons_s": [3.5, 3.5], "Q": [1.0, 1.0],
                  "R": [1.0, 1.0]}},
    ],
    "setpoints": {"h_m": [[0.0, 0.0], [1.0, 10.0]]},
    "noise": {"measurement_std": {"h_m": 0.5}},
    "outputs": {"plots": False},
}


def test_two_workers_write_the_same_csv_bytes_as_one(tmp_path: Path) -> None:
    path = tmp_path / "par.yaml"
    path.write_text(yaml.safe_dump(DOC))
    assert run_scenario_file(path, tmp_path / "one", plots=False, jobs=1) == 0
    assert run_scenario_file(path, tmp_path / "two", plots=False, jobs=2) == 0
    one, two = tmp_path / "one" / "par", tmp_path / "two" / "par"
    for name in ("linear-a.csv", "linear-b.csv"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    runs = [json.loads((d / "summary.json").read_text())["runs"] for d in (one, two)]
    for a, b in zip(*runs, strict=True):
        assert a["status"] == b["status"] == "completed"
        assert a["tracking_error"] == b["tracking_error"]
    assert not list(two.glob(".*.tmp"))
