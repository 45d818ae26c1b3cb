"""Check that the results quoted in docs/results.md still come out of their commands.

A checked result in docs/results.md is a ``console`` block after a ``<!-- check: KIND -->``
comment: ``$ `` lines are the commands (run from an empty temporary folder, ``flightsim`` as
``python -m flightsim``; shipped scenarios by name), the other lines what they print. The
printed text is compared as doctest compares (whitespace runs equal, ``...`` matches anything:
wall-clock times and real-time factors are written as ``...``), so a changed figure fails.

KIND ``fast`` blocks (seconds each) run in the test suite (``tests/test_results_doc.py``);
``slow`` ones (minutes: flights of the whole helix, campaigns) run here with ``--all``;
``main-job`` is the main job's run table, checked against the flight the suite already makes
(``tests/test_helix_main_job.py``) and here with ``--all``.

Usage::

    python benchmarks/check_results.py            # the fast blocks
    python benchmarks/check_results.py --all      # every block (about 10 minutes)
"""

from __future__ import annotations

import argparse
import doctest
import os
import re
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results.md"

_BLOCK = re.compile(r"<!-- check: (?P<kind>[\w-]+) -->\s*\n```console\n(?P<body>.*?)```",
                    re.DOTALL)
_FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@dataclass(frozen=True)
class Block:
    """One checked console block: its kind, commands, expected output and line in the file."""

    kind: str
    commands: tuple[str, ...]
    expected: str
    line: int

    @property
    def name(self) -> str:
        """A short name for messages: the file line and the first command."""
        return f"results.md:{self.line}: {self.commands[0]}"


def blocks(text: str) -> list[Block]:
    """Return the checked console blocks of a markdown text, in order."""
    found = []
    for match in _BLOCK.finditer(text):
        lines = match["body"].splitlines()
        commands = tuple(line[2:] for line in lines if line.startswith("$ "))
        expected = "\n".join(line for line in lines if not line.startswith("$ ")) + "\n"
        if not commands:
            raise ValueError(f"results.md:{text.count(chr(10), 0, match.start()) + 1}: a "
                             "checked block without a `$ ` command")
        found.append(Block(match["kind"], commands, expected,
                           text.count("\n", 0, match.start()) + 1))
    return found


def output_of(commands: tuple[str, ...], folder: Path) -> str:
    """Run ``commands`` in ``folder`` as a user would and return what they print on stdout."""
    env = {**os.environ, "FLIGHTSIM_PROGRESS": "0", "COLUMNS": "100"}
    printed = []
    for command in commands:
        argv = shlex.split(command)
        if argv[0] == "flightsim":
            argv = [sys.executable, "-m", "flightsim", *argv[1:]]
        elif argv[0] == "python":
            argv = [sys.executable, *argv[1:]]
        proc = subprocess.run(argv, cwd=folder, env=env, capture_output=True, text=True,
                              check=False, timeout=3600)
        printed.append(proc.stdout)
    return "".join(printed)


def mismatch(block: Block, got: str) -> str | None:
    """Return a doctest-style difference of ``got`` against the block, or None when it matches."""
    checker = doctest.OutputChecker()
    if checker.check_output(block.expected, got, _FLAGS):
        return None
    example = doctest.Example(" ; ".join(block.commands), block.expected)
    return checker.output_difference(example, got, _FLAGS | doctest.REPORT_NDIFF)


def check(block: Block) -> str | None:
    """Run one block's commands in a fresh folder; return the difference or None."""
    with tempfile.TemporaryDirectory(prefix="flightsim-results-") as folder:
        return mismatch(block, output_of(block.commands, Path(folder)))


def main(argv: list[str] | None = None) -> int:
    """Check the fast blocks (or every block with ``--all``); exit 1 on any mismatch."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--all", action="store_true", help="also the slow and main-job blocks")
    args = parser.parse_args(argv)
    todo = [b for b in blocks(RESULTS.read_text(encoding="utf-8"))
            if args.all or b.kind == "fast"]
    failed = 0
    for block in todo:
        diff = check(block)
        print(f"{'ok  ' if diff is None else 'FAIL'} {block.name}")
        if diff is not None:
            failed += 1
            print(diff)
    print(f"{len(todo) - failed} of {len(todo)} checked blocks match their commands")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
