"""Studies: validation, the parallel runner, resume, failures, the CLI.

Every simulated run here is 0.4 s on flat ground (studies/smoke.yaml)."""

import json
import shutil
import subprocess
import sys

import pytest
from cli_helpers import assert_study_rejected, run_cli, write

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.paths import (
    data_dir,
    shipped_calibrations,
    shipped_studies,
)
from sprayer_drake.results.store import run_is_finished
from sprayer_drake.scenario.load import resolved_scenario
from sprayer_drake.study.comparisons import infer_comparisons
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import deep_merge, load_study

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

SMOKE = data_dir("studies") / "smoke.yaml"
PAPER = data_dir("studies") / "paper_2023.yaml"
PAPER_EXTENDED = data_dir("studies") / "paper_2023_extended.yaml"

GOOD = """\
name: t
defaults: {terrain: flat, duration_s: 0.4}
runs:
  - id: a
  - id: b
    scenario: {air_spring: {damping_rebound_N_s_m: 20000}}
"""


# --------------------------------------------------------------------------
# validation (no simulation)
# --------------------------------------------------------------------------


def test_good_study_loads(tmp_path):
    study = load_study(write(tmp_path, GOOD))
    assert study.name == "t" and study.run_ids == ["a", "b"]
    a, b = study.runs
    assert a.scenario.terrain == b.scenario.terrain == "flat"
    assert b.scenario.air_spring.damping_rebound_N_s_m == 20000.0
    assert a.scenario.air_spring.damping_rebound_N_s_m != 20000.0
    assert study.comparisons == []  # both baseline: nothing to pair
    data = study.to_dict()
    assert data["runs"][1]["scenario_given"] == {
        "air_spring": {"damping_rebound_N_s_m": 20000.0}
    }
    json.dumps(data)  # study.json is plain data


def test_shipped_smoke_study_loads():
    study = load_study(SMOKE)
    assert len(study.runs) == 2
    assert all(
        r.scenario.duration_s <= 0.5 and r.scenario.terrain == "flat"
        for r in study.runs
    )


@pytest.mark.parametrize(
    "path",
    [data_dir("studies") / f"{name}.yaml" for name in shipped_studies()],
    ids=lambda p: p.name,
)
def test_every_shipped_study_validates(path):
    """Every run of every study in studies/ is a valid scenario (nothing
    runs: a study is validated whole before anything does)."""
    study = load_study(path)
    assert study.runs
    assert len({r.id for r in study.runs}) == len(study.runs)


@pytest.mark.parametrize("name", shipped_calibrations())
def test_every_shipped_calibration_validates(name):
    """Each shipped calibration loads by its name; its base scenario at
    the nominal values and at both corners of the bounds is valid
    (load_calibration checks; nothing runs)."""
    from sprayer_drake.calibration.spec import load_calibration

    calibration = load_calibration(name)
    assert calibration.parameters and calibration.metric_targets
    assert all(p.lo <= p.nominal <= p.hi for p in calibration.parameters)


def test_sensitivity_study_is_a_sobol_design_of_three_parameters():
    study = load_study(data_dir("studies") / "sensitivity_ramp.yaml")
    assert len(study.runs) == 8 * (3 + 2)
    assert {r.scenario.terrain for r in study.runs} == {"single_ramp"}
    rebound = [r.scenario.air_spring.damping_rebound_N_s_m for r in study.runs]
    assert 8000 <= min(rebound) < max(rebound) <= 32000


