"""Every hand-written malformed scenario ends with exit status 2 and its one-line message.

Each file in ``tests/data/bad_scenarios/`` starts with one or more ``# expect: <fragment>``
lines: text its error must contain (after ``error: <file>: ``). All of them go through
``cli.main`` in-process, both ``run`` and ``validate`` (the code ``python -m flightsim``
runs); a sample of them and a missing file also through a real ``python -m flightsim run``
subprocess, and the guidance sample through ``python -m flightsim validate``. A missing file, a
zero-byte file and a folder, which no file in the folder can be, are made in the test.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from flightsim import cli
from flightsim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
BAD_DIR = Path(__file__).parent / "data" / "bad_scenarios"
BAD = sorted(BAD_DIR.glob("*.yaml"))

#: Each mistake the issue lists, and the file(s) that make it (by name prefix).
ISSUE_LIST = {
    "YAML syntax error": "yaml_unclosed",
    "empty file": "empty_",
    "duplicate key": "duplicate_top_level_key",
    "unknown key": "unknown_top_level_key",
    "wrong type": "wrong_type_",
    "NaN": "nan_",
    "infinity": "inf_",
    "LOE above 0": "loe_positive",
    "LOE below -1": "loe_below_minus_one",
    "dT <= 0": "dt_zero",
    "horizon <= 0": "horizon_zero",
    "N_p <= 0": "n_p_zero",
    "N_c > N_p": "n_c_above_n_p",
    "limit min >= max": "limit_min_above_max",
    "rate limit too small to move in one step": "rate_limit_too_small",
    "fault time beyond the duration": "fault_after_duration",
    "unknown surface": "unknown_surface",
    "unknown controller": "unknown_controller_type",
    "unknown solver": "unknown_solver",
    "trim outside the envelope": "trim_",
    "plant lacking a faulted surface": "fault_on_surface_plant_lacks",
    "CV the model lacks": "cv_model_lacks",
    # issue 14, feasibility before flight
    "helix whose steady bank at trim speed exceeds the bank limit": "guidance_helix_bank_",
    "turn angle the generator cannot make": "guidance_turn_angle_above_one_turn",
    "empty waypoint list": "guidance_waypoints_empty",
    "single-point waypoint list": "guidance_waypoints_single_point",
    "waypoint spacing beyond the turn": "guidance_step_above_turn_angle",
    "acceptance radius holding the whole reference": "guidance_acceptance_holds_every_waypoint",
    "trim heading out of range": "trim_heading_out_of_range",
}

#: Files also run as a real subprocess (each costs ~0.5 s of imports): a YAML error, a key
#: error, a value error, an inconsistent combination, a file that is not text.
SUBPROCESS_SAMPLE = ("yaml_unclosed_flow_sequence", "unknown_loop_key", "rate_limit_too_small",
                     "cv_model_lacks", "non_utf8_bytes", "guidance_helix_bank_above_limit")
#: Files also checked with a real ``python -m flightsim validate`` (the issue-14 cases).
VALIDATE_SAMPLE = ("guidance_helix_bank_above_limit", "guidance_turn_angle_above_one_turn",
                   "guidance_waypoints_empty", "guidance_waypoints_single_point")


def expected(path: Path) -> tuple[str, ...]:
    """Return the fragments of the file's leading ``# expect:`` lines."""
    fragments = []
    for line in path.read_bytes().split(b"\n"):
        text = line.decode("utf-8", errors="replace")
        if not text.startswith("# expect: "):
            break
        fragments.append(text.removeprefix("# expect: "))
    assert fragments, f"{path.name}: the first line must be '# expect: ...'"
    return tuple(fragments)


def assert_clean_refusal(path: Path, status: int, out: str, err: str,
                         fragments: tuple[str, ...], out_dir: Path) -> None:
    assert status == 2, err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    for fragment in fragments:
        assert fragment in lines[0], f"expected {fragment!r} in {lines[0]!r}"
    assert out == ""
    assert not out_dir.exists()


def flightsim_env() -> dict[str, str]:
    """The environment of a subprocess that runs this checkout's flightsim."""
    path = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{path}" if path else str(ROOT)}


