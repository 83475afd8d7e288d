"""The radial-spring ride tire (machine/tires/radial_spring.py), its force
law evaluated directly at chosen wheel states on chosen grounds: the
measured load-deflection on flat ground, enveloping a step, an uneven
load across a twisted section, traction within the friction circle, and
its parameters checked."""

import numpy as np
import pytest

from sprayer_drake.core.errors import InputError
from sprayer_drake.machine.tires.radial_spring import (
    REGULAR_DEFLECTION_M,
    REGULAR_LOAD_N,
    RadialSpringTire,
    RadialSpringTireConfig,
    RadialSpringTires,
    TireGeometry,
)
from sprayer_drake.terrain.grid import GridTerrain

R = 0.931
WIDTH = 0.38


class _Body:
    def index(self):
        return 1


def tires(config=None, radius=R, step_s=0.0):
    geometry = TireGeometry(
        body=_Body(),
        p_BC=np.zeros(3),
        axle_B=np.array([0.0, 1.0, 0.0]),
        radius_m=radius,
        width_m=WIDTH,
    )
    # the regular wheel's spin inertia over R^2 along, and a quarter of a
    # machine's coupled mass across, at half the explicit limit at 2 ms
    damping = 0.5 / 0.002 * np.array([[181.4 / R**2, 4000.0]])
    return lambda terrain: RadialSpringTires(
        [geometry],
        config or RadialSpringTireConfig(),
        terrain,
        damping,
        step_s,
    )


def ground(z_of_xy):
    xs = np.linspace(-5.0, 5.0, 2001)
    ys = np.linspace(-3.0, 3.0, 61)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return GridTerrain("test", xs, ys, z_of_xy(X, Y))


def at(system, centre_z, v=(0.0, 0.0, 0.0), spin=0.0, x=0.0):
    """Contact point, force and load of a wheel with its centre at
    (x, 0, centre_z), moving at ``v`` [m/s], spinning at ``spin`` [rad/s]
    about its (world y) axle."""
    X = np.zeros((1, 3, 4))
    X[0, :, :3] = np.eye(3)
    X[0, :, 3] = [x, 0.0, centre_z]
    V = np.array([[0.0, spin, 0.0, *v]])
    row = system.evaluate(X, V)[0]
    return row[:3], row[3:6], row[6]


def test_flat_ground_load_is_the_measured_curve():
    system = tires()(ground(lambda X, Y: 0.0 * X))
    for load, deflection in zip(REGULAR_LOAD_N, REGULAR_DEFLECTION_M):
        contact, force, fz = at(system, R - deflection)
        assert fz == pytest.approx(load, rel=0.01), load
        assert force[2] == pytest.approx(fz)
        assert abs(force[0]) < 1e-6 * load and abs(force[1]) < 1e-6 * load
        assert contact[2] == pytest.approx(0.0, abs=0.01)
    # and nothing in the air
    assert at(system, R + 0.01)[2] == 0.0


def test_the_same_curve_at_half_the_radius():
    system = tires(radius=0.4655)(ground(lambda X, Y: 0.0 * X))
    _, _, fz = at(system, 0.4655 - 0.0503)
    assert fz == pytest.approx(31333.0, rel=0.01)


def test_a_step_ahead_pushes_the_wheel_up_and_back():
    """A 50 mm step 0.25 m ahead of the contact: the forward springs meet
    it first, and push back as a real tire envelops an obstacle."""
    step = ground(lambda X, Y: np.where(X > 0.25, 0.05, 0.0))
    flat = ground(lambda X, Y: 0.0 * X)
    deflection = 0.05
    _, f_step, fz_step = at(tires()(step), R - deflection)
    _, _, fz_flat = at(tires()(flat), R - deflection)
    assert fz_step > fz_flat
    assert f_step[0] < -0.05 * fz_step  # backward


def test_a_twisted_section_loads_its_high_side():
    twist = ground(lambda X, Y: 0.1 * Y)  # higher to the left (+y)
    contact, _, fz = at(tires()(twist), R - 0.05)
    assert fz > 0 and contact[1] > 0.02


def test_traction_is_within_the_friction_circle():
    system = tires()(ground(lambda X, Y: 0.0 * X))
    z = R - 0.06
    # rolling freely at 5 m/s: only the rolling resistance
    _, force, fz = at(system, z, v=(5.0, 0.0, 0.0), spin=5.0 / (R - 0.06))
    rolling = RadialSpringTireConfig().rolling_resistance
    assert force[0] == pytest.approx(-rolling * fz, rel=0.05)
    # spinning 10 % fast: a forward force that grows with the slip
    _, small, _ = at(system, z, v=(5.0, 0.0, 0.0), spin=5.05 / (R - 0.06))
    _, large, _ = at(system, z, v=(5.0, 0.0, 0.0), spin=5.5 / (R - 0.06))
    assert 0 < small[0] < large[0] <= 0.8 * fz + 1e-6
    # locked and sliding: the friction limit, backward
    _, locked, fz = at(system, z, v=(5.0, 0.0, 0.0), spin=0.0)
    assert np.hypot(locked[0], locked[1]) == pytest.approx(0.8 * fz, rel=1e-6)
    assert locked[0] < 0


