"""``simulate()`` for the 3-RPR: one synthetic recording on disk, with its ground truth.

For a recording ``<name>`` in ``out_dir`` (the same files as the five-bar's,
:func:`ampt_cli.simulate.writer.file_names`):

* ``<name>.csv`` / ``.parquet``: the log, columns ``time, rho1, rho2, rho3,
  f1, f2, f3`` (names from ``[log]``), s, m (whole encoder counts) and N;
* ``<name>.toml``: the overlay, ``[initial]`` pose box (x, y, φ) around the
  true start and velocity box (at rest), ``[meta]``; nothing about the kind
  or the outcome;
* ``<name>.truth.parquet`` / ``.truth-fine.parquet``: :data:`TRUTH_COLUMNS`
  at the log samples / at every controller instant;
* ``<name>.truth.json``: kind, true robot, model error, modes, crossings.

Every file is written atomically, and nothing time- or host-dependent is
written: the same seed gives the same bytes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ampt_cli.robots.rpr3.point import XI_NAMES
from ampt_cli.simulate.recording import SimResult, check_arguments, output_folder
from ampt_cli.simulate.rpr3_run import Rpr3SimData, run_simulation
from ampt_cli.simulate.rpr3_setup import Rpr3Setup, setup_from_config
from ampt_cli.simulate.writer import (
    atomic_write_bytes,
    csv_text,
    file_names,
    jsonable_floats,
    outward_text,
    toml_value,
    write_parquet,
)

__all__ = ["TRUTH_COLUMNS", "simulate_rpr3", "write_recording", "truth_document", "overlay_text", "as_setup"]

TRUTH_COLUMNS = ("time", "x", "y", "phi", "vx", "vy", "vphi", "ax", "ay", "aphi", "q1", "q2", "q3",
                 "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3", "f1", "f2", "f3", "det_norm", "mode")
"""Truth table columns: pose (m, m, rad), rates, accelerations just after the instant, the true encoder
coordinates q = ρ − δ_true (m) and their rates, the force command (N), the normalised det A and
the aspect sign(det A) (+ ``f_applied1..3`` when ``force_noise`` > 0)."""


def as_setup(config_or_setup) -> Rpr3Setup:
    """The :class:`Rpr3Setup` itself, or the one of a loaded ``Config`` of kind "3rpr"."""
    return config_or_setup if isinstance(config_or_setup, Rpr3Setup) else setup_from_config(config_or_setup)


def _truth_columns(d: Rpr3SimData, idx: np.ndarray | None) -> dict[str, np.ndarray]:
    def sel(a: np.ndarray) -> np.ndarray:
        return a if idx is None else a[idx]

    cols: dict[str, np.ndarray] = {"time": d.time if idx is None else d.t_log}
    groups = [(("x", "y", "phi"), d.x), (("vx", "vy", "vphi"), d.v), (("ax", "ay", "aphi"), d.acc),
              (("q1", "q2", "q3"), d.q), (("qd1", "qd2", "qd3"), d.qd), (("qdd1", "qdd2", "qdd3"), d.qdd),
              (("f1", "f2", "f3"), d.f)]
    if d.setup.settings.force_noise > 0:
        groups.append((("f_applied1", "f_applied2", "f_applied3"), d.f_applied))
    for names, arr in groups:
        v = sel(arr)
        for i, n in enumerate(names):
            cols[n] = v[:, i]
    cols["det_norm"] = sel(d.det_norm)
    cols["mode"] = sel(d.mode).astype(np.int8)
    return cols


def _tracking_error(d: Rpr3SimData) -> tuple[float, float]:
    xd = d.trajectory(d.time)[0]
    e = d.x - xd
    return float(np.max(np.hypot(e[:, 0], e[:, 1]))), float(np.max(np.abs(e[:, 2])))


def truth_document(d: Rpr3SimData, name: str, files: dict[str, str]) -> dict[str, Any]:
    """Contents of ``<name>.truth.json``."""
    s = d.setup.settings
    pos_err, phi_err = _tracking_error(d)
    return jsonable_floats({
        "name": name,
        "robot": "3rpr",
        "kind": d.kind,
        "seed": d.seed,
        "alpha_deg": d.alpha_deg,
        "v_sing": d.v_sing,
        "orientation": d.trajectory.phi,
        "log_period": d.log_period,
        "control_period": d.control_period,
        "integrator_step": s.integrator_step,
        "counts_per_m": d.setup.counts_per_m,
        "quantization": s.quantization,
        "f_max": d.setup.f_max,
        "true_geometry": {k: float(v) for k, v in zip(XI_NAMES, d.robot.xi)},
        "true_robot": d.robot.to_dict(),
        "unmodeled": {
            "viscous": d.robot.viscous,
            "coulomb_velocity": d.robot.coulomb_velocity,
            "m_rod": d.robot.m_rod,
            "rod_com": d.robot.rod_com,
            "rod_inertia": d.robot.rod_inertia,
            "housing_inertia": d.robot.housing_inertia,
            "force_noise": d.robot.force_noise,
            "dynamics_spread": s.dynamics_spread,
        },
        "model_error": d.model_error,
        "start_mode": d.start_mode,
        "final_mode": d.final_mode,
        "mode_changes": len(d.crossing_times),
        "crossing_times": d.crossing_times,
        "min_abs_det_norm": float(np.min(np.abs(d.det_norm))),
        "saturation_percent": 100.0 * float(np.mean(d.saturated)),
        "tracking_error_max": pos_err,
        "tracking_error_phi_max": phi_err,
        "trajectory": d.trajectory.to_dict(),
        "settings": s.to_dict(),
        "files": files,
    })


def overlay_text(d: Rpr3SimData, name: str, log_file: str) -> bytes:
    """The log overlay: initial boxes (outward to the µm / µrad) and meta, nothing about the outcome."""
    s = d.setup.settings
    start = d.x[0]
    hws = (s.initial_pose_halfwidth, s.initial_pose_halfwidth, s.initial_angle_halfwidth)
    pose = [f"[{lo}, {hi}]" for lo, hi in (outward_text(c, hw) for c, hw in zip(start, hws))]
    vh, wh = repr(float(s.initial_velocity_halfwidth)), repr(float(s.initial_rate_halfwidth))
    lines = [
        f"# Overlay of {log_file}, written by `ampt simulate`: merged over the main",
        "# configuration when this recording is tracked.",
        "",
        "[initial]",
        f"pose = [{pose[0]}, {pose[1]}, {pose[2]}]  # m, m, rad: start pose ± {s.initial_pose_halfwidth:g} m, "
        f"± {s.initial_angle_halfwidth:g} rad",
        f"velocity = [[-{vh}, {vh}], [-{vh}, {vh}], [-{wh}, {wh}]]  # m/s, m/s, rad/s, at rest",
    ]
    if d.setup.length_unit != "m":
        lines += ["", "[log]", 'length_unit = "m"']
    lines += ["", "[meta]"]
    for k, v in {"alpha_deg": d.alpha_deg, "v_sing": d.v_sing, "seed": d.seed}.items():
        lines.append(f"{k} = {toml_value(v)}")
    return ("\n".join(lines) + "\n").encode("utf-8")


def write_recording(d: Rpr3SimData, out_dir: Path, name: str, fmt: str) -> dict[str, str]:
    """Write the files of a simulated 3-RPR recording; returns {role: path}."""
    out_dir = Path(out_dir)
    names = file_names(name, fmt)
    paths = {k: out_dir / v for k, v in names.items()}
    idx = d.log_index
    f_log = d.f[idx]
    st = d.setup
    header = [st.log_time, *st.log_joints, *st.log_forces]
    cols = [d.t_log, *(d.q_log[:, i] for i in range(3)), *(f_log[:, i] for i in range(3))]
    if fmt == "csv":
        atomic_write_bytes(paths["log"], csv_text(header, cols))
    else:
        write_parquet(paths["log"], dict(zip(header, cols)))
    atomic_write_bytes(paths["overlay"], overlay_text(d, name, names["log"]))
    write_parquet(paths["truth"], _truth_columns(d, idx))
    write_parquet(paths["truth_fine"], _truth_columns(d, None))
    doc = truth_document(d, name, names)
    atomic_write_bytes(paths["truth_json"], (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode("utf-8"))
    return {k: str(p) for k, p in paths.items()}


def simulate_rpr3(kind: str, config_or_setup, out_dir: str | Path, name: str, seed: int = 0,
                  alpha_deg: float = 90.0, v_sing: float = 0.3, fmt: str = "csv") -> SimResult:
    """Simulate one 3-RPR recording of ``kind`` and write it to ``out_dir``.

    Parameters
    ----------
    kind : {"crossing", "bounce", "inside", "cross-back"}
    config_or_setup : Rpr3Setup or Config
        The set-up (:func:`~ampt_cli.simulate.rpr3_setup.setup_from_tables`), or
        a loaded configuration of kind "3rpr".
    out_dir, name, seed, fmt
        As for the five-bar (:func:`ampt_cli.simulate.simulate`).
    alpha_deg : float
        Angle of the motion to the Type 2 locus in the (x, y) plane at the
        crossing point (deg).
    v_sing : float
        Speed at the crossing point (crossing, cross-back) or peak speed (m/s).

    Raises
    ------
    InputError, ConfigError
    """
    check_arguments(kind, fmt, name, seed)
    setup = as_setup(config_or_setup)
    out = output_folder(out_dir)
    d = run_simulation(kind, setup, int(seed), float(alpha_deg), float(v_sing))
    files = write_recording(d, out, name, fmt)
    return SimResult(
        name=name, kind=kind, seed=int(seed), alpha_deg=float(alpha_deg), v_sing=float(v_sing), out_dir=str(out),
        files=files, duration=float(d.time[-1]), samples=int(len(d.log_index)), start_mode=d.start_mode,
        final_mode=d.final_mode, mode_changes=len(d.crossing_times), crossing_times=list(d.crossing_times),
        model_error=dict(d.model_error), saturation_percent=100.0 * float(np.mean(d.saturated)),
        tracking_error_max=_tracking_error(d)[0],
    )
