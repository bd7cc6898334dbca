"""Tests of the interop tools' own logic, with no DDS traffic (no participant is created):
the CDR layout of the types against bytes worked out by hand, the world's geometry against
analytic answers, the robot's status and command handling, and the listener's checks.

    /tmp/diffbot-ci-interop-venv/bin/python -m unittest discover -s tests/interop"""
import math
import struct
import unittest
from types import SimpleNamespace

import ros2_checks
import ros2_listener as lis
import ros2_robot as rob
import ros2_types as r
from ros2_world import ROBOT_RADIUS, Box, make_world


class CdrLayout(unittest.TestCase):
    def test_occupancy_grid_bytes_follow_the_msg_field_for_field(self):
        # float32 resolution after a Time, then two uint32, then a Pose aligned to 8.
        grid = r.OccupancyGrid(
            r.Header(r.Time(1, 2), "map"),
            r.MapMetaData(r.Time(3, 4), 0.05, 2, 1, r.pose_msg(1.0, 2.0, 0.0)),
            [100, -1],
        )
        want = (
            b"\x00\x01\x00\x00"
            + struct.pack("<iII", 1, 2, 4) + b"map\x00"
            + struct.pack("<iIfII", 3, 4, 0.05, 2, 1) + b"\x00" * 4
            + struct.pack("<7d", 1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0)
            + struct.pack("<I", 2) + bytes([100, 255])
        )
        self.assertEqual(grid.serialize(), want)

    def test_laser_scan_bytes(self):
        scan = r.LaserScan(r.Header(r.Time(0, 0), "s"), 0.0, 1.0, 0.5, 0.0, 0.2, 0.1, 3.5,
                           [1.0, math.inf, 2.0], [])
        want = (
            b"\x00\x01\x00\x00"
            + struct.pack("<iII", 0, 0, 2) + b"s\x00" + b"\x00" * 2
            + struct.pack("<7f", 0.0, 1.0, 0.5, 0.0, 0.2, 0.1, 3.5)
            + struct.pack("<I3f", 3, 1.0, math.inf, 2.0) + struct.pack("<I", 0)
        )
        self.assertEqual(scan.serialize(), want)

    def test_every_type_the_brief_names_is_there_and_round_trips(self):
        self.assertEqual(len(r.TYPES), 24)
        js = r.JointState(r.header("j", 5.25), ["wheel_left_joint", "b"], [1.0, 2.0], [], [])
        self.assertEqual(r.JointState.deserialize(js.serialize()), js)
        moved = r.Transform(r.Vector3(1, 2, 0), r.yaw_to_quaternion(1))
        tf = r.TFMessage([r.TransformStamped(r.header("odom", 1.0), "base_footprint", moved)])
        self.assertEqual(r.TFMessage.deserialize(tf.serialize()), tf)

    def test_stamps_and_yaw(self):
        self.assertEqual(r.seconds_to_stamp(1.9999999999), r.Time(2, 0))
        self.assertEqual(r.seconds_to_stamp(3.25), r.Time(3, 250_000_000))
        for yaw in (-3.0, -1.0, 0.0, 0.5, 3.1):
            self.assertAlmostEqual(r.quaternion_to_yaw(r.yaw_to_quaternion(yaw)), yaw)


class WorldGeometry(unittest.TestCase):
    def test_rays_hit_walls_and_the_hidden_box(self):
        room, open_ = make_world("room"), make_world("open")
        self.assertAlmostEqual(room.ray(1.0, 2.0, 0.0, 3.5), 1.8)  # box face x = 2.8
        self.assertAlmostEqual(room.ray(1.0, 2.0, math.pi, 3.5), 1.0)
        self.assertAlmostEqual(room.ray(1.0, 2.0, math.pi / 2, 3.5), 2.0)
        self.assertEqual(open_.ray(1.0, 2.0, 0.0, 3.5), math.inf)  # wall at 5 m
        self.assertAlmostEqual(open_.ray(1.0, 1.0, -3 * math.pi / 4, 3.5), math.sqrt(2))

    def test_clearance_of_the_footprint(self):
        room = make_world("room")
        self.assertAlmostEqual(room.clearance(1.0, 2.0), 0.78)
        self.assertAlmostEqual(room.clearance(2.8 - ROBOT_RADIUS, 2.0), 0.0)
        self.assertLess(room.clearance(3.0, 2.0), 0.0)
        self.assertAlmostEqual(Box(0, 0, 1, 1).distance(2.0, 2.0), math.sqrt(2))

    def test_map_has_the_border_and_not_the_box(self):
        w, h, data = make_world("room").occupancy(0.05)
        self.assertEqual((w, h), (120, 80))
        self.assertEqual(data.count(100), 2 * 120 + 2 * 78)
        self.assertEqual(data[40 * w + 60], 0)  # the box's centre cell

    def test_scan_turns_with_the_heading(self):
        base = rob.Base(1.0, 2.0, math.pi / 2)
        scan = rob.scan_msg(make_world("room"), base, 0.0)
        self.assertEqual(len(scan.ranges), 360)
        self.assertAlmostEqual(scan.ranges[0], 2.0)  # straight ahead is +y
        self.assertAlmostEqual(scan.ranges[270], 1.8, places=6)  # to the right: the box
        self.assertEqual(ros2_checks.check_scan(scan), [])


class FakeReader:
    def __init__(self, samples=()):
        self.samples = list(samples)

    def take(self, n):
        out, self.samples = self.samples[:n], self.samples[n:]
        return out

    def get_subscription_matched_status(self):
        return SimpleNamespace(total_count=1)

    def get_requested_incompatible_qos_status(self):
        return SimpleNamespace(total_count=0, last_policy_id=0)


