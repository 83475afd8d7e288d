"""The readings of Table 3's three metrics: every way the paper's words
can be read, each a metric of :func:`~sprayer_drake.analysis.metrics.
compute_metrics`, the first of each the headline.

- **max_tire_load**: the four readings of :mod:`.load_readings`; the
  headline counts the four regular tires' total force, "the maximum
  recorded vertical tire force output between all four chassis suspension
  corner tires" (P:L90).
- **comfort**: the paper's equation 1 on the seat accelerometer's signal
  (the headline: "the square root of the sum of squares between each
  acceleration time series array centered around zero", P:L93), the same
  on the seat's kinematic acceleration (gravity left out), and ISO 2631-1's
  frequency-weighted a_v, the standard the paper cites; each with its band
  shares (:mod:`.comfort_bands`).
- **boom_height_std**: the standard deviation of the right outer boom
  sensor's height, "one of the outermost virtual ultrasonic sensors"
  (P:L83), and of the left one.

A study file may choose another headline per metric
(``headline_readings``); :func:`check_reading` names what is wrong.
"""

from dataclasses import dataclass

from sprayer_drake.analysis.load_readings import LOAD_READINGS


@dataclass(frozen=True)
class Reading:
    """One reading of one Table 3 metric."""

    name: str
    metric: str
    words: str


READINGS: dict[str, tuple[Reading, ...]] = {
    "max_tire_load": tuple(
        Reading(r.name, r.metric, r.words) for r in LOAD_READINGS
    ),
    "comfort": (
        Reading(
            "eq1",
            "rms_accel_comfort_m_s2",
            "the paper's equation 1, zero-centred, unweighted, on the seat "
            "accelerometer's signal",
        ),
        Reading(
            "eq1_kinematic",
            "rms_accel_comfort_kinematic_m_s2",
            "equation 1 on the seat's kinematic acceleration (gravity's "
            "share of a tilted accelerometer left out)",
        ),
        Reading(
            "iso_av",
            "iso2631_av_m_s2",
            "ISO 2631-1 a_v: Wk / Wd weighted, the axes' r.m.s. pooled",
        ),
    ),
    "boom_height_std": (
        Reading(
            "outer_right",
            "boom_height_std_mm",
            "the right outer sensor's height SD (P:L83, 'one of the "
            "outermost')",
        ),
        Reading(
            "outer_left",
            "boom_height_std_L_outer_mm",
            "the left outer sensor's height SD",
        ),
    ),
}
"""Per Table 3 metric (the key), its readings, the headline first."""
HEADLINE = {quantity: readings[0] for quantity, readings in READINGS.items()}


def reading(quantity: str, name: str) -> Reading:
    """The reading ``name`` of ``quantity``; KeyError if there is none."""
    for r in READINGS[quantity]:
        if r.name == name:
            return r
    raise KeyError(name)


def check_reading(quantity: str, name: str) -> str:
    """What is wrong with choosing reading ``name`` for ``quantity``, or
    ''."""
    if quantity not in READINGS:
        return (
            f"unknown Table 3 metric {quantity!r} (known: "
            f"{', '.join(READINGS)})"
        )
    names = [r.name for r in READINGS[quantity]]
    if name not in names:
        return (
            f"unknown reading {name!r} of {quantity} (known: "
            f"{', '.join(names)})"
        )
    return ""
