"""Sweeps: definitions and their errors, ids, the Dask executor (same
metrics as local processes, a killed worker), the sensitivity and trade-off
sections of the report, the progress line.

Every simulated run here is at most 0.6 s on flat ground."""

import json
from pathlib import Path

import pytest
import yaml
from cli_helpers import assert_study_rejected, run_cli, write

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.paths import data_dir
from sprayer_drake.study import backends
from sprayer_drake.study.backends import WorkerLost
from sprayer_drake.study.progress import Progress
from sprayer_drake.study.runner import RunOutcome, _run_tasks, run_study
from sprayer_drake.study.spec import load_study, study_from_dict
from sprayer_drake.study.sweep import point_id
from sprayer_drake.study.worker import KILL_ONCE_ENV, Task

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

COMFORT_VS_BOOM = data_dir("studies") / "comfort_vs_boom.yaml"

GRID = """\
name: g
defaults: {terrain: flat, duration_s: 0.4}
sweep:
  id: damp
  design: grid
  parameters:
    air_spring.damping_rebound_N_s_m: [12000, 16000, 20000]
"""


def sweep_study(sweep: dict, **extra) -> dict:
    return {
        "name": "t",
        "defaults": {"terrain": "flat", "duration_s": 0.4},
        "sweep": sweep,
        **extra,
    }


# --------------------------------------------------------------------------
# definitions (no simulation)
# --------------------------------------------------------------------------


def test_grid_list_and_sampled_designs():
    grid = study_from_dict(
        sweep_study(
            {
                "id": "g",
                "design": "grid",
                "parameters": {
                    "speed_m_s": [4.0, 5.0],
                    "boom_controller.lift.kp_1_s": {
                        "start": 1,
                        "stop": 100,
                        "num": 3,
                        "scale": "log",
                    },
                },
            }
        )
    )
    assert len(grid.runs) == 6
    assert sorted(
        {r.scenario.boom_controller.lift.kp_1_s for r in grid.runs}
    ) == pytest.approx([1, 10, 100])
    assert {r.scenario.terrain for r in grid.runs} == {"flat"}

    listed = study_from_dict(
        sweep_study(
            {
                "id": "l",
                "design": "list",
                "scenario": {"boom_control": False},
                "parameters": {
                    "speed_m_s": [4.0, 5.0],
                    "terrain": ["flat", "single_ramp"],
                },
            }
        )
    )
    assert [
        (r.scenario.speed_m_s, r.scenario.terrain, r.scenario.boom_control)
        for r in listed.runs
    ] == [(4.0, "flat", False), (5.0, "single_ramp", False)]

    sobol = study_from_dict(
        sweep_study(
            {
                "id": "s",
                "design": "sobol",
                "samples": 4,
                "seed": 7,
                "parameters": {
                    "speed_m_s": {"min": 4, "max": 6},
                    "air_spring.damping_rebound_N_s_m": {
                        "min": 8000,
                        "max": 32000,
                    },
                },
            }
        )
    )
    assert len(sobol.sweep.points) == 4 * (2 + 2)
    assert all(4 <= r.scenario.speed_m_s <= 6 for r in sobol.runs)
    again = study_from_dict(
        sweep_study(
            {
                "id": "s",
                "design": "sobol",
                "samples": 4,
                "seed": 7,
                "parameters": {
                    "speed_m_s": {"min": 4, "max": 6},
                    "air_spring.damping_rebound_N_s_m": {
                        "min": 8000,
                        "max": 32000,
                    },
                },
            }
        )
    )
    assert again.run_ids == sobol.run_ids  # seeded: reproducible

    lhs = study_from_dict(
        sweep_study(
            {
                "id": "h",
                "design": "lhs",
                "samples": 5,
                "seed": 1,
                "parameters": {"sensors.noise_seed": {"min": 0, "max": 100}},
            }
        )
    )
    assert len(lhs.sweep.points) == 5
    assert all(
        isinstance(r.scenario.sensors.noise_seed, int) for r in lhs.runs
    )


