"""3-D replays: a Meshcat that records a run into a self-contained page."""

from pydrake.geometry import Meshcat

from sprayer_drake.scenario.config import Scenario


def replay_meshcat(scenario: Scenario) -> Meshcat:
    """A Meshcat (offline, loopback) with a three-quarter view from behind
    and to the right of the machine's start; pass it to ``simulate`` and
    save ``meshcat.StaticHtml()`` afterwards."""
    meshcat = Meshcat()
    x0 = scenario.initial_x_m
    meshcat.SetCameraPose(camera_in_world=[x0 - 14.0, -24.0, 12.0],
                          target_in_world=[x0 + 8.0, 0.0, 1.0])
    return meshcat
