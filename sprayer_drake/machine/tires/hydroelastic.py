"""``tire: {model: hydroelastic}``: the compliant-hydroelastic tire of the
SDF model (the default, and the reference).

Each tire is the SDF's compliant-hydroelastic collision geometry (the
regular tire a ``Cylinder`` 0.931 m x 0.38 m at 1e6 Pa, ``sdf/corner.sdf``;
the optimization tire ``sdf/optimization_tire.sdf``) on the rigid terrain
mesh; Drake's SAP computes the contact (docs/simulation.md), and
:class:`~sprayer_drake.machine.contact.TireLoads` reads each tire's
vertical load from the plant's contact results. The config's fields change
the parsed geometry, each one left as the SDF has it at its default:
the mesh resolution (convergence studies), the modulus, the Hunt-Crossley
dissipation (the continuous plant under CENIC uses it, SAP its relaxation
time), the shape (an ellipsoid of the same radius and width has no
sidewall bands of faces that SAP skips, docs/performance.md, "CENIC") and
a camber tilt.
"""

import math
from dataclasses import dataclass

from pydrake.geometry import (
    Cylinder,
    Ellipsoid,
    ProximityProperties,
    RoleAssign,
)
from pydrake.math import RigidTransform, RotationMatrix

from sprayer_drake.core.errors import InputError
from sprayer_drake.machine.contact import TireLoads, set_resolution_hint
from sprayer_drake.machine.tires.base import (
    TireConfig,
    TireOutputs,
    TireSite,
    TireTemplate,
    register,
)

SHAPES = ("sdf", "ellipsoid")


@dataclass
class HydroelasticTireConfig(TireConfig):
    """The SDF's compliant-hydroelastic tire, with these changes (each at
    its default leaves the SDF's value)."""

    model: str = "hydroelastic"
    resolution_hint_m: float = 0.0
    """``mesh_resolution_hint`` [m] (0: the SDF's; convergence studies,
    docs/performance.md)."""
    hydroelastic_modulus_Pa: float = 0.0
    """Hydroelastic modulus [Pa] (0: the SDF's)."""
    hunt_crossley_dissipation_s_m: float = -1.0
    """Hunt-Crossley dissipation [s/m] (negative: the SDF's). SAP damps
    with the relaxation time instead; CENIC and the lagged / similar
    approximations use this."""
    shape: str = "sdf"
    """``sdf`` (the SDF's cylinder) or ``ellipsoid``: semi-axes radius,
    radius, half the width, about the same wheel axis."""
    camber_rad: float = 0.0
    """Tilt of the geometry about the wheel's longitudinal axis [rad], the
    same way on every tire."""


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


@register
class HydroelasticTire(TireTemplate):
    """The SDF's compliant-hydroelastic tire; SAP computes its contact."""

    config_type = HydroelasticTireConfig
    config: HydroelasticTireConfig

    @classmethod
    def validate(cls, config: TireConfig, source: str, where: str) -> None:
        assert isinstance(config, HydroelasticTireConfig)

        def fail(message: str, name: str) -> None:
            raise InputError(message, source=source, field=f"{where}.{name}")

        for name in ("resolution_hint_m", "hydroelastic_modulus_Pa"):
            value = getattr(config, name)
            if not (math.isfinite(value) and value >= 0.0):
                fail(f"must be >= 0 (0: the SDF's), got {value}", name)
        if config.resolution_hint_m > 1.0:
            fail(
                f"must lie in [0, 1] m (0: the SDF's), got "
                f"{config.resolution_hint_m}",
                "resolution_hint_m",
            )
        if not math.isfinite(config.hunt_crossley_dissipation_s_m):
            fail(
                "must be finite (negative: the SDF's)",
                "hunt_crossley_dissipation_s_m",
            )
        if config.shape not in SHAPES:
            fail(
                f"must be one of {', '.join(SHAPES)}, got {config.shape!r}",
                "shape",
            )
        if not (
            math.isfinite(config.camber_rad) and abs(config.camber_rad) < 0.5
        ):
            fail(
                f"must lie in (-0.5, 0.5) rad, got {config.camber_rad}",
                "camber_rad",
            )

    def rig_resolution_hint_m(self) -> float:
        return self.config.resolution_hint_m

    def configure(self, plant, scene_graph, sites: list[TireSite]) -> None:
        c = self.config
        inspector = scene_graph.model_inspector()
        geometries = [g for site in sites for g in site.geometries]
        for g in geometries:
            if c.shape == "ellipsoid" or c.camber_rad:
                shape = inspector.GetShape(g)
                if c.shape == "ellipsoid":
                    if not isinstance(shape, Cylinder):
                        raise InputError(
                            "shape ellipsoid replaces a cylinder tire, "
                            f"this one is a {type(shape).__name__}",
                            field="tire.shape",
                        )
                    r, w = shape.radius(), shape.length()
                    shape = Ellipsoid(r, r, 0.5 * w)
                X_BG = RigidTransform(
                    RotationMatrix.MakeXRotation(c.camber_rad)
                ) @ inspector.GetPoseInFrame(g)
                scene_graph.ChangeShape(plant.get_source_id(), g, shape, X_BG)
            if c.hydroelastic_modulus_Pa > 0 or (
                c.hunt_crossley_dissipation_s_m >= 0
            ):
                update_proximity(
                    plant,
                    scene_graph,
                    g,
                    {
                        HYDROELASTIC_MODULUS: c.hydroelastic_modulus_Pa
                        or None,
                        HUNT_CROSSLEY: (
                            c.hunt_crossley_dissipation_s_m
                            if c.hunt_crossley_dissipation_s_m >= 0
                            else None
                        ),
                    },
                )
        set_resolution_hint(
            plant, scene_graph, geometries, c.resolution_hint_m
        )

    def add_to_diagram(
        self, builder, plant, sites, terrain, name, machine_sites=None
    ):
        loads = builder.AddNamedSystem(
            name,
            TireLoads([s.geometries for s in sites], [s.body for s in sites]),
        )
        builder.Connect(
            plant.get_contact_results_output_port(),
            loads.GetInputPort("contact_results"),
        )
        return TireOutputs(vertical_load=loads.GetOutputPort("tire_fz"))
