"""The output folder of a scenario run: its file names, its safety checks and the exit status."""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path

from flightsim.errors import FlightsimError
from flightsim.results.summary import RunSummary
from flightsim.sim.status import RunStatus

#: Exit statuses: all runs completed / any diverged or failed / bad input (nothing flown).
EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT = 0, 1, 2

RESOLVED_NAME = "scenario.resolved.yaml"
SUMMARY_NAME = "summary.json"
REFERENCE_NAME = "reference.csv"


class OutputFolderError(FlightsimError):
    """An output folder that cannot be used (it exists without --force, or is not a run folder)."""


def exit_status(runs: Sequence[RunSummary]) -> int:
    """Return 0 when every run completed, else 1."""
    ok = all(r.status is RunStatus.COMPLETED for r in runs)
    return EXIT_OK if ok else EXIT_RUN_FAILED


def prepare_output_folder(folder: Path, *, force: bool) -> Path:
    """Create an empty output folder; an existing one is refused, or replaced with ``force``.

    Only a folder that looks like a run folder (it holds summary.json or the resolved scenario)
    or an empty one is replaced, so a mistyped ``--out`` cannot delete unrelated files.
    """
    if folder.exists() or folder.is_symlink():
        if not force:
            raise OutputFolderError(f"output folder {folder} already exists; pass --force "
                                    "(force=True) to replace it, or choose another --out")
        if not folder.is_dir() or folder.is_symlink():
            raise OutputFolderError(f"{folder} exists and is not a folder; not replacing it")
        is_run = (folder / SUMMARY_NAME).exists() or (folder / RESOLVED_NAME).exists()
        if not is_run and any(folder.iterdir()):
            raise OutputFolderError(f"{folder} is not a flightsim run folder (no {SUMMARY_NAME}); "
                                    "not replacing it")
        shutil.rmtree(folder)
    try:
        folder.mkdir(parents=True)
    except OSError as exc:
        raise OutputFolderError(f"cannot create output folder {folder}: {exc.strerror}") from None
    return folder
