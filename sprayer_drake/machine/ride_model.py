"""The reduced ride model of the trajectory optimisation, with every
parameter taken from the same MultibodyPlant the simulation uses.

Seven degrees of freedom, small motions about the static equilibrium on
flat ground (world = chassis axes at the design pose: x forward, y left,
z up):

- the sprung mass (everything above the struts: chassis, cab, tank, engine,
  the booms held rigid at their design pose): heave ``z`` of its centre of
  mass [m], roll ``phi`` and pitch ``theta`` [rad] (positive roll lowers the
  right side, positive pitch lowers the nose, as in the RunLog);
- four unsprung masses (spindle + wheel): heave ``zu_i`` [m].

A cylinder (the strut actuator) at the strut's (x, y) pushes the sprung mass
up and its unsprung mass down with ``F0_i + u_i``: ``F0`` is the static strut
load (computed from the plant, as the air springs use it), ``u`` the
deviation the optimiser chooses. Each tire is a linear spring and damper to
the road, calibrated from the compliant-hydroelastic tire (see
:func:`calibrate_tire`). The launch's pitch load transfer enters as a known
pitch moment (see :meth:`RideModel.drive_pitch_moment_N_m`).
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import add_sprayer, compute_static_loads
from sprayer_drake.machine.tire_rig import TIRE_RADIUS_M, run_tire_rig
from sprayer_drake.terrain.library import flat

N_CORNERS = len(CORNERS)


@dataclass(frozen=True)
class TireModel:
    """Linearised vertical tire at the static load."""

    stiffness_N_m: float
    """dF/d(deflection) at the static load [N/m]."""
    damping_N_s_m: float
    """Vertical damping [N/(m/s)]: SAP's linear dissipation, relaxation
    time x stiffness."""
    static_deflection_m: float
    """Deflection at the calibration load [m]."""
    calibration_load_N: float
    rolling_resistance_s_m: float = 0.0
    """Rolling drag per unit load per unit speed [s/m]: the hydroelastic
    tire's loss is close to proportional to speed (Hunt-Crossley), so
    drag = this * load * speed, fitted at the run's speed."""


