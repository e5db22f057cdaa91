"""Desired rest-to-rest motions along paths of the pose plane.

A trajectory is a path p(s) (arc length s; a straight line, or a line with
one smooth turn, :class:`Path`) and a profile s(t) made of phases: holds,
cruises (zero acceleration) and smooth speed changes from v0 to v1 over T
with s̈ = (v1 − v0)/T · (1 − cos 2πτ/T) (peak 2|v1 − v0|/T, zero
acceleration and finite jerk at both ends).  The geometry is planned with
the identified (nominal) model, the one the controller knows.

Kinds (the crossing point xs is snapped onto the nominal Type 2 locus; n̂
is the locus normal pointing from the homing pose's side to the other
side, t the unit tangent of :func:`type2_locus_tangent`):

* ``crossing``: d = cos α t + sin α n̂ through xs, speed v_sing held over
  ``cruise_length`` centred on xs (zero desired acceleration there: the
  non-degeneracy condition), accelerate before, decelerate after; when the
  straight line never gets clear of the curved locus on the far side
  (grazing angles), the path turns towards n̂ after the cruise.
* ``cross-back``: the crossing, a pause, and the same path back through xs
  at v_sing to the start.
* ``bounce``: along d towards xs: accelerate to v_sing, brake at
  ``bounce_brake``·a_max (where the actuators can still push along the
  locus normal) down to ``bounce_slow_speed``, and stop over
  ``bounce_slow_length`` at the turn point ``bounce_offset`` (measured along
  n̂) before the locus (zero velocity next to the locus: the non-degeneracy
  condition is violated); a pause, and back the same way.
* ``inside``: along the tangent t, on the line ``inside_offset`` from xs on
  the homing side, peak speed v_sing; it never comes near the locus.

Each end lies at least ``clearance`` away from both singularity types
(|sin φ| of the distal links and of each leg's proximal/distal angle): a
side is lengthened (with gentler accelerations) until it does.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ampt_cli.errors import InputError
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.simulate.settings import KINDS, SimSettings

__all__ = ["Phase", "Profile", "Path", "Trajectory", "snap_to_locus", "clearances", "build_trajectory"]

_TWO_PI = 2.0 * math.pi
_S_MAX = 0.12  # m, longest side of a path (from the crossing point)


@dataclass(frozen=True)
class Phase:
    """Speed change v0 → v1 over ``T`` (v0 == v1: cruise or hold)."""

    T: float
    v0: float
    v1: float

    def state(self, tau: np.ndarray):
        """(s − s_start, ṡ, s̈) at times ``tau`` in [0, T]."""
        T, v0, dv = self.T, self.v0, self.v1 - self.v0
        if T <= 0.0:
            z = np.zeros_like(tau)
            return z, z + v0, z
        w = _TWO_PI / T
        a = dv / T * (1.0 - np.cos(w * tau))
        v = v0 + dv / T * (tau - np.sin(w * tau) / w)
        s = v0 * tau + dv / T * (0.5 * tau * tau + (np.cos(w * tau) - 1.0) / (w * w))
        return s, v, a

    @property
    def length(self) -> float:
        return 0.5 * (self.v0 + self.v1) * self.T


@dataclass(frozen=True)
class Profile:
    """A sequence of phases starting at s = ``s0`` at t = 0."""

    s0: float
    phases: tuple[Phase, ...]

    @property
    def duration(self) -> float:
        return sum(p.T for p in self.phases)

    def __call__(self, t):
        """(s, ṡ, s̈) at times ``t`` (array); constant after the end."""
        t = np.asarray(t, dtype=np.float64)
        s = np.full(t.shape, np.nan)
        v = np.zeros(t.shape)
        a = np.zeros(t.shape)
        t0, s_start = 0.0, self.s0
        done = np.zeros(t.shape, dtype=bool)
        for p in self.phases:
            sel = (~done) & (t < t0 + p.T)
            if np.any(sel):
                ds, vv, aa = p.state(t[sel] - t0)
                s[sel], v[sel], a[sel] = s_start + ds, vv, aa
            done |= sel
            t0 += p.T
            s_start += p.length
        s[~done] = s_start
        return s, v, a


_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)
_GL_X = 0.5 * (_GL_X + 1.0)  # nodes on [0, 1]
_GL_W = 0.5 * _GL_W


@dataclass(frozen=True)
class Path:
    """Arc-length parametrised planar curve through ``origin`` (s = 0).

    Straight with heading ψ0 up to ``s_turn``, then the heading turns by
    ``turn`` (rad) over ``turn_length`` with a quintic smoothstep (curvature
    continuous, so the desired acceleration is too), then straight again.
    ``turn = 0``: a straight line.
    """

    origin: np.ndarray
    psi0: float
    turn: float = 0.0
    s_turn: float = 0.0
    turn_length: float = 1.0

    def heading(self, s):
        """(ψ, κ = dψ/ds) at arc lengths ``s``."""
        s = np.asarray(s, dtype=np.float64)
        u = np.clip((s - self.s_turn) / self.turn_length, 0.0, 1.0)
        psi = self.psi0 + self.turn * u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
        inside = (s > self.s_turn) & (s < self.s_turn + self.turn_length)
        kappa = np.where(inside, self.turn / self.turn_length * 30.0 * u * u * (1.0 - u) ** 2, 0.0)
        return psi, kappa

    def _turn_table(self):
        n = 400
        nodes = self.s_turn + np.linspace(0.0, self.turn_length, n + 1)
        a, b = nodes[:-1], nodes[1:]
        pts = a[:, None] + (b - a)[:, None] * _GL_X
        psi, _ = self.heading(pts)
        seg = np.stack([np.cos(psi) @ _GL_W, np.sin(psi) @ _GL_W], axis=-1) * (b - a)[:, None]
        cum = np.concatenate([np.zeros((1, 2)), np.cumsum(seg, axis=0)])
        start = self.origin + self.s_turn * np.array([math.cos(self.psi0), math.sin(self.psi0)])
        return nodes, start + cum

    def point(self, s):
        """Positions ``(..., 2)`` at arc lengths ``s``."""
        s = np.asarray(s, dtype=np.float64)
        d0 = np.array([math.cos(self.psi0), math.sin(self.psi0)])
        out = self.origin + s[..., None] * d0
        if self.turn == 0.0:
            return out
        nodes, table = self._turn_table()
        after = s > self.s_turn
        if np.any(after):
            sa = np.minimum(s[after], nodes[-1])
            k = np.clip(np.searchsorted(nodes, sa, side="right") - 1, 0, len(nodes) - 2)
            a = nodes[k]
            pts = a[:, None] + (sa - a)[:, None] * _GL_X
            psi, _ = self.heading(pts)
            seg = np.stack([np.cos(psi) @ _GL_W, np.sin(psi) @ _GL_W], axis=-1) * (sa - a)[:, None]
            p = table[k] + seg
            psi1 = self.psi0 + self.turn
            extra = np.maximum(s[after] - nodes[-1], 0.0)
            p = p + extra[:, None] * np.array([math.cos(psi1), math.sin(psi1)])
            out[after] = p
        return out


@dataclass(frozen=True)
class Trajectory:
    """Desired motion: line origin + s·direction, profile s(t)."""

    kind: str
    path: Path
    profile: Profile
    crossing_point: np.ndarray  # (2,) snapped crossing point
    normal: np.ndarray  # (2,) locus normal, homing side -> other side
    tangent: np.ndarray  # (2,)
    peak_acc: float  # m/s², largest desired |s̈|

    @property
    def duration(self) -> float:
        return self.profile.duration

    def __call__(self, t):
        """Desired pose, velocity, acceleration at times ``t``: 3 arrays ``(..., 2)``."""
        s, v, a = self.profile(t)
        psi, kappa = self.path.heading(s)
        tan = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
        nor = np.stack([-np.sin(psi), np.cos(psi)], axis=-1)
        return (self.path.point(s), v[..., None] * tan,
                a[..., None] * tan + (v * v * kappa)[..., None] * nor)

    @property
    def start(self) -> np.ndarray:
        return self(np.array([0.0]))[0][0]

    @property
    def end(self) -> np.ndarray:
        return self(np.array([self.duration]))[0][0]

    def to_dict(self) -> dict:
        return {
            "origin": [float(v) for v in self.path.origin],
            "direction": [math.cos(self.path.psi0), math.sin(self.path.psi0)],
            "turn_deg": math.degrees(self.path.turn),
            "crossing_point": [float(v) for v in self.crossing_point],
            "locus_normal": [float(v) for v in self.normal],
            "locus_tangent": [float(v) for v in self.tangent],
            "start": [float(v) for v in self.start],
            "end": [float(v) for v in self.end],
            "duration": float(self.duration),
            "peak_acceleration": float(self.peak_acc),
        }


def snap_to_locus(x0, xi, working, iterations: int = 20) -> np.ndarray:
    """Nearest point of the Type 2 locus det A(x, ik(x)) = 0 from ``x0`` (Newton along the gradient)."""
    x = np.asarray(x0, dtype=np.float64).copy()
    for _ in range(iterations):
        q = fp.ik(x, xi, working)
        g = fp.det_A(x, q, xi)
        grad = fp.det_A_gradient(x, xi, working)
        step = g / float(grad @ grad) * grad
        x = x - step
        if not np.all(np.isfinite(x)):
            raise InputError(f"simulator.crossing_point {list(map(float, x0))}: no Type 2 singularity nearby (expected a point near the locus, e.g. [0.0, 0.0844])")
        if float(np.hypot(*step)) < 1e-15:
            break
    return x


def clearances(x, xi, working):
    """Distances to the singularities at poses ``x`` (..., 2).

    Returns
    -------
    (sin_distal, type1) : |sin φ| of the distal links (Type 2) and the
    smaller |B_ii| / (2 ℓi1 ℓi2) of the two legs (Type 1; the sine of the
    proximal/distal angle); NaN where unreachable.
    """
    q = fp.ik(x, xi, working)
    s2 = np.abs(fp.sin_distal(x, q, xi))
    bd = np.abs(fp.b_diag(x, q, xi)) / (2.0 * np.asarray(xi)[0:2] * np.asarray(xi)[2:4])
    return s2, np.min(bd, axis=-1)


def _mode_at(p, xi, working) -> float:
    return float(np.sign(fp.det_A(p, fp.ik(p, xi, working), xi)))


def _side_length(path: Path, sign: float, s_min: float, clearance: float, xi, working, mode: float,
                 s_max: float | None = None, step: float = 0.0005):
    """Smallest S >= s_min with path(sign·S) clear of both singularity types and in ``mode``.

    The poses between s_min and S must all be in ``mode`` (the path may not
    come back across the locus).
    """
    S = np.arange(s_min, _S_MAX if s_max is None else s_max, step)
    if S.size == 0:
        return None
    p = path.point(sign * S)
    s2, t1 = clearances(p, xi, working)
    q = fp.ik(p, xi, working)
    m = np.sign(fp.det_A(p, q, xi))
    ok_mode = np.cumprod(m == mode).astype(bool)
    good = ok_mode & np.isfinite(s2) & (s2 >= clearance) & (t1 >= clearance)
    if not np.any(good):
        return None
    return float(S[np.argmax(good)])


def _check_path(xs_line, xi, working, want_changes: int, what: str):
    q = fp.ik(xs_line, xi, working)
    if not np.all(np.isfinite(q)):
        raise InputError(f"{what}: the desired path leaves the workspace (expected other simulator settings or another alpha)")
    s2, t1 = clearances(xs_line, xi, working)
    if np.min(t1) < 0.05:
        raise InputError(f"{what}: the desired path comes within |sin| = {np.min(t1):.3f} of a Type 1 singularity (expected a path away from it)")
    sg = np.sign(fp.det_A(xs_line, q, xi))
    sg = sg[sg != 0]  # a sample exactly on the locus is no extra change
    changes = int(np.count_nonzero(sg[1:] != sg[:-1]))
    if changes != want_changes:
        raise InputError(f"{what}: the desired path changes assembly mode {changes} times in the nominal model (expected {want_changes})")


def _centripetal_peak(path: Path, S2: float, v: float, w: float) -> float:
    """Largest ṡ² κ on the far side when decelerating from v at s = w/2 to rest at S2."""
    prof = Profile(0.5 * w, (Phase(2.0 * (S2 - 0.5 * w) / v, v, 0.0),))
    s, sd, _ = prof(np.linspace(0.0, prof.duration, 801))
    _, kappa = path.heading(s)
    return float(np.max(sd * sd * np.abs(kappa)))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def build_trajectory(kind: str, s: SimSettings, xi_nom, working, alpha_deg: float, v_sing: float) -> Trajectory:
    """Plan the desired motion of ``kind`` with the nominal geometry.

    Raises
    ------
    InputError
        Unknown kind, alpha outside (0, 180), v_sing <= 0, or no clear start
        / end pose for these settings.
    """
    if kind not in KINDS:
        raise InputError(f"kind {kind!r}: unknown (expected one of: {', '.join(KINDS)})")
    if not (0.0 < alpha_deg < 180.0):
        raise InputError(f"--alpha {alpha_deg:g}: out of range (expected an angle in (0, 180) degrees to the locus)")
    if not (v_sing > 0.0) or not math.isfinite(v_sing):
        raise InputError(f"--v-sing {v_sing:g}: not positive (expected a speed > 0 m/s)")
    xi = np.asarray(xi_nom, dtype=np.float64)
    xs = snap_to_locus(np.array(s.crossing_point), xi, working)
    grad = fp.det_A_gradient(xs, xi, working)
    home = np.array(s.homing_pose)
    home_mode = _mode_at(home, xi, working)
    if not home_mode:
        raise InputError(f"simulator.homing_pose {list(home)}: singular or unreachable (expected a pose of a definite assembly mode)")
    normal = -home_mode * grad / float(np.hypot(*grad))  # homing side -> other side
    tangent = fp.type2_locus_tangent(xs, xi, working)
    alpha = math.radians(alpha_deg)
    v = float(v_sing)
    da = v * v / s.a_max  # distance of a speed change 0 <-> v at peak acceleration a_max
    w = s.cruise_length
    what = f"{kind} alpha={alpha_deg:g} v_sing={v_sing:g}"

    def need(S):
        if S is None:
            raise InputError(f"{what}: no start / end pose clear of the singularities (|sin| >= {s.clearance:g}) "
                             f"within {_S_MAX:g} m of the crossing point (expected another alpha, a lower "
                             "v_sing or other simulator settings)")
        return S

    d = math.cos(alpha) * tangent + math.sin(alpha) * normal
    psi_d = math.atan2(d[1], d[0])
    if kind in ("crossing", "cross-back", "bounce"):
        origin = xs
        path = Path(origin=xs, psi0=psi_d)
    else:
        origin = xs - s.inside_offset * normal
        path = Path(origin=origin, psi0=math.atan2(tangent[1], tangent[0]))
    if kind in ("crossing", "cross-back", "inside"):
        mode_far = -home_mode if kind != "inside" else home_mode
        S1 = need(_side_length(path, -1.0, 0.5 * w + da, s.clearance, xi, working, home_mode))
        S2 = _side_length(path, +1.0, 0.5 * w + da, s.clearance, xi, working, mode_far)
        if S2 is None and kind != "inside":
            # the straight line never gets clear on the far side (grazing
            # crossings through a curved locus): turn towards the normal, on
            # an arc long enough for the centripetal acceleration to stay
            # near a_max (lengthened by 25 % steps)
            turn = _wrap(math.atan2(normal[1], normal[0]) - psi_d)
            length = s.turn_length
            for _ in range(12):
                path = Path(origin=xs, psi0=psi_d, turn=turn, s_turn=0.5 * w, turn_length=length)
                S2 = _side_length(path, +1.0, 0.5 * w + da, s.clearance, xi, working, mode_far)
                if S2 is not None and _centripetal_peak(path, S2, v, w) <= s.a_max:
                    break
                length *= 1.25
        S2 = need(S2)
        t1 = 2.0 * (S1 - 0.5 * w) / v
        t2 = 2.0 * (S2 - 0.5 * w) / v
        tc = w / v
        phases = [Phase(s.rest_before, 0.0, 0.0), Phase(t1, 0.0, v), Phase(tc, v, v), Phase(t2, v, 0.0)]
        if kind == "cross-back":
            phases += [Phase(s.turn_pause, 0.0, 0.0), Phase(t2, 0.0, -v), Phase(tc, -v, -v), Phase(t1, -v, 0.0)]
        phases.append(Phase(s.rest_after, 0.0, 0.0))
        prof = Profile(-S1, tuple(phases))
        changes = {"crossing": 1, "cross-back": 2, "inside": 0}[kind]
    else:  # bounce
        # approach: accelerate to v, brake (at bounce_brake·a_max, far from the locus
        # where the actuators can still push along its normal) down to the
        # creep speed, then stop over bounce_slow_length at the turn point
        # bounce_offset before the locus (zero velocity there); come back
        # the same way
        turn_s = -s.bounce_offset / math.sin(alpha)  # offset measured along the locus normal
        vs = min(s.bounce_slow_speed, v)
        ls = s.bounce_slow_length
        dd = (v * v - vs * vs) / (s.bounce_brake * s.a_max)  # braking distance at peak bounce_brake·a_max
        shifted = Path(origin=xs + turn_s * d, psi0=psi_d)
        S1 = need(_side_length(shifted, -1.0, da + dd + ls, s.clearance, xi, working, home_mode))
        ta = 2.0 * (S1 - dd - ls) / v
        tb = 2.0 * dd / (v + vs)
        tl = 2.0 * ls / vs
        go = (Phase(ta, 0.0, v), Phase(tb, v, vs), Phase(tl, vs, 0.0))
        back = (Phase(tl, 0.0, -vs), Phase(tb, -vs, -v), Phase(ta, -v, 0.0))
        prof = Profile(turn_s - S1, (Phase(s.rest_before, 0.0, 0.0), *go, Phase(s.turn_pause, 0.0, 0.0), *back,
                                     Phase(s.rest_after, 0.0, 0.0)))
        changes = 0 if s.bounce_offset > 0 else -1
    traj = Trajectory(kind=kind, path=path, profile=prof, crossing_point=xs, normal=normal, tangent=tangent, peak_acc=0.0)
    tt = np.linspace(0.0, traj.duration, 4001)
    pos, _, acc = traj(tt)
    traj = dataclasses.replace(traj, peak_acc=float(np.max(np.hypot(acc[:, 0], acc[:, 1]))))
    if changes >= 0:
        _check_path(pos, xi, working, changes, what)
    if kind == "inside":
        s2, _ = clearances(pos, xi, working)
        if np.min(s2) < s.clearance:
            raise InputError(f"{what}: the inside move comes within |sin| = {np.min(s2):.3f} of the locus "
                             f"(expected simulator.inside_offset larger than {s.inside_offset:g} m)")
    return traj
