//! `builtin_interfaces`: time and durations.

use crate::field::message;

message! {
    /// `builtin_interfaces/msg/Time`: a point in time.
    #[derive(Default, Copy)]
    Time = "builtin_interfaces/msg/Time" {
        /// Whole seconds.
        sec: i32,
        /// Nanoseconds past `sec`, below 10⁹.
        nanosec: u32,
    }

    /// `builtin_interfaces/msg/Duration`: a span of time.
    #[derive(Default, Copy)]
    Duration = "builtin_interfaces/msg/Duration" {
        /// Whole seconds.
        sec: i32,
        /// Nanoseconds past `sec`, below 10⁹.
        nanosec: u32,
    }
}

impl Time {
    /// `t` seconds (clamped to 0 below, to `i32::MAX` seconds above), rounded to the
    /// nearest nanosecond.
    pub fn from_secs_f64(t: f64) -> Self {
        let ns = (t.max(0.0) * 1e9).round() as u64;
        Self {
            sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// The time in seconds.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}
