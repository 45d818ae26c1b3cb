"""The command outputs quoted in docs/results.md still come out of their commands."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _checker() -> ModuleType:
    spec = importlib.util.spec_from_file_location("check_results",
                                                  ROOT / "benchmarks" / "check_results.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


CHECK = _checker()
BLOCKS = CHECK.blocks(CHECK.RESULTS.read_text(encoding="utf-8"))


def test_the_results_hold_checked_blocks_of_every_kind() -> None:
    kinds = {b.kind for b in BLOCKS}
    assert {"fast", "main-job"} <= kinds and kinds <= {"fast", "slow", "main-job"}


def test_a_changed_figure_fails_and_an_elided_time_does_not() -> None:
    text = "<!-- check: fast -->\n```console\n$ flightsim x\nrms 89.1 m  ...\n```\n"
    (block,) = CHECK.blocks(text)
    assert block.commands == ("flightsim x",) and block.expected == "rms 89.1 m  ...\n"
    assert CHECK.mismatch(block, "rms   89.1 m  6.2x real time\n") is None
    assert CHECK.mismatch(block, "rms 89.2 m  6.2x real time\n") is not None
    assert CHECK.mismatch(block, "rms 89.1\n") is not None


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.kind == "fast"],
                         ids=lambda b: b.commands[0])
def test_a_fast_block_matches_its_command(block: object) -> None:
    diff = CHECK.check(block)
    assert diff is None, diff
