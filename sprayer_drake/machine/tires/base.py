"""The interface every tire template answers, and the registry that
chooses one by the ``model`` of a scenario's ``tire`` block.

A template is one module of this package: a :class:`TireTemplate`
subclass with its :class:`TireConfig` subclass beside it, decorated with
:func:`register`. The diagram builder asks the scenario's template (and
the optimization subsystem's, for the optimization tires) what it needs:

- :meth:`~TireTemplate.configure`: what it changes on the tires' bodies and
  geometries before the plant is finalized;
- :meth:`~TireTemplate.add_to_diagram`: the systems it adds, and its
  outputs (:class:`TireOutputs`): the vertical load on each tire, and any
  spatial forces it applies to the plant.

In a scenario file::

    tire: {model: hydroelastic, resolution_hint_m: 0.05}
    tire: hydroelastic            # the model's defaults
"""

from dataclasses import dataclass
from typing import Any, ClassVar

from pydrake.systems.framework import DiagramBuilder, OutputPort

from sprayer_drake.core.errors import InputError


@dataclass
class TireConfig:
    """The base of the tire templates' configs: ``model`` names the
    template; each template's config adds its own fields."""

    model: str = ""
    """The tire template (:data:`TIRE_TEMPLATES`)."""
    models: ClassVar[dict[str, type["TireConfig"]]] = {}
    """Every template's config by its model name (the loader's registry)."""


@dataclass
class TireSite:
    """One tire of the machine: its collision geometries and its body."""

    geometries: tuple
    body: Any


@dataclass
class TireOutputs:
    """What a tire template's systems give the diagram."""

    vertical_load: OutputPort
    """Upward (world z) force of the terrain on each tire [N], in the
    order of the sites."""
    spatial_forces: OutputPort | None = None
    """Forces the template applies to the plant's bodies
    (``std::vector<ExternallyAppliedSpatialForce>``), or None if the plant
    computes the contact itself."""


TIRE_TEMPLATES: dict[str, type["TireTemplate"]] = {}
"""Every registered tire template by its model name."""


def register(cls: type["TireTemplate"]) -> type["TireTemplate"]:
    """Class decorator: make ``cls`` the template of its config's model."""
    name = cls.config_type.model
    if name in TIRE_TEMPLATES:
        raise ValueError(f"tire template {name!r} registered twice")
    TIRE_TEMPLATES[name] = cls
    TireConfig.models[name] = cls.config_type
    return cls


def tire_template(config: TireConfig) -> "TireTemplate":
    """The template ``config.model`` names, set up with ``config``."""
    try:
        cls = TIRE_TEMPLATES[config.model]
    except KeyError:
        raise InputError(
            f"unknown model {config.model!r} (known: "
            f"{', '.join(TIRE_TEMPLATES)})",
            field="tire.model",
        ) from None
    return cls(config)


class TireTemplate:
    """One tire model of the machine (the interface)."""

    config_type: ClassVar[type[TireConfig]] = TireConfig
    """This template's config dataclass (its ``model`` default names the
    template)."""

    def __init__(self, config: TireConfig):
        self.config = config

    @classmethod
    def validate(cls, config: TireConfig, source: str, where: str) -> None:
        """Checks of ``config`` (at dotted field ``where``); raise
        :class:`InputError` naming the field."""

    def rig_resolution_hint_m(self) -> float:
        """The mesh resolution hint [m] (0: the SDF's) of the hydroelastic
        tire on which the single-tire rig calibrates the reduced ride
        model's tire (:mod:`sprayer_drake.machine.ride_model`) for this
        template: the SDF's by default."""
        return 0.0

    def configure(self, plant, scene_graph, sites: list[TireSite]) -> None:
        """Change the tires' geometries or bodies before ``Finalize``."""

    def for_leg(
        self,
        radius_m: float,
        stiffness_factor: float,
        standing_load_N: float,
        standing_deflection_m: float,
    ) -> "TireTemplate":
        """This template for tires of radius ``radius_m`` [m] whose load at
        any deflection is ``stiffness_factor`` [-] times the one its config
        describes, measured standing ``standing_deflection_m`` [m]
        deflected under ``standing_load_N`` [N]: the optimization legs
        (:mod:`sprayer_drake.suspension.optimization_leg`, whose SDF model
        carries the factor in its modulus). The base: the template itself,
        which reads everything from the model."""
        return self

    def add_to_diagram(
        self,
        builder: DiagramBuilder,
        plant,
        sites: list[TireSite],
        terrain,
        name: str,
        machine_sites: list[TireSite] | None = None,
    ) -> TireOutputs:
        """Add this template's systems for ``sites`` (the system names
        start with ``name``) and return their outputs. ``machine_sites``
        is every tire of the machine, of every group (``sites`` among
        them; None: ``sites`` are all): a template whose forces are
        explicit bounds them by the plant's motion at all of them."""
        raise NotImplementedError
