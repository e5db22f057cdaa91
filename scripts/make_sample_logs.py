#!/usr/bin/env python3
"""Write the shipped recordings of sample_logs/ and their manifest.

Run from anywhere: ``.venv/bin/python scripts/make_sample_logs.py``.  Uses the
shipped configuration (configs/dextar.toml) and fixed seeds, so running it
again rewrites identical files.  See docs/simulator.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ampt_cli.config import load_config  # noqa: E402
from ampt_cli.simulate import simulate  # noqa: E402
from ampt_cli.simulate.writer import atomic_write_bytes  # noqa: E402

OUT = ROOT / "sample_logs"
CONFIG = ROOT / "configs" / "dextar.toml"

# name, kind, alpha_deg, v_sing, seed, description
SAMPLES = (
    ("cross_a090_v0779", "crossing", 90.0, 0.779, 101,
     "perpendicular crossing of the Type 2 locus at (0, 0.0845) m"),
    ("cross_a030_v0584", "crossing", 30.0, 0.584, 102,
     "grazing slow crossing; the path turns towards the locus normal after it"),
    ("cross_a060_v0974", "crossing", 60.0, 0.974, 103,
     "fast crossing at 60 degrees"),
    ("bounce_a075_v0580", "bounce", 75.0, 0.58, 104,
     "approach at 75 degrees, stop 2 mm before the locus, come back: no mode change"),
    ("inside_v0779", "inside", 90.0, 0.779, 105,
     "move parallel to the locus, 25 mm on the homing side: no mode change"),
    ("crossback_a090_v0779", "cross-back", 90.0, 0.779, 106,
     "perpendicular crossing, stop, and crossing back: two mode changes"),
)


def main() -> int:
    OUT.mkdir(exist_ok=True)
    cfg = load_config(CONFIG)
    lines = ["name,kind,alpha_deg,v_sing,seed,description"]
    for name, kind, alpha, v, seed, text in SAMPLES:
        r = simulate(kind, cfg, OUT, name, seed, alpha, v, "csv")
        me = r.model_error
        pct = me["torque_percent"]
        unc = me["uncontrolled_force"]
        print(f"{name}: {r.samples} samples, {r.mode_changes} mode change(s), model error "
              f"{pct:.2f} % of tau_max away from the singularity, "
              f"{'n/a' if unc is None else f'{unc:.3f} N'} along the uncontrolled direction near it")
        lines.append(f'{name},{kind},{alpha!r},{v!r},{seed},"{text}"')
    atomic_write_bytes(OUT / "manifest.csv", ("\n".join(lines) + "\n").encode("utf-8"))
    size = sum(p.stat().st_size for p in OUT.iterdir() if p.is_file())
    print(f"sample_logs/: {size / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
