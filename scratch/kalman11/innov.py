"""Fly one run of a scenario in memory and print each Kalman filter's innovation statistics.

python scratch/kalman11/innov.py SCENARIO PLANT CONTROLLER SEED
"""

import sys

import numpy as np

from flightsim.onerun import fly_run
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_setups
from flightsim.sim import estimated

rec: dict[int, list] = {}
orig = estimated.EstimatedLaw.step


def step(self, x, z, u):  # noqa: D103
    out = orig(self, x, z, u)
    rec.setdefault(id(self), []).append((self.last.innovation.copy(), self.last.nis,
                                         self.last.d_hat.copy(), x.copy(), self.last.x_hat.copy()))
    return out


estimated.EstimatedLaw.step = step
path, plant, ctrl, seed = sys.argv[1:5]
sc = load_scenario(path)
setups = build_setups(sc)
spec = next(c for c in sc.controllers if c.name == ctrl)
flown = fly_run(sc, setups[PlantKind(plant)], spec, PlantKind(plant), seed=int(seed))
print(flown.record.status, flown.record.reason, flown.record.event_time_s)
np.set_printoptions(precision=4, suppress=False, linewidth=160)
for loop in flown.controller.loops:
    e = loop.estimated
    r = rec[id(e)]
    inn = np.array([a[0] for a in r])
    nis = np.array([a[1] for a in r])
    d = np.array([a[2] for a in r])
    x = np.array([a[3] for a in r])
    xh = np.array([a[4] for a in r])
    S = e.kalman.S
    print(loop.name, "states", loop.state_index, "NIS mean", nis.mean())
    print("  innovation std      ", inn.std(0))
    print("  innovation mean     ", inn.mean(0))
    print("  sqrt(diag S)        ", np.sqrt(np.diag(S)))
    print("  sqrt(diag R)        ", np.sqrt(np.diag(e.kalman.R)))
    print("  meas - x_hat std    ", (x - xh).std(0))
    print("  x_hat step std      ", np.diff(xh, axis=0).std(0))
    print("  meas step std       ", np.diff(x, axis=0).std(0))
    print("  d_hat last, range   ", d[-1], d.min(0), d.max(0))
