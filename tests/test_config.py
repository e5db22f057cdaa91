"""Configuration loading: valid files, overlays, derived values, every class of mistake."""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import pytest

from ampt_cli.config import (
    config_for_log,
    derived_quantities,
    load_config,
    overlay_path_for,
    parse_overrides,
)
from ampt_cli.config.loader import KNOWN_ROBOT_KINDS
from ampt_cli.errors import ConfigError, InputError
from ampt_cli.robots.fivebar.spec import symmetric_singular_point

# --------------------------------------------------------------------------- helpers


@pytest.fixture
def variant(write_file, dextar_toml):
    """``variant(old, new)``: dextar.toml with one unique fragment replaced, written to tmp."""

    def make(old: str, new: str, name: str = "bad.toml") -> Path:
        text = dextar_toml.read_text(encoding="utf-8")
        assert text.count(old) == 1, f"fragment {old!r} must occur once in dextar.toml"
        return write_file(name, text.replace(old, new))

    return make


def expect_error(path: Path, *fragments: str, overlay=None, overrides=None) -> str:
    """Load ``path``; assert a one-line ConfigError naming ``path``'s file and ``fragments``."""
    with pytest.raises(ConfigError) as info:
        load_config(path, overlay=overlay, overrides=overrides)
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return message


def contains_decimal(bounds: tuple[float, float], text: str) -> bool:
    exact = Fraction(Decimal(text))
    return Fraction(bounds[0]) <= exact <= Fraction(bounds[1])


# --------------------------------------------------------------------------- valid file


def test_dextar_loads(dextar_toml):
    cfg = load_config(dextar_toml)
    assert cfg.source == str(dextar_toml)
    assert cfg.robot.kind == "fivebar"
    assert set(cfg.robot.geometry) == {"l11", "l21", "l12", "l22", "d", "delta1", "delta2"}
    assert set(cfg.robot.dynamics) == {"zz1", "zz2", "mp", "fs1", "fs2", "off1", "off2"}
    assert cfg.robot.working_modes == (1, -1)
    assert cfg.encoder.counts_per_rev == 34000 and cfg.encoder.reading == "pm1"
    assert cfg.uncertainty.torque_percent == 10.0
    assert cfg.tracker.kmax == 10 and cfg.tracker.pose_split == (4, 4)
    assert cfg.tracker.param_split == {"delta1": 2, "delta2": 2}
    assert cfg.log.joints == ("q1", "q2") and cfg.log.torque_unit == "N*m"
    assert len(cfg.raw_hash) == 64
    assert cfg.meta == {} and cfg.simulator == {}


def test_enclosures_contain_the_decimal_text(dextar_toml):
    cfg = load_config(dextar_toml)
    table1 = {
        "l11": ("0.089902", "0.090068"),
        "l21": ("0.089921", "0.090091"),
        "l12": ("0.090019", "0.090201"),
        "l22": ("0.089899", "0.090059"),
        "d": ("0.117956", "0.118192"),
    }
    for name, (lo, hi) in table1.items():
        b = cfg.robot.geometry[name]
        assert Fraction(b[0]) <= Fraction(Decimal(lo)) and Fraction(Decimal(hi)) <= Fraction(b[1])
        assert math.nextafter(b[0], math.inf) >= float(lo)  # tight: at most one ulp out
    assert contains_decimal(cfg.robot.nominal["d"], "0.118")
    assert contains_decimal(cfg.robot.dynamics["zz1"], "1.34e-2")
    assert contains_decimal(cfg.robot.dynamics["mp"], "0.524")
    assert contains_decimal(cfg.sampling.period, "0.004")
    assert cfg.sampling.period[0] < cfg.sampling.period[1]  # 0.004 is not a double
    assert cfg.robot.tau_max == (8.0, 8.0)  # 8.0 is one
    assert contains_decimal(cfg.initial.pose[0], "0.08") and contains_decimal(cfg.initial.pose[0], "0.10")


def test_raw_hash_is_stable_and_tracks_content(dextar_toml, variant):
    assert load_config(dextar_toml).raw_hash == load_config(dextar_toml).raw_hash
    changed = variant("kmax = 10 ", "kmax = 11 ")
    assert load_config(changed).raw_hash != load_config(dextar_toml).raw_hash


# --------------------------------------------------------------------------- overlays and overrides