@dataclass(frozen=True)
class RideModel:
    """Parameters of the seven-degree-of-freedom ride model (SI units)."""

    sprung_mass_kg: float
    sprung_cg_m: np.ndarray
    """Sprung centre of mass in the model frame (ground under mid-wheelbase
    at the design pose) [m], (3,)."""
    sprung_inertia_kg_m2: np.ndarray
    """Rotational inertia of the sprung mass about its centre of mass,
    world axes at the design pose [kg m^2], (3, 3)."""
    unsprung_mass_kg: np.ndarray
    """Spindle + wheel per corner FL, FR, RL, RR [kg], (4,)."""
    strut_xy_m: np.ndarray
    """(x, y) of each strut / wheel centre in the model frame [m], (4, 2)."""
    corner_xy_m: np.ndarray
    """(x, y) of each chassis corner frame (where 1614 mm is held) [m]."""
    corner_height_m: np.ndarray
    """Static height of each corner frame above flat ground [m], (4,)."""
    strut_static_load_N: np.ndarray
    """Static cylinder force F0 per corner [N], (4,)."""
    seat_m: np.ndarray
    """(x, y, z) of the operator seat point in the model frame [m], (3,)."""
    wheel_centre_height_m: float
    """Static wheel-centre height above the ground [m]."""
    tire_radius_m: float
    """Free radius of the tire [m] (the road envelope's ring)."""
    tire_width_m: float
    """Tire section width [m] (the road envelope's width)."""
    tire: TireModel
    total_mass_kg: float
    gravity_m_s2: float
    """Magnitude of the plant's gravity [m/s^2]."""

    # ----- kinematics -----------------------------------------------------
    def point_heave_matrix(self, xy_m: np.ndarray) -> np.ndarray:
        """(n, 3) map from (z, phi, theta) to the vertical displacement of
        sprung points at model-frame ``xy_m`` (n, 2): z + y*phi - x*theta
        about the sprung centre of mass."""
        dx = xy_m[:, 0] - self.sprung_cg_m[0]
        dy = xy_m[:, 1] - self.sprung_cg_m[1]
        return np.column_stack([np.ones(len(xy_m)), dy, -dx])

    @property
    def strut_heave_matrix(self) -> np.ndarray:
        return self.point_heave_matrix(self.strut_xy_m)

    @property
    def corner_heave_matrix(self) -> np.ndarray:
        return self.point_heave_matrix(self.corner_xy_m)

    @property
    def rigid_mass_matrix(self) -> np.ndarray:
        """(3, 3) mass matrix of (z, phi, theta).

        The struts are prismatic joints, so the wheels roll and pitch with
        the chassis. Sideways the tires grip: the sprung mass rolls about
        the ground under its centre of mass, which then moves sideways by
        ``h_s`` times the roll angle, so the roll inertia is the one about
        the centre of mass plus ``m_s h_s^2``. Fore and aft the wheels roll
        freely (the drive governs speed, not position): the sprung mass
        pitches about its centre of mass. Yaw is not modelled."""
        M = np.zeros((3, 3))
        M[0, 0] = self.sprung_mass_kg
        M[1:, 1:] = self.sprung_inertia_kg_m2[:2, :2]
        M[1, 1] += self.sprung_mass_kg * self.sprung_cg_m[2] ** 2
        return M

    @property
    def rigid_gravity_stiffness(self) -> np.ndarray:
        """(3, 3) stiffness of (z, phi, theta) from gravity [N/m, N m/rad].

        Rolled by an angle, the centre of mass ``h_s`` above the ground
        moves over the tire contacts by ``h_s`` times it: a moment
        ``m_s g h_s`` per radian that tips further (negative stiffness; the
        cylinders must hold it). In pitch the same effect is the grade term
        of :meth:`drive_pitch_moment_N_m` (gravity along the slope against
        the traction at the ground), so it is not counted twice here."""
        K = np.zeros((3, 3))
        K[1, 1] = -(
            self.sprung_mass_kg * self.gravity_m_s2 * self.sprung_cg_m[2]
        )
        return K

    def drive_pitch_moment_N_m(
        self, acceleration_m_s2, speed_m_s, grade
    ) -> np.ndarray:
        """Pitch moment on the sprung mass from driving [N m].

        On a grade (rise per run, + uphill) gravity pulls back like an
        acceleration does, so the longitudinal load is
        ``a_eff = a + g * grade`` per unit mass. The hub motors' torque,
        ``r * (m a_eff + rolling drag)``, reacts on the chassis through the
        struts, and the strut forces that carry the sprung mass's share act
        at wheel-centre height, below its centre of mass; both pitch the
        nose up::

            M = -(m_s a_eff (h_s - r) + r (m a_eff + c_rr v m g))
        """
        g = self.gravity_m_s2
        a = np.asarray(acceleration_m_s2, dtype=float) + g * np.asarray(
            grade, dtype=float
        )
        v = np.asarray(speed_m_s, dtype=float)
        r = self.wheel_centre_height_m
        h_s = self.sprung_cg_m[2]
        m = self.total_mass_kg
        drag = self.tire.rolling_resistance_s_m * v * m * g
        return -(self.sprung_mass_kg * a * (h_s - r) + r * (m * a + drag))

    # ----- the linear system ---------------------------------------------
    def state_space(self):
        """Continuous-time ``xdot = A x + B u + E w``.

        State x (14): q = (z, phi, theta, zu_FL..zu_RR) then their rates.
        Input u (4): cylinder force deviations [N]. Disturbance w (9): road
        height under each tire (4) [m], its rate (4) [m/s], and the drive's
        pitch moment (1) [N m].
        """
        k, c = self.tire.stiffness_N_m, self.tire.damping_N_s_m
        S = self.strut_heave_matrix  # (4, 3)
        M = np.zeros((7, 7))
        M[:3, :3] = self.rigid_mass_matrix
        M[3:, 3:] = np.diag(self.unsprung_mass_kg)
        K = np.zeros((7, 7))
        C = np.zeros((7, 7))
        K[:3, :3] = self.rigid_gravity_stiffness
        K[3:, 3:] = k * np.eye(4)
        C[3:, 3:] = c * np.eye(4)
        Bq = np.zeros((7, 4))
        Bq[:3, :] = S.T  # up on the sprung
        Bq[3:, :] = -np.eye(4)  # down on unsprung
        Eq = np.zeros((7, 9))
        Eq[3:, :4] = k * np.eye(4)
        Eq[3:, 4:8] = c * np.eye(4)
        Eq[2, 8] = 1.0
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((7, 7)), np.eye(7)], [-Minv @ K, -Minv @ C]])
        B = np.vstack([np.zeros((7, 4)), Minv @ Bq])
        E = np.vstack([np.zeros((7, 9)), Minv @ Eq])
        return A, B, E

    def stroke_matrix(self) -> np.ndarray:
        """(4, 14) map from x to strut stroke (extension positive) [m]."""
        T = np.zeros((4, 14))
        T[:, :3] = self.strut_heave_matrix
        T[:, 3:7] = -np.eye(4)
        return T

    def seat_acceleration_matrix(self) -> np.ndarray:
        """(3, 3) map from the accelerations of (z, phi, theta) to the seat
        point's (x, y, z) acceleration [m/s^2] (small angles): vertical from
        heave, roll and pitch; sideways from roll about the ground,
        ``-z_seat * phi''``; fore and aft from pitch about the centre of
        mass, ``(z_seat - h_s) * theta''``."""
        A = np.zeros((3, 3))
        A[0, 2] = self.seat_m[2] - self.sprung_cg_m[2]
        A[1, 1] = -self.seat_m[2]
        A[2] = self.point_heave_matrix(self.seat_m[None, :2])[0]
        return A

    def corner_matrix(self) -> np.ndarray:
        """(4, 14) map from x to corner-frame heave [m]."""
        T = np.zeros((4, 14))
        T[:, :3] = self.corner_heave_matrix
        return T


