"""Print the issue-11 item-1 figures of a run folder's summary.json (one line per run).

python scratch/kalman11/table.py runs/NAME/summary.json
"""

import json
import sys


def fmt(v: object) -> str:
    """Return a number with two decimals, or a dash."""
    return f"{v:.2f}" if isinstance(v, float) else "-"


d = json.load(open(sys.argv[1]))
print(f"{'run':22s} {'status':10s} {'pathRMS':>7s} {'altmax':>6s} {'fb/solves':>11s} "
      f"{'NIS lon':>14s} {'NIS lat':>14s} {'over-rate e/a/r/t':>20s}  max |f̂ − f| after settle")
for r in d["runs"]:
    se = r.get("state_estimation") or {}
    nis = [f"{se[k]['nis_mean']:.1f}/{se[k]['nis_inside_95']:.2f}" if k in se else "-"
           for k in ("longitudinal", "lateral")]
    qp = r.get("qp") or {}
    fb, solves = qp.get("fallbacks", "-"), qp.get("solves", "-")
    unc = r.get("unconstrained_input") or {}
    over = "/".join(str(unc.get(s, {}).get("steps_over_rate", "-"))
                    for s in ("elevator", "aileron", "rudder", "throttle"))
    p, a = r.get("path_error_m") or {}, r.get("altitude_error_m") or {}
    fe = r.get("fault_estimate_error") or {}
    status = (r["status"] if r["status"] == "completed"
              else f"{r['status']}@{r['event_time_s']:.1f}")
    print(f"{r['name']:22s} {status:10s} {fmt(p.get('rms')):>7s} {fmt(a.get('max')):>6s} "
          f"{fb!s:>4s}/{solves!s:<6s} {nis[0]:>14s} {nis[1]:>14s} {over:>20s} "
          + " ".join(f"{k[:3]}={fmt(v)}" for k, v in (fe.get("surfaces") or {}).items()))
