//! The `[controller]` table: a preset by `kind`, then its gains field by field.

use control::{
    ControllerConfig, GoalTolerance, IoLinearization, Kanayama, Law, PointB, PostureRegulator,
    PurePursuit,
};

use super::ScenarioError;
use super::fields::Fields;

/// The file's controller, or `None` when it has no `[controller]` table (the planner's
/// default then applies).
pub(super) fn parse_controller(
    top: &Fields<'_>,
) -> Result<Option<ControllerConfig>, ScenarioError> {
    let Some(c) = top.sub("controller")? else {
        return Ok(None);
    };
    let kind = c.string("kind")?.unwrap_or("io-linearization-seed");
    let mut t = ControllerConfig::preset(kind).ok_or_else(|| {
        let known: Vec<&str> = ControllerConfig::PRESETS.iter().map(|(n, _)| *n).collect();
        c.error(
            "kind",
            format!("unknown controller {kind:?} ({})", known.join(", ")),
        )
    })?;
    c.only(&[
        "kind",
        "io_k1",
        "io_k2",
        "kx",
        "ky",
        "ktheta",
        "b",
        "b_min",
        "posture_k1",
        "posture_k2",
        "posture_k3",
        "position_tolerance",
        "heading_tolerance",
    ])?;
    t.law = match t.law {
        Law::IoLinearization(io) => Law::IoLinearization(io_linearization(&c, io)?),
        Law::PurePursuit(p) => Law::PurePursuit(pure_pursuit(&c, p)?),
        Law::Kanayama(k) => Law::Kanayama(kanayama(&c, k)?),
    };
    t.posture = PostureRegulator {
        k1: c.positive("posture_k1", Some(t.posture.k1))?,
        k2: c.positive("posture_k2", Some(t.posture.k2))?,
        k3: c.number("posture_k3")?.unwrap_or(t.posture.k3),
    };
    t.tolerance = GoalTolerance {
        position: c.positive("position_tolerance", Some(t.tolerance.position))?,
        heading: c.positive("heading_tolerance", Some(t.tolerance.heading))?,
    };
    t.validate().map(|()| Some(t)).map_err(|e| match e {
        control::ControlError::NotPositive { field, .. } => c.error(field, e.to_string()),
        _ => c.error("(controller)", e.to_string()),
    })
}

/// Rejects the first of `keys` the table sets: a setting of another law.
fn not_for(c: &Fields<'_>, keys: &[&str], why: &str) -> Result<(), ScenarioError> {
    match keys.iter().find(|k| c.table.contains_key(**k)) {
        Some(k) => Err(c.error(k, why)),
        None => Ok(()),
    }
}

fn io_linearization(c: &Fields<'_>, io: IoLinearization) -> Result<IoLinearization, ScenarioError> {
    not_for(
        c,
        &["kx", "ky", "ktheta"],
        "is a gain of kind = \"kanayama\"",
    )?;
    let b = match (c.number("b")?, c.number("b_min")?) {
        (Some(_), Some(_)) => {
            return Err(c.error(
                "b",
                "give either b (fixed) or b_min (sample spacing, bounded), not both",
            ));
        }
        (Some(_), None) => PointB::Fixed(c.positive("b", None)?),
        (None, Some(_)) => PointB::SampleSpacing {
            min: c.positive("b_min", None)?,
        },
        (None, None) => io.b,
    };
    Ok(IoLinearization {
        k1: c.positive("io_k1", Some(io.k1))?,
        k2: c.positive("io_k2", Some(io.k2))?,
        b,
        ..io
    })
}

fn pure_pursuit(c: &Fields<'_>, p: PurePursuit) -> Result<PurePursuit, ScenarioError> {
    not_for(
        c,
        &["io_k1", "io_k2", "b", "b_min", "kx", "ky", "ktheta"],
        "is not a setting of kind = \"pure-pursuit\"",
    )?;
    Ok(p)
}

fn kanayama(c: &Fields<'_>, k: Kanayama) -> Result<Kanayama, ScenarioError> {
    not_for(
        c,
        &["io_k1", "io_k2", "b", "b_min"],
        "is a setting of the io-linearization controllers",
    )?;
    Ok(Kanayama {
        kx: c.positive("kx", Some(k.kx))?,
        ky: c.positive("ky", Some(k.ky))?,
        ktheta: c.positive("ktheta", Some(k.ktheta))?,
    })
}
