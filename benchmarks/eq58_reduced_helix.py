"""Why the reduced-order helix flies better without eq. 58 (issue 19, item 5).

``scenarios/thesis_reduced_helix_faults.yaml`` (the thesis's §4.2.6 models, linear plant): its
efficient MPC with the thesis's eq. 58 reconfiguration ends with a larger altitude error than
the same controller without it. This script flies the efficient MPC of that file in variants
that each change one thing — the reconfiguration law (none, eq. 58, eq58_loe, scaled), which
inputs it acts on, the observer bank's ε (the file's 10 × the thesis's, or the thesis's own) and
its D (the thesis's printed, or the DARE's) — and prints, per variant, the mission metrics and
what the elevator did after the fault: the share of the time at its position limit, the mean
extra deflection eq. 58 asked for (U_prev − Û_f) and how much of it the limit let through.

Usage::

    python benchmarks/eq58_reduced_helix.py [--jobs 2]

(about 25 s per variant on one core).
"""

from __future__ import annotations

import argparse
import copy
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

FAULT_S = 97.5
LIMIT_RAD = 0.4363


def _base() -> dict[str, Any]:
    """Return the shipped scenario as a plain mapping, with only its efficient MPC."""
    from flightsim.resources import scenario_file
    from flightsim.scenario.fields import read_yaml

    doc = copy.deepcopy(read_yaml(scenario_file("thesis_reduced_helix_faults")))
    doc["controllers"] = [c for c in doc["controllers"] if c["name"] == "empc"]
    doc["outputs"] = {"plots": False}
    return doc


def _variant(name: str) -> dict[str, Any]:
    """Return the scenario of one variant (see VARIANTS)."""
    doc = _base()
    lon = doc["controllers"][0]["longitudinal"]
    lat = doc["controllers"][0]["lateral"]
    if name == "no reconfiguration":
        for loop in (lon, lat):
            loop.pop("reconfiguration"), loop.pop("reconfigure_inputs")
    elif name in ("eq58_loe", "scaled"):
        lon["reconfiguration"] = lat["reconfiguration"] = name
    elif name == "eq. 58 on the aileron only":
        lon.pop("reconfiguration"), lon.pop("reconfigure_inputs")
    elif name == "eq. 58 on the elevator only":
        lat.pop("reconfiguration"), lat.pop("reconfigure_inputs")
    elif name == "eq. 58, thesis's ε":
        lon["estimator"] = {**lon["estimator"], "epsilon": [0.5, 750.0]}
        lat["estimator"] = {**lat["estimator"], "epsilon": [250.0, 2050.0]}
    elif name == "eq. 58, DARE's L and D":
        for loop in (lon, lat):
            loop["estimator"] = {k: v for k, v in loop["estimator"].items() if k not in "LD"}
    elif name in ("eq. 58, elevator limits ×2", "no reconfiguration, elevator limits ×2"):
        doc["limits"]["elevator"] = {**doc["limits"]["elevator"], "min": -2 * LIMIT_RAD,
                                     "max": 2 * LIMIT_RAD}
        if name.startswith("no"):
            for loop in (lon, lat):
                loop.pop("reconfiguration"), loop.pop("reconfigure_inputs")
    elif name == "no reconfiguration, no faults":
        for loop in (lon, lat):
            loop.pop("reconfiguration"), loop.pop("reconfigure_inputs")
        doc["faults"] = []
    elif name != "eq. 58 (shipped)":
        raise ValueError(name)
    doc["name"] = "eq58_study"
    return doc


VARIANTS = ("eq. 58 (shipped)", "no reconfiguration", "eq58_loe", "scaled",
            "eq. 58 on the elevator only", "eq. 58 on the aileron only",
            "eq. 58, thesis's ε", "eq. 58, DARE's L and D", "eq. 58, elevator limits ×2",
            "no reconfiguration, elevator limits ×2", "no reconfiguration, no faults")


def fly(name: str) -> dict[str, Any]:
    """Fly one variant and return its row of the table."""
    import flightsim

    doc = _variant(name)
    flight = flightsim.simulate(doc, plant="linear", controller="empc")
    s = flight.summary
    t = flight.t_s
    after = t >= FAULT_S
    pos = flight["pos_elevator"] if "pos_elevator" in flight else flight["u_elevator"]
    limit = float(doc["limits"]["elevator"]["max"])  # symmetric limits
    theta_err = flight["theta_rad"][after] - flight["sp_theta_rad"][after]
    late = t >= FAULT_S + 20.0
    est, true = flight["loe_est_elevator"][late], flight["loe_true_elevator"][late]
    return {
        "variant": name, "status": s.status.value,
        "path_rms_m": s.path_error_m.rms if s.path_error_m else float("nan"),
        "alt_max_m": s.altitude_error_m.max if s.altitude_error_m else float("nan"),
        "at_upper": float(np.mean(pos[after] >= limit - 1e-6)),
        "at_lower": float(np.mean(pos[after] <= -limit + 1e-6)),
        "elev_mean_rad": float(np.mean(pos[after])),
        "theta_rms_rad": float(np.sqrt(np.mean(theta_err ** 2))),
        "f_hat_err_max": float(np.max(np.abs(est - true))),
    }


def _table(rows: list[dict[str, Any]]) -> str:
    head = (f"{'variant':<40} {'status':<10} {'path RMS':>9} {'alt max':>8} "
            f"{'δe at +/− limit':>16} {'mean δe':>8} {'θ err RMS':>10} {'max|f̂e−f|':>10}")
    lines = [head, "-" * len(head)]
    for r in rows:
        shares = f"{100 * r['at_upper']:.1f} / {100 * r['at_lower']:.1f} %"
        lines.append(f"{r['variant']:<40} {r['status']:<10} {r['path_rms_m']:>7.1f} m "
                     f"{r['alt_max_m']:>6.1f} m {shares:>16} {r['elev_mean_rad']:>8.4f} "
                     f"{r['theta_rms_rad']:>10.4f} {r['f_hat_err_max']:>10.3f}")
    return "\n".join(lines)


def main() -> None:
    """Fly every variant and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            rows = list(pool.map(fly, VARIANTS))
    else:
        rows = [fly(v) for v in VARIANTS]
    print("efficient MPC on scenarios/thesis_reduced_helix_faults.yaml (linear plant, §4.2.6 "
          "models); elevator and aileron −50 % at 97.5 s; δe (absolute, rad) and θ error over "
          "97.5–195 s, f̂ from 117.5 s")
    print(_table(rows))


if __name__ == "__main__":
    main()
