"""Hand-built configuration of the DexTAR for the simulator tests.

Builds the :class:`~ampt_cli.config.schema.Config` directly from the
dataclasses with the paper's values (Table I intervals and nominal values,
Table II, τmax = 8 N·m, 34 000 counts, ts = 4 ms), independent of the TOML
loader.  Decimal values are enclosed exactly, as the loader would.
"""

from __future__ import annotations

from typing import Any

from ampt_cli.config.schema import (
    Config,
    EncoderSettings,
    InitialSettings,
    LogSettings,
    RobotSettings,
    SamplingSettings,
    TrackerSettings,
    UncertaintySettings,
)
from ampt_cli.interval.constants import enclose_decimal

__all__ = ["dextar_config"]

_GEOMETRY = {
    "l11": ("0.089902", "0.090068"),
    "l21": ("0.089921", "0.090091"),
    "l12": ("0.090019", "0.090201"),
    "l22": ("0.089899", "0.090059"),
    "d": ("0.117956", "0.118192"),
    "delta1": ("-0.004", "0.004"),
    "delta2": ("-0.004", "0.004"),
}
_NOMINAL = {"l11": "0.090", "l21": "0.090", "l12": "0.090", "l22": "0.090", "d": "0.118", "delta1": "0", "delta2": "0"}
_DYNAMICS = {"zz1": "1.34e-2", "zz2": "1.42e-2", "mp": "0.524", "fs1": "0.534", "fs2": "0.555",
             "off1": "5.19e-2", "off2": "5.48e-2"}


def _interval(lo: str, hi: str) -> tuple[float, float]:
    return enclose_decimal(lo)[0], enclose_decimal(hi)[1]


def dextar_config(simulator: dict[str, Any] | None = None, **meta: Any) -> Config:
    """The DexTAR set-up of the paper, with an optional raw ``[simulator]`` table."""
    robot = RobotSettings(
        kind="fivebar",
        geometry={k: _interval(*v) for k, v in _GEOMETRY.items()},
        nominal={k: enclose_decimal(v) for k, v in _NOMINAL.items()},
        dynamics={k: enclose_decimal(v) for k, v in _DYNAMICS.items()},
        tau_max=enclose_decimal("8"),
        working_modes=(1, -1),
    )
    return Config(
        source="tests/sim_fixtures.py",
        robot=robot,
        encoder=EncoderSettings(counts_per_rev=34000, reading="floor"),
        sampling=SamplingSettings(period=enclose_decimal("0.004")),
        uncertainty=UncertaintySettings(torque_percent=10.0),
        initial=InitialSettings(pose=((0.08, 0.10), (0.06, 0.08)), velocity=((-0.1, 0.1), (-0.1, 0.1))),
        tracker=TrackerSettings(),
        log=LogSettings(),
        meta=dict(meta),
        simulator=dict(simulator or {}),
    )
