"""Figures as objects: every kind returns a Figure and writes nothing; save_figure writes them."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from matplotlib.figure import Figure
from test_flight_plots import bare_flight, reference, synthetic_flight

from flightsim.plots import KINDS, figure, required_columns, save_figure
from flightsim.plots import flight as fp
from flightsim.plots.poles import plot_poles, poles_figure
from flightsim.plots.run import plot_run, run_figure
from flightsim.plots.scenario import figure_tasks, run_figure_tasks, run_tasks, scenario_tasks
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import F16_LIMITS
from flightsim.sim.status import RunStatus
from flightsim.tools.stability import LoopStability, Pole

ROOT = Path(__file__).resolve().parent.parent
MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF-", ".svg": b"<?xml"}
CVS = ["airspeed_mps", "theta_rad", "beta_rad", "phi_rad"]
SURFACES = ["throttle", "elevator", "aileron", "rudder"]


def filtered_flight() -> TimeHistory:
    t = np.arange(0.0, 10.0, 0.01)
    u = np.where(t >= 1.0, 0.8, 0.0)
    truth = np.where(t >= 2.0, -0.2, 0.0)
    return TimeHistory(t_s=t, names=("ma_u_throttle", "ma_uf_throttle", "loe_true_throttle"),
                       data=np.column_stack([u, (1.0 + truth) * u, truth]))


def visible_axes(fig: Figure) -> list[Any]:
    return [ax for ax in fig.axes if ax.get_visible()]


def line_labels(ax: Any) -> list[str]:
    return [line.get_label() for line in ax.get_lines()]


def suptitle(fig: Figure) -> str:
    return fig.get_suptitle()


# kind -> (history, options, number of visible axes)
CASES: dict[str, tuple[Any, dict[str, Any], int]] = {
    "run": (synthetic_flight, {}, 4 + 4 + 3),  # CVs, inputs, alt/alpha/q
    "overview": (synthetic_flight, {"cvs": ["theta_rad"], "limits": F16_LIMITS}, 1 + 4 + 4),
    "cvs": (synthetic_flight, {"cv_limits": {"phi_rad": (-0.5, 0.5)}}, 4),
    "inputs": (synthetic_flight, {"dt_s": 0.01, "limits": F16_LIMITS}, 12),  # +detail
    "loe": (synthetic_flight, {}, 4),
    "filtered-inputs": (filtered_flight, {}, 1),
    "path": (synthetic_flight, {"reference_points_m": reference()}, 3),  # + 2 error panels
    "ground-track": (synthetic_flight, {"reference_points_m": reference()}, 2),  # + error
    "altitude": (synthetic_flight, {"reference_points_m": reference()}, 2),
}


def test_every_kind_has_a_case():
    assert set(CASES) == set(KINDS)


@pytest.mark.parametrize("kind", list(CASES))
def test_each_kind_returns_a_titled_figure_and_writes_nothing(kind, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    make, options, n_axes = CASES[kind]
    fig = figure(kind, make(), title=f"the {kind}", **options)
    assert isinstance(fig, Figure)
    assert len(visible_axes(fig)) == n_axes
    assert suptitle(fig) == f"the {kind}"
    for ax in visible_axes(fig):
        assert ax.get_lines()
    assert list(tmp_path.iterdir()) == []


def test_lines_are_labelled(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    h = synthetic_flight()
    cvs = visible_axes(figure("cvs", h, cv_limits={"phi_rad": (-0.5, 0.5)}))
    assert [ax.get_ylabel() for ax in cvs] == [fp.axis_label(c) for c in CVS]
    assert line_labels(cvs[0])[:2] == ["flown", "setpoint"]
    assert "limit" in line_labels(cvs[3])
    # angles in degrees: φ's limit line of ±0.5 rad is drawn at ±28.6°
    limit_y = sorted(line.get_ydata()[0] for line in cvs[3].get_lines()
                     if line.get_color() == "tab:red" and line.get_linestyle() == "--")
    np.testing.assert_allclose(limit_y, [-np.degrees(0.5), np.degrees(0.5)], rtol=1e-12)

    run = visible_axes(figure("run", h))
    assert [ax.get_ylabel() for ax in run[:4]] == [r"$V_T$ [m/s]", r"$\theta$ [deg]",
                                                   r"$\beta$ [deg]", r"$\phi$ [deg]"]
    assert line_labels(run[4])[:2] == ["command $u$ (solid)", "surface position (dashed)"]
    assert run[-1].get_xlabel() == "time [s]"

    inputs = visible_axes(figure("inputs", h, dt_s=0.01))
    assert line_labels(inputs[0])[:2] == ["command $u$ (solid)", "surface position (dashed)"]
    assert "position limits" in line_labels(inputs[0])
    assert inputs[2].get_legend_handles_labels()[1][0] == r"increment per step $\Delta u$"

    path = figure("path", h, reference_points_m=reference()).axes[0]
    assert {"aircraft", "reference"} <= set(line_labels(path))
    track = figure("ground-track", h, reference_points_m=reference()).axes[0]
    assert {"aircraft", "reference", "start", "last waypoint"} <= set(line_labels(track))
    alt = visible_axes(figure("altitude", h, reference_points_m=reference()))
    assert alt[1].get_ylabel() == "$e_h$ [m] (altitude error)"
    loe = visible_axes(figure("loe", h))
    assert r"estimate $\hat{f}$" in line_labels(loe[1])
    assert list(tmp_path.iterdir()) == []


def test_unknown_kind_lists_the_kinds():
    with pytest.raises(ValueError, match="unknown figure kind 'bogus'") as err:
        figure("bogus", synthetic_flight())
    for kind in KINDS:
        assert kind in str(err.value)
    with pytest.raises(ValueError, match="bogus"):
        required_columns("bogus", synthetic_flight())


@pytest.mark.parametrize(("kind", "options", "missing"), [
    ("path", {}, "north_m, east_m, alt_m"),
    ("ground-track", {}, "north_m, east_m"),
    ("altitude", {}, "alt_m"),
    ("loe", {}, "loe_true_<surface>"),
    ("filtered-inputs", {}, "ma_u_<surface>"),
    ("cvs", {"cvs": ["theta_rad", "alt_m"]}, "alt_m"),
    ("run", {"cvs": ["theta_rad", "q_radps"]}, "q_radps, sp_q_radps"),
    ("run", {"limits": F16_LIMITS.select(["elevator", "rudder"])},
     "u_rudder"),
])
def test_a_missing_column_is_named(kind, options, missing):
    with pytest.raises(ValueError, match=f"'{kind}' needs columns the history lacks: {missing}$"):
        figure(kind, bare_flight(), **options)


def test_a_history_without_any_column_of_a_kind_says_so():
    empty = TimeHistory(t_s=np.arange(3.0), names=("alt_m",), data=np.zeros((3, 1)))
    for kind in ("run", "cvs", "inputs"):
        with pytest.raises(ValueError, match="needs columns"):
            figure(kind, empty)
    assert required_columns("altitude", empty) == []
    assert figure("cvs", bare_flight()).axes  # the bare run has one CV pair


@pytest.mark.parametrize("suffix", [".png", ".pdf", ".svg", ".PNG"])
def test_save_figure_writes_the_format_of_the_suffix(tmp_path, suffix):
    fig = figure("cvs", bare_flight(), title="t")
    path = save_figure(fig, tmp_path / "sub" / f"cvs{suffix}")
    assert path == tmp_path / "sub" / f"cvs{suffix}"
    data = path.read_bytes()
    assert data.startswith(MAGIC[suffix.lower()])
    if suffix == ".svg":
        assert b"<svg" in data[:2000]
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary left


def test_save_figure_refuses_an_unknown_suffix(tmp_path):
    fig = figure("cvs", bare_flight())
    with pytest.raises(ValueError, match=r"'\.xyz'.*\.png, \.pdf, \.svg"):
        save_figure(fig, tmp_path / "cvs.xyz")
    with pytest.raises(ValueError, match="no suffix"):
        save_figure(fig, tmp_path / "cvs")
    assert list(tmp_path.iterdir()) == []


def test_png_is_150_dpi_and_the_wrappers_write_the_same_picture(tmp_path):
    h = synthetic_flight()
    a = fp.plot_cvs(h, tmp_path / "a.png", title="t")
    b = save_figure(fp.cvs_figure(h, title="t"), tmp_path / "b.png")
    assert a.read_bytes() == b.read_bytes()
    fig = fp.cvs_figure(h)
    width, height = (fig.get_size_inches() * 150).round().astype(int)
    png = a.read_bytes()
    assert int.from_bytes(png[16:20], "big") == width
    assert int.from_bytes(png[20:24], "big") == height


def test_plot_run_takes_a_controller_or_names(tmp_path):
    h = synthetic_flight()
    limits = F16_LIMITS.select(list(SURFACES))
    controller = SimpleNamespace(cvs=("airspeed_mps", "theta_rad"))
    assert plot_run(h, controller, limits, tmp_path / "a.png", title="t") is None
    plot_run(h, ["airspeed_mps", "theta_rad"], limits, tmp_path / "b.png", title="t")
    save_figure(run_figure(h, controller.cvs, limits, title="t"), tmp_path / "c.png")
    pictures = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert pictures["a.png"] == pictures["b.png"] == pictures["c.png"]
    assert pictures["a.png"].startswith(MAGIC[".png"])
    fig = run_figure(h, ["theta_rad"], F16_LIMITS.select(["elevator"]))
    assert len(visible_axes(fig)) == 1 + 1 + 4  # theta, elevator, alt/airspeed/alpha/q


def test_poles_figure_and_plot(tmp_path):
    results = [LoopStability("empc", "loop", "m", "efficient", 0.01, "N_p = 1 s",
                             (Pole(0.999 + 0.0j, 0.01), Pole(0.5 + 0.2j, 0.01)),
                             (Pole(0.98 + 0.01j, 0.01), Pole(0.98 - 0.01j, 0.01)))]
    fig = poles_figure(results, "poles")
    assert len(visible_axes(fig)) == 1 and suptitle(fig) == "poles"
    assert len(fig.axes[0].child_axes) == 1  # the whole unit circle as an inset
    two = [results[0], replace(results[0], controller="impc")]
    axes = visible_axes(poles_figure(two))
    assert len(axes) == 2  # one panel per loop, not every controller on one
    for ax in axes:  # the zoom is square in data units and on the page
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert x1 - x0 == pytest.approx(y1 - y0, rel=1e-12)
        assert ax.get_aspect() == 1.0
    assert "impc" in axes[1].get_title() and "0.9801, stable" in axes[1].get_title()
    assert list(tmp_path.iterdir()) == []
    path = plot_poles(results, tmp_path / "p.png", title="poles")
    assert path.read_bytes().startswith(MAGIC[".png"])


def _scenario() -> SimpleNamespace:
    controllers = (SimpleNamespace(name="empc", type="empc", dt_s=0.01),
                   SimpleNamespace(name="impc", type="impc", dt_s=0.05))
    return SimpleNamespace(name="s", guidance=object(), controllers=controllers,
                           plants=("jsbsim", "linear"), limits=F16_LIMITS,
                           faults=(SimpleNamespace(t_s=5.0, surface="elevator"),))


def test_scenario_tasks_take_plain_data(tmp_path):
    h = synthetic_flight()
    scenario = _scenario()
    tasks = run_figure_tasks(scenario, tmp_path, "linear-impc", h)
    plain = run_tasks(tmp_path, "linear-impc", h, guided=True, dt_s=0.05, limits=F16_LIMITS)
    assert [Path(a[1]).name for _, a, _ in tasks] == ["linear-impc-cvs.png",
                                                      "linear-impc-inputs.png",
                                                      "linear-impc-loe.png"]
    assert [(f, a, k["dt_s"]) for f, a, k in tasks if "dt_s" in k] == \
        [(f, a, k["dt_s"]) for f, a, k in plain if "dt_s" in k]
    runs = [SimpleNamespace(name=f"{p}-{c}", status=RunStatus.COMPLETED)
            for p in ("jsbsim", "linear") for c in ("empc", "impc")]
    histories = {r.name: h for r in runs}
    after = figure_tasks(scenario, tmp_path, runs, histories, reference())
    names = [Path(a[-1] if f is fp.plot_overlay else a[1]).name for f, a, _ in after]
    assert names == ["path_3d.png", "ground_track.png", "altitude.png",
                     "overlay-empc-linear-vs-jsbsim.png", "overlay-impc-linear-vs-jsbsim.png",
                     "overlay-jsbsim-empc-vs-impc.png", "overlay-linear-empc-vs-impc.png"]
    again = scenario_tasks("s", tmp_path, runs, histories, reference(),
                           controllers=[("empc", "empc"), ("impc", "impc")],
                           plants=["jsbsim", "linear"])
    assert [a[-1] for _, a, _ in again] == [a[-1] for _, a, _ in after]
    assert figure_tasks(SimpleNamespace(**{**vars(scenario), "guidance": None}), tmp_path, runs,
                        histories, reference()) == []
    assert list(tmp_path.iterdir()) == []


def test_plots_import_neither_the_scenario_package_nor_the_controller():
    code = ("import sys, flightsim.plots, flightsim.plots.flight, flightsim.plots.run, "
            "flightsim.plots.poles, flightsim.plots.scenario, flightsim.plots.save\n"
            "bad = [m for m in sys.modules if m.startswith(('flightsim.scenario', "
            "'flightsim.sim.controller'))]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_importing_the_package_does_not_import_matplotlib():
    code = "import sys, flightsim.plots\nassert 'matplotlib' not in sys.modules\n"
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def _fault_lines(ax: Any) -> list[float]:
    return [float(line.get_xdata()[0]) for line in ax.get_lines()
            if line.get_linestyle() == "-." and line.get_color() == "tab:red"]


@pytest.mark.parametrize("kind", ["run", "cvs", "inputs", "loe", "altitude"])
def test_the_fault_time_is_marked_on_every_time_axis(kind):
    h = synthetic_flight()  # elevator and aileron lose half their effectiveness at 97.5 s
    fig = figure(kind, h, reference_points_m=reference()) if kind == "altitude" \
        else figure(kind, h)
    panels = [ax for ax in visible_axes(fig) if ax.get_xlabel() == "time [s]"
              or ax.get_shared_x_axes().get_siblings(ax)]
    assert panels and all(_fault_lines(ax) == [97.5] for ax in panels)
    texts = [t.get_text() for ax in panels for t in ax.texts]
    assert " fault: elevator, aileron" in texts
    assert len(fig.legends) == 1  # one legend for the figure, below its panels
    assert not any(ax.get_legend() for ax in fig.axes)
    fig.canvas.draw()  # the legend sits below every panel: it covers no data
    top_of_legend = fig.legends[0].get_window_extent().y1
    assert all(top_of_legend <= ax.get_window_extent().y0 for ax in visible_axes(fig))