def test_the_folder_covers_the_issue_list() -> None:
    assert len(BAD) >= 35
    stems = [p.stem for p in BAD]
    missing = [what for what, prefix in ISSUE_LIST.items()
               if not any(s.startswith(prefix) for s in stems)]
    assert not missing
    for stem in SUBPROCESS_SAMPLE + VALIDATE_SAMPLE:
        assert stem in stems


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scenario_exits_2_with_its_message(path: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    fragments = expected(path)
    out_dir = tmp_path / "runs"
    status = cli.main(["run", str(path), "--out", str(out_dir)])
    captured = capsys.readouterr()
    assert_clean_refusal(path, status, captured.out, captured.err, fragments, out_dir)


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_validate_refuses_it_the_same_way(path: Path, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str],
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    # validate checks what run checks before flying: the same line, exit 2, nothing written
    # (the working folder is tmp_path, so a stray runs/ folder would show there).
    monkeypatch.chdir(tmp_path)
    status = cli.main(["validate", str(path)])
    captured = capsys.readouterr()
    assert_clean_refusal(path, status, captured.out, captured.err, expected(path),
                         tmp_path / "runs")
    assert list(tmp_path.iterdir()) == []


def _no_file_cases(tmp_path: Path) -> list[tuple[Path, tuple[str, ...]]]:
    """A missing file, a zero-byte file and a folder: what no file in BAD_DIR can be."""
    zero = tmp_path / "zero_bytes.yaml"
    zero.write_bytes(b"")
    folder = tmp_path / "a_folder.yaml"
    folder.mkdir()
    return [(tmp_path / "missing.yaml", ("no such scenario file",)),
            (zero, ("the file is empty; expected a scenario mapping",)),
            (folder, ("cannot read: Is a directory",))]


def test_the_command_line_refuses_them_cleanly(tmp_path: Path) -> None:
    cases = [(BAD_DIR / f"{stem}.yaml", expected(BAD_DIR / f"{stem}.yaml"))
             for stem in SUBPROCESS_SAMPLE] + _no_file_cases(tmp_path)[:1]
    procs = []
    for i, (path, _) in enumerate(cases):  # started together: the interpreter start dominates
        out_dir = tmp_path / f"runs{i}"
        procs.append((out_dir, subprocess.Popen(
            [sys.executable, "-m", "flightsim", "run", str(path), "--out", str(out_dir)],
            cwd=ROOT, env=flightsim_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True)))
    for (path, fragments), (out_dir, proc) in zip(cases, procs, strict=True):
        out, err = proc.communicate(timeout=120)
        assert_clean_refusal(path, proc.returncode, out, err, fragments, out_dir)


def test_the_command_line_validate_refuses_the_guidance_cases(tmp_path: Path) -> None:
    procs = []
    for stem in VALIDATE_SAMPLE:
        path = BAD_DIR / f"{stem}.yaml"
        procs.append((path, subprocess.Popen(
            [sys.executable, "-m", "flightsim", "validate", str(path)], cwd=tmp_path,
            env=flightsim_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    for path, proc in procs:
        out, err = proc.communicate(timeout=120)
        assert_clean_refusal(path, proc.returncode, out, err, expected(path), tmp_path / "runs")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["missing.yaml", "zero_bytes.yaml", "a_folder.yaml"])
def test_cases_without_a_file_in_process(name: str, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    path, fragments = next(c for c in _no_file_cases(tmp_path) if c[0].name == name)
    out_dir = tmp_path / "runs"
    status = cli.main(["run", str(path), "--out", str(out_dir)])
    captured = capsys.readouterr()
    assert_clean_refusal(path, status, captured.out, captured.err, fragments, out_dir)


# --- what the loader fixes of this issue still accept ----------------------------------------

GOOD = """name: merged
duration_s: 1.0
plants: [linear]
model: reduced_longitudinal
controllers:
  - &lqr
    name: lqr
    type: lqr
    dt_s: 0.05
    loop: {Q: [1.0, 0.0, 1000.0, 10.0], R: [10.0, 100.0]}
  - <<: *lqr
    name: lqr-slow
    dt_s: 0.1
"""


def test_yaml_merge_keys_still_load(tmp_path: Path) -> None:
    # The duplicate-key check must not break YAML's "<<: *anchor" (it used to refuse it with
    # "could not determine a constructor for the tag 'tag:yaml.org,2002:merge'").
    path = tmp_path / "merged.yaml"
    path.write_text(GOOD, encoding="utf-8")
    s = load_scenario(path)
    assert [(c.name, c.dt_s) for c in s.controllers] == [("lqr", 0.05), ("lqr-slow", 0.1)]
    assert s.controllers[0].loops == s.controllers[1].loops


def test_a_rate_limit_just_able_to_move_loads(tmp_path: Path) -> None:
    # The smallest rate the one-step check accepts: a move of 2e-9 per 0.05 s step.
    path = tmp_path / "slow.yaml"
    path.write_text(GOOD + "limits:\n  elevator: {rate_max_per_s: 4.0e-8}\n", encoding="utf-8")
    assert load_scenario(path).limits.rate_max_per_s[1] == 4.0e-8
