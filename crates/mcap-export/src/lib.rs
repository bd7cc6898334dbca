//! A run as an MCAP file of ROS 2 messages: CDR-encoded, with `ros2msg` schemas, under
//! the `ros2` profile, so Foxglove opens it and `ros2 bag play` replays it. Stamps are
//! simulation time from 0.
//!
//! | topic | type | messages |
//! |---|---|---|
//! | `/map` | `nav_msgs/msg/OccupancyGrid` | 1: the map, or the shapes rasterized |
//! | `/plan` | `nav_msgs/msg/Path` | 1 |
//! | `/obstacles` | `visualization_msgs/msg/MarkerArray` | 1: shapes, inflation outlines, unknown ones apart |
//! | `/tree` | `visualization_msgs/msg/MarkerArray` | 1: the planner's tree as lines |
//! | `/odom` | `nav_msgs/msg/Odometry` | one per control step: odometry, the controller's view |
//! | `/ground_truth` | `nav_msgs/msg/Odometry` | one per step: the true pose |
//! | `/reference` | `geometry_msgs/msg/PoseStamped` | one per step |
//! | `/cmd_vel` | `geometry_msgs/msg/TwistStamped` | one per step: the command sent |
//! | `/cmd_vel_actual` | `geometry_msgs/msg/TwistStamped` | one per step: what the wheels did |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | one per step: map → odom → base_footprint |
//! | `/tracking_error` | `diffbot_msgs/msg/TrackingError` | one per step |
//! | `/scan` | `sensor_msgs/msg/LaserScan` | one per scan, when the run recorded them |
//! | `/walkers` | `visualization_msgs/msg/MarkerArray` | one per step, when people walk by |
//! | `/amcl_pose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | one per localizer update, when the run localized |
//! | `/particle_cloud` | `geometry_msgs/msg/PoseArray` | one per update: up to 500 of the particles |
//!
//! A live robot's run (`tracked: false`) has no `/plan`, `/tree`, `/reference` or
//! `/tracking_error`: those lived in the node that drove it.
//!
//! `map → odom` is the truth composed with the inverse of odometry, so drift shows as the
//! odom frame moving; when the robot localized, it is the localizer's (its estimate
//! composed with the inverse of odometry), as AMCL publishes it. The latched topics carry rosbag2's transient-local QoS.
//!
//! ```
//! use geometry::World;
//! let world = World::new(4.0, 3.0, vec![]).unwrap();
//! let rec = mcap_export::Recording {
//!     world: &world, hidden: &[], inflation: 0.3, path: None, tree: &[], rows: &[], scans: None,
//!     walkers: &[], tracked: true, localization: &[],
//! };
//! let (bytes, topics) = mcap_export::write(&rec).unwrap();
//! assert!(bytes.starts_with(b"\x89MCAP0\r\n"));
//! assert_eq!(topics.iter().find(|t| t.name == "/map").unwrap().messages, 1);
//! ```
#![warn(missing_docs)]

mod localization;
mod msgs;
mod schema;

use std::collections::BTreeMap;
use std::io::Cursor;

use geometry::{Obstacle, ObstacleKind, World};
use model::{Path, Pose};
use sim::Row;

use msgs::{Marker, Shape, TrackingError};
use ros2_bridge::Frames;
use ros2_msgs::Message;
use ros2_msgs::geometry_msgs::TwistStamped;
use ros2_msgs::tf2_msgs::TFMessage;
use ros2_msgs::visualization_msgs::MarkerArray;
pub use schema::schema;

/// What a run file holds.
#[derive(Debug, Clone, Copy)]
pub struct Recording<'a> {
    /// The world the planner was given: its map (or shapes, rasterized) and obstacles.
    pub world: &'a World,
    /// Obstacles of the world driven in that the planner was not told of.
    pub hidden: &'a [Obstacle],
    /// The inflation radius drawn round every obstacle (m).
    pub inflation: f64,
    /// The planned path.
    pub path: Option<&'a Path>,
    /// The planner's tree, as line segments.
    pub tree: &'a [[[f64; 2]; 2]],
    /// The track log's rows.
    pub rows: &'a [Row],
    /// The lidar's scans, if any; with its range (min, max; m) and scans per second.
    pub scans: Option<Scans<'a>>,
    /// People walking by (never told to the planner).
    pub walkers: &'a [geometry::Walker],
    /// Whether the rows carry the controller's reference (a simulated run): false for
    /// a live robot's, whose plan and reference lived in the node, and then `/plan`,
    /// `/tree`, `/reference` and `/tracking_error` are left out.
    pub tracked: bool,
    /// The localizer after each update, when the run localized: `/amcl_pose` and
    /// `/particle_cloud` (map → odom on `/tf` comes from the rows' estimates).
    pub localization: &'a [sim::Snapshot],
}

