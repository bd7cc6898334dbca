//! ROS 2's QoS profiles (rmw_qos_profile_default, rmw_qos_profile_sensor_data, and the
//! latched profile map_server publishes `/map` with), as DDS policies.

use rustdds::{Duration, QosPolicies, QosPolicyBuilder, policy};

/// A ROS 2 QoS profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Every sample is delivered (else best effort).
    pub reliable: bool,
    /// Late joiners get the last samples (transient local; else volatile).
    pub latched: bool,
    /// How many samples are kept (keep last).
    pub depth: i32,
}

impl Qos {
    /// ROS 2's default: reliable, volatile, keep last 10 (`/cmd_vel`, `/plan`).
    pub const DEFAULT: Self = Self {
        reliable: true,
        latched: false,
        depth: 10,
    };

    /// The sensor-data profile: best effort, volatile, keep last 5 (`/scan`): it matches
    /// best-effort and reliable publishers alike.
    pub const SENSOR_DATA: Self = Self {
        reliable: false,
        latched: false,
        depth: 5,
    };

    /// A latched topic: reliable, transient local, keep last 1 (`/map`, `/tf_static`).
    pub const LATCHED: Self = Self {
        reliable: true,
        latched: true,
        depth: 1,
    };

    pub(crate) fn policies(self) -> QosPolicies {
        let reliability = if self.reliable {
            policy::Reliability::Reliable {
                max_blocking_time: Duration::from_millis(100),
            }
        } else {
            policy::Reliability::BestEffort
        };
        let durability = if self.latched {
            policy::Durability::TransientLocal
        } else {
            policy::Durability::Volatile
        };
        QosPolicyBuilder::new()
            .reliability(reliability)
            .durability(durability)
            .history(policy::History::KeepLast { depth: self.depth })
            .build()
    }
}
