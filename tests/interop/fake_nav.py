"""A stand-in for `diffbot node`, to test ros2_robot.py and ros2_listener.py without it:
it waits for /map and /goal_pose, says so on /diffbot/status (latched, as diffbot does),
and drives straight at the goal with a proportional controller on /cmd_vel at 20 Hz
(turn towards it, drive, turn to the goal's heading), then says "reached". It knows
nothing of obstacles, so in the "room" world it runs into the hidden box: that is how the
robot's contact check is tested.

    fake_nav.py --domain 77 [--twist-stamped] [--deadline 60]"""
import argparse
import math
import sys
import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

import ros2_types as r

PERIOD = 0.05
V_MAX, W_MAX = 0.26, 1.0  # TurtleBot3 Waffle's limits
POS_TOL, YAW_TOL = 0.05, 0.05


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--deadline", type=float, default=60.0)
    p.add_argument("--twist-stamped", action="store_true")
    return p.parse_args(argv)


def clamp(v, lim):
    return max(-lim, min(lim, v))


def control(pose, goal):
    """(v, w, done) steering `pose` to `goal`, both (x, y, theta)."""
    x, y, th = pose
    gx, gy, gth = goal
    dist = math.hypot(gx - x, gy - y)
    if dist > POS_TOL:
        err = r.wrap_angle(math.atan2(gy - y, gx - x) - th)
        v = clamp(0.8 * dist, V_MAX) if abs(err) < 0.3 else 0.0
        return v, clamp(2.0 * err, W_MAX), False
    err = r.wrap_angle(gth - th)
    if abs(err) > YAW_TOL:
        return 0.0, clamp(2.0 * err, W_MAX), False
    return 0.0, 0.0, True


class FakeNav:
    def __init__(self, dp, twist_stamped):
        def topic(name, cls):
            return Topic(dp, r.dds_topic(name), cls)

        self.twist_stamped = twist_stamped
        self.odom = DataReader(dp, topic("/odom", r.Odometry), qos=r.qos_any_volatile())
        self.map = DataReader(dp, topic("/map", r.OccupancyGrid), qos=r.qos_latched())
        self.goal_in = DataReader(dp, topic("/goal_pose", r.PoseStamped), qos=r.qos_default())
        cmd_type = r.TwistStamped if twist_stamped else r.Twist
        self.cmd = DataWriter(dp, topic("/cmd_vel", cmd_type), qos=r.qos_default())
        self.status = DataWriter(dp, topic("/diffbot/status", r.String), qos=r.qos_latched())
        self.said = None
        self.pose = self.goal = None
        self.have_map = False

    def say(self, text):
        if text != self.said:
            self.status.write(r.String(text))
            self.said = text

    def send(self, v, w):
        twist = r.Twist(r.Vector3(v, 0.0, 0.0), r.Vector3(0.0, 0.0, w))
        if self.twist_stamped:
            twist = r.TwistStamped(r.header("base_footprint", time.time()), twist)
        self.cmd.write(twist)

    def poll(self):
        for m in self.odom.take(20):
            if isinstance(m, r.Odometry):
                p = m.pose.pose
                self.pose = (p.position.x, p.position.y, r.quaternion_to_yaw(p.orientation))
        self.have_map |= any(isinstance(m, r.OccupancyGrid) for m in self.map.take(5))
        for m in self.goal_in.take(20):
            if isinstance(m, r.PoseStamped) and self.goal is None:
                p = m.pose
                self.goal = (p.position.x, p.position.y, r.quaternion_to_yaw(p.orientation))
                self.say("accepted: goal (%.2f, %.2f, %.2f)" % self.goal)


def main(argv=None):
    args = parse_args(argv)
    nav = FakeNav(DomainParticipant(args.domain), args.twist_stamped)
    end = time.monotonic() + args.deadline
    nav.say("waiting: no map")
    while time.monotonic() < end:
        nav.poll()
        if nav.goal is None or nav.pose is None or not nav.have_map:
            if nav.have_map and nav.goal is None:
                nav.say("waiting: no goal")
        else:
            v, w, done = control(nav.pose, nav.goal)
            nav.send(v, w)
            if done:
                nav.say("reached")
                # Stay a moment: a latched sample leaves with its writer.
                time.sleep(1.0)
                return 0
            nav.say("following")
        time.sleep(PERIOD)
    nav.send(0.0, 0.0)
    nav.say("gave_up: deadline")
    time.sleep(1.0)
    return 1


if __name__ == "__main__":
    sys.exit(main())