/// A run's lidar scans and what the lidar was.
#[derive(Debug, Clone, Copy)]
pub struct Scans<'a> {
    /// The scans, in time order.
    pub scans: &'a [lidar::Scan],
    /// Nearest and farthest range measured (m).
    pub range: (f64, f64),
    /// Scans per second.
    pub rate_hz: f64,
}

/// One topic written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    /// Its name.
    pub name: &'static str,
    /// Its ROS 2 type, `pkg/msg/Type`.
    pub message_type: &'static str,
    /// Messages written.
    pub messages: usize,
}

/// Why no file could be made.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The MCAP writer failed (its message; not also a `source()`, so a report that
    /// prints the chain says it once).
    #[error("writing MCAP: {0}")]
    Mcap(String),
    /// A message could not be encoded (a sequence of 2³² elements or more).
    #[error("encoding a message: {0}")]
    Cdr(ros2_msgs::CdrError),
}

impl From<ros2_msgs::CdrError> for ExportError {
    fn from(e: ros2_msgs::CdrError) -> Self {
        Self::Cdr(e)
    }
}

impl From<mcap::McapError> for ExportError {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e.to_string())
    }
}

/// rosbag2's QoS of a latched topic: keep last, reliable, transient local.
const LATCHED_QOS: &str = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";

/// The MCAP writer and the channels opened on it.
struct Bag {
    writer: mcap::Writer<Cursor<Vec<u8>>>,
    topics: Vec<(Topic, u16)>,
}

impl Bag {
    fn new() -> Result<Self, ExportError> {
        let options = mcap::WriteOptions::new()
            .compression(None)
            .profile("ros2")
            .library(concat!("diffbot ", env!("CARGO_PKG_VERSION")));
        Ok(Self {
            writer: options.create(Cursor::new(Vec::new()))?,
            topics: Vec::new(),
        })
    }

    /// Opens `name` of `message_type`; returns its index for [`Bag::put`].
    fn open(
        &mut self,
        name: &'static str,
        message_type: &'static str,
        latched: bool,
    ) -> Result<usize, ExportError> {
        let schema = schema(message_type);
        let id = self
            .writer
            .add_schema(message_type, "ros2msg", schema.as_bytes())?;
        let mut meta = BTreeMap::new();
        if latched {
            meta.insert("offered_qos_profiles".to_string(), LATCHED_QOS.to_string());
        }
        let channel = self.writer.add_channel(id, name, "cdr", &meta)?;
        let topic = Topic {
            name,
            message_type,
            messages: 0,
        };
        self.topics.push((topic, channel));
        Ok(self.topics.len() - 1)
    }

    fn put(&mut self, topic: usize, t: f64, message: &impl Message) -> Result<(), ExportError> {
        let bytes = message.to_cdr()?;
        let (info, channel) = &mut self.topics[topic];
        let stamp = ros2_msgs::builtin_interfaces::Time::from_secs_f64(t);
        let time = u64::try_from(stamp.sec).unwrap_or(0) * 1_000_000_000 + u64::from(stamp.nanosec);
        let header = mcap::records::MessageHeader {
            channel_id: *channel,
            sequence: u32::try_from(info.messages).unwrap_or(u32::MAX),
            log_time: time,
            publish_time: time,
        };
        self.writer.write_to_known_channel(&header, &bytes)?;
        info.messages += 1;
        Ok(())
    }

    fn finish(mut self) -> Result<(Vec<u8>, Vec<Topic>), ExportError> {
        self.writer.finish()?;
        let topics = self.topics.into_iter().map(|(t, _)| t).collect();
        Ok((self.writer.into_inner().into_inner(), topics))
    }
}

