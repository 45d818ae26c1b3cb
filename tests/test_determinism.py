"""Determinism: one scenario and seed give byte-identical CSVs; every random draw is seeded by it.

The CSVs are compared across separate ``python -m flightsim run`` processes (with different
``PYTHONHASHSEED``s, so nothing may depend on set or dict-of-hash order), on both plants, with
sensor noise on several signals. The seeding rule is checked twice: statically (no module uses
NumPy's global ``RandomState``, the stdlib ``random`` or an unseeded ``default_rng()``) and while
a scenario flies (every generator that draws was created with the scenario's seed).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim.api import run_scenario_file

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("flightsim", "controllers", "guidance")

AIRCRAFT_DOC: dict[str, Any] = {
    "name": "noisy",
    "duration_s": 3.0,
    "plants": ["jsbsim", "linear"],
    "aircraft": {"trim": {"altitude_m": 3048.0, "airspeed_mps": 152.4}},
    "controllers": [{
        "name": "lqr", "type": "lqr", "dt_s": 0.02,
        "longitudinal": {"cvs": ["airspeed_mps", "alt_m"], "Q": [1, 0, 100, 400, 0.01],
                         "R": [100, 900]},
        "lateral": {"Q": [1000, 400, 10, 10, 1], "R": [400, 400]},
    }],
    "setpoints": {"alt_m": [[0, 0], [1, 5]]},
    "noise": {"measurement_std": {"alt_m": 0.5, "airspeed_mps": 0.1, "phi_rad": 1e-3,
                                  "q_radps": 1e-3}},
    "outputs": {"plots": False},
}

MPC_DOC: dict[str, Any] = {
    "name": "noisy-mpc",
    "duration_s": 4.0,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "controllers": [{"name": "empc", "type": "empc", "dt_s": 0.01,
                     "loop": {"cvs": ["h_m", "v_mps"], "horizons_s": [1.5, 2.0],
                              "Q": [10.7639, 527.4312], "R": [20, 50]}}],
    "setpoints": {"v_mps": [[0, 0], [0.5, 3.048]], "h_m": [[0, 0], [1, 30.48]]},
    "noise": {"measurement_std": {"h_m": 0.3, "v_mps": 0.05}},
    "limits": {"elevator": {"rate_max_per_s": 0.5}},
    "outputs": {"plots": False},
}


def write(tmp_path: Path, doc: dict[str, Any], seed: int, name: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({**doc, "seed": seed}), encoding="utf-8")
    return path


def csv_bytes(folder: Path) -> dict[str, bytes]:
    files = {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv"))}
    assert files, f"no CSV in {folder}"
    return files


def test_one_seed_gives_the_same_bytes_across_processes(tmp_path: Path) -> None:
    runs = [("a", 11, "1"), ("b", 11, "2"), ("c", 12, "1")]  # (out, seed, PYTHONHASHSEED)
    procs = []
    for out, seed, hash_seed in runs:
        path = write(tmp_path, AIRCRAFT_DOC, seed, f"s{out}")
        env = {**os.environ, "PYTHONHASHSEED": hash_seed, "PYTHONPATH": os.pathsep.join(
            p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)}
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "flightsim", "run", str(path), "--out", str(tmp_path / out),
             "--no-plots"], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True))
    for proc in procs:
        _, err = proc.communicate(timeout=180)
        assert proc.returncode == 0, err
    a, b, c = (csv_bytes(tmp_path / out / "noisy") for out, _, _ in runs)
    assert set(a) == {"jsbsim-lqr.csv", "linear-lqr.csv"}
    assert a == b
    for name in a:  # another seed: other noise on every plant
        assert a[name] != c[name], name
    resolved = [(tmp_path / out / "noisy" / "scenario.resolved.yaml").read_bytes()
                for out in ("a", "b")]
    assert resolved[0] == resolved[1]


def test_jsbsim_bytes_do_not_depend_on_jobs_or_run_order(tmp_path: Path) -> None:
    # Each process reused its JSBSim plant through reset(), which is not bit-identical to a
    # plant just loaded: the second JSBSim run in a process differed by ~1e-11 (issue 16), so
    # --jobs 1 (both runs in one process) and --jobs 2 (one each) wrote different bytes.
    doc = {**AIRCRAFT_DOC, "plants": ["jsbsim"], "duration_s": 4.0,
           "controllers": [AIRCRAFT_DOC["controllers"][0],
                           {**AIRCRAFT_DOC["controllers"][0], "name": "lqr2", "dt_s": 0.04}]}
    flipped = {**doc, "controllers": doc["controllers"][::-1]}  # the other run flown first
    files = {}
    for out, d, jobs in (("one", doc, "1"), ("two", doc, "2"), ("flipped", flipped, "1")):
        path = write(tmp_path, d, 3, out)
        assert run_scenario_file(path, tmp_path / out, plots=False, jobs=int(jobs)) == 0
        files[out] = csv_bytes(tmp_path / out / "noisy")
    assert set(files["one"]) == {"jsbsim-lqr.csv", "jsbsim-lqr2.csv"}
    assert files["one"] == files["two"] == files["flipped"]


def test_one_seed_gives_the_same_bytes_with_qp_solves(tmp_path: Path) -> None:
    texts = []
    for i, seed in enumerate((5, 5, 6)):
        path = write(tmp_path, MPC_DOC, seed, f"m{i}")
        assert run_scenario_file(path, tmp_path / f"out{i}", plots=False) == 0
        texts.append(csv_bytes(tmp_path / f"out{i}" / "noisy-mpc"))
    assert texts[0] == texts[1]
    assert texts[0]["linear-empc.csv"] != texts[2]["linear-empc.csv"]
    header = texts[0]["linear-empc.csv"].split(b"\n", 1)[0].decode().split(",")
    assert "qp_iter_loop" in header  # the QP path ran


# --- every random draw comes from a generator seeded by the scenario --------------------------

#: NumPy random names that do not touch the global RandomState.
SEEDED_API = {"default_rng", "Generator", "SeedSequence", "BitGenerator", "PCG64", "PCG64DXSM",
              "Philox", "SFC64", "MT19937"}


def _random_uses(source: str) -> list[str]:
    """Return the uses of unseeded randomness in one module's source."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [f"import {a.name}" for a in node.names if a.name == "random"]
        elif isinstance(node, ast.ImportFrom):
            if node.module == "random":
                found.append("from random import ...")
            if node.module == "numpy.random":
                found += [f"from numpy.random import {a.name}" for a in node.names
                          if a.name not in SEEDED_API]
        elif isinstance(node, ast.Attribute) and node.attr not in SEEDED_API:
            base = node.value
            if (isinstance(base, ast.Attribute) and base.attr == "random"
                    and isinstance(base.value, ast.Name) and base.value.id in {"np", "numpy"}):
                found.append(f"np.random.{node.attr}")
        elif (isinstance(node, ast.Call) and not node.args and not node.keywords
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "default_rng"):
            found.append("default_rng() without a seed")
    return found


