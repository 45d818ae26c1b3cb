"""Inputs that cost memory or time in their size: bounded before they are read (issue 16).

The malformed files that fit in ``tests/data/bad_scenarios/`` (the alias bomb, YAML 1.1
integers, names ending in a newline, a NUL byte) are run by ``test_bad_scenarios.py``; here are
the inputs no file in that folder can be — a device, a FIFO, a file over the size limit — and
the measurements: the memory a refusal costs, the length of its message, the workers started.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest

from flightsim import cli, parallel
from flightsim.errors import ScenarioError
from flightsim.scenario import load_scenario
from flightsim.scenario.fields import QUOTE_LIMIT
from flightsim.scenario.yaml_reader import MAX_SCENARIO_BYTES, MAX_YAML_VALUES

ROOT = Path(__file__).resolve().parents[1]
BAD = ROOT / "tests" / "data" / "bad_scenarios"
BASE = (ROOT / "scenarios" / "lqr_linear_thesis.yaml").read_text(encoding="utf-8")


def refusal(capsys: pytest.CaptureFixture[str], path: Path, out: Path) -> str:
    """Validate ``path`` through the CLI; return its one error line (exit 2, nothing written)."""
    status = cli.main(["run", str(path), "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists()
    return err


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero on this system")
def test_a_device_is_refused_before_reading(capsys: pytest.CaptureFixture[str],
                                            tmp_path: Path) -> None:
    # It used to read /dev/zero until 3 GB of memory.
    err = refusal(capsys, Path("/dev/zero"), tmp_path / "runs")
    assert "/dev/zero: not a regular file" in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_a_fifo_without_a_writer_does_not_hang(capsys: pytest.CaptureFixture[str],
                                               tmp_path: Path) -> None:
    fifo = tmp_path / "scenario.yaml"
    os.mkfifo(fifo)
    err = refusal(capsys, fifo, tmp_path / "runs")
    assert "not a regular file" in err


def test_a_file_over_the_limit_is_refused_unread(capsys: pytest.CaptureFixture[str],
                                                 tmp_path: Path) -> None:
    # A 5 MB list took 135 s and 1.66 GB.
    big = tmp_path / "big.yaml"
    big.write_text(BASE.replace("duration_s: 60.0", "duration_s: [" + "1, " * 1_700_000 + "1]"),
                   encoding="utf-8")
    assert big.stat().st_size > 5 * MAX_SCENARIO_BYTES
    tracemalloc.start()
    err = refusal(capsys, big, tmp_path / "runs")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert f"larger than {MAX_SCENARIO_BYTES:,} bytes" in err
    assert peak < 4 * MAX_SCENARIO_BYTES  # the first megabyte and one byte, decoded


def test_a_file_at_the_limit_of_values_costs_little(tmp_path: Path) -> None:
    # Under the size limit but ~490,000 values: the count stops it before PyYAML's
    # pure-Python composer, which took ~36 s on it.
    path = tmp_path / "many.yaml"
    path.write_text(BASE.replace("duration_s: 60.0", "duration_s: [" + "1," * 490_000 + "1]"),
                    encoding="utf-8")
    assert path.stat().st_size < MAX_SCENARIO_BYTES
    tracemalloc.start()
    with pytest.raises(ScenarioError, match=f"more than {MAX_YAML_VALUES:,} values"):
        load_scenario(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 50e6


def test_the_alias_bomb_is_refused_in_little_memory(tmp_path: Path) -> None:
    # The shipped bomb (9 levels of 9) passed 3 GB. Measured as the peak resident size of a
    # `validate` subprocess, read by a fresh parent whose only child it is.
    probe = ("import resource, subprocess, sys\n"
             "r = subprocess.run([sys.executable, '-m', 'flightsim', 'validate', sys.argv[1]],"
             " capture_output=True, text=True, timeout=120)\n"
             "print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
             "print(r.stderr, end='')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    results = {}
    for name, path in (("bomb", BAD / "yaml_alias_bomb.yaml"),
                       ("plain", ROOT / "scenarios" / "lqr_linear_thesis.yaml")):
        out = subprocess.run([sys.executable, "-c", probe, str(path)], cwd=tmp_path, env=env,
                             capture_output=True, text=True, timeout=180, check=True).stdout
        status, rss_kib = (int(v) for v in out.splitlines()[0].split())
        results[name] = (status, rss_kib / 1024, out.splitlines()[1:])
    status, rss_mib, err = results["bomb"]
    assert status == 2 and len(err) == 1 and "values once its aliases are expanded" in err[0]
    assert rss_mib < 200, results
    assert rss_mib < results["plain"][1] + 30, results  # the refusal: the imports' memory only


def test_messages_quote_a_bounded_part_of_a_value(tmp_path: Path) -> None:
    # Error messages embedded repr(value) (351 MB for the alias bomb's list) and ran difflib
    # over it; now at most QUOTE_LIMIT characters of any value or key.
    huge_list = "[" + ", ".join(["[" + ", ".join(["123456789"] * 50) + "]"] * 1000) + "]"
    huge_key = "k" * 1000  # YAML allows plain keys of up to 1024 characters
    cases = {
        "duration_s": BASE.replace("duration_s: 60.0", f"duration_s: {huge_list}"),
        "unknown key": BASE.replace("seed: 0", f"{huge_key}: 0"),
        "choice": BASE.replace("plants: [linear]", f"plants: [{'x' * 200_000}]"),
        "name": BASE.replace("name: lqr_linear_thesis", f"name: {'n/' * 100_000}"),
    }
    for what, text in cases.items():
        path = tmp_path / "s.yaml"
        path.write_text(text, encoding="utf-8")
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        message = str(info.value)
        assert len(message) < len(str(path)) + 2 * QUOTE_LIMIT + 250, (what, len(message))
        assert "..." in message, what


def test_jobs_are_capped_at_the_number_of_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    # --jobs 1000 on a two-run scenario started 178 processes and 2.7 GB in 14 s.
    asked: list[int] = []
    real = parallel.WorkerFeed

    class RecordingFeed(real):  # the real feed, its worker count noted
        def __init__(self, jobs: int, *args: object, **kwargs: object) -> None:
            asked.append(jobs)
            super().__init__(jobs, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(parallel, "WorkerFeed", RecordingFeed)
    path = tmp_path / "short.yaml"
    path.write_text(BASE.replace("duration_s: 60.0", "duration_s: 6.0")
                    .replace("plots: true", "plots: false"), encoding="utf-8")
    status = cli.main(["run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "1000"])
    assert status == 0, capsys.readouterr().err
    assert asked == [1]  # two runs: this process flies one, one spawned worker the other


def test_the_limits_leave_every_shipped_scenario_loadable() -> None:
    # The bounds are far above a real scenario: the largest shipped file and its value count.
    files = sorted((ROOT / "scenarios").glob("*.yaml"))
    assert max(f.stat().st_size for f in files) < MAX_SCENARIO_BYTES / 20
    for f in files:
        load_scenario(f)


def test_the_file_suffixes_are_the_figures_a_run_draws(tmp_path: Path) -> None:
    # The validate-time check of clashing file names (ids.RUN_FILE_SUFFIXES) must know every
    # figure a run can draw: a guided run with fault estimates and filtered inputs draws all.
    import numpy as np

    from flightsim.ids import RUN_FILE_SUFFIXES
    from flightsim.plots.scenario import run_tasks
    from flightsim.sim.history import TimeHistory

    names = ("loe_est_elevator", "loe_true_elevator", "ma_u_elevator", "theta_rad")
    h = TimeHistory(t_s=np.linspace(0.0, 1.0, 11), names=names, data=np.zeros((11, len(names))))
    tasks = run_tasks(tmp_path, "linear-x", h, guided=True, dt_s=0.05, limits=None)
    stems = sorted(Path(args[1]).stem for _, args, _ in tasks)
    assert stems == sorted(f"linear-x{s}" for s in RUN_FILE_SUFFIXES if s)


def test_a_run_too_long_to_hold_fails_before_flying(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    # A 10^7-step run was accepted and held ~2 GB. Now validate refuses more than
    # MAX_PLANT_STEPS, and a run whose rows × columns exceed MAX_RECORD_BYTES fails before it
    # flies (the bound lowered here so that a 60 s flight exceeds it).
    import json

    from flightsim.sim import history

    monkeypatch.setattr(history, "MAX_RECORD_BYTES", 100_000)
    path = tmp_path / "long.yaml"
    path.write_text(BASE.replace("plots: true", "plots: false"), encoding="utf-8")
    status = cli.main(["run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "1"])
    capsys.readouterr()
    runs = json.loads((tmp_path / "runs" / "lqr_linear_thesis" / "summary.json").read_text())
    assert status == 1
    assert [r["status"] for r in runs["runs"]] == ["failed", "failed"]
    assert all(r["reason"].startswith("the run would record 6,001 rows × ") and
               "shorten duration_s or lengthen plant_dt_s" in r["reason"] for r in runs["runs"])
    assert not list((tmp_path / "runs" / "lqr_linear_thesis").glob("*.csv"))
    longer = tmp_path / "longer.yaml"
    longer.write_text(BASE.replace("duration_s: 60.0", "duration_s: 60000.0"), encoding="utf-8")
    err = refusal(capsys, longer, tmp_path / "runs2")
    assert "plant_dt_s: duration_s / plant_dt_s is 6e+06 plant steps; at most 5e+06" in err
