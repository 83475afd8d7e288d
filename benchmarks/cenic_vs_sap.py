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
        --flip-vd --log-period 0.0078125 --set suspension=optimized \
        --set terrain=single_ramp --set speed_m_s=4.47 --set duration_s=25

``--set`` turns the aggressive case into any of the paper study's runs
(docs/performance.md, "CENIC with a coarse log, on every paper run").

CENIC runs on the plant with ``time_step`` 0 and the regular tires'
Hunt-Crossley dissipation set to ``--hc`` [s/m] (SAP uses their
relaxation time instead); error control at ``--accuracy``, steps up to
``--max-step`` [s]. ``--hc`` applies as well to SAP's discrete stepping
with a Hunt-Crossley approximation (``--set
plant.discrete_contact_approximation=similar``, or lagged, tamsi), which
separates the dissipation law from the integrator; ``--opt-hc`` sets the
optimization tires' (default: the SDF's 0.5 s/m). The log's publish
events also bound CENIC's steps, so under CENIC the log period must be
an exact binary fraction of a second (the default 1/512 s): a period
like 0.5 ms leaves sub-ulp steps between publish times and the 0.5 s
checks, and CENIC's constraints, which carry a 1/dt term, blow up on
them (Drake issue 24403; the machine is thrown through the ground within
a step).

``--flip-vd`` sends the boom cylinders' desired velocities negated under
CENIC, which undoes pydrake 1.51's sign of v_d in CENIC's linearization of
PD-controlled actuators (:func:`negate_desired_velocities`).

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

import numpy as np
import yaml
from pydrake.geometry import Ellipsoid, ProximityProperties, RoleAssign
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

import sprayer_drake.sim.diagram as diagram_module
import sprayer_drake.sim.simulate as simulate_module
from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.boom.control import BoomHeightController
from sprayer_drake.scenario import DriveConfig, load_scenario
from sprayer_drake.sim.actions import push_at_frame

PUSH_START_S, PUSH_END_S = 6.0, 6.3
HUNT_CROSSLEY_APPROXIMATIONS = ("tamsi", "lagged", "similar")
"""Discrete contact approximations that damp with Hunt-Crossley, as CENIC
does (SAP uses the relaxation time)."""


ELLIPSOID_SEMI_AXES_M = (0.931, 0.931, 0.19)
"""The ellipsoid tire: the cylinder's radius and half-width [m], in the
cylinder's geometry frame (its axis along z)."""


HYDROELASTIC_MODULUS = ("hydroelastic", "hydroelastic_modulus")
HUNT_CROSSLEY = ("material", "hunt_crossley_dissipation")


def update_proximity(plant, scene_graph, geometry, values: dict) -> None:
    """Reassign ``geometry``'s proximity properties with ``values``
    ({(group, name): value}; a None value leaves that property as it is)."""
    props = ProximityProperties(
        scene_graph.model_inspector().GetProximityProperties(geometry)
    )
    for (group, name), value in values.items():
        if value is not None:
            props.UpdateProperty(group, name, value)
    scene_graph.AssignRole(
        plant.get_source_id(), geometry, props, RoleAssign.kReplace
    )


def regular_tires(
    hc_s_m: float | None = None,
    ellipsoid_modulus_Pa: float | None = None,
    camber_rad: float = 0.0,
    optimization_hc_s_m: float | None = None,
):
    """A ``set_resolution_hint`` that also changes the regular tires (its
    first call's geometries): their Hunt-Crossley dissipation set to
    ``hc_s_m`` [s/m], and/or their shape made the ellipsoid with hydroelastic
    modulus ``ellipsoid_modulus_Pa`` [Pa] (None leaves either as it is),
    and/or their geometry tilted by ``camber_rad`` [rad] about the wheel's
    longitudinal axis, the same way on every wheel; and the optimization
    tires' (its second call's) Hunt-Crossley set to ``optimization_hc_s_m``
    [s/m] (None: the SDF's)."""
    original = diagram_module.set_resolution_hint
    calls = [0]

    def patched(plant, scene_graph, geometries, hint_m):
        calls[0] += 1
        if calls[0] == 1:
            inspector = scene_graph.model_inspector()
            for g in geometries:
                shape = (
                    inspector.GetShape(g)
                    if ellipsoid_modulus_Pa is None
                    else Ellipsoid(*ELLIPSOID_SEMI_AXES_M)
                )
                if ellipsoid_modulus_Pa is not None or camber_rad:
                    X_BG = RigidTransform(
                        RotationMatrix.MakeXRotation(camber_rad)
                    ) @ inspector.GetPoseInFrame(g)
                    scene_graph.ChangeShape(
                        plant.get_source_id(), g, shape, X_BG
                    )
                update_proximity(
                    plant,
                    scene_graph,
                    g,
                    {
                        HYDROELASTIC_MODULUS: ellipsoid_modulus_Pa,
                        HUNT_CROSSLEY: hc_s_m,
                    },
                )
        elif calls[0] == 2 and optimization_hc_s_m is not None:
            for g in geometries:
                update_proximity(
                    plant, scene_graph, g, {HUNT_CROSSLEY: optimization_hc_s_m}
                )
        original(plant, scene_graph, geometries, hint_m)

    return patched