def test_ids_are_safe_stable_and_shared_by_equal_points():
    long_paths = [
        "air_spring.damping_rebound_N_s_m",
        "boom_controller.lift.kp_1_s",
        "speed_m_s",
        "trajopt.cab_acceleration_weight",
        "terrain",
    ]
    values = {
        "air_spring.damping_rebound_N_s_m": 12345.678,
        "boom_controller.lift.kp_1_s": 1.5,
        "speed_m_s": 5.36,
        "trajopt.cab_acceleration_weight": 1e5,
        "terrain": "iso8608:D:seed=3",
    }
    a = point_id("a_long_prefix_here", long_paths, values)
    assert len(a) <= 64 and a.startswith("a_long_prefix_here_")
    assert point_id("a_long_prefix_here", long_paths, dict(values)) == a
    assert (
        point_id(
            "a_long_prefix_here", long_paths, dict(values, speed_m_s=5.37)
        )
        != a
    )
    study = study_from_dict(
        sweep_study(
            {
                "id": "w",
                "design": "list",
                "parameters": {"speed_m_s": [4.0, 5.0, 4.0]},
            }
        )
    )
    assert len(study.sweep.points) == 3 and len(study.runs) == 2
    assert study.sweep.ids[0] == study.sweep.ids[2]
    assert study.runs[0].id.startswith("w_speed-4_")
    data = study.to_dict()
    json.dumps(data)
    assert data["runs"][0]["sweep"] == {"speed_m_s": 4.0}
    assert [p["id"] for p in data["sweep"]["points"]] == study.sweep.ids


BAD = [
    (
        {
            "id": "x",
            "design": "grid",
            "parameters": {"air_spring.dampnig": [1.0]},
        },
        "sweep.parameters.air_spring.dampnig: not a scenario field "
        "(air_spring has: ",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"speed": [1.0]}},
        "sweep.parameters.speed: not a scenario field",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"air_spring": [1.0]}},
        "sweep.parameters.air_spring: is a group of fields",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"speed_m_s": []}},
        "sweep.parameters.speed_m_s: is empty",
    ),
    (
        {
            "id": "x",
            "design": "grid",
            "parameters": {"speed_m_s": {"start": 4, "stop": 5, "num": 0}},
        },
        "sweep.parameters.speed_m_s.num: empty range: must be >= 1, got 0",
    ),
    (
        {
            "id": "x",
            "design": "sobol",
            "samples": 0,
            "parameters": {"speed_m_s": {"min": 4, "max": 5}},
        },
        "sweep.samples: must be >= 1, got 0",
    ),
    (
        {
            "id": "x",
            "design": "lhs",
            "parameters": {"speed_m_s": {"min": 4, "max": 5}},
        },
        "sweep.samples: missing",
    ),
    (
        {
            "id": "x",
            "design": "sobol",
            "samples": 6,
            "parameters": {"speed_m_s": {"min": 4, "max": 5}},
        },
        "sweep.samples: must be a power of two",
    ),
    (
        {
            "id": "x",
            "design": "sobol",
            "samples": 4,
            "parameters": {"speed_m_s": {"min": 5, "max": 5}},
        },
        "sweep.parameters.speed_m_s: empty range: min (5) must be < max (5)",
    ),
    (
        {
            "id": "x",
            "design": "lhs",
            "samples": 4,
            "parameters": {"terrain": {"min": 0, "max": 1}},
        },
        "sweep.parameters.terrain: a sampled design needs a numeric field",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"speed_m_s": [4, 20]}},
        "sweep.parameters.speed_m_s: value 20.0 (point 1, run x_speed-20_",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"terrain": ["moon"]}},
        "sweep.parameters.terrain: value 'moon' (point 0, run ",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {"speed_m_s": ["fast"]}},
        "sweep.parameters.speed_m_s[0]: expected a finite number",
    ),
    (
        {
            "id": "x",
            "design": "list",
            "parameters": {"speed_m_s": [4, 5], "terrain": ["flat"]},
        },
        "sweep.parameters: design list zips the value lists",
    ),
    (
        {"id": "x", "design": "sweepy", "parameters": {"speed_m_s": [4]}},
        "sweep.design: must be one of grid, list, sobol, lhs",
    ),
    (
        {
            "id": "x",
            "design": "grid",
            "seed": 3,
            "parameters": {"speed_m_s": [4]},
        },
        "sweep.seed: only for the sampled designs",
    ),
    (
        {"id": "x", "design": "grid", "parameters": {}},
        "sweep.parameters: is empty",
    ),
    (
        {
            "id": "x",
            "design": "grid",
            "parameters": {"speed_m_s": [4]},
            "step": 1,
        },
        "sweep.step: unknown field",
    ),
    (
        {"id": "../x", "design": "grid", "parameters": {"speed_m_s": [4]}},
        "sweep.id: '../x' is not a short folder-name prefix",
    ),
    (
        {
            "id": "w",
            "design": "grid",
            "scenario": {"suspension": "trajopt_replay"},
            "parameters": {"speed_m_s": [4]},
        },
        "sweep.id: 'w_speed-4_",
    ),
    (
        {
            "id": "x",
            "design": "grid",
            "scenario": {"dampnig": 1},
            "parameters": {"speed_m_s": [4]},
        },
        "sweep.scenario.dampnig: unknown field",
    ),
]


