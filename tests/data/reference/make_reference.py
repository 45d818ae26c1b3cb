"""Regenerate ``helix_faults_every_1s.npz``, the main job's reference run (see the test).

    python -m flightsim run scenarios/helix_faults.yaml --no-plots --out /tmp/ref --force
    python tests/data/reference/make_reference.py /tmp/ref/helix_faults

Every 100th row (1 s) of each of the four CSVs: ``{run}__columns`` (the CSV's columns after
``t_s``), ``{run}__rows`` (row indices) and ``{run}__data`` (t_s and the columns at those rows),
with ``run`` the run name with ``_`` for ``-``. Only regenerate on a deliberate change of the
main job's flight, and say in the commit what changed and by how much.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from flightsim.results.csv import read_history_csv

RUNS = ("jsbsim-empc", "jsbsim-impc", "linear-empc", "linear-impc")
EVERY = 100


def main(folder: Path) -> None:
    """Write the reference file beside this script from the run folder ``folder``."""
    arrays: dict[str, np.ndarray] = {}
    for run in RUNS:
        history = read_history_csv(folder / f"{run}.csv")
        rows = np.arange(0, history.t_s.size, EVERY)
        key = run.replace("-", "_")
        arrays[f"{key}__columns"] = np.array(history.columns)
        arrays[f"{key}__rows"] = rows
        arrays[f"{key}__data"] = np.column_stack([history.t_s, history.data])[rows]
    np.savez_compressed(Path(__file__).with_name("helix_faults_every_1s.npz"), **arrays)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
