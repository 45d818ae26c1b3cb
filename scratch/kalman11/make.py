"""Write the issue-11 item-1 experiment scenarios (helix_faults_turbulence with a Kalman filter).

python scratch/kalman11/make.py NAME DURATION SEEDS PLANTS [key=value ...]
e.g. python scratch/kalman11/make.py kf_20s 20 1 jsbsim
Keys: kf=0 (no filter) or kf={yaml flow mapping} for both loops, kf_lon=, kf_lat= per loop,
solver=..., controllers=empc,impc, bank=0 (no observer bank), faults_at=T, diagnosis=...,
sensors=0, turb=0|light|moderate
"""

import sys
from pathlib import Path

import yaml

here = Path(__file__).parent
base = yaml.safe_load((here / "../../scenarios/helix_faults_turbulence.yaml").read_text())
name, duration, seeds, plants = sys.argv[1:5]
opts = dict(a.split("=", 1) for a in sys.argv[5:])
base["name"] = name
base["duration_s"] = float(duration)
base["seeds"] = [int(s) for s in seeds.split(",")]
base["plants"] = plants.split(",")
if "faults_at" in opts:
    for f in base["faults"]:
        f["t_s"] = float(opts["faults_at"])
if float(duration) < 97.5 and "faults_at" not in opts:
    base.pop("faults")
kf = {"type": "kalman", **yaml.safe_load(opts.get("kf", "{}"))} if opts.get("kf") != "0" else None
if opts.get("sensors") == "0":
    base.pop("sensors")
if opts.get("turb") == "0":
    base.pop("atmosphere")
elif "turb" in opts:
    base["atmosphere"]["turbulence"]["severity"] = opts["turb"]
only = opts.get("controllers")
if only:
    base["controllers"] = [c for c in base["controllers"] if c["name"] in only.split(",")]
for c in base["controllers"]:
    for loop in ("longitudinal", "lateral"):
        block = c[loop]
        block["solver"] = opts.get("solver", "active_set")
        if kf is not None:
            block["state_estimator"] = {**kf, **yaml.safe_load(opts.get(f"kf_{loop[:3]}", "{}"))}
            if "diagnosis" in opts:
                block["state_estimator"]["diagnosis"] = opts["diagnosis"]
        if opts.get("bank") == "0":
            for k in ("estimator", "reconfiguration", "reconfigure_inputs"):
                block.pop(k, None)
base["description"] = f"issue 11 item 1 experiment {name}: {' '.join(sys.argv[5:])}"
out = here / f"{name}.yaml"
out.write_text(yaml.safe_dump(base, sort_keys=False))
print(out)
