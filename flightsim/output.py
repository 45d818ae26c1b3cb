"""The output folder of a scenario run: its file names, its safety checks and the exit status."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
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


#: The file that says flightsim made a folder: only such a folder is replaced by ``--force``.
MARKER_NAME = ".flightsim-run"


def lock_path(folder: Path) -> Path:
    """Return the lock file of run folder ``folder``: ``.<name>.lock`` beside it.

    Beside, not inside: the folder itself is created, replaced and renamed under the lock.
    """
    return folder.parent / f".{folder.name}.lock"


@contextmanager
def claimed_output_folder(folder: Path, *, force: bool) -> Iterator[Path]:
    """Hold ``folder`` for one run: exclusively, and never losing what it held to a failed run.

    Yields the folder to write into. A new folder is made in place. With ``force`` an existing
    run folder (one holding :data:`MARKER_NAME`) is left untouched while the new results are
    written into a hidden folder beside it, and swapped in when the run returns; an exception
    or interrupt instead removes the new folder and leaves the old results as they were.

    Raises
    ------
    OutputFolderError
        The folder is held by another flightsim process (its pid named), exists without
        ``force``, is not a folder, or holds no marker; or it cannot be created. Nothing is
        written or deleted then.
    """
    with _folder_lock(folder):
        replacing = _check_replaceable(folder, force=force)
        target = folder.parent / f".{folder.name}.incoming-{os.getpid()}" if replacing else folder
        if replacing and target.exists():  # left by a process of this pid that was killed
            shutil.rmtree(target)
        _make(target)
        try:
            yield target
        except BaseException:
            if replacing:
                shutil.rmtree(target, ignore_errors=True)
            raise
        if replacing:
            _swap_in(target, folder)


def _make(folder: Path) -> None:
    try:
        folder.mkdir(parents=True)
        (folder / MARKER_NAME).write_text(
            json.dumps({"made_by": "flightsim", "pid": os.getpid()}) + "\n", encoding="utf-8")
    except OSError as exc:
        raise OutputFolderError(f"cannot create output folder {folder}: "
                                f"{exc.strerror or exc}") from None


def _check_replaceable(folder: Path, *, force: bool) -> bool:
    """Return whether ``folder`` exists and may be replaced; raise if it may not be used."""
    if not (folder.exists() or folder.is_symlink()):
        return False
    if not force:
        raise OutputFolderError(f"output folder {folder} already exists; pass --force "
                                "(force=True) to replace it, or choose another --out")
    if not folder.is_dir() or folder.is_symlink():
        raise OutputFolderError(f"{folder} exists and is not a folder; not replacing it")
    if not (folder / MARKER_NAME).is_file():
        if not any(folder.iterdir()):
            return True
        raise OutputFolderError(f"{folder} was not made by flightsim (no {MARKER_NAME} file); "
                                "not replacing it: delete it yourself or choose another --out")
    return True


def _swap_in(new: Path, folder: Path) -> None:
    """Replace ``folder`` by ``new``: two renames, then the old folder deleted."""
    old = folder.parent / f".{folder.name}.replaced-{os.getpid()}"
    try:
        folder.rename(old)
        new.rename(folder)
    except OSError as exc:
        if old.exists() and not folder.exists():
            old.rename(folder)
        raise OutputFolderError(f"cannot replace {folder} with the new results in {new}: "
                                f"{exc.strerror or exc}") from None
    shutil.rmtree(old, ignore_errors=True)


@contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    """Hold an exclusive advisory lock (flock) on ``folder``'s lock file; refuse if taken."""
    path = lock_path(folder)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise OutputFolderError(f"cannot create output folder {folder}: "
                                f"{exc.strerror or exc}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
            raise OutputFolderError(f"output folder {folder} is in use by flightsim process "
                                    f"{holder}; wait for it or choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            os.ftruncate(fd, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
