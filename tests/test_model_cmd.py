"""``ampt model accel``: the acceleration enclosures of DDM-acc, DDM-vel, FKM2 (Appendix A)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app
from ampt_cli.config import load_config
from ampt_cli.errors import InputError
from ampt_cli.robots.accel_report import MODELS, accel_report

runner = CliRunner()

SINGULAR = (0.0, 0.0844)  # on the Type 2 locus (the paper's xs)
HOMING = (0.09, 0.068)
WIDTHS = (1e-3, 5e-3, 1e-2, 2e-2, 5e-2)  # pose box widths (m), V = 0.05 m/s


@pytest.fixture(scope="module")
def cfg():
    return load_config(Path(__file__).resolve().parents[1] / "configs" / "dextar.toml")


def _max_width(report, model) -> float:
    """Largest component width; inf when unbounded."""
    row = report.row(model)
    if row.status == "unbounded":
        return math.inf
    assert row.status == "bounded", row
    return max(row.widths)


def _invoke(*args):
    return runner.invoke(app, ["model", "accel", *args])


def test_accel_prints_a_table(dextar_toml):
    result = _invoke("--at", "0,0.0844", "--pose-width", "0.001", "--vel-width", "0.05", "--config", str(dextar_toml))
    assert result.exit_code == 0, result.output
    for model in MODELS:
        assert model in result.stdout
    assert "x width" in result.stdout and "y width" in result.stdout
    assert "unbounded" in result.stdout  # FKM2 alone at the Type 2 singularity
    assert "46.2" in result.stdout  # εq̈ of the DexTAR
    assert result.stderr == ""


@pytest.mark.parametrize(
    "args, kwargs",
    [
        (["--at", "0,0.0844", "--pose-width", "0.005", "--vel-width", "0.05"], {}),
        (
            ["--at", "0.09,0.068", "--pose-width", "0.001", "--vel-width", "0.1", "--velocity", "0.2,-0.1", "--tau", "2"],
            {"velocity": (0.2, -0.1), "tau_percent": 2.0},
        ),
    ],
)
def test_json_equals_library(dextar_toml, args, kwargs):
    result = _invoke(*args, "--config", str(dextar_toml), "--json")
    assert result.exit_code == 0, result.output
    at = tuple(float(v) for v in args[1].split(","))
    lib = accel_report(at, float(args[3]), float(args[5]), config=dextar_toml, **kwargs)
    assert json.loads(result.stdout) == json.loads(json.dumps(lib.to_dict()))
    assert [m["model"] for m in json.loads(result.stdout)["models"]] == list(MODELS)


def test_domains_are_those_of_a_recording(cfg):
    d = accel_report(HOMING, 1e-3, 0.05, config=cfg).to_dict()["domains"]
    assert d["eps_qdd"] == pytest.approx(46.2, abs=0.05)  # 4 εq / ts², the paper's figure
    assert d["eps_qd"] == pytest.approx(2 * np.pi / 34000 / 0.004, rel=1e-9)  # 2 εq / (2 ts)
    assert d["eps_tau"] == pytest.approx(0.8, rel=1e-9)  # 10 % of 8 N·m
    assert accel_report(HOMING, 1e-3, 0.05, config=cfg, tau_percent=5).to_dict()["domains"]["eps_tau"] == pytest.approx(0.4)
    assert d["assembly_mode"] == 1 and not d["near_type1"]
    assert accel_report(SINGULAR, 1e-3, 0.05, config=cfg).to_dict()["domains"]["assembly_mode"] == 0


def test_at_rest_zero_acceleration_is_in_every_enclosure(cfg):
    """At rest, with the IDM torque of zero acceleration, ẍ = 0 satisfies every model."""
    for at in (SINGULAR, HOMING):
        for w in (1e-3, 1e-2):
            rep = accel_report(at, w, 0.05, config=cfg)
            for row in rep.rows:
                if row.status == "bounded":
                    assert all(lo <= 0.0 <= hi for lo, hi in zip(row.lo, row.hi)), (at, w, row)
            assert rep.row("intersection").status == "bounded"


def test_moving_state_domains_agree(cfg):
    """Off rest, q̈ and τ are those of a zero pose acceleration: the models stay compatible."""
    for at in (SINGULAR, HOMING, (0.0, 0.12)):
        for vel in ((0.3, 0.2), (1.5, 1.5)):
            rep = accel_report(at, 1e-3, 0.05, config=cfg, velocity=vel)
            assert rep.row("intersection").status == "bounded", (at, vel)
            assert max(rep.row("DDM-acc").widths) < max(accel_report(at, 1e-3, 0.05, config=cfg).row("DDM-acc").widths)


def test_intersection_is_inside_each_model(cfg):
    for at in (SINGULAR, HOMING):
        rep = accel_report(at, 5e-3, 0.05, config=cfg)
        inter = rep.row("intersection")
        for model in ("DDM-acc", "DDM-vel", "FKM2"):
            row = rep.row(model)
            if row.status == "bounded":
                assert all(lo <= ilo and ihi <= hi for lo, hi, ilo, ihi in zip(row.lo, row.hi, inter.lo, inter.hi))


def test_fkm2_alone_is_unbounded_only_near_the_singularity(cfg):
    assert accel_report(SINGULAR, 1e-3, 0.05, config=cfg).row("FKM2").status == "unbounded"
    assert accel_report(HOMING, 1e-3, 0.05, config=cfg).row("FKM2").status == "bounded"


def test_near_the_singularity_ddm_acc_stays_bounded_while_ddm_vel_explodes(cfg):
    reps = [accel_report(SINGULAR, w, 0.05, config=cfg) for w in WIDTHS]
    acc = np.array([_max_width(r, "DDM-acc") for r in reps])
    vel = np.array([_max_width(r, "DDM-vel") for r in reps])
    assert np.all(np.isfinite(acc))  # DDM-acc: bounded at every width
    # both widen with the box, monotonically
    assert np.all(np.diff(acc) >= 0) and np.all(np.diff(vel) >= 0)
    # DDM-vel widens faster: its growth factor over the smallest box beats DDM-acc's at every width
    with np.errstate(invalid="ignore"):
        assert np.all(vel[1:] / vel[0] > acc[1:] / acc[0])
    # sharper than DDM-acc on tight boxes, wider (or unbounded) on wide ones (Table IV's pattern)
    assert vel[0] < acc[0] and vel[-1] > acc[-1]


def test_ddm_vel_also_grows_with_the_velocity_box(cfg):
    vel = [_max_width(accel_report(SINGULAR, 1e-2, v, config=cfg), "DDM-vel") for v in (0.0, 0.4, 1.6)]
    acc = [_max_width(accel_report(SINGULAR, 1e-2, v, config=cfg), "DDM-acc") for v in (0.0, 0.4, 1.6)]
    assert vel[0] < vel[1] < vel[2]
    assert acc[0] == acc[1] == acc[2]  # DDM-acc does not use the velocity box


@pytest.mark.parametrize("bad", ["0", "0,x", "1,2,3", "", "nan,0.08"])
def test_bad_at_is_one_stderr_line_and_exit_2(dextar_toml, bad):
    result = _invoke("--at", bad, "--pose-width", "0.001", "--vel-width", "0.05", "--config", str(dextar_toml))
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --at"), result.stderr
    assert result.stdout == ""


def test_unreachable_at_is_one_stderr_line_and_exit_2(dextar_toml):
    result = _invoke("--at", "0,0.3", "--pose-width", "0.001", "--vel-width", "0.05", "--config", str(dextar_toml))
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "out of reach" in result.stderr


def test_library_rejects_bad_inputs(cfg):
    with pytest.raises(InputError, match="--pose-width"):
        accel_report(HOMING, -1e-3, 0.05, config=cfg)
    with pytest.raises(InputError, match="--tau"):
        accel_report(HOMING, 1e-3, 0.05, config=cfg, tau_percent=-1)
