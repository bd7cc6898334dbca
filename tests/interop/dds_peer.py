"""The other side of diffbot's DDS test: a Cyclone DDS participant (not ours) with the
ROS 2 types declared from their .msg definitions. It reads geometry_msgs/Twist on
rt/cmd_vel and answers each with a nav_msgs/Odometry on rt/odom carrying the same
velocity, as a robot base would; it stops after ECHOES answers or DEADLINE seconds.

Run with CYCLONEDDS_URI confining it to loopback (interface lo, no multicast, peer
127.0.0.1) and DOMAIN set."""
import os
import sys
import time
from dataclasses import dataclass

import cyclonedds.idl.annotations as annotate
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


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
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: array[float64, 36]


@dataclass
@annotate.final
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: array[float64, 36]


@dataclass
@annotate.final
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


def main():
    echoes, deadline = int(sys.argv[1]), float(sys.argv[2])
    dp = DomainParticipant(int(os.environ["DOMAIN"]))
    reader = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist))
    writer = DataWriter(dp, Topic(dp, "rt/odom", Odometry))
    sent, end = 0, time.time() + deadline
    while sent < echoes and time.time() < end:
        for cmd in reader.take(10):
            now = time.time()
            odom = Odometry(
                header=Header(Time(int(now), int((now % 1) * 1e9)), "odom"),
                child_frame_id="base_footprint",
                pose=PoseWithCovariance(
                    Pose(Point(2.0 * cmd.linear.x, 0.0, 0.0), Quaternion(0.0, 0.0, 0.0, 1.0)),
                    [0.0] * 36,
                ),
                twist=TwistWithCovariance(cmd, [0.0] * 36),
            )
            writer.write(odom)
            sent += 1
        time.sleep(0.01)
    print(f"echoed {sent}", flush=True)


if __name__ == "__main__":
    main()
