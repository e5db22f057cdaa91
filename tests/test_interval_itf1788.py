"""IEEE 1788 test vectors (ITF1788, Apache-2.0) run through an op-name table.

The vectors are read from ``<repo>/../shared/vectors/itf1788`` (CI puts
``shared/`` beside the clone); the module skips with a reason if they are
absent.  Set-valued results assert CONTAINMENT (ours ⊇ reference), not
identity, and log the width ratio; ``wid``/``rad``/``mag`` must bound the
reference from above, ``mid`` must lie in its argument; booleans must be
equal.  Decorated lines and operations ampt does not offer are reported as
skipped, one skip per (file, op) or per decorated testcase.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]


def _load_itl():
    spec = importlib.util.spec_from_file_location("_ampt_tests_itl", Path(__file__).with_name("itl.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


itl = _load_itl()
VECTOR_DIR = Path(os.environ.get("AMPT_ITF1788_DIR", itl.default_dir(REPO_ROOT)))
FILES = [f"libieeep1788_tests_{n}.itl" for n in ("elem", "rev", "set", "bool", "num")]
ABSENT = f"ITF1788 vectors not found at {VECTOR_DIR} (expected shared/ beside the repository)"


def _collect():
    run, skipped = [], []
    counts = Counter()
    if not all((VECTOR_DIR / f).is_file() for f in FILES):
        return [], [pytest.param(None, id="vectors-absent", marks=pytest.mark.skip(reason=ABSENT))], counts
    unsupported = defaultdict(int)
    decorated = defaultdict(int)
    for name in FILES:
        for st in itl.parse_file(VECTOR_DIR / name):
            stem = name.replace("libieeep1788_tests_", "").replace(".itl", "")
            if st.op not in itl.OPS:
                unsupported[(stem, st.op)] += 1
                counts["skipped: op not offered"] += 1
            elif st.decorated:
                decorated[(stem, st.testcase)] += 1
                counts["skipped: decorated"] += 1
            else:
                run.append(pytest.param(st, id=st.ident))
                counts["run"] += 1
    for (stem, op), n in sorted(unsupported.items()):
        reason = f"{stem}: op {op!r} not offered by ampt ({n} lines)"
        skipped.append(pytest.param(None, id=f"{stem}:{op}:not-offered", marks=pytest.mark.skip(reason=reason)))
    for (stem, tc), n in sorted(decorated.items()):
        reason = f"{stem}: {tc}: decorated intervals are not modelled ({n} lines)"
        skipped.append(pytest.param(None, id=f"{stem}:{tc}:decorated", marks=pytest.mark.skip(reason=reason)))
    return run, skipped, counts


RUN, SKIPPED, COUNTS = _collect()
RATIOS: list[tuple[str, float]] = []  # (ident, width ours / width reference) for set-valued results


def _bounds(x):
    lo = float(np.asarray(x.lo))
    hi = float(np.asarray(x.hi))
    return lo, hi


def _check_interval(st, ours):
    ref = itl.parse_interval(st.results[0])
    lo, hi = _bounds(ours)
    ours_empty = math.isnan(lo) and math.isnan(hi)
    # a well-formed result: empty, or lo <= hi with no infinite members
    assert ours_empty or (lo <= hi and lo != math.inf and hi != -math.inf), f"{st.text}: malformed [{lo}, {hi}]"
    if ref.empty:
        return
    assert not ours_empty, f"{st.text}: ours is empty, reference {st.results[0]} is not (lost solutions)"
    assert lo <= ref.lo and ref.hi <= hi, (
        f"{st.text}: ours [{lo!r}, {hi!r}] does not contain reference [{ref.lo!r}, {ref.hi!r}]"
    )
    if math.isfinite(ref.hi - ref.lo):
        # width ratio, with one ulp of the reference as the floor (point results)
        floor = max(math.ulp(max(abs(ref.lo), abs(ref.hi))), ref.hi - ref.lo)
        RATIOS.append((st.ident, 1.0 if (lo, hi) == (ref.lo, ref.hi) else (hi - lo) / floor))


def _check_number(st, kind, ours, arg):
    ref = itl.parse_scalar_result(st.results[0])
    x = float(np.asarray(ours))
    if isinstance(ref, float) and math.isnan(ref):
        assert math.isnan(x), f"{st.text}: ours {x!r}, reference NaN"
        return
    if kind == "upper":
        assert not math.isnan(x) and x >= ref, f"{st.text}: ours {x!r} is below the reference {st.results[0]}"
    else:  # "inside": mid must be a member of the argument
        lo, hi = _bounds(arg)
        assert lo <= x <= hi and math.isfinite(x), f"{st.text}: mid {x!r} not inside [{lo}, {hi}]"


@pytest.mark.parametrize("st", RUN + SKIPPED)
def test_vector(st):
    kind, call = itl.OPS[st.op]
    args = [itl.make_interval(a) for a in st.args]
    with np.errstate(all="ignore"):
        ours = call(*args)
    if kind == "interval":
        _check_interval(st, ours)
    elif kind == "bool":
        expected = itl.parse_scalar_result(st.results[0])
        assert itl.as_bool(ours) is expected, f"{st.text}: ours {ours!r}"
    else:
        _check_number(st, kind, ours, args[0])


@pytest.mark.skipif(not RUN, reason=ABSENT)
def test_vector_inventory():
    """The runner is not vacuous: the supported ops yield over a thousand vectors."""
    assert COUNTS["run"] >= 1000, dict(COUNTS)
    ops = {p.values[0].op for p in RUN}
    assert set(itl.OPS) <= ops, f"ops in the table but never exercised: {set(itl.OPS) - ops}"


def _max_per_op() -> dict[str, float]:
    out: dict[str, float] = {}
    for ident, r in RATIOS:
        op = ident.rsplit(":", 1)[-1]
        out[op] = max(out.get(op, 0.0), r)
    return out


def test_width_ratio_log(request):
    """Summary of the width ratios (ours / reference); printed with ``-s`` or on failure.

    Runs after the vectors in file order; with ``-p no:randomly`` style plugins
    absent pytest keeps definition order.
    """
    if not RATIOS:
        pytest.skip("no set-valued vectors ran in this session")
    finite = [r for _, r in RATIOS if math.isfinite(r)]
    widened = sorted(((r, i) for i, r in RATIOS if r > 1.0), reverse=True)
    lines = [
        f"ITF1788: {COUNTS['run']} run, {COUNTS['skipped: decorated']} decorated skipped, "
        f"{COUNTS['skipped: op not offered']} not-offered skipped",
        f"width ratio over {len(RATIOS)} set-valued results: {sum(r == 1.0 for _, r in RATIOS)} identical, "
        f"{len(widened)} wider; max finite ratio {max(finite):.3g}",
        "widest: " + ", ".join(f"{i} ({r:.3g})" for r, i in widened[:10]),
        "max ratio per op: " + ", ".join(f"{op} {r:.3g}" for op, r in sorted(_max_per_op().items())),
    ]
    print("\n" + "\n".join(lines))
    request.node.user_properties.append(("itf1788_summary", " | ".join(lines)))
