"""The run cache: a second study or calibration over the same points
simulates nothing, and a scenario change, a code change, a failed run or a
damaged entry never gives a stale result.

Every simulated run here is at most 1 s on flat ground (the smoke
study's 0.4 s runs; a 1 s launch for the calibration). Whether anything
was simulated is checked where a run would start: the study runner's
backends are replaced by one that fails the test."""

import json
import os
import shutil
import subprocess
import sys

import pytest
import yaml
from cli_helpers import run_cli, write

from sprayer_drake.calibration.runner import run_calibration
from sprayer_drake.calibration.spec import load_calibration
from sprayer_drake.cli.main import main
from sprayer_drake.core.paths import data_dir
from sprayer_drake.results import cache as cache_module
from sprayer_drake.results.cache import (
    ENTRY_FILE,
    RUN_CACHE_ENV,
    RunCache,
    code_parts,
    run_key,
    tree_digest,
)
from sprayer_drake.scenario.load import resolved_scenario
from sprayer_drake.study import backends
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import load_study, study_from_dict

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

SMOKE = data_dir("studies") / "smoke.yaml"


def forbid_simulation(monkeypatch):
    """Any run handed to a worker fails the test (nothing may be
    simulated)."""

    def refuse(*args, **kwargs):
        raise AssertionError("a run was simulated")

    # where every backend is made, a study's own or a pool's
    monkeypatch.setattr(backends, "LocalBackend", refuse)
    monkeypatch.setattr(backends, "DaskBackend", refuse)


def entries(root):
    """The whole entries in the cache folder ``root``."""
    return sorted(
        p.name for p in root.glob("*/*") if (p / ENTRY_FILE).is_file()
    )


def statuses(result):
    return {i: o.status for i, o in result.outcomes.items()}


def key_of(study, run_id):
    return run_key(resolved_scenario(study.run(run_id).scenario))


@pytest.fixture(scope="module")
def primed(tmp_path_factory):
    """The smoke study run once into an empty cache: (study, its out,
    the cache folder)."""
    folder = tmp_path_factory.mktemp("primed")
    study = load_study(SMOKE)
    result = run_study(
        study,
        folder / "out",
        workers=2,
        progress=False,
        report=False,
        cache=folder / "cache",
    )
    assert statuses(result) == {
        "flat_default": "done",
        "flat_stiff_damper": "done",
    }
    return study, folder / "out", folder / "cache"


@pytest.fixture
def cache_copy(primed, tmp_path):
    """A copy of the primed cache this test may change."""
    copy = tmp_path / "cache"
    shutil.copytree(primed[2], copy)
    return copy


# --------------------------------------------------------------------------
# the key (no simulation)
# --------------------------------------------------------------------------


def test_the_key_follows_every_scenario_field_and_terrain_file(tmp_path):
    study = load_study(SMOKE)
    a = resolved_scenario(study.run("flat_default").scenario)
    assert run_key(a) == run_key(json.loads(json.dumps(a)))
    changed = json.loads(json.dumps(a))
    changed["air_spring"]["damping_rebound_N_s_m"] += 1.0
    assert run_key(changed) != run_key(a)

    # a terrain file, and the heightmap it points to, by content
    csv = write(
        tmp_path,
        "# x0_m: -10\n# y0_m: -6\n# dx_m: 1\n# dy_m: 1\n" + "0.0,0.0\n" * 3,
        "field.csv",
    )
    terrain = write(
        tmp_path, "kind: heightmap\nfile: field.csv\n", "field.yaml"
    )
    on_file = dict(a, terrain=str(terrain))
    before = run_key(on_file)
    assert run_key(on_file) == before
    csv.write_text(csv.read_text().replace("0.0,0.0\n", "0.0,0.1\n", 1))
    assert run_key(on_file) != before
    middle = run_key(on_file)
    terrain.write_text("kind: heightmap\nfile: field.csv\n# edited\n")
    assert run_key(on_file) != middle


def test_the_key_follows_the_code_version(monkeypatch):
    scenario = resolved_scenario(
        load_study(SMOKE).run("flat_default").scenario
    )
    assert run_key(scenario, "a") != run_key(scenario, "b")
    before = run_key(scenario)
    monkeypatch.setattr(cache_module, "code_version", lambda: "changed")
    assert run_key(scenario) != before


