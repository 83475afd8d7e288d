"""Malformed inputs, one per class, as a new user would give them: every one
exits 2 within 5 s with a message of at most 5 lines naming what is wrong,
no traceback, and nothing written.

Each case is run in-process through the command line's ``main`` (the same
code path as ``sprayer-drake``, without a new interpreter per case)."""

import os
import threading
import time

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.cli.main import main

UTF16 = "x0_m: 0\n".encode("utf-16")
RANDOM_BYTES = bytes(
    np.random.default_rng(3).integers(0, 256, 400, dtype=np.uint8)
)
HEIGHTMAP = "# x0_m: -10\n# y0_m: -6\n# dx_m: 1\n# dy_m: 1\n"


def rows(n_y=13, n_x=200, value="0.0"):
    return "\n".join(",".join([value] * n_x) for _ in range(n_y)) + "\n"


def write(folder, name, content):
    path = folder / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return str(path)


def finished_run(folder, run_id):
    """A run folder that looks finished (valid files, no simulation)."""
    run = folder / "runs" / run_id
    run.mkdir(parents=True)
    pd.DataFrame({"time_s": [0.0, 0.1]}).to_parquet(run / "log.parquet")
    (run / "metrics.json").write_text("{}")
    (run / "run.json").write_text('{"scenario": {}}')


STUDY = (
    "name: s\nruns:\n  - id: a\n"
    "    scenario: {terrain: flat, duration_s: 0.4}\n"
)

