"""Equations of motion of the true five-bar in pose coordinates, and RK4.

Generalised coordinates: the pose x; the joints follow from q = ik(x) (the
leg working modes never change), q̇ = Jinv ẋ and q̈ = Jinv ẍ + B⁻¹ b
(FKM1/FKM2, eqs. 6-7).  Bodies (planar, rigid):

* platform: point mass mp, velocity ẋ;
* motor side i (rotor + proximal link): inertia ZZi about the motor axis,
  angular velocity q̇i = Jinv_i ẋ;
* distal link i: mass mi, centre of mass G = (1 − κ) C + κ P on the segment
  elbow C → platform P, inertia Ii about G, angle φi = atan2(vi, ui).

Every body velocity is linear in ẋ, V_b = J_b(x) ẋ, and its acceleration is
J_b ẍ + a_b0(x, ẋ) where a_b0 is the acceleration the body has when ẍ = 0.
d'Alembert's principle (virtual power) gives

    M(x) ẍ + h(x, ẋ) = Q,   M = Σ J_bᵀ M_b J_b,   h = Σ J_bᵀ M_b a_b0,

which equals the Lagrange form M ẍ + Ṁ ẋ − ½ ∂(ẋᵀ M ẋ)/∂x = Q (no finite
differences are needed; energy conservation is checked in the tests).
Generalised force of the joint torques, from the virtual work
τ·δq = τ·Jinv δx: Q = Jinvᵀ (τ − Fs tanh(q̇/ω0) − Off − c q̇), minus the
passive-joint damping.  M stays regular at Type 2 singularities (Jinv,
the elbow and the distal-link velocities are finite there), so the motion
crosses them without special treatment; Q loses the component along the
null vector of A there, which is left to momentum.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from ampt_cli.robots.fivebar import point as fp
from ampt_cli.simulate.truth_robot import TrueRobot

__all__ = ["PoseDynamics", "pose_dynamics", "kinetic_energy", "stiff_step", "Integrator"]


@dataclass
class PoseDynamics:
    """Everything the dynamics computes at one (batch of) state(s)."""

    acc: np.ndarray  # (..., 2) ẍ
    q: np.ndarray  # (..., 2) tracker joints θ − δ
    qd: np.ndarray  # (..., 2)
    qdd: np.ndarray  # (..., 2)
    M: np.ndarray  # (..., 2, 2)


def _terms(robot: TrueRobot, x: np.ndarray, v: np.ndarray):
    xi = robot.xi
    q = fp.ik(x, xi, robot.working)
    Ji = fp.jinv(x, q, xi)  # (..., leg, coord)
    qd = np.einsum("...ij,...j->...i", Ji, v)
    bd = fp.b_diag(x, q, xi)
    qdd0 = fp.rhs_b(x, v, q, qd, xi) / bd  # q̈ when ẍ = 0
    th = q + xi[5:7]
    c, s = np.cos(th), np.sin(th)
    l1 = xi[0:2]
    # motor side
    M = np.einsum("...ki,k,...kj->...ij", Ji, robot.zz, Ji)
    h = np.einsum("...ki,k,...k->...i", Ji, robot.zz, qdd0)
    M = M + robot.mp * np.eye(2)
    uv = fp.distal_vectors(x, q, xi)  # (..., leg, 2)
    eye = np.eye(2)
    omega_d = []
    Jphis = []
    for i in range(2):
        e_i = np.stack([-s[..., i], c[..., i]], axis=-1) * l1[i]  # (..., 2) dC/dθ
        JC = e_i[..., :, None] * Ji[..., i, None, :]  # (..., 2, 2) elbow velocity Jacobian
        aC0 = e_i * qdd0[..., i, None] - l1[i] * np.stack([c[..., i], s[..., i]], axis=-1) * (qd[..., i, None] ** 2)
        kap = robot.distal_com[i]
        Jg = (1.0 - kap) * JC + kap * eye
        ag0 = (1.0 - kap) * aC0
        m = robot.distal_mass[i]
        M = M + m * np.einsum("...ki,...kj->...ij", Jg, Jg)
        h = h + m * np.einsum("...ki,...k->...i", Jg, ag0)
        u, w = uv[..., i, 0], uv[..., i, 1]
        rho2 = u * u + w * w
        perp = np.stack([-w, u], axis=-1) / rho2[..., None]  # dφ/d(u, v)
        Jphi = np.einsum("...k,...kj->...j", perp, eye - JC)  # (..., 2)
        phidd0 = np.einsum("...k,...k->...", perp, -aC0)
        I = robot.distal_inertia[i]
        M = M + I * Jphi[..., :, None] * Jphi[..., None, :]
        h = h + I * Jphi * phidd0[..., None]
        Jphis.append(Jphi)
        omega_d.append(np.einsum("...j,...j->...", Jphi, v))
    return q, Ji, qd, qdd0, M, h, Jphis, omega_d


def pose_dynamics(robot: TrueRobot, x, v, tau) -> PoseDynamics:
    """ẍ of the true robot under the applied joint torques ``tau``.

    Parameters
    ----------
    robot : TrueRobot
    x, v : (..., 2) pose (m) and velocity (m/s).
    tau : (..., 2) torques applied by the motors (N·m).

    Returns
    -------
    PoseDynamics with ẍ, q, q̇, q̈ and M.
    """
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    q, Ji, qd, qdd0, M, h, Jphis, omega_d = _terms(robot, x, v)
    net = (np.asarray(tau, dtype=np.float64) - robot.fs * np.tanh(qd / robot.coulomb_omega)
           - robot.off - robot.viscous * qd)
    Q = np.einsum("...ki,...k->...i", Ji, net)
    if robot.passive_damping:
        cp = robot.passive_damping
        for i in range(2):  # elbow i: relative rate φ̇i − θ̇i
            rel = omega_d[i] - qd[..., i]
            Q = Q - cp * rel[..., None] * (Jphis[i] - Ji[..., i, :])
        rel = omega_d[0] - omega_d[1]  # platform joint
        Q = Q - cp * rel[..., None] * (Jphis[0] - Jphis[1])
    rhs = Q - h
    det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    acc = np.stack([
        (M[..., 1, 1] * rhs[..., 0] - M[..., 0, 1] * rhs[..., 1]) / det,
        (M[..., 0, 0] * rhs[..., 1] - M[..., 1, 0] * rhs[..., 0]) / det,
    ], axis=-1)
    qdd = np.einsum("...ij,...j->...i", Ji, acc) + qdd0
    return PoseDynamics(acc=acc, q=q, qd=qd, qdd=qdd, M=M)


def kinetic_energy(robot: TrueRobot, x, v) -> np.ndarray:
    """½ ẋᵀ M(x) ẋ (J), ``(...)``."""
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    M = _terms(robot, x, v)[4]
    return 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)


def _constants(robot: TrueRobot) -> tuple:
    """The robot as a flat tuple of floats for the scalar fast path."""
    xi = [float(a) for a in robot.xi]
    legs = []
    for i, sgn in enumerate((1.0, -1.0)):
        legs.append((
            sgn * xi[4] / 2.0, xi[i], xi[2 + i], xi[5 + i], float(robot.working[i]),
            float(robot.zz[i]), float(robot.fs[i]), float(robot.off[i]), float(robot.viscous[i]),
            float(robot.distal_mass[i]), float(robot.distal_com[i]), float(robot.distal_inertia[i]),
        ))
    return (tuple(legs), float(robot.mp), float(robot.coulomb_omega), float(robot.passive_damping))


def _acc_fast(k: tuple, x: float, y: float, vx: float, vy: float, t1: float, t2: float):
    """Scalar twin of :func:`pose_dynamics` for one state (same formulas).

    Returns (ẍ, ÿ, q̇1, q̇2).  Integrating a single recording calls this
    ~16 000 times; plain floats are ~20x faster than numpy on 2-vectors.
    The tests check it against the batched version.
    """
    legs, mp, om0, cp = k
    m00 = m11 = mp
    m01 = 0.0
    h0 = h1 = 0.0
    q0 = q1 = 0.0
    taus = (t1, t2)
    out_qd = []
    jrows = []
    jphis = []
    wphis = []
    for i in range(2):
        hd, l1, l2, dl, wm, zz, fs, off, visc, m, kap, inert = legs[i]
        px = x + hd
        r2 = px * px + y * y
        r = math.sqrt(r2)
        cc = (r2 + l1 * l1 - l2 * l2) / (2.0 * l1 * r)
        th = math.atan2(y, px) + wm * math.acos(cc)
        c = math.cos(th)
        s = math.sin(th)
        u = px - l1 * c
        w = y - l1 * s
        bb = l1 * (u * s - w * c)  # B_ii / 2
        j0 = -u / bb
        j1 = -w / bb
        qd = j0 * vx + j1 * vy
        ud = vx + l1 * s * qd
        wd = vy - l1 * c * qd
        qdd0 = (-(ud * ud + wd * wd) - l1 * qd * qd * (u * c + w * s)) / bb
        # motor side
        m00 += zz * j0 * j0
        m01 += zz * j0 * j1
        m11 += zz * j1 * j1
        h0 += zz * j0 * qdd0
        h1 += zz * j1 * qdd0
        # distal bar
        ex = -l1 * s
        ey = l1 * c
        ax0 = ex * qdd0 - l1 * c * qd * qd
        ay0 = ey * qdd0 - l1 * s * qd * qd
        a = 1.0 - kap
        g00 = a * ex * j0 + kap
        g01 = a * ex * j1
        g10 = a * ey * j0
        g11 = a * ey * j1 + kap
        m00 += m * (g00 * g00 + g10 * g10)
        m01 += m * (g00 * g01 + g10 * g11)
        m11 += m * (g01 * g01 + g11 * g11)
        h0 += m * a * (g00 * ax0 + g10 * ay0)
        h1 += m * a * (g01 * ax0 + g11 * ay0)
        rho2 = u * u + w * w
        pxp = -w / rho2
        pyp = u / rho2
        pe = pxp * ex + pyp * ey
        f0 = pxp - pe * j0
        f1 = pyp - pe * j1
        phidd0 = -(pxp * ax0 + pyp * ay0)
        m00 += inert * f0 * f0
        m01 += inert * f0 * f1
        m11 += inert * f1 * f1
        h0 += inert * f0 * phidd0
        h1 += inert * f1 * phidd0
        net = taus[i] - fs * math.tanh(qd / om0) - off - visc * qd
        q0 += j0 * net
        q1 += j1 * net
        out_qd.append(qd)
        jrows.append((j0, j1))
        jphis.append((f0, f1))
        wphis.append(f0 * vx + f1 * vy)
    if cp:
        for i in range(2):
            rel = wphis[i] - out_qd[i]
            q0 -= cp * rel * (jphis[i][0] - jrows[i][0])
            q1 -= cp * rel * (jphis[i][1] - jrows[i][1])
        rel = wphis[0] - wphis[1]
        q0 -= cp * rel * (jphis[0][0] - jphis[1][0])
        q1 -= cp * rel * (jphis[0][1] - jphis[1][1])
    r0 = q0 - h0
    r1 = q1 - h1
    det = m00 * m11 - m01 * m01
    return (m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det, out_qd[0], out_qd[1]


def _rk4(k: tuple, x, y, vx, vy, t1, t2, h):
    """One classical RK4 step of (x, ẋ) under held torques (scalar)."""
    a1x, a1y, qa, qb = _acc_fast(k, x, y, vx, vy, t1, t2)
    h2 = 0.5 * h
    v2x, v2y = vx + h2 * a1x, vy + h2 * a1y
    a2x, a2y, _, _ = _acc_fast(k, x + h2 * vx, y + h2 * vy, v2x, v2y, t1, t2)
    v3x, v3y = vx + h2 * a2x, vy + h2 * a2y
    a3x, a3y, _, _ = _acc_fast(k, x + h2 * v2x, y + h2 * v2y, v3x, v3y, t1, t2)
    v4x, v4y = vx + h * a3x, vy + h * a3y
    a4x, a4y, _, _ = _acc_fast(k, x + h * v3x, y + h * v3y, v4x, v4y, t1, t2)
    h6 = h / 6.0
    return (
        x + h6 * (vx + 2.0 * v2x + 2.0 * v3x + v4x),
        y + h6 * (vy + 2.0 * v2y + 2.0 * v3y + v4y),
        vx + h6 * (a1x + 2.0 * a2x + 2.0 * a3x + a4x),
        vy + h6 * (a1y + 2.0 * a2y + 2.0 * a3y + a4y),
        (qa, qb),
    )


def stiff_step(robot: TrueRobot) -> float:
    """Largest RK4 step that is stable on the dry-friction stiffness (s).

    Near q̇i = 0 the term Fs tanh(q̇/ω0) has slope Fs/ω0 against a joint
    inertia of at least ZZi: eigenvalue ≤ max Fs/(ω0 min ZZ); RK4 is stable
    for h·λ < 2.78, we take h·λ <= 1.5.
    """
    lam = float(np.max(robot.fs)) / (robot.coulomb_omega * float(np.min(robot.zz)))
    return 1.5 / lam if lam > 0 else np.inf


class Integrator:
    """Stiffness-aware RK4 over held torques (zero-order hold).

    A step of length ``h`` is one RK4 step, unless a joint velocity comes
    within ``band``·ω0 of zero during it (or changes sign): then the step is
    redone with sub-steps of :func:`stiff_step`, so the steep part of the
    tanh dry friction is resolved.  A state exactly at rest whose
    acceleration is exactly zero stays put.
    """

    def __init__(self, robot: TrueRobot, band: float = 10.0):
        self.k = _constants(robot)
        self.lim = band * robot.coulomb_omega
        self.h_stiff = stiff_step(robot)
        self.substeps = 0  # statistics

    def step(self, state: tuple[float, float, float, float], tau, h: float):
        """Advance ``state`` = (x, y, ẋ, ẏ) by ``h`` under torques ``tau``."""
        x, y, vx, vy = state
        t1, t2 = float(tau[0]), float(tau[1])
        nx, ny, nvx, nvy, qd0 = _rk4(self.k, x, y, vx, vy, t1, t2, h)
        if vx == 0.0 and vy == 0.0 and nvx == 0.0 and nvy == 0.0 and nx == x and ny == y:
            return state
        _, _, qa, qb = _acc_fast(self.k, nx, ny, nvx, nvy, t1, t2)
        lim = self.lim
        near = any(
            min(abs(a), abs(b)) < lim or (a > 0.0) != (b > 0.0) for a, b in ((qd0[0], qa), (qd0[1], qb))
        )
        if not near:
            return nx, ny, nvx, nvy
        n = max(1, math.ceil(h / self.h_stiff))
        hs = h / n
        self.substeps += n
        for _ in range(n):
            x, y, vx, vy, _ = _rk4(self.k, x, y, vx, vy, t1, t2, hs)
        return x, y, vx, vy
