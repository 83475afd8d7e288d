"""The aggressive terraced field as a family with named parameters (a
config: it imports nothing; :mod:`.aggressive` builds the field from it).

The defaults are the designed field (docs/terrain.md). A scenario carries
one as ``aggressive_terrain`` (used when its terrain is ``aggressive``), so
a study or a calibration sets any parameter by dotted path
(``aggressive_terrain.first_terrace.crest_height_m``); a terrain YAML of
``kind: aggressive`` holds the same fields.

Each terrace is a ridge across the field, skewed by ``skew_deg`` to the y
axis, whose cross-section along the direction of travel is, from the
approach side: 1 m level, a channel (down ``channel_slope_length_m`` to
``channel_depth_m`` below the field, flat for ``channel_length_m``), the
front slope up ``front_slope_length_m`` to the crest ``crest_height_m``
above the field, the crest ``crest_length_m`` long, the back slope down
``back_slope_length_m``, 1 m level; a shape-preserving cubic between those
points. The crest's centre lies where the chassis frame is at
``crossing_s`` on the paper's run (5 s standing, 1.5 m/s^2 launch to
``placement_speed_m_s``).
"""

from dataclasses import dataclass, field


@dataclass
class Undulation:
    """One undulation of the rolling field:
    ``amplitude_m * sin(2 pi x / wavelength_x_m + phase_rad)``, times
    ``cos(2 pi y / wavelength_y_m)`` unless that is 0."""

    amplitude_m: float = 0.0
    """Amplitude [m]."""
    wavelength_x_m: float = 10.0
    """Wavelength along the direction of travel [m]."""
    wavelength_y_m: float = 0.0
    """Wavelength across it [m]; 0: the same height across the field."""
    phase_rad: float = 0.0
    """Phase at x = 0 [rad]."""


@dataclass
class Terrace:
    """One terrace ridge (see the module docstring)."""

    crossing_s: float = 17.5
    """Time the chassis frame passes the crest centre on the centreline
    [s]."""
    skew_deg: float = 0.0
    """Angle of the ridge to the y axis [deg]: positive, the left wheels
    meet it first."""
    crest_height_m: float = 0.5
    """Crest above the field [m]."""
    crest_length_m: float = 1.0
    """Length of the level crest along the travel [m]."""
    front_slope_length_m: float = 4.0
    """Length of the rise from the channel floor to the crest [m]."""
    back_slope_length_m: float = 5.0
    """Length of the fall from the crest to the field [m]."""
    channel_depth_m: float = 0.2
    """Depth of the channel before the ridge below the field [m] (>= 0)."""
    channel_length_m: float = 1.0
    """Length of the channel's flat floor [m]."""
    channel_slope_length_m: float = 2.5
    """Length of the fall into the channel [m]."""


@dataclass
class AggressiveFieldConfig:
    """The aggressive field's parameters; the defaults are the designed
    field (a rolling field of three undulations and two skewed terraces,
    crossed near 17.5 s and 27.5 s at 5.36 m/s)."""

    long_wave: Undulation = field(
        default_factory=lambda: Undulation(0.25, 45.0, 0.0, 0.3)
    )
    medium_wave: Undulation = field(
        default_factory=lambda: Undulation(0.10, 17.0, 30.0, 1.1)
    )
    short_wave: Undulation = field(
        default_factory=lambda: Undulation(0.06, 9.0, 12.0, 2.0)
    )
    first_terrace: Terrace = field(
        default_factory=lambda: Terrace(crossing_s=17.5, skew_deg=25.0)
    )
    second_terrace: Terrace = field(
        default_factory=lambda: Terrace(crossing_s=27.5, skew_deg=-20.0)
    )
    level_start_m: float = 8.0
    """The field is level up to this x [m] (the machine initialises on
    level ground)."""
    fade_in_m: float = 12.0
    """Length over which the undulations fade in after it [m]."""
    placement_speed_m_s: float = 5.36
    """Set speed the crossing times are placed with [m/s] (the paper's
    run on this terrain)."""

    @property
    def undulations(self) -> tuple[Undulation, ...]:
        return (self.long_wave, self.medium_wave, self.short_wave)

    @property
    def terraces(self) -> tuple[Terrace, ...]:
        return (self.first_terrace, self.second_terrace)
