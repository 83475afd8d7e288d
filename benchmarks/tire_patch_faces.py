"""Which faces of a regular tire's contact surface carry load under SAP.

The machine stands on flat ground (SAP, the default 2 ms step) for
0.25 s. Then, for each tire's hydroelastic contact surface, this prints:

- the pressure force of all its faces, sum of A p |n_z| [N] (what a
  continuous plant, and CENIC's ICF contact, apply);
- the faces whose pressure gradient along the contact normal is below
  1e-14 Pa/m, and their share of that force. SAP (Drake's
  DiscreteUpdateManager) skips them when it builds its contact pairs,
  and CENIC keeps them with no stiffness;
- the force SAP applies and its centre of pressure (the plant's contact
  results, which with sampled output ports are those of the step before).

    python benchmarks/tire_patch_faces.py                     # SDF's hint
    python benchmarks/tire_patch_faces.py --hint 0.1 --hint 0.05
    python benchmarks/tire_patch_faces.py --tire ellipsoid
    python benchmarks/tire_patch_faces.py --watch 0.6
    python benchmarks/tire_patch_faces.py --watch 0.6 --camber 1e-4

``--watch T`` then goes on standing for T [s] and prints, every 40 ms,
the side of the patch SAP skips on the FL tire, the centre of pressure
of the force it applies (contact results: moment over force, lateral
offset from the patch's centre line [mm]) and the chassis roll [rad].
``--camber RAD`` tilts every regular tire's geometry about its wheel's
longitudinal axis first, the same way on all four.

A compliant cylinder's pressure field grows with the distance to its
nearest boundary. Near the sidewalls that boundary is the sidewall, so
there the gradient lies along the contact surface, along the wheel axis.
Its component along the normal is the tire's tilt to the ground times
5.26e6 Pa/m, so which band SAP skips (left or right of the patch,
"left" = +y) flips with the sign of that tilt (docs/performance.md,
"CENIC").
"""

import argparse

import numpy as np
from cenic_vs_sap import add_tire_arguments, tire_overrides
from pydrake.geometry import HydroelasticContactRepresentation
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator

from sprayer_drake.scenario import DriveConfig, load_scenario
from sprayer_drake.sim.diagram import build_diagram

GRADIENT_EPSILON_PA_M = 1.0e-14
"""Below this normal pressure gradient SAP skips a face (Drake 1.51,
discrete_update_manager.cc)."""
SETTLE_S = 0.25
WATCH_PERIOD_S = 0.04


def normal_gradient(surface, face: int) -> float:
    """The effective pressure gradient along the face normal [Pa/m]:
    1 / (1/g_M + 1/g_N), a rigid side counting as infinite."""
    n = surface.face_normal(face)
    g_m = (
        surface.EvaluateGradE_M_W(face).dot(n)
        if surface.HasGradE_M()
        else np.inf
    )
    g_n = (
        -surface.EvaluateGradE_N_W(face).dot(n)
        if surface.HasGradE_N()
        else np.inf
    )
    if min(g_m, g_n) < GRADIENT_EPSILON_PA_M:
        return min(g_m, g_n)
    return 1.0 / (1.0 / g_m + 1.0 / g_n)


def standing_machine(hint_m: float, tire: dict, camber_rad: float = 0.0):
    """The standing machine's plant and simulator, settled for SETTLE_S,
    its regular tires at mesh hint ``hint_m`` [m] (0: the SDF's), with
    ``tire``'s overrides (:func:`cenic_vs_sap.tire_overrides`) and tilted
    by ``camber_rad`` [rad]."""
    scenario = load_scenario(
        None,
        {
            "terrain": "flat",
            "duration_s": 10.0,
            "boom_ground_contact": False,
            "tire.resolution_hint_m": hint_m,
            "tire.camber_rad": camber_rad,
            **tire,
        },
    )
    scenario.drive = DriveConfig(start_s=1e3)
    sd = build_diagram(scenario)
    simulator = Simulator(sd.diagram)
    simulator.AdvanceTo(SETTLE_S)
    return sd.plant, simulator


