"""Physical and structural checks of a :class:`Scenario`: the first fault
is an :class:`InputError` naming the field."""

import math

from pydrake.systems.analysis import GetIntegrationSchemes

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.naming import BOOM_SENSORS
from sprayer_drake.core.paths import resolve_model_url
from sprayer_drake.core.protocol import is_whole_multiple
from sprayer_drake.machine.tires import TIRE_TEMPLATES
from sprayer_drake.scenario.config import (
    ACTIVE_CONTROLLERS,
    CONTACT_APPROXIMATIONS,
    CONTACT_MODELS,
    SETPOINT_HOLDS,
    TRAJOPT_SOLVERS,
    ActiveSuspensionConfig,
    BoomControllerConfig,
    DriveConfig,
    Scenario,
    SensorConfig,
    TrajoptConfig,
)
from sprayer_drake.suspension.optimization_leg import check_leg
from sprayer_drake.suspension.variants import variant_class
from sprayer_drake.terrain.aggressive import check_aggressive_config
from sprayer_drake.terrain.specs import validate_terrain_spec


def _require(condition: bool, message: str, source: str, name: str) -> None:
    if not condition:
        raise InputError(message, source=source, field=name)


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0.0


def _non_negative(value: float) -> bool:
    return math.isfinite(value) and value >= 0.0


def validate_scenario(s: Scenario, source: str = "<scenario>") -> None:
    """Physical and structural checks; raises InputError on the first fault."""
    try:
        variant = variant_class(s.suspension)
    except InputError as exc:
        raise InputError(exc.detail, source=source, field=exc.field) from None
    try:
        fault = check_aggressive_config(s.aggressive_terrain)
        if fault is not None:
            raise InputError(fault[1], field=f"aggressive_terrain.{fault[0]}")
        validate_terrain_spec(s.terrain, s.aggressive_terrain)
        resolve_model_url(s.model_url)
    except InputError as exc:
        where = f" ({exc.source})" if exc.source else ""
        raise InputError(
            exc.detail + where, source=source, field=exc.field
        ) from None
    _require(
        _positive(s.duration_s),
        f"must be a positive number of seconds, got {s.duration_s}",
        source,
        "duration_s",
    )
    _require(
        math.isfinite(s.initial_x_m), "must be finite", source, "initial_x_m"
    )
    _require(
        _non_negative(s.metrics_start_s),
        f"must be >= 0 s, got {s.metrics_start_s}",
        source,
        "metrics_start_s",
    )

    p = s.plant
    continuous = is_continuous(s)
    _require(
        _positive(p.time_step) or continuous,
        f"must be > 0 s (a discrete plant; 0, a continuous plant, only "
        f"with simulator.integration_scheme: {CENIC}), got {p.time_step}",
        source,
        "plant.time_step",
    )
    _validate_simulator(s.simulator, source)
    _require(
        p.contact_model in CONTACT_MODELS,
        f"must be one of {', '.join(CONTACT_MODELS)}, got "
        f"'{p.contact_model}' (terrain contact must not fall back to "
        "point contact on a mesh's convex hull)",
        source,
        "plant.contact_model",
    )
    _require(
        p.discrete_contact_approximation in CONTACT_APPROXIMATIONS,
        f"must be one of {', '.join(CONTACT_APPROXIMATIONS)}, got "
        f"'{p.discrete_contact_approximation}'",
        source,
        "plant.discrete_contact_approximation",
    )
    _require(
        p.use_sampled_output_ports,
        "must stay true (Python systems read sampled plant outputs, "
        "which avoids algebraic loops)",
        source,
        "plant.use_sampled_output_ports",
    )

    if continuous:
        # CENIC's constraints carry a 1/dt term and blow up on the sub-ulp
        # steps a decimal publish period leaves (Drake issue 24403)
        _require(
            _positive(s.log_period_s)
            and (s.log_period_s * 2**30).is_integer(),
            f"must be an exact binary fraction of a second under "
            f"{CENIC} (e.g. 1/512 = 0.001953125), got {s.log_period_s}",
            source,
            "log_period_s",
        )
    else:
        ratio = (
            s.log_period_s / p.time_step if _positive(s.log_period_s) else 0
        )
        _require(
            _positive(s.log_period_s)
            and ratio >= 1 - 1e-9
            and abs(ratio - round(ratio)) < 1e-6,
            f"must be a whole multiple of plant.time_step ({p.time_step} "
            f"s), got {s.log_period_s}",
            source,
            "log_period_s",
        )

    a = s.air_spring
    for name in (
        "effective_area_m2",
        "gas_volume_nominal_m3",
        "atmospheric_pressure_Pa",
    ):
        value = getattr(a, name)
        _require(
            _positive(value),
            f"must be > 0, got {value}",
            source,
            f"air_spring.{name}",
        )
    _require(
        1.0 <= a.polytropic_exponent <= 1.67,
        "must lie in [1, 1.67] (isothermal .. monatomic adiabatic), got "
        f"{a.polytropic_exponent}",
        source,
        "air_spring.polytropic_exponent",
    )
    _require(
        math.isfinite(a.effective_area_gradient_m),
        "must be finite",
        source,
        "air_spring.effective_area_gradient_m",
    )
    for name in ("damping_compression_N_s_m", "damping_rebound_N_s_m"):
        value = getattr(a, name)
        _require(
            _non_negative(value),
            f"must be >= 0 (a damper dissipates), got {value}",
            source,
            f"air_spring.{name}",
        )

    _require(
        _positive(s.speed_m_s) and s.speed_m_s <= 15.0,
        f"must be a set speed in (0, 15] m/s, got {s.speed_m_s}",
        source,
        "speed_m_s",
    )
    _require(
        0.3 <= s.boom_target_height_m <= 3.0,
        "must lie in [0.3, 3.0] m (booms above ground, within lift "
        f"range), got {s.boom_target_height_m}",
        source,
        "boom_target_height_m",
    )
    o = s.optimization
    _all_positive(
        o,
        ("stiffness_N_m", "equilibrium_m", "initial_m", "effort_limit_N"),
        source,
        "optimization",
    )
    _require(
        _non_negative(o.damping_N_s_m),
        f"must be >= 0 N/(m/s), got {o.damping_N_s_m}",
        source,
        "optimization.damping_N_s_m",
    )
    name, message = check_leg(o.leg_radius_m, o.leg_stiffness_factor)
    _require(not name, message, source, f"optimization.{name}")
    for where, tire in (("tire", s.tire), ("optimization.tire", o.tire)):
        TIRE_TEMPLATES[tire.model].validate(tire, source, where)
    _validate_drive(s.drive, source)
    _validate_sensors(s.sensors, s.plant.time_step, source)
    _validate_boom_controller(s.boom_controller, source)
    _validate_boom_ground(s, source)
    _validate_trajopt(s.trajopt, source)
    _validate_active(s.active, source)
    variant.validate(s, source)

    h = s.hard_stop
    _require(
        _positive(h.travel_m),
        f"must be > 0 m, got {h.travel_m}",
        source,
        "hard_stop.travel_m",
    )
    _validate_spring_damper(h, source, "hard_stop")
    # The area must stay positive over the whole travel (plus margin).
    area_at_stops = [
        a.effective_area_m2 + a.effective_area_gradient_m * d
        for d in (-2 * h.travel_m, 2 * h.travel_m)
    ]
    _require(
        min(area_at_stops) > 0,
        "makes the effective area non-positive within twice the hard-"
        "stop travel",
        source,
        "air_spring.effective_area_gradient_m",
    )


