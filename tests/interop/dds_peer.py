"""The other side of diffbot's DDS test: a Cyclone DDS participant (not ours) with the
ROS 2 types declared from their .msg definitions (in ros2_types.py). It reads
geometry_msgs/Twist on rt/cmd_vel and answers each with a nav_msgs/Odometry on rt/odom
carrying the same velocity, as a robot base would; it stops after ECHOES answers or
DEADLINE seconds.

Run with CYCLONEDDS_URI confining it to loopback (interface lo, no multicast, peer
127.0.0.1) and DOMAIN set."""
import os
import sys
import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros2_types import (
    Header,
    Odometry,
    Point,
    Pose,
    PoseWithCovariance,
    Quaternion,
    Time,
    Twist,
    TwistWithCovariance,
)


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
