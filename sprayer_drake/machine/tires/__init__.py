"""The tire templates, each one module of this package behind the
interface of :mod:`.base`, chosen by the ``model`` of a scenario's
``tire`` block (and of the optimization subsystem's ``tire``) in one
registry (:data:`TIRE_TEMPLATES`).

- ``hydroelastic`` (:mod:`.hydroelastic`): the SDF's compliant-hydroelastic
  tire, its contact computed by Drake (the default and the reference);
- ``radial_spring`` (:mod:`.radial_spring`): a fast enveloping ride tire
  fitted to the hydroelastic tire's load-deflection, one vectorised
  system per tire group.

A new template is a new module here and one import line below.
"""

# isort: off
from sprayer_drake.machine.tires import hydroelastic  # noqa: F401
from sprayer_drake.machine.tires import radial_spring  # noqa: F401

# isort: on
from sprayer_drake.machine.tires.base import (  # noqa: F401
    TIRE_TEMPLATES,
    TireConfig,
    TireOutputs,
    TireSite,
    TireTemplate,
    tire_template,
)
from sprayer_drake.machine.tires.hydroelastic import (  # noqa: F401
    HydroelasticTireConfig,
)
from sprayer_drake.machine.tires.radial_spring import (  # noqa: F401
    RadialSpringTireConfig,
)
