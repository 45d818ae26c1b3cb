"""Campaign files without flying: key paths, axes, cases, hashes, rows and bad input."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import pytest
import yaml

from flightsim.campaign.cases import case_id, resolve_cases
from flightsim.campaign.keys import parse_key, set_key
from flightsim.campaign.rows import fault_settling_s, flatten, is_success
from flightsim.campaign.spec import Success, load_campaign
from flightsim.errors import ScenarioError
from flightsim.resources import scenarios_dir
from flightsim.results.summary import ErrorStats, RunSummary
from flightsim.scenario.fields import read_yaml
from flightsim.sim.status import RunStatus

HELIX = scenarios_dir() / "helix_faults.yaml"


def test_parse_key_steps_and_errors():
    assert parse_key("faults[0].loe") == ("faults", 0, "loe")
    assert parse_key("faults[*].t_s") == ("faults", None, "t_s")
    assert parse_key("aircraft.trim.altitude_m") == ("aircraft", "trim", "altitude_m")
    for bad in ("", ".a", "a..b", "a[x]", "[0].a", "a b"):
        with pytest.raises(ValueError):
            parse_key(bad)


def test_set_key_creates_mappings_wildcards_and_unshares_anchors():
    doc = read_yaml(HELIX)
    # the impc's lateral estimator merges the empc's (<<: *bank): its nested values are shared
    set_key(doc, "controllers[0].longitudinal.estimator.epsilon", [1.0, 2.0])
    assert doc["controllers"][1]["longitudinal"]["estimator"]["epsilon"] == [5.0, 2.0]
    set_key(doc, "faults[*].t_s", 50.0)
    assert [f["t_s"] for f in doc["faults"]] == [50.0, 50.0]
    set_key(doc, "atmosphere.turbulence.severity", "light")
    assert doc["atmosphere"] == {"turbulence": {"severity": "light"}}
    with pytest.raises(ScenarioError, match=r"faults\[2\].loe: faults has 2 item\(s\), no \[2\]"):
        set_key(doc, "faults[2].loe", -0.5)
    with pytest.raises(ScenarioError, match="not a list"):
        set_key(doc, "duration_s[0]", 1.0)


def test_a_null_removes_the_key_so_that_seeds_can_replace_a_seed():
    doc = read_yaml(HELIX)
    assert "seed" in doc
    set_key(doc, "seed", None)
    set_key(doc, "atmosphere.turbulence", None)  # absent already: nothing to remove
    assert "seed" not in doc and doc["atmosphere"] == {}
    spec = load_campaign({"name": "c", "base": str(HELIX),
                          "set": {"plants": ["linear"], "seed": None, "seeds": [4, 5]},
                          "axes": [{"key": "faults[0].loe", "values": [-0.2]}]})
    (case,) = resolve_cases(spec)
    assert case.scenario.seeds == (4, 5)
    assert [r.name for r in case.scenario.run_ids][:2] == ["linear-empc-s4", "linear-empc-s5"]


def _campaign(axes, mode="cross", **extra):
    return {"name": "c", "base": str(HELIX), "set": {"plants": ["linear"]}, "axes": axes,
            "mode": mode, **extra}


def test_axes_grids_draws_zip_and_cross():
    axes = [{"key": "faults[0].loe", "values": [-0.2, -0.5]},
            {"key": "faults[0].t_s", "linspace": [20.0, 40.0, 3]}]
    spec = load_campaign(_campaign(axes))
    assert spec.case_count == 6
    assert spec.axes[1].values == (20.0, 30.0, 40.0)
    cases = resolve_cases(spec)
    assert [c.params for c in cases[:2]] == [{"faults[0].loe": -0.2, "faults[0].t_s": 20.0},
                                             {"faults[0].loe": -0.2, "faults[0].t_s": 30.0}]
    assert cases[5].scenario.faults[0].t_s == 40.0 and cases[5].scenario.faults[0].loe == -0.5
    assert len({c.case_id for c in cases}) == 6

    drawn = [{"key": "faults[0].loe", "uniform": [-0.9, -0.1], "count": 4},
             {"key": "seed", "choice": [1, 2, 3], "count": 4},
             {"key": "aircraft.trim.altitude_m", "normal": [3048.0, 50.0], "count": 4}]
    a = load_campaign(_campaign(drawn, "zip", seed=7))
    b = load_campaign(_campaign(drawn, "zip", seed=7))
    c = load_campaign(_campaign(drawn, "zip", seed=8))
    assert a.case_count == 4 and a.axes == b.axes and a.axes != c.axes
    assert all(-0.9 <= v <= -0.1 for v in a.axes[0].values)
    assert set(a.axes[1].values) <= {1, 2, 3}
    assert load_campaign(_campaign([{"key": "seed", "range": [0, 5]}])).axes[0].values == (
        0, 1, 2, 3, 4)


def test_case_id_is_the_resolved_scenario_hash():
    spec = load_campaign(_campaign([{"key": "faults[0].loe", "values": [-0.5, -0.5, -0.4]}]))
    cases = resolve_cases(spec)
    # the same resolved scenario, the same id (an explicit default changes nothing either)
    assert cases[0].case_id == cases[1].case_id != cases[2].case_id
    explicit = load_campaign(_campaign([{"key": "plant_dt_s", "values": [0.01]}]))
    default = load_campaign(_campaign([]))
    assert resolve_cases(explicit)[0].case_id == resolve_cases(default)[0].case_id
    assert case_id(cases[2].scenario) == cases[2].case_id


def test_campaign_relative_base_and_shipped_campaigns(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "c.yaml").write_text(yaml.safe_dump(
        {"name": "rel", "base": "../base.yaml", "axes": [{"key": "seed", "values": [1, 2]}]}))
    (tmp_path / "base.yaml").write_text(HELIX.read_text())
    assert load_campaign(tmp_path / "sub" / "c.yaml").base_source == tmp_path / "sub" / ".." / \
        "base.yaml"
    envelope = load_campaign("fault_envelope")
    assert envelope.case_count == 81
    cases = resolve_cases(envelope)
    assert {c.params["faults"] for c in cases} == {"elevator", "aileron", "both"}
    both = next(c for c in cases if c.params["faults"] == "both")
    assert [f.surface for f in both.scenario.faults] == ["elevator", "aileron"]
    assert len({f.loe for f in both.scenario.faults}) == 1
    mc = load_campaign("monte_carlo_linear")
    assert mc.case_count == 1000
    from dataclasses import replace

    first = replace(mc, axes=tuple(replace(a, values=a.values[:5], labels=a.labels[:5])
                                   for a in mc.axes))
    assert all(c.scenario.plants[0].value == "linear" for c in resolve_cases(first))


@pytest.mark.parametrize("doc, message", [
    ({"name": "c", "base": "nowhere.yaml"}, "base: no scenario file"),
    ({"name": "c", "base": str(HELIX), "axes": [{"key": "seed"}]},
     "axes[0]: give exactly one of values"),
    ({"name": "c", "base": str(HELIX), "axes": [{"key": "a..b", "values": [1]}]},
     "axes[0].key: 'a..b' is not a key path"),
    ({"name": "c", "base": str(HELIX), "axes": [{"key": "seed", "uniform": [0, 1]}]},
     "axes[0].count: required"),
    ({"name": "c", "base": str(HELIX), "mode": "zip", "axes": [
        {"key": "seed", "values": [1, 2]}, {"key": "faults[0].loe", "values": [-0.1]}]},
     "mode: zip needs axes of one length"),
    ({"name": "c", "base": str(HELIX), "axes": [{"key": "faults", "values": [[]]}]},
     "axes[0].labels: value 0 is a list"),
    ({"name": "c", "base": str(HELIX), "axes": [{"key": "seed", "values": [1]}],
      "plots": [["seed", "x"]]}, "plots[0][1]: 'x' is not an axis key"),
])
def test_bad_campaigns_name_the_key(doc, message):
    with pytest.raises(ScenarioError) as info:
        load_campaign(doc, label="camp.yaml")
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_bad_case_exits_2_with_the_key_path_and_parameters(tmp_path):
    camp = tmp_path / "bad.yaml"
    camp.write_text(yaml.safe_dump({
        "name": "bad", "base": str(HELIX), "set": {"plants": ["linear"]},
        "axes": [{"key": "faults[0].loe", "values": [-0.5, -1.5]},
                 {"key": "faults[0].t_s", "values": [20.0]}]}))
    out = tmp_path / "runs"
    proc = subprocess.run([sys.executable, "-m", "flightsim", "sweep", str(camp), "--out",
                           str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "case 1 (faults[0].loe=-1.5, faults[0].t_s=20)" in lines[0]
    assert "faults[0].loe" in lines[0].split("t_s=20)")[1]  # the loader's key path follows
    assert not out.exists()  # validated before anything is written


def test_rows_flatten_every_scalar_generically():
    entry = {"a": {"b": 1.0, "c": [{"d": 2}, {"d": None}]}, "e": [], "f": "x"}
    assert flatten(entry) == {"a.b": 1.0, "a.c[0].d": 2, "a.c[1].d": None, "f": "x"}


def test_success_needs_completion_and_the_bounds():
    ok = RunSummary(name="linear-empc", plant="linear", controller="empc",
                    controller_type="empc", status=RunStatus.COMPLETED,
                    path_error_m=ErrorStats(rms=100.0, max=200.0),
                    altitude_error_m=ErrorStats(rms=5.0, max=50.0))
    bounds = Success(path_rms_m=150.0, altitude_max_m=100.0)
    assert is_success(ok, bounds)
    assert not is_success(ok, Success(path_rms_m=99.0, altitude_max_m=100.0))
    assert not is_success(ok, Success(path_rms_m=150.0, altitude_max_m=49.0))
    from dataclasses import replace

    assert not is_success(replace(ok, status=RunStatus.DIVERGED), bounds)
    assert fault_settling_s(ok) is None  # no fault estimation


def test_shipped_campaigns_are_package_data():
    text = (Path(__file__).parents[1] / "pyproject.toml").read_text()
    assert '"campaigns/*.yaml"' in text and '"flightsim.campaign"' in text
    assert sorted(p.name for p in (scenarios_dir() / "campaigns").glob("*.yaml")) == [
        "fault_envelope.yaml", "monte_carlo_linear.yaml", "thesis_bank_vs_tskf.yaml",
        "thesis_fault_magnitude.yaml"]


def test_the_issues_minimal_campaign_resolves_a_fault_after_the_flight_left_out():
    # The issue's minimal form, as written: the base's second fault (97.5 s) is after the 60 s
    # flight. A scenario file with it is refused; each case flies without it, with one warning.
    doc = {"name": "small_envelope", "base": str(HELIX),
           "set": {"plants": ["linear"], "duration_s": 60.0},
           "axes": [{"key": "faults[0].loe", "values": [-0.2, -0.5, -0.8]},
                    {"key": "faults[0].t_s", "linspace": [20.0, 40.0, 3]}],
           "mode": "cross", "keep": "summary"}
    with pytest.warns(UserWarning, match=r"faults\[1\] \(t_s 97.5 s\) strikes at or after the "
                                         r"60 s flight in 9 of 9 cases"):
        cases = resolve_cases(load_campaign(doc))
    assert len(cases) == 9
    for case in cases:
        assert [(f.surface, f.t_s) for f in case.scenario.faults] == [
            ("elevator", case.params["faults[0].t_s"])]
    inside = {**doc, "set": {"plants": ["linear"], "duration_s": 100.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no fault is late: no warning
        assert all(len(c.scenario.faults) == 2 for c in resolve_cases(load_campaign(inside)))


def test_labels_mixing_numbers_and_words_give_one_text_column(tmp_path: Path):
    # parts written one case at a time held a float column and a text column; the table could
    # not be written (pyarrow: "Could not convert 'σ² (1)' ... to double") after every flight
    import pandas as pd

    from flightsim.campaign.store import _frame, _write_parquet

    parts = [_frame([{"case_id": "a", "R": 1e-8}]), _frame([{"case_id": "b", "R": "σ² (1)"}]),
             _frame([{"case_id": "c", "R": None}])]
    rows = pd.concat(parts, ignore_index=True)
    _write_parquet(rows, tmp_path / "t.parquet")
    back = pd.read_parquet(tmp_path / "t.parquet")
    assert back["R"].tolist()[:2] == ["1e-08", "σ² (1)"] and back["R"].isna().tolist()[2]
    assert back["case_id"].tolist() == ["a", "b", "c"]


def test_a_run_flown_once_per_seed_keeps_a_row_per_seed(tmp_path: Path):
    # the rows were deduplicated by (case, run) alone: of a base with seeds only the last
    # seed's row survived
    from flightsim.campaign.store import RowSink, read_rows

    sink = RowSink(tmp_path)
    (tmp_path / "parts").mkdir(exist_ok=True)
    sink.add([{"case_id": "a", "run": "linear-empc", "seed": s, "x": float(s)} for s in (4, 5)])
    sink.add([{"case_id": "a", "run": "linear-empc", "seed": 5, "x": 50.0}])  # flown again
    sink.flush()
    rows = read_rows(tmp_path)
    assert rows[["seed", "x"]].values.tolist() == [[4, 4.0], [5, 50.0]]