def add_tire_arguments(ap: argparse.ArgumentParser) -> None:
    """``--tire cylinder|ellipsoid`` and ``--tire-modulus`` [Pa]; read them
    back with :func:`ellipsoid_modulus`."""
    ap.add_argument(
        "--tire", choices=("cylinder", "ellipsoid"), default="cylinder"
    )
    ap.add_argument(
        "--tire-modulus",
        type=float,
        default=1.8e7,
        help="--tire ellipsoid: hydroelastic modulus [Pa]",
    )


def ellipsoid_modulus(args) -> float | None:
    """The ellipsoid tire's modulus [Pa], or None for the SDF's cylinder."""
    return args.tire_modulus if args.tire == "ellipsoid" else None


def cenic_simulator(accuracy: float, max_step_s: float):
    """A Simulator class that integrates with CENIC, error-controlled at
    ``accuracy``, steps up to ``max_step_s`` [s] (what ``run_diagram``
    builds once it replaces ``simulate.Simulator``)."""

    class CenicSimulator(Simulator):
        def __init__(self, diagram):
            super().__init__(diagram)
            ResetIntegratorFromFlags(self, "cenic", max_step_s)
            integrator = self.get_mutable_integrator()
            integrator.set_target_accuracy(accuracy)
            integrator.set_fixed_step_mode(False)

    return CenicSimulator


def negate_desired_velocities():
    """Make the boom controller send -v_d in its desired state (the
    positions unchanged): under CENIC this undoes the sign of v_d in
    pydrake 1.51's ICF linearization of PD-controlled actuators, which
    applies -Kp (q0 - qd) - Kd (v + v_d) instead of -Kd (v - v_d)
    (drake multibody/contact_solvers/icf/icf_external_systems_linearizer.cc,
    v1.51.1 line 223; the same at v1.56). The RunLog's commanded rates
    then carry the flipped sign too."""
    original = BoomHeightController._output_desired

    def flipped(self, context, output):
        original(self, context, output)
        x = output.get_value()
        n = x.size // 2
        output.SetFromVector(np.concatenate([x[:n], -x[n:]]))

    BoomHeightController._output_desired = flipped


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
        "--flip-vd",
        action="store_true",
        help="CENIC: send the boom cylinders' desired "
        "velocities negated, undoing pydrake 1.51's sign "
        "(see negate_desired_velocities)",
    )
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
    # Validated against the step it runs with (CENIC: the log period, then
    # a continuous plant).
    overrides["plant.time_step"] = (
        args.step if args.integrator == "sap" else args.log_period
    )
    for item in args.set:
        field, _, value = item.partition("=")
        overrides[field] = yaml.safe_load(value)
    scenario = load_scenario(None, overrides)
    if args.case == "push":
        scenario.drive = DriveConfig(start_s=1e3)  # standing still
    if (
        args.integrator == "cenic"
        and not (args.log_period * 2**30).is_integer()
    ):
        ap.error(
            f"--log-period {args.log_period:g} s: under CENIC it must "
            "be an exact binary fraction of a second, e.g. 1/512 "
            "(0.001953125); see the module docstring"
        )
    ellipsoid = ellipsoid_modulus(args)
    hunt_crossley = (
        args.integrator == "cenic"
        or scenario.plant.discrete_contact_approximation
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
    if ellipsoid is not None or hc is not None:
        diagram_module.set_resolution_hint = regular_tires(
            hc, ellipsoid, optimization_hc_s_m=opt_hc
        )
    if args.integrator == "cenic":
        simulate_module.Simulator = cenic_simulator(
            args.accuracy, args.max_step
        )
        scenario.plant.time_step = 0.0
        if args.flip_vd:
            negate_desired_velocities()
    elif args.flip_vd:
        ap.error(
            "--flip-vd is for CENIC only: SAP applies v_d with the right sign"
        )
    sd = diagram_module.build_diagram(scenario)
    started = time.perf_counter()
    log = simulate_module.run_diagram(sd, actions=actions)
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
    if args.flip_vd:
        label += ", v_d flipped"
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
