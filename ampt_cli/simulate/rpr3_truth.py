"""The "true" 3-RPR of a simulation: what the identified model gets wrong.

The identified model (the setup: nominal geometry, identified dynamics
m, I_zz, m_a, F_s, Off) is what the controller and the tracker know.  The
true robot differs:

* geometry drawn (seeded) inside the intervals, off nominal (same rule as
  the five-bar's: a quarter to all of ``geometry_spread`` of the way from
  the centre to a bound);
* each leg is a rod sliding through a guide that pivots about A_i (the
  classical RPR leg): the rod (mass ``rod_mass``, drawn; length
  ``rod_length``, ending at B_i, centre of mass at its middle, inertia
  m ℓ²/12 about it) both slides and rotates with the leg; the guide with
  the motor rotates about A_i (``housing_inertia``, drawn).  The identified
  m_a is the whole moving mass along the leg: the rod plus the reflected
  inertia of the drive, m_a − m_rod, which only translates.  Neither the
  rotation of the legs nor the rod's transverse motion is in the
  identified model;
* actuator viscous friction c ρ̇ (``viscous``, drawn), smooth dry friction
  F_s tanh(ρ̇/v0), optional force noise; F_s, Off, m, I_zz as identified
  (optionally spread by ``dynamics_spread``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ampt_cli.errors import ConfigError
from ampt_cli.robots.rpr3.point import DYN_NAMES, XI_NAMES
from ampt_cli.simulate.rpr3_setup import Rpr3Setup

__all__ = ["Rpr3TrueRobot", "draw_true_robot", "draw_geometry"]


@dataclass(frozen=True)
class Rpr3TrueRobot:
    """Parameters of the true 3-RPR (SI units, arrays per leg)."""

    xi: np.ndarray  # (15,) true geometry, XI_NAMES order
    m: float  # kg, platform mass
    izz: float  # kg m², platform inertia about its centre of mass P
    m_drive: np.ndarray  # (3,) kg, moving mass that only translates along the leg (m_a − m_rod)
    m_rod: np.ndarray  # (3,) kg, rod mass (translates and rotates)
    rod_com: np.ndarray  # (3,) m, distance from B_i back to the rod's centre of mass
    rod_inertia: np.ndarray  # (3,) kg m², rod about its centre of mass
    housing_inertia: np.ndarray  # (3,) kg m², guide + motor about A_i
    fs: np.ndarray  # (3,) N
    off: np.ndarray  # (3,) N
    viscous: np.ndarray  # (3,) N s/m
    coulomb_velocity: float  # m/s
    force_noise: float  # N (std)

    @property
    def leg_inertia(self) -> np.ndarray:
        """Inertia that turns with the leg angle: rod (about its centre of mass) + housing (about A_i), (3,)."""
        return self.rod_inertia + self.housing_inertia

    def to_dict(self) -> dict:
        return {
            "geometry": {k: float(v) for k, v in zip(XI_NAMES, self.xi)},
            "m": float(self.m),
            "izz": float(self.izz),
            "m_drive": [float(v) for v in self.m_drive],
            "m_rod": [float(v) for v in self.m_rod],
            "rod_com": [float(v) for v in self.rod_com],
            "rod_inertia": [float(v) for v in self.rod_inertia],
            "housing_inertia": [float(v) for v in self.housing_inertia],
            "fs": [float(v) for v in self.fs],
            "off": [float(v) for v in self.off],
            "viscous": [float(v) for v in self.viscous],
            "coulomb_velocity": float(self.coulomb_velocity),
            "force_noise": float(self.force_noise),
        }


def draw_geometry(setup: Rpr3Setup, rng: np.random.Generator) -> np.ndarray:
    """One value per parameter, off nominal, inside its interval (15,).

    Centre c = the nominal value when strictly inside the interval, else
    the midpoint; value = c + spread·u·(distance from c to the bound on the
    side of u), u = ±U(0.25, 1).  ``true_geometry`` sets values by name.
    """
    s = setup.settings
    n = len(XI_NAMES)
    signs = rng.choice([-1.0, 1.0], size=n)
    mags = rng.uniform(0.25, 1.0, size=n)
    out = np.empty(n)
    for i, name in enumerate(XI_NAMES):
        lo, hi = setup.geometry[i]
        nom = setup.nominal[i]
        c = nom if lo < nom < hi else 0.5 * (lo + hi)
        reach = (hi - c) if signs[i] > 0 else (c - lo)
        out[i] = min(max(c + s.geometry_spread * signs[i] * mags[i] * reach, lo), hi)
        if name in s.true_geometry:
            out[i] = s.true_geometry[name]
    return out


def draw_true_robot(setup: Rpr3Setup, rng: np.random.Generator) -> Rpr3TrueRobot:
    """Draw the true robot of one recording (the generator is consumed in a fixed order)."""
    s = setup.settings
    xi = draw_geometry(setup, rng)
    spread = 1.0 + s.dynamics_spread * rng.uniform(-1.0, 1.0, size=len(DYN_NAMES))
    dyn = setup.dynamics * spread
    m, izz, ma, fs, off = float(dyn[0]), float(dyn[1]), dyn[2:5], dyn[5:8], dyn[8:11]
    m_rod = rng.uniform(s.rod_mass[0], s.rod_mass[1], size=3)
    housing = rng.uniform(s.housing_inertia[0], s.housing_inertia[1], size=3)
    visc = rng.uniform(s.viscous[0], s.viscous[1], size=3)
    m_drive = ma - m_rod
    if np.any(m_drive < 0.0):
        raise ConfigError(f"{setup.source}: simulator.rod_mass: up to {s.rod_mass[1]:g} kg is more than the "
                          f"identified moving mass ma = {float(np.min(ma)):g} kg (expected a lighter rod)")
    half = 0.5 * s.rod_length
    return Rpr3TrueRobot(
        xi=xi, m=m, izz=izz, m_drive=m_drive, m_rod=m_rod, rod_com=np.full(3, half),
        rod_inertia=m_rod * s.rod_length * s.rod_length / 12.0, housing_inertia=housing, fs=np.array(fs),
        off=np.array(off), viscous=visc, coulomb_velocity=s.coulomb_velocity, force_noise=s.force_noise,
    )
