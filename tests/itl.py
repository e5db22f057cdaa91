"""A small reader for ITF1788 ``.itl`` test vectors and the op-name table.

The vectors (IEEE 1788 test suite, Apache-2.0) are read where they live,
``<repo>/../shared/vectors/itf1788``; nothing is copied into the project.

Format (one statement per ``;``)::

    testcase minimal_add_test {
        add [1.0, 2.0] [1.0, 2.0] = [2.0, 4.0];
        wid [1.0, infinity] = infinity;
        subset [empty] [0.0, 4.0] = true;
    }

Interval literals: ``[empty]``, ``[entire]``, ``[a, b]`` or ``[a]`` with
decimal, hexadecimal (``0x1.8p+1``) or ``[+-]infinity`` bounds, optionally
followed by a decoration ``_com`` / ``_dac`` / ``_def`` / ``_trv`` / ``_ill``.
A literal stands for the tightest float interval containing its text, so
the bounds are parsed exactly (``fractions.Fraction``) and rounded outward
here, independently of ``ampt_cli.interval``.

``OPS`` maps a 1788 operation name to ``(kind, call)``: ``kind`` is
``"interval"`` (set-valued: ours must contain the reference), ``"upper"``
(a number that must bound the reference from above: ``wid``, ``rad``,
``mag``), ``"inside"`` (a number that must lie in the argument: ``mid``) or
``"bool"`` (must equal the reference).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np

from ampt_cli import interval as iv

__all__ = ["Statement", "IntervalLit", "parse_file", "parse_text", "OPS", "default_dir", "to_float_down", "to_float_up"]

DECORATIONS = ("com", "dac", "def", "trv", "ill")


def default_dir(repo_root: Path) -> Path:
    """Where CI and the workspace put the vectors: beside the repository."""
    return Path(repo_root).parent / "shared" / "vectors" / "itf1788"


# ---------------------------------------------------------------- numbers
_HEX = re.compile(r"^([+-]?)0x([0-9a-f]*)(?:\.([0-9a-f]*))?p([+-]?\d+)$", re.IGNORECASE)


def parse_number(text: str) -> Fraction | float:
    """Exact value of a literal: a Fraction, or ``±inf`` as a float."""
    t = text.strip()
    low = t.lower()
    if low in ("infinity", "+infinity", "inf", "+inf"):
        return math.inf
    if low in ("-infinity", "-inf"):
        return -math.inf
    m = _HEX.match(t)
    if m:
        sign, ip, fp, exp = m.groups()
        fp = fp or ""
        mant = int((ip or "0") + fp, 16)
        value = Fraction(mant) * Fraction(2) ** (int(exp) - 4 * len(fp))
        return -value if sign == "-" else value
    return Fraction(Decimal(t))


def _nearest(value: Fraction) -> float:
    try:
        return float(value)  # correctly rounded by CPython
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def to_float_down(value: Fraction | float) -> float:
    """Largest float <= value (``-inf`` below the float range)."""
    if isinstance(value, float):
        return value
    f = _nearest(value)
    if f == math.inf or Fraction(f) > value:
        f = math.nextafter(f, -math.inf)
    return f


def to_float_up(value: Fraction | float) -> float:
    """Smallest float >= value (``+inf`` above the float range)."""
    if isinstance(value, float):
        return value
    f = _nearest(value)
    if f == -math.inf or Fraction(f) < value:
        f = math.nextafter(f, math.inf)
    return f


# ---------------------------------------------------------------- literals
@dataclass(frozen=True)
class IntervalLit:
    """A parsed interval literal (``lo``/``hi`` already rounded outward)."""

    text: str
    empty: bool
    lo: float
    hi: float
    decorated: bool

    def to_arrays(self) -> tuple[float, float]:
        return (math.nan, math.nan) if self.empty else (self.lo, self.hi)


def parse_interval(token: str) -> IntervalLit:
    m = re.fullmatch(r"\[([^\]]*)\](?:_(\w+))?", token.strip())
    if not m:
        raise ValueError(f"not an interval literal: {token!r}")
    body, dec = m.group(1).strip(), m.group(2)
    if dec is not None and dec not in DECORATIONS:
        raise ValueError(f"unknown decoration {dec!r} in {token!r}")
    low = body.lower()
    decorated = dec is not None
    if low == "empty":
        return IntervalLit(token, True, math.nan, math.nan, decorated)
    if low == "entire":
        return IntervalLit(token, False, -math.inf, math.inf, decorated)
    if low == "nai":
        raise ValueError("NaI has no bare-interval meaning")
    parts = [p.strip() for p in body.split(",")]
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2:
        raise ValueError(f"bad interval literal {token!r}")
    lo_v, hi_v = parse_number(parts[0]), parse_number(parts[1])
    lo, hi = to_float_down(lo_v), to_float_up(hi_v)
    return IntervalLit(token, False, lo, hi, decorated)


# ---------------------------------------------------------------- statements
@dataclass(frozen=True)
class Statement:
    """One vector: ``op args = results`` at ``path:line`` inside ``testcase``."""

    path: str
    line: int
    testcase: str
    op: str
    args: tuple[str, ...]
    results: tuple[str, ...]
    text: str

    @property
    def decorated(self) -> bool:
        return any(re.fullmatch(r"\[[^\]]*\]_\w+", t) for t in self.args + self.results)

    @property
    def ident(self) -> str:
        return f"{Path(self.path).stem.replace('libieeep1788_tests_', '')}:{self.line}:{self.op}"


_TOKEN = re.compile(r"\[[^\]]*\](?:_\w+)?|[^\s\[\]=]+|=")


def _strip_comments(text: str) -> str:
    # keep newlines so that line numbers survive
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def parse_text(text: str, path: str = "<text>") -> list[Statement]:
    """All statements of an ``.itl`` text, in order."""
    text = _strip_comments(text)
    out: list[Statement] = []
    for block in re.finditer(r"testcase\s+(\w+)\s*\{(.*?)\}", text, flags=re.S):
        name, body = block.group(1), block.group(2)
        body_start = block.start(2)
        pos = 0
        for stmt in body.split(";"):
            start = body_start + pos + (len(stmt) - len(stmt.lstrip()))
            pos += len(stmt) + 1
            s = stmt.strip()
            if not s:
                continue
            line = text.count("\n", 0, start) + 1
            tokens = _TOKEN.findall(s)
            if "=" not in tokens:
                raise ValueError(f"{path}:{line}: no '=' in {s!r}")
            eq = tokens.index("=")
            op, args, results = tokens[0], tuple(tokens[1:eq]), tuple(tokens[eq + 1 :])
            out.append(Statement(path, line, name, op, args, results, " ".join(s.split())))
    return out


def parse_file(path: Path) -> list[Statement]:
    return parse_text(Path(path).read_text(encoding="utf-8"), str(path))


# ---------------------------------------------------------------- op-name table
def _I(lit: IntervalLit) -> iv.Interval:
    lo, hi = lit.to_arrays()
    return iv.Interval(lo, hi) if not lit.empty else iv.empty()


# 1788 name -> (kind, callable over Interval arguments)
OPS: dict[str, tuple[str, object]] = {
    # elementary (libieeep1788_tests_elem.itl)
    "pos": ("interval", lambda a: +a),
    "neg": ("interval", iv.neg),
    "add": ("interval", iv.add),
    "sub": ("interval", iv.sub),
    "mul": ("interval", iv.mul),
    "div": ("interval", iv.div),
    "recip": ("interval", iv.recip),
    "sqr": ("interval", iv.sqr),
    "sqrt": ("interval", iv.sqrt),
    "sin": ("interval", iv.sin),
    "cos": ("interval", iv.cos),
    "abs": ("interval", iv.iabs),
    "sign": ("interval", iv.sign),
    "min": ("interval", iv.imin),
    "max": ("interval", iv.imax),
    # set operations (_set.itl)
    "intersection": ("interval", iv.intersect),
    "convexHull": ("interval", iv.hull),
    # reverse projections (_rev.itl); ours: sqr_rev(c, x), abs_rev(c, x), mul_rev(b, c, x)
    "sqrRev": ("interval", lambda c: iv.sqr_rev(c)),
    "sqrRevBin": ("interval", lambda c, x: iv.sqr_rev(c, x)),
    "absRev": ("interval", lambda c: iv.abs_rev(c)),
    "absRevBin": ("interval", lambda c, x: iv.abs_rev(c, x)),
    "mulRev": ("interval", lambda b, c: iv.mul_rev(b, c)),
    "mulRevTen": ("interval", lambda b, c, x: iv.mul_rev(b, c, x)),
    # numeric functions (_num.itl)
    "wid": ("upper", iv.width),
    "rad": ("upper", iv.rad),
    "mag": ("upper", iv.mag),
    "mid": ("inside", iv.mid),
    # boolean functions (_bool.itl)
    "isEmpty": ("bool", iv.is_empty),
    "subset": ("bool", iv.subset),
    "interior": ("bool", iv.interior),
}


def make_interval(token: str) -> iv.Interval:
    """Our Interval for a literal token."""
    return _I(parse_interval(token))


def parse_scalar_result(token: str):
    """A numeric (``Fraction`` / ``±inf`` / NaN) or boolean expected result."""
    low = token.lower()
    if low in ("true", "false"):
        return low == "true"
    if low == "nan":
        return math.nan
    return parse_number(token)


def as_bool(x) -> bool:
    return bool(np.asarray(x))