/// Writes `rec` as an MCAP file; returns its bytes and what each topic got.
///
/// # Errors
/// [`ExportError`] when the writer fails.
pub fn write(rec: &Recording<'_>) -> Result<(Vec<u8>, Vec<Topic>), ExportError> {
    let mut bag = Bag::new()?;
    // Opened before any message is written, in this order, so that a simulated run's
    // file keeps its bytes.
    let map = bag.open("/map", "nav_msgs/msg/OccupancyGrid", true)?;
    let plan = rec
        .tracked
        .then(|| bag.open("/plan", "nav_msgs/msg/Path", true))
        .transpose()?;
    let obstacles = bag.open("/obstacles", "visualization_msgs/msg/MarkerArray", true)?;
    let tree = rec
        .tracked
        .then(|| bag.open("/tree", "visualization_msgs/msg/MarkerArray", true))
        .transpose()?;
    bag.put(map, 0.0, &ros2_bridge::world_to_ros(rec.world))?;
    if let Some(plan) = plan {
        bag.put(plan, 0.0, &path(rec.path))?;
    }
    bag.put(obstacles, 0.0, &obstacle_markers(rec))?;
    if let Some(tree) = tree {
        bag.put(tree, 0.0, &tree_markers(rec.tree))?;
    }
    write_rows(&mut bag, rec.rows, rec.tracked)?;
    if !rec.walkers.is_empty() {
        let topic = bag.open("/walkers", "visualization_msgs/msg/MarkerArray", false)?;
        for r in rec.rows {
            bag.put(topic, r.t, &walker_markers(rec.walkers, r.t))?;
        }
    }
    localization::write(&mut bag, rec.localization)?;
    if let Some(s) = rec.scans {
        let topic = bag.open("/scan", "sensor_msgs/msg/LaserScan", false)?;
        for scan in s.scans {
            let m = ros2_bridge::scan_to_ros(scan, "base_footprint", s.range, 1.0 / s.rate_hz);
            bag.put(topic, scan.time, &m)?;
        }
    }
    bag.finish()
}

/// The per-step topics.
fn write_rows(bag: &mut Bag, rows: &[Row], tracked: bool) -> Result<(), ExportError> {
    let odom = bag.open("/odom", "nav_msgs/msg/Odometry", false)?;
    let truth = bag.open("/ground_truth", "nav_msgs/msg/Odometry", false)?;
    let reference = tracked
        .then(|| bag.open("/reference", "geometry_msgs/msg/PoseStamped", false))
        .transpose()?;
    let cmd = bag.open("/cmd_vel", "geometry_msgs/msg/TwistStamped", false)?;
    let actual = bag.open("/cmd_vel_actual", "geometry_msgs/msg/TwistStamped", false)?;
    let tf = bag.open("/tf", "tf2_msgs/msg/TFMessage", false)?;
    let error = tracked
        .then(|| bag.open("/tracking_error", "diffbot_msgs/msg/TrackingError", false))
        .transpose()?;
    for r in rows {
        let t = r.t;
        let moving = r.actual;
        let m = ros2_bridge::odometry(t, Frames::TURTLEBOT3, r.odometry, moving);
        bag.put(odom, t, &m)?;
        let in_map = Frames {
            parent: "map",
            child: "base_footprint",
        };
        let m = ros2_bridge::odometry(t, in_map, r.pose, moving);
        bag.put(truth, t, &m)?;
        if let Some(reference) = reference {
            bag.put(
                reference,
                t,
                &ros2_bridge::pose_stamped(t, "map", r.reference),
            )?;
        }
        for (topic, twist) in [(cmd, r.command), (actual, r.actual)] {
            let m = TwistStamped {
                header: ros2_bridge::header(t, "base_footprint"),
                twist: ros2_bridge::twist(twist),
            };
            bag.put(topic, t, &m)?;
        }
        let m = TFMessage {
            transforms: vec![
                // The localizer's map → odom when the robot localized, else the truth's.
                ros2_bridge::transform(
                    t,
                    "map",
                    "odom",
                    map_to_odom(r.estimate.unwrap_or(r.pose), r.odometry),
                ),
                ros2_bridge::transform(t, "odom", "base_footprint", r.odometry),
            ],
        };
        bag.put(tf, t, &m)?;
        if let Some(error) = error {
            let m = TrackingError {
                header: ros2_bridge::header(t, "map"),
                position_error: r.position_error(),
                heading_error: r.heading_error(),
                clearance: r.clearance,
                monitor_scale: r.monitor_scale,
            };
            bag.put(error, t, &m)?;
        }
    }
    Ok(())
}

/// The odom frame in the map frame: `truth ∘ odometry⁻¹`, so that odom → base_footprint
/// (odometry) composed with it is the true pose.
fn map_to_odom(truth: Pose, odometry: Pose) -> Pose {
    let turn = truth.theta - odometry.theta;
    let (s, c) = turn.sin_cos();
    Pose::new(
        truth.x - (c * odometry.x - s * odometry.y),
        truth.y - (s * odometry.x + c * odometry.y),
        turn,
    )
}

