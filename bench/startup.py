"""Start-up of a cold ``ampt track`` with a warm kernel cache: wall time and where it goes.

For each robot (``--robot fivebar|3rpr|both``, default both) tracks its
sample log (``sample_logs/cross_a090_v0779.csv``, 90 steps; the 3-RPR's
``sample_logs/3rpr/cross_a090_v0300.csv``) in fresh processes, as a user
would (``.venv/bin/ampt track LOG --config ... --out TMP``):

1. one run first, not counted, so numba's cache holds the kernels (it
   compiles them when it does not: the first run on a machine);
2. ``--runs`` cold runs (default 7): wall time of the whole process, min and
   median, and from each run's ``summary.json`` the time to make the
   kernels ready (``timing.load_s``: the hooks built and the kernels loaded
   from numba's cache) and the tracking itself (``timing.track_s``);
3. one more run under ``python -X importtime``: the import time of the
   process (the sum of its top-level imports, numba's included), and the
   heaviest packages;
4. the rest: interpreter start, configuration, reading the log, writing the
   reports and the table (wall − imports − kernels − tracking, medians).
   numba is imported while the kernels are made ready, so its import is in
   both lines and the rest comes out too small (even below 0).

Target printed beside: wall <= 0.8 s.  The machine's load average is
printed: on a shared 2-core machine wall times move by 2x.
Run: ``.venv/bin/python bench/startup.py`` (about 30 s with a warm cache).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AMPT = Path(sys.executable).parent / "ampt"
ROBOTS = {
    "fivebar": (ROOT / "sample_logs" / "cross_a090_v0779.csv", ROOT / "configs" / "dextar.toml"),
    "3rpr": (ROOT / "sample_logs" / "3rpr" / "cross_a090_v0300.csv", ROOT / "configs" / "3rpr.toml"),
}
TARGET_WALL_S = 0.8
_IMPORT = re.compile(r"import time:\s+(\d+) \|\s+(\d+) \|( *)(\S+)")


def _run(cmd, out: Path, env=None) -> tuple[float, dict, str]:
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    if p.returncode not in (0, 3, 4):
        raise SystemExit(f"{' '.join(map(str, cmd))}: exit {p.returncode}\n{p.stderr}")
    return wall, json.loads((out / "summary.json").read_text())["timing"], p.stderr


def _imports(stderr: str) -> tuple[float, list[tuple[float, str]]]:
    """Total import seconds (top-level entries) and the heaviest top-level packages."""
    total = 0.0
    packages: dict[str, float] = {}
    for m in _IMPORT.finditer(stderr):
        if len(m.group(3)) == 1:  # one space: imported by the program itself, not by another import
            cum = int(m.group(2)) / 1e6
            total += cum
            top = m.group(4).split(".")[0]
            packages[top] = packages.get(top, 0.0) + cum
    return total, sorted(((s, p) for p, s in packages.items()), reverse=True)[:6]


def bench(robot: str, runs: int) -> dict:
    log, cfg = ROBOTS[robot]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        cmd = [str(AMPT), "track", str(log), "--config", str(cfg), "--out", str(out)]
        first, t0, err = _run(cmd, out)
        walls, loads, tracks = [], [], []
        for _ in range(runs):
            w, t, _ = _run(cmd, out)
            walls.append(w)
            loads.append(t.get("load_s", 0.0) or t.get("compile_s", 0.0))
            tracks.append(t.get("track_s", t["seconds"]))
        _, _, err = _run([sys.executable, "-X", "importtime", *cmd], out)
        imports, heavy = _imports(err)
    med = statistics.median
    return {
        "robot": robot, "steps": t0["steps"], "first": first, "first_compile": t0.get("compile_s", 0.0),
        "wall": (min(walls), med(walls)), "load": (min(loads), med(loads)), "track": (min(tracks), med(tracks)),
        "imports": imports, "heavy": heavy, "rest": med(walls) - imports - med(loads) - med(tracks),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", choices=("fivebar", "3rpr", "both"), default="both")
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    robots = ("fivebar", "3rpr") if a.robot == "both" else (a.robot,)
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; {a.runs} cold runs per robot")
    for robot in robots:
        r = bench(robot, a.runs)
        print(f"\n{robot}: {r['steps']} steps; first run {r['first']:.1f} s (compile {r['first_compile']:.1f} s)")
        print(f"  {'':34s} {'min':>7s} {'median':>7s}   target")
        ok = r["wall"][1] <= TARGET_WALL_S
        print(f"  {'wall, whole process':34s} {r['wall'][0]:7.2f} {r['wall'][1]:7.2f}   <= {TARGET_WALL_S} s "
              f"({'met' if ok else 'NOT met'} at the median)")
        print(f"  {'imports (python -X importtime)':34s} {'':7s} {r['imports']:7.2f}")
        print(f"  {'kernels ready (timing.load_s)':34s} {r['load'][0]:7.2f} {r['load'][1]:7.2f}   (numba's import in both)")
        print(f"  {'tracking (timing.track_s)':34s} {r['track'][0]:7.3f} {r['track'][1]:7.3f}")
        print(f"  {'rest: interpreter, config, log, reports':34s} {'':7s} {r['rest']:7.2f}")
        print("  heaviest imports: " + ", ".join(f"{p} {s:.2f} s" for s, p in r["heavy"]))


if __name__ == "__main__":
    main()