def _validate_trajopt(t: TrajoptConfig, source: str) -> None:
    _require(
        _positive(t.knot_period_s) and t.knot_period_s <= 0.01 + 1e-12,
        f"must lie in (0, 0.01] s, got {t.knot_period_s}",
        source,
        "trajopt.knot_period_s",
    )
    for name in ("height_scale_m", "force_scale_N", "force_rate_scale_N_s"):
        value = getattr(t, name)
        _require(
            _positive(value),
            f"must be > 0, got {value}",
            source,
            f"trajopt.{name}",
        )
    for name in (
        "force_weight",
        "force_rate_weight",
        "cab_acceleration_weight",
        "replay_stroke_kp_N_m",
        "replay_stroke_kd_N_s_m",
    ):
        value = getattr(t, name)
        _require(
            _non_negative(value),
            f"must be >= 0, got {value}",
            source,
            f"trajopt.{name}",
        )
    _require(
        t.solver in TRAJOPT_SOLVERS,
        f"must be one of {', '.join(TRAJOPT_SOLVERS)}, got '{t.solver}'",
        source,
        "trajopt.solver",
    )
    lim = t.limits
    for name in ("stroke_m", "force_max_N", "stroke_rate_m_s"):
        value = getattr(lim, name)
        _require(
            _non_negative(value),
            f"must be >= 0 (0 = no limit), got {value}",
            source,
            f"trajopt.limits.{name}",
        )
    _require(
        _non_negative(lim.tire_load_min_N),
        f"must be >= 0 N, got {lim.tire_load_min_N}",
        source,
        "trajopt.limits.tire_load_min_N",
    )
    _require(
        math.isfinite(lim.force_min_N) and lim.force_min_N <= 0.0,
        f"must be <= 0 N (a pull limit; 0 = no limit), got {lim.force_min_N}",
        source,
        "trajopt.limits.force_min_N",
    )


CENIC = "cenic"
"""Drake's error-controlled integrator for a continuous plant with
contact (the one integrator measured here on the continuous plant,
docs/performance.md, "CENIC")."""


