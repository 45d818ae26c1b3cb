"""Search the weightings the thesis may have used for Table 2.3 (issue 19, item 4).

    python benchmarks/thesis_table_2_3_search.py [--all-cvs]

Table 2.3 prints the integral-action MPC's closed-loop poles for N_p = 5, 10 and 30 on a model
whose open loop is the §4.2.6 reduced lateral model at dT = 0.05 s (its four open-loop poles
reproduce to three decimals). §2.7 says N_c = 1 and names no weights; Table 2.1 uses N_c = 2
(0.10 s); Table 5.10 has Q = R = I, Table 5.12 Q_lat = diag(150, 150), R = I. This scans
Q = diag(q₁, q₂) and R = diag(1, r₂) on a log grid (only the ratio of Q to R matters), N_c 1 and
2, the thesis's CVs (β, φ) — with ``--all-cvs`` every pair of the four states — and prints, for
each N_p alone and for the three together with one weighting, the weighting whose closed-loop
poles come nearest the printed ones (worst printed pole's distance, max(|Δ re|, |Δ im|); 5e-4
would be three-figure agreement). ``tests/test_thesis_status.py`` records the outcome.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

from controllers.mpc import IntegralMPC
from controllers.mpc.model import discretize
from flightsim.plants.library import load_model, to_si

TABLE_2_3 = {
    5: (0.911 + 0.15j, 0.911 - 0.15j, 0.966 + 0.14j, 0.966 - 0.14j),
    10: (0.966 + 0.151j, 0.966 - 0.151j, 0.653 + 0.222j, 0.653 - 0.222j),
    30: (0.782 + 0.115j, 0.782 - 0.115j, 0.021 + 0j, 0.889 + 0j),
}
Q_GRID = np.logspace(-2, 3, 16)
R_GRID = np.logspace(-2, 2, 9)


def worst_distance(z: np.ndarray, printed: tuple[complex, ...]) -> float:
    """Largest, over the printed poles, distance to the nearest computed pole (max norm)."""
    return max(float(np.min(np.maximum(np.abs((z - p).real), np.abs((z - p).imag))))
               for p in printed)


def main() -> None:
    """Print the best weightings found."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--all-cvs", action="store_true", help="every pair of states as CVs")
    args = parser.parse_args()
    m = to_si(load_model("reduced_lateral"))
    A, B = discretize(m.A, m.B, 0.05)
    pairs = list(itertools.combinations(range(4), 2)) if args.all_cvs else [None]
    best: dict[object, tuple[float, str]] = {}
    for cvs, n_c, q1, q2, r2 in itertools.product(pairs, (1, 2), Q_GRID, Q_GRID, R_GRID):
        H = m.H if cvs is None else np.eye(4)[list(cvs)]
        Q, R = np.diag([q1, q2]), np.diag([1.0, r2])
        label = (f"CVs {m.cvs if cvs is None else tuple(m.states[i] for i in cvs)}, N_c {n_c}, "
                 f"Q diag({q1:.3g}, {q2:.3g}), R diag(1, {r2:.3g})")
        scores = {}
        for n_p, printed in TABLE_2_3.items():
            mpc = IntegralMPC(A, B, m.C, H, n_p=n_p, n_c=n_c, Q=Q, R=R, dT=0.05)
            scores[n_p] = worst_distance(mpc.closed_loop_eigenvalues, printed)
        for key, value in (*scores.items(), ((n_c, "all"), max(scores.values()))):
            if value < best.get(key, (np.inf, ""))[0]:
                best[key] = (value, label)
    for key, (value, label) in sorted(best.items(), key=lambda kv: str(kv[0])):
        print(f"{str(key):<12} worst printed pole off by {value:.4f}: {label}")


if __name__ == "__main__":
    main()