def test_no_module_uses_unseeded_randomness() -> None:
    offenders = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            uses = _random_uses(path.read_text(encoding="utf-8"))
            if uses:
                offenders[str(path.relative_to(ROOT))] = uses
    assert not offenders


@pytest.mark.parametrize("source", [
    "import random", "from random import gauss", "import numpy as np\nnp.random.seed(1)",
    "import numpy as np\nx = np.random.standard_normal(3)",
    "from numpy.random import normal", "import numpy as np\nr = np.random.default_rng()",
])
def test_the_static_check_finds_unseeded_randomness(source: str) -> None:
    assert _random_uses(source)


def test_every_generator_that_draws_is_seeded_by_the_scenario(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    made: list[tuple[Any, np.random.Generator]] = []
    real = np.random.default_rng

    def recording(seed: Any = None) -> np.random.Generator:
        rng = real(seed)
        made.append((seed, rng))
        return rng

    def forbidden(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("a draw from NumPy's global RandomState")

    monkeypatch.setattr(np.random, "default_rng", recording)
    for name in ("seed", "random", "rand", "randn", "normal", "standard_normal", "uniform",
                 "randint", "choice", "shuffle", "permutation"):
        monkeypatch.setattr(np.random, name, forbidden)
    seed = 987654321
    path = write(tmp_path, AIRCRAFT_DOC, seed, "rng")
    assert run_scenario_file(path, tmp_path / "out", plots=False) == 0
    drew = [s for s, rng in made
            if rng.bit_generator.state != real(s).bit_generator.state]
    assert drew, "no generator drew: the noise was not applied"
    assert all(s == seed for s in drew), drew
