"""Long recordings: peak memory and time of `ampt track`, for two lengths.

A synthetic recording (a slow periodic move around the homing pose, torques
from the inverse dynamic model, truncating 34 000-count encoders, 250 Hz) is
written for each length and tracked by the CLI in a fresh process, whose peak
resident memory is read from getrusage.  Target: peak memory under 500 MB
and flat in the recording length.

    .venv/bin/python bench/long.py              # 1 and 10 minutes
    .venv/bin/python bench/long.py --minutes 0.5 2
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ampt_cli.robots.fivebar import point as fp  # noqa: E402

XI = np.array([0.09, 0.09, 0.09, 0.09, 0.118, 0.0, 0.0])
DYN = np.array([1.34e-2, 1.42e-2, 0.524, 0.534, 0.555, 5.19e-2, 5.48e-2])
TS = 0.004
COUNT = 2 * np.pi / 34000


def write_log(path: Path, minutes: float) -> int:
    """A smooth periodic move (period 2 s, ±15 mm) around (0.09, 0.068) m."""
    t = np.arange(0.0, minutes * 60.0, TS)
    w = 2 * np.pi / 2.0
    x = np.stack([0.09 + 0.015 * np.sin(w * t), 0.068 + 0.010 * np.sin(2 * w * t)], -1)
    v = np.stack([0.015 * w * np.cos(w * t), 0.020 * w * np.cos(2 * w * t)], -1)
    a = np.stack([-0.015 * w * w * np.sin(w * t), -0.040 * w * w * np.sin(2 * w * t)], -1)
    q = fp.ik(x, XI, fp.DEXTAR_WORKING_MODES)
    qd = fp.joint_velocity(x, v, q, XI)
    qdd = fp.joint_acceleration(x, v, a, q, qd, XI)
    tau = fp.idm(x, a, q, qd, qdd, DYN, XI)
    ql = np.floor(q / COUNT) * COUNT
    pd.DataFrame({"time": t, "q1": ql[:, 0], "q2": ql[:, 1], "tau1": tau[:, 0], "tau2": tau[:, 1]}).to_csv(
        path, index=False, float_format="%.17g"
    )
    path.with_suffix(".toml").write_text(
        f"[initial]\npose = [[{x[0, 0] - 0.005}, {x[0, 0] + 0.005}], [{x[0, 1] - 0.005}, {x[0, 1] + 0.005}]]\n"
        f"velocity = [[-0.2, 0.2], [-0.2, 0.2]]\n"
    )
    return len(t)


_WRAP = (
    "import resource, subprocess, sys\n"
    "r = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "sys.stdout.write(r.stdout)\n"
    "sys.stderr.write(r.stderr)\n"
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr)\n"
    "sys.exit(r.returncode)\n"
)


def track(log: Path, out: Path) -> tuple[float, float, dict]:
    """Run `ampt track` in a fresh child (via a wrapper that reports that
    child's own peak RSS); returns (wall s, peak RSS MB, summary)."""
    import json

    cmd = [str(ROOT / ".venv" / "bin" / "ampt"), "track", str(log), "--config",
           str(ROOT / "configs" / "dextar.toml"), "--out", str(out), "--json"]
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", _WRAP, *cmd], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode not in (0, 3, 4):
        raise SystemExit(f"ampt track failed ({r.returncode}): {r.stderr.strip()}")
    peak_kib = int(r.stderr.strip().splitlines()[-1])  # Linux: KiB
    return wall, peak_kib / 1024.0, json.loads(r.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, nargs="+", default=[1.0, 10.0])
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for minutes in sorted(args.minutes):
            log = Path(tmp) / f"long_{minutes:g}min.csv"
            n = write_log(log, minutes)
            wall, peak, s = track(log, Path(tmp) / f"out_{minutes:g}")
            loop = s["timing"]["seconds"]
            rows.append((minutes, n, wall, loop, peak, s["verdict"], s["timing"]["steps"]))
            print(
                f"{minutes:g} min ({n} rows): {s['verdict']}, {s['timing']['steps']} steps, "
                f"tracking {loop:.1f} s ({1000 * loop / max(s['timing']['steps'], 1):.2f} ms/step), "
                f"wall {wall:.1f} s, peak RSS {peak:.0f} MB",
                flush=True,
            )
    print()
    print("target: peak memory < 500 MB and flat in the recording length")
    if len(rows) >= 2:
        (m0, *_, p0, _, _), (m1, *_, p1, _, _) = rows[0], rows[-1]
        print(f"peak RSS {p0:.0f} MB at {m0:g} min -> {p1:.0f} MB at {m1:g} min (ratio {p1 / p0:.2f}; "
              f"length ratio {m1 / m0:.0f})")


if __name__ == "__main__":
    main()
