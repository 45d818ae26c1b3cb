"""Campaigns flown for real: local processes against a Dask LocalCluster, resume, SIGINT, a
Dask worker killed mid-campaign, time histories kept.

The campaign is the main job's helix on the linear plant with the integral-action MPC only,
15 s flights (capture at 5 s, faults at 8 s): ~0.5 s a case once a worker is warm.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

import flightsim
from flightsim.campaign.rows import timing_columns
from flightsim.campaign.store import PARTS_DIR, TABLE_NAME
from flightsim.resources import scenarios_dir
from flightsim.scenario.fields import read_yaml


def _base() -> dict:
    base = read_yaml(scenarios_dir() / "helix_faults.yaml")
    base["controllers"] = [base["controllers"][1]]  # impc: the cheaper loop
    return base


def campaign(name: str = "quick", loe0: tuple[float, ...] = (-0.2, -0.5, -0.8)) -> dict:
    return {"name": name, "base": _base(),
            "set": {"plants": ["linear"], "duration_s": 15.0, "faults[*].t_s": 8.0,
                    "guidance.capture_s": 5.0, "outputs.settle_s": 3.0},
            "axes": [{"key": "faults[0].loe", "values": list(loe0)},
                     {"key": "faults[1].loe", "values": [-0.3, -0.6]}]}


def flights(table: pd.DataFrame) -> pd.DataFrame:
    """The table without wall-clock timings and worker names (what must match exactly)."""
    return table.drop(columns=timing_columns(table.columns)).reset_index(drop=True)


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> pd.DataFrame:
    out = tmp_path_factory.mktemp("local")
    return flightsim.sweep(campaign(), out, executor="local", workers=2, plots=False)


def test_local_table_has_one_row_per_case_and_run(local):
    assert len(local) == 6 and local["case"].tolist() == [0, 1, 2, 3, 4, 5]
    assert local["run"].unique().tolist() == ["linear-impc"]
    assert local["status"].eq("completed").all()
    assert local["case_id"].is_unique
    # the axes are columns named by their key paths, and the faults flew as set
    assert local[["faults[0].loe", "faults[1].loe"]].iloc[5].tolist() == [-0.8, -0.6]
    assert local["fault_estimation.elevator.steps[0].true_loe"].iloc[5] == pytest.approx(-0.8)
    assert local["fault_estimation.aileron.steps[0].t_s"].eq(8.0).all()
    on_disk = pd.read_parquet(Path(local.attrs["folder"]) / TABLE_NAME)
    pd.testing.assert_frame_equal(on_disk, local, check_exact=True)
    csv = pd.read_csv(Path(local.attrs["folder"]) / "campaign.csv")
    assert csv.shape == local.shape
    # a metric the summary holds appears without campaign code naming it
    assert "qp.by_loop.lateral.iterations_max" in local.columns
    stats = local.attrs["stats"]
    assert stats.flown == 6 and stats.skipped == 0


def test_dask_localcluster_gives_the_same_table(local, tmp_path):
    table = flightsim.sweep(campaign(), tmp_path, executor="dask", workers=2, plots=False)
    assert table.attrs["stats"].workers == 2
    assert set(table["worker"]) != set(local["worker"])  # flown by other processes
    pd.testing.assert_frame_equal(flights(table), flights(local), check_exact=True)


def test_resume_skips_cases_by_hash(local, tmp_path):
    folder = Path(local.attrs["folder"]).parent
    again = flightsim.sweep(campaign(), folder, workers=2, plots=False)
    assert again.attrs["stats"].flown == 0 and again.attrs["stats"].skipped == 6
    pd.testing.assert_frame_equal(again, local, check_exact=True)
    # one more LOE value: only its two cases fly; the six rows already there are kept as they are
    wider = flightsim.sweep(campaign(loe0=(-0.2, -0.5, -0.8, -0.9)), folder, workers=1,
                            plots=False)
    stats = wider.attrs["stats"]
    assert stats.flown == 2 and stats.skipped == 6 and len(wider) == 8
    kept = wider[wider["case_id"].isin(local["case_id"])].reset_index(drop=True)
    pd.testing.assert_frame_equal(kept.drop(columns="case"), local.drop(columns="case"),
                                  check_exact=True)


def _campaign_file(tmp_path: Path, name: str) -> Path:
    """Write :func:`campaign` as a file, its base beside it (the same cases, the same ids)."""
    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump(_base()))
    doc = campaign(name)
    doc["base"] = "base.yaml"  # relative to the campaign file
    doc["flush_s"] = 0.0  # rows to disk after every case: the test sees them appear
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_sigint_then_rerun_equals_an_uninterrupted_run(local, tmp_path):
    path = _campaign_file(tmp_path, "interrupted")
    out = tmp_path / "runs"
    command = [sys.executable, "-m", "flightsim", "sweep", str(path), "--out", str(out),
               "--workers", "1", "--no-plots"]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    parts = out / "interrupted" / PARTS_DIR
    deadline = time.monotonic() + 240
    while not any(parts.glob("part-*.parquet")) and proc.poll() is None:
        assert time.monotonic() < deadline, "no rows were written"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "interrupted by SIGINT"
    partial = pd.read_parquet(out / "interrupted" / TABLE_NAME)
    assert 0 < len(partial) < 6 and partial["case_id"].is_unique
    assert not list((out / "interrupted").rglob(".*.tmp"))

    rerun = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(partial)} already done" in rerun.stdout
    final = pd.read_parquet(out / "interrupted" / TABLE_NAME)
    assert len(final) == 6 and final["case_id"].is_unique
    # the uninterrupted run of the same cases: the module's local table
    pd.testing.assert_frame_equal(flights(final), flights(local), check_exact=True)


def test_a_killed_dask_worker_is_retried_and_the_campaign_completes(local, tmp_path):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        killed: dict[str, object] = {}

        def kill_a_busy_worker() -> None:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                busy = {w: keys for w, keys in client.processing().items() if keys}
                if busy:
                    worker, keys = next(iter(busy.items()))
                    pid = client.run(os.getpid, workers=[worker])[worker]
                    killed.update(worker=worker, keys=list(keys), pid=pid)
                    os.kill(pid, signal.SIGKILL)
                    return
                time.sleep(0.02)

        killer = threading.Thread(target=kill_a_busy_worker)
        killer.start()
        table = flightsim.sweep(campaign(), tmp_path, scheduler=cluster.scheduler_address,
                                plots=False)
        killer.join()
    assert killed, "no worker was busy to be killed"
    hit = {k.split("-")[1] for k in killed["keys"]}  # case-<case_id>-<index>
    rows = table[table["case_id"].isin(hit)]
    assert len(rows) == len(hit) and rows["status"].eq("completed").all()
    assert not rows["worker"].str.endswith(f":{killed['pid']}").any()  # flown again elsewhere
    pd.testing.assert_frame_equal(flights(table), flights(local), check_exact=True)


def test_keep_timeseries_writes_each_run_and_plots(tmp_path):
    doc = campaign("series", loe0=(-0.2, -0.8))
    doc["keep"] = "timeseries"
    table = flightsim.sweep(doc, tmp_path, workers=1)
    folder = Path(table.attrs["folder"])
    files = sorted((folder / "timeseries").glob("*.parquet"))
    assert [f.name for f in files] == sorted(f"{c}-linear-impc.parquet" for c in table["case_id"])
    history = pd.read_parquet(files[0])
    assert history["t_s"].iloc[-1] == pytest.approx(15.0, abs=0.02)
    assert "u_elevator" in history.columns
    plots = sorted(p.name for p in (folder / "plots").glob("*.png"))
    assert plots == ["comparison-faults_0_loe.png",
                     "envelope-impc-faults_0_loe-vs-faults_1_loe.png"]


def test_a_killed_local_worker_past_its_retries_fails_its_case_and_a_rerun_flies_it(
        local, tmp_path):
    import psutil

    doc = campaign()
    doc["retries"] = 0  # a case whose worker dies is marked failed at once
    doc["flush_s"] = 0.0  # a part after every case: the first one says the cases are flying
    killed: list[int] = []
    parts = tmp_path / "quick" / PARTS_DIR

    def kill_a_worker() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if any(parts.glob("part-*.parquet")):  # one case done, the next ones in flight
                workers = [p for p in psutil.Process().children()
                           if "spawn_main" in " ".join(p.cmdline())]
                workers[0].kill()
                killed.append(workers[0].pid)
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_a_worker)
    killer.start()
    table = flightsim.sweep(doc, tmp_path, workers=2, plots=False)
    killer.join()
    assert killed, "no worker was killed"
    lost = table[table["reason"].eq("worker died")]
    assert 1 <= len(lost) <= 4 and lost["status"].eq("failed").all()  # the cases in flight
    assert table.attrs["stats"].failed_cases == len(lost)
    again = flightsim.sweep(doc, tmp_path, workers=2, plots=False)
    assert again.attrs["stats"].flown == len(lost)  # only the lost cases fly again
    pd.testing.assert_frame_equal(flights(again), flights(local), check_exact=True)
