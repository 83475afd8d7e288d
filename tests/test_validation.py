"""Validation statistics against known answers, and the validate command."""

import math

import numpy as np
import pandas as pd
import pytest
from cli_helpers import run_cli, run_cli_here

from sprayer_drake.analysis.validation import (
    VALIDATION_COLUMNS,
    common_time_base,
    russell,
    sprague_geers,
    validate_channel,
)

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

FS = 200.0
T = np.arange(0.0, 20.0, 1.0 / FS)  # 40 periods of 2 Hz, 4000 samples
SINE = np.sin(2 * np.pi * 2.0 * T)


def check(computed, measured=SINE, max_lag_s=1.0):
    return validate_channel("x", computed, measured, 1.0 / FS, max_lag_s)


def test_a_signal_against_itself():
    r = check(SINE)
    assert r.pearson_r == pytest.approx(1.0)
    assert r.t_test_p == pytest.approx(1.0) and r.f_test_p == pytest.approx(1)
    assert r.error_sd_ratio == 0.0
    assert (r.sg_magnitude, r.sg_phase, r.sg_comprehensive) == pytest.approx(
        (0.0, 0.0, 0.0), abs=1e-7
    )
    assert r.russell_comprehensive == pytest.approx(0.0, abs=1e-7)
    assert r.lag_s == 0.0 and r.passes_adams_darr


def test_a_scaled_signal():
    """k x: r = 1, M = k - 1, P = 0; Russell m = (k^2 - 1) / k."""
    k = 1.2
    r = check(k * SINE)
    assert r.pearson_r == pytest.approx(1.0)
    assert r.sg_magnitude == pytest.approx(k - 1.0)
    assert r.sg_phase == pytest.approx(0.0, abs=1e-6)
    assert r.sg_comprehensive == pytest.approx(k - 1.0, abs=1e-9)
    rm = math.log10(1 + (k * k - 1) / k)
    assert r.russell_magnitude == pytest.approx(rm)
    assert r.russell_comprehensive == pytest.approx(
        math.sqrt(math.pi / 4) * rm, rel=1e-6
    )
    # SD(|error|) / SD(ref) for |0.2 sin|: 0.2 sqrt(1/2 - 4/pi^2) / sqrt(1/2)
    # in the continuous limit (|sin| sampled 100 times a period: ~0.15 %)
    assert r.error_sd_ratio == pytest.approx(
        0.2 * math.sqrt(0.5 - 4 / math.pi**2) / math.sqrt(0.5), rel=5e-3
    )
    assert r.f_test_p < 0.05 and not r.passes_adams_darr  # 44 % more var.


@pytest.mark.parametrize("phi", [0.1, 0.5, 1.0])
def test_a_phase_shift(phi):
    """sin(wt - phi) against sin(wt) over whole periods: M = 0, SG and
    Russell phase phi / pi, r = cos(phi), and the lag phi / w."""
    shifted = np.sin(2 * np.pi * 2.0 * T - phi)
    r = check(shifted)
    assert r.sg_magnitude == pytest.approx(0.0, abs=1e-9)
    assert r.sg_phase == pytest.approx(phi / math.pi, rel=1e-6)
    assert r.russell_phase == pytest.approx(phi / math.pi, rel=1e-6)
    assert r.pearson_r == pytest.approx(math.cos(phi), rel=1e-6)
    assert r.lag_s == pytest.approx(phi / (2 * np.pi * 2.0), abs=0.5 / FS)


def test_a_signal_shifted_in_time_reports_its_lag():
    """A run 0.3 s behind a band-limited random reference: the lag is
    0.3 s, and it is reported, not applied (r drops)."""
    rng = np.random.default_rng(1)
    noise = np.convolve(
        rng.normal(size=T.size + 400), np.ones(40) / 40, mode="same"
    )
    reference = noise[200 : 200 + T.size]
    lagging = noise[200 - 60 : 200 - 60 + T.size]  # 60 samples late
    r = check(lagging, reference)
    assert r.lag_s == pytest.approx(0.3)
    assert r.pearson_r < 0.5


def test_noise_added():
    """White noise of SD s on a unit sine: r -> sqrt(1/2 / (1/2 + s^2)),
    the means agree, SD(|e|) / SD(ref) -> s sqrt(1 - 2/pi) / sqrt(1/2)."""
    rng = np.random.default_rng(7)
    s = 0.3
    r = check(SINE + rng.normal(0.0, s, T.size))
    assert r.pearson_r == pytest.approx(
        math.sqrt(0.5 / (0.5 + s * s)), abs=0.01
    )
    assert r.t_test_p > 0.05
    assert r.error_sd_ratio == pytest.approx(
        s * math.sqrt(1 - 2 / math.pi) / math.sqrt(0.5), rel=0.05
    )
    assert r.lag_s == 0.0


