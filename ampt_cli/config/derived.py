"""Quantities derived from a configuration, shown by ``ampt config check``.

These are *display* values (plain floats from the enclosures' midpoints),
meant for a user checking a set-up against the paper (Section IV-D); the
tracker computes its own rigorous bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ampt_cli.config.loader import load_config
from ampt_cli.config.schema import Bounds, Config
from ampt_cli.interval.constants import TWO_PI

__all__ = [
    "DERIVED_UNITS",
    "DERIVED_LABELS",
    "PRISMATIC_LABELS",
    "derived_labels",
    "derived_quantities",
    "derived_units",
    "ConfigCheck",
    "check_config",
]

DERIVED_UNITS = {
    "eps_q": "rad",
    "eps_qd": "rad/s",
    "eps_qdd": "rad/s^2",
    "eps_tau": "N*m",
    "zz_eps_qdd_percent": "% τmax",
    "singular_point": "m",
}
DERIVED_LABELS = {  # no combining accents: they break table alignment
    "eps_q": "one count, 2π/counts",
    "eps_qd": "velocity bound εq/ts, eq. 34",
    "eps_qdd": "accel. bound 4εq/ts², eq. 35",
    "eps_tau": "torque bound p% of τmax",
    "zz_eps_qdd_percent": "ZZi × eps_qdd, per joint",
    "singular_point": "Type 2 point at x = 0",
}
PRISMATIC_LABELS = {**DERIVED_LABELS, "eps_q": "one count, 1/counts_per_m", "eps_tau": "force bound p% of f_max",
                    "zz_eps_qdd_percent": "m_ai × eps_qdd, per joint"}
"""The meanings for a robot with linear actuators (lengths in m, forces in N, % of f_max)."""


def derived_labels(cfg: Config) -> dict[str, str]:
    """The meanings of :func:`derived_quantities` for this robot's joints (``ampt config check``)."""
    return dict(PRISMATIC_LABELS if cfg.log.joint_kind == "prismatic" else DERIVED_LABELS)


def _mid(b: Bounds) -> float:
    return 0.5 * (b[0] + b[1])


def _singular_point(cfg: Config) -> list[float] | None:
    """The robot's Type 2 point worth showing (its spec's ``singular_point`` of the nominal values), or None."""
    from ampt_cli.robots.registry import spec

    hook = spec(cfg.robot.kind).singular_point
    if hook is None:
        return None
    return hook({k: _mid(v) for k, v in cfg.robot.nominal.items()})


PRISMATIC_UNITS = {**DERIVED_UNITS, "eps_q": "m", "eps_qd": "m/s", "eps_qdd": "m/s^2", "eps_tau": "N",
                   "zz_eps_qdd_percent": "% f_max"}
"""Units of the derived figures for a robot with prismatic actuated joints (lengths, forces)."""


def derived_units(cfg: Config) -> dict[str, str]:
    """The units of :func:`derived_quantities` for this robot's joints."""
    return dict(PRISMATIC_UNITS if cfg.log.joint_kind == "prismatic" else DERIVED_UNITS)


def derived_quantities(cfg: Config) -> dict[str, Any]:
    """Uncertainty figures implied by a configuration (Section IV-D).

    Returns
    -------
    dict
        ``eps_q`` (rad): one encoder count, 2π / counts_per_rev (prismatic
        joints: 1 / counts_per_m, in m; the other figures in m and N too);
        ``eps_qd`` (rad/s): εq / ts, eq. (34);
        ``eps_qdd`` (rad/s²): 4 εq / ts², eq. (35) (46.2 for DexTAR);
        ``eps_tau`` (N·m): torque_percent / 100 · τmax;
        ``zz_eps_qdd_percent``: ZZi · εq̈ in % of τmax, one per joint — the
        share of the torque bound eaten by the acceleration uncertainty;
        ``singular_point`` (m): a nominal Type 2 point (the robot spec's
        ``singular_point``: the five-bar's on its symmetry axis), or ``None``.
        Plain floats (midpoints of the enclosures), units in
        :data:`DERIVED_UNITS`.
    """
    ts = _mid(cfg.sampling.period)
    tau_max = _mid(cfg.robot.tau_max)
    from ampt_cli.config.loader import robot_layout

    if cfg.encoder.counts_per_m:
        eps_q = 1.0 / cfg.encoder.counts_per_m
    else:
        eps_q = _mid(TWO_PI) / cfg.encoder.counts_per_rev
    eps_qdd = 4.0 * eps_q / ts**2
    inertias = robot_layout(cfg.robot.kind).joint_inertias
    return {
        "eps_q": eps_q,
        "eps_qd": eps_q / ts,
        "eps_qdd": eps_qdd,
        "eps_tau": cfg.uncertainty.torque_percent / 100.0 * tau_max,
        "zz_eps_qdd_percent": [100.0 * _mid(cfg.robot.dynamics[z]) * eps_qdd / tau_max for z in inertias],
        "singular_point": _singular_point(cfg),
    }


@dataclass(frozen=True)
class ConfigCheck:
    """Result of checking a configuration (library twin of ``ampt config check``)."""

    config: Config

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict: source, hash, robot kind and derived quantities."""
        return {
            "source": self.config.source,
            "raw_hash": self.config.raw_hash,
            "robot": self.config.robot.kind,
            "derived": derived_quantities(self.config),
            "units": derived_units(self.config),
            "labels": derived_labels(self.config),
        }


def check_config(
    path: str | Path,
    overlay: str | Path | None = None,
    overrides: dict[str, Any] | None = None,
) -> ConfigCheck:
    """Load and validate a configuration; raises ``ConfigError`` when unusable."""
    return ConfigCheck(load_config(path, overlay=overlay, overrides=overrides))
