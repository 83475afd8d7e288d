"""The interface every suspension variant answers, and the registry that
chooses one by the scenario's ``suspension`` name.

A variant is one module of this package: a subclass of
:class:`SuspensionVariant` decorated with :func:`register`. Everything the
rest of the package needs to know about a suspension it asks the variant
(through :func:`variant_class`), never by comparing its name:

- what it is: :attr:`~SuspensionVariant.struts_are_cylinders`,
  :attr:`~SuspensionVariant.is_passive_reference`,
  :attr:`~SuspensionVariant.holds_corner_height`,
  :attr:`~SuspensionVariant.has_optimization_tires`,
  :attr:`~SuspensionVariant.needs_plan`, its run cost
  (:attr:`~SuspensionVariant.cost_factor`);
- its checks (:meth:`~SuspensionVariant.validate`) and what the measured
  convergence studies say of its numbers
  (:meth:`~SuspensionVariant.numerics_caveats`);
- what it adds to the plant and the diagram
  (:meth:`~SuspensionVariant.add_to_plant`,
  :meth:`~SuspensionVariant.add_strut_forces`,
  :meth:`~SuspensionVariant.connect`);
- its own RunLog columns (:meth:`~SuspensionVariant.log_columns`,
  declared in :meth:`~SuspensionVariant.column_names`).

The scenario is passed as it is (``Scenario`` sits in the layer above,
:mod:`sprayer_drake.scenario.config`, which composes every subsystem's
config); a variant reads the fields it needs from it.
"""

from typing import Any, ClassVar

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import (
    SprayerModel,
    StaticLoads,
    compute_static_loads,
)
from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension

STRUT_BREAKDOWN_NAMES = ("air_spring_force", "damper_force", "hard_stop_force")
"""RunLog column stems of the air-spring law's three force_breakdown
blocks."""

SUSPENSION_VARIANTS: dict[str, type["SuspensionVariant"]] = {}
"""Every registered suspension variant by its ``Scenario.suspension``
name, in registration order."""


def register(cls: type["SuspensionVariant"]) -> type["SuspensionVariant"]:
    """Class decorator: make ``cls`` the variant of its :attr:`name`."""
    if cls.name in SUSPENSION_VARIANTS:
        raise ValueError(f"suspension variant {cls.name!r} registered twice")
    SUSPENSION_VARIANTS[cls.name] = cls
    return cls


def variant_class(name: str) -> type["SuspensionVariant"]:
    """The registered variant called ``name``; ``InputError`` (field
    ``suspension``) for a name no variant has."""
    try:
        return SUSPENSION_VARIANTS[name]
    except (KeyError, TypeError):
        raise InputError(
            f"must be one of {', '.join(SUSPENSION_VARIANTS)}, got {name!r}",
            field="suspension",
        ) from None


def variants_where(trait: str) -> list[str]:
    """Names of the variants whose class attribute ``trait`` is true."""
    return [n for n, v in SUSPENSION_VARIANTS.items() if getattr(v, trait)]


