"""ROS 2 message types for a Cyclone DDS participant that is not ROS (Python `cyclonedds`),
declared from their .msg definitions (ros2/common_interfaces, ros2/rcl_interfaces,
ros2/geometry2): field order and widths decide the CDR bytes, so each class follows its
.msg field for field. DDS names follow rmw's mapping: `pkg/msg/Type` is the DDS type
`pkg::msg::dds_::Type_`, and ROS topic `/name` is DDS topic `rt/name`.

Also: ROS 2's QoS profiles, yaw <-> quaternion, stamp <-> seconds, and the Cyclone
configuration that keeps a participant on loopback."""
import math
import os
from dataclasses import dataclass

import cyclonedds.idl.annotations as annotate
from cyclonedds.core import Policy, Qos
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float32, float64, int8, int32, sequence, uint32
from cyclonedds.util import duration


# builtin_interfaces


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


# std_msgs


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


# geometry_msgs


@dataclass
@annotate.final
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
@annotate.final
class PoseArray(IdlStruct, typename="geometry_msgs::msg::dds_::PoseArray_"):
    header: Header
    poses: sequence[Pose]


@dataclass
@annotate.final
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: array[float64, 36]


@dataclass
@annotate.final
class PoseWithCovarianceStamped(
    IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"
):
    header: Header
    pose: PoseWithCovariance


@dataclass
@annotate.final
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class TwistStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TwistStamped_"):
    header: Header
    twist: Twist


@dataclass
@annotate.final
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: array[float64, 36]


@dataclass
@annotate.final
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3
    rotation: Quaternion


@dataclass
@annotate.final
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header
    child_frame_id: str
    transform: Transform


# nav_msgs


@dataclass
@annotate.final
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


@dataclass
@annotate.final
class Path(IdlStruct, typename="nav_msgs::msg::dds_::Path_"):
    header: Header
    poses: sequence[PoseStamped]


@dataclass
@annotate.final
class MapMetaData(IdlStruct, typename="nav_msgs::msg::dds_::MapMetaData_"):
    map_load_time: Time
    resolution: float32
    width: uint32
    height: uint32
    origin: Pose


@dataclass
@annotate.final
class OccupancyGrid(IdlStruct, typename="nav_msgs::msg::dds_::OccupancyGrid_"):
    header: Header
    info: MapMetaData
    data: sequence[int8]


# sensor_msgs


@dataclass
@annotate.final
class LaserScan(IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    header: Header
    angle_min: float32
    angle_max: float32
    angle_increment: float32
    time_increment: float32
    scan_time: float32
    range_min: float32
    range_max: float32
    ranges: sequence[float32]
    intensities: sequence[float32]


@dataclass
@annotate.final
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


# tf2_msgs, rosgraph_msgs


@dataclass
@annotate.final
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped]


@dataclass
@annotate.final
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time


# The ROS names the command lines take, e.g. "nav_msgs/msg/Odometry".
TYPES = {
    f"{cls.__idl_typename__.split('::')[0]}/msg/{cls.__name__}": cls
    for cls in (
        Time, Header, String, Vector3, Point, Quaternion, Pose, PoseStamped, PoseArray,
        PoseWithCovariance, PoseWithCovarianceStamped, Twist, TwistStamped,
        TwistWithCovariance, Transform, TransformStamped, Odometry, Path, MapMetaData,
        OccupancyGrid, LaserScan, JointState, TFMessage, Clock,
    )
}


def dds_topic(name):
    """The DDS topic rmw uses for ROS topic `name`."""
    return "rt/" + name.lstrip("/")


# QoS: rmw_qos_profile_default, rmw_qos_profile_sensor_data, and the latched profile
# map_server and tf_static use. max_blocking_time as rmw_cyclonedds sets it.


def _qos(reliable, latched, depth):
    return Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100))
        if reliable
        else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if latched else Policy.Durability.Volatile,
        Policy.History.KeepLast(depth),
    )


def qos_default(depth=10):
    return _qos(True, False, depth)


def qos_sensor_data(depth=5):
    return _qos(False, False, depth)


def qos_latched(depth=1):
    return _qos(True, True, depth)


def qos_any_volatile(depth=10):
    """A reader that matches reliable and best-effort volatile writers alike."""
    return _qos(False, False, depth)


# Geometry and time helpers.


def yaw_to_quaternion(yaw):
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def quaternion_to_yaw(q):
    # The general formula, so a quaternion with roll or pitch still gives its heading.
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_norm(q):
    return math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)


def seconds_to_stamp(t):
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    # Rounding can carry into the next second.
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Time(int(sec), nanosec)


def stamp_to_seconds(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def header(frame_id, t):
    return Header(seconds_to_stamp(t), frame_id)


def pose_msg(x, y, yaw):
    return Pose(Point(x, y, 0.0), yaw_to_quaternion(yaw))


def wrap_angle(a):
    return math.atan2(math.sin(a), math.cos(a))


# Cyclone on loopback only: interface lo, no multicast, unicast discovery to 127.0.0.1
# (as CYCLONE_LOOPBACK in crates/ros2-dds/tests/cyclone.rs, and diffbot's --loopback).
LOOPBACK_XML = (
    '<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/>'
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><Peers><Peer Address=\"127.0.0.1\"/></Peers>"
    "</Discovery></Domain></CycloneDDS>"
)


def write_loopback_config(path):
    """Writes the loopback configuration to `path`; returns the CYCLONEDDS_URI for it."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(LOOPBACK_XML)
    return "file://" + os.path.abspath(path)
