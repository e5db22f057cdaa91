"""The equations bound to floats (``robots/float_model.py``) against the hand-written point models.

Both robots, at random poses of their workspace with their nominal
geometry: the 14 quantities the point models restate agree to rounding
(relative 1e-9; the two sometimes write an expression in another order).
The point models themselves are checked against independent references in
``tests/test_fivebar_point.py`` and ``tests/test_rpr3_point.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ampt_cli.config import load_config
from ampt_cli.robots.fivebar import equations as fb_eq
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.robots.float_model import FloatModel
from ampt_cli.robots.rpr3 import equations as rp_eq
from ampt_cli.robots.rpr3 import point as rp

ROOT = Path(__file__).resolve().parent.parent


def _setup(robot: str, k: int = 40):
    rng = np.random.default_rng(7)
    if robot == "fivebar":
        cfg = load_config(ROOT / "configs" / "dextar.toml").robot
        xi = np.array([0.5 * sum(cfg.nominal[n]) for n in fp.XI_NAMES])
        x = np.column_stack([rng.uniform(-0.08, 0.08, k), rng.uniform(0.05, 0.14, k)])
        q = fp.ik(x, xi, (1, -1))
        mod, pm = fb_eq, fp
    else:
        cfg = load_config(ROOT / "configs" / "3rpr.toml")
        robot_s = cfg.robot
        xi = np.array([0.5 * sum(robot_s.nominal[n]) for n in rp.XI_NAMES])
        x0 = np.array([0.5 * (lo + hi) for lo, hi in cfg.initial.pose])
        x = x0 + rng.uniform(-0.01, 0.01, (k, 3)) * np.array([1.0, 1.0, 5.0])
        q = rp.ik(x, xi)
        mod, pm = rp_eq, rp
        cfg = robot_s
    dyn = np.array([0.5 * sum(cfg.dynamics[n]) for n in mod.DYN_NAMES])
    ok = np.all(np.isfinite(q), axis=-1)
    n, m = mod.N_POSE, mod.N_JOINT
    v, acc = rng.standard_normal((k, n)) * 0.2, rng.standard_normal((k, n))
    qd, qdd = rng.standard_normal((k, m)), rng.standard_normal((k, m))
    return FloatModel(mod), pm, x[ok], q[ok], xi, dyn, v[ok], acc[ok], qd[ok], qdd[ok]


def _close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, what
    scale = np.max(np.abs(b), axis=tuple(range(1, b.ndim)) or None, keepdims=True) if b.ndim > 1 else np.abs(b)
    err = np.abs(a - b) - (1e-9 * np.maximum(scale, 1e-12) + 1e-15)
    assert np.all(err <= 0), f"{what}: largest excess {np.max(err):.3g}"


@pytest.mark.parametrize("robot", ["fivebar", "3rpr"])
def test_float_binding_is_the_point_model(robot):
    fm, pm, x, q, xi, dyn, v, acc, qd, qdd = _setup(robot)
    assert len(x) >= 20
    _close(fm.lce(x, q, xi) + 1.0, pm.lce(x, q, xi) + 1.0, "lce")
    for name in ("jac_A", "b_diag", "jac_B", "det_A", "jinv", "jacobian"):
        _close(getattr(fm, name)(x, q, xi), getattr(pm, name)(x, q, xi), name)
    _close(fm.rhs_b(x, v, q, qd, xi), pm.rhs_b(x, v, q, qd, xi), "rhs_b")
    _close(fm.joint_velocity(x, v, q, xi), pm.joint_velocity(x, v, q, xi), "joint_velocity")
    _close(fm.joint_acceleration(x, v, acc, q, qd, xi), pm.joint_acceleration(x, v, acc, q, qd, xi),
           "joint_acceleration")
    _close(fm.idm(x, acc, q, qd, qdd, dyn, xi), pm.idm(x, acc, q, qd, qdd, dyn, xi), "idm")
    tau = pm.idm(x, acc, q, qd, qdd, dyn, xi)
    _close(fm.ddm_acc_point(x, q, qd, qdd, tau, dyn, xi), pm.ddm_acc_point(x, q, qd, qdd, tau, dyn, xi), "ddm")
    want = pm.mass_matrix(x, xi, dyn, (1, -1), q) if robot == "fivebar" else pm.mass_matrix(x, q, xi, dyn)
    _close(fm.mass_matrix(x, q, xi, dyn), want, "mass_matrix")


def test_float_binding_keeps_the_dynamic_layout_of_the_spec():
    fm = FloatModel(fb_eq)
    dyn = np.arange(1.0, 8.0)  # zz1 zz2 mp fs1 fs2 off1 off2
    mp, zz, fs, off = fm._dyn(dyn)
    assert mp.tolist() == [3.0, 3.0] and zz.tolist() == [1.0, 2.0] and fs.tolist() == [4.0, 5.0]
    assert off.tolist() == [6.0, 7.0]