def test_closed_forms_directly():
    m, p, c = sprague_geers(2 * SINE, SINE)
    assert (m, p, c) == pytest.approx((1.0, 0.0, 1.0), abs=1e-6)
    rm, rp, rc = russell(0.5 * SINE, SINE)  # m = (1/4 - 1) / (1/2)
    assert rm == pytest.approx(-math.log10(1 + 1.5))
    assert rp == pytest.approx(0.0, abs=1e-6)


def test_common_time_base_is_the_overlap_at_the_coarser_rate():
    base = common_time_base(
        np.arange(0, 10.001, 0.002), np.arange(2.0, 20.0, 0.01)
    )
    assert base[0] == 2.0 and base[-1] == pytest.approx(10.0)
    assert np.diff(base) == pytest.approx(0.01)
    with pytest.raises(ValueError, match="do not overlap"):
        common_time_base(np.arange(0, 1, 0.1), np.arange(2, 3, 0.1))


# --------------------------------------------------------------- the command
@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "run"
    result = run_cli(
        "simulate", "--terrain", "flat", "--duration", "0.6", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    return out


def test_validate_a_run_against_itself(short_run, tmp_path):
    log = pd.read_parquet(short_run / "log.parquet")
    reference = tmp_path / "ref.csv"
    log[["time_s", "stroke_FL_mm", "tire_fz_FR_N"]].rename(
        columns={"tire_fz_FR_N": "load"}
    ).to_csv(reference, index=False)
    out = tmp_path / "val"
    result = run_cli(
        "validate",
        "--run",
        str(short_run),
        "--reference",
        str(reference),
        "--channels",
        "tire_fz_FR_N=load",
        "stroke_FL_mm",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out / "validation.csv")
    assert tuple(table.columns) == VALIDATION_COLUMNS
    assert list(table["channel"]) == ["tire_fz_FR_N", "stroke_FL_mm"]
    assert table["pearson_r"].to_numpy() == pytest.approx(1.0)
    assert table["passes_adams_darr"].all()
    assert (out / "figures" / "overlay_stroke_FL_mm.png").is_file()
    assert (out / "validation.html").is_file()


@pytest.mark.parametrize(
    "make, channels, words",
    [
        (
            lambda p: p.write_text("t,x\n0,1\n1,2\n2,3\n"),
            ["stroke_FL_mm"],
            "time_s: has no time_s column",
        ),
        (
            lambda p: p.write_text("time_s,x\n5,1\n6,2\n7,3\n"),
            ["stroke_FL_mm=x"],
            "do not overlap in time",
        ),
        (
            lambda p: p.write_text("time_s,x\n0,1\n0.1,a\n0.2,3\n"),
            ["stroke_FL_mm=x"],
            "x: holds values that are not finite numbers",
        ),
        (
            lambda p: p.write_text("time_s,x\n0,1\n0.1,2\n0.2,3\n"),
            ["stroke_FL_mm=y"],
            "y: no such column",
        ),
        (
            lambda p: p.write_text("time_s,x\n0,1\n0.1,2\n0.2,3\n"),
            ["nonsense=x"],
            "nonsense: no such column",
        ),
        (
            lambda p: p.write_bytes(b"\xff\xfe\x00garbage\x00\x01"),
            ["x"],
            "cannot read it",
        ),
        (lambda p: None, ["x"], "reference file does not exist"),
    ],
)
def test_bad_reference_exits_2_and_writes_nothing(
    short_run, tmp_path, make, channels, words
):
    reference = tmp_path / "ref.csv"
    make(reference)
    out = tmp_path / "val"
    result = run_cli_here(
        "validate",
        "--run",
        str(short_run),
        "--reference",
        str(reference),
        "--channels",
        *channels,
        "--out",
        str(out),
    )
    assert result.returncode == 2, result.stderr
    assert words in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists()


def test_a_study_validates_its_run_in_the_report(short_run, tmp_path):
    """A study's validation entry: the run (the same scenario as the
    reference's) passes, and the report shows the table and the overlay."""
    from sprayer_drake.study.runner import run_study
    from sprayer_drake.study.spec import load_study

    log = pd.read_parquet(short_run / "log.parquet")
    log[["time_s", "stroke_FL_mm"]].to_csv(tmp_path / "ref.csv", index=False)
    (tmp_path / "study.yaml").write_text(
        "name: v\nruns:\n  - id: flat\n    scenario: {terrain: flat, "
        "duration_s: 0.6}\nvalidation:\n  - run: flat\n    reference: "
        "ref.csv\n    channels: [stroke_FL_mm]\n"
    )
    study = load_study(tmp_path / "study.yaml")
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    report = (out / "report.md").read_text()
    assert "## Validation against reference time series" in report
    assert "1 of 1 channels pass Adams & Darr (stroke_FL_mm)" in report
    assert (out / "figures" / "validation__flat__stroke_FL_mm.png").is_file()


def test_a_study_validation_entry_is_checked_before_running(tmp_path):
    from sprayer_drake.core.errors import InputError
    from sprayer_drake.study.spec import load_study

    (tmp_path / "ref.csv").write_text("time_s,a\n0,1\n0.1,2\n0.2,3\n")
    (tmp_path / "study.yaml").write_text(
        "name: v\nruns:\n  - id: flat\nvalidation:\n  - run: flat\n"
        "    reference: ref.csv\n    channels: [stroke_FL_mm=b]\n"
    )
    with pytest.raises(InputError) as info:
        load_study(tmp_path / "study.yaml")
    assert "validation[0].reference" in str(info.value)
    assert "b: no such column" in str(info.value)


def test_a_study_validates_a_run_against_another_of_its_runs(tmp_path):
    """``reference_run``: the reference is another run of the study (a
    fast tire tier against the reference tier, say). Two runs of one
    scenario agree exactly; the report says so for each channel."""
    from sprayer_drake.study.runner import run_study
    from sprayer_drake.study.spec import load_study

    (tmp_path / "study.yaml").write_text(
        "name: v\ndefaults: {terrain: flat, duration_s: 0.6}\nruns:\n"
        "  - id: a\n  - id: b\n    scenario: {initial_x_m: 0.0}\n"
        "validation:\n  - run: b\n    reference_run: a\n"
        "    channels: [stroke_FL_mm, chassis_roll_deg]\n"
    )
    study = load_study(tmp_path / "study.yaml")
    assert study.validation[0].reference is None
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    report = (out / "report.md").read_text()
    assert "### b against a" in report
    assert "2 of 2 channels pass Adams & Darr" in report
    assert (out / "figures" / "validation__b__stroke_FL_mm.png").is_file()


@pytest.mark.parametrize(
    "entry, words",
    [
        (
            "{run: a, reference_run: b, reference: r.csv, channels: [x]}",
            "validation[0].reference: give one of reference (a file) or "
            "reference_run (a run id)",
        ),
        (
            "{run: a, channels: [x]}",
            "validation[0].reference: missing: give reference (a file) or "
            "reference_run (a run id)",
        ),
        (
            "{run: a, reference_run: c, channels: [x]}",
            "validation[0].reference_run: 'c' is not a run id",
        ),
        (
            "{run: a, reference_run: a, channels: [x]}",
            "validation[0].reference_run: is the run itself",
        ),
    ],
)
def test_a_reference_run_is_checked_before_running(tmp_path, entry, words):
    from sprayer_drake.core.errors import InputError
    from sprayer_drake.study.spec import load_study

    (tmp_path / "study.yaml").write_text(
        f"name: v\nruns:\n  - id: a\n  - id: b\nvalidation:\n  - {entry}\n"
    )
    with pytest.raises(InputError) as info:
        load_study(tmp_path / "study.yaml")
    assert words in str(info.value)


def test_a_run_on_two_tire_tiers_is_reported_side_by_side(tmp_path):
    """Two runs differing only in the tire model: the report's Tire tiers
    section sets every headline metric of the fast run beside the
    reference's, and Table 3 (a suspension change beside the paper's)
    leaves the pair out."""
    from sprayer_drake.study.runner import run_study
    from sprayer_drake.study.spec import load_study

    (tmp_path / "study.yaml").write_text(
        "name: v\ndefaults: {terrain: flat, duration_s: 0.6}\nruns:\n"
        "  - id: ref\n    scenario: {tire: {model: hydroelastic}}\n"
        "  - id: fast\n    scenario: {tire: {model: radial_spring}}\n"
        "comparisons:\n  - {baseline: ref, variant: fast}\n"
    )
    out = tmp_path / "out"
    run_study(load_study(tmp_path / "study.yaml"), out, progress=False)
    report = (out / "report.md").read_text()
    assert "## Tire tiers: each run on the reference tire" in report
    assert "| fast | radial_spring |" in report
    assert "| fast | Maximum vertical tire load [N] |" in report
    assert "Table 3 beside the paper" not in report
    assert "Tire tiers, fast against ref:" in report