def test_overlay_replaces_initial_box_and_keeps_meta(dextar_toml, write_file, tmp_path):
    log = write_file("run7.csv", "time,q1,q2,tau1,tau2\n")
    overlay = write_file(
        "run7.toml",
        '[initial]\npose = [[0.01, 0.02], [0.03, 0.04]]\n\n[meta]\noperator = "ak"\nspeed = 0.5\n',
    )
    assert overlay_path_for(log) == overlay
    cfg = config_for_log(dextar_toml, log)
    assert cfg.source == f"{dextar_toml} + {overlay}"
    assert contains_decimal(cfg.initial.pose[1], "0.03") and cfg.initial.pose[1][1] < 0.05
    assert cfg.initial.velocity == load_config(dextar_toml).initial.velocity  # untouched
    assert cfg.meta == {"operator": "ak", "speed": Decimal("0.5")}
    assert cfg.tracker.kmax == 10  # rest of the main file kept
    assert cfg.raw_hash != load_config(dextar_toml).raw_hash


def test_no_overlay_beside_log(dextar_toml, tmp_path):
    log = tmp_path / "run8.csv"
    assert overlay_path_for(log) is None
    assert config_for_log(dextar_toml, log).source == str(dextar_toml)


def test_overrides_win_and_keep_decimal_text(dextar_toml, tmp_path):
    overrides = parse_overrides(["tracker.kmax=20", "sampling.period=0.002", 'log.angle_unit="deg"'])
    assert overrides == {"tracker": {"kmax": 20}, "sampling": {"period": Decimal("0.002")}, "log": {"angle_unit": "deg"}}
    cfg = config_for_log(dextar_toml, tmp_path / "x.csv", overrides)
    assert cfg.tracker.kmax == 20 and cfg.log.angle_unit == "deg"
    assert contains_decimal(cfg.sampling.period, "0.002")
    assert cfg.source.endswith(" + command line")
    # Python floats are read as the text of their repr
    cfg = load_config(dextar_toml, overrides={"sampling": {"period": 0.003}})
    assert contains_decimal(cfg.sampling.period, "0.003")


def test_bad_override_item():
    with pytest.raises(InputError, match="--set 'kmax': not KEY=VALUE"):
        parse_overrides(["kmax"])


def test_overlay_error_names_the_overlay(dextar_toml, write_file):
    overlay = write_file("run9.toml", '[tracker]\nkmax = "ten"\n')
    message = expect_error(dextar_toml, "tracker.kmax", "wrong type", overlay=overlay)
    assert message.startswith(f"{overlay}: ")


def test_overlay_unknown_key_names_the_overlay(dextar_toml, write_file):
    overlay = write_file("run9.toml", "[tracker]\nkmaxx = 3\n")
    assert expect_error(dextar_toml, "tracker.kmaxx", overlay=overlay).startswith(f"{overlay}: ")


def test_main_file_error_still_names_main_with_overlay(variant, write_file):
    bad = variant("counts_per_rev = 34000", "counts_per_rev = 0")
    overlay = write_file("run9.toml", "[meta]\nnote = 1\n")
    assert expect_error(bad, "encoder.counts_per_rev", overlay=overlay).startswith(f"{bad}: ")


def test_override_error_names_the_command_line(dextar_toml):
    message = expect_error(dextar_toml, "tracker.kmax", overrides={"tracker": {"kmax": 0}})
    assert message.startswith("command line: ")


# --------------------------------------------------------------------------- derived quantities


def test_derived_eps_qdd_is_46_2(dextar_toml):
    d = derived_quantities(load_config(dextar_toml))
    eps_q = 2 * math.pi / 34000
    assert d["eps_q"] == pytest.approx(eps_q, rel=1e-12)
    assert d["eps_qd"] == pytest.approx(eps_q / 0.004, rel=1e-12)
    expected = 4 * (2 * math.pi / 34000) / 0.004**2
    assert d["eps_qdd"] == pytest.approx(expected, rel=1e-12)
    assert f"{d['eps_qdd']:.3g}" == "46.2"
    assert d["eps_tau"] == pytest.approx(0.8)
    zz_share = [100 * 1.34e-2 * expected / 8.0, 100 * 1.42e-2 * expected / 8.0]
    assert d["zz_eps_qdd_percent"] == pytest.approx(zz_share)
    assert all(7 < s < 9 for s in d["zz_eps_qdd_percent"])  # "about 8 %"


