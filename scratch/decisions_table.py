"""Print every run's fault decisions: python scratch/decisions_table.py DIR..."""
import json
import sys
from pathlib import Path

for folder in sys.argv[1:]:
    for path in sorted(Path(folder).rglob("summary.json")):
        doc = json.loads(path.read_text())
        for r in doc["runs"]:
            fd = r.get("fault_decisions") or {}
            cells = []
            for s, d in fd.items():
                if d["declared_at_s"] is None:
                    cells.append(f"{s}: -" + (" MISSED" if d["missed"] else ""))
                else:
                    tag = "FA" if d["false_alarms"] else ("ok" if d["isolated"] else "WRONG-TYPE")
                    delay = (f" +{d['detection_delay_s']:.2f}s"
                             if d["detection_delay_s"] is not None else "")
                    cells.append(f"{s}: {d['type']}@{d['declared_at_s']:.1f}{delay} {tag}")
            pe = r["path_error_m"]["rms"] if r.get("path_error_m") else None
            print(f"{doc['scenario'][:28]:28s} {r['name']:14s} {r['status']:9s} "
                  f"path_rms={pe if pe is None else round(pe, 1)} | " + " | ".join(cells))