def test_paper_study_names_the_matrix():
    """The demo's study as written: the paper's four Table 2 runs, on the
    ramp and on the identified field; the extended study holds the rest
    (only the files' structure is checked)."""
    import yaml

    data = yaml.safe_load(PAPER.read_text())
    runs = {r["id"]: r["scenario"] for r in data["runs"]}
    assert list(runs) == [
        "baseline_single_ramp",
        "optimized_single_ramp",
        "baseline_aggressive_identified",
        "optimized_aggressive_identified",
    ]
    assert runs["baseline_single_ramp"] == {
        "suspension": "baseline",
        "terrain": "single_ramp",
        "speed_m_s": 4.47,
        "duration_s": 25,
    }
    assert runs["optimized_aggressive_identified"] == {
        "suspension": "optimized",
        "terrain": "aggressive_identified",
        "speed_m_s": 5.36,
        "duration_s": 35,
    }
    # every run at the defaults (no grid of its own, the default step) but
    # the optimized ramp, at the 1 ms its convergence study asks for
    assert all(":" not in r["terrain"] for r in runs.values())
    assert [k for k, r in runs.items() if "plant" in r] == [
        "optimized_single_ramp"
    ]
    assert runs["optimized_single_ramp"]["plant"] == {"time_step": 0.001}
    assert data["defaults"]["boom_control"] is True
    assert data["defaults"]["boom_target_height_m"] == 1.27
    assert data["defaults"]["boom_ground_contact"] is False
    assert (
        data["paper"]["optimized_aggressive_identified"][
            "stroke_in_range_pct_152_4"
        ]
        == 95.4
    )
    assert {
        "baseline": "baseline_aggressive_identified",
        "variant": "optimized_aggressive_identified",
    } in data["comparisons"]

    extended = yaml.safe_load(PAPER_EXTENDED.read_text())
    more = {r["id"]: r["scenario"] for r in extended["runs"]}
    # the demo's runs, the same scenarios (so a run cache serves them)
    assert all(more[k] == v for k, v in runs.items())
    assert more["optimized_aggressive"] == {
        "suspension": "optimized",
        "terrain": "aggressive",
        "speed_m_s": 5.36,
        "duration_s": 35,
    }
    assert {k for k in more if k.endswith("_contact")} == {
        "baseline_aggressive_contact",
        "optimized_aggressive_contact",
        "baseline_aggressive_identified_contact",
        "optimized_aggressive_identified_contact",
    }
    assert all(more[k]["boom_ground_contact"] for k in more if "contact" in k)
    assert (
        extended["paper"]["baseline_aggressive_identified"]
        == extended["paper"]["baseline_aggressive"]
        == data["paper"]["baseline_aggressive_identified"]
    )


@pytest.mark.parametrize(
    "text, words",
    [
        ("name: t\nrunz: []\n", "s.yaml: runz: unknown field"),
        ("runs: [{id: a}]\n", "s.yaml: name: missing"),
        (
            "name: t\nruns: {a: 1}\n",
            "s.yaml: runs: expected a list of runs, got a mapping",
        ),
        (
            "name: [t]\nruns: [{id: a}]\n",
            "s.yaml: name: expected a non-empty string",
        ),
        ("name: t\nruns: []\n", "s.yaml: runs: is empty"),
        (
            "name: t\ndefaults: 3\nruns: [{id: a}]\n",
            "s.yaml: defaults: expected a mapping",
        ),
        (
            "name: t\nruns: [{id: a, scenario: {duration_s: soon}}]\n",
            "s.yaml: runs[0].scenario.duration_s: expected a number",
        ),
        (
            "name: t\nruns: [{id: a}, {id: b, scenario: {terrain: moon}}]\n",
            "s.yaml: runs[1].scenario.terrain: unknown terrain 'moon'",
        ),
        (
            "name: t\ndefaults: {terrain: moon}\nruns: [{id: a}]\n",
            "s.yaml: defaults.terrain (in runs[0]): unknown terrain",
        ),
        (
            "name: t\nruns: [{id: a, scenario: {dampnig: 1}}]\n",
            "s.yaml: runs[0].scenario.dampnig: unknown field",
        ),
        (
            "name: t\nruns: [{id: a}, {id: b}, {id: a}]\n",
            "s.yaml: runs[2].id: 'a' used twice (also runs[0].id)",
        ),
        (
            "name: t\nruns: [{id: a}, {id: A}]\n",
            "s.yaml: runs[1].id: 'A' clashes with 'a'",
        ),
        (
            "name: t\nruns: [{id: ../x}]\n",
            "s.yaml: runs[0].id: '../x' is not a safe folder name",
        ),
        ("name: t\nruns: [{id: .hidden}]\n", "not a safe folder name"),
        (
            "name: t\nruns: [{id: 7}]\n",
            "s.yaml: runs[0].id: expected a string",
        ),
        ("name: t\nruns: [{scenario: {}}]\n", "s.yaml: runs[0].id: missing"),
        (
            "name: t\nruns: [{id: a, seed: 3}]\n",
            "s.yaml: runs[0].seed: unknown field",
        ),
        ("name: t\nruns: [3]\n", "s.yaml: runs[0]: expected a mapping"),
        (
            "name: t\nruns: [{id: a}]\npaper: {zz: {max_tire_load_N: 1}}\n",
            "s.yaml: paper.zz: not a run id",
        ),
        (
            "name: t\nruns: [{id: a}]\npaper: {a: {max_tire_load_N: lots}}\n",
            "s.yaml: paper.a.max_tire_load_N: expected a finite number",
        ),
        (
            "name: t\nruns: [{id: a}]\n"
            "comparisons: [{baseline: a, variant: q}]\n",
            "s.yaml: comparisons[0].variant: 'q' is not a run id",
        ),
        (
            "name: t\nruns: [{id: a}]\nname: u\n",
            "s.yaml: key 'name' given twice",
        ),
        ("name: t\nruns: [{id: a\n", "s.yaml: not valid YAML"),
    ],
)
def test_bad_study_names_file_and_field(tmp_path, text, words):
    with pytest.raises(InputError) as info:
        load_study(write(tmp_path, text))
    message = str(info.value)
    assert words in message
    assert message.count("\n") == 0


