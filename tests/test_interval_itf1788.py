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
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from ampt_cli import interval as iv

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


# ---------------------------------------------------------------- width ratios
# How far outside the reference ours may lie, per op, derived from how each op rounds
# (ampt_cli/interval/_round.py): exact ops round nothing; an op that is one IEEE operation
# per bound (correctly rounded: in round-to-nearest within one ulp of the exact value, on the
# reference's side or one float beyond it) then steps one ulp outward, so each bound is at
# most one float outside the reference's; sin/cos move the libm value TRIG_ULPS outward, and
# libm is within TRIG_ULPS of the exact value (the soundness assumption), so at most
# 2 * TRIG_ULPS floats outside.  The reverse ops and ``sign`` (set-valued at 0 on purpose,
# docs/robot-model.md) have no such bound: they are checked for containment only.
EXACT_OPS = {"pos", "neg", "abs", "min", "max", "intersection", "convexHull"}
ONE_ROUNDING_OPS = {"add", "sub", "mul", "div", "recip", "sqr", "sqrt"}
TRIG_OPS = {"sin", "cos"}
_FMAX = sys.float_info.max


def _exact_floats(token: str) -> bool:
    """The literal's bounds are floats as written (no outward rounding of a decimal input)."""
    lit = itl.parse_interval(token)
    if lit.empty:
        return True
    body = token.strip()[1:].split("]")[0]
    parts = [p.strip() for p in body.split(",")]
    if len(parts) == 1 and parts[0].lower() == "entire":
        return True
    values = [itl.parse_number(p) for p in parts]
    return all(isinstance(v, float) or Fraction(float(v)) == v for v in values)


def _floats_outside(ours: float, ref: float, towards: float) -> int:
    """How many floats ``ours`` lies beyond ``ref`` in the direction ``towards`` (0 when inside)."""
    n, x = 0, ref
    while x != ours and n < 1000:
        if (towards < 0 and ours > x) or (towards > 0 and ours < x):
            return 0  # ours is inside
        x = math.nextafter(x, towards)
        n += 1
    return n


def _allowed_floats(st) -> int | None:
    """Floats allowed outside each reference bound, or None where no bound is derived."""
    if st.op in EXACT_OPS:
        return 0
    if st.op in ONE_ROUNDING_OPS:
        if not all(_exact_floats(a) for a in st.args):
            return None  # a decimal input is itself widened one float outward before the op
        if st.op in ("div", "recip"):
            d = itl.parse_interval(st.args[-1])
            if not d.empty and d.lo <= 0 <= d.hi:
                return None  # a divisor holding 0: a half-line or the whole line (arithmetic.div)
        return 1
    if st.op in TRIG_OPS:
        a = itl.parse_interval(st.args[0])
        return None if a.empty or max(abs(a.lo), abs(a.hi)) >= 2.0**40 else 2 * iv.TRIG_ULPS
    return None


def _width_ratios():
    """Every set-valued vector with a bounded, non-empty reference: (statement, lo, hi, ref, ratio)."""
    rows = []
    for p in RUN:
        st = p.values[0]
        kind, call = itl.OPS[st.op]
        if kind != "interval":
            continue
        ref = itl.parse_interval(st.results[0])
        if ref.empty or not math.isfinite(ref.hi - ref.lo):
            continue
        with np.errstate(all="ignore"):
            lo, hi = _bounds(call(*[itl.make_interval(a) for a in st.args]))
        # width ratio, with one ulp of the reference as the floor (point results)
        floor = max(math.ulp(max(abs(ref.lo), abs(ref.hi))), ref.hi - ref.lo)
        rows.append((st, lo, hi, ref, 1.0 if (lo, hi) == (ref.lo, ref.hi) else (hi - lo) / floor))
    return rows


@pytest.mark.skipif(not RUN, reason=ABSENT)
def test_width_ratio_log(request):
    """Width of ours against the reference, over every bounded set-valued vector (computed here, so
    it does not depend on which tests ran before): each op within its derived bound (above); the
    summary is printed with ``-s`` and kept in the junit properties."""
    rows = _width_ratios()
    ops = {st.op for st, *_ in rows}
    interval_ops = {op for op, (kind, _) in itl.OPS.items() if kind == "interval"}
    missing = (EXACT_OPS | ONE_ROUNDING_OPS | TRIG_OPS) - ops
    assert not missing, f"no bounded set-valued vector for {sorted(missing)}"
    bounded: Counter = Counter()
    for st, lo, hi, ref, ratio in rows:
        assert lo <= ref.lo and ref.hi <= hi and ratio >= 0.5, f"{st.text}: [{lo!r}, {hi!r}] vs [{ref.lo!r}, {ref.hi!r}]"
        k = _allowed_floats(st)
        if k is None:
            continue
        bounded[st.op] += 1
        if k == 0:
            assert (lo, hi) == (ref.lo, ref.hi), f"{st.text}: exact op gave [{lo!r}, {hi!r}]"
            continue
        # one outward step from ±max float overflows to ±inf (sound, and the only unbounded case)
        if not (ref.lo == -_FMAX and lo == -math.inf):
            assert _floats_outside(lo, ref.lo, -math.inf) <= k, f"{st.text}: lo {lo!r} more than {k} floats below {ref.lo!r}"
        if not (ref.hi == _FMAX and hi == math.inf):
            assert _floats_outside(hi, ref.hi, math.inf) <= k, f"{st.text}: hi {hi!r} more than {k} floats above {ref.hi!r}"
    unbounded = (EXACT_OPS | ONE_ROUNDING_OPS | TRIG_OPS) - set(bounded)
    assert not unbounded, f"no vector checked against a derived bound for {sorted(unbounded)}"

    widened = sorted(((r, st.ident) for st, *_, r in rows if r > 1.0), reverse=True)
    finite = [r for *_, r in rows if math.isfinite(r)]
    per_op: dict[str, float] = {}
    for st, *_, r in rows:
        per_op[st.op] = max(per_op.get(st.op, 0.0), r)
    lines = [
        f"ITF1788: {COUNTS['run']} run, {COUNTS['skipped: decorated']} decorated skipped, "
        f"{COUNTS['skipped: op not offered']} not-offered skipped",
        f"width ratio over {len(rows)} bounded set-valued results ({len(interval_ops & ops)} ops, {sum(bounded.values())} under a "
        f"derived bound): {sum(r == 1.0 for *_, r in rows)} identical, {len(widened)} wider; "
        f"max finite ratio {max(finite):.3g}",
        "widest: " + ", ".join(f"{i} ({r:.3g})" for r, i in widened[:10]),
        "max ratio per op: " + ", ".join(f"{op} {r:.3g}" for op, r in sorted(per_op.items())),
    ]
    print("\n" + "\n".join(lines))
    request.node.user_properties.append(("itf1788_summary", " | ".join(lines)))
