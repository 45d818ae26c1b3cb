"""OS failures end in one line and an exit status, never a traceback (issue 16, class 6).

Each case is a real ``python -m flightsim`` process: an output path that cannot be written,
the cache folder pointing at a file, a reader that closes the pipe, a terminal that cannot
print UTF-8, SIGTERM while the imports load. (A full disk: tests/test_output_folder.py.)
"""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and paths")


def flightsim(*args: str, env: dict[str, str] | None = None, **kwargs) -> subprocess.Popen[str]:  # noqa: ANN003
    full = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.Popen([sys.executable, "-m", "flightsim", *args], cwd=ROOT, env=full,
                            stdout=kwargs.pop("stdout", subprocess.PIPE),
                            stderr=subprocess.PIPE, text=True, **kwargs)


def one_line(proc: subprocess.Popen[str]) -> tuple[int, str]:
    _, err = proc.communicate(timeout=300)
    assert "Traceback" not in err, err
    assert len(err.splitlines()) == 1, err
    return proc.returncode, err.strip()


@pytest.fixture()
def a_file(tmp_path: Path) -> Path:
    path = tmp_path / "plain.txt"
    path.write_text("not a folder\n")
    return path


def test_unwritable_outputs_exit_2_with_one_line(a_file: Path) -> None:
    # linearize --out and stability --plot into a path that cannot be made: tracebacks before.
    cases = [("linearize", "--out", str(a_file / "lin.json")),
             ("stability", "thesis_f16_longitudinal", "--plot", str(a_file / "poles.png"))]
    procs = [flightsim(*args) for args in cases]
    for args, proc in zip(cases, procs, strict=True):
        status, err = one_line(proc)
        assert status == 2, (args, err)
        assert err == f"error: {args[-1]}: Not a directory", err


def test_a_cache_that_is_a_file_exits_2(a_file: Path) -> None:
    status, err = one_line(flightsim("trim", env={"FLIGHTSIM_CACHE": str(a_file)}))
    assert status == 2
    assert err == (f"error: {a_file}: the cache folder (FLIGHTSIM_CACHE or the user cache) is a "
                   "file, not a folder")


def test_a_closed_pipe_ends_quietly() -> None:
    # `flightsim trim --json | head` ended in a BrokenPipeError traceback.
    read, write = os.pipe()
    os.close(read)  # the reader has gone before anything is written
    proc = flightsim("trim", "--json", stdout=write)
    os.close(write)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 128 + signal.SIGPIPE
    assert err == ""


def test_a_terminal_without_utf8_prints_the_table(tmp_path: Path) -> None:
    # The run table's "—" raised UnicodeEncodeError after every file was written.
    proc = flightsim("run", "lqr_linear_thesis", "--out", str(tmp_path), "--no-plots",
                     env={"PYTHONIOENCODING": "ascii"})
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    assert "linear  lqr         completed             ?" in out


@pytest.mark.parametrize("delay_s", [0.3, 0.8, 1.5, 2.5])
def test_sigterm_while_starting_up_is_clean(tmp_path: Path, delay_s: float) -> None:
    # SIGTERM can land in a C extension's import (numpy, scipy, jsbsim): no traceback, exit
    # 143 (or killed by the signal before the handler is installed), nothing half-written.
    proc = flightsim("run", "helix_faults", "--out", str(tmp_path), "--no-plots")
    time.sleep(delay_s)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert "Traceback" not in err, err
    assert proc.returncode in (143, -signal.SIGTERM), (proc.returncode, err)
    assert not list(tmp_path.rglob("*.tmp")) and not list(tmp_path.rglob(".*.tmp"))


def test_a_library_warning_is_one_line(tmp_path: Path) -> None:
    # A scipy warning reached stderr as Python prints it: the message, then the source line.
    # Here one is raised inside a real `validate` process (loading the scenario warns).
    program = (
        "import sys, warnings, scipy.linalg\n"
        "import flightsim.scenario as sc\n"
        "from flightsim import cli\n"
        "real = sc.load_scenario\n"
        "def load(*a, **k):\n"
        "    warnings.warn('Ill-conditioned matrix (rcond=1e-17):\\n  result may not be "
        "accurate.', scipy.linalg.LinAlgWarning, stacklevel=1)\n"
        "    return real(*a, **k)\n"
        "sc.load_scenario = load\n"
        "sys.exit(cli.main(['validate', 'lqr_linear_thesis']))\n")
    script = tmp_path / "warn.py"
    script.write_text(program, encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines() == [
        "warning: LinAlgWarning: Ill-conditioned matrix (rcond=1e-17): result may not be "
        "accurate. (warn.py:6)"]


def test_trim_json_into_head_prints_the_start_without_a_traceback(tmp_path: Path) -> None:
    # the issue's own pipeline: a reader that takes 10 bytes and goes
    err = tmp_path / "err.txt"
    proc = subprocess.run(
        ["bash", "-c", f"set -o pipefail; {shlex.quote(sys.executable)} -m flightsim trim "
                       f"--json 2>{shlex.quote(str(err))} | head -c 10"],
        capture_output=True, text=True, check=False, timeout=300)
    assert proc.stdout.startswith("{") and len(proc.stdout) == 10
    assert proc.returncode in (0, 128 + signal.SIGPIPE)  # SIGPIPE only if head left first
    assert "Traceback" not in err.read_text() and err.read_text() == ""
