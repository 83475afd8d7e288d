"""The same machine stepped by SAP (the discrete default) and by
CENIC (pydrake 1.51's error-controlled integrator of a continuous plant),
to find where the two disagree (docs/performance.md, "CENIC").

Two cases:

- ``push`` (default): standing still on flat ground, boom control on,
  boom ground contact off; the right boom tip is pushed down with
  ``--force`` [N] for 0.3 s from t = 6 s, then released; 9 s. Prints,
  before the push (t = 1-6 s), the FL corner height, FL tire load and the
  cab's lateral acceleration SD (the standing machine's shake), and the
  peaks of the right boom tilt [deg] and the chassis roll [deg] after it.
- ``aggressive``: the paper study's baseline aggressive run (5.36 m/s,
  35 s, boom contact off). Prints the headline metrics.

    python benchmarks/cenic_vs_sap.py push --integrator sap --step 0.002
    python benchmarks/cenic_vs_sap.py push --integrator cenic --hc 0.175
    python benchmarks/cenic_vs_sap.py push --integrator cenic --tire ellipsoid
    python benchmarks/cenic_vs_sap.py aggressive --integrator cenic \
        --log-period 0.0078125 --set suspension=optimized \
        --set terrain=single_ramp --set speed_m_s=4.47 --set duration_s=25

``--set`` turns the aggressive case into any of the paper study's runs
(docs/performance.md, "CENIC with a coarse log, on every paper run").

CENIC runs on the plant with ``time_step`` 0 and the regular tires'
Hunt-Crossley dissipation set to ``--hc`` [s/m] (SAP uses their
relaxation time instead); error control at ``--accuracy``, steps up to
``--max-step`` [s]. ``--hc`` applies as well to SAP's discrete stepping
with a Hunt-Crossley approximation (``--set
plant.discrete_contact_approximation=similar``, or lagged), which
separates the dissipation law from the integrator; ``--opt-hc`` sets the
optimization tires' (default: the SDF's 0.5 s/m). The log's publish
events also bound CENIC's steps, so under CENIC the log period must be
an exact binary fraction of a second (the default 1/512 s): a period
like 0.5 ms leaves sub-ulp steps between publish times and the 0.5 s
checks, and CENIC's constraints, which carry a 1/dt term, blow up on
them (Drake issue 24403; the machine is thrown through the ground within
a step).

Under CENIC the diagram builder sends the boom cylinders' desired
velocities negated, which undoes the sign of v_d in CENIC's linearization
of PD-controlled actuators (``sim/diagram.py``, ``desired_velocity_sign``;
the RunLog logs the rates the controller meant).

Every change is a scenario field (``tire.*``, ``optimization.tire.*``,
``simulator.*``, ``plant.time_step``), so any of them also works through
``sprayer-drake simulate --set`` or a study.

``--tire ellipsoid`` replaces the regular tires' compliant cylinder by a
compliant ellipsoid of the same radius and width (semi-axes 0.931, 0.931,
0.19 m) and modulus ``--tire-modulus`` [Pa] (default 1.8e7 Pa, about the
cylinder's static deflection: the corners settle at 1607.85 mm under
both integrators, against the cylinder's 1614 mm). A cylinder's pressure
field has a lateral gradient in a band at each sidewall. SAP drops one
band's faces (6.7 % of the static load; which one flips with the pose),
and CENIC's ICF contact keeps both with no stiffness
(``benchmarks/tire_patch_faces.py``). An ellipsoid's field has no such
faces, so it separates that difference from the rest (docs/performance.md,
"CENIC").
"""

import argparse
import time

import yaml

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import DriveConfig, load_scenario
from sprayer_drake.sim.actions import push_at_frame
from sprayer_drake.sim.diagram import build_diagram
from sprayer_drake.sim.simulate import run_diagram

PUSH_START_S, PUSH_END_S = 6.0, 6.3
HUNT_CROSSLEY_APPROXIMATIONS = ("lagged", "similar")
"""Discrete contact approximations that damp with Hunt-Crossley, as CENIC
does (SAP uses the relaxation time)."""


def add_tire_arguments(ap: argparse.ArgumentParser) -> None:
    """``--tire cylinder|ellipsoid`` and ``--tire-modulus`` [Pa]; read them
    back with :func:`tire_overrides`."""
    ap.add_argument(
        "--tire", choices=("cylinder", "ellipsoid"), default="cylinder"
    )
    ap.add_argument(
        "--tire-modulus",
        type=float,
        default=1.8e7,
        help="--tire ellipsoid: hydroelastic modulus [Pa]",
    )


def tire_overrides(args) -> dict:
    """The scenario overrides of ``--tire``: the regular tires made the
    ellipsoid of ``--tire-modulus`` [Pa], or none for the SDF's cylinder."""
    if args.tire != "ellipsoid":
        return {}
    return {
        "tire.shape": "ellipsoid",
        "tire.hydroelastic_modulus_Pa": args.tire_modulus,
    }