class SuspensionVariant:
    """One suspension configuration of the machine (the interface, with the
    passive machine's answers as defaults).

    The force system :meth:`add_strut_forces` returns has input port
    ``strut_state`` (8: strokes [m] FL, FR, RL, RR, then stroke rates
    [m/s]) and output ports ``strut_force`` (4) [N] and ``force_breakdown``
    (12) [N], three blocks of four named by :attr:`breakdown_names`.
    """

    name: ClassVar[str] = ""
    """The ``Scenario.suspension`` value that chooses this variant."""
    parameters_field: ClassVar[str | None] = None
    """The Scenario field that holds this variant's own parameters, if it
    has any (``optimization``, ``trajopt``, ``active``)."""
    struts_are_cylinders: ClassVar[bool] = False
    """True if ``cylinder_force_C_N`` is a cylinder's (an actuator that a
    real machine would have to size), not the passive strut's force: the
    cylinder-sizing metrics then apply."""
    is_passive_reference: ClassVar[bool] = False
    """True for the passive machine the other variants are compared with
    (a study pairs each other run with one of these)."""
    holds_corner_height: ClassVar[bool] = False
    """True if the variant holds each chassis corner at its height above
    the terrain kinematically (the paper's prismatic ideal)."""
    has_optimization_tires: ClassVar[bool] = False
    """True if the variant adds tires of its own (``opt_tire_fz_C_N``)."""
    needs_plan: ClassVar[bool] = False
    """True if the variant replays a solved trajectory-optimisation plan
    (``plan`` of :func:`~sprayer_drake.sim.diagram.build_diagram`;
    :func:`~sprayer_drake.sim.simulate.simulate` solves it first)."""
    cost_factor: ClassVar[float] = 1.0
    """Wall time per simulated second against the baseline's [-], for
    scheduling a study's runs longest first."""
    breakdown_names: ClassVar[tuple] = STRUT_BREAKDOWN_NAMES
    logs_force_breakdown: ClassVar[bool] = False
    """True if the RunLog must log the force breakdown: its forces are not
    a function of the logged state alone."""
    cylinder_blocks: ClassVar[tuple] = (0, 1, 2)
    """The force_breakdown blocks whose sum is ``cylinder_force_C_N``."""

    def __init__(self, scenario: Any, plan=None):
        self.scenario = scenario
        self.plan = plan
        self.optimization: dict = {}
        """Corner -> OptimizationCorner: the paper's optimization
        subsystem, once added to the plant (empty for the others)."""

    # --- what the variant is, without building it -----------------------

    @classmethod
    def validate(cls, scenario: Any, source: str) -> None:
        """Checks of the scenario that hold only when this variant runs
        it; raise :class:`InputError` naming the field."""

    @classmethod
    def numerics_caveats(cls, scenario: Any) -> list[str]:
        """One sentence per metric of ``scenario`` that the measured
        convergence studies do not cover at its settings; [] if none."""
        return []

    @classmethod
    def label(cls, scenario: dict) -> str:
        """A short label of a resolved scenario (``run.json``'s
        ``scenario``) run with this variant, for reports."""
        return cls.name

    @classmethod
    def column_names(cls) -> list[str]:
        """The RunLog columns this variant adds (:meth:`log_columns`)
        besides the ones every run has, ``C`` standing for each corner."""
        return [f"{stem}_C_N" for stem in cls.breakdown_names if stem]

    # --- building ---------------------------------------------------------

    def add_to_plant(self, plant, model: SprayerModel) -> None:
        """Bodies and joints the variant adds before ``Finalize``."""

    @property
    def extra_tires(self) -> list[tuple[tuple, object]]:
        """(collision geometries, body) of tires besides the four wheels."""
        return []

    def extra_tire_static_load_N(self) -> list[float] | None:
        """The static load of each of :attr:`extra_tires` [N], or None
        where there are none."""
        return None

    def extra_tire_template(self):
        """The tire template of :attr:`extra_tires`
        (:class:`~sprayer_drake.machine.tires.TireTemplate`), or None where
        there are none."""
        return None

    def static_loads(self, plant, model: SprayerModel) -> StaticLoads:
        """The static loads of the finalized plant's machine."""
        return compute_static_loads(plant, plant.CreateDefaultContext(), model)

    def add_strut_forces(
        self,
        builder: DiagramBuilder,
        plant,
        model: SprayerModel,
        static_loads: StaticLoads,
        terrain,
    ):
        """Add and return the force system on the struts (``terrain``: the
        run's GridTerrain, for a variant that looks at the ground)."""
        s = self.scenario
        return builder.AddNamedSystem(
            "chassis_suspension",
            ChassisSuspension(
                AirSpringLaw(s.air_spring, static_loads.strut_load_N),
                s.hard_stop,
            ),
        )

    def connect(self, builder: DiagramBuilder, plant, force_system) -> None:
        """Any other connection the variant needs (after the strut
        forces)."""

    def log_columns(
        self,
        plant,
        q: np.ndarray,
        tire_fz: np.ndarray,
        actuation: np.ndarray,
        blocks: list[np.ndarray],
    ) -> dict[str, np.ndarray]:
        """This variant's RunLog columns from the logged samples:
        positions ``q`` (N, nq), tire loads ``tire_fz`` (N, 4 + extra
        tires) [N], net actuation (N, nu) and the strut force breakdown
        ``blocks`` (three (N, 4) arrays [N]). The default: the named
        breakdown blocks as ``<stem>_C_N``."""
        cols = {}
        for stem, block in zip(self.breakdown_names, blocks):
            if stem is not None:
                for i, c in enumerate(CORNERS):
                    cols[f"{stem}_{c}_N"] = block[:, i]
        return cols
