"""3-D replays: a Meshcat that records a run into a self-contained page,
opening with the machine in view.

A page from ``Meshcat.StaticHtml()`` opens on the camera the Meshcat
itself was given (``SetCameraPose``); a camera moved in a browser stays in
that browser. A Meshcat never given one opens on meshcat.html's default:
3 m from the world origin, 1 m up. That is inside a 36.6 m-wide machine
standing at x = 0, and looks at bare ground once the machine has driven
off. :func:`replay_html` sets the camera on the machine's start before it
takes the page, so every replay (``simulate --replay``, ``study
--replay``, a notebook's) opens on the machine."""

from pydrake.geometry import Meshcat

from sprayer_drake.scenario.config import Scenario

CAMERA_FROM_START_M = (-14.0, -24.0, 12.0)
"""The camera, from the machine's start (x = ``initial_x_m``, y = 0, on
the ground) [m]: behind it and to its right, high enough to see both boom
tips (±18.3 m)."""
TARGET_FROM_START_M = (8.0, 0.0, 1.0)
"""Where the camera looks, from the machine's start [m]."""


def frame_machine(meshcat: Meshcat, scenario: Scenario) -> None:
    """Point ``meshcat``'s camera at ``scenario``'s machine at its start
    position: a three-quarter view from behind and to the right. A page
    ``meshcat.StaticHtml()`` takes afterwards opens on that view (so does
    a browser showing ``meshcat`` live: its camera is moved there)."""
    x0 = scenario.initial_x_m
    camera = [x0 + CAMERA_FROM_START_M[0], *CAMERA_FROM_START_M[1:]]
    target = [x0 + TARGET_FROM_START_M[0], *TARGET_FROM_START_M[1:]]
    meshcat.SetCameraPose(camera_in_world=camera, target_in_world=target)


def replay_meshcat(scenario: Scenario) -> Meshcat:
    """A Meshcat (offline, loopback) framed on the machine's start
    (:func:`frame_machine`); pass it to ``simulate`` and save
    :func:`replay_html` afterwards."""
    meshcat = Meshcat()
    frame_machine(meshcat, scenario)
    return meshcat


def replay_html(meshcat: Meshcat, scenario: Scenario) -> str:
    """The self-contained replay page of the run ``meshcat`` recorded
    (``simulate(scenario, meshcat=meshcat)``), opening with the machine at
    its start in view, whatever camera ``meshcat`` had: use it instead of
    ``meshcat.StaticHtml()``, from any Meshcat (a notebook's own
    ``Meshcat()`` included)."""
    frame_machine(meshcat, scenario)
    return meshcat.StaticHtml()