def push_right_tip(force_N: float):
    """An action: push the right boom tip down (world -z) with force_N."""
    return push_at_frame("boom_right_tip", [0.0, 0.0, -force_N])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "case", choices=("push", "aggressive"), nargs="?", default="push"
    )
    ap.add_argument("--integrator", choices=("sap", "cenic"), default="sap")
    ap.add_argument(
        "--step", type=float, default=0.002, help="SAP time step [s]"
    )
    ap.add_argument(
        "--hc",
        type=float,
        default=0.175,
        help="regular tires' Hunt-Crossley [s/m], under CENIC "
        "or a Hunt-Crossley discrete approximation (--set "
        "plant.discrete_contact_approximation=similar)",
    )
    ap.add_argument(
        "--opt-hc",
        type=float,
        default=None,
        help="the same for the optimization tires (default: "
        "the SDF's 0.5 s/m)",
    )
    ap.add_argument("--accuracy", type=float, default=1e-3)
    ap.add_argument("--max-step", type=float, default=0.01)
    ap.add_argument(
        "--log-period",
        type=float,
        default=None,
        help="[s]; default: SAP's step, or under CENIC 1/512 s "
        "(it must be an exact binary fraction)",
    )
    add_tire_arguments(ap)
    ap.add_argument(
        "--force",
        type=float,
        default=1000.0,
        help="push case: force at the right tip [N]",
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="a scenario override, e.g. "
        "air_spring.damping_rebound_N_s_m=0 (repeatable)",
    )
    args = ap.parse_args()
    if args.log_period is None:
        args.log_period = args.step if args.integrator == "sap" else 1 / 512

    if args.case == "push":
        overrides = {
            "terrain": "flat",
            "duration_s": 9.0,
            "boom_ground_contact": False,
        }
        actions = [
            (PUSH_START_S, push_right_tip(args.force)),
            (PUSH_END_S, push_right_tip(0.0)),
        ]
    else:
        overrides = {
            "terrain": "aggressive",
            "speed_m_s": 5.36,
            "duration_s": 35.0,
            "boom_ground_contact": False,
            "boom_target_height_m": 1.27,
        }
        actions = []
    overrides["log_period_s"] = args.log_period
    overrides["plant.time_step"] = args.step
    for item in args.set:
        field, _, value = item.partition("=")
        overrides[field] = yaml.safe_load(value)
    hunt_crossley = (
        args.integrator == "cenic"
        or overrides.get("plant.discrete_contact_approximation")
        in HUNT_CROSSLEY_APPROXIMATIONS
    )
    if args.opt_hc is not None and not hunt_crossley:
        ap.error(
            "--opt-hc is for CENIC or a Hunt-Crossley approximation "
            f"{HUNT_CROSSLEY_APPROXIMATIONS}: SAP damps the tires with "
            "their relaxation time"
        )
    hc = args.hc if hunt_crossley else None
    opt_hc = args.opt_hc
    overrides.update(tire_overrides(args))
    if hc is not None:
        overrides["tire.hunt_crossley_dissipation_s_m"] = hc
    if opt_hc is not None:
        overrides["optimization.tire.hunt_crossley_dissipation_s_m"] = opt_hc
    if args.integrator == "cenic":
        # the continuous plant, integrated by CENIC; the diagram builder
        # undoes CENIC's sign of v_d (sim/diagram.py, desired_velocity_sign)
        overrides.update(
            {
                "plant.time_step": 0.0,
                "simulator.integration_scheme": "cenic",
                "simulator.accuracy": args.accuracy,
                "simulator.max_step_size": args.max_step,
                "simulator.use_error_control": True,
            }
        )
    scenario = load_scenario(None, overrides)
    if args.case == "push":
        scenario.drive = DriveConfig(start_s=1e3)  # standing still
    sd = build_diagram(scenario)
    started = time.perf_counter()
    log = run_diagram(sd, actions=actions)
    wall = time.perf_counter() - started
    label = (
        f"cenic, accuracy {args.accuracy:g}"
        if args.integrator == "cenic"
        else f"sap {1e3 * args.step:g} ms"
    )
    if hc is not None:
        label += f", hc {hc:g} s/m"
    if opt_hc is not None:
        label += f", optimization tires hc {opt_hc:g} s/m"
    if args.tire == "ellipsoid":
        label += f", ellipsoid tire {args.tire_modulus:g} Pa"
    label += "".join(f", {item}" for item in args.set)
    if args.case == "push":
        before = log[(log["time_s"] >= 1.0) & (log["time_s"] < PUSH_START_S)]
        after = log[log["time_s"] >= PUSH_START_S - 0.1]
        tilt, roll = after["boom_tilt_right_deg"], after["chassis_roll_deg"]
        print(
            f"{label}: before the push (1-6 s) FL corner "
            f"{before['corner_height_FL_mm'].mean():.2f} mm, FL tire "
            f"{before['tire_fz_FL_N'].mean():.0f} N, cab lateral "
            f"acceleration SD {before['cab_acc_y_m_s2'].std():.2g} m/s2; "
            f"after it right tilt "
            f"{tilt.max():+.4f} / {tilt.min():+.4f} deg, chassis roll "
            f"{roll.max():+.4f} / {roll.min():+.4f} deg; wall {wall:.1f} s"
        )
    else:
        m = compute_metrics(log, scenario.metrics_start_s)
        print(
            f"{label}: boom SD {m['boom_height_std_mm']:.1f} mm, comfort "
            f"{m['rms_accel_comfort_m_s2']:.4f} m/s2, max tire load "
            f"{m['max_tire_load_N']:.0f} N, ISO a_v "
            f"{m['iso2631_av_m_s2']:.4f} m/s2, wall {wall:.1f} s"
        )


if __name__ == "__main__":
    main()