def patch_faces(plant, plant_context):
    """Per tire (faces, skipped faces, the side of the patch they are on,
    pressure force [N], skipped share of it [N], SAP's force [N], the
    lateral offset of SAP's centre of pressure from the patch's centre
    line [m]). The faces are the current state's, SAP's force that of
    the step before (sampled contact results), paired in the order the
    geometry query returns them: the same four tires, standing."""
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    results = plant.get_contact_results_output_port().Eval(plant_context)
    sap = []
    for k in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(k)
        force = info.F_Ac_W()
        surface = info.contact_surface()
        y = [surface.centroid(f)[1] for f in range(surface.num_faces())]
        pressure_y = (
            surface.centroid()[1]
            + force.rotational()[0] / force.translational()[2]
        )
        sap.append(
            (
                abs(force.translational()[2]),
                pressure_y - 0.5 * (max(y) + min(y)),
            )
        )
    rows = []
    surfaces = query.ComputeContactSurfaces(
        HydroelasticContactRepresentation.kPolygon
    )
    for surface, (sap_force, sap_offset) in zip(surfaces, sap):
        y = np.array(
            [surface.centroid(f)[1] for f in range(surface.num_faces())]
        )
        y_centre = 0.5 * (y.max() + y.min())
        total = skipped = 0.0
        sides = set()
        n_skipped = 0
        for face in range(surface.num_faces()):
            centroid = surface.centroid(face)
            force = (
                surface.area(face)
                * surface.poly_e_MN().EvaluateCartesian(face, centroid)
                * abs(surface.face_normal(face)[2])
            )
            total += force
            if normal_gradient(surface, face) < GRADIENT_EPSILON_PA_M:
                skipped += force
                n_skipped += 1
                sides.add("left" if y[face] > y_centre else "right")
        rows.append(
            (
                surface.num_faces(),
                n_skipped,
                "+".join(sorted(sides)),
                total,
                skipped,
                sap_force,
                sap_offset,
            )
        )
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--hint",
        type=float,
        action="append",
        help="regular tires' mesh_resolution_hint [m] "
        "(repeatable; default the SDF's)",
    )
    add_tire_arguments(ap)
    ap.add_argument(
        "--watch",
        type=float,
        default=0.0,
        metavar="T",
        help="then stand for T [s] more, printing every 40 ms",
    )
    ap.add_argument(
        "--camber",
        type=float,
        default=0.0,
        metavar="RAD",
        help="tilt every regular tire's geometry by RAD about "
        "its wheel's longitudinal axis",
    )
    args = ap.parse_args()
    tire = tire_overrides(args)
    for hint in args.hint or [0.0]:
        label = f"hint {hint:g} m" if hint else "SDF's hint"
        print(f"{args.tire}, {label}, at t = {SETTLE_S} s:")
        plant, simulator = standing_machine(hint, tire, args.camber)
        context = plant.GetMyContextFromRoot(simulator.get_context())
        for faces, n_skipped, side, total, skipped, sap, offset in patch_faces(
            plant, context
        ):
            print(
                f"  {faces} faces, {n_skipped} skipped by SAP "
                f"({side or 'none'}): pressure "
                f"force {total / 1e3:.2f} kN, skipped {skipped / 1e3:.2f} "
                f"kN ({100 * skipped / total:.1f} %); SAP applies "
                f"{sap / 1e3:.2f} kN, centre of pressure "
                f"{1e3 * offset:+.1f} mm"
            )
        for k in range(1, round(args.watch / WATCH_PERIOD_S) + 1):
            simulator.AdvanceTo(SETTLE_S + k * WATCH_PERIOD_S)
            _, n_skipped, side, _, _, sap, offset = patch_faces(
                plant, context
            )[0]
            roll = RollPitchYaw(
                plant.GetBodyByName("chassis")
                .EvalPoseInWorld(context)
                .rotation()
            ).roll_angle()
            print(
                f"  t = {context.get_time():.2f} s, FL: {n_skipped} faces "
                f"skipped ({side or 'none'}); SAP applies "
                f"{sap / 1e3:.2f} kN, centre of pressure "
                f"{1e3 * offset:+.1f} mm (of the previous step); chassis "
                f"roll {roll:+.3e} rad"
            )


if __name__ == "__main__":
    main()
