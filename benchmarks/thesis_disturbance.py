"""Thesis §5.1.2 with disturbance and noise: ŵ against w, and the offset with and without it.

Flies ``scenarios/thesis_f16_lateral_disturbance.yaml`` (three controllers: no observer, a plain
Kalman filter, the disturbance observer with the eq. 49 correction) and the thesis's "Perfect"
case (the same flight with a zero-mean disturbance: its noise kept, its mean removed), then
prints

* the disturbance estimate against the injected disturbance on each target: the error of ŵ
  against w's mean over the flight (mean and RMS after ``--settle`` s), against w itself
  and ŵ averaged over 1 s against w averaged over the same window (w's per-sample noise is white:
  no filter can follow it), and the time ŵ first reaches 90 % of w's mean;
* the offsets over the last 20 s: ψ − ψ_ref, φ − φ_sp and β, per run, on the thesis's noisy
  flight and on noise-free 120 s flights (w's mean only), where the steady offset is exact;

and writes the figure (ŵ and w on p, ψ, φ and β of the four runs) to ``--figure``.

Usage::

    python benchmarks/thesis_disturbance.py [--figure PNG] [--settle S]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import flightsim
from flightsim.plots.save import save_figure
from flightsim.scenario import scenario_to_dict
from flightsim.sim.history import TimeHistory

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "thesis_f16_lateral_disturbance.yaml"
DEG = 180.0 / math.pi
#: The window of the averages (ŵ's noise and w's), seconds.
WINDOW_S = 1.0
#: The steady-state window: the last this many seconds.
STEADY_S = 20.0
#: Length of the noise-free flights that measure the steady offsets, s.
NOISE_FREE_S = 120.0


def fly(perfect: bool, noise_free: bool = False) -> dict[str, TimeHistory]:
    """Fly every controller of the scenario.

    ``perfect``: w with its mean removed (the first controller only). ``noise_free``: no
    sensor noise, w without its noise, :data:`NOISE_FREE_S` long (the steady offsets).
    """
    doc = scenario_to_dict(flightsim.load_scenario(SCENARIO))
    if perfect:
        for d in doc["disturbances"]:
            d["value"] = 0.0
        doc["controllers"] = doc["controllers"][:1]
    if noise_free:
        for d in doc["disturbances"]:
            d["std"] = 0.0
        doc["disturbances"] = [d for d in doc["disturbances"] if d["value"]]
        doc["noise"] = {"type": "white", "measurement_std": {}}
        doc["duration_s"] = NOISE_FREE_S
    runs = {}
    for c in doc["controllers"]:
        flight = flightsim.simulate(doc, "linear", c["name"])
        runs[("perfect" if perfect else c["name"])] = flight.history
    return runs


def moving_mean(y: np.ndarray, n: int) -> np.ndarray:
    """Return the trailing mean of ``n`` samples (shorter at the start)."""
    c = np.cumsum(np.insert(y, 0, 0.0))
    idx = np.arange(1, y.size + 1)
    lo = np.maximum(idx - n, 0)
    return (c[idx] - c[lo]) / (idx - lo)


def estimate_rows(h: TimeHistory, settle_s: float) -> list[str]:
    """Return one table row per disturbance target the history estimates."""
    t = h.t_s
    n = max(1, int(round(WINDOW_S / float(t[1] - t[0]))))
    rows = []
    for name in h.names:
        if not name.startswith("dhat_"):
            continue
        target = name.removeprefix("dhat_")
        w, w_hat = np.asarray(h[f"dist_{target}"]), np.asarray(h[name])
        mean = float(np.mean(w))
        after = t >= settle_s
        err = w_hat[after] - mean
        err_avg = moving_mean(w_hat, n)[after] - moving_mean(w, n)[after]
        reached = np.flatnonzero(w_hat * np.sign(mean) >= 0.9 * abs(mean))
        rise = float(t[reached[0]]) if reached.size else math.nan
        rows.append(f"{target:<14} {mean:>9.4f} {float(np.mean(err)):>+10.4f} "
                    f"{float(np.sqrt(np.mean(err**2))):>9.4f} "
                    f"{float(np.sqrt(np.mean(err_avg**2))):>9.4f} {rise:>8.2f}")
    return rows


def offsets(h: TimeHistory) -> tuple[float, float, float]:
    """Return the mean ψ − ψ_ref, φ − φ_sp and β over the last :data:`STEADY_S`, degrees."""
    t = h.t_s
    late = t >= t[-1] - STEADY_S
    psi = np.asarray(h["psi_rad"]) - np.asarray(h["sp_psi_rad"])
    phi = np.asarray(h["phi_rad"]) - np.asarray(h["sp_phi_rad"])
    return (float(np.mean(psi[late])) * DEG, float(np.mean(phi[late])) * DEG,
            float(np.mean(np.asarray(h["beta_rad"])[late])) * DEG)


def figure(runs: dict[str, TimeHistory]) -> Figure:
    """Return ŵ against w on p, and ψ, φ, β of every run."""
    fig = Figure(figsize=(11.0, 10.0))
    FigureCanvasAgg(fig)
    axes = fig.subplots(4, 1, sharex=True)
    dob = runs["empc-dob"]
    t = dob.t_s
    n = int(round(WINDOW_S / float(t[1] - t[0])))
    w = np.asarray(dob["dist_rate_p_radps"]) * DEG
    axes[0].plot(t, w, color="0.75", linewidth=0.4, label="injected $w$ (per-sample noise)")
    axes[0].plot(t, moving_mean(w, n), color="k", linewidth=1.0,
                 label=f"$w$, {WINDOW_S:g} s mean")
    axes[0].plot(t, np.asarray(dob["dhat_rate_p_radps"]) * DEG, color="tab:blue",
                 linewidth=0.8, label=r"$\hat{w}$ (empc-dob)")
    axes[0].set_ylabel("rolling disturbance\non p [deg/s²]")
    axes[0].set_ylim(-12.0, 6.0)
    colours = {"perfect": "tab:green", "empc": "tab:red", "empc-kf": "tab:orange",
               "empc-dob": "tab:blue", "empc-dob-target": "tab:purple"}
    for name, h in runs.items():
        kw = {"color": colours[name], "linewidth": 1.0, "label": name}
        axes[1].plot(h.t_s, np.asarray(h["psi_rad"]) * DEG, **kw)
        axes[2].plot(h.t_s, np.asarray(h["phi_rad"]) * DEG, **kw)
        axes[3].plot(h.t_s, np.asarray(h["beta_rad"]) * DEG, **kw)
    axes[1].plot(t, np.asarray(dob["sp_psi_rad"]) * DEG, "k--", linewidth=0.8,
                 label=r"$\psi_\mathrm{ref}$")
    axes[1].set_ylim(26.0, 32.0)
    axes[1].set_ylabel(r"$\psi$ [deg] (zoom)")
    axes[2].set_ylabel(r"$\phi$ [deg]")
    axes[3].set_ylabel(r"$\beta$ [deg]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", ncols=3)
    fig.suptitle("Thesis §5.1.2 with disturbance and noise: disturbance observer "
                 "(Figs. 5.6-5.7)", fontsize=11)
    fig.tight_layout()
    return fig


def main() -> None:
    """Fly, print the two tables, write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--figure", type=Path,
                        default=ROOT / "docs" / "figures" / "thesis_f16_lateral_disturbance.png")
    parser.add_argument("--settle", type=float, default=1.0,
                        help="ŵ's errors are taken after this time, s (default 1)")
    args = parser.parse_args()
    runs = {**fly(perfect=True), **fly(perfect=False)}
    print("disturbance estimate (empc-dob), target unit per second; errors after "
          f"{args.settle:g} s")
    print(f"{'target':<14} {'mean w':>9} {'mean err':>10} {'RMS err':>9} "
          f"{'RMS 1s':>9} {'90% at s':>8}")
    for line in estimate_rows(runs["empc-dob"], args.settle):
        print(line)
    print()
    quiet = {**fly(perfect=True, noise_free=True), **fly(perfect=False, noise_free=True)}
    for title, table in ((f"the thesis's run (noise): mean over the last {STEADY_S:g} s, deg",
                          runs),
                         (f"steady offsets without noise ({NOISE_FREE_S:g} s flights, w's mean "
                          f"only): mean over the last {STEADY_S:g} s, deg", quiet)):
        print(title)
        print(f"{'run':<16} {'psi-ref':>9} {'phi-sp':>9} {'beta':>9}")
        for name, h in table.items():
            psi, phi, beta = offsets(h)
            print(f"{name:<16} {psi:>+9.3f} {phi:>+9.3f} {beta:>+9.3f}")
        print()
    save_figure(figure(runs), args.figure)
    shown = args.figure.relative_to(ROOT) if args.figure.is_relative_to(ROOT) else args.figure
    print(f"wrote {shown}")


if __name__ == "__main__":
    main()
