"""The same baseline machine stepped by SAP (the discrete default) and by
CENIC (pydrake 1.51's error-controlled integrator of a continuous plant),
to find where the two disagree (docs/performance.md, "CENIC").

Two cases:

- ``push`` (default): standing still on flat ground, boom control on,
  boom ground contact off; the right boom tip is pushed down with
  ``--force`` [N] for 0.3 s from t = 6 s, then released; 9 s. Prints the
  peaks of the right boom tilt [deg] and the chassis roll [deg] after the
  push.
- ``aggressive``: the paper study's baseline aggressive run (5.36 m/s,
  35 s, boom contact off). Prints the headline metrics.

    python benchmarks/cenic_vs_sap.py push --integrator sap --step 0.002
    python benchmarks/cenic_vs_sap.py push --integrator cenic --hc 0.175

CENIC runs on the plant with ``time_step`` 0 and the regular tires'
Hunt-Crossley dissipation set to ``--hc`` [s/m] (SAP uses their
relaxation time instead); error control at ``--accuracy``, steps up to
``--max-step`` [s]. The log's publish events also bound its steps.
"""

import argparse
import time

import yaml
from pydrake.geometry import ProximityProperties, RoleAssign
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

import sprayer_drake.sim.diagram as diagram_module
import sprayer_drake.sim.simulate as simulate_module
from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import DriveConfig, load_scenario
from sprayer_drake.sim.actions import push_at_frame

PUSH_START_S, PUSH_END_S = 6.0, 6.3


def tire_dissipation(hc_s_m: float):
    """A ``set_resolution_hint`` that also sets the regular tires'
    (its first call's) Hunt-Crossley dissipation [s/m]."""
    original = diagram_module.set_resolution_hint
    calls = [0]

    def patched(plant, scene_graph, geometries, hint_m):
        calls[0] += 1
        original(plant, scene_graph, geometries, hint_m)
        if calls[0] != 1:
            return
        inspector = scene_graph.model_inspector()
        for g in geometries:
            props = ProximityProperties(inspector.GetProximityProperties(g))
            props.UpdateProperty("material", "hunt_crossley_dissipation",
                                 hc_s_m)
            scene_graph.AssignRole(plant.get_source_id(), g, props,
                                   RoleAssign.kReplace)
    return patched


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


def push_right_tip(force_N: float):
    """An action: push the right boom tip down (world -z) with force_N."""
    return push_at_frame("boom_right_tip", [0.0, 0.0, -force_N])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=("push", "aggressive"), nargs="?",
                    default="push")
    ap.add_argument("--integrator", choices=("sap", "cenic"), default="sap")
    ap.add_argument("--step", type=float, default=0.002,
                    help="SAP time step [s]")
    ap.add_argument("--hc", type=float, default=0.175,
                    help="CENIC: regular tires' Hunt-Crossley [s/m]")
    ap.add_argument("--accuracy", type=float, default=1e-3)
    ap.add_argument("--max-step", type=float, default=0.01)
    ap.add_argument("--log-period", type=float, default=0.002)
    ap.add_argument("--force", type=float, default=1000.0,
                    help="push case: force at the right tip [N]")
    ap.add_argument("--set", action="append", default=[],
                    metavar="FIELD=VALUE",
                    help="a scenario override, e.g. "
                    "air_spring.damping_rebound_N_s_m=0 (repeatable)")
    args = ap.parse_args()

    if args.case == "push":
        overrides = {"terrain": "flat", "duration_s": 9.0,
                     "boom_ground_contact": False}
        actions = [(PUSH_START_S, push_right_tip(args.force)),
                   (PUSH_END_S, push_right_tip(0.0))]
    else:
        overrides = {"terrain": "aggressive", "speed_m_s": 5.36,
                     "duration_s": 35.0, "boom_ground_contact": False,
                     "boom_target_height_m": 1.27}
        actions = []
    overrides["log_period_s"] = args.log_period
    for item in args.set:
        field, _, value = item.partition("=")
        overrides[field] = yaml.safe_load(value)
    scenario = load_scenario(None, overrides)
    if args.case == "push":
        scenario.drive = DriveConfig(start_s=1e3)     # standing still
    if args.integrator == "cenic":
        diagram_module.set_resolution_hint = tire_dissipation(args.hc)
        simulate_module.Simulator = cenic_simulator(args.accuracy,
                                                    args.max_step)
        scenario.plant.time_step = 0.0
    else:
        scenario.plant.time_step = args.step
    sd = diagram_module.build_diagram(scenario)
    started = time.perf_counter()
    log = simulate_module.run_diagram(sd, actions=actions)
    wall = time.perf_counter() - started
    label = (f"cenic hc {args.hc:g} s/m, accuracy {args.accuracy:g}"
             if args.integrator == "cenic" else f"sap {1e3 * args.step:g} ms")
    label += "".join(f", {item}" for item in args.set)
    if args.case == "push":
        after = log[log["time_s"] >= PUSH_START_S - 0.1]
        tilt, roll = after["boom_tilt_right_deg"], after["chassis_roll_deg"]
        print(f"{label}: right tilt {tilt.max():+.4f} / {tilt.min():+.4f} "
              f"deg, chassis roll {roll.max():+.4f} / {roll.min():+.4f} "
              f"deg, wall {wall:.1f} s")
    else:
        m = compute_metrics(log, scenario.metrics_start_s)
        print(f"{label}: boom SD {m['boom_height_std_mm']:.1f} mm, comfort "
              f"{m['rms_accel_comfort_m_s2']:.4f} m/s2, max tire load "
              f"{m['max_tire_load_N']:.0f} N, ISO a_v "
              f"{m['iso2631_av_m_s2']:.4f} m/s2, wall {wall:.1f} s")


if __name__ == "__main__":
    main()