def test_singular_point_of_nominal_dextar(dextar_toml):
    x, y = derived_quantities(load_config(dextar_toml))["singular_point"]
    assert x == 0.0
    assert y == pytest.approx(0.0844, abs=1e-4)  # the paper's figure
    l1, l2, d = 0.090, 0.090, 0.118
    assert symmetric_singular_point(l1, l2, d) == pytest.approx((0.0, y))
    # elbow 1 at (-l2, y): at distance l1 from A1 = (-d/2, 0), distal links horizontal
    assert math.hypot(-l2 + d / 2, y) == pytest.approx(l1, rel=1e-12)


def test_singular_point_unreachable():
    assert symmetric_singular_point(0.01, 0.2, 0.1) is None


# --------------------------------------------------------------------------- one test per class of mistake


def test_toml_syntax_error_gives_line_and_column(variant):
    bad = variant('kind = "fivebar"', "kind = fivebar")
    message = expect_error(bad, "TOML syntax error", "line 8, column 8")
    assert message.startswith(f"{bad}: ")


def test_missing_file(tmp_path):
    expect_error(tmp_path / "nope.toml", "nope.toml: file not found")


def test_missing_key(variant):
    bad = variant("counts_per_rev = 34000", "")
    assert expect_error(bad, "encoder.counts_per_rev: missing key").startswith(f"{bad}: ")


def test_missing_table(dextar_toml, write_file):
    text = dextar_toml.read_text(encoding="utf-8")
    start, end = text.index("[initial]"), text.index("[tracker]")
    bad = write_file("bad.toml", text[:start] + text[end:])
    expect_error(bad, f"{bad}: initial: missing table (expected a [initial] table)")


def test_missing_fivebar_geometry_key(variant):
    bad = variant("d = [0.117956, 0.118192]", "")
    expect_error(bad, f"{bad}: robot.geometry.d: missing key")


def test_wrong_type(variant):
    bad = variant("counts_per_rev = 34000", 'counts_per_rev = "34000"')
    expect_error(bad, f"{bad}: encoder.counts_per_rev: wrong type: got string", "(expected integer)")


def test_wrong_type_float_for_integer(variant):
    bad = variant("kmax = 10 ", "kmax = 10.0 ")
    expect_error(bad, f"{bad}: tracker.kmax: wrong type: got float (expected integer)")


def test_wrong_type_table(dextar_toml, write_file):
    bad = write_file("bad.toml", "meta = 3\n" + dextar_toml.read_text(encoding="utf-8"))
    expect_error(bad, f"{bad}: meta: wrong type: got integer (expected table)")


def test_nested_unknown_table(variant):
    bad = variant("[robot.dynamics] ", "[robot.dynamics.x] ")
    expect_error(bad, f"{bad}: robot.dynamics.x: unknown key")


def test_interval_lower_above_upper(variant):
    bad = variant("d = [0.117956, 0.118192]", "d = [0.118192, 0.117956]")
    expect_error(bad, f"{bad}: robot.geometry.d: lower bound 0.118192 above upper bound 0.117956")


def test_interval_not_a_pair(variant):
    bad = variant("l11 = [0.089902, 0.090068]", "l11 = [0.089902]")
    expect_error(bad, f"{bad}: robot.geometry.l11: got an array of 1 value", "[lo, hi]")


@pytest.mark.parametrize("period", ["0", "-0.004", "0.0"])
def test_sample_time_not_positive(variant, period):
    bad = variant("period = 0.004", f"period = {period}")
    expect_error(bad, f"{bad}: sampling.period: sample time", "is not positive", "(expected a period > 0 s)")


def test_non_finite_number(variant):
    bad = variant("period = 0.004", "period = inf")
    expect_error(bad, f"{bad}: sampling.period: Infinity is not finite")


def test_unknown_robot_kind(variant):
    bad = variant('kind = "fivebar"', 'kind = "sixbar"')
    message = expect_error(bad, f"{bad}: robot.kind: unknown robot kind 'sixbar'")
    assert all(k in message for k in KNOWN_ROBOT_KINDS)


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ('angle_unit = "rad"', 'angle_unit = "grad"', "log.angle_unit: unknown angle unit 'grad'"),
        ('torque_unit = "N*m"', 'torque_unit = "kN*m"', "log.torque_unit: unknown torque unit 'kN*m'"),
    ],
)
def test_unknown_unit(variant, old, new, key):
    bad = variant(old, new)
    expect_error(bad, f"{bad}: {key}", "expected one of:")


def test_torque_unit_aliases(variant):
    cfg = load_config(variant('torque_unit = "N*m"', 'torque_unit = "Nm"'))
    assert cfg.log.torque_unit == "N*m"