@pytest.mark.parametrize(
    "field, value",
    [
        ("spokes", 1),
        ("tracks", 0),
        ("arc_deg", 90.0),
        ("friction", -0.1),
        ("slip_damping_factor", 0.0),
        ("slip_damping_factor", 2.0),
        ("deflection_m", [0.05]),
        ("load_N", [40e3, 16e3, 24e3, 31e3, 33e3, 64e3, 96e3]),
    ],
)
def test_a_parameter_out_of_range_is_refused_naming_it(field, value):
    config = RadialSpringTireConfig(**{field: value})
    with pytest.raises(InputError) as error:
        RadialSpringTire.validate(config, "s.yaml", "tire")
    assert "tire." in str(error.value)


def test_the_slip_forces_of_every_tire_are_stable_together():
    """The tangential forces are explicit, and the optimized machine's
    eight tires push one chassis: at each tire's own carried mass the
    sideways damping was past the explicit limit for the eight together,
    and the sideways forces flipped between the friction limits at every
    step. The damping from the plant's coupled mobility keeps
    dt G C's eigenvalues within the factor (below the limit of 2), and
    the tires quiet."""
    from pydrake.systems.analysis import Simulator

    from sprayer_drake.machine.tires.radial_spring import contact_mobility
    from sprayer_drake.scenario import load_scenario
    from sprayer_drake.sim.diagram import build_diagram

    fast = {"model": "radial_spring"}
    sd = build_diagram(
        load_scenario(
            None,
            {
                "suspension": "optimized",
                "terrain": "aggressive",
                "speed_m_s": 5.36,
                "duration_s": 7.0,
                "tire": fast,
                "optimization": {"tire": fast},
            },
        )
    )
    groups = [
        s for s in sd.diagram.GetSystems() if isinstance(s, RadialSpringTires)
    ]
    assert len(groups) == 2
    bodies = [
        sd.plant.get_body(b) for g in groups for b in map_bodies(g._bodies)
    ]
    G = contact_mobility(
        sd.plant, sd.plant.CreateDefaultContext(), bodies, sd.terrain
    )
    C = np.concatenate([g._slip_damping for g in groups]).ravel()
    step = sd.plant.time_step()
    eigen = np.linalg.eigvals(step * G * C[None, :]).real
    factor = RadialSpringTireConfig().slip_damping_factor
    assert eigen.max() <= factor * (1 + 1e-9)
    simulator = Simulator(sd.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(6.0)
    root = simulator.get_context()
    for k in range(1, 6):
        simulator.AdvanceTo(6.0 + k * step)
        for g in groups:
            rows = g._rows.Eval(g.GetMyContextFromRoot(root))
            # sideways force within 5 % of the load (it was at mu = 0.8)
            assert np.all(np.abs(rows[:, 4]) < 0.05 * rows[:, 6]), rows


def map_bodies(indices):
    from pydrake.multibody.tree import BodyIndex

    return [BodyIndex(i) for i in indices]


def test_the_compiled_law_reads_the_ground_the_terrain_reports():
    """The law's own height lookup (compiled, one point at a time) is the
    terrain's: the same height and slopes on an uneven grid, at random
    points inside and outside it and on its lines."""
    from sprayer_drake.terrain.grid_lookup import (
        height_and_slope_at as grid_height_and_slope,
    )

    rng = np.random.default_rng(7)
    xs = np.unique(np.concatenate([[-4.0, 4.0], rng.uniform(-4, 4, 60)]))
    ys = np.unique(np.concatenate([[-2.0, 2.0], rng.uniform(-2, 2, 15)]))
    terrain = GridTerrain(
        "uneven", xs, ys, rng.normal(0.0, 0.1, (len(xs), len(ys)))
    )
    x = np.concatenate([rng.uniform(-5, 5, 400), xs, [-4.0, 4.0, 9.0]])
    y = np.concatenate([rng.uniform(-3, 3, 400), ys[0] + 0 * xs, [2, 2, -9]])
    expected = np.array(terrain.height_and_slope(x, y)).T
    lookup = (
        xs,
        ys,
        1.0 / np.diff(xs),
        1.0 / np.diff(ys),
        terrain.z.ravel(),
    )
    got = np.array(
        [grid_height_and_slope(*lookup, a, b) for a, b in zip(x, y)]
    )
    assert np.all(np.abs(got - expected) <= 1e-12 * (1 + np.abs(expected)))
    # outside the grid along x: the edge's height, no slope along x
    assert got[-1, 1] == 0.0 and got[-1, 2] == 0.0


def test_step_damping_adds_the_step_to_the_relaxation_time():
    """A wheel compressing at 0.1 m/s: the damping force is the local
    stiffness times the relaxation time, and with ``step_damping`` times
    the relaxation time plus the step (the implicit step's damping)."""
    from dataclasses import replace

    flat = ground(lambda X, Y: 0.0 * X)
    base = RadialSpringTireConfig()
    still = at(tires(base)(flat), R - 0.05)[2]
    falling = at(tires(base)(flat), R - 0.05, v=(0.0, 0.0, -0.1))[2]

    with_step = tires(replace(base, step_damping=True), step_s=0.002)(flat)
    falling_stepped = at(with_step, R - 0.05, v=(0.0, 0.0, -0.1))[2]
    # (F - F_static) is proportional to the relaxation time
    ratio = (falling_stepped - still) / (falling - still)
    assert ratio == pytest.approx((0.005 + 0.002) / 0.005, rel=1e-6)
    # off, the step changes nothing
    without = tires(base, step_s=0.002)(flat)
    assert at(without, R - 0.05, v=(0.0, 0.0, -0.1))[2] == falling