def sprung_and_unsprung_bodies(plant: MultibodyPlant, model):
    """(sprung body indexes, unsprung body indexes per corner)."""
    unsprung = {
        c: [model.corners[c].spindle.index(), model.corners[c].wheel.index()]
        for c in CORNERS
    }
    flat_unsprung = {int(i) for ids in unsprung.values() for i in ids}
    sprung = [
        BodyIndex(i)
        for i in range(1, plant.num_bodies())
        if i not in flat_unsprung
    ]
    return sprung, unsprung


@lru_cache(maxsize=8)
def calibrate_tire(
    load_N: float,
    relaxation_time_s: float,
    speed_m_s: float,
    tire_hint_m: float = 0.0,
) -> TireModel:
    """The compliant-hydroelastic tire (corner.sdf, or its mesh at
    ``tire_hint_m`` > 0 [m]) measured on the single-tire rig on flat ground.

    - vertical stiffness: settle at 0.8, 0.9, 1.0, 1.1 and 1.2 x ``load_N``,
      the least-squares slope of load against deflection. The tire's
      polygonal mesh makes the local slope vary by about +-20 % over a few
      millimetres (a facet entering the patch), so a two-point secant over
      +-10 % is noisy; +-20 % (about +-5 mm) is also the dynamic range the
      ride model works in;
    - damping: SAP's linear dissipation, ``relaxation_time_s`` x stiffness;
    - rolling resistance: the rig's drive force rolling at ``speed_m_s``
      (mean over the last 1.5 s of 3 s), per load per speed.
    """
    factors = (0.8, 0.9, 1.0, 1.1, 1.2)
    deflection = {}
    for factor in factors:
        run = run_tire_rig(
            flat(),
            x_start_m=0.0,
            y_m=0.0,
            speed_m_s=0.0,
            duration_s=1.0,
            load_N=factor * load_N,
            tire_hint_m=tire_hint_m,
        )
        tail = run.log[run.log.time_s >= 0.8]
        deflection[factor] = TIRE_RADIUS_M - float(
            (tail.wheel_z_m - tail.ground_z_m).mean()
        )
    k = float(
        np.polyfit(
            [deflection[f] for f in factors], [f * load_N for f in factors], 1
        )[0]
    )
    run = run_tire_rig(
        flat(),
        x_start_m=0.0,
        y_m=0.0,
        speed_m_s=speed_m_s,
        duration_s=3.0,
        load_N=load_N,
        tire_hint_m=tire_hint_m,
    )
    drag = float(run.log[run.log.time_s >= 1.5].drag_N.mean())
    return TireModel(
        stiffness_N_m=k,
        damping_N_s_m=relaxation_time_s * k,
        static_deflection_m=deflection[1.0],
        calibration_load_N=load_N,
        rolling_resistance_s_m=drag / (load_N * speed_m_s),
    )


