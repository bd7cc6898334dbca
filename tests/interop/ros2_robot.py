"""A small ROS 2 robot for `diffbot node` to drive, on a Cyclone DDS that is not diffbot's:
a unicycle base, an LDS-01-like lidar, a map server and a goal sender in one process.

It integrates the latest /cmd_vel at 20 Hz of wall time (a command older than 0.5 s counts
as zero, as a base controller's timeout does), and publishes /odom and /tf
(odom -> base_footprint; the odom frame is the map frame, odometry starting at the start
pose), /tf_static (base_footprint -> base_scan, identity, latched), /scan at 5 Hz (ray-cast
against the walls and every box, hidden ones included), /map once, latched (the room
without its hidden boxes), and /goal_pose every second until the node acknowledges it on
/diffbot/status. It tracks the true pose and the footprint's least clearance, and ends
when the node says "reached" (and the robot is at rest), "gave_up", or at the deadline.

    ros2_robot.py --domain 77 --world room --start 0.8,2,0 --goal 5.2,2,0 --json out.json

Exit 0 iff the goal was reached without contact. Run with CYCLONEDDS_URI confining Cyclone
to loopback (ros2_types.write_loopback_config)."""
import argparse
import json
import math
import sys
import time
from dataclasses import dataclass

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

import ros2_types as r
from ros2_world import WORLD_NAMES, make_world

PERIOD = 0.05  # 20 Hz
SCAN_EVERY = 4  # ticks: 5 Hz
CMD_TIMEOUT = 0.5
MAP_RESOLUTION = 0.05
BEAMS = 360
RANGE_MIN, RANGE_MAX = 0.12, 3.5
GOAL_RESEND = 1.0
# After "reached", how long the robot may take to come to rest before the run ends anyway.
REST_GRACE = 2.0
# Status words that show the goal got through (only "accepted" would do, but a later word
# means an "accepted" went by unseen).
ACK_WORDS = ("accepted", "following", "replanning", "blocked")


def parse_pose(text):
    parts = [float(v) for v in text.split(",")]
    if len(parts) != 3 or not all(math.isfinite(v) for v in parts):
        raise argparse.ArgumentTypeError(f"want X,Y,THETA, got {text!r}")
    return tuple(parts)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--deadline", type=float, default=60.0)
    p.add_argument("--world", choices=WORLD_NAMES, default="room")
    p.add_argument("--start", type=parse_pose, default=(0.8, 2.0, 0.0))
    p.add_argument("--goal", type=parse_pose, default=(5.2, 2.0, 0.0))
    p.add_argument("--twist-stamped", action="store_true")
    p.add_argument("--json", metavar="OUT")
    return p.parse_args(argv)


@dataclass
class Base:
    """The true pose and the command being executed."""

    x: float
    y: float
    theta: float
    v: float = 0.0
    w: float = 0.0

    def step(self, dt):
        """The pose after dt under (v, w), integrated exactly (an arc, or a line)."""
        th = self.theta + self.w * dt
        if abs(self.w) < 1e-9:
            dx, dy = self.v * dt * math.cos(self.theta), self.v * dt * math.sin(self.theta)
        else:
            k = self.v / self.w
            dx = k * (math.sin(th) - math.sin(self.theta))
            dy = -k * (math.cos(th) - math.cos(self.theta))
        return self.x + dx, self.y + dy, r.wrap_angle(th)


