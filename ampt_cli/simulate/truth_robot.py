"""The "true" robot of a simulation: what the identified model gets wrong.

The identified model (the Config: nominal geometry, Table II) is what the
controller and the tracker know.  The true robot differs:

* geometry drawn (seeded) inside the Table I intervals, off nominal;
* each distal link is a rigid bar (mass drawn in ``distal_mass``, centre of
  mass at ``distal_com``, inertia m ℓ²/12 about it for a uniform bar); the
  identified mp and ZZ are taken to contain ``distal_lumped`` of each bar's
  mass (at the platform and at the elbow), the rest of the bar is unmodelled;
* motor viscous friction, smooth dry friction Fs·tanh(q̇/ω0), optional
  passive-joint damping and torque noise; the identified Fs and Off act as
  they are (optionally spread by ``dynamics_spread``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ampt_cli.config.schema import Config
from ampt_cli.errors import ConfigError
from ampt_cli.robots.fivebar.point import DYN_NAMES, XI_NAMES
from ampt_cli.simulate.settings import SimSettings

__all__ = ["TrueRobot", "mid", "nominal_xi", "identified_dyn", "geometry_box", "draw_true_robot"]


def mid(b) -> float:
    """Midpoint of an enclosure ``(lo, hi)`` (the point value of a Config entry)."""
    return 0.5 * (float(b[0]) + float(b[1]))


def nominal_xi(config: Config) -> np.ndarray:
    """Nominal geometry ξ (7,), midpoints of ``robot.nominal``."""
    return np.array([mid(config.robot.nominal[k]) for k in XI_NAMES])


def identified_dyn(config: Config) -> np.ndarray:
    """Identified dynamic parameters (7,), midpoints of ``robot.dynamics``."""
    return np.array([mid(config.robot.dynamics[k]) for k in DYN_NAMES])


def geometry_box(config: Config) -> np.ndarray:
    """Table I intervals, ``(7, 2)``."""
    return np.array([[float(config.robot.geometry[k][0]), float(config.robot.geometry[k][1])] for k in XI_NAMES])


@dataclass(frozen=True)
class TrueRobot:
    """Parameters of the true robot (SI units, arrays per leg / motor)."""

    xi: np.ndarray  # (7,) true geometry, XI_NAMES order
    zz: np.ndarray  # (2,) kg m², motor-side inertia without the distal bars
    mp: float  # kg, platform point mass without the distal bars
    fs: np.ndarray  # (2,) N m, dry friction
    off: np.ndarray  # (2,) N m, torque offsets
    viscous: np.ndarray  # (2,) N m s/rad
    coulomb_omega: float  # rad/s
    distal_mass: np.ndarray  # (2,) kg
    distal_com: np.ndarray  # (2,) fraction from elbow
    distal_inertia: np.ndarray  # (2,) kg m² about the centre of mass
    passive_damping: float  # N m s/rad
    torque_noise: float  # N m (std)
    working: tuple[int, int]

    def to_dict(self) -> dict:
        return {
            "geometry": {k: float(v) for k, v in zip(XI_NAMES, self.xi)},
            "zz_motor": [float(v) for v in self.zz],
            "mp_platform": float(self.mp),
            "fs": [float(v) for v in self.fs],
            "off": [float(v) for v in self.off],
            "viscous": [float(v) for v in self.viscous],
            "coulomb_omega": float(self.coulomb_omega),
            "distal_mass": [float(v) for v in self.distal_mass],
            "distal_com": [float(v) for v in self.distal_com],
            "distal_inertia": [float(v) for v in self.distal_inertia],
            "passive_damping": float(self.passive_damping),
            "torque_noise": float(self.torque_noise),
            "working_modes": list(self.working),
        }


def _draw_geometry(config: Config, s: SimSettings, rng: np.random.Generator) -> np.ndarray:
    """One value per parameter: off nominal, inside its Table I interval.

    Centre c = the nominal value when it lies strictly inside the interval,
    else the interval's midpoint.  Value = c + spread·u·(distance from c to
    the bound on the side of u), u = ±U(0.25, 1): at least a quarter of the
    spread away from c, never outside the interval for spread <= 1.
    """
    box = geometry_box(config)
    nom = nominal_xi(config)
    signs = rng.choice([-1.0, 1.0], size=len(XI_NAMES))
    mags = rng.uniform(0.25, 1.0, size=len(XI_NAMES))
    out = np.empty(len(XI_NAMES))
    for i, name in enumerate(XI_NAMES):
        lo, hi = box[i]
        c = nom[i] if lo < nom[i] < hi else 0.5 * (lo + hi)
        reach = (hi - c) if signs[i] > 0 else (c - lo)
        out[i] = min(max(c + s.geometry_spread * signs[i] * mags[i] * reach, lo), hi)
        if name in s.true_geometry:
            out[i] = s.true_geometry[name]
    return out


def draw_true_robot(config: Config, s: SimSettings, rng: np.random.Generator) -> TrueRobot:
    """Draw the true robot of one recording (the generator is consumed in a fixed order)."""
    xi = _draw_geometry(config, s, rng)
    dyn = identified_dyn(config)
    spread = 1.0 + s.dynamics_spread * rng.uniform(-1.0, 1.0, size=len(DYN_NAMES))
    dyn = dyn * spread
    zz_id, mp_id, fs, off = dyn[0:2], float(dyn[2]), dyn[3:5], dyn[5:7]
    m_d = rng.uniform(s.distal_mass[0], s.distal_mass[1], size=2)
    visc = rng.uniform(s.viscous[0], s.viscous[1], size=2)
    l1, l2 = xi[0:2], xi[2:4]
    lump = s.distal_lumped
    zz = zz_id - lump * m_d * l1 * l1
    mp = mp_id - lump * float(m_d.sum())
    if np.any(zz <= 0.0) or mp <= 0.0:
        raise ConfigError(
            f"{config.source}: simulator.distal_lumped: {lump:g} leaves a non-positive true mp or ZZ "
            "(expected a smaller share of the distal masses)"
        )
    com = np.full(2, s.distal_com)
    inertia = m_d * l2 * l2 / 12.0
    working = tuple(int(w) for w in config.robot.working_modes)
    return TrueRobot(
        xi=xi, zz=zz, mp=mp, fs=np.array(fs), off=np.array(off), viscous=visc,
        coulomb_omega=s.coulomb_omega, distal_mass=m_d, distal_com=com, distal_inertia=inertia,
        passive_damping=s.passive_damping, torque_noise=s.torque_noise, working=working,  # type: ignore[arg-type]
    )