def test_the_code_hash_changes_with_a_source_or_model_file(tmp_path):
    package = tmp_path / "sprayer_drake"
    models = tmp_path / "sdf"
    shutil.copytree(
        cache_module.PACKAGE_ROOT,
        package,
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    shutil.copytree(data_dir("sdf"), models)
    original = code_parts(cache_module.PACKAGE_ROOT, data_dir("sdf"))
    parts = code_parts(package, models)
    assert parts == original  # the hash is of content only

    # neither byte code nor a hidden editor file counts
    (package / "__pycache__").mkdir(exist_ok=True)
    (package / "__pycache__" / "x.cpython-311.pyc").write_bytes(b"\0")
    (package / ".#scratch.py").write_text("x = 1\n")
    assert code_parts(package, models) == parts

    source = package / "analysis" / "metrics.py"
    source.write_text(source.read_text() + "\n# a change\n")
    assert code_parts(package, models)["source"] != parts["source"]
    assert code_parts(package, models)["models"] == parts["models"]

    sdf = models / "sprayer.sdf"
    sdf.write_text(sdf.read_text().replace("<", " <", 1))
    assert code_parts(package, models)["models"] != parts["models"]
    (models / "meshes").mkdir()
    before = tree_digest(models)
    (models / "meshes" / "tire.obj").write_text("v 0 0 0\n")
    assert tree_digest(models) != before


# --------------------------------------------------------------------------
# studies
# --------------------------------------------------------------------------


def test_a_second_study_over_the_same_runs_recomputes_nothing(
    primed, cache_copy, tmp_path, monkeypatch
):
    study, first, _ = primed
    forbid_simulation(monkeypatch)
    out = tmp_path / "second"
    result = run_study(study, out, progress=False, cache=cache_copy)
    assert statuses(result) == {
        "flat_default": "cached",
        "flat_stiff_damper": "cached",
    }
    assert result.exit_code == 0 and result.count("done") == 0
    assert (out / "metrics.csv").read_bytes() == (
        first / "metrics.csv"
    ).read_bytes()
    for run_id in study.run_ids:
        new, old = out / "runs" / run_id, first / "runs" / run_id
        for name in ("log.parquet", "metrics.json"):
            assert (new / name).read_bytes() == (old / name).read_bytes()
        info = json.loads((new / "run.json").read_text())
        made = json.loads((old / "run.json").read_text())
        assert made["cache"] == {"hit": False, "key": key_of(study, run_id)}
        assert info["cache"]["hit"] is True
        assert info["cache"]["key"] == made["cache"]["key"]
        assert info["cache"]["source"]["run_id"] == run_id
        assert info["cache"]["source"]["folder"] == str(old.resolve())
        assert info["scenario"] == made["scenario"]
    md = (out / "report.md").read_text()
    assert "2 of them reused from the run cache, not recomputed" in md
    table = md.split("## Runs: times and versions")[1]
    assert "| run cache |" in table and table.count("| reused |") == 2

    # resumed in the same folder they are kept, not copied again
    again = run_study(
        study, out, resume=True, progress=False, report=False, cache=cache_copy
    )
    assert set(statuses(again).values()) == {"resumed"}
    assert entries(cache_copy) == sorted(
        key_of(study, i) for i in study.run_ids
    )


def test_the_cli_counts_the_reused_runs_and_no_cache_bypasses_it(
    primed, cache_copy, tmp_path
):
    result = run_cli(
        "study",
        str(SMOKE),
        "--out",
        str(tmp_path / "a"),
        "--cache-dir",
        str(cache_copy),
    )
    assert result.returncode == 0, result.stderr
    assert (
        "(0 simulated, 2 reused from cache, 0 kept from before, "
        "0 failed)" in result.stdout
    )
    assert "smoke: 2 of 2 runs reused from the run cache" in result.stderr

    # the smoke study's first run alone: in the cache, and simulated
    one = write(
        tmp_path,
        yaml.safe_dump(
            {
                "name": "one",
                "defaults": yaml.safe_load(SMOKE.read_text())["defaults"],
                "runs": [{"id": "flat_default"}],
            }
        ),
        "one.yaml",
    )
    stored = {p: p.stat().st_mtime_ns for p in cache_copy.rglob("*")}
    env = dict(os.environ, **{RUN_CACHE_ENV: str(cache_copy)})
    bypass = subprocess.run(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "study",
            str(one),
            "--out",
            str(tmp_path / "b"),
            "--no-cache",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert bypass.returncode == 0, bypass.stderr
    assert "(1 simulated, 0 reused from cache" in bypass.stdout
    assert {p: p.stat().st_mtime_ns for p in cache_copy.rglob("*")} == stored
    info = json.loads(
        (tmp_path / "b" / "runs" / "flat_default" / "run.json").read_text()
    )
    assert "cache" not in info


def test_a_changed_scenario_field_is_a_miss(primed, cache_copy, tmp_path):
    study, _, _ = primed
    data = yaml.safe_load(SMOKE.read_text())
    data["runs"][1]["scenario"]["air_spring"]["damping_compression_N_s_m"] = (
        17000.0
    )
    changed = study_from_dict(data, "changed.yaml")
    result = run_study(
        changed,
        tmp_path / "out",
        workers=1,
        progress=False,
        report=False,
        cache=cache_copy,
    )
    assert statuses(result) == {
        "flat_default": "cached",
        "flat_stiff_damper": "done",
    }
    assert key_of(changed, "flat_stiff_damper") in entries(cache_copy)
    assert len(entries(cache_copy)) == 3


def test_a_changed_code_version_is_a_miss(
    primed, cache_copy, tmp_path, monkeypatch
):
    study, _, _ = primed
    one = study_from_dict(
        {
            "name": "one",
            "defaults": study.defaults,
            "runs": [{"id": "flat_default"}],
        },
        "one.yaml",
    )
    old_key = key_of(one, "flat_default")
    assert old_key in entries(cache_copy)
    monkeypatch.setattr(cache_module, "code_version", lambda: "a new one")
    result = run_study(
        one,
        tmp_path / "out",
        workers=1,
        progress=False,
        report=False,
        cache=cache_copy,
    )
    assert statuses(result) == {"flat_default": "done"}
    new_key = key_of(one, "flat_default")
    assert new_key != old_key and new_key in entries(cache_copy)


def test_a_failed_run_is_not_cached(tmp_path, monkeypatch):
    monkeypatch.setenv(RUN_CACHE_ENV, str(tmp_path / "cache"))
    study = study_from_dict(
        {
            "name": "with_failure",
            "defaults": {"terrain": "flat", "duration_s": 0.4},
            "runs": [
                {
                    "id": "blows_up",
                    "scenario": {
                        "air_spring": {"gas_volume_nominal_m3": 1.0e-6}
                    },
                }
            ],
        },
        "f.yaml",
    )
    result = run_study(
        study, tmp_path / "out", workers=1, progress=False, report=False
    )  # the default cache: the env
    assert statuses(result) == {"blows_up": "failed"}
    assert entries(tmp_path / "cache") == []
    assert (
        RunCache(tmp_path / "cache").lookup(
            key_of(study, "blows_up"),
            resolved_scenario(study.run("blows_up").scenario),
        )
        is None
    )


def test_a_damaged_or_partial_entry_is_a_miss_and_is_replaced(
    primed, cache_copy, tmp_path
):
    study, _, _ = primed
    cache = RunCache(cache_copy)
    damaged = cache.entry(key_of(study, "flat_default"))
    log = damaged / "log.parquet"
    log.write_bytes(log.read_bytes()[: log.stat().st_size // 2])
    partial = cache.entry(key_of(study, "flat_stiff_damper"))
    (partial / ENTRY_FILE).unlink()  # killed before entry.json
    (partial / "metrics.json").write_text("{not json")
    for run_id in study.run_ids:
        scenario = resolved_scenario(study.run(run_id).scenario)
        assert cache.lookup(key_of(study, run_id), scenario) is None

    result = run_study(
        study,
        tmp_path / "out",
        workers=2,
        progress=False,
        report=False,
        cache=cache,
    )
    assert statuses(result) == {
        "flat_default": "done",
        "flat_stiff_damper": "done",
    }
    for run_id in study.run_ids:  # whole again
        scenario = resolved_scenario(study.run(run_id).scenario)
        assert cache.lookup(key_of(study, run_id), scenario) is not None
        # an entry made without a replay does not serve a study that
        # asks for one
        assert (
            cache.lookup(key_of(study, run_id), scenario, replay=True) is None
        )


# --------------------------------------------------------------------------
# calibration
# --------------------------------------------------------------------------


def small_calibration(folder):
    """One parameter, one trial, no polish: three 1 s evaluations (the
    nominal point and the two central-difference probes)."""
    data = {
        "name": "cached",
        "scenario": {
            "terrain": "flat",
            "duration_s": 1.0,
            "drive": {"start_s": 0.2},
            "speed_m_s": 3.0,
            "metrics_start_s": 0.2,
            "log_period_s": 0.01,
        },
        "parameters": {
            "drive.acceleration_m_s2": {"min": 1.0, "max": 3.0, "nominal": 2.0}
        },
        "targets": {
            "metrics": {
                "pitch_rate_rms_deg_s": {"value": 1.0, "tolerance": 0.5}
            }
        },
        "optimizer": {"trials": 1, "batch": 1, "seed": 1, "startup_trials": 1},
        "sensitivity": {"step": 0.1, "refine": 0},
    }
    path = folder / "calibration.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_a_second_calibration_recomputes_nothing(tmp_path, monkeypatch):
    path = small_calibration(tmp_path)
    calibration = load_calibration(path)
    cache = tmp_path / "cache"
    first = run_calibration(
        calibration, tmp_path / "first", workers=2, progress=False, cache=cache
    )
    assert (first.simulated, first.reused) == (3, 0)
    assert len(entries(cache)) == 3

    forbid_simulation(monkeypatch)
    second = run_calibration(
        calibration,
        tmp_path / "second",
        workers=2,
        progress=False,
        cache=cache,
    )
    assert (second.simulated, second.reused) == (0, 3)
    for name in ("history.csv", "best_scenario.yaml"):
        assert (tmp_path / "second" / name).read_bytes() == (
            tmp_path / "first" / name
        ).read_bytes()
    assert (
        json.loads((tmp_path / "second" / "calibration.json").read_text())[
            "reused_from_cache"
        ]
        == 3
    )
    assert (
        "reused 3 from the run cache"
        in (tmp_path / "second" / "report.md").read_text()
    )

    monkeypatch.undo()
    cli = run_cli(
        "calibrate",
        str(path),
        "--out",
        str(tmp_path / "third"),
        "--cache-dir",
        str(cache),
        "--no-progress",
    )
    assert cli.returncode == 0, cli.stderr
    assert (
        "3 evaluations (0 simulated, 3 reused from cache, 0 failed)"
        in cli.stdout
    )


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------

STUDY = (
    "name: s\nruns:\n  - id: a\n    scenario: {terrain: flat, "
    "duration_s: 0.4}\n"
)


@pytest.mark.parametrize("command", ["study", "calibrate"])
@pytest.mark.parametrize("case", ["file", "both", "env"])
def test_a_bad_cache_dir_is_one_line_and_exit_2(
    command, case, tmp_path, capsys, monkeypatch
):
    spec = (
        write(tmp_path, STUDY, "st.yaml")
        if command == "study"
        else small_calibration(tmp_path)
    )
    taken = write(tmp_path, "x", "taken")
    argv = [command, str(spec), "--out", str(tmp_path / "out")]
    if case == "file":
        argv += ["--cache-dir", str(taken)]
        words = "command line: --cache-dir: "
    elif case == "both":
        argv += ["--cache-dir", str(tmp_path / "c"), "--no-cache"]
        words = "choose one"
    else:
        monkeypatch.setenv(RUN_CACHE_ENV, str(taken / "runs"))
        words = f"{RUN_CACHE_ENV}: run cache: "
    before = sorted(tmp_path.rglob("*"))
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("sprayer-drake: error: ") and words in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(tmp_path.rglob("*")) == before, "something was written"
