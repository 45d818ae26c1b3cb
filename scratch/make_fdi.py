"""Write scratch copies of the shipped helix scenarios with fault decisions on every loop.

python scratch/make_fdi.py [key=value ...]   (values are YAML; ``empc.key=value`` sets a key on
the efficient MPC's loops only, e.g. ``empc.reconfigure=declared``)
"""
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
extra = {k: yaml.safe_load(v) for k, v in (a.split("=", 1) for a in sys.argv[1:])}
suffix = "".join(f"_{k}-{v}" for k, v in extra.items()).replace("empc.", "")
for name in ("helix_faults", "helix_stuck_elevator", "helix_hardover_aileron"):
    doc = yaml.safe_load((ROOT / "scenarios" / f"{name}.yaml").read_text())
    for c in doc["controllers"]:
        for loop in ("longitudinal", "lateral"):
            c[loop]["decisions"] = {k.removeprefix("empc."): v for k, v in extra.items()
                                    if not k.startswith("empc.") or c["type"] == "empc"}
    doc["name"] = f"{name}_fdi{suffix}"
    out = ROOT / "scratch" / f"{doc['name']}.yaml"
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    print(out)
