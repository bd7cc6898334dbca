//! The `[sim]` table.

use sim::{Backend, DynamicConfig, FaultInjection, FaultKind, SimConfig, Wheel};

use super::ScenarioError;
use super::fields::Fields;

/// The `[sim]` table: the backend, then every setting defaulting to that backend's.
pub(super) fn parse_sim(
    top: &Fields<'_>,
    forced: Option<Backend>,
) -> Result<SimConfig, ScenarioError> {
    let preset = |b: Backend| match b {
        Backend::Kinematic => SimConfig::KINEMATIC,
        Backend::Dynamic => SimConfig::DYNAMIC,
    };
    let Some(s) = top.sub("sim")? else {
        return Ok(preset(forced.unwrap_or(Backend::Kinematic)));
    };
    s.only(&[
        "backend",
        "rate_hz",
        "physics_hz",
        "posture_timeout",
        "motor_time_constant",
        "wheel_acceleration",
        "latency_periods",
        "encoder_ticks_per_rev",
        "encoder_noise",
        "slip",
        "mass",
        "inertia",
        "wheel_inertia",
        "torque_limit",
        "friction",
        "longitudinal_stiffness",
        "lateral_stiffness",
        "drive_load",
        "tyre_radius_error",
        "watchdog",
        "monitor",
        "fault",
        "fault_at",
        "fault_duration",
        "fault_strength",
    ])?;
    let named = match s.string("backend")? {
        None => Backend::Kinematic,
        Some(name) => Backend::from_name(name).ok_or_else(|| {
            s.error(
                "backend",
                format!("unknown backend {name:?} (kinematic or dynamic)"),
            )
        })?,
    };
    let mut sim = preset(forced.unwrap_or(named));
    sim.rate_hz = s.positive("rate_hz", Some(sim.rate_hz))?;
    sim.physics_hz = s.positive("physics_hz", Some(sim.physics_hz))?;
    sim.posture_timeout = s.positive("posture_timeout", Some(sim.posture_timeout))?;
    parse_drive(&s, &mut sim)?;
    sim.dynamic = parse_dynamic(&s, sim.dynamic)?;
    sim.watchdog = s.boolean("watchdog")?.unwrap_or(true);
    sim.monitor = s
        .boolean("monitor")?
        .unwrap_or(false)
        .then_some(onboard::MonitorConfig::LDS_01);
    sim.fault = parse_fault(&s)?;
    sim.validate().map(|()| sim).map_err(|e| match e {
        sim::SimError::Setting(ref setting) => s.error(setting.field(), e.to_string()),
        sim::SimError::TooHigh { field, .. } => s.error(field, e.to_string()),
        _ => s.error("(sim)", e.to_string()),
    })
}

/// The dynamic backend's body, drive and tyres.
fn parse_dynamic(s: &Fields<'_>, base: DynamicConfig) -> Result<DynamicConfig, ScenarioError> {
    let mut d = base;
    d.mass = s.positive("mass", Some(d.mass))?;
    d.inertia = s.positive("inertia", Some(d.inertia))?;
    d.wheel_inertia = s.positive("wheel_inertia", Some(d.wheel_inertia))?;
    d.torque_limit = s.positive("torque_limit", Some(d.torque_limit))?;
    d.friction = s.positive("friction", Some(d.friction))?;
    d.longitudinal_stiffness =
        s.positive("longitudinal_stiffness", Some(d.longitudinal_stiffness))?;
    d.lateral_stiffness = s.positive("lateral_stiffness", Some(d.lateral_stiffness))?;
    d.drive_load = s.positive("drive_load", Some(d.drive_load))?;
    if d.drive_load > 1.0 {
        return Err(s.error(
            "drive_load",
            format!("is a share of the weight, at most 1, got {}", d.drive_load),
        ));
    }
    if let Some(v) = s.table.get("tyre_radius_error") {
        let [r, l] = s.point("tyre_radius_error", v)?;
        if r.abs() >= 0.5 || l.abs() >= 0.5 {
            return Err(s.error(
                "tyre_radius_error",
                format!("relative errors must lie within ±0.5, got [{r}, {l}]"),
            ));
        }
        d.tyre_radius_error = (r, l);
    }
    Ok(d)
}

/// The fault names of `[sim] fault`.
const FAULTS: [&str; 8] = [
    "encoder-dropout",
    "stuck-right-wheel",
    "stuck-left-wheel",
    "weak-right-wheel",
    "weak-left-wheel",
    "latency-burst",
    "lost-commands",
    "kidnap",
];

/// `fault`, `fault_at`, `fault_duration`, `fault_strength`: one injected fault.
fn parse_fault(s: &Fields<'_>) -> Result<Option<FaultInjection>, ScenarioError> {
    let Some(name) = s.string("fault")? else {
        for key in ["fault_at", "fault_duration", "fault_strength"] {
            if s.table.contains_key(key) {
                return Err(s.error(key, "goes with fault = \"...\""));
            }
        }
        return Ok(None);
    };
    let strength = s.number("fault_strength")?;
    let kind = match name {
        "encoder-dropout" => FaultKind::EncoderDropout,
        "stuck-right-wheel" | "stuck-left-wheel" | "weak-right-wheel" | "weak-left-wheel" => {
            let wheel = if name.contains("right") {
                Wheel::Right
            } else {
                Wheel::Left
            };
            let strength = if name.starts_with("stuck") {
                0.0
            } else {
                strength.unwrap_or(0.5)
            };
            FaultKind::WeakWheel { wheel, strength }
        }
        "latency-burst" => FaultKind::LatencyBurst {
            periods: strength.unwrap_or(10.0).round() as usize,
        },
        "lost-commands" => FaultKind::LostCommands,
        "kidnap" => FaultKind::Kidnap {
            distance: strength.unwrap_or(3.0),
        },
        other => {
            return Err(s.error(
                "fault",
                format!("unknown fault {other:?} (known: {})", FAULTS.join(", ")),
            ));
        }
    };
    Ok(Some(FaultInjection {
        kind,
        at: s.number("fault_at")?.unwrap_or(10.0),
        duration: s.number("fault_duration")?.unwrap_or(f64::INFINITY),
    }))
}

/// The motors and encoders: lag, acceleration limit, latency, ticks, noise, slip.
fn parse_drive(s: &Fields<'_>, sim: &mut SimConfig) -> Result<(), ScenarioError> {
    sim.motor.time_constant = s
        .number("motor_time_constant")?
        .unwrap_or(sim.motor.time_constant);
    if let Some(a) = s.number("wheel_acceleration")? {
        // 0 means "no limit", as a TOML file cannot spell infinity portably.
        sim.motor.wheel_acceleration = if a == 0.0 { f64::INFINITY } else { a };
    }
    sim.motor.latency_periods =
        u32::try_from(s.integer("latency_periods", u64::from(sim.motor.latency_periods), 0)?)
            .map_err(|_| s.error("latency_periods", "too large"))?;
    sim.odometry.ticks_per_rev = u32::try_from(s.integer(
        "encoder_ticks_per_rev",
        u64::from(sim.odometry.ticks_per_rev),
        0,
    )?)
    .map_err(|_| s.error("encoder_ticks_per_rev", "too large"))?;
    sim.odometry.encoder_noise = s
        .number("encoder_noise")?
        .unwrap_or(sim.odometry.encoder_noise);
    sim.odometry.slip = s.number("slip")?.unwrap_or(sim.odometry.slip);
    Ok(())
}
