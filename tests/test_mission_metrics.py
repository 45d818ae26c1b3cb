"""Mission metrics: the path error counts the active path only; end_on_complete ends the run.

Real flights of the shipped controllers on the linear plant (a few seconds each), and the
shipped path-following helix against the issue's bounds (the JSBSim figures are in docs/results.md).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

import flightsim
from flightsim.results.flight_metrics import path_errors
from flightsim.results.mission import mission_metrics
from flightsim.sim.history import TimeHistory
from guidance.paths import Line
from guidance.paths import Path as ReferencePath

ROOT = Path(__file__).resolve().parents[1]


def _base() -> dict[str, Any]:
    doc = yaml.safe_load((ROOT / "scenarios" / "helix_faults_path.yaml").read_text())
    doc["controllers"] = [c for c in doc["controllers"] if c["name"] == "impc"]
    doc["plants"] = ["linear"]
    doc["faults"] = []
    doc["outputs"] = {"plots": False, "settle_s": 20.0}
    return doc


def _short(law: str, end_on_complete: bool) -> dict[str, Any]:
    """A 4 km straight leg (26 s at 152.4 m/s) in a 45 s flight."""
    doc = _base()
    doc["name"] = f"short_{law}"
    doc["duration_s"] = 45.0
    guidance = {"law": law, "trajectory": "waypoints", "waypoints_m": [[4000.0, 0.0, 0.0]],
                "dt_s": 0.1, "capture_s": 5.0, "end_on_complete": end_on_complete}
    doc["guidance"] = guidance
    return doc


def test_synthetic_flight_past_the_end() -> None:
    """Samples from the one past the path's end on are not counted."""
    path = ReferencePath([Line((0.0, 0.0, 0.0), (1000.0, 0.0, 0.0))])
    t = np.arange(0.0, 20.0, 0.5)
    north = 100.0 * t  # the end (1000 m) is passed at t = 10 s
    east = np.where(t < 10.0, 5.0, 5.0 + 50.0 * (t - 10.0))  # then it turns away
    h = TimeHistory(t_s=t, names=("north_m", "east_m", "alt_m"),
                    data=np.column_stack([north, east, np.full_like(t, 2.0)]))
    m = mission_metrics(h, path, np.array([[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]]), 0.0)
    assert m.mission_complete_s == 10.0 and m.path_fraction_flown == 1.0
    assert m.path_error_m["max"] == pytest.approx(np.hypot(5.0, 2.0))
    assert m.cross_track_m == {"rms": pytest.approx(5.0), "max": pytest.approx(5.0)}
    assert m.vertical_track_m["max"] == pytest.approx(2.0)
    everything = path_errors(h, np.array([[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]]), 0.0)
    assert everything["path_error_m"]["max"] > 400.0  # what counting past the end would say
    short = TimeHistory(t_s=t[:10], names=h.names, data=h.data[:10])
    m = mission_metrics(short, path, np.array([[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]]), 0.0)
    assert m.mission_complete_s is None and m.path_fraction_flown == pytest.approx(0.45)


@pytest.mark.parametrize("law", ["algorithm2", "path_following"])
def test_flight_outlasting_its_path(law: str) -> None:
    """With end_on_complete false the flight goes on; the path error after the end is not counted.

    The same flight with end_on_complete true stops at mission_complete_s.
    """
    on = flightsim.simulate(_short(law, end_on_complete=False))
    s = on.summary
    assert s.status.value == "completed" and s.sim_time_s == pytest.approx(45.0)
    assert s.mission_complete_s is not None and 24.0 < s.mission_complete_s < 28.0
    assert s.path_fraction_flown == 1.0
    h = on.history
    reference = np.array([[0.0, 0.0, h["alt_m"][0]], [4000.0, 0.0, h["alt_m"][0]]])
    reference[:, :2] += [h["north_m"][0], h["east_m"][0]]
    before = h.t_s < s.mission_complete_s
    cut = TimeHistory(t_s=h.t_s[before], names=h.names, data=h.data[before])
    assert s.path_error_m is not None
    assert s.path_error_m.max == pytest.approx(path_errors(cut, reference, 5.0)
                                               ["path_error_m"]["max"])
    # counted to the end of the flight, the 19 s flown past the end would dominate
    assert path_errors(h, reference, 5.0)["path_error_m"]["max"] > 10.0 * s.path_error_m.max
    ended = flightsim.simulate(_short(law, end_on_complete=True)).summary
    assert ended.sim_time_s == pytest.approx(s.mission_complete_s)
    assert ended.mission_complete_s == pytest.approx(s.mission_complete_s)
    assert ended.path_error_m == s.path_error_m


def test_flight_shorter_than_its_path(capsys: pytest.CaptureFixture[str], tmp_path: Path
                                      ) -> None:
    """A flight that ends before the path's end: a warning line and the fraction flown."""
    doc = _short("path_following", end_on_complete=True)
    doc["duration_s"] = 15.0
    runs = flightsim.run(doc, out=tmp_path, plots=False, quiet=True)
    s = runs.runs[0]
    assert s.mission_complete_s is None
    assert s.path_fraction_flown == pytest.approx(15.0 * 152.4 / 4000.0, rel=0.02)
    err = capsys.readouterr().err
    assert "warning: linear-impc: the flight ended before the path's end: 57." in err
    entry = json.loads((tmp_path / doc["name"] / "summary.json").read_text())["runs"][0]
    keys = list(entry)
    at = keys.index("altitude_error_m")
    assert keys[at + 1:at + 5] == ["cross_track_m", "vertical_track_m", "mission_complete_s",
                                   "path_fraction_flown"]
    assert entry["mission_complete_s"] is None and set(entry["cross_track_m"]) == {"rms", "max"}


def test_shipped_path_following_helix_on_the_linear_plant() -> None:
    """helix_faults_path's integral-action MPC on the linear plant meets the issue's bounds.

    Measured: path 6.3 / 19.2 m, vertical track max 12.6 m (bounds 25 / 60 m and 20 m).
    """
    doc = copy.deepcopy(yaml.safe_load((ROOT / "scenarios" / "helix_faults_path.yaml")
                                       .read_text()))
    s = flightsim.simulate(doc, plant="linear", controller="impc").summary
    assert s.path_error_m is not None and s.vertical_track_m is not None
    assert s.path_error_m.rms is not None and s.path_error_m.rms <= 25.0
    assert s.path_error_m.max is not None and s.path_error_m.max <= 60.0
    assert s.vertical_track_m.max is not None and s.vertical_track_m.max <= 20.0
    assert s.path_fraction_flown is not None and 0.9 < s.path_fraction_flown < 1.0
