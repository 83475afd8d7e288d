"""Tire contact: the per-tire vertical load from Drake's contact results,
and the tires' hydroelastic mesh resolution."""

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import (
    GeometryId,
    ProximityProperties,
    RoleAssign,
    SceneGraph,
)
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem


class TireLoads(LeafSystem):
    """Vertical (world z) contact force on each listed tire [N].

    Input port ``contact_results`` (abstract ContactResults, from the plant).
    Output port ``tire_fz`` (n): upward force the terrain puts on each tire,
    in the order of ``tire_geometries``; 0 for a tire out of contact.

    Handles hydroelastic contact (the force on geometry M is ``F_Ac_W`` of
    the contact info, on geometry N its negative) and point contact (the
    force on body B is ``contact_force()``). The output is only computed when
    a logger asks for it, so it costs nothing between log samples.
    """

    def __init__(
        self, tire_geometries: list[tuple[GeometryId, ...]], tire_bodies: list
    ):
        super().__init__()
        self._slot_of_geometry = {
            g: i for i, ids in enumerate(tire_geometries) for g in ids
        }
        self._slot_of_body = {b.index(): i for i, b in enumerate(tire_bodies)}
        self._n = len(tire_geometries)
        self._results = self.DeclareAbstractInputPort(
            "contact_results", Value(ContactResults())
        )
        self.DeclareVectorOutputPort("tire_fz", self._n, self._calc)

    def _calc(self, context, output: BasicVector):
        results: ContactResults = self._results.Eval(context)
        fz = np.zeros(self._n)
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            force_on_M = info.F_Ac_W().translational()[2]
            slot = self._slot_of_geometry.get(surface.id_M())
            if slot is not None:
                fz[slot] += force_on_M
            slot = self._slot_of_geometry.get(surface.id_N())
            if slot is not None:
                fz[slot] -= force_on_M
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            force_on_B = info.contact_force()[2]
            slot = self._slot_of_body.get(info.bodyB_index())
            if slot is not None:
                fz[slot] += force_on_B
            slot = self._slot_of_body.get(info.bodyA_index())
            if slot is not None:
                fz[slot] -= force_on_B
        output.SetFromVector(fz)


def set_resolution_hint(
    plant: MultibodyPlant, scene_graph: SceneGraph, geometries, hint_m: float
) -> None:
    """Replace the hydroelastic ``resolution_hint`` [m] of compliant
    geometries (before any context exists); ``hint_m`` 0 leaves them as
    parsed."""
    if hint_m <= 0.0:
        return
    inspector = scene_graph.model_inspector()
    for geometry in geometries:
        props = ProximityProperties(inspector.GetProximityProperties(geometry))
        props.UpdateProperty("hydroelastic", "resolution_hint", hint_m)
        scene_graph.AssignRole(
            plant.get_source_id(), geometry, props, RoleAssign.kReplace
        )