@dataclass(frozen=True)
class TireGeometry:
    """The tire's collision cylinder as the SDF declares it."""

    radius_m: float
    width_m: float
    relaxation_time_s: float
    """SAP relaxation time of the tire contact [s]."""


def tire_geometry(scene_graph, model) -> TireGeometry:
    """Radius, width and relaxation time of the FL tire's collision
    cylinder (all four corners include the same corner.sdf)."""
    inspector = scene_graph.model_inspector()
    gid = model.corners[CORNERS[0]].tire_geometries[0]
    shape = inspector.GetShape(gid)
    props = inspector.GetProximityProperties(gid)
    return TireGeometry(
        radius_m=float(shape.radius()),
        width_m=float(shape.length()),
        relaxation_time_s=float(
            props.GetProperty("material", "relaxation_time")
        ),
    )


def build_ride_model(
    plant_config: MultibodyPlantConfig,
    model_url: str,
    speed_m_s: float,
    tire_hint_m: float = 0.0,
) -> RideModel:
    """The ride model of the machine in ``model_url`` (SDF) in a plant of
    ``plant_config``, its tires' rolling resistance measured at
    ``speed_m_s`` [m/s] on the tire mesh at ``tire_hint_m`` [m] (0: the
    SDF's). Runs the single-tire rig (:func:`calibrate_tire`, cached)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    model = add_sprayer(plant, model_url)
    plant.Finalize()
    return ride_model_from_plant(
        plant,
        model,
        tire_geometry(scene_graph, model),
        speed_m_s,
        tire_hint_m,
    )


def ride_model_from_plant(
    plant: MultibodyPlant,
    model,
    tire_shape: TireGeometry,
    speed_m_s: float,
    tire_hint_m: float = 0.0,
) -> RideModel:
    """Reduce a finalized plant holding the sprayer alone (design pose);
    the tire's rolling resistance is measured at ``speed_m_s``, on the
    tire mesh at ``tire_hint_m`` [m] (0: the SDF's)."""
    context = plant.CreateDefaultContext()
    world = plant.world_frame()
    sprung, unsprung = sprung_and_unsprung_bodies(plant, model)
    M_s = plant.CalcSpatialInertia(context, world, sprung)
    mass = M_s.get_mass()
    cg = M_s.get_com()
    inertia = M_s.Shift(cg).CalcRotationalInertia().CopyToFullMatrix3()
    m_u = np.array(
        [
            sum(plant.get_body(b).default_mass() for b in unsprung[c])
            for c in CORNERS
        ]
    )
    strut_xy = model.strut_positions_xy(plant, context)
    corner_xyz = np.array(
        [
            model.corners[c]
            .corner_frame.CalcPoseInWorld(context)
            .translation()
            for c in CORNERS
        ]
    )
    wheel_z = float(
        np.mean(
            [
                plant.EvalBodyPoseInWorld(
                    context, model.corners[c].wheel
                ).translation()[2]
                for c in CORNERS
            ]
        )
    )
    loads = compute_static_loads(plant, context, model)
    tire = calibrate_tire(
        round(float(np.mean(loads.tire_load_N)), 0),
        tire_shape.relaxation_time_s,
        float(speed_m_s),
        float(tire_hint_m),
    )
    # The design pose stands the tires at their static deflection, so the
    # wheel-centre height is the loaded radius.
    return RideModel(
        sprung_mass_kg=mass,
        sprung_cg_m=cg,
        sprung_inertia_kg_m2=inertia,
        unsprung_mass_kg=m_u,
        strut_xy_m=strut_xy,
        corner_xy_m=corner_xyz[:, :2],
        corner_height_m=corner_xyz[:, 2],
        strut_static_load_N=loads.strut_load_N,
        seat_m=model.seat.CalcPoseInWorld(context).translation(),
        wheel_centre_height_m=wheel_z,
        tire_radius_m=tire_shape.radius_m,
        tire_width_m=tire_shape.width_m,
        tire=tire,
        total_mass_kg=loads.total_mass_kg,
        gravity_m_s2=float(-plant.gravity_field().gravity_vector()[2]),
    )
