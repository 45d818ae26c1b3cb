"""AFTI F-16 (§5.1.3): Table 5.7's horizons given to the five CVs in every order (issue 19, item 4).

    python benchmarks/afti_horizon_orders.py [--no-fly]

As printed (θ 0.15, u 1.15, φ 6.00, β 0.10, r 1.00 s) the efficient MPC's closed loop has a pole
at |z| = 1.031. This computes the spectral radius of all 120 assignments of the five values
(``EfficientMPC``, Table 5.7's Q and R, dT 0.01 s), then flies every stable one on
``scenarios/thesis_afti_coupled.yaml``'s tail-×20 run (the dual active set, exact, so that QP
stalls do not blur the comparison) and scores it on the thesis's description of Figs.
5.10-5.11: "the performance is good for θ, β with little to no overshoot" (overshoot < 5 % on
both steps), φ "steady state tracking is good however there is a large overshoot" (steady-state
error within 10 % of the step, overshoot > 20 %), "a large overshoot for r" (its largest |r|),
u "very minimal" (largest |Δu|). Measured: no assignment tracks θ (steady-state error ≥ 0.89
of its 0.04 rad step in all 49: the model's steady state for Δθ 0.04 rad at Δu = 0 needs the
flaperons at −0.373 rad, at their 0.3752 rad limit, which the efficient MPC without integral
action does not find), so θ's and β's steady-state errors are printed, not required. It takes
a few minutes; ``tests/test_thesis_status.py`` records the outcome.
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from controllers.mpc import EfficientMPC
from flightsim.onerun import fly_run, summary_of
from flightsim.plants.library import load_model, to_si
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_setups

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "thesis_afti_coupled.yaml"
PRINTED = (0.15, 1.15, 6.0, 0.10, 1.0)
Q = np.diag([50.0, 538.1955, 50.0, 50.0, 50.0])


def radii() -> dict[tuple[float, ...], float]:
    """Spectral radius of the closed loop for every assignment of the printed horizons."""
    m = to_si(load_model("afti_f16_coupled"))
    out = {}
    for perm in itertools.permutations(PRINTED):
        mpc = EfficientMPC(m.A, m.B, m.C, m.H, horizons_s=list(perm), Q=Q, R=np.eye(6), dT=0.01)
        out[perm] = float(np.max(np.abs(mpc.closed_loop_eigenvalues)))
    return out


def fly(horizons: tuple[float, ...], folder: Path) -> dict[str, Any]:
    """Fly the tail-×20 run with ``horizons``; return the quantities the thesis describes."""
    doc = yaml.safe_load(SCENARIO.read_text(encoding="utf-8"))
    run = next(c for c in doc["controllers"] if c["name"] == "empc-tail-x20")
    run["loop"].update(horizons_s=list(horizons), solver="active_set")
    run["loop"].pop("solver_options", None)
    doc["controllers"] = [run]
    path = folder / "afti.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    scenario = load_scenario(path)
    flown = fly_run(scenario, build_setups(scenario)[PlantKind.LINEAR], scenario.controllers[0],
                    PlantKind.LINEAR)
    summary = summary_of(scenario, flown)
    if flown.record is None:
        return {"status": summary.status.value}
    h = flown.record.history
    cvs = ("theta_rad", "beta_rad", "phi_rad")
    steps = {cv: summary.step_response.get(cv, ()) for cv in cvs}
    overshoot = {cv: max((s.overshoot_pct or 0.0) for s in steps[cv]) for cv in cvs}
    # steady-state error relative to the step, worst of the two steps
    error = {cv: max(abs(s.steady_state_error) / abs(s.setpoint_to - s.setpoint_from)
                     for s in steps[cv]) for cv in cvs}
    return {"status": summary.status.value, "overshoot_pct": overshoot, "error": error,
            "r_peak": float(np.max(np.abs(h["r_radps"]))),
            "u_peak": float(np.max(np.abs(h["u_mps"] - h["sp_u_mps"])))}


def matches(result: dict[str, Any]) -> bool:
    """Whether a flight fits the thesis's description (module notes)."""
    if result["status"] != "completed":
        return False
    o, e = result["overshoot_pct"], result["error"]
    # θ is left out of the tracking test: no assignment tracks it (module notes)
    return o["theta_rad"] < 5.0 and o["beta_rad"] < 5.0 and o["phi_rad"] > 20.0 \
        and e["phi_rad"] < 0.1


def main() -> None:
    """Print the stable assignments and the ones that fit the description."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-fly", action="store_true", help="only the spectral radii")
    args = parser.parse_args()
    rho = radii()
    stable = sorted((r, p) for p, r in rho.items() if r < 1.0)
    print(f"as printed (theta, u, phi, beta, r) = {PRINTED}: rho {rho[PRINTED]:.4f}")
    print(f"{len(stable)} of {len(rho)} assignments stable; most stable rho {stable[0][0]:.5f}")
    if args.no_fly:
        return
    with tempfile.TemporaryDirectory() as tmp:
        flown = [(r, p, fly(p, Path(tmp))) for r, p in stable]
    fits = [x for x in flown if matches(x[2])]
    print(f"{len(fits)} fit the description (*); every stable one, by worst steady-state error:")
    done = [x for x in flown if x[2]["status"] == "completed"]
    for r, p, res in sorted(done, key=lambda x: max(x[2]["error"].values())):
        o, e = res["overshoot_pct"], res["error"]
        print(f"{'*' if matches(res) else ' '} {p}  rho {r:.5f}  overshoot theta "
              f"{o['theta_rad']:.1f} beta {o['beta_rad']:.1f} phi {o['phi_rad']:.1f} %  steady "
              f"error theta {e['theta_rad']:.3f} beta {e['beta_rad']:.3f} phi {e['phi_rad']:.3f}"
              f"  |r| max {res['r_peak']:.3f} rad/s  |du| max {res['u_peak']:.4f} m/s")
    for r, p, res in flown:
        if res["status"] != "completed":
            print(f"  {p}  rho {r:.5f}  {res['status']}")

if __name__ == "__main__":
    main()
