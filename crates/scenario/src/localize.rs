//! The `[localization]` table: AMCL's settings under nav2_amcl's names, whether the robot
//! localizes at all (by default when it drives a map with a lidar), and where the filter
//! starts (the scenario's start, or nowhere: global localization).

use localization::{FieldModel, Initial, LocalizationConfig, LocalizationError};
use model::Pose;
use toml::Value;

use super::ScenarioError;
use super::fields::Fields;

/// What the scenario says of localization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizationSetting {
    /// `enabled`, when the file (or `--no-localization`) says; otherwise the default rule
    /// ([`super::Scenario::localizes`]).
    pub enabled: Option<bool>,
    /// The filter's settings.
    pub config: LocalizationConfig,
    /// Start from no pose at all (`global = true`).
    pub global: bool,
    /// Standard deviations of the initial pose's x, y (m) and θ (rad) round the start.
    pub initial_std: [f64; 3],
}

impl LocalizationSetting {
    /// No table: diffbot's defaults ([`LocalizationConfig::DEFAULT`]), the start known to
    /// 5 cm and 0.05 rad.
    pub const DEFAULT: Self = Self {
        enabled: None,
        config: LocalizationConfig::DEFAULT,
        global: false,
        initial_std: [0.05, 0.05, 0.05],
    };

    /// Where the filter starts for a robot starting at `start`.
    pub fn initial(&self, start: Pose) -> Initial {
        if self.global {
            Initial::Global
        } else {
            Initial::Pose {
                pose: start,
                std: self.initial_std,
            }
        }
    }
}

const KEYS: [&str; 27] = [
    "enabled",
    "do_beamskip",
    "beam_skip_distance",
    "beam_skip_threshold",
    "beam_skip_error_threshold",
    "laser_model_type",
    "global",
    "initial_std",
    "min_particles",
    "max_particles",
    "global_particles",
    "pf_err",
    "pf_z",
    "z_hit",
    "z_rand",
    "sigma_hit",
    "laser_likelihood_max_dist",
    "max_beams",
    "update_min_d",
    "update_min_a",
    "resample_interval",
    "alpha1",
    "alpha2",
    "alpha3",
    "alpha4",
    "recovery_alpha_slow",
    "recovery_alpha_fast",
];

/// `[localization]`, or the defaults.
pub(super) fn parse_localization(top: &Fields<'_>) -> Result<LocalizationSetting, ScenarioError> {
    let mut s = LocalizationSetting::DEFAULT;
    let Some(t) = top.sub("localization")? else {
        return Ok(s);
    };
    t.only(&KEYS)?;
    s.enabled = t.boolean("enabled")?;
    s.global = t.boolean("global")?.unwrap_or(false);
    if let Some(v) = t.table.get("initial_std") {
        s.initial_std = three(&t, v)?;
    }
    let c = &mut s.config;
    match t.string("laser_model_type")? {
        None => {}
        Some("likelihood_field") => c.sensor.kind = FieldModel::Nav2,
        Some("likelihood_field_product") => c.sensor.kind = FieldModel::Product,
        Some(other) => {
            return Err(t.error(
                "laser_model_type",
                format!(
                    "unknown model {other:?} (likelihood_field_product, the default, or nav2's likelihood_field)"
                ),
            ));
        }
    }
    let count = |key: &str, default: usize| -> Result<usize, ScenarioError> {
        Ok(t.integer(key, default as u64, 1)? as usize)
    };
    c.sampling.min_particles = count("min_particles", c.sampling.min_particles)?;
    c.sampling.max_particles = count("max_particles", c.sampling.max_particles)?;
    c.global_particles = count("global_particles", c.global_particles)?;
    c.max_beams = count("max_beams", c.max_beams)?;
    c.resample_interval = count("resample_interval", c.resample_interval)?;
    let number = |key: &str, v: &mut f64| -> Result<(), ScenarioError> {
        if let Some(n) = t.number(key)? {
            *v = n;
        }
        Ok(())
    };
    number("pf_err", &mut c.sampling.pf_err)?;
    number("pf_z", &mut c.sampling.pf_z)?;
    number("recovery_alpha_slow", &mut c.sampling.alpha_slow)?;
    number("recovery_alpha_fast", &mut c.sampling.alpha_fast)?;
    number("z_hit", &mut c.sensor.z_hit)?;
    number("z_rand", &mut c.sensor.z_rand)?;
    number("sigma_hit", &mut c.sensor.sigma_hit)?;
    number("laser_likelihood_max_dist", &mut c.sensor.max_dist)?;
    number("update_min_d", &mut c.update_min_d)?;
    number("update_min_a", &mut c.update_min_a)?;
    number("alpha1", &mut c.motion.alpha1)?;
    number("alpha2", &mut c.motion.alpha2)?;
    number("alpha3", &mut c.motion.alpha3)?;
    number("alpha4", &mut c.motion.alpha4)?;
    beam_skip(&t, c)?;
    c.validate().map_err(|e| match e {
        LocalizationError::Setting(e) => t.error(e.field(), e.to_string()),
        other => t.error("(table)", other.to_string()),
    })?;
    Ok(s)
}

/// `do_beamskip` and its three numbers (on by default, [`localization::BeamSkip::DEFAULT`]).
fn beam_skip(t: &Fields<'_>, c: &mut LocalizationConfig) -> Result<(), ScenarioError> {
    let on = t.boolean("do_beamskip")?.unwrap_or(c.beam_skip.is_some());
    let mut skip = c.beam_skip.unwrap_or(localization::BeamSkip::DEFAULT);
    for (key, v) in [
        ("beam_skip_distance", &mut skip.distance),
        ("beam_skip_threshold", &mut skip.threshold),
        ("beam_skip_error_threshold", &mut skip.error_threshold),
    ] {
        if let Some(n) = t.number(key)? {
            *v = n;
        }
    }
    c.beam_skip = on.then_some(skip);
    Ok(())
}

/// `[x, y, θ]`: three numbers in the field's range.
fn three(t: &Fields<'_>, value: &Value) -> Result<[f64; 3], ScenarioError> {
    let bad = || {
        t.error(
            "initial_std",
            format!("expected [x, y, theta], three numbers, got {value}"),
        )
    };
    let Value::Array(a) = value else {
        return Err(bad());
    };
    if a.len() != 3 {
        return Err(bad());
    }
    let mut out = [0.0; 3];
    for (o, v) in out.iter_mut().zip(a) {
        *o = match v {
            Value::Float(f) if f.is_finite() => *f,
            Value::Integer(i) => *i as f64,
            _ => return Err(bad()),
        };
        let range = super::ranges::of("localization.initial_std[]").expect("a range");
        range
            .check(*o)
            .map_err(|problem| t.error("initial_std", problem))?;
    }
    Ok(out)
}