def test_unknown_encoder_reading(variant):
    bad = variant('reading = "pm1"', 'reading = "ceil"')
    expect_error(bad, f"{bad}: encoder.reading: unknown encoder reading 'ceil'", "pm1, floor, round")


def test_unknown_key_lists_known_keys(variant):
    bad = variant("kmax = 10 ", "kmaxx = 10 ")
    message = expect_error(bad, f"{bad}: tracker.kmaxx: unknown key")
    assert "expected one of: kmax, delta," in message


def test_unknown_fivebar_parameter(variant):
    bad = variant("zz2 = 1.42e-2", "zz3 = 1.42e-2")
    expect_error(bad, f"{bad}: robot.dynamics.zz3: unknown key", "zz1, zz2, mp")


def test_unknown_top_level_table(variant):
    bad = variant("[tracker.param_split]", "[trackr.param_split]")
    expect_error(bad, f"{bad}: trackr: unknown key", "robot, encoder")


def test_meta_and_simulator_keys_are_free(dextar_toml, write_file):
    text = dextar_toml.read_text(encoding="utf-8")
    path = write_file("free.toml", text + '\n[meta]\nanything = [1, "a"]\n\n[simulator]\nwhatever = 0.5\n')
    cfg = load_config(path)
    assert cfg.meta == {"anything": [1, "a"]} and cfg.simulator == {"whatever": Decimal("0.5")}


@pytest.mark.parametrize("value", ["0", "-5"])
def test_counts_per_rev_not_positive(variant, value):
    bad = variant("counts_per_rev = 34000", f"counts_per_rev = {value}")
    expect_error(bad, f"{bad}: encoder.counts_per_rev: {value} is too small (expected an integer >= 1)")


def test_pose_split_below_one(variant):
    bad = variant("pose_split = [4, 4]", "pose_split = [4, 0]")
    expect_error(bad, f"{bad}: tracker.pose_split[1]: 0 is too small")


def test_param_split_below_one(variant):
    bad = variant("delta1 = 2\n", "delta1 = 0\n")
    expect_error(bad, f"{bad}: tracker.param_split.delta1: 0 is too small")


def test_torque_percent_negative(variant):
    bad = variant("torque_percent = 10", "torque_percent = -1")
    expect_error(bad, f"{bad}: uncertainty.torque_percent: -1 is too small")


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("pose = [[0.08, 0.10], [0.06, 0.08]]", "pose = [[0.08, 0.10]]", "initial.pose"),
        ("velocity = [[-0.1, 0.1], [-0.1, 0.1]]", "velocity = [[-0.1, 0.1]] * 3", None),
        ("velocity = [[-0.1, 0.1], [-0.1, 0.1]]", "velocity = [[-0.1, 0.1], [0, 0], [0, 0]]", "initial.velocity"),
    ],
)
def test_initial_box_wrong_dimension(variant, old, new, key):
    bad = variant(old, new)
    if key is None:  # not TOML at all
        expect_error(bad, "TOML syntax error")
    else:
        expect_error(bad, f"{bad}: {key}: got an array of", "(expected an array of 2 [lo, hi]")


def test_working_modes_must_be_signs(variant):
    bad = variant("working_modes = [1, -1]", "working_modes = [1, 0]")
    expect_error(bad, f"{bad}: robot.working_modes[1]: got 0 (expected +1 or -1)")


def test_diverged_width_above_success_width(variant):
    bad = variant("diverged_width = 0.05 ", "diverged_width = 0.001 ")
    expect_error(bad, f"{bad}: tracker.diverged_width: 0.001 is not above tracker.success_width")


def test_every_key_is_documented(repo_root):
    import dataclasses

    from ampt_cli.config import schema

    doc = (repo_root / "docs" / "configuration.md").read_text(encoding="utf-8")
    classes = [
        schema.RobotSettings, schema.EncoderSettings, schema.SamplingSettings, schema.UncertaintySettings,
        schema.InitialSettings, schema.TrackerSettings, schema.LogSettings,
    ]
    for cls in classes:
        for f in dataclasses.fields(cls):
            # tables are documented as tables; joint_kind is set from the robot kind, not a key of the file
            if f.name not in ("geometry", "nominal", "dynamics", "param_split", "joint_kind"):
                assert f"`{f.name}`" in doc, f"{cls.__name__}.{f.name} missing from docs/configuration.md"
    for table in ("[robot.geometry]", "[robot.nominal]", "[robot.dynamics]", "[tracker.param_split]", "[meta]", "[simulator]"):
        assert table in doc