def is_continuous(s: Scenario) -> bool:
    """Whether the scenario integrates the continuous plant (``plant.
    time_step`` 0 under CENIC) instead of stepping the discrete one."""
    return s.plant.time_step == 0.0 and (
        s.simulator.integration_scheme == CENIC
    )


def _validate_simulator(c, source: str) -> None:
    schemes = GetIntegrationSchemes()
    _require(
        c.integration_scheme in schemes,
        f"must be one of {', '.join(schemes)}, got '{c.integration_scheme}'",
        source,
        "simulator.integration_scheme",
    )
    _all_positive(c, ("max_step_size", "accuracy"), source, "simulator")
    _require(
        _non_negative(c.target_realtime_rate),
        f"must be >= 0 (0: as fast as possible), got {c.target_realtime_rate}",
        source,
        "simulator.target_realtime_rate",
    )
    _require(
        c.start_time == 0.0,
        f"must be 0 s (a run starts at rest at t = 0), got {c.start_time}",
        source,
        "simulator.start_time",
    )
    _require(
        not getattr(c, "publish_every_time_step", False),
        "must stay false (the loggers sample at log_period_s; Drake 1.54 "
        "removed it)",
        source,
        "simulator.publish_every_time_step",
    )


def _validate_active(a: ActiveSuspensionConfig, source: str) -> None:
    """The active suspension's fields, each on its own (how the control
    period fits the plant's step is the active variant's check, made only
    when it runs the scenario)."""
    act, c = a.actuator, a.control
    _all_positive(
        act,
        (
            "bandwidth_Hz",
            "control_period_s",
            "bore_m",
            "supply_pressure_Pa",
            "flow_max_m3_s",
            "pump_power_max_W",
            "stroke_m",
            "cushion_m",
        ),
        source,
        "active.actuator",
    )
    _require(
        _non_negative(act.delay_s)
        and is_whole_multiple(act.delay_s, act.control_period_s),
        f"must be >= 0 and a whole number of control periods "
        f"({act.control_period_s} s), got {act.delay_s}",
        source,
        "active.actuator.delay_s",
    )
    _require(
        _non_negative(act.rod_m) and act.rod_m < act.bore_m,
        f"must lie in [0, bore_m = {act.bore_m}) m, got {act.rod_m}",
        source,
        "active.actuator.rod_m",
    )
    _require(
        c.controller in ACTIVE_CONTROLLERS,
        f"must be one of {', '.join(ACTIVE_CONTROLLERS)}, got "
        f"'{c.controller}'",
        source,
        "active.control.controller",
    )
    for name in ("skyhook_N_s_m", "groundhook_N_s_m"):
        _require(
            _non_negative(getattr(c, name)),
            f"must be >= 0 N/(m/s), got {getattr(c, name)}",
            source,
            f"active.control.{name}",
        )
    _require(
        0.0 <= c.hybrid_skyhook_share <= 1.0,
        f"must lie in [0, 1], got {c.hybrid_skyhook_share}",
        source,
        "active.control.hybrid_skyhook_share",
    )
    _all_positive(
        c,
        (
            "lqr_corner_height_m",
            "lqr_tire_deflection_m",
            "lqr_acceleration_m_s2",
            "lqr_force_N",
        ),
        source,
        "active.control",
    )
    for name in ("preview_range_m", "preview_latency_s", "preview_noise_m"):
        _require(
            _non_negative(getattr(c, name)),
            f"must be >= 0, got {getattr(c, name)}",
            source,
            f"active.control.{name}",
        )
    _require(
        c.preview_noise_seed >= 0,
        f"must be >= 0, got {c.preview_noise_seed}",
        source,
        "active.control.preview_noise_seed",
    )
    _require(
        _non_negative(c.preview_horizon_s)
        and _positive(act.control_period_s)
        and is_whole_multiple(c.preview_horizon_s, act.control_period_s),
        f"must be >= 0 and a whole number of control periods "
        f"({act.control_period_s} s), got {c.preview_horizon_s}",
        source,
        "active.control.preview_horizon_s",
    )


def _all_positive(config, names, source: str, prefix: str) -> None:
    """Each of ``config``'s fields ``names`` is > 0."""
    for name in names:
        value = getattr(config, name)
        _require(
            _positive(value),
            f"must be > 0, got {value}",
            source,
            f"{prefix}.{name}",
        )


def _validate_spring_damper(config, source: str, prefix: str) -> None:
    """``config.stiffness_N_m`` > 0 and ``config.damping_N_s_m`` >= 0."""
    _require(
        _positive(config.stiffness_N_m),
        f"must be > 0 N/m (a stiffness), got {config.stiffness_N_m}",
        source,
        f"{prefix}.stiffness_N_m",
    )
    _require(
        _non_negative(config.damping_N_s_m),
        f"must be >= 0 N/(m/s), got {config.damping_N_s_m}",
        source,
        f"{prefix}.damping_N_s_m",
    )