# (id, build(tmp) -> argv, words expected in the message)
CASES = [
    # ---- simulate options
    (
        "duration-zero",
        lambda d: ["simulate", "--duration", "0"],
        "duration_s: must be a positive",
    ),
    (
        "duration-negative",
        lambda d: ["simulate", "--duration", "-3"],
        "duration_s: must be a positive",
    ),
    (
        "duration-word",
        lambda d: ["simulate", "--duration", "soon"],
        "invalid float value",
    ),
    (
        "duration-nan",
        lambda d: ["simulate", "--duration", "nan"],
        "duration_s: must be a positive",
    ),
    (
        "duration-inf",
        lambda d: ["simulate", "--duration", "inf"],
        "duration_s: must be a positive",
    ),
    (
        "speed-zero",
        lambda d: ["simulate", "--speed", "0"],
        "speed_m_s: must be a set speed",
    ),
    (
        "speed-huge",
        lambda d: ["simulate", "--speed", "100"],
        "speed_m_s: must be a set speed",
    ),
    (
        "step-zero",
        lambda d: ["simulate", "--time-step", "0"],
        "plant.time_step: must be > 0",
    ),
    (
        "log-period-not-multiple",
        lambda d: ["simulate", "--log-period", "0.003"],
        "log_period_s: must be a whole multiple",
    ),
    (
        "boom-target-high",
        lambda d: ["simulate", "--boom-target", "10"],
        "boom_target_height_m: must lie in",
    ),
    (
        "contact-model",
        lambda d: ["simulate", "--contact-model", "rigid"],
        "invalid choice",
    ),
    (
        "suspension",
        lambda d: ["simulate", "--suspension", "magic"],
        "suspension: must be one of",
    ),
    (
        "terrain-unknown",
        lambda d: ["simulate", "--terrain", "moon"],
        "unknown terrain 'moon'",
    ),
    (
        "iso-class",
        lambda d: ["simulate", "--terrain", "iso8608:Z"],
        "class must be one of A-H",
    ),
    (
        "iso-seed",
        lambda d: ["simulate", "--terrain", "iso8608:C:seed=-1"],
        "seed must be >= 0",
    ),
    (
        "iso-option",
        lambda d: ["simulate", "--terrain", "iso8608:C:sead=1"],
        "unknown ISO 8608 option",
    ),
    (
        "aggressive-dx",
        lambda d: ["simulate", "--terrain", "aggressive:dx=0"],
        "dx must lie in [0.05, 5] m",
    ),
    (
        "aggressive-option",
        lambda d: ["simulate", "--terrain", "aggressive:dz=1"],
        "unknown aggressive option",
    ),
    (
        "terrain-file-missing",
        lambda d: ["simulate", "--terrain", str(d / "no.yaml")],
        "terrain file does not exist",
    ),
    (
        "misspelt-option",
        lambda d: ["simulate", "--terrian", "flat"],
        "did you mean '--terrain'?",
    ),
    ("misspelt-command", lambda d: ["simulat"], "did you mean 'simulate'?"),
    ("no-out", lambda d: ["simulate", "--terrain", "flat"], "required: --out"),
    (
        "run-past-the-terrain",
        lambda d: ["simulate", "--terrain", "aggressive", "--duration", "200"],
        "does not cover the run's path",
    ),
    # ---- scenario files
    (
        "scenario-list",
        lambda d: ["simulate", "--scenario", write(d, "s.yaml", "- a\n- b\n")],
        "a scenario file is a mapping",
    ),
    (
        "scenario-string",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "just words\n"),
        ],
        "a scenario file is a mapping",
    ),
    (
        "scenario-number",
        lambda d: ["simulate", "--scenario", write(d, "s.yaml", "42\n")],
        "a scenario file is a mapping",
    ),
    (
        "scenario-syntax",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "terrain: flat\nduration_s: [1\n"),
        ],
        "not valid YAML (line",
    ),
    (
        "scenario-duplicate-key",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "terrain: flat\nterrain: flat\n"),
        ],
        "given twice",
    ),
    (
        "scenario-binary",
        lambda d: ["simulate", "--scenario", write(d, "s.yaml", RANDOM_BYTES)],
        "UTF-8 text",
    ),
    (
        "scenario-utf16",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "terrain: flat\n".encode("utf-16")),
        ],
        "UTF-8 text",
    ),
    (
        "scenario-folder",
        lambda d: ["simulate", "--scenario", str(d)],
        "is a folder",
    ),
    (
        "scenario-device",
        lambda d: ["simulate", "--scenario", "/dev/null"],
        "is not a regular file (a device or a socket)",
    ),
    (
        "scenario-missing",
        lambda d: ["simulate", "--scenario", str(d / "none.yaml")],
        "scenario file does not exist",
    ),
    (
        "scenario-unknown-field",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "duraton_s: 3\n"),
        ],
        "did you mean 'duration_s'?",
    ),
    (
        "scenario-unknown-nested",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "plant: {time_stp: 0.002}\n"),
        ],
        "plant.time_stp: unknown field",
    ),
    (
        "scenario-bool-number",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "duration_s: true\n"),
        ],
        "duration_s: expected a number, got True",
    ),
    (
        "scenario-bool-nested",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "plant: {time_step: yes}\n"),
        ],
        "plant.time_step: expected a number",
    ),
    (
        "scenario-string-number",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "speed_m_s: fast\n"),
        ],
        "speed_m_s: expected a number",
    ),
    (
        "scenario-group-not-mapping",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "air_spring: 5\n"),
        ],
        "air_spring: expected a mapping",
    ),
    (
        "scenario-int-field-float",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "sensors: {noise_seed: 1.5}\n"),
        ],
        "sensors.noise_seed: expected a whole number",
    ),
    (
        "scenario-negative-seed",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "sensors: {noise_seed: -1}\n"),
        ],
        "sensors.noise_seed: must be >= 0",
    ),
    (
        "scenario-bool-string",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "boom_control: 'on'\n"),
        ],
        "boom_control: expected true or false",
    ),
    (
        "scenario-sensor-list",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "sensors: {positions_y_m: [1]}\n"),
        ],
        "sensors.positions_y_m: expected a mapping",
    ),
    (
        "scenario-sensor-off-boom",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "sensors: {positions_y_m: {R_outer: 40}}\n"),
        ],
        "outside the right boom",
    ),
    (
        "scenario-unknown-sensor",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "sensors: {positions_y_m: {X: 1}}\n"),
        ],
        "unknown sensor",
    ),
    (
        "scenario-stop-stiffness",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "hard_stop: {stiffness_N_m: -1}\n"),
        ],
        "hard_stop.stiffness_N_m: must be > 0",
    ),
    (
        "scenario-active-bandwidth",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\nactive: {actuator: {bandwidth_Hz: -5}}\n",
            ),
        ],
        "active.actuator.bandwidth_Hz: must be > 0",
    ),
    (
        "scenario-active-delay",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\nactive: {actuator: {delay_s: 0.015}}\n",
            ),
        ],
        "active.actuator.delay_s: must be >= 0 and a whole number of control "
        "periods",
    ),
    (
        "scenario-active-period",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\nplant: {time_step: 0.004}\n"
                "log_period_s: 0.004\n",
            ),
        ],
        "active.actuator.control_period_s: must be a whole multiple of "
        "plant.time_step",
    ),
    (
        "scenario-active-flow",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\nactive: {actuator: {flow_max_m3_s: 0}}\n",
            ),
        ],
        "active.actuator.flow_max_m3_s: must be > 0",
    ),
    (
        "scenario-active-power",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\n"
                "active: {actuator: {pump_power_max_W: -1}}\n",
            ),
        ],
        "active.actuator.pump_power_max_W: must be > 0",
    ),
    (
        "scenario-active-controller",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "suspension: active\nactive: {control: {controller: mpc}}\n",
            ),
        ],
        "active.control.controller: must be one of",
    ),
    (
        "scenario-boom-contact-stiffness",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "boom_contact: {stiffness_N_m: 0}\n"),
        ],
        "boom_contact.stiffness_N_m: must be > 0",
    ),
    (
        "scenario-breakaway-torque",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "breakaway: {breakout_torque_N_m: -5}\n"),
        ],
        "breakaway.breakout_torque_N_m: must be > 0",
    ),
    (
        "cli-boom-ground-contact",
        lambda d: [
            "simulate",
            "--boom-ground-contact",
            "maybe",
            "--out",
            str(d / "o"),
        ],
        "--boom-ground-contact",
    ),
    (
        "scenario-polytropic",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "air_spring: {polytropic_exponent: 3}\n"),
        ],
        "air_spring.polytropic_exponent: must lie in",
    ),
    (
        "scenario-equilibrium",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "optimization: {equilibrium_m: 0}\n"),
        ],
        "optimization.equilibrium_m: must be > 0",
    ),
    (
        "scenario-model-missing",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", f"model_url: {d}/no.sdf\n"),
        ],
        "SDF model file does not exist",
    ),
    (
        "scenario-model-package",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "model_url: package://nope/x.sdf\n"),
        ],
        "unknown package 'nope'",
    ),
    (
        "scenario-solver",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "trajopt: {solver: gurobi}\n"),
        ],
        "trajopt.solver: must be one of",
    ),
    (
        "scenario-terrace",
        lambda d: [
            "simulate",
            "--scenario",
            write(
                d,
                "s.yaml",
                "aggressive_terrain: {first_terrace: {crest_length_m: 0}}\n",
            ),
        ],
        "aggressive_terrain.first_terrace.crest_length_m: must be > 0",
    ),
    (
        "scenario-is-a-study",
        lambda d: ["simulate", "--scenario", write(d, "s.yaml", STUDY)],
        "is a study file",
    ),
    (
        "scenario-is-a-calibration",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "name: c\nparameters: {}\ntargets: {}\n"),
        ],
        "is a calibration file",
    ),
    (
        "scenario-setpoint-hold",
        lambda d: [
            "simulate",
            "--scenario",
            write(d, "s.yaml", "boom_controller: {setpoint_hold: linear}\n"),
        ],
        "boom_controller.setpoint_hold: must be one of",
    ),
    # ---- terrain files
    (
        "terrain-no-kind",
        lambda d: ["simulate", "--terrain", write(d, "t.yaml", "class: D\n")],
        "a mapping with a 'kind'",
    ),
    (
        "terrain-kind",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "t.yaml", "kind: lunar\n"),
        ],
        "unknown kind 'lunar'",
    ),
    (
        "terrain-iso-class",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "t.yaml", "kind: iso8608\n"),
        ],
        "needs a class",
    ),
    (
        "terrain-iso-length",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "t.yaml", "kind: iso8608\nclass: C\nlength_m: -5\n"),
        ],
        "length_m: must be a number of metres in (0, 2000]",
    ),
    (
        "terrain-heightmap-file",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "t.yaml", "kind: heightmap\nfile: none.csv\n"),
        ],
        "heightmap file does not exist",
    ),
    (
        "terrain-aggressive-field",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "t.yaml", "kind: aggressive\nterraces: 3\n"),
        ],
        "unknown field for kind aggressive",
    ),
    (
        "terrain-yaml-binary",
        lambda d: ["simulate", "--terrain", write(d, "t.yaml", RANDOM_BYTES)],
        "UTF-8 text",
    ),
    (
        "heightmap-no-header",
        lambda d: ["simulate", "--terrain", write(d, "h.csv", rows())],
        "header lacks",
    ),
    (
        "heightmap-ragged",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", HEIGHTMAP + "0,0,0\n0,0\n"),
        ],
        "ragged row",
    ),
    (
        "heightmap-nan",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", HEIGHTMAP + "0,nan\n0,0\n"),
        ],
        "NaN or infinite height",
    ),
    (
        "heightmap-words",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", HEIGHTMAP + "0,a\n0,0\n"),
        ],
        "not a comma-separated row",
    ),
    (
        "heightmap-dx",
        lambda d: [
            "simulate",
            "--terrain",
            write(
                d, "h.csv", HEIGHTMAP.replace("dx_m: 1", "dx_m: 0") + rows()
            ),
        ],
        "dx_m and dy_m must be > 0",
    ),
    (
        "heightmap-one-row",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", HEIGHTMAP + "0,0,0\n"),
        ],
        "at least 2 rows",
    ),
    (
        "heightmap-header-word",
        lambda d: [
            "simulate",
            "--terrain",
            write(
                d, "h.csv", HEIGHTMAP.replace("dy_m: 1", "dy_m: one") + rows()
            ),
        ],
        "header dy_m is not a number",
    ),
    (
        "heightmap-binary",
        lambda d: ["simulate", "--terrain", write(d, "h.csv", RANDOM_BYTES)],
        "UTF-8 text",
    ),
    (
        "heightmap-utf16",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", (HEIGHTMAP + rows()).encode("utf-16")),
        ],
        "UTF-8 text",
    ),
    (
        "heightmap-too-short",
        lambda d: [
            "simulate",
            "--terrain",
            write(d, "h.csv", HEIGHTMAP + rows(n_x=40)),
            "--speed",
            "8",
            "--duration",
            "15",
        ],
        "does not cover the run's path",
    ),
    (
        "heightmap-misses-start",
        lambda d: [
            "simulate",
            "--terrain",
            write(
                d,
                "h.csv",
                HEIGHTMAP.replace("x0_m: -10", "x0_m: 100") + rows(),
            ),
        ],
        "does not cover the run's path",
    ),
    # ---- study files
    (
        "study-retained-unknown",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nruns:\n  - id: b\n  - id: a\n"
                "    scenario: {suspension: active}\nretained:\n"
                "  - {baseline: b, ideal: x, runs: [a]}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "retained[0].ideal: 'x' is not a run id",
    ),
    (
        "study-retained-baseline",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nruns:\n  - id: b\n"
                "    scenario: {suspension: active}\n  - id: a\n"
                "    scenario: {suspension: active}\nretained:\n"
                "  - {baseline: b, ideal: a, runs: [a]}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "must be a suspension: baseline run",
    ),
    (
        "study-list",
        lambda d: [
            "study",
            write(d, "st.yaml", "- 1\n"),
            "--out",
            str(d / "out"),
        ],
        "expected a mapping",
    ),
    (
        "study-no-name",
        lambda d: [
            "study",
            write(d, "st.yaml", "runs:\n  - id: a\n"),
            "--out",
            str(d / "out"),
        ],
        "name: missing",
    ),
    (
        "study-no-runs",
        lambda d: [
            "study",
            write(d, "st.yaml", "name: s\nruns: []\n"),
            "--out",
            str(d / "out"),
        ],
        "runs: is empty",
    ),
    (
        "study-duplicate-id",
        lambda d: [
            "study",
            write(d, "st.yaml", "name: s\nruns:\n  - id: a\n  - id: a\n"),
            "--out",
            str(d / "out"),
        ],
        "used twice",
    ),
    (
        "study-case-clash",
        lambda d: [
            "study",
            write(d, "st.yaml", "name: s\nruns:\n  - id: a\n  - id: A\n"),
            "--out",
            str(d / "out"),
        ],
        "differ in more than letter case",
    ),
    (
        "study-unsafe-id",
        lambda d: [
            "study",
            write(d, "st.yaml", "name: s\nruns:\n  - id: ../x\n"),
            "--out",
            str(d / "out"),
        ],
        "not a safe folder name",
    ),
    (
        "study-unknown-field",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY + "comparison: []\n"),
            "--out",
            str(d / "out"),
        ],
        "did you mean 'comparisons'?",
    ),
    (
        "study-comparison",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                STUDY + "comparisons:\n  - {baseline: a, variant: b}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "'b' is not a run id",
    ),
    (
        "study-paper-number",
        lambda d: [
            "study",
            write(
                d, "st.yaml", STUDY + "paper:\n  a: {max_tire_load_N: lots}\n"
            ),
            "--out",
            str(d / "out"),
        ],
        "expected a finite number",
    ),
    (
        "study-sweep-design",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\n"
                "sweep: {design: random, parameters: {speed_m_s: [1]}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "sweep.design: must be one of",
    ),
    (
        "study-sweep-field",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nsweep: {design: list, parameters: {speed: [1]}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "not a scenario field",
    ),
    (
        "study-sweep-range",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nsweep: {design: sobol, samples: 8, "
                "parameters: {speed_m_s: {min: 3, max: 3}}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "empty range",
    ),
    (
        "study-crosscheck",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                STUDY + "crosscheck:\n  - {prismatic: a, replay: a}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "must be a suspension: optimized run",
    ),
    (
        "study-validation",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                STUDY
                + (
                    "validation:\n"
                    "  - {run: a, reference: no.csv, channels: [x]}\n"
                ),
            ),
            "--out",
            str(d / "out"),
        ],
        "reference file does not exist",
    ),
    (
        "study-is-a-scenario",
        lambda d: [
            "study",
            write(d, "st.yaml", "terrain: flat\nduration_s: 3\n"),
            "--out",
            str(d / "out"),
        ],
        "is a scenario file",
    ),
    (
        "study-wall-budget",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY + "max_run_wall_s: -1\n"),
            "--out",
            str(d / "out"),
        ],
        "max_run_wall_s: must be a positive",
    ),
    (
        "study-replay-id",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nruns:\n  - id: r\n"
                "    scenario: {suspension: trajopt_replay}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "its id must contain 'replay'",
    ),
    (
        "study-run-past-the-terrain",
        lambda d: [
            "study",
            write(
                d,
                "st.yaml",
                "name: s\nruns:\n  - id: a\n"
                "    scenario: {terrain: aggressive, duration_s: 300}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "runs[0].scenario.terrain: does not cover",
    ),
    (
        "study-missing",
        lambda d: ["study", str(d / "none.yaml"), "--out", str(d / "out")],
        "study file does not exist",
    ),
    # ---- output locations
    (
        "simulate-out-is-a-file",
        lambda d: ["simulate", "--out", write(d, "taken", "x")],
        "exists and is not a folder",
    ),
    (
        "simulate-out-under-a-file",
        lambda d: (
            ["simulate", "--out", str(d / "taken" / "run")]
            if write(d, "taken", "x")
            else []
        ),
        "is a file",
    ),
    (
        "study-out-is-a-file",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY),
            "--out",
            write(d, "taken", "x"),
        ],
        "exists and is not a folder",
    ),
    (
        "study-over-finished-runs",
        lambda d: (
            finished_run(d / "out", "a"),
            ["study", write(d, "st.yaml", STUDY), "--out", str(d / "out")],
        )[1],
        "continue with --resume, or --overwrite",
    ),
    (
        "study-resume-and-overwrite",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY),
            "--out",
            str(d / "out"),
            "--resume",
            "--overwrite",
        ],
        "choose one",
    ),
    (
        "study-workers-zero",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY),
            "--out",
            str(d / "out"),
            "--workers",
            "0",
        ],
        "must be >= 1",
    ),
    (
        "study-scheduler",
        lambda d: [
            "study",
            write(d, "st.yaml", STUDY),
            "--out",
            str(d / "out"),
            "--scheduler",
            "localhost:8786",
        ],
        "expected an address like tcp://",
    ),
    (
        "terrain-show-not-png",
        lambda d: ["terrain", "show", "flat", "--out", str(d / "flat.jpg")],
        "must name a .png file",
    ),
    (
        "terrain-show-range",
        lambda d: [
            "terrain",
            "show",
            "flat",
            "--out",
            str(d / "flat.png"),
            "--x-range",
            "5",
            "1",
        ],
        "--x-range needs MIN < MAX",
    ),
    ("report-empty", lambda d: ["report", str(d)], "no runs found"),
    # ---- calibration and validation
    (
        "calibrate-parameter",
        lambda d: [
            "calibrate",
            write(
                d,
                "c.yaml",
                "name: c\nparameters: {speed: {min: 1, max: 2}}\n"
                "targets: "
                "{metrics: {max_tire_load_N: {value: 1, tolerance: 1}}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "not a scenario field",
    ),
    (
        "calibrate-bounds",
        lambda d: [
            "calibrate",
            write(
                d,
                "c.yaml",
                "name: c\nparameters: {speed_m_s: {min: 2, max: 1}}\n"
                "targets: "
                "{metrics: {max_tire_load_N: {value: 1, tolerance: 1}}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "empty bounds",
    ),
    (
        "calibrate-target",
        lambda d: [
            "calibrate",
            write(
                d,
                "c.yaml",
                "name: c\nparameters: {speed_m_s: {min: 1, max: 2}}\n"
                "targets: {metrics: {comfort: {value: 1, tolerance: 1}}}\n",
            ),
            "--out",
            str(d / "out"),
        ],
        "names no metric",
    ),
    (
        "calibrate-missing",
        lambda d: ["calibrate", str(d / "none.yaml"), "--out", str(d / "out")],
        "calibration file does not exist",
    ),
    (
        "validate-run",
        lambda d: [
            "validate",
            "--run",
            str(d / "none"),
            "--reference",
            write(d, "r.csv", "time_s,x\n0,1\n1,2\n2,3\n"),
            "--channels",
            "x",
            "--out",
            str(d / "out"),
        ],
        "run folder does not exist",
    ),
    (
        "validate-no-finished-run",
        lambda d: [
            "validate",
            "--run",
            str(d),
            "--reference",
            write(d, "r.csv", "time_s,x\n0,1\n1,2\n2,3\n"),
            "--channels",
            "x",
            "--out",
            str(d / "out"),
        ],
        "holds no finished run",
    ),
    (
        "validate-lag",
        lambda d: [
            "validate",
            "--run",
            str(d),
            "--reference",
            str(d / "r.csv"),
            "--channels",
            "x",
            "--max-lag",
            "0",
            "--out",
            str(d / "out"),
        ],
        "--max-lag: must be > 0 s",
    ),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_malformed_input_exits_2_quickly_with_a_short_message(
    case, tmp_path, capsys
):
    _, build, words = case
    argv = build(tmp_path)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    if (
        argv[:1] == ["simulate"]
        and "--out" not in argv
        and "no-out" not in case[0]
    ):
        argv = argv + ["--out", str(tmp_path / "out")]
    started = time.perf_counter()
    code = main(argv)
    elapsed = time.perf_counter() - started
    err = capsys.readouterr().err
    assert code == 2, err
    assert words in err, err
    assert err.startswith("sprayer-drake: error: ")
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 5
    after = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert after == before, "something was written"
    assert elapsed < 5.0, f"{elapsed:.1f} s to refuse"


def test_there_are_at_least_75_classes_of_malformed_input():
    assert len({c[0] for c in CASES}) == len(CASES) >= 75


def test_a_scenario_from_a_pipe_is_read(tmp_path, capsys):
    """``--scenario <(...)`` in bash is a pipe: read like a file (it used
    to be refused as "a folder"); here a bad field in it, so nothing
    runs."""
    fifo = tmp_path / "s.fifo"
    os.mkfifo(fifo)
    writer = threading.Thread(
        target=lambda: fifo.write_text("tire: {model: fiala}\n")
    )
    writer.start()
    code = main(
        ["simulate", "--scenario", str(fifo), "--out", str(tmp_path / "o")]
    )
    writer.join(timeout=10)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "tire.model: unknown model 'fiala'" in err