@pytest.mark.parametrize("sweep, words", BAD)
def test_bad_sweeps_name_file_and_field(tmp_path, sweep, words):
    path = write(tmp_path, yaml.safe_dump(sweep_study(sweep)))
    with pytest.raises(InputError) as info:
        load_study(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    assert words in message, message
    assert "\n" not in message


@pytest.mark.parametrize("index", [0, 10])
def test_cli_bad_sweep_exits_2_and_writes_nothing(tmp_path, index):
    sweep, words = BAD[index]
    path = write(tmp_path, yaml.safe_dump(sweep_study(sweep)))
    assert_study_rejected(path, tmp_path / "out", words)


def test_cli_bad_scheduler_exits_2(tmp_path):
    path = write(tmp_path, GRID)
    out = tmp_path / "out"
    result = run_cli(
        "study", str(path), "--out", str(out), "--scheduler", "localhost:8786"
    )
    assert result.returncode == 2
    assert (
        "--scheduler: expected an address like tcp://HOST:PORT"
        in result.stderr
    )
    assert not out.exists()


def test_shipped_comfort_vs_boom_study():
    study = load_study(COMFORT_VS_BOOM)
    replays = [r for r in study.runs if r.sweep_values is not None]
    assert len(replays) >= 5
    assert all(
        "replay" in r.id
        and r.scenario.suspension == "trajopt_replay"
        and r.scenario.terrain == "aggressive"
        and r.scenario.speed_m_s == 5.36
        for r in replays
    )
    weights = [r.scenario.trajopt.cab_acceleration_weight for r in replays]
    assert weights[0] == 0 and max(weights) >= 1e4
    assert {
        r.scenario.suspension for r in study.runs if r.sweep_values is None
    } == {"baseline", "optimized"}


# --------------------------------------------------------------------------
# the runner's retry and progress (no simulation)
# --------------------------------------------------------------------------


class _DeadFuture:
    def done(self):
        return True


class _AlwaysDying:
    """A backend whose worker dies on every run."""

    workers = 2

    def __init__(self):
        self.submitted = []

    def submit(self, task):
        self.submitted.append((task.run_id, task.attempt))
        return _DeadFuture()

    @staticmethod
    def result(future):
        raise WorkerLost("the worker died")

    @staticmethod
    def events_now():
        return iter(())

    def close(self):
        pass

    abort = close


def test_a_run_whose_worker_dies_twice_is_failed(tmp_path):
    study = load_study(write(tmp_path, GRID))
    run = study.runs[0]
    folder = tmp_path / "runs" / run.id
    folder.mkdir(parents=True)
    outcomes = {run.id: RunOutcome(run.id, "pending")}
    backend = _AlwaysDying()
    _run_tasks(
        study,
        [
            Task(
                run.id,
                run.scenario_input,
                study.source,
                str(folder),
                study.name,
            )
        ],
        backend,
        outcomes,
        False,
        {run.id: 0.4},
    )
    assert backend.submitted == [(run.id, 1), (run.id, 2)]
    assert outcomes[run.id].status == "failed"
    failed = json.loads((folder / "failed.json").read_text())
    assert failed["error_type"] == "WorkerLost" and failed["attempt"] == 2
    assert "the worker died, on each of 2 attempts" in failed["error"]


def test_progress_lines_show_done_running_failed_and_time_left(capsys):
    bars = Progress("lines", 3, 2, "p", {"a": 1.0, "b": 1.0, "c": 2.0})
    bars.submitted("a")
    bars.submitted("b")
    assert bars.status() == (
        "0/3 done, 2 running, 0 failed, estimating time left"
    )
    bars.finish("a", "a: done", ok=True)
    bars.finish("b", "b: FAILED", ok=False)
    line = capsys.readouterr().err.splitlines()[-1]
    assert line.startswith("[1/3 done, 0 running, 1 failed, ~")
    assert "left] b: FAILED" in line
    assert bars.eta_s() > 0


# --------------------------------------------------------------------------
# local processes vs Dask, a killed worker (0.4 s flat runs)
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_grid(tmp_path_factory):
    folder = tmp_path_factory.mktemp("grid")
    study = load_study(write(folder, GRID))
    out = folder / "local"
    result = run_study(study, out, workers=2, progress=False, report=False)
    assert result.exit_code == 0
    return study, out


def _same_metrics(study, a: Path, b: Path):
    for run_id in study.run_ids:
        assert (a / "runs" / run_id / "metrics.json").read_bytes() == (
            b / "runs" / run_id / "metrics.json"
        ).read_bytes(), run_id
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()


def test_dask_local_cluster_gives_identical_metrics(local_grid, tmp_path):
    study, local = local_grid
    assert len(study.runs) == 3
    out = tmp_path / "dask"
    result = run_study(
        study, out, workers=2, progress=False, report=False, executor="dask"
    )
    assert result.exit_code == 0
    assert {o.status for o in result.outcomes.values()} == {"done"}
    _same_metrics(study, local, out)
    # resume works the same on Dask: nothing left to do
    again = run_study(
        study,
        out,
        workers=2,
        resume=True,
        progress=False,
        report=False,
        executor="dask",
    )
    assert {o.status for o in again.outcomes.values()} == {"resumed"}
    _same_metrics(study, local, out)


def test_killed_dask_worker_loses_only_its_run(
    local_grid, tmp_path, monkeypatch
):
    """The worker that starts the second run SIGKILLs itself (once): the
    sweep completes, that run is retried and succeeds, the others ran once,
    and the metrics equal the local backend's."""
    study, local = local_grid
    victim = study.run_ids[1]
    marker = tmp_path / "killed.marker"
    monkeypatch.setenv(KILL_ONCE_ENV, f"{victim}:{marker}")
    out = tmp_path / "dask_killed"
    result = run_study(
        study, out, workers=2, progress=False, report=False, executor="dask"
    )
    assert marker.is_file(), "the fault was not injected"
    assert result.exit_code == 0
    assert {o.status for o in result.outcomes.values()} == {"done"}
    attempts = {
        run_id: json.loads((out / "runs" / run_id / "run.json").read_text())[
            "attempt"
        ]
        for run_id in study.run_ids
    }
    assert attempts == {
        run_id: 2 if run_id == victim else 1 for run_id in study.run_ids
    }
    _same_metrics(study, local, out)


# --------------------------------------------------------------------------
# the report: Sobol' indices, the Pareto front (0.4-0.6 s flat runs)
# --------------------------------------------------------------------------


def test_report_has_sobol_table_and_figure(tmp_path):
    study = load_study(
        write(
            tmp_path,
            """\
name: sens
defaults: {terrain: flat, duration_s: 0.4}
sweep:
  id: sens
  design: sobol
  samples: 2
  seed: 1
  parameters:
    air_spring.damping_rebound_N_s_m: {min: 8000, max: 32000}
""",
        )
    )
    assert len(study.sweep.points) == 6 and len(study.runs) == 4  # AB == B
    out = tmp_path / "out"
    result = run_study(study, out, workers=2, progress=False)
    assert result.exit_code == 0
    md = (out / "report.md").read_text()
    assert "## Sensitivity: Sobol' indices" in md
    section = md.split("## Sensitivity: Sobol' indices")[1].split("\n## ")[0]
    assert "| metric | parameter | S1 ± CI | ST ± CI | note |" in section
    assert (
        "| boom_height_std_mm | air_spring.damping_rebound_N_s_m | " in section
    )
    assert "(figures/sobol__sens.png)" in section
    assert (out / "figures" / "sobol__sens.png").is_file()
    assert "## Comfort against boom stability: the Pareto front" in md
    assert (out / "figures" / "tradeoff__sens.png").is_file()


def test_comfort_vs_boom_shortened_runs_and_has_the_pareto_figure(tmp_path):
    """The shipped trade-off study, shortened: flat, 0.6 s, 3 weights."""
    data = yaml.safe_load(COMFORT_VS_BOOM.read_text())
    data["defaults"].update(terrain="flat", duration_s=0.6)
    data["sweep"]["parameters"]["trajopt.cab_acceleration_weight"] = [
        0,
        100,
        10000,
    ]
    path = write(tmp_path, yaml.safe_dump(data))
    study = load_study(path)
    assert len(study.runs) == 5
    out = tmp_path / "out"
    result = run_study(study, out, workers=2, progress=False)
    assert result.exit_code == 0, [o.error for o in result.outcomes.values()]
    md = (out / "report.md").read_text()
    section = md.split("## Comfort against boom stability: the Pareto front")[
        1
    ].split("\n## ")[0]
    assert "(figures/tradeoff__replay_cabw.png)" in section
    assert "Pareto front for iso2631_av_m_s2: " in section
    assert "Pareto front for rms_accel_comfort_m_s2: " in section
    assert (out / "figures" / "tradeoff__replay_cabw.png").is_file()
    assert (out / "figures" / "sweep_metrics__replay_cabw.png").is_file()
    assert "baseline_aggressive is " in md and "optimized_aggressive is " in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html


def test_existing_scheduler_gives_identical_metrics(local_grid, tmp_path):
    """--scheduler: a cluster started outside the study (here a
    LocalCluster in this process)."""
    import logging

    from distributed import LocalCluster

    study, local = local_grid
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        memory_limit=0,
        silence_logs=logging.CRITICAL,
    ) as cluster:
        out = tmp_path / "external"
        result = run_study(
            study,
            out,
            progress=False,
            report=False,
            executor="dask",
            scheduler=cluster.scheduler_address,
        )
    assert result.exit_code == 0
    _same_metrics(study, local, out)


def test_unreachable_scheduler_is_bad_input_and_writes_nothing(
    tmp_path, monkeypatch
):
    monkeypatch.setattr(backends, "SCHEDULER_TIMEOUT_S", 1.0)
    study = load_study(write(tmp_path, GRID))
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        run_study(
            study,
            out,
            progress=False,
            executor="dask",
            scheduler="tcp://127.0.0.1:9",
        )
    message = str(info.value)
    assert (
        message.startswith(
            "command line: --scheduler: cannot reach the "
            "Dask scheduler "
            "'tcp://127.0.0.1:9'"
        )
        and "\n" not in message
    )
    assert not out.exists()
