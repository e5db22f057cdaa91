"""Write ``union_nobranch.json``: set tracking's results as they were before geometry branches.

Run from a checkout of the commit before them (d27c544) with
``python tests/golden/make_union_golden.py``; ``tests/test_geometry_branches.py``
then holds every later tracker, with no geometry branch, to the same floats.
Each run is the sha256 of its per-step rows (``make_onebox_golden.row_digest``)
and its summary, on the shipped sample logs of both robots (files: no
simulator in the loop) at ετ 1, 10 and 30 % of the actuator limit (0.5, 2 and
5 % for the 3-RPR).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

from make_onebox_golden import SUMMARY_KEYS, row_digest  # noqa: E402

ROBOTS = {"fivebar": (ROOT / "configs" / "dextar.toml", ROOT / "sample_logs", (1.0, 10.0, 30.0)),
          "3rpr": (ROOT / "configs" / "3rpr.toml", ROOT / "sample_logs" / "3rpr", (0.5, 2.0, 5.0))}
KEYS = (*SUMMARY_KEYS, "boxes_max", "refutations", "branches")


def logs(folder: Path):
    return sorted(p for p in folder.glob("*.csv") if p.stem != "manifest")


def _plain(v):
    """Summary values as JSON holds them (numpy scalars to Python)."""
    return json.loads(json.dumps(v, default=lambda o: o.item()))


def digest(res) -> dict:
    return {"rows": row_digest(res.outcome.rows), "n_rows": len(res.outcome.rows),
            **{k: _plain(res.summary[k]) for k in KEYS}}


def main() -> int:
    from ampt_cli.pipeline import track_log

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    out = {"commit": commit, "runs": {}}
    for robot, (config, folder, taus) in ROBOTS.items():
        for log in logs(folder):
            for tau in taus:
                res = track_log(log, config, tau_percent=tau)
                out["runs"][f"{robot}/{log.stem}|{tau:g}"] = digest(res)
    (HERE / "union_nobranch.json").write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{len(out['runs'])} runs from {commit}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