def robot_run(world="open"):
    return rob.Run(rob.parse_args(["--world", world, "--start", "1,2,0", "--goal", "4,2,0"]))


class RobotLogic(unittest.TestCase):
    def test_base_integrates_arcs_exactly(self):
        b = rob.Base(1.0, 1.0, 0.0, v=0.5, w=0.5)
        x, y, th = b.step(2 * math.pi / 0.5)  # one full circle
        self.assertAlmostEqual(x, 1.0)
        self.assertAlmostEqual(y, 1.0)
        self.assertAlmostEqual(rob.Base(0, 0, math.pi / 2, v=1.0).step(2.0)[1], 2.0)

    def test_a_latched_reached_from_before_does_not_end_the_run(self):
        run = robot_run()
        ep = SimpleNamespace(status=FakeReader([r.String("reached")]))
        run.take_statuses(ep, 1.0)
        self.assertIsNone(run.reached_at)
        ep.status.samples = [r.String("accepted: goal (4.00, 2.00, 0.00)"),
                             r.String("following"), r.String("reached")]
        run.take_statuses(ep, 2.0)
        self.assertTrue(run.acked)
        self.assertEqual(run.reached_at, 2.0)
        self.assertEqual(run.statuses[0], "reached")

    def test_gave_up_counts_when_it_is_news(self):
        run = robot_run()
        run.take_statuses(SimpleNamespace(status=FakeReader([r.String("gave_up: old")])), 1.0)
        self.assertFalse(run.gave_up)
        run.take_statuses(SimpleNamespace(status=FakeReader([r.String("gave_up: new")])), 2.0)
        self.assertTrue(run.gave_up)

    def test_a_stale_command_is_zero_and_contact_holds_the_base(self):
        run = robot_run("room")
        forward = r.Twist(r.Vector3(0.2, 0, 0), r.Vector3(0, 0, 0))
        ep = SimpleNamespace(cmd_vel=FakeReader([forward]))
        run.take_commands(ep, 0.0)
        run.advance(0.05, 0.4)
        self.assertAlmostEqual(run.base.x, 1.01)
        run.advance(0.05, 0.6)
        self.assertEqual(run.base.v, 0.0)
        self.assertAlmostEqual(run.base.x, 1.01)
        run.base.x, run.cmd, run.cmd_at = 2.57, (0.26, 0.0), 1.0
        run.advance(0.05, 1.0)  # would end at 2.583: the disk would reach into the box
        self.assertTrue(run.collided)
        self.assertEqual(run.base.x, 2.57)
        self.assertLess(run.min_clearance, 0.0)


class ListenerChecks(unittest.TestCase):
    def test_expect_parsing(self):
        e = lis.parse_expect("odom:nav_msgs/msg/Odometry:odom:15:base_footprint")
        self.assertEqual((e.topic, e.cls, e.frame, e.min_hz, e.child),
                         ("/odom", r.Odometry, "odom", 15.0, "base_footprint"))
        self.assertIsNone(lis.parse_expect("/scan:sensor_msgs/msg/LaserScan:-:0").frame)
        for bad in ("/x:nav_msgs/msg/Nope:-:0", "/x:std_msgs/msg/String:-:fast",
                    "/x:std_msgs/msg/String:-", "/x:std_msgs/msg/String:-:-1"):
            with self.assertRaises(Exception, msg=bad):
                lis.parse_expect(bad)

    def test_a_topic_that_goes_back_in_time_or_frame_fails(self):
        e = lis.parse_expect("/odom:nav_msgs/msg/Odometry:odom:5:base_footprint")
        check = lis.TopicCheck(e, FakeReader())
        for t, frame in ((1.0, "odom"), (1.1, "odom"), (1.05, "map")):
            odom = rob.odom_msg(rob.Base(0, 0, 0), t)
            odom.header.frame_id = frame
            check.on_message(odom, t)
        res = check.result()
        self.assertFalse(res["ok"])
        self.assertFalse(res["stamps_monotonic"])
        self.assertEqual(res["frames"], ["odom", "map"])
        self.assertEqual(res["count"], 3)

    def test_tf_stamps_are_kept_apart_per_transform(self):
        e = lis.parse_expect("/tf:tf2_msgs/msg/TFMessage:-:0")
        check = lis.TopicCheck(e, FakeReader())
        check.on_message(r.TFMessage([rob.transform("odom", "base_footprint", 2.0, 0, 0, 0)]), 0)
        check.on_message(r.TFMessage([rob.transform("map", "odom", 1.0, 0, 0, 0)]), 0)
        self.assertTrue(check.result()["ok"])
        self.assertEqual(check.transforms, {("odom", "base_footprint"), ("map", "odom")})

    def test_content_checks(self):
        scan = rob.scan_msg(make_world("open"), rob.Base(1, 2, 0), 0.0)
        scan.ranges, scan.intensities = scan.ranges[:-1], []
        self.assertEqual(ros2_checks.check_scan(scan), ["ranges do not fill angle_min..angle_max"])
        grid = rob.map_msg(make_world("open"), 0.0)
        grid.data = grid.data[:-1]
        self.assertEqual(ros2_checks.check_grid(grid), ["data length is not width x height"])
        bad = r.PoseStamped(r.header("map", 0), r.Pose(r.Point(0, 0, 0), r.Quaternion(0, 0, 0, 2)))
        self.assertEqual(len(ros2_checks.check_message("/goal_pose", bad)), 1)
        self.assertEqual(ros2_checks.check_message("/diffbot/status", r.String("reached")), [])
        self.assertEqual(len(ros2_checks.check_message("/diffbot/status", r.String("done"))), 1)


if __name__ == "__main__":
    unittest.main()