def test_missing_study_file(tmp_path):
    with pytest.raises(InputError, match="study file does not exist"):
        load_study(tmp_path / "nope.yaml")


@pytest.mark.parametrize(
    "text, words",
    [
        ("name: t\nruns: [{id: a}, {id: a}]\n", "runs[1].id: 'a' used twice"),
        (
            "name: t\nruns: [{id: a, scenario: {terrain: moon}}]\n",
            "runs[0].scenario.terrain: unknown terrain",
        ),
    ],
)
def test_cli_bad_study_exits_2_and_writes_nothing(tmp_path, text, words):
    assert_study_rejected(write(tmp_path, text), tmp_path / "out", words)


def test_cli_bad_workers_exits_2(tmp_path):
    out = tmp_path / "out"
    result = run_cli("study", str(SMOKE), "--out", str(out), "--workers", "0")
    assert (
        result.returncode == 2
        and "--workers: must be >= 1, got 0" in result.stderr
    )
    assert not out.exists()


def test_deep_merge_and_pairing():
    assert deep_merge(
        {"a": {"x": 1, "y": 2}, "b": 1}, {"a": {"y": 3}, "c": 4}
    ) == {"a": {"x": 1, "y": 3}, "b": 1, "c": 4}
    base = {
        "suspension": "baseline",
        "terrain": "aggressive",
        "speed_m_s": 5.36,
    }
    runs = [
        ("b_ramp", dict(base, terrain="single_ramp", speed_m_s=4.47)),
        ("b_agg", base),
        ("o_agg", dict(base, suspension="optimized")),
        (
            "o_ramp",
            dict(
                base,
                suspension="optimized",
                terrain="single_ramp",
                speed_m_s=4.47,
            ),
        ),
        ("o_alone", dict(base, suspension="optimized", terrain="flat")),
    ]
    pairs = [(c.baseline, c.variant) for c in infer_comparisons(runs)]
    assert pairs == [("b_agg", "o_agg"), ("b_ramp", "o_ramp")]


# --------------------------------------------------------------------------
# running (0.4 s flat runs)
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    """studies/smoke.yaml run once with one worker."""
    out = tmp_path_factory.mktemp("smoke") / "out"
    study = load_study(SMOKE)
    result = run_study(study, out, workers=1, progress=False)
    return study, out, result


