"""The documentation runs: every docs/examples/*.py script, and the python blocks of docs/api.md.

Each example runs as a script (``python docs/examples/<file>``) in a subprocess, in an empty
temporary folder with the Agg backend, and its output folder (``FLIGHTSIM_EXAMPLES_OUT``) in
that folder too, so nothing is written into the repository; it must exit 0 (each ends with
assertions of what it claims). The ```python fences of docs/api.md run in order as one session,
in an empty temporary folder (```text fences are not run).
"""

from __future__ import annotations

import linecache
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "docs" / "examples").glob("*.py"))
API_DOC = ROOT / "docs" / "api.md"

#: A fenced block opened by exactly ```python (its own line) and closed by ``` .
_PYTHON_BLOCK = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"
    env["FLIGHTSIM_PROGRESS"] = "0"
    return env


def test_there_are_examples() -> None:
    names = [p.name for p in EXAMPLES]
    for required in ("01_build_and_fly.py", "02_faults_and_estimates.py", "03_run_folder.py"):
        assert required in names


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(script: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    env = {**_env(), "FLIGHTSIM_EXAMPLES_OUT": str(out)}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, (f"{script.name} exited {done.returncode}\n"
                                  f"--- stdout\n{done.stdout}\n--- stderr\n{done.stderr}")
    # nothing but the output folder in the working folder: the examples write only there
    assert sorted(p.name for p in tmp_path.iterdir()) in ([], ["out"])


def api_blocks() -> list[str]:
    """Return the ```python blocks of docs/api.md, in order."""
    return _PYTHON_BLOCK.findall(API_DOC.read_text(encoding="utf-8"))


def test_api_doc_has_blocks() -> None:
    blocks = api_blocks()
    assert len(blocks) >= 10
    text = API_DOC.read_text(encoding="utf-8")
    # every fence is ```python, ```text or a closing one: no block is silently skipped
    fences = re.findall(r"^```(\S*)", text, re.MULTILINE)
    assert set(fences) <= {"python", "text", ""}
    assert fences.count("python") == len(blocks)


def test_api_doc_blocks_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("FLIGHTSIM_PROGRESS", "0")
    namespace: dict[str, object] = {"__name__": "__api_doc__"}
    for i, block in enumerate(api_blocks()):
        name = f"docs/api.md[block {i}]"
        # register the source so that a failing assert's traceback shows its line
        linecache.cache[name] = (len(block), None, block.splitlines(keepends=True), name)
        code = compile(block, name, "exec")
        exec(code, namespace)