/// `/plan`: every sample of the path, in the map frame.
fn path(p: Option<&Path>) -> ros2_msgs::nav_msgs::Path {
    let samples = p.map_or(&[][..], |p| p.samples());
    ros2_msgs::nav_msgs::Path {
        header: ros2_bridge::header(0.0, "map"),
        poses: samples
            .iter()
            .map(|s| ros2_bridge::pose_stamped(s.t, "map", s.pose))
            .collect(),
    }
}

const GREY: [f32; 4] = [0.35, 0.35, 0.4, 1.0];
const ORANGE: [f32; 4] = [1.0, 0.55, 0.1, 0.9];
const PURPLE: [f32; 4] = [0.6, 0.2, 0.8, 1.0];
const GREEN: [f32; 4] = [0.2, 0.7, 0.3, 0.6];

/// `/obstacles`: each shape as a solid (an outline for polygons) and its inflation as a
/// line, the known ones under `obstacles`, the ones the planner was not told of under
/// `unknown`.
fn obstacle_markers(rec: &Recording<'_>) -> MarkerArray {
    let mut markers = Vec::new();
    let groups = [
        (rec.world.obstacles(), "obstacles", GREY),
        (rec.hidden, "unknown", PURPLE),
    ];
    for (set, ns, color) in groups {
        for o in set {
            let id = i32::try_from(markers.len()).unwrap_or(i32::MAX);
            markers.push(solid(o, ns, id, color));
            markers.push(Marker {
                ns: if ns == "unknown" {
                    "unknown_inflation"
                } else {
                    "inflation"
                },
                id: id + 1,
                shape: Shape::LineStrip,
                pose: Pose::new(0.0, 0.0, 0.0),
                scale: [0.01, 0.0, 0.0],
                color: ORANGE,
                points: closed(o.outline(rec.inflation, 48)),
            });
        }
    }
    marker_array(&markers)
}

/// A shape as a marker of its own kind, 0.5 m tall.
fn solid(o: &Obstacle, ns: &'static str, id: i32, color: [f32; 4]) -> Marker {
    let (shape, pose, scale, points) = match o.kind() {
        ObstacleKind::Cylinder { center, radius } => (
            Shape::Cylinder,
            Pose::new(center[0], center[1], 0.0),
            [2.0 * radius, 2.0 * radius, 0.5],
            Vec::new(),
        ),
        ObstacleKind::Box { center, size, yaw } => (
            Shape::Cube,
            Pose::new(center[0], center[1], *yaw),
            [size[0], size[1], 0.5],
            Vec::new(),
        ),
        ObstacleKind::Polygon { vertices } => (
            Shape::LineStrip,
            Pose::new(0.0, 0.0, 0.0),
            [0.03, 0.0, 0.0],
            closed(vertices.clone()),
        ),
    };
    Marker {
        ns,
        id,
        shape,
        pose,
        scale,
        color,
        points,
    }
}

fn closed(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    if let Some(&first) = points.first() {
        points.push(first);
    }
    points
}

/// `/tree`: one line list of every edge.
fn tree_markers(segments: &[[[f64; 2]; 2]]) -> MarkerArray {
    let points = segments.iter().flatten().copied().collect();
    let tree = Marker {
        ns: "tree",
        id: 0,
        shape: Shape::LineList,
        pose: Pose::new(0.0, 0.0, 0.0),
        scale: [0.005, 0.0, 0.0],
        color: GREEN,
        points,
    };
    marker_array(&[tree])
}

/// `/walkers` at `t`: each person as a 1.7 m cylinder where they are then.
fn walker_markers(walkers: &[geometry::Walker], t: f64) -> MarkerArray {
    let markers: Vec<Marker> = walkers
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let at = w.at(t);
            Marker {
                ns: "walkers",
                id: i32::try_from(k).unwrap_or(i32::MAX),
                shape: Shape::Cylinder,
                pose: Pose::new(at[0], at[1], 0.0),
                scale: [2.0 * w.radius(), 2.0 * w.radius(), 1.7],
                color: PURPLE,
                points: Vec::new(),
            }
        })
        .collect();
    marker_array_at(&markers, t)
}

fn marker_array(markers: &[Marker]) -> MarkerArray {
    marker_array_at(markers, 0.0)
}