class Endpoints:
    """The robot's readers and writers, with the QoS a TurtleBot3 and map_server use."""

    def __init__(self, dp, twist_stamped):
        def writer(name, cls, qos):
            return DataWriter(dp, Topic(dp, r.dds_topic(name), cls), qos=qos)

        def reader(name, cls, qos):
            return DataReader(dp, Topic(dp, r.dds_topic(name), cls), qos=qos)

        cmd_type = r.TwistStamped if twist_stamped else r.Twist
        self.cmd_vel = reader("/cmd_vel", cmd_type, r.qos_default())
        # Depth 10 so that quick changes ("accepted" then "following") are all seen.
        self.status = reader("/diffbot/status", r.String, r.qos_latched(10))
        self.odom = writer("/odom", r.Odometry, r.qos_default())
        self.tf = writer("/tf", r.TFMessage, r.qos_default(100))
        self.tf_static = writer("/tf_static", r.TFMessage, r.qos_latched())
        self.scan = writer("/scan", r.LaserScan, r.qos_sensor_data())
        self.map = writer("/map", r.OccupancyGrid, r.qos_latched())
        self.goal = writer("/goal_pose", r.PoseStamped, r.qos_default())


def transform(parent, child, t, x, y, theta):
    return r.TransformStamped(
        r.header(parent, t),
        child,
        r.Transform(r.Vector3(x, y, 0.0), r.yaw_to_quaternion(theta)),
    )


def map_msg(world, t):
    w, h, data = world.occupancy(MAP_RESOLUTION)
    info = r.MapMetaData(r.seconds_to_stamp(t), MAP_RESOLUTION, w, h, r.pose_msg(0, 0, 0))
    return r.OccupancyGrid(r.header("map", t), info, data)


def odom_msg(base, t):
    return r.Odometry(
        r.header("odom", t),
        "base_footprint",
        r.PoseWithCovariance(r.pose_msg(base.x, base.y, base.theta), [0.0] * 36),
        r.TwistWithCovariance(
            r.Twist(r.Vector3(base.v, 0.0, 0.0), r.Vector3(0.0, 0.0, base.w)), [0.0] * 36
        ),
    )


def scan_msg(world, base, t):
    inc = 2.0 * math.pi / BEAMS
    ranges = [world.ray(base.x, base.y, base.theta + i * inc, RANGE_MAX) for i in range(BEAMS)]
    # LDS-01 reports an intensity for each return; none where nothing came back.
    intensities = [0.0 if math.isinf(d) else 100.0 for d in ranges]
    scan_time = PERIOD * SCAN_EVERY
    return r.LaserScan(
        r.header("base_scan", t),
        0.0,
        (BEAMS - 1) * inc,
        inc,
        scan_time / BEAMS,
        scan_time,
        RANGE_MIN,
        RANGE_MAX,
        ranges,
        intensities,
    )


def goal_msg(goal, t):
    return r.PoseStamped(r.header("map", t), r.pose_msg(*goal))


