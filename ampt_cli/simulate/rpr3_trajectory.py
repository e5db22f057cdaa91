"""Desired rest-to-rest motions of the 3-RPR at a fixed orientation φ_s.

Every motion keeps the orientation φ_s of ``crossing_point`` and moves P
along a straight path of the (x, y) plane, with the speed profiles of the
five-bar (:class:`~ampt_cli.simulate.trajectory.Profile`: smooth speed
changes with zero acceleration and finite jerk at both ends, cruises).  At
fixed φ the Type 2 locus is a conic of the (x, y) plane (det A is
quadratic in P); the crossing point is snapped onto it by Newton along the
gradient of det A, t is its unit tangent there and n̂ its normal pointing
from the side of ``homing_pose`` (the start aspect) to the other side.
The planning uses the nominal geometry, the one the controller knows.

* ``crossing``: the line through xs with direction d = cos α t + sin α n̂,
  speed v_sing held over ``cruise_length`` centred on xs (zero desired
  acceleration there: the non-degeneracy condition), accelerate before,
  decelerate after.  The aspect changes once.
* ``cross-back``: the crossing, a pause, and back along the same line.
* ``bounce``: along d towards xs, braking at ``bounce_brake``·a_max down to
  ``bounce_slow_speed``, stopping over ``bounce_slow_length`` at the turn
  point ``bounce_offset`` (along n̂) before the locus, a pause, and back.
  The aspect never changes.
* ``inside``: along t on the line ``inside_offset`` from xs on the start
  side, ``inside_length`` long, peak speed v_sing; it stays at
  |normalised det A| >= ``clearance``.

Each end of a crossing lies at least ``clearance`` (|normalised det A|)
away from the locus; a side is lengthened, with gentler accelerations,
until it does.  Every pose of a path keeps the leg lengths within
``stroke``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ampt_cli.errors import InputError
from ampt_cli.robots.rpr3 import point as rp
from ampt_cli.simulate.rpr3_setup import Rpr3SimSettings
from ampt_cli.simulate.settings import KINDS
from ampt_cli.simulate.trajectory import Path, Phase, Profile

__all__ = ["Rpr3Trajectory", "snap_to_locus", "clearance_and_stroke", "build_trajectory"]

_S_MAX = 0.1  # m, longest side of a path (from the crossing point)


@dataclass(frozen=True)
class Rpr3Trajectory:
    """Desired motion: a path of P at the fixed orientation ``phi``, profile s(t)."""

    kind: str
    path: Path
    profile: Profile
    phi: float  # rad, fixed orientation φ_s
    crossing_point: np.ndarray  # (3,) snapped crossing pose (x, y, φ_s)
    normal: np.ndarray  # (2,) locus normal, start side -> other side
    tangent: np.ndarray  # (2,)
    peak_acc: float = 0.0  # m/s², largest desired |p̈|

    @property
    def duration(self) -> float:
        return self.profile.duration

    def __call__(self, t):
        """Desired pose, velocity, acceleration at times ``t``: 3 arrays ``(..., 3)``."""
        s, v, a = self.profile(t)
        psi, kappa = self.path.heading(s)
        tan = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
        nor = np.stack([-np.sin(psi), np.cos(psi)], axis=-1)
        p = self.path.point(s)
        z = np.zeros(p.shape[:-1] + (1,))
        return (np.concatenate([p, z + self.phi], axis=-1),
                np.concatenate([v[..., None] * tan, z], axis=-1),
                np.concatenate([a[..., None] * tan + (v * v * kappa)[..., None] * nor, z], axis=-1))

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
            "orientation": float(self.phi),
            "crossing_point": [float(v) for v in self.crossing_point],
            "locus_normal": [float(v) for v in self.normal],
            "locus_tangent": [float(v) for v in self.tangent],
            "start": [float(v) for v in self.start],
            "end": [float(v) for v in self.end],
            "duration": float(self.duration),
            "peak_acceleration": float(self.peak_acc),
        }


def snap_to_locus(x0, xi, iterations: int = 30) -> np.ndarray:
    """Nearest point of the Type 2 locus at the orientation of ``x0`` (Newton along the (x, y) gradient)."""
    x = np.asarray(x0, dtype=np.float64).copy()
    for _ in range(iterations):
        g = rp.det_A(x, None, xi)
        grad = rp.det_A_gradient(x, xi)[:2]
        step = g / float(grad @ grad) * grad
        x[:2] = x[:2] - step
        if not np.all(np.isfinite(x)):
            raise InputError(f"simulator.crossing_point {list(map(float, x0))}: no Type 2 singularity nearby "
                             "at that orientation (expected a pose near the locus, e.g. [0.0, -0.03, -0.785398])")
        if float(np.hypot(*step)) < 1e-15:
            break
    return x


def clearance_and_stroke(x, xi, stroke):
    """(|normalised det A|, in stroke) at poses ``x`` (..., 3)."""
    rho = rp.ik(x, xi) + np.asarray(xi)[12:15]
    ok = np.all((rho >= stroke[0]) & (rho <= stroke[1]), axis=-1)
    return np.abs(rp.det_A_normalised(x, None, xi)), ok


def _poses(path: Path, s, phi: float) -> np.ndarray:
    p = path.point(np.asarray(s, dtype=np.float64))
    return np.concatenate([p, np.full(p.shape[:-1] + (1,), phi)], axis=-1)


def _side_length(path: Path, phi: float, sign: float, s_min: float, st: Rpr3SimSettings, xi, mode: float,
                 step: float = 0.0005):
    """Smallest S >= s_min with path(sign·S) at |det_n| >= clearance in ``mode``, or None.

    Every pose from 0 to S must be in stroke, and those from s_min to S in
    ``mode`` (the path may not come back across the locus).
    """
    S = np.arange(0.0, _S_MAX, step)
    x = _poses(path, sign * S, phi)
    clear, ok = clearance_and_stroke(x, xi, st.stroke)
    ok = np.cumprod(ok).astype(bool)
    m = np.sign(rp.det_A(x, None, xi))
    after = S >= s_min - 1e-12
    ok_mode = np.cumprod(np.where(after, m == mode, True)).astype(bool)
    good = after & ok & ok_mode & (clear >= st.clearance)
    if not np.any(good):
        return None
    return float(S[np.argmax(good)])


def _check_path(x, xi, st: Rpr3SimSettings, want_changes: int, what: str) -> None:
    _, ok = clearance_and_stroke(x, xi, st.stroke)
    if not np.all(ok):
        raise InputError(f"{what}: the desired path takes a leg out of the stroke {list(st.stroke)} m "
                         "(expected another alpha, a lower v_sing or other simulator settings)")
    sg = np.sign(rp.det_A(x, None, xi))
    sg = sg[sg != 0]
    changes = int(np.count_nonzero(sg[1:] != sg[:-1]))
    if changes != want_changes:
        raise InputError(f"{what}: the desired path changes aspect {changes} times in the nominal model "
                         f"(expected {want_changes})")


def build_trajectory(kind: str, st: Rpr3SimSettings, xi_nom, alpha_deg: float, v_sing: float) -> Rpr3Trajectory:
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
    xs = snap_to_locus(np.array(st.crossing_point), xi)
    phi = float(xs[2])
    grad = rp.det_A_gradient(xs, xi)[:2]
    home = np.array(st.homing_pose)
    home_mode = float(np.sign(rp.det_A(home, None, xi)))
    if not home_mode:
        raise InputError(f"simulator.homing_pose {list(home)}: singular (expected a pose of a definite aspect)")
    normal = -home_mode * grad / float(np.hypot(*grad))  # start side -> other side
    tangent = rp.type2_tangent(xs, xi)
    alpha = math.radians(alpha_deg)
    v = float(v_sing)
    da = v * v / st.a_max  # length of a speed change 0 <-> v at peak acceleration a_max
    w = st.cruise_length
    what = f"{kind} alpha={alpha_deg:g} v_sing={v_sing:g}"

    def need(S):
        if S is None:
            raise InputError(f"{what}: no start / end pose clear of the singularity (|normalised det A| >= "
                             f"{st.clearance:g}) with the legs in stroke within {_S_MAX:g} m of the crossing "
                             "point (expected another alpha, a lower v_sing or other simulator settings)")
        return S

    d = math.cos(alpha) * tangent + math.sin(alpha) * normal
    psi_d = math.atan2(d[1], d[0])
    if kind in ("crossing", "cross-back"):
        path = Path(origin=xs[:2].copy(), psi0=psi_d)
        S1 = need(_side_length(path, phi, -1.0, 0.5 * w + da, st, xi, home_mode))
        S2 = need(_side_length(path, phi, +1.0, 0.5 * w + da, st, xi, -home_mode))
        t1, t2, tc = 2.0 * (S1 - 0.5 * w) / v, 2.0 * (S2 - 0.5 * w) / v, w / v
        phases = [Phase(st.rest_before, 0.0, 0.0), Phase(t1, 0.0, v), Phase(tc, v, v), Phase(t2, v, 0.0)]
        if kind == "cross-back":
            phases += [Phase(st.turn_pause, 0.0, 0.0), Phase(t2, 0.0, -v), Phase(tc, -v, -v), Phase(t1, -v, 0.0)]
        phases.append(Phase(st.rest_after, 0.0, 0.0))
        prof = Profile(-S1, tuple(phases))
        changes = 1 if kind == "crossing" else 2
    elif kind == "inside":
        origin = xs[:2] - st.inside_offset * normal
        path = Path(origin=origin, psi0=math.atan2(tangent[1], tangent[0]))
        S = max(0.5 * st.inside_length, da)
        T = 2.0 * S / v
        prof = Profile(-S, (Phase(st.rest_before, 0.0, 0.0), Phase(T, 0.0, v), Phase(T, v, 0.0),
                            Phase(st.rest_after, 0.0, 0.0)))
        changes = 0
    else:  # bounce: brake where the actuators can still push along the normal, stop short, come back
        path = Path(origin=xs[:2].copy(), psi0=psi_d)
        turn_s = -st.bounce_offset / math.sin(alpha)  # offset measured along the locus normal
        vs = min(st.bounce_slow_speed, v)
        ls = st.bounce_slow_length
        dd = (v * v - vs * vs) / (st.bounce_brake * st.a_max)
        shifted = Path(origin=xs[:2] + turn_s * d, psi0=psi_d)
        S1 = need(_side_length(shifted, phi, -1.0, da + dd + ls, st, xi, home_mode))
        ta, tb, tl = 2.0 * (S1 - dd - ls) / v, 2.0 * dd / (v + vs), 2.0 * ls / vs
        go = (Phase(ta, 0.0, v), Phase(tb, v, vs), Phase(tl, vs, 0.0))
        back = (Phase(tl, 0.0, -vs), Phase(tb, -vs, -v), Phase(ta, -v, 0.0))
        prof = Profile(turn_s - S1, (Phase(st.rest_before, 0.0, 0.0), *go, Phase(st.turn_pause, 0.0, 0.0),
                                     *back, Phase(st.rest_after, 0.0, 0.0)))
        changes = 0 if st.bounce_offset > 0 else -1
    traj = Rpr3Trajectory(kind=kind, path=path, profile=prof, phi=phi, crossing_point=xs, normal=normal,
                          tangent=tangent)
    tt = np.linspace(0.0, traj.duration, 4001)
    pos, _, acc = traj(tt)
    traj = Rpr3Trajectory(kind=kind, path=path, profile=prof, phi=phi, crossing_point=xs, normal=normal,
                          tangent=tangent, peak_acc=float(np.max(np.hypot(acc[:, 0], acc[:, 1]))))
    if changes >= 0:
        _check_path(pos, xi, st, changes, what)
    if kind == "inside":
        clear, _ = clearance_and_stroke(pos, xi, st.stroke)
        if np.min(clear) < st.clearance:
            raise InputError(f"{what}: the inside move comes within |normalised det A| = {np.min(clear):.3f} of "
                             f"the locus (expected simulator.inside_offset larger than {st.inside_offset:g} m "
                             "or a shorter inside_length)")
    return traj
