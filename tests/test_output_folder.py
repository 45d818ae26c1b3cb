"""The output folder under hostile conditions (issue 16): one writer, nothing lost, no hang.

Real processes throughout: two ``run --force`` into one folder, a worker killed with SIGKILL
during ``--jobs 2``, a parent killed while its worker flies. The scenario is the thesis's LQR
on the linear plant, lengthened so that a run lasts a few seconds.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from flightsim import cli, onerun
from flightsim.output import MARKER_NAME, lock_path

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "scenarios" / "lqr_linear_thesis.yaml").read_text())

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX locks and signals")


def scenario_file(tmp_path: Path, stem: str, *, controllers: tuple[str, ...] = ("lqr", "lqi"),
                  duration_s: float = 6.0) -> Path:
    """Write the LQR scenario (named ``shared``) with the given controller names."""
    doc = {**BASE, "name": "shared", "duration_s": duration_s, "outputs": {"plots": False}}
    doc["controllers"] = [{**BASE["controllers"][i % 2], "name": n}
                          for i, n in enumerate(controllers)]
    path = tmp_path / f"{stem}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def flightsim(*args: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "flightsim", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(predicate, timeout_s: float = 120.0) -> None:  # noqa: ANN001 - a callable
    end = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < end, "timed out waiting"
        time.sleep(0.05)


def spawned_workers(pid: int) -> list[int]:
    """Return the multiprocessing worker processes among ``pid``'s children (Linux /proc)."""
    found = []
    kids = []
    for task in Path(f"/proc/{pid}/task").glob("*"):  # a thread's children are listed under it
        try:
            kids += (task / "children").read_text().split()
        except OSError:
            continue
    for child in kids:
        try:
            cmd = Path(f"/proc/{child}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmd:
            found.append(int(child))
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except OSError:
        return False
    return state != "Z"


def test_two_forced_runs_into_one_folder_one_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "runs"
    old = scenario_file(tmp_path, "old", controllers=("old",))
    a = scenario_file(tmp_path, "a", controllers=("lqr", "lqi"), duration_s=400.0)
    b = scenario_file(tmp_path, "b", controllers=("other",))
    assert flightsim("run", str(old), "--out", str(out)).wait(timeout=120) == 0
    first = flightsim("run", str(a), "--out", str(out), "--force")
    lock = lock_path(out / "shared")
    wait_for(lambda: lock.read_text().strip() == str(first.pid))
    second = flightsim("run", str(b), "--out", str(out), "--force")
    err = second.communicate(timeout=120)[1]
    assert second.returncode == 2
    assert err.splitlines() == [f"error: output folder {out / 'shared'} is in use by flightsim "
                                f"process {first.pid}; wait for it or choose another --out"]
    assert first.wait(timeout=300) == 0, first.communicate()[1]
    names = sorted(p.name for p in (out / "shared").iterdir())
    assert names == sorted([MARKER_NAME, "linear-lqi.csv", "linear-lqr.csv",
                            "report.html", "scenario.resolved.yaml", "summary.json"])
    summary = json.loads((out / "shared" / "summary.json").read_text())
    assert summary["source"].endswith("a.yaml")
    assert sorted(p.name for p in out.iterdir()) == [".shared.lock", "shared"]  # no leftovers


def test_force_refuses_a_folder_flightsim_did_not_make(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    # --force used to delete any folder holding a summary.json (a src/ tree, notes, the
    # scenario being run).
    folder = tmp_path / "runs" / "shared"
    folder.mkdir(parents=True)
    files = {"summary.json": b"{}", "notes.txt": b"mine", "shared.yaml": b"name: x\n"}
    for name, data in files.items():
        (folder / name).write_bytes(data)
    path = scenario_file(tmp_path, "s")
    status = cli.main(["run", str(path), "--out", str(tmp_path / "runs"), "--force"])
    err = capsys.readouterr().err
    assert status == 2 and len(err.splitlines()) == 1
    assert f"was not made by flightsim (no {MARKER_NAME} file)" in err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == files


def test_a_forced_run_that_fails_keeps_the_old_results(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "runs"
    path = scenario_file(tmp_path, "s")
    assert cli.main(["run", str(path), "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in (out / "shared").iterdir()}
    calls = []
    real = onerun.fly

    def interrupted_second_run(*args, **kwargs):  # noqa: ANN002, ANN003
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(onerun, "fly", interrupted_second_run)
    status = cli.main(["run", str(path), "--out", str(out), "--force", "--jobs", "1"])
    capsys.readouterr()
    assert status == 130 and len(calls) == 2
    assert {p.name: p.read_bytes() for p in (out / "shared").iterdir()} == before
    assert sorted(p.name for p in out.iterdir()) == [".shared.lock", "shared"]


def _cpu_s(pid: int) -> float:
    """Return the CPU time ``pid`` has used, s (0 once it is gone; Linux /proc)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


#: CPU time after which a worker is flying its run, s: past its imports (~1.1 s, started
#: ahead of the feed) and its run's setup, well before the end of a 1500 s flight (~6 s).
_FLYING_CPU_S = 3.5


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_worker_fails_its_run_and_the_parent_finishes(tmp_path: Path) -> None:
    # With multiprocessing.Pool the parent waited forever for the dead worker's run.
    path = scenario_file(tmp_path, "s", duration_s=1500.0)
    proc = flightsim("run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "2")
    wait_for(lambda: bool(spawned_workers(proc.pid)))
    worker = spawned_workers(proc.pid)[0]
    wait_for(lambda: _cpu_s(worker) > _FLYING_CPU_S)
    os.kill(worker, signal.SIGKILL)
    killed = time.monotonic()
    out, err = proc.communicate(timeout=120)
    print(f"parent finished {time.monotonic() - killed:.1f} s after the kill")
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    runs = json.loads((tmp_path / "runs" / "shared" / "summary.json").read_text())["runs"]
    statuses = sorted((r["status"], r["reason"] or "") for r in runs)
    assert statuses[0] == ("completed", "")
    assert statuses[1][0] == "failed" and "worker process died" in statuses[1][1]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_worker_killed_before_it_took_a_run_fails_none(tmp_path: Path) -> None:
    # The worker is started ahead (parallel.prestart) and killed in its imports: its run goes
    # to a fresh worker (a pool broken before the task reached it made the feed thread die and
    # the parent wait forever).
    path = scenario_file(tmp_path, "s", duration_s=150.0)
    proc = flightsim("run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "2")
    wait_for(lambda: bool(spawned_workers(proc.pid)))
    os.kill(spawned_workers(proc.pid)[0], signal.SIGKILL)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    runs = json.loads((tmp_path / "runs" / "shared" / "summary.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["completed", "completed"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal")
def test_a_worker_dies_with_its_parent(tmp_path: Path) -> None:
    # A --jobs 2 parent killed with SIGKILL left its worker writing for ~4 s into the folder a
    # --force rerun had just made.
    path = scenario_file(tmp_path, "s", duration_s=2000.0)
    proc = flightsim("run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "2")
    wait_for(lambda: bool(spawned_workers(proc.pid)))
    worker = spawned_workers(proc.pid)[0]
    time.sleep(1.0)  # well inside its start-up or its flight
    proc.kill()
    proc.wait(timeout=30)
    wait_for(lambda: not alive(worker), timeout_s=10.0)


def _small_tmpfs(path: Path, size: str) -> bool:
    """Mount a tmpfs of ``size`` at ``path``; False where this runner may not mount."""
    path.mkdir()
    if not sys.platform.startswith("linux") or os.geteuid() != 0:
        return False
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True)
    return done.returncode == 0


def test_a_full_disk_fails_the_runs_cleanly(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    # Disk full during `run` ended with an OSError traceback, summary.json `finished: false`
    # and the remaining runs not flown.
    disk = tmp_path / "disk"
    if not _small_tmpfs(disk, "96k"):
        pytest.skip("needs root and tmpfs to make a small full disk")
    try:
        path = scenario_file(tmp_path, "s", duration_s=60.0)
        status = cli.main(["run", str(path), "--out", str(disk), "--jobs", "1"])
        captured = capsys.readouterr()
        assert status == 1
        assert "Traceback" not in captured.err
        summary = json.loads((disk / "shared" / "summary.json").read_text())
        assert summary["finished"] is True
        reasons = [(r["status"], r["reason"]) for r in summary["runs"]]
        assert reasons == [("failed", f"cannot write {n}.csv: No space left on device")
                           for n in ("linear-lqr", "linear-lqi")]
        assert not list((disk / "shared").glob(".*.tmp"))
    finally:
        subprocess.run(["umount", str(disk)], check=False)


def test_an_interrupt_after_a_csv_leaves_no_orphan_file(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    # Interrupted while its figures were drawn, a run's CSV stayed beside `timeseries: null`.
    def interrupted_figures(*args, **kwargs):  # noqa: ANN002, ANN003
        raise KeyboardInterrupt

    monkeypatch.setattr(onerun, "_run_figures", interrupted_figures)
    path = scenario_file(tmp_path, "s")
    doc = yaml.safe_load(path.read_text())
    path.write_text(yaml.safe_dump({**doc, "outputs": {"plots": True}}), encoding="utf-8")
    status = cli.main(["run", str(path), "--out", str(tmp_path / "runs"), "--jobs", "1"])
    capsys.readouterr()
    folder = tmp_path / "runs" / "shared"
    summary = json.loads((folder / "summary.json").read_text())
    assert status == 130
    assert [(r["status"], r["timeseries"]) for r in summary["runs"]] == [("interrupted", None)] * 2
    assert not list(folder.glob("*.csv")) and not list(folder.glob("*.png"))