fn marker_array_at(markers: &[Marker], t: f64) -> MarkerArray {
    MarkerArray {
        markers: markers.iter().map(|m| msgs::marker(t, m)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_to_odom_composed_with_odometry_is_the_truth() {
        let (truth, odom) = (Pose::new(2.0, 1.0, 0.7), Pose::new(1.8, 1.1, 0.5));
        let m = map_to_odom(truth, odom);
        let (s, c) = m.theta.sin_cos();
        let x = m.x + c * odom.x - s * odom.y;
        let y = m.y + s * odom.x + c * odom.y;
        assert!((x - truth.x).abs() < 1e-12 && (y - truth.y).abs() < 1e-12);
        assert!((m.theta + odom.theta - truth.theta).abs() < 1e-12);
    }

    #[test]
    fn shapes_are_stamped_into_the_raster() {
        let world =
            World::new(2.0, 1.0, vec![Obstacle::cylinder([1.0, 0.5], 0.2).unwrap()]).unwrap();
        let grid = ros2_bridge::world_to_ros(&world);
        // 40 × 20 cells at 5 cm; the cylinder covers about π·0.2²/0.05² ≈ 50 of them.
        assert_eq!((grid.info.width, grid.info.height), (40, 20));
        let occupied = grid.data.iter().filter(|b| **b == 100).count();
        assert!((44..=56).contains(&occupied), "{occupied}");
    }

    /// What the file carries reads back as the typed messages, through the MCAP reader:
    /// the codec both ways on real output.
    #[test]
    fn the_latched_topics_decode_as_their_types() {
        let box_ = Obstacle::cylinder([1.0, 0.5], 0.2).unwrap();
        let world = World::new(2.0, 1.0, vec![box_.clone()]).unwrap();
        let hidden = [box_];
        let rec = Recording {
            world: &world,
            hidden: &hidden,
            inflation: 0.3,
            path: None,
            tree: &[[[0.0, 0.0], [1.0, 1.0]]],
            rows: &[],
            scans: None,
            walkers: &[],
            tracked: true,
            localization: &[],
        };
        let (bytes, _) = write(&rec).unwrap();
        let mut seen = Vec::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            let data = &m.data[..];
            match m.channel.topic.as_str() {
                "/map" => {
                    let g = ros2_msgs::nav_msgs::OccupancyGrid::from_cdr(data).unwrap();
                    assert_eq!((g.header.frame_id.as_str(), g.data.len()), ("map", 800));
                }
                "/obstacles" => {
                    let a = MarkerArray::from_cdr(data).unwrap();
                    let ns: Vec<_> = a.markers.iter().map(|m| m.ns.as_str()).collect();
                    assert_eq!(
                        ns,
                        ["obstacles", "inflation", "unknown", "unknown_inflation"]
                    );
                    assert_eq!(a.markers[0].r#type, Shape::Cylinder as i32);
                    assert_eq!(a.markers[1].points.len(), 49);
                }
                "/tree" => {
                    let a = MarkerArray::from_cdr(data).unwrap();
                    assert_eq!(a.markers[0].points.len(), 2);
                }
                "/plan" => {
                    let p = ros2_msgs::nav_msgs::Path::from_cdr(data).unwrap();
                    assert!(p.poses.is_empty());
                }
                other => panic!("unexpected topic {other}"),
            }
            seen.push(m.channel.topic.clone());
        }
        assert_eq!(seen.len(), 4);
    }

    /// A live robot's run carries what the robot knew: no plan, tree or reference.
    #[test]
    fn a_live_run_leaves_out_what_the_node_held() {
        let world = World::new(2.0, 1.0, vec![]).unwrap();
        let pose = Pose::new(0.5, 0.5, 0.0);
        let row = Row {
            t: 0.0,
            pose,
            reference: pose,
            command: model::Command::ZERO,
            requested: model::Command::ZERO,
            actual: model::Command::ZERO,
            phase: sim::Phase::Tracking,
            b: 0.0,
            odometry: pose,
            clearance: 0.2,
            activity: Default::default(),
            monitor_scale: 1.0,
            estimate: None,
        };
        let mut rec = Recording {
            world: &world,
            hidden: &[],
            inflation: 0.3,
            path: None,
            tree: &[],
            rows: &[row],
            scans: None,
            walkers: &[],
            tracked: false,
            localization: &[],
        };
        let names = |rec: &Recording<'_>| -> Vec<&'static str> {
            write(rec).unwrap().1.iter().map(|t| t.name).collect()
        };
        let live = names(&rec);
        for gone in ["/plan", "/tree", "/reference", "/tracking_error"] {
            assert!(!live.contains(&gone), "{gone} in {live:?}");
        }
        assert!(live.contains(&"/ground_truth") && live.contains(&"/cmd_vel"));
        rec.tracked = true;
        assert_eq!(names(&rec).len(), live.len() + 4);
    }
}
