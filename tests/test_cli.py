"""The command line: every subcommand listed, exit statuses 0 / 2, one-line errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from flightsim import cli
from flightsim.resources import scenarios_dir

SUBCOMMANDS = ("run", "sweep", "scenarios", "trim", "linearize", "qp-check", "stability",
               "validate", "replay")
LQR_ONLY = scenarios_dir() / "lqr_linear_thesis.yaml"


def test_help_lists_every_subcommand():
    proc = subprocess.run([sys.executable, "-m", "flightsim", "--help"], capture_output=True,
                          text=True, check=False, timeout=60)
    assert proc.returncode == 0
    for name in SUBCOMMANDS:
        assert f"    {name}" in proc.stdout, name
    registered = set(cli.build_parser()._subparsers._group_actions[0].choices)  # noqa: SLF001
    assert registered == set(SUBCOMMANDS)  # nothing registered without being listed here


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_each_subcommand_has_help(name, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([name, "--help"])
    assert exc.value.code == 0
    assert "usage:" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [[], ["no-such-command"], ["stability"], ["qp-check"],
                                  ["stability", "x.yaml", "--bogus"]],
                         ids=["none", "unknown", "stability-no-file", "qp-check-no-file",
                              "unknown-option"])
def test_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert "usage:" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["stability", "qp-check"])
def test_missing_file_exits_2_with_one_line(command, tmp_path, capsys):
    assert cli.main([command, str(tmp_path / "missing.yaml")]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("error: ") and captured.err.count("\n") == 1
    assert captured.out == ""


def test_stability_without_an_mpc_exits_2(capsys):
    assert cli.main(["stability", str(LQR_ONLY)]) == 2
    err = capsys.readouterr().err
    assert "no MPC controller" in err and err.count("\n") == 1


def test_stability_of_a_scenario_with_mpcs_exits_0(monkeypatch, capsys):
    from controllers.mpc import EfficientMPC
    from flightsim.tools import stability
    mpc = EfficientMPC([[-0.5]], [[1.0]], [[1.0]], [[1.0]], horizons_s=[1.0], Q=[[1.0]],
                       R=[[1.0]], dT=0.05)
    result = stability.analyse(mpc, controller="empc", loop="loop", model="scalar")
    monkeypatch.setattr(stability, "scenario_stability", lambda path: [result])
    assert cli.main(["stability", "x.yaml"]) == 0
    out = capsys.readouterr().out
    assert "empc (efficient, N_p = 1 s)" in out and "closed loop" in out


def test_validate_accepts_a_shipped_scenario_and_refuses_a_broken_one(tmp_path):
    good = subprocess.run([sys.executable, "-m", "flightsim", "validate",
                           "scenarios/lqr_altitude_step.yaml"], capture_output=True, text=True,
                          check=False, timeout=60)
    assert good.returncode == 0 and "valid scenario 'lqr_altitude_step'" in good.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nduration_s: 10\nplants: [linear]\ncontrollers: []\nsetpiont: {}\n")
    proc = subprocess.run([sys.executable, "-m", "flightsim", "validate", str(bad)],
                          capture_output=True, text=True, check=False, timeout=60)
    assert proc.returncode == 2
    assert "setpiont" in proc.stderr and "Traceback" not in proc.stderr
    assert not list(tmp_path.glob("runs*"))


def test_version_prints_the_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    import flightsim

    with pytest.raises(SystemExit) as stop:
        cli.main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"flightsim {flightsim.__version__}"


def test_scenarios_lists_and_copies_the_shipped_files(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    shipped = sorted(p.name for p in scenarios_dir().glob("*.yaml"))
    assert cli.main(["scenarios"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()[:len(shipped)]]
    assert sorted(f"{name}.yaml" for name in listed) == shipped
    assert cli.main(["scenarios", "--copy", str(tmp_path / "mine")]) == 0
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == shipped
    (tmp_path / "mine" / "helix.yaml").write_text("# my edits\n")
    capsys.readouterr()
    assert cli.main(["scenarios", "--copy", str(tmp_path / "mine")]) == 2  # never overwritten
    assert "already exist" in capsys.readouterr().err
    assert (tmp_path / "mine" / "helix.yaml").read_text() == "# my edits\n"


def test_a_bare_name_is_a_shipped_scenario_unless_a_file_has_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["validate", "lqr_linear_thesis"]) == 0
    assert "valid scenario 'lqr_linear_thesis'" in capsys.readouterr().out
    (tmp_path / "lqr_linear_thesis").write_text("name: [")  # a local file of that name wins
    assert cli.main(["validate", "lqr_linear_thesis"]) == 2
    assert "YAML error" in capsys.readouterr().err
    assert cli.main(["validate", "no_such_scenario"]) == 2


def _help(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as stop:
        cli.main([*argv, "--help"])
    assert stop.value.code == 0
    return capsys.readouterr().out


def test_every_help_text_is_plain_words(capsys: pytest.CaptureFixture[str]) -> None:
    # --help used to print the module docstring's reStructuredText (``...``, :mod:`...`)
    commands = list(cli.build_parser()._subparsers._group_actions[0].choices)  # type: ignore[union-attr]
    assert {"run", "sweep", "trim", "stability"} <= set(commands)
    for argv in ([], *([c] for c in commands)):
        text = _help(argv, capsys)
        assert "``" not in text and ":mod:" not in text and ":func:" not in text, argv
        assert "usage:" in text and len(text.splitlines()) > 3, argv
    assert "Exit status: 0 success" in _help([], capsys)
    assert "Fly every plant x controller" in _help(["run"], capsys)


def test_help_names_the_command_the_user_typed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "argv", ["/venv/bin/flightsim"])
    assert cli.build_parser().prog == "flightsim"
    monkeypatch.setattr(sys, "argv", ["/src/flightsim/__main__.py"])
    assert cli.build_parser().prog == "python -m flightsim"