class Run:
    """What the robot knows of the run: the command, the node's statuses, the clearance."""

    def __init__(self, args):
        self.args = args
        self.world = make_world(args.world)
        self.base = Base(*args.start)
        self.cmd, self.cmd_at = (0.0, 0.0), -math.inf
        self.commands = self.bad_commands = 0
        self.statuses = []
        self.acked = False
        self.reached_at = None
        self.gave_up = False
        self.last_goal = -math.inf
        self.min_clearance = self.world.clearance(self.base.x, self.base.y)
        self.collided = self.min_clearance < 0.0

    def take_commands(self, ep, now):
        for msg in ep.cmd_vel.take(100):
            twist = msg.twist if isinstance(msg, r.TwistStamped) else msg
            if not isinstance(twist, r.Twist):
                continue  # a lifecycle notice, not a sample
            self.commands += 1
            v, w = twist.linear.x, twist.angular.z
            if not (math.isfinite(v) and math.isfinite(w)):
                self.bad_commands += 1
                continue
            self.cmd, self.cmd_at = (v, w), now

    def take_statuses(self, ep, now):
        for msg in ep.status.take(10):
            if not isinstance(msg, r.String):
                continue
            text = msg.data
            changed = bool(self.statuses) and text != self.statuses[-1]
            if text not in self.statuses:
                self.statuses.append(text)
            word = text.split(":", 1)[0].strip()
            if word in ACK_WORDS:
                self.acked = True
            # A latched "reached" or "gave_up" left from an earlier goal comes before any
            # acknowledgement of ours, so it does not end this run.
            elif word == "reached" and self.acked and self.reached_at is None:
                self.reached_at = now
            elif word == "gave_up" and (self.acked or changed):
                self.gave_up = True

    def advance(self, dt, now):
        fresh = now - self.cmd_at <= CMD_TIMEOUT
        self.base.v, self.base.w = self.cmd if fresh else (0.0, 0.0)
        x, y, theta = self.base.step(dt)
        clearance = self.world.clearance(x, y)
        self.min_clearance = min(self.min_clearance, clearance)
        if clearance < 0.0:
            # Contact: the base is held where it touched, turning allowed.
            self.collided = True
            x, y = self.base.x, self.base.y
        self.base.x, self.base.y, self.base.theta = x, y, theta

    def at_rest(self):
        return abs(self.base.v) < 1e-3 and abs(self.base.w) < 1e-3

    def finished(self, now):
        if self.gave_up:
            return "gave_up"
        if self.reached_at is not None and (self.at_rest() or now - self.reached_at > REST_GRACE):
            return "reached"
        return None

    def report(self, end, duration):
        gx, gy, gth = self.args.goal
        b = self.base
        return {
            "reached": end == "reached",
            "end": end,
            "at_rest": self.at_rest(),
            "final_pose": [b.x, b.y, b.theta],
            "goal_error": math.hypot(b.x - gx, b.y - gy),
            "heading_error": abs(r.wrap_angle(b.theta - gth)),
            "min_clearance": self.min_clearance,
            "collided": self.collided,
            "commands": self.commands,
            "bad_commands": self.bad_commands,
            "statuses": self.statuses,
            "duration": duration,
            "world": self.args.world,
            "start": list(self.args.start),
            "goal": list(self.args.goal),
        }


def publish_latched(ep, world, t):
    ep.tf_static.write(r.TFMessage([transform("base_footprint", "base_scan", t, 0, 0, 0)]))
    ep.map.write(map_msg(world, t))


def publish_tick(ep, run, tick):
    t, b = time.time(), run.base
    ep.odom.write(odom_msg(b, t))
    ep.tf.write(r.TFMessage([transform("odom", "base_footprint", t, b.x, b.y, b.theta)]))
    if tick % SCAN_EVERY == 0:
        ep.scan.write(scan_msg(run.world, b, t))


def drive(ep, run, started):
    """The 20 Hz loop; returns how the run ended."""
    tick, last = 0, time.monotonic()
    next_tick = last
    while True:
        now = time.monotonic()
        if now - started > run.args.deadline:
            return "deadline"
        run.take_commands(ep, now)
        run.take_statuses(ep, now)
        # dt bounded, so a stall of this process does not turn into a jump.
        run.advance(min(now - last, 4 * PERIOD), now)
        last = now
        publish_tick(ep, run, tick)
        if not run.acked and now - run.last_goal >= GOAL_RESEND:
            ep.goal.write(goal_msg(run.args.goal, time.time()))
            run.last_goal = now
        end = run.finished(now)
        if end:
            return end
        tick += 1
        next_tick = max(next_tick + PERIOD, time.monotonic() - PERIOD)
        time.sleep(max(0.0, next_tick - time.monotonic()))


def main(argv=None):
    args = parse_args(argv)
    run = Run(args)
    dp = DomainParticipant(args.domain)
    ep = Endpoints(dp, args.twist_stamped)
    started = time.monotonic()
    publish_latched(ep, run.world, time.time())
    end = drive(ep, run, started)
    report = run.report(end, time.monotonic() - started)
    text = json.dumps(report, indent=2)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    print(
        f"robot: {end}, goal error {report['goal_error']:.3f} m, "
        f"min clearance {report['min_clearance']:.3f} m, commands {run.commands}",
        flush=True,
    )
    return 0 if report["reached"] and not report["collided"] else 1


if __name__ == "__main__":
    sys.exit(main())
