"""Reproduce the paper's Section IV: Figs. 2-5 and the claims table, into a directory.

    python examples/reproduce_paper.py [OUT_DIR]

Prints each claim the paper makes that Braver checks, with ours beside it and the verdict.
"""

import json
import sys

from braver import paper

out_dir = sys.argv[1] if len(sys.argv) > 1 else "paper-out"
paths = paper.write(out_dir)
rows = [r for r in json.load(open(paths["claims.json"], encoding="utf-8")) if r["verdict"] in ("agrees", "differs")]
for r in rows:
    print(f"{r['verdict']:8s} {r['claim']}: paper {r['paper']:g}, ours {r['ours']:.4g} {r['unit']}")
print(f"{sum(r['verdict'] == 'agrees' for r in rows)} of {len(rows)} checks agree; figures in {out_dir}:",
      ", ".join(sorted(paths)))