def test_study_writes_runs_csv_and_report(smoke_run):
    study, out, result = smoke_run
    assert result.exit_code == 0
    assert {o.status for o in result.outcomes.values()} == {"done"}
    for run in study.runs:
        folder = out / "runs" / run.id
        assert sorted(p.name for p in folder.iterdir()) == [
            "log.parquet",
            "metrics.json",
            "run.json",
        ]
        info = json.loads((folder / "run.json").read_text())
        assert info["scenario"] == resolved_scenario(run.scenario)
        assert info["run_id"] == run.id and info["drake_version"]
    lines = (out / "metrics.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:2] == ["run_id", "status"]
    assert header[2:] == sorted(header[2:]) and "max_tire_load_N" in header
    assert [line.split(",")[:2] for line in lines[1:]] == [
        ["flat_default", "ok"],
        ["flat_stiff_damper", "ok"],
    ]
    saved = json.loads((out / "study.json").read_text())
    assert saved["name"] == "smoke" and len(saved["runs"]) == 2
    html = (out / "report.html").read_text()
    assert "flat_stiff_damper" in html and 'src="http' not in html
    assert list((out / "figures").glob("*.png"))


def test_two_workers_give_identical_metrics(smoke_run, tmp_path):
    study, out, _ = smoke_run
    result = run_study(
        study, tmp_path / "two", workers=2, progress=True, report=False
    )
    assert result.exit_code == 0
    assert (tmp_path / "two" / "metrics.csv").read_bytes() == (
        out / "metrics.csv"
    ).read_bytes()
    for run_id in study.run_ids:
        assert (
            tmp_path / "two" / "runs" / run_id / "metrics.json"
        ).read_bytes() == (out / "runs" / run_id / "metrics.json").read_bytes()


def test_resume_redoes_only_unfinished_runs(smoke_run, tmp_path):
    """As if the study was killed after its first run finished."""
    study, out, _ = smoke_run
    copy = tmp_path / "resumed"
    shutil.copytree(out / "runs", copy / "runs")
    shutil.rmtree(copy / "runs" / "flat_stiff_damper")
    kept = copy / "runs" / "flat_default"
    mtimes = {p.name: p.stat().st_mtime_ns for p in kept.iterdir()}

    result = run_study(
        study, copy, workers=2, resume=True, progress=False, report=False
    )
    assert result.outcomes["flat_default"].status == "resumed"
    assert result.outcomes["flat_stiff_damper"].status == "done"
    assert {p.name: p.stat().st_mtime_ns for p in kept.iterdir()} == mtimes
    assert (copy / "metrics.csv").read_bytes() == (
        out / "metrics.csv"
    ).read_bytes()

    # nothing left to do: no worker starts, same bytes again
    again = run_study(study, copy, resume=True, progress=False, report=False)
    assert {o.status for o in again.outcomes.values()} == {"resumed"}
    assert (copy / "metrics.csv").read_bytes() == (
        out / "metrics.csv"
    ).read_bytes()


def test_killed_study_resumes_to_identical_metrics(smoke_run, tmp_path):
    """Kill the CLI study (SIGKILL, process group) as soon as its first run
    has finished, then rerun with --resume: metrics.csv is byte-identical
    to the uninterrupted run's and the finished run is not redone."""
    import os
    import signal
    import time

    study, out, _ = smoke_run
    killed = tmp_path / "killed"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "study",
            str(study.source),
            "--out",
            str(killed),
            "--workers",
            "1",
            "--no-progress",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    first = None
    while first is None and time.monotonic() < deadline:
        done = (
            list((killed / "runs").glob("*/metrics.json"))
            if (killed / "runs").exists()
            else []
        )
        first = done[0].parent if done else None
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert first is not None, "the first run never finished"
    finished = [
        p.parent.name for p in (killed / "runs").glob("*/metrics.json")
    ]
    assert len(finished) < len(study.runs), "killed too late to test resume"
    mtime = (first / "metrics.json").stat().st_mtime_ns

    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "study",
            str(study.source),
            "--out",
            str(killed),
            "--resume",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert (first / "metrics.json").stat().st_mtime_ns == mtime
    assert (killed / "metrics.csv").read_bytes() == (
        out / "metrics.csv"
    ).read_bytes()


def test_resume_check_needs_all_files_and_the_same_scenario(
    smoke_run, tmp_path
):
    study, out, _ = smoke_run
    folder = out / "runs" / "flat_default"
    scenario = resolved_scenario(study.run("flat_default").scenario)
    assert run_is_finished(folder, scenario)
    other = resolved_scenario(study.run("flat_stiff_damper").scenario)
    assert not run_is_finished(folder, other)
    partial = tmp_path / "partial"
    partial.mkdir()
    shutil.copy(folder / "log.parquet", partial)  # killed mid-write
    assert not run_is_finished(partial, scenario)


def test_failing_run_is_recorded_and_the_other_finishes(tmp_path):
    """Through the CLI: a diverging run (1 cm^3 air spring) fails, the
    other run is saved, the exit code is 1, the report lists the failure."""
    path = write(
        tmp_path,
        """\
name: with_failure
defaults: {terrain: flat, duration_s: 0.4}
runs:
  - id: blows_up
    scenario: {air_spring: {gas_volume_nominal_m3: 1.0e-6}}
  - id: fine
""",
    )
    out = tmp_path / "out"
    result = run_cli(
        "study",
        str(path),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    )
    assert result.returncode == 1, result.stderr
    assert "run 'blows_up' failed: simulation failed at t = " in result.stderr
    assert "Traceback" not in result.stderr
    assert "1 failed" in result.stdout
    failed = json.loads(
        (out / "runs" / "blows_up" / "failed.json").read_text()
    )
    assert failed["error_type"] == "SimulationFailed"
    assert failed["error"].startswith("simulation failed at t = ")
    assert sorted(p.name for p in (out / "runs" / "blows_up").iterdir()) == [
        "failed.json"
    ]
    assert (out / "runs" / "fine" / "metrics.json").is_file()
    rows = (out / "metrics.csv").read_text().splitlines()[1:]
    assert rows[0].startswith("blows_up,failed,,")
    assert rows[1].startswith("fine,ok,")
    md = (out / "report.md").read_text()
    assert (
        "## Failed runs" in md and "blows_up" in md.split("## Failed runs")[1]
    )
    assert "simulation failed at t = " in md

    # resume redoes the failed run only (it fails again, the same way)
    again = run_cli(
        "study", str(path), "--out", str(out), "--resume", "--no-progress"
    )
    assert again.returncode == 1
    assert "1 kept from before" in again.stdout
    assert (out / "metrics.csv").read_text().splitlines()[1:] == rows


def test_report_command(smoke_run, tmp_path):
    _, out, _ = smoke_run
    copy = tmp_path / "copy"
    shutil.copytree(out / "runs", copy / "runs")
    shutil.copy(out / "study.json", copy)
    result = run_cli("report", str(copy))
    assert result.returncode == 0, result.stderr
    assert str(copy / "report.html") in result.stdout
    assert (copy / "report.md").read_text().startswith("# Study smoke")

    empty = tmp_path / "empty"
    empty.mkdir()
    for folder in (empty, tmp_path / "absent"):
        bad = run_cli("report", str(folder))
        assert bad.returncode == 2
        assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
        assert str(folder) in bad.stderr
    assert list(empty.iterdir()) == []


def test_study_replays_are_written_and_linked(tmp_path):
    study = load_study(SMOKE)
    study.replay = True
    out = tmp_path / "replayed"
    result = run_study(study, out, workers=1, progress=False)
    assert result.exit_code == 0
    for run_id in study.run_ids:
        page = out / "runs" / run_id / "replay.html"
        assert page.read_text()[:200].lower().startswith("<!doctype html")
        assert (
            f'href="runs/{run_id}/replay.html"'
            in (out / "report.html").read_text()
        )
        assert (
            f"(runs/{run_id}/replay.html)" in (out / "report.md").read_text()
        )


def test_study_replay_must_be_a_boolean(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "name: s\nreplay: maybe\nruns:\n  - id: a\n    scenario: "
        "{duration_s: 0.2}\n"
    )
    with pytest.raises(InputError, match="replay: expected true or false"):
        load_study(path)