def _validate_boom_ground(s: Scenario, source: str) -> None:
    c = s.boom_contact
    _validate_spring_damper(c, source, "boom_contact")
    _require(
        _non_negative(c.friction) and c.friction <= 2.0,
        f"must lie in [0, 2], got {c.friction}",
        source,
        "boom_contact.friction",
    )
    _require(
        _positive(c.slip_regularisation_m_s),
        f"must be > 0 m/s, got {c.slip_regularisation_m_s}",
        source,
        "boom_contact.slip_regularisation_m_s",
    )
    b = s.breakaway
    _all_positive(
        b, ("breakout_torque_N_m", "stiffness_N_m_rad"), source, "breakaway"
    )
    _require(
        _non_negative(b.damping_N_m_s_rad),
        f"must be >= 0 N*m/(rad/s), got {b.damping_N_m_s_rad}",
        source,
        "breakaway.damping_N_m_s_rad",
    )


def _validate_drive(d: DriveConfig, source: str) -> None:
    _require(
        _non_negative(d.start_s),
        f"must be >= 0 s, got {d.start_s}",
        source,
        "drive.start_s",
    )
    for name in (
        "acceleration_m_s2",
        "wheel_torque_limit_N_m",
        "power_limit_W",
        "update_period_s",
    ):
        value = getattr(d, name)
        _require(
            _positive(value),
            f"must be > 0, got {value}",
            source,
            f"drive.{name}",
        )
    for name in (
        "speed_kp_N_s_m",
        "speed_ki_N_m",
        "heading_kp_N_m_rad",
        "yaw_rate_kd_N_m_s_rad",
        "lateral_gain_rad_m",
    ):
        value = getattr(d, name)
        _require(
            _non_negative(value),
            f"must be >= 0 (a negative gain destabilises), got {value}",
            source,
            f"drive.{name}",
        )


def _validate_sensors(c: SensorConfig, time_step: float, source: str) -> None:
    _require(
        _positive(c.sample_period_s),
        f"must be > 0 s, got {c.sample_period_s}",
        source,
        "sensors.sample_period_s",
    )
    ratio = (
        c.latency_s / c.sample_period_s if _positive(c.sample_period_s) else -1
    )
    _require(
        _non_negative(c.latency_s) and abs(ratio - round(ratio)) < 1e-6,
        f"must be >= 0 and a whole number of sample periods "
        f"({c.sample_period_s} s), got {c.latency_s}",
        source,
        "sensors.latency_s",
    )
    _require(
        _non_negative(c.noise_std_m),
        f"must be >= 0 m, got {c.noise_std_m}",
        source,
        "sensors.noise_std_m",
    )
    _require(
        _non_negative(c.initialisation_s),
        f"must be >= 0 s, got {c.initialisation_s}",
        source,
        "sensors.initialisation_s",
    )
    _require(
        c.noise_seed >= 0,
        f"must be >= 0, got {c.noise_seed}",
        source,
        "sensors.noise_seed",
    )
    for name, y in c.positions_y_m.items():
        _require(
            name in BOOM_SENSORS,
            f"unknown sensor (known: {', '.join(BOOM_SENSORS)})",
            source,
            f"sensors.positions_y_m.{name}",
        )
        _require(
            math.isfinite(y),
            "must be finite",
            source,
            f"sensors.positions_y_m.{name}",
        )


def _validate_boom_controller(b: BoomControllerConfig, source: str) -> None:
    for loop in ("lift", "tilt", "roll"):
        gains = getattr(b, loop)
        for name in ("kp_1_s", "ki_1_s2", "kd", "antiwindup_1_s"):
            value = getattr(gains, name)
            _require(
                _non_negative(value),
                f"must be >= 0 (a negative gain makes the loop push the "
                f"boom away from the target), got {value}",
                source,
                f"boom_controller.{loop}.{name}",
            )
        _require(
            _positive(gains.derivative_filter_s),
            f"must be > 0 s, got {gains.derivative_filter_s}",
            source,
            f"boom_controller.{loop}.derivative_filter_s",
        )
    for name in (
        "lift_speed_limit_m_s",
        "tilt_rate_limit_rad_s",
        "valve_time_constant_s",
        "update_period_s",
    ):
        value = getattr(b, name)
        _require(
            _positive(value),
            f"must be > 0, got {value}",
            source,
            f"boom_controller.{name}",
        )
    _require(
        b.setpoint_hold in SETPOINT_HOLDS,
        f"must be one of {', '.join(SETPOINT_HOLDS)}, got '{b.setpoint_hold}'",
        source,
        "boom_controller.setpoint_hold",
    )
