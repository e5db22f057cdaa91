"""Cost of the interval core: ns per element at batch sizes 1, 200 and 10 000.

Times add, mul, sin and one preconditioned 2x2 Gauss-Seidel sweep, with plain
numpy ``a + b`` on float arrays as the baseline.  Each figure is the minimum
over 5 runs of a timed loop (``time.perf_counter``); the loop length is
chosen so that a run lasts about 50 ms.  At batch size 1 the per-call cost
(µs) is the overhead of the Python and numpy layers.

Run: ``make bench`` or ``.venv/bin/python bench/intervals.py`` (< 30 s).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from ampt_cli import interval as iv  # noqa: E402
from ampt_cli.interval import Interval  # noqa: E402

SIZES = (1, 200, 10_000)
REPEATS = 5
TARGET_S = 0.05  # length of one timed run


def _loops_for(fn) -> int:
    """Loop count so that one run takes about TARGET_S."""
    n, t = 1, 0.0
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        t = time.perf_counter() - t0
        if t >= TARGET_S / 4 or n >= 1 << 20:
            return max(1, int(n * TARGET_S / max(t, 1e-9)))
        n *= 4


def seconds_per_call(fn) -> float:
    """Minimum over REPEATS runs of the mean time per call."""
    loops = _loops_for(fn)
    best = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        best = min(best, (time.perf_counter() - t0) / loops)
    return best


def _box(rng, shape, half=1e-3):
    c = rng.uniform(-1.0, 1.0, shape)
    return Interval(c - half, c + half)


def cases(n: int, rng):
    """name -> zero-argument callable for batch size n."""
    a_f, b_f = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    a, b = _box(rng, n), _box(rng, n)
    s = _box(rng, n, 0.1)
    # a well-conditioned 2x2 system per element: A = 2I + small, x* inside the box
    a0 = np.eye(2) * 2.0 + rng.uniform(-0.5, 0.5, (n, 2, 2))
    A = Interval(a0 - 1e-6, a0 + 1e-6)
    x_star = rng.uniform(-1, 1, (n, 2))
    r0 = np.einsum("nij,nj->ni", a0, x_star)
    r = Interval(r0 - 1e-9, r0 + 1e-9)
    x = Interval(x_star - 0.1, x_star + 0.1)
    return {
        "numpy a + b": lambda: a_f + b_f,
        "add": lambda: iv.add(a, b),
        "mul": lambda: iv.mul(a, b),
        "sin": lambda: iv.sin(s),
        "gauss_seidel 2x2": lambda: iv.gauss_seidel(A, r, x),
    }


def measure() -> dict[str, dict[int, float]]:
    rng = np.random.default_rng(0)
    out: dict[str, dict[int, float]] = {}
    for n in SIZES:
        for name, fn in cases(n, rng).items():
            out.setdefault(name, {})[n] = seconds_per_call(fn)
    return out


def table(res: dict[str, dict[int, float]]) -> tuple[list[str], list[list[str]]]:
    base = res["numpy a + b"]
    big = [n for n in SIZES if n > 1]
    head = ["operation", "µs/call n=1"] + [f"ns/elem n={n}" for n in big] + [f"× numpy n={n}" for n in SIZES]
    rows = []
    for name, t in res.items():
        row = [name, f"{t[1] * 1e6:.2f}"]
        row += [f"{t[n] / n * 1e9:.1f}" for n in big]
        row += [f"{t[n] / base[n]:.1f}" for n in SIZES]
        rows.append(row)
    return head, rows


def main() -> None:
    t0 = time.perf_counter()
    res = measure()
    head, rows = table(res)
    try:
        from rich.console import Console
        from rich.table import Table

        tab = Table(title="ampt interval core (min of 5 runs)")
        for i, h in enumerate(head):
            tab.add_column(h, justify="left" if i == 0 else "right")
        for row in rows:
            tab.add_row(*row)
        Console(width=120).print(tab)
    except ImportError:
        widths = [max(len(r[i]) for r in [head] + rows) for i in range(len(head))]
        for r in [head] + rows:
            print("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
    print(f"numpy {np.__version__}, Python {sys.version.split()[0]}; total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
