"""The heading rule of docs/study/ablations/rules.md (eighth stop) on one speed's runs.

    python docs/study/ablations/heading_entries/rule.py docs/study/ablations/heading_entries/v1.5.json \
        pitch/rigid_v1.5_seed2.pt 1.5

Arguments: an endurance.json, the current entry's file (a suffix of its path), the speed.
"""
import json, sys
from collections import defaultdict
rows = json.load(open(sys.argv[1])); entry = sys.argv[2]; v = float(sys.argv[3])
by = defaultdict(list)
for r in rows: by[r["controller"]].append(r)
def figs(rs):
    stood = [r for r in rs if not r["fell"]]
    return {"falls": sum(r["fell"] for r in rs), "within10": sum(abs(r["yaw_drift_deg"]) <= 10 for r in stood),
            "err": sum(abs(r["mean_speed_mps"] - v) for r in stood) / max(1, len(stood)),
            "yaw_end": [round(r["yaw_drift_deg"]) for r in rs]}
F = {c: figs(rs) for c, rs in by.items()}
e = [c for c in F if c.endswith(entry)][0]
for c, f in sorted(F.items()): print(("* " if c == e else "  ") + c, f)
elig = [c for c in F if F[c]["falls"] <= F[e]["falls"]]
pick = sorted(elig, key=lambda c: (-F[c]["within10"], F[c]["err"]))[0]
print("eligible", elig); print("PICK", pick, "(entry)" if pick == e else "")
