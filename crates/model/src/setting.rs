//! The one error of a number setting outside what works, and its two checks: every config
//! that validates plain numbers (the simulator's, the pilot's, the monitor's) says it the
//! same way, naming the field as the scenario file spells it.

/// A number setting that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingError {
    /// A setting that must be positive and finite.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Field name, as in the scenario file.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A setting that must be zero or more, and finite.
    #[error("{field} must be a finite number of at least 0, got {value}")]
    Negative {
        /// Field name, as in the scenario file.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

impl SettingError {
    /// The field it names.
    pub fn field(&self) -> &'static str {
        match self {
            Self::NotPositive { field, .. } | Self::Negative { field, .. } => field,
        }
    }
}

/// `value` of `field`, positive and finite.
///
/// # Errors
/// [`SettingError::NotPositive`] otherwise (NaN and ±∞ included).
pub fn positive(field: &'static str, value: f64) -> Result<f64, SettingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SettingError::NotPositive { field, value })
    }
}

/// `value` of `field`, zero or more and finite.
///
/// # Errors
/// [`SettingError::Negative`] otherwise (NaN and ±∞ included).
pub fn at_least_zero(field: &'static str, value: f64) -> Result<f64, SettingError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SettingError::Negative { field, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checks_refuse_what_cannot_work_and_name_the_field() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = positive("rate_hz", bad).unwrap_err();
            assert_eq!(e.field(), "rate_hz");
            assert!(
                e.to_string()
                    .starts_with("rate_hz must be a positive finite number")
            );
        }
        assert_eq!(positive("rate_hz", 20.0), Ok(20.0));
        assert_eq!(at_least_zero("slip", 0.0), Ok(0.0));
        for bad in [-1e-12, f64::NAN, f64::NEG_INFINITY, f64::INFINITY] {
            assert_eq!(at_least_zero("slip", bad).unwrap_err().field(), "slip");
        }
    }
}
