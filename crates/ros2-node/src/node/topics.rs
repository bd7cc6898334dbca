//! The node's topics: what it reads, what it writes, and with which QoS.

use std::time::Duration;

use ros2_dds::{Participant, Publisher, Qos, Subscription};
use ros2_msgs::geometry_msgs::{
    PoseArray, PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped,
};
use ros2_msgs::nav_msgs::{OccupancyGrid, Odometry, Path as PathMsg};
use ros2_msgs::rosgraph_msgs::Clock;
use ros2_msgs::sensor_msgs::LaserScan;
use ros2_msgs::std_msgs::String as StringMsg;
use ros2_msgs::tf2_msgs::TFMessage;

use super::NodeOptions;
use crate::NodeError;

/// Every topic the node reads and writes; the localizer's only when it localizes.
pub(super) struct Topics {
    pub(super) map: Option<Subscription<OccupancyGrid>>,
    pub(super) odom: Subscription<Odometry>,
    pub(super) scan: Subscription<LaserScan>,
    pub(super) tf: Subscription<TFMessage>,
    pub(super) tf_static: Subscription<TFMessage>,
    pub(super) goal: Subscription<PoseStamped>,
    pub(super) initial: Subscription<PoseWithCovarianceStamped>,
    pub(super) clock: Option<Subscription<Clock>>,
    pub(super) cmd: Commands,
    pub(super) plan: Publisher<PathMsg>,
    pub(super) layer: Publisher<OccupancyGrid>,
    pub(super) status: Publisher<StringMsg>,
    pub(super) localizer: Option<LocalizerTopics>,
}

/// What the node's localizer publishes.
pub(super) struct LocalizerTopics {
    pub(super) tf: Publisher<TFMessage>,
    pub(super) pose: Publisher<PoseWithCovarianceStamped>,
    pub(super) cloud: Publisher<PoseArray>,
}

impl LocalizerTopics {
    /// With nav2_amcl's QoS: the pose latched for late joiners, the cloud best effort
    /// (it is large, and only the latest matters).
    fn new(p: &Participant) -> Result<Self, NodeError> {
        Ok(Self {
            tf: p.publisher("/tf", Qos::DEFAULT)?,
            pose: p.publisher("/amcl_pose", Qos::LATCHED)?,
            cloud: p.publisher(
                "/particle_cloud",
                Qos {
                    reliable: false,
                    ..Qos::DEFAULT
                },
            )?,
        })
    }
}

/// `/cmd_vel` as the base takes it.
pub(super) enum Commands {
    Twist(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

impl Commands {
    pub(super) fn flush(&self, max_wait: Duration) -> bool {
        match self {
            Commands::Twist(p) => p.flush(max_wait),
            Commands::Stamped(p) => p.flush(max_wait),
        }
    }
}

/// Best effort, so that reliable and best-effort writers both match.
pub(super) const ANY_WRITER: Qos = Qos {
    reliable: false,
    latched: false,
    depth: 10,
};

impl Topics {
    pub(super) fn new(
        p: &Participant,
        o: &NodeOptions,
        localizing: bool,
    ) -> Result<Self, NodeError> {
        let tf_qos = Qos {
            depth: 100,
            ..Qos::DEFAULT
        };
        let tf_static_qos = Qos {
            depth: 100,
            ..Qos::LATCHED
        };
        let cmd = if o.twist_stamped {
            Commands::Stamped(p.publisher("/cmd_vel", Qos::DEFAULT)?)
        } else {
            Commands::Twist(p.publisher("/cmd_vel", Qos::DEFAULT)?)
        };
        Ok(Self {
            map: o
                .map_from_wire
                .then(|| p.subscription("/map", Qos::LATCHED))
                .transpose()?,
            odom: p.subscription("/odom", ANY_WRITER)?,
            scan: p.subscription("/scan", Qos::SENSOR_DATA)?,
            tf: p.subscription("/tf", tf_qos)?,
            tf_static: p.subscription("/tf_static", tf_static_qos)?,
            goal: p.subscription("/goal_pose", Qos::DEFAULT)?,
            initial: p.subscription("/initialpose", Qos::DEFAULT)?,
            clock: o
                .use_sim_time
                .then(|| p.subscription("/clock", ANY_WRITER))
                .transpose()?,
            cmd,
            plan: p.publisher("/plan", Qos::DEFAULT)?,
            layer: p.publisher("/diffbot/local_layer", Qos::DEFAULT)?,
            status: p.publisher("/diffbot/status", Qos::LATCHED)?,
            localizer: localizing.then(|| LocalizerTopics::new(p)).transpose()?,
        })
    }
}
